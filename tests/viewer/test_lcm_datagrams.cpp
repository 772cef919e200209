// LCM's multicast datagrams reassembled: short messages, fragments in any order, and what is dropped.
// (The same path against LCM's own publisher, through a real socket: tests/e2e/test_e2e_udpm.cpp.)
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "imupose/core/error.hpp"
#include "viewer/lcm_datagrams.hpp"
#include "viewer/udpm_receiver.hpp"

namespace {

using namespace imupose::viewer;
using Bytes = std::vector<std::uint8_t>;

void put32(Bytes& b, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<std::uint8_t>(v >> s));
}
void put16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8));
  b.push_back(static_cast<std::uint8_t>(v));
}

Bytes short_datagram(std::uint32_t seqno, const std::string& channel, const Bytes& payload) {
  Bytes b;
  put32(b, 0x4c433032);
  put32(b, seqno);
  b.insert(b.end(), channel.begin(), channel.end());
  b.push_back(0);
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}

/// Fragment `number` of `count` of `payload` split into `part`-byte pieces (fragment 0 names the channel).
Bytes fragment(std::uint32_t seqno, const std::string& channel, const Bytes& payload, std::uint16_t number,
               std::uint16_t count, std::size_t part) {
  Bytes b;
  put32(b, 0x4c433033);
  put32(b, seqno);
  put32(b, static_cast<std::uint32_t>(payload.size()));
  const std::size_t offset = number * part;
  put32(b, static_cast<std::uint32_t>(offset));
  put16(b, number);
  put16(b, count);
  if (number == 0) {
    b.insert(b.end(), channel.begin(), channel.end());
    b.push_back(0);
  }
  const std::size_t end = std::min(payload.size(), offset + part);
  b.insert(b.end(), payload.begin() + static_cast<std::ptrdiff_t>(offset),
           payload.begin() + static_cast<std::ptrdiff_t>(end));
  return b;
}

struct Got {
  std::vector<std::string> channels;
  std::vector<Bytes> payloads;
  LcmDatagramAssembler::Deliver sink() {
    return [this](const std::string& c, const std::uint8_t* p, std::size_t n) {
      channels.push_back(c);
      payloads.emplace_back(p, p + n);
    };
  }
};

Bytes counting(std::size_t n) {
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(i * 7 + 3);
  return b;
}

TEST(LcmDatagrams, ShortMessage) {
  LcmDatagramAssembler a;
  Got got;
  const Bytes d = short_datagram(5, "IMUPOSE_POSE", {1, 2, 3});
  a.add(1, d.data(), d.size(), got.sink());
  ASSERT_EQ(got.channels, std::vector<std::string>{"IMUPOSE_POSE"});
  EXPECT_EQ(got.payloads[0], (Bytes{1, 2, 3}));
  EXPECT_EQ(a.dropped(), 0);
}

TEST(LcmDatagrams, FragmentsInAnyOrderMakeOneMessage) {
  LcmDatagramAssembler a;
  Got got;
  const Bytes payload = counting(2500);
  const Bytes f0 = fragment(9, "IMUPOSE_SKELETON", payload, 0, 3, 1000);
  const Bytes f1 = fragment(9, "IMUPOSE_SKELETON", payload, 1, 3, 1000);
  const Bytes f2 = fragment(9, "IMUPOSE_SKELETON", payload, 2, 3, 1000);
  a.add(1, f2.data(), f2.size(), got.sink());
  a.add(1, f0.data(), f0.size(), got.sink());
  a.add(1, f0.data(), f0.size(), got.sink());  // a duplicate changes nothing
  EXPECT_TRUE(got.channels.empty());
  a.add(1, f1.data(), f1.size(), got.sink());
  ASSERT_EQ(got.channels, std::vector<std::string>{"IMUPOSE_SKELETON"});
  EXPECT_EQ(got.payloads[0], payload);
  EXPECT_EQ(a.dropped(), 0);
}

