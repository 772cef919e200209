#include "viewer/lcm_datagrams.hpp"

#include <algorithm>
#include <cstring>

namespace imupose::viewer {

namespace {

constexpr std::uint32_t kMagicShort = 0x4c433032;  // "LC02"
constexpr std::uint32_t kMagicLong = 0x4c433033;   // "LC03"
constexpr std::size_t kShortHeader = 8;
constexpr std::size_t kLongHeader = 20;

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

std::uint16_t be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}

/// The NUL-terminated channel name at [p, end); its length, or -1 without a NUL.
std::ptrdiff_t channel_length(const std::uint8_t* p, const std::uint8_t* end) {
  const auto* nul = static_cast<const std::uint8_t*>(std::memchr(p, 0, static_cast<std::size_t>(end - p)));
  return nul == nullptr ? -1 : nul - p;
}

}  // namespace

void LcmDatagramAssembler::add(std::uint64_t sender, const std::uint8_t* data, std::size_t size,
                               const Deliver& deliver) {
  if (size < kShortHeader) return void(++dropped_);
  const std::uint32_t magic = be32(data);
  if (magic == kMagicLong) return add_fragment(sender, data, size, deliver);
  if (magic != kMagicShort) return void(++dropped_);
  const std::uint8_t* p = data + kShortHeader;
  const std::uint8_t* end = data + size;
  const std::ptrdiff_t n = channel_length(p, end);
  if (n <= 0) return void(++dropped_);
  const std::string channel(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n));
  p += n + 1;
  deliver(channel, p, static_cast<std::size_t>(end - p));
}

void LcmDatagramAssembler::add_fragment(std::uint64_t sender, const std::uint8_t* data, std::size_t size,
                                        const Deliver& deliver) {
  if (size < kLongHeader) return void(++dropped_);
  const std::uint32_t seqno = be32(data + 4);
  const std::uint32_t total = be32(data + 8);
  const std::uint32_t offset = be32(data + 12);
  const std::uint16_t number = be16(data + 16);
  const std::uint16_t count = be16(data + 18);
  const std::uint8_t* p = data + kLongHeader;
  const std::uint8_t* end = data + size;
  if (count == 0 || number >= count || total > kMaxMessageBytes) return void(++dropped_);

  Partial& m = partial_[sender];
  // A new message of this sender replaces an unfinished one (its lost fragments never come).
  if (m.have.empty() || m.seqno != seqno || m.have.size() != count || m.payload.size() != total) {
    m.seqno = seqno;
    m.channel.clear();
    m.payload.assign(total, 0);
    m.have.assign(count, false);
    m.missing = count;
  }
  if (number == 0) {
    const std::ptrdiff_t n = channel_length(p, end);
    if (n <= 0) return void(++dropped_);
    m.channel.assign(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n));
    p += n + 1;
  }
  const auto part = static_cast<std::size_t>(end - p);
  if (offset > total || part > total - offset) return void(++dropped_);
  if (m.have[number]) return;  // a duplicate
  std::copy(p, end, m.payload.begin() + offset);
  m.have[number] = true;
  if (--m.missing != 0) return;
  const Partial done = std::move(m);
  partial_.erase(sender);
  if (done.channel.empty()) return void(++dropped_);
  deliver(done.channel, done.payload.data(), done.payload.size());
}

}  // namespace imupose::viewer
