// The binary model file: a versioned little-endian container with a magic number, a header CRC, a
// section table with a CRC, and one CRC-32 per section payload. The byte layout, the section kinds and
// the versioning rules are specified in models/README.md; this header is the reference implementation.
//
//   header (32 bytes) | section table (count × 32 bytes) | table CRC (4 bytes) | payloads
//
// Loading validates everything before it allocates: the header and table (sizes against the real file
// length, offsets inside the file, no overlaps), every CRC, then each payload with exact size checks.
// Any defect is a FormatError "model file '<name>': <section> at byte <offset>: <what>"; nothing crashes
// and nothing is allocated beyond a small constant factor of the file's size.
//
// Extension: sections of kinds this build does not know are rejected when their "required" flag is set
// and kept verbatim (Model::unknown_sections) otherwise. The SVM classifier (kind 3) and the activity
// window (kind 4) are optional members of Model, written with the required flag; the body skeleton
// (kind 5) is written WITHOUT it, since prediction does not need it: a reader that predates it skips it
// and keeps it verbatim. So is the per-joint uncertainty (kind 6): without it predictions are the same
// and only the variance is the shared one. The payload codec of
// every section kind is in detail/model_file_sections.hpp; the model types themselves (learn/) know
// nothing of the file.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "imupose/core/error.hpp"
#include "imupose/model/detail/binary_io.hpp"
#include "imupose/model/detail/crc32.hpp"
#include "imupose/model/detail/model_file_sections.hpp"
#include "imupose/model/model.hpp"

