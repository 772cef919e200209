// Little-endian byte writer and a bounds-checked byte reader for the binary model file.
//
// The reader never reads past its buffer and never allocates more than the remaining bytes justify:
// every count is checked against what is left before a container is sized. Failures throw FormatError
// naming the context (e.g. the section) and the absolute byte offset.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "imupose/core/error.hpp"

namespace imupose::detail {

static_assert(std::numeric_limits<double>::is_iec559, "the model file stores IEEE-754 doubles");

class ByteWriter {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u16(std::uint16_t v) { put_le(v); }
  void u32(std::uint32_t v) { put_le(v); }
  void u64(std::uint64_t v) { put_le(v); }
  void i32(std::int32_t v) { put_le(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) { put_le(static_cast<std::uint64_t>(v)); }
  void f64(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    put_le(bits);
  }
  /// u32 byte length, then UTF-8 bytes (no terminator).
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  void strings(const std::vector<std::string>& v) {
    u32(static_cast<std::uint32_t>(v.size()));
    for (const auto& s : v) str(s);
  }
  /// u32 rows, u32 cols, then rows*cols f64 in row-major order.
  template <typename Derived>
  void matrix(const Eigen::MatrixBase<Derived>& m) {
    u32(static_cast<std::uint32_t>(m.rows()));
    u32(static_cast<std::uint32_t>(m.cols()));
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) f64(static_cast<double>(m(r, c)));
  }
  /// u32 length, then f64 values.
  template <typename Derived>
  void vector(const Eigen::MatrixBase<Derived>& v) {
    u32(static_cast<std::uint32_t>(v.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) f64(static_cast<double>(v(i)));
  }
  void raw(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }
  /// Overwrites 4 bytes at `offset` (for sizes/checksums known only later).
  void patch_u32(std::size_t offset, std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
      bytes_.at(offset + static_cast<std::size_t>(i)) = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void patch_u64(std::size_t offset, std::uint64_t v) {
    for (int i = 0; i < 8; ++i)
      bytes_.at(offset + static_cast<std::size_t>(i)) = static_cast<std::uint8_t>(v >> (8 * i));
  }
  [[nodiscard]] std::size_t size() const noexcept { return bytes_.size(); }
  [[nodiscard]] const std::vector<std::uint8_t>& bytes() const noexcept { return bytes_; }
  std::vector<std::uint8_t> release() noexcept { return std::move(bytes_); }

 private:
  template <typename U>
  void put_le(U v) {
    static_assert(std::is_unsigned_v<U>);
    for (std::size_t i = 0; i < sizeof(U); ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t> bytes_;
};

class ByteReader {
 public:
  /// `base_offset` is added to positions in error messages (the reader may cover one section).
  ByteReader(const std::uint8_t* data, std::size_t size, std::string context, std::size_t base_offset = 0)
      : data_(data), size_(size), context_(std::move(context)), base_(base_offset) {}

  std::uint8_t u8() { return get_le<std::uint8_t>("u8"); }
  std::uint16_t u16() { return get_le<std::uint16_t>("u16"); }
  std::uint32_t u32() { return get_le<std::uint32_t>("u32"); }
  std::uint64_t u64() { return get_le<std::uint64_t>("u64"); }
  std::int32_t i32() { return static_cast<std::int32_t>(get_le<std::uint32_t>("i32")); }
  std::int64_t i64() { return static_cast<std::int64_t>(get_le<std::uint64_t>("i64")); }
  double f64() {
    const std::uint64_t bits = get_le<std::uint64_t>("f64");
    double v = 0;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  /// A finite double; NaN/Inf is a format error.
  double finite_f64(const char* what) {
    const std::size_t at = pos_;
    const double v = f64();
    if (!std::isfinite(v)) fail_at(at, std::string(what) + " is not finite");
    return v;
  }
  std::string str(std::size_t max_len = 1U << 20U) {
    const std::size_t at = pos_;
    const std::uint32_t n = u32();
    if (n > max_len)
      fail_at(at, "string length " + std::to_string(n) + " exceeds limit " + std::to_string(max_len));
    need(n, "string bytes");
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  std::vector<std::string> strings(std::size_t max_count = 1U << 16U) {
    const std::size_t at = pos_;
    const std::uint32_t n = u32();
    // Every string takes at least its 4-byte length: reject counts the remaining bytes cannot hold.
    if (n > max_count || static_cast<std::size_t>(n) * 4U > remaining())
      fail_at(at, "string count " + std::to_string(n) + " impossible for the remaining " +
                      std::to_string(remaining()) + " bytes");
    std::vector<std::string> v;
    v.reserve(n);
    for (std::uint32_t i = 0; i < n; ++i) v.push_back(str());
    return v;
  }
  /// Reads a matrix written by ByteWriter::matrix; all values must be finite. `expect_rows/cols` < 0: any.
  Eigen::MatrixXd matrix(const char* what, Eigen::Index expect_rows = -1, Eigen::Index expect_cols = -1) {
    const std::size_t at = pos_;
    const std::uint32_t rows = u32();
    const std::uint32_t cols = u32();
    if ((expect_rows >= 0 && rows != expect_rows) || (expect_cols >= 0 && cols != expect_cols))
      fail_at(at, std::string(what) + " is " + std::to_string(rows) + "x" + std::to_string(cols) +
                      ", expected " + dim(expect_rows) + "x" + dim(expect_cols));
    const std::uint64_t count = static_cast<std::uint64_t>(rows) * cols;
    if (count > remaining() / 8U)
      fail_at(at, std::string(what) + " " + std::to_string(rows) + "x" + std::to_string(cols) +
                      " needs more bytes than remain (" + std::to_string(remaining()) + ")");
    Eigen::MatrixXd m(rows, cols);
    for (std::uint32_t r = 0; r < rows; ++r)
      for (std::uint32_t c = 0; c < cols; ++c) m(r, c) = finite_f64(what);
    return m;
  }
  Eigen::VectorXd vector(const char* what, Eigen::Index expect_size = -1) {
    const std::size_t at = pos_;
    const std::uint32_t n = u32();
    if (expect_size >= 0 && n != expect_size)
      fail_at(at, std::string(what) + " has length " + std::to_string(n) + ", expected " +
                      std::to_string(expect_size));
    if (n > remaining() / 8U)
      fail_at(at, std::string(what) + " length " + std::to_string(n) + " needs more bytes than remain");
    Eigen::VectorXd v(n);
    for (std::uint32_t i = 0; i < n; ++i) v(i) = finite_f64(what);
    return v;
  }
  void skip(std::size_t n) {
    need(n, "skipped bytes");
    pos_ += n;
  }
  [[nodiscard]] std::size_t position() const noexcept { return pos_; }
  [[nodiscard]] std::size_t absolute_position() const noexcept { return base_ + pos_; }
  [[nodiscard]] std::size_t remaining() const noexcept { return size_ - pos_; }
  [[nodiscard]] bool at_end() const noexcept { return pos_ == size_; }
  [[nodiscard]] const std::string& context() const noexcept { return context_; }
  /// Throws FormatError "<context> at byte <abs offset>: <message>".
  [[noreturn]] void fail(const std::string& message) const { fail_at(pos_, message); }
  [[noreturn]] void fail_at(std::size_t pos, const std::string& message) const {
    throw FormatError(context_ + " at byte " + std::to_string(base_ + pos) + ": " + message);
  }

 private:
  static std::string dim(Eigen::Index n) { return n < 0 ? std::string("*") : std::to_string(n); }
  void need(std::size_t n, const char* what) const {
    if (n > remaining())
      fail(std::string("truncated: ") + what + " need " + std::to_string(n) + " bytes, " +
           std::to_string(remaining()) + " left");
  }
  template <typename U>
  U get_le(const char* what) {
    need(sizeof(U), what);
    U v = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i)
      v = static_cast<U>(v | (static_cast<U>(data_[pos_ + i]) << (8 * i)));
    pos_ += sizeof(U);
    return v;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::string context_;
  std::size_t base_;
  std::size_t pos_ = 0;
};

}  // namespace imupose::detail
