// The full RBF kernel matrix K_ik = exp(-gamma |x_i - x_k|^2) of one sample set and one gamma, computed
// once and read by many SMO runs (a cross-validation: every fold, every C and every one-vs-all class).
// A fold's kernel is a sub-matrix of it, so an SMO run only gathers entries where it would otherwise
// evaluate |x_i - x_k|^2 and an exponential per entry. Memory: rows^2 doubles (3000 samples: 72 MB,
// 4800: 184 MB); the caller decides whether that fits its budget (bytes_for) and otherwise lets the
// solver compute rows itself.
//
// Every entry is produced by rbf_kernel_row(), the function the solver's own row computation uses, and
// that function's value for one pair depends only on the two samples and gamma (not on the row, the
// position in it or the prefix length), so a solver fed from the table computes on the same doubles
// as one that computes its rows: the results are bit-identical (tests compare both paths exactly).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>

#include "imupose/learn/detail/huge_page_buffer.hpp"
#include "imupose/learn/detail/parallel_for.hpp"

namespace imupose::detail {

using RowMajorSamples = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// out[k] = exp(-gamma |rows_k - xi|^2) for the n = rows.rows() samples of `rows`; `out` needs n + 1
/// entries (scratch for the padding below). Each distance is one reduction over the d features of the
/// pair, in an order fixed by d (a - b = -(b - a) exactly, so K_ik == K_ki), and the exponential runs
/// over an even count so that every entry goes through Eigen's packet exp: an odd tail would take the
/// scalar std::exp for the last entry, whose rounding may differ, and the value would depend on the
/// entry's position in a request.
template <typename Rows, typename Row>
void rbf_kernel_row(const Eigen::MatrixBase<Rows>& rows, const Eigen::MatrixBase<Row>& xi, double gamma,
                    Eigen::Ref<Eigen::ArrayXd> out) {
  const Eigen::Index n = rows.rows();
  out.head(n) = -gamma * (rows.rowwise() - xi).rowwise().squaredNorm().array();
  const Eigen::Index even = n + (n & 1);
  if (even > n) out(n) = 0.0;
  out.head(even) = out.head(even).exp();
}

class RbfKernelTable {
 public:
  /// Bytes a table of `rows` samples needs.
  [[nodiscard]] static constexpr std::size_t bytes_for(std::size_t rows) noexcept {
    return rows * rows * sizeof(double);
  }

  /// `x`: one sample per row. Rows are computed on `threads` threads (each row by one thread, so the
  /// values do not depend on the thread count). Only the upper triangle is evaluated; the lower one is
  /// its mirror (exactly equal, see rbf_kernel_row). `reuse`, if not null and of at least rows²
  /// doubles, is the memory the table is written into (it must outlive the table): the tables of a
  /// training, one after another, then share pages that the OS has zeroed and mapped once (each fresh
  /// 72 MB table cost about 0.1 s of system time). Otherwise the table has its own.
  RbfKernelTable(const Eigen::Ref<const Eigen::MatrixXd>& x, double gamma, unsigned threads,
                 HugePageBuffer* reuse = nullptr)
      : gamma_(gamma),
        storage_(holds(reuse, x.rows()) ? 0 : entries(x.rows())),
        k_(holds(reuse, x.rows()) ? reuse->data() : storage_.data(), x.rows(), x.rows()) {
    const RowMajorSamples samples = x;
    const Eigen::Index l = samples.rows();
    // Rows are handed out in pairs (r, l-1-r) so that the triangle's work is balanced across tasks.
    const auto half = static_cast<std::size_t>((l + 1) / 2);
    parallel_for(half, threads, [&](std::size_t task) {
      Eigen::ArrayXd tmp(l + 1);
      const auto fill_upper = [&](Eigen::Index i) {
        const Eigen::Index n = l - i;
        rbf_kernel_row(samples.middleRows(i, n), samples.row(i), gamma, tmp);
        k_.row(i).tail(n) = tmp.head(n).transpose();
      };
      const auto first = static_cast<Eigen::Index>(task);
      fill_upper(first);
      if (l - 1 - first != first) fill_upper(l - 1 - first);
    });
    // The mirror in square tiles: a row at a time would read a column of the upper triangle, one
    // cache line per entry.
    const Eigen::Index tiles = (l + kMirrorTile - 1) / kMirrorTile;
    parallel_for(static_cast<std::size_t>(tiles), threads, [&](std::size_t task) {
      const Eigen::Index i0 = static_cast<Eigen::Index>(task) * kMirrorTile;
      const Eigen::Index i1 = std::min(i0 + kMirrorTile, l);
      for (Eigen::Index j0 = 0; j0 <= i0; j0 += kMirrorTile)
        for (Eigen::Index i = i0; i < i1; ++i)
          for (Eigen::Index j = j0, j1 = std::min(j0 + kMirrorTile, i); j < j1; ++j) k_(i, j) = k_(j, i);
    });
  }

  /// rows² doubles.
  [[nodiscard]] static std::size_t entries(Eigen::Index rows) noexcept {
    return static_cast<std::size_t>(rows) * static_cast<std::size_t>(rows);
  }
  /// True when `buffer` is there and holds a table of `rows` samples.
  [[nodiscard]] static bool holds(const HugePageBuffer* buffer, Eigen::Index rows) noexcept {
    return buffer != nullptr && buffer->data() != nullptr && buffer->size() >= entries(rows);
  }

  [[nodiscard]] double gamma() const noexcept { return gamma_; }
  [[nodiscard]] Eigen::Index rows() const noexcept { return k_.rows(); }
  /// Row i: K(x_i, x_k) for k = 0..rows()-1, contiguous.
  [[nodiscard]] const double* row(Eigen::Index i) const noexcept { return k_.row(i).data(); }

 private:
  static constexpr Eigen::Index kMirrorTile = 64;  // 64 x 64 doubles: 32 KB, a tile stays in L1/L2

  double gamma_;
  HugePageBuffer storage_;         // own memory (empty when written into `reuse`), on huge pages
  Eigen::Map<RowMajorSamples> k_;  // rows() x rows()
};

}  // namespace imupose::detail
