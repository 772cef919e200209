// Blocked kernels on lower-triangular matrices that Eigen does not offer directly (LAPACK's trtri and
// lauum): they exploit the triangular zeros and need a third of the flops of the dense equivalents.
#pragma once

#include <Eigen/Core>
#include <Eigen/Dense>

#include <algorithm>

namespace imupose::detail {

inline constexpr Eigen::Index kTriangularBlock = 64;

/// out = L⁻¹ for lower-triangular L (only the lower triangle of L is read; out's upper part is zeroed).
/// Column block [j0, j1) of L⁻¹ is zero above row j0, so it solves only the trailing sub-system.
inline void invert_lower_triangular(const Eigen::Ref<const Eigen::MatrixXd>& l,
                                    Eigen::Ref<Eigen::MatrixXd> out) {
  const Eigen::Index m = l.rows();
  out.setZero();
  for (Eigen::Index j0 = 0; j0 < m; j0 += kTriangularBlock) {
    const Eigen::Index nb = std::min(kTriangularBlock, m - j0);
    const Eigen::Index n = m - j0;
    auto blk = out.block(j0, j0, n, nb);
    blk.topRows(nb).setIdentity();
    l.block(j0, j0, n, n).triangularView<Eigen::Lower>().solveInPlace(blk);
  }
}

/// Lower triangle of out += scale · Liᵀ Li for lower-triangular Li (K⁻¹ = L⁻ᵀL⁻¹ from L⁻¹).
/// Row block [k0, k1) of Li is zero right of column k1, so it updates only the leading k1×k1 corner.
inline void add_lower_gram_of_lower(const Eigen::Ref<const Eigen::MatrixXd>& li,
                                    Eigen::Ref<Eigen::MatrixXd> out, double scale) {
  const Eigen::Index m = li.rows();
  for (Eigen::Index k0 = 0; k0 < m; k0 += kTriangularBlock) {
    const Eigen::Index nb = std::min(kTriangularBlock, m - k0);
    const Eigen::Index k1 = k0 + nb;
    out.topLeftCorner(k1, k1).selfadjointView<Eigen::Lower>().rankUpdate(li.block(k0, 0, nb, k1).transpose(),
                                                                         scale);
  }
}

}  // namespace imupose::detail