namespace imupose {

/// "\x89IMUPOSE": the high bit catches 7-bit transfers, the text identifies the file in a hex dump.
inline constexpr std::array<std::uint8_t, 8> kModelFileMagic{0x89, 'I', 'M', 'U', 'P', 'O', 'S', 'E'};
inline constexpr std::uint16_t kModelFileMajor = 1;  ///< incompatible changes bump this
inline constexpr std::uint16_t kModelFileMinor = 0;  ///< compatible additions (new optional sections)
inline constexpr std::size_t kModelHeaderSize = 32;
inline constexpr std::size_t kModelSectionEntrySize = 32;
inline constexpr std::uint32_t kModelMaxSections = 1U << 16U;

enum class SectionKind : std::uint32_t {
  kMetadata = 1,     ///< exactly one, required
  kGp = 2,           ///< one per activity, required
  kSvm = 3,          ///< activity classifier (one-vs-all SVM), 0 or 1, required
  kWindow = 4,       ///< activity-window settings, 0 or 1, required
  kBody = 5,         ///< the person's body skeleton, 0 or 1, optional
  kUncertainty = 6,  ///< per-joint variance factors and low-confidence default, 0 or 1, optional
};
inline constexpr std::uint32_t kSectionRequired =
    1U;  ///< flags bit 0: a reader that does not know the kind must fail

namespace detail {

inline std::string section_kind_name(std::uint32_t kind) {
  switch (kind) {
    case 1:
      return "metadata";
    case 2:
      return "gp";
    case 3:
      return "svm";
    case 4:
      return "window";
    case 5:
      return "body";
    case 6:
      return "uncertainty";
    default:
      return "kind " + std::to_string(kind);
  }
}

struct SectionEntry {
  std::uint32_t kind = 0;
  std::uint32_t flags = 0;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
  std::uint32_t crc = 0;
};

inline void write_section_table(ByteWriter& w, const std::vector<SectionEntry>& entries) {
  for (const auto& e : entries) {
    w.u32(e.kind);
    w.u32(e.flags);
    w.u64(e.offset);
    w.u64(e.size);
    w.u32(e.crc);
    w.u32(0);
  }
}

}  // namespace detail

/// Serialises a model (validated first: InvalidArgument if inconsistent).
inline std::vector<std::uint8_t> model_to_bytes(const Model& model) {
  model.validate();
  struct Payload {
    std::uint32_t kind;
    std::uint32_t flags;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Payload> payloads;
  {
    detail::ByteWriter w;
    detail::encode_metadata(model.metadata, w);
    payloads.push_back({static_cast<std::uint32_t>(SectionKind::kMetadata), kSectionRequired, w.release()});
  }
  for (const GpModel& g : model.activities) {
    detail::ByteWriter w;
    detail::encode_gp(g, w);
    payloads.push_back({static_cast<std::uint32_t>(SectionKind::kGp), kSectionRequired, w.release()});
  }
  if (model.classifier) {
    detail::ByteWriter w;
    detail::encode_svm(*model.classifier, w);
    payloads.push_back({static_cast<std::uint32_t>(SectionKind::kSvm), kSectionRequired, w.release()});
  }
  if (model.window) {
    detail::ByteWriter w;
    detail::encode_window(*model.window, w);
    payloads.push_back({static_cast<std::uint32_t>(SectionKind::kWindow), kSectionRequired, w.release()});
  }
  if (model.body) {
    detail::ByteWriter w;
    detail::encode_body(*model.body, w);
    payloads.push_back({static_cast<std::uint32_t>(SectionKind::kBody), 0U, w.release()});
  }
  if (model.uncertainty) {
    detail::ByteWriter w;
    detail::encode_uncertainty(*model.uncertainty, w);
    payloads.push_back({static_cast<std::uint32_t>(SectionKind::kUncertainty), 0U, w.release()});
  }
  for (const RawSection& s : model.unknown_sections) payloads.push_back({s.kind, s.flags, s.payload});

  std::vector<detail::SectionEntry> entries;
  std::uint64_t offset = kModelHeaderSize + payloads.size() * kModelSectionEntrySize + 4U;
  for (const auto& p : payloads) {
    entries.push_back(
        {p.kind, p.flags, offset, p.bytes.size(), detail::crc32(p.bytes.data(), p.bytes.size())});
    offset += p.bytes.size();
  }
  detail::ByteWriter w;
  w.raw(kModelFileMagic.data(), kModelFileMagic.size());
  w.u16(kModelFileMajor);
  w.u16(kModelFileMinor);
  w.u32(static_cast<std::uint32_t>(payloads.size()));
  w.u64(offset);  // total file size
  w.u32(0);       // reserved
  w.u32(detail::crc32(w.bytes().data(), w.size()));
  const std::size_t table_start = w.size();
  detail::write_section_table(w, entries);
  w.u32(detail::crc32(w.bytes().data() + table_start, w.size() - table_start));
  for (const auto& p : payloads) w.raw(p.bytes.data(), p.bytes.size());
  return w.release();
}

/// Parses and validates a model file image. `name` (e.g. the path) appears in every error message.
inline Model model_from_bytes(const std::uint8_t* data, std::size_t size,
                              const std::string& name = "<memory>") {
  const std::string file = "model file '" + name + "'";
  detail::ByteReader hr(data, size, file + ": header");
  if (size < kModelHeaderSize)
    hr.fail("truncated: " + std::to_string(size) + " bytes, a header alone is " +
            std::to_string(kModelHeaderSize));
  if (std::memcmp(data, kModelFileMagic.data(), kModelFileMagic.size()) != 0)
    hr.fail("wrong magic number (not an imupose model file)");
  hr.skip(kModelFileMagic.size());
  const std::uint16_t major = hr.u16();
  const std::uint16_t minor = hr.u16();
  const std::uint32_t count = hr.u32();
  const std::uint64_t file_size = hr.u64();
  const std::uint32_t reserved = hr.u32();
  const std::uint32_t header_crc = hr.u32();
  if (detail::crc32(data, 28) != header_crc) hr.fail_at(28, "header checksum mismatch");
  if (major != kModelFileMajor)
    hr.fail_at(8, "format version " + std::to_string(major) + "." + std::to_string(minor) +
                      " is not supported (this build reads " + std::to_string(kModelFileMajor) + ".x)");
  if (reserved != 0) hr.fail_at(24, "reserved header field is not zero");
  if (file_size != size)
    hr.fail_at(16, "header says the file has " + std::to_string(file_size) + " bytes, it has " +
                       std::to_string(size) + (file_size > size ? " (truncated)" : " (trailing data)"));
  if (count < 2 || count > kModelMaxSections)
    hr.fail_at(12, "section count " + std::to_string(count) + " (need metadata + at least one GP, at most " +
                       std::to_string(kModelMaxSections) + ")");
  const std::uint64_t table_bytes = static_cast<std::uint64_t>(count) * kModelSectionEntrySize;
  if (kModelHeaderSize + table_bytes + 4U > size)
    hr.fail_at(12, "section table of " + std::to_string(count) + " entries does not fit in the file");
  detail::ByteReader tr(data + kModelHeaderSize, static_cast<std::size_t>(table_bytes) + 4U,
                        file + ": section table", kModelHeaderSize);
  if (detail::crc32(data + kModelHeaderSize, static_cast<std::size_t>(table_bytes)) != [&] {
        detail::ByteReader c(data + kModelHeaderSize + table_bytes, 4, file);
        return c.u32();
      }())
    tr.fail_at(static_cast<std::size_t>(table_bytes), "section table checksum mismatch");
  std::vector<detail::SectionEntry> entries;
  entries.reserve(count);
  std::uint64_t end_of_previous = kModelHeaderSize + table_bytes + 4U;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::size_t at = tr.position();
    detail::SectionEntry e;
    e.kind = tr.u32();
    e.flags = tr.u32();
    e.offset = tr.u64();
    e.size = tr.u64();
    e.crc = tr.u32();
    if (tr.u32() != 0)
      tr.fail_at(at + 28, "reserved field of section entry " + std::to_string(i) + " is not zero");
    if ((e.flags & ~kSectionRequired) != 0U)
      tr.fail_at(at + 4, "section entry " + std::to_string(i) + " has undefined flag bits set");
    if (e.offset < end_of_previous || e.offset > size || e.size > size - e.offset)
      tr.fail_at(at, "section " + std::to_string(i) + " (" + detail::section_kind_name(e.kind) +
                         ") claims bytes [" + std::to_string(e.offset) + ", +" + std::to_string(e.size) +
                         ") outside the file or overlapping the previous section");
    end_of_previous = e.offset + e.size;
    entries.push_back(e);
  }
  for (std::uint32_t i = 0; i < count; ++i) {
    const auto& e = entries[i];
    if (detail::crc32(data + e.offset, static_cast<std::size_t>(e.size)) != e.crc)
      throw FormatError(file + ": section " + std::to_string(i) + " (" + detail::section_kind_name(e.kind) +
                        ") at byte " + std::to_string(e.offset) + ": payload checksum mismatch");
  }

  Model model;
  bool have_metadata = false;
  for (std::uint32_t i = 0; i < count; ++i) {
    const auto& e = entries[i];
    detail::ByteReader r(
        data + e.offset, static_cast<std::size_t>(e.size),
        file + ": section " + std::to_string(i) + " (" + detail::section_kind_name(e.kind) + ")",
        static_cast<std::size_t>(e.offset));
    switch (static_cast<SectionKind>(e.kind)) {
      case SectionKind::kMetadata:
        if (have_metadata) r.fail_at(0, "second metadata section");
        model.metadata = detail::decode_metadata(r);
        have_metadata = true;
        break;
      case SectionKind::kGp: {
        GpModel g = detail::decode_gp(r);
        if (model.find(g.activity) != nullptr) r.fail_at(0, "activity '" + g.activity + "' appears twice");
        if (!model.activities.empty() &&
            (g.input_dim() != model.input_dim() || g.output_dim() != model.output_dim()))
          r.fail_at(0, "activity '" + g.activity + "' has dimensions d=" + std::to_string(g.input_dim()) +
                           " D=" + std::to_string(g.output_dim()) + ", the first GP has d=" +
                           std::to_string(model.input_dim()) + " D=" + std::to_string(model.output_dim()));
        model.activities.push_back(std::move(g));
        break;
      }
      case SectionKind::kSvm:
        if (model.classifier) r.fail_at(0, "second svm section");
        model.classifier = detail::decode_svm(r);
        break;
      case SectionKind::kWindow:
        if (model.window) r.fail_at(0, "second window section");
        model.window = detail::decode_window(r);
        break;
      case SectionKind::kBody:
        if (model.body) r.fail_at(0, "second body section");
        model.body = detail::decode_body(r);
        break;
      case SectionKind::kUncertainty:
        if (model.uncertainty) r.fail_at(0, "second uncertainty section");
        model.uncertainty = detail::decode_uncertainty(r);
        break;
      default:
        if ((e.flags & kSectionRequired) != 0U)
          r.fail_at(0, "section kind " + std::to_string(e.kind) +
                           " is required but not known to this build (written by a newer version?)");
        model.unknown_sections.push_back(
            {e.kind, e.flags, std::vector<std::uint8_t>(data + e.offset, data + e.offset + e.size)});
        continue;
    }
    if (!r.at_end()) r.fail(std::to_string(r.remaining()) + " unexpected trailing bytes in the section");
  }
  if (!have_metadata) throw FormatError(file + ": no metadata section");
  if (model.activities.empty()) throw FormatError(file + ": no GP section");
  try {
    model.validate();
  } catch (const InvalidArgument& e) {
    throw FormatError(file + ": inconsistent contents: " + e.what());
  }
  return model;
}

inline Model model_from_bytes(const std::vector<std::uint8_t>& bytes, const std::string& name = "<memory>") {
  return model_from_bytes(bytes.data(), bytes.size(), name);
}

/// Reads and validates a model file (FormatError on any defect, Error if it cannot be read).
inline Model load_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open model file '" + path + "'");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error("cannot read model file '" + path + "'");
  return model_from_bytes(bytes, path);
}

/// Writes the model to `path` atomically: a temporary file in the same folder, flushed, then renamed, so
/// readers never see a half-written model. Throws InvalidArgument (bad model) or Error (I/O).
inline void save_model(const Model& model, const std::string& path) {
  const std::vector<std::uint8_t> bytes = model_to_bytes(model);
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot create '" + tmp + "' to save the model");
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw Error("cannot write model file '" + tmp + "'");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw Error("cannot rename '" + tmp + "' to '" + path + "'");
  }
}

}  // namespace imupose
