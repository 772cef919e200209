// Blocked dense kernels of the GP likelihood on a symmetric positive-definite K (LAPACK's potrf, trtri,
// lauum and blocked triangular solves), built on packed_gemm.hpp and run on a WorkerPool. Column-major,
// lower triangles; only the lower triangle of every result is meaningful (the upper parts of diagonal
// blocks may hold intermediate values).
//
// Every element is computed by one task with an operation order fixed by the shapes and the block size,
// so the results are bitwise the same for any number of threads.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

#include "imupose/learn/detail/packed_gemm.hpp"
#include "imupose/learn/detail/worker_pool.hpp"

namespace imupose::detail {

/// Block size of the factorisations: 64 keeps enough block columns for two threads at M ≈ 500; from
/// M = 1024 on, 128 halves the packing and loop overhead per flop (the micro-kernel's inner loop is
/// the block size long).
[[nodiscard]] inline Eigen::Index factor_block(Eigen::Index m) noexcept {
  return m < 1024 ? 64 : 128;
}

/// A WorkerPool with the packing buffers of each of its workers.
struct DenseWorkers {
  explicit DenseWorkers(unsigned threads = 1) : pool(threads), scratch(pool.size()) {}
  WorkerPool pool;
  std::vector<GemmScratch> scratch;
};

[[nodiscard]] inline Eigen::Index block_count(Eigen::Index m) noexcept {
  return (m + factor_block(m) - 1) / factor_block(m);
}
[[nodiscard]] inline Eigen::Index block_start(Eigen::Index b, Eigen::Index m) noexcept {
  return b * factor_block(m);
}
[[nodiscard]] inline Eigen::Index block_size(Eigen::Index b, Eigen::Index m) noexcept {
  return std::min(factor_block(m), m - b * factor_block(m));
}

/// In-place lower Cholesky factor of the lower triangle of `a` (right-looking: factor the diagonal
/// block, solve the panel below it by the block's inverse, update the trailing lower triangle).
/// Returns false when a pivot is not a finite positive number (K not numerically positive definite).
inline bool cholesky_lower(Eigen::Ref<Eigen::MatrixXd> a, DenseWorkers& dw) {
  const Eigen::Index m = a.rows();
  const Eigen::Index ld = a.outerStride();
  double* base = a.data();
  const Eigen::Index nblocks = block_count(m);
  Eigen::MatrixXd inv11;
  for (Eigen::Index kb = 0; kb < nblocks; ++kb) {
    const Eigen::Index k0 = block_start(kb, m);
    const Eigen::Index nb = block_size(kb, m);
    const Eigen::Index k1 = k0 + nb;
    auto a11 = a.block(k0, k0, nb, nb);
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(a11);
    if (llt.info() != Eigen::Success || !a11.diagonal().allFinite() || (a11.diagonal().array() <= 0).any())
      return false;
    if (k1 == m) break;
    inv11.setIdentity(nb, nb);
    a11.triangularView<Eigen::Lower>().solveInPlace(inv11);
    inv11.triangularView<Eigen::StrictlyUpper>().setZero();
    const Eigen::Index below = m - k1;
    const Eigen::Index panel_tasks = (below + factor_block(m) - 1) / factor_block(m);
    // Panel: A21 ← A21 · L11⁻ᵀ, in row chunks.
    dw.pool.run(static_cast<std::size_t>(panel_tasks), [&](std::size_t t, unsigned w) {
      const Eigen::Index r0 = k1 + static_cast<Eigen::Index>(t) * factor_block(m);
      const Eigen::Index nr = std::min(factor_block(m), m - r0);
      const Eigen::MatrixXd copy = a.block(r0, k0, nr, nb);
      a.block(r0, k0, nr, nb).setZero();
      gemm_add(nr, nb, nb, 1.0, StridedView::col_major(copy.data(), nr, 0, 0),
               StridedView::col_major_transposed(inv11.data(), nb, 0, 0), base + r0 + k0 * ld, ld,
               dw.scratch[w]);
    });
    // Trailing update A22 -= A21 A21ᵀ, one task per block column (its diagonal block square).
    dw.pool.run(static_cast<std::size_t>(nblocks - kb - 1), [&](std::size_t t, unsigned w) {
      const Eigen::Index jb = kb + 1 + static_cast<Eigen::Index>(t);
      const Eigen::Index j0 = block_start(jb, m);
      const Eigen::Index nj = block_size(jb, m);
      gemm_add(m - j0, nj, nb, -1.0, StridedView::col_major(base, ld, j0, k0),
               StridedView::col_major_transposed(base, ld, j0, k0), base + j0 + j0 * ld, ld, dw.scratch[w]);
    });
  }
  return true;
}

/// li = L⁻¹ (lower, exact zeros above the diagonal) from the lower Cholesky factor `l`. The diagonal
/// blocks are inverted first; then each block column is forward substitution
/// X_i = L_ii⁻¹ · (−Σ_{j≤k<i} L_ik X_k), independent of the other block columns.
inline void invert_lower(const Eigen::Ref<const Eigen::MatrixXd>& l, Eigen::Ref<Eigen::MatrixXd> li,
                         DenseWorkers& dw) {
  const Eigen::Index m = l.rows();
  const Eigen::Index ldl = l.outerStride();
  const Eigen::Index ld = li.outerStride();
  const Eigen::Index nblocks = block_count(m);
  dw.pool.run(static_cast<std::size_t>(nblocks), [&](std::size_t t, unsigned) {
    const auto b = static_cast<Eigen::Index>(t);
    const Eigen::Index i0 = block_start(b, m);
    const Eigen::Index nb = block_size(b, m);
    auto d = li.block(i0, i0, nb, nb);
    d.setIdentity();
    l.block(i0, i0, nb, nb).triangularView<Eigen::Lower>().solveInPlace(d);
    d.triangularView<Eigen::StrictlyUpper>().setZero();
  });
  dw.pool.run(static_cast<std::size_t>(nblocks), [&](std::size_t t, unsigned w) {
    const auto jb = static_cast<Eigen::Index>(t);
    const Eigen::Index j0 = block_start(jb, m);
    const Eigen::Index nj = block_size(jb, m);
    li.block(0, j0, j0, nj).setZero();
    Eigen::MatrixXd tmp;
    for (Eigen::Index ib = jb + 1; ib < nblocks; ++ib) {
      const Eigen::Index i0 = block_start(ib, m);
      const Eigen::Index ni = block_size(ib, m);
      tmp.setZero(ni, nj);
      gemm_add(ni, nj, i0 - j0, -1.0, StridedView::col_major(l.data(), ldl, i0, j0),
               StridedView::col_major(li.data(), ld, j0, j0), tmp.data(), ni, dw.scratch[w]);
      li.block(i0, j0, ni, nj).setZero();
      gemm_add(ni, nj, ni, 1.0, StridedView::col_major(li.data(), ld, i0, i0),
               StridedView::col_major(tmp.data(), ni, 0, 0), li.data() + i0 + j0 * ld, ld, dw.scratch[w]);
    }
  });
}

/// Block column jb of the lower triangle of Liᵀ Li (= K⁻¹ when Li = L⁻¹), written to out's rows from the
/// block's first row down (its diagonal block as a full square): out[I, J] = Σ_{p ≥ I0} Li[p, I]ᵀ Li[p, J].
inline void lower_gram_block_column(const Eigen::Ref<const Eigen::MatrixXd>& li, Eigen::Index jb,
                                    Eigen::Ref<Eigen::MatrixXd> out, GemmScratch& scratch) {
  const Eigen::Index m = li.rows();
  const Eigen::Index ld = li.outerStride();
  const Eigen::Index ldo = out.outerStride();
  const Eigen::Index j0 = block_start(jb, m);
  const Eigen::Index nj = block_size(jb, m);
  for (Eigen::Index ib = jb; ib < block_count(m); ++ib) {
    const Eigen::Index i0 = block_start(ib, m);
    const Eigen::Index ni = block_size(ib, m);
    out.block(i0, j0, ni, nj).setZero();
    gemm_add(ni, nj, m - i0, 1.0, StridedView::col_major_transposed(li.data(), ld, i0, i0),
             StridedView::col_major(li.data(), ld, i0, j0), out.data() + i0 + j0 * ldo, ldo, scratch);
  }
}

inline constexpr Eigen::Index kSolveColumns = 12;  // right-hand sides per task of the triangular solves

/// Runs fn(c0, nc, scratch) on the column chunks [c0, c0 + nc) of a matrix with `cols` columns: the
/// columns of a triangular solve are independent.
template <typename Fn>
void for_column_chunks(Eigen::Index cols, DenseWorkers& dw, Fn&& fn) {
  const Eigen::Index chunks = (cols + kSolveColumns - 1) / kSolveColumns;
  dw.pool.run(static_cast<std::size_t>(chunks), [&](std::size_t t, unsigned w) {
    const Eigen::Index c0 = static_cast<Eigen::Index>(t) * kSolveColumns;
    fn(c0, std::min(kSolveColumns, cols - c0), dw.scratch[w]);
  });
}

/// b ← L⁻¹ b (forward substitution) for the lower factor `l`, blocked, in column chunks of b.
inline void solve_lower(const Eigen::Ref<const Eigen::MatrixXd>& l, Eigen::Ref<Eigen::MatrixXd> b,
                        DenseWorkers& dw) {
  const Eigen::Index m = l.rows();
  const Eigen::Index ldl = l.outerStride();
  const Eigen::Index ldb = b.outerStride();
  for_column_chunks(b.cols(), dw, [&](Eigen::Index c0, Eigen::Index nc, GemmScratch& scratch) {
    for (Eigen::Index ib = 0; ib < block_count(m); ++ib) {
      const Eigen::Index i0 = block_start(ib, m);
      const Eigen::Index ni = block_size(ib, m);
      gemm_add(ni, nc, i0, -1.0, StridedView::col_major(l.data(), ldl, i0, 0),
               StridedView::col_major(b.data(), ldb, 0, c0), b.data() + i0 + c0 * ldb, ldb, scratch);
      l.block(i0, i0, ni, ni).triangularView<Eigen::Lower>().solveInPlace(b.block(i0, c0, ni, nc));
    }
  });
}

/// b ← L⁻ᵀ b (back substitution) for the lower factor `l`, blocked, in column chunks of b.
inline void solve_lower_transposed(const Eigen::Ref<const Eigen::MatrixXd>& l, Eigen::Ref<Eigen::MatrixXd> b,
                                   DenseWorkers& dw) {
  const Eigen::Index m = l.rows();
  const Eigen::Index ldl = l.outerStride();
  const Eigen::Index ldb = b.outerStride();
  for_column_chunks(b.cols(), dw, [&](Eigen::Index c0, Eigen::Index nc, GemmScratch& scratch) {
    for (Eigen::Index ib = block_count(m) - 1; ib >= 0; --ib) {
      const Eigen::Index i0 = block_start(ib, m);
      const Eigen::Index ni = block_size(ib, m);
      const Eigen::Index i1 = i0 + ni;
      gemm_add(ni, nc, m - i1, -1.0, StridedView::col_major_transposed(l.data(), ldl, i1, i0),
               StridedView::col_major(b.data(), ldb, i1, c0), b.data() + i0 + c0 * ldb, ldb, scratch);
      l.block(i0, i0, ni, ni)
          .triangularView<Eigen::Lower>()
          .transpose()
          .solveInPlace(b.block(i0, c0, ni, nc));
    }
  });
}

}  // namespace imupose::detail