TEST(LcmDatagrams, SendersAreReassembledApartAndANewMessageReplacesAnUnfinishedOne) {
  LcmDatagramAssembler a;
  Got got;
  const Bytes first = counting(1500);
  const Bytes second = counting(1200);
  const Bytes a0 = fragment(1, "A", first, 0, 2, 1000);
  const Bytes b0 = fragment(1, "B", second, 0, 2, 1000);
  const Bytes b1 = fragment(1, "B", second, 1, 2, 1000);
  const Bytes c0 = fragment(2, "C", second, 0, 2, 1000);
  const Bytes c1 = fragment(2, "C", second, 1, 2, 1000);
  a.add(1, a0.data(), a0.size(), got.sink());
  a.add(2, b0.data(), b0.size(), got.sink());  // another sender: A stays pending
  a.add(2, b1.data(), b1.size(), got.sink());
  a.add(1, c0.data(), c0.size(), got.sink());  // sender 1 moves on: A's second fragment never came
  a.add(1, c1.data(), c1.size(), got.sink());
  EXPECT_EQ(got.channels, (std::vector<std::string>{"B", "C"}));
  EXPECT_EQ(got.payloads[1], second);
}

TEST(LcmDatagrams, ForeignTruncatedAndOversizedDatagramsAreDropped) {
  LcmDatagramAssembler a;
  Got got;
  const Bytes foreign = {'H', 'T', 'T', 'P', 0, 0, 0, 0, 'x', 0};
  const Bytes tiny = {0x4c, 0x43};
  Bytes no_channel_end = short_datagram(1, "IMUPOSE_POSE", {});
  no_channel_end.pop_back();  // the channel's NUL
  Bytes huge = fragment(1, "X", counting(10), 0, 2, 5);
  huge[8] = 0x7f;  // payload size 2 GB
  Bytes past_end = fragment(1, "X", counting(10), 1, 2, 5);
  past_end[15] = 9;  // offset 9 of 10 with 5 bytes
  for (const Bytes* d : std::vector<const Bytes*>{&foreign, &tiny, &no_channel_end, &huge, &past_end})
    a.add(1, d->data(), d->size(), got.sink());
  EXPECT_TRUE(got.channels.empty());
  EXPECT_EQ(a.dropped(), 5);
}

TEST(UdpmUrl, ReadsGroupPortAndReceiveBuffer) {
  const auto a = parse_udpm_url("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=200000");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->group, "239.255.76.67");
  EXPECT_EQ(a->port, 7667);
  EXPECT_EQ(a->recv_buf_size, 200000);
  const auto b = parse_udpm_url("udpm://239.1.2.3");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->port, 7667);
  EXPECT_FALSE(parse_udpm_url("memq://"));
  EXPECT_FALSE(parse_udpm_url("file:///tmp/x.lcmlog?mode=r"));
  EXPECT_THROW(parse_udpm_url("udpm://10.0.0.1:7667"), imupose::InvalidArgument);  // not multicast
  EXPECT_THROW(parse_udpm_url("udpm://239.1.2.3:0"), imupose::InvalidArgument);
  EXPECT_THROW(parse_udpm_url("udpm://239.1.2.3:7667?recv_buf_size=lots"), imupose::InvalidArgument);
}

TEST(UdpmUrl, EmptyMeansTheEnvironmentsOrLcmsDefault) {
  const char* saved = std::getenv("LCM_DEFAULT_URL");
  const std::string keep = saved != nullptr ? saved : "";
  setenv("LCM_DEFAULT_URL", "udpm://239.9.9.9:7000", 1);
  EXPECT_EQ(parse_udpm_url("")->port, 7000);
  setenv("LCM_DEFAULT_URL", "memq://", 1);
  EXPECT_FALSE(parse_udpm_url(""));
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(parse_udpm_url("")->group, "239.255.76.67");
  if (saved != nullptr) setenv("LCM_DEFAULT_URL", keep.c_str(), 1);
}

}  // namespace
