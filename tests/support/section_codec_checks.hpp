// Checks every model-file section test makes of its codec and of corrupt files: a decoder fails on
// every truncation of a valid payload, a corrupt field is a FormatError naming the section and byte,
// and each corrupt file is rejected naming the file (and, with IMUPOSE_WRITE_MODEL_CORPUS=<folder>, is
// written there for the fuzz corpus tests/fuzz/corpus/model_file/).
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "imupose/core/error.hpp"
#include "imupose/model/model_file.hpp"
#include "support/model_file_corruptions.hpp"

namespace imupose::testing {

/// The payload `encode(value, writer)` writes.
template <class T, class Encode>
Bytes encoded(const T& value, Encode&& encode) {
  detail::ByteWriter w;
  encode(value, w);
  return w.release();
}

/// `decode(reader)` over `bytes`, with `context` and absolute offset `base` in its messages.
template <class Decode>
auto decoded(const Bytes& bytes, const std::string& context, std::size_t base, Decode&& decode) {
  detail::ByteReader r(bytes.data(), bytes.size(), context, base);
  return decode(r);
}

/// `good` with the bytes from offset `at` replaced by `bytes`.
inline Bytes patched(const Bytes& good, std::size_t at, std::initializer_list<std::uint8_t> bytes) {
  Bytes b(good);
  for (std::uint8_t v : bytes) b.at(at++) = v;
  return b;
}

/// `decode(bytes)` throws FormatError for every proper prefix of `good`.
template <class Decode>
void expect_every_truncation_fails(const Bytes& good, Decode&& decode) {
  for (std::size_t n = 0; n < good.size(); ++n)
    EXPECT_THROW((void)decode(Bytes(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n))),
                 FormatError)
        << n;
}

/// `decode(bytes)` throws a FormatError whose message holds `what` and `context`.
template <class Decode>
void expect_decode_error(Decode&& decode, const Bytes& bytes, const std::string& what,
                         const std::string& context) {
  try {
    (void)decode(bytes);
    ADD_FAILURE() << what;
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(what));
    EXPECT_THAT(e.what(), ::testing::HasSubstr(context));
  }
}

/// Every (name, bytes) is rejected by model_from_bytes with a FormatError naming the file and one of
/// `tags` (e.g. "(body)", "inconsistent contents"); written to $IMUPOSE_WRITE_MODEL_CORPUS when set.
inline void expect_corrupt_files_rejected(const std::vector<std::pair<std::string, Bytes>>& files,
                                          const std::vector<std::string>& tags) {
  const char* dir = std::getenv("IMUPOSE_WRITE_MODEL_CORPUS");
  for (const auto& [name, bytes] : files) {
    SCOPED_TRACE(name);
    try {
      (void)model_from_bytes(bytes, name);
      ADD_FAILURE() << name << " was accepted";
    } catch (const FormatError& e) {
      const std::string what = e.what();
      bool tagged = false;
      for (const auto& t : tags) tagged = tagged || what.find(t) != std::string::npos;
      EXPECT_TRUE(tagged) << what;
      EXPECT_THAT(what, ::testing::HasSubstr("model file '" + name + "'"));
    }
    if (dir != nullptr) {
      std::ofstream out(std::filesystem::path(dir) / (name + ".imp"), std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
  }
}

}  // namespace imupose::testing
