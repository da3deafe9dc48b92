#pragma once
// Internal: the per-decision kernels of the forward and backward passes (docs/learning.md,
// "PoEM"), on Eigen::Map views of the stored rows, for a node count QN fixed at compile time
// (Eigen::Dynamic: any |Q|).
//
// Bit for bit. Every kernel performs exactly the operations of the scalar loops it replaced, in
// the same order: products and sums are element-wise Eigen expressions, each matrix-vector
// product is a sum of scaled rows in row order (never Eigen's GEMV or redux, whose blocked
// summation orders would change the last bits), and every reduction is the sequential loop of
// seq_sum / seq_dot. A fixed QN changes no arithmetic, only lets the compiler keep the
// accumulators in registers; learned controllers are identical whatever the dispatch.
#include <cmath>
#include <cstddef>
#include <type_traits>

#include <Eigen/Core>

#include "learning/controller.hpp"

namespace learning::detail {

// The kernels are forced inline: left to itself, GCC calls some of them out of line (through the
// PLT, from the shared library) from the larger exact backward pass, which costs ~10% at |Q| = 10.
// Inlining changes no rounding (SSE2, no FMA contraction).
#define MACDEC_KERNEL EIGEN_ALWAYS_INLINE

template <int QN>
using Vec = Eigen::Matrix<double, QN, 1>;
template <int QN>
using VecMap = Eigen::Map<Vec<QN>>;
template <int QN>
using ConstVecMap = Eigen::Map<const Vec<QN>>;
// A column of a row-major block with `M` columns: lambda(., o, m) or a count column.
template <int QN>
using ColumnMap = Eigen::Map<Vec<QN>, 0, Eigen::InnerStride<>>;
template <int QN>
using ConstColumnMap = Eigen::Map<const Vec<QN>, 0, Eigen::InnerStride<>>;
// One observation's |Q| x |Q| block of delta (or of its transpose), row-major.
template <int QN>
using BlockMap = Eigen::Map<const Eigen::Matrix<double, QN, QN, Eigen::RowMajor>>;
template <int QN>
using CountBlockMap = Eigen::Map<Eigen::Matrix<double, QN, QN, Eigen::RowMajor>>;

// Fixed-size views of Controller and AgentCounts blocks (their delta_block / lambda_block, or
// lambda0), so that the kernels see QN at compile time.
// Column m of a |Q| x K row-major block: lambda(., o, m), lambda0(., m) or a count column.
template <int QN, class Block>
MACDEC_KERNEL auto column_map(Block&& b, Eigen::Index m) {
  using Pointer = decltype(b.col(m).data());
  using Map = std::conditional_t<std::is_const_v<std::remove_pointer_t<Pointer>>, ConstColumnMap<QN>, ColumnMap<QN>>;
  return Map(b.col(m).data(), b.rows(), Eigen::InnerStride<>(b.outerStride()));
}
// A whole |Q| x |Q| block (delta(., o, .), its transpose, or its counts); its rows are contiguous.
template <int QN, class Block>
MACDEC_KERNEL auto square_map(Block&& b) {
  using Pointer = decltype(b.data());
  using Map = std::conditional_t<std::is_const_v<std::remove_pointer_t<Pointer>>, BlockMap<QN>, CountBlockMap<QN>>;
  eigen_assert(b.rows() == b.cols() && b.outerStride() == b.cols());
  return Map(b.data(), b.rows(), b.cols());
}

// sum_i x_i and sum_i x_i y_i, left to right (Eigen's sum() and dot() sum in a tree).
template <class X>
MACDEC_KERNEL double seq_sum(const X& x) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) s += x[i];
  return s;
}
template <class X, class Y>
MACDEC_KERNEL double seq_dot(const X& x, const Y& y) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) s += x[i] * y[i];
  return s;
}

// out = B^T x as the sum of the rows of B scaled by x, in row order: out_i = (((0 + x_0 B_0i) +
// x_1 B_1i) + ...). `out` must not alias B or x.
template <int QN, class X, class Out>
MACDEC_KERNEL void rows_times(const BlockMap<QN>& B, const X& x, Out& out) {
  if constexpr (QN == Eigen::Dynamic) {  // plain loops: cheaper than Eigen's run-time-sized ones here
    const Eigen::Index n = B.rows();
    double* o = out.data();
    const double* b = B.data();
    for (Eigen::Index i = 0; i < n; ++i) o[i] = 0.0;
    for (Eigen::Index q = 0; q < n; ++q) {
      const double xq = x[q];
      const double* row = b + q * n;
      for (Eigen::Index i = 0; i < n; ++i) o[i] += xq * row[i];
    }
  } else {
    out.setZero();
    for (Eigen::Index q = 0; q < B.rows(); ++q) out += x[q] * B.row(q).transpose();
  }
}

// The share of S in the element-wise product (lead x) .* y over a normalizer Z, which the
// counts add: (r lead x) .* y with r = S / Z, or ((lead x) .* y / Z) S when r overflows
// (Z subnormal). The one place the counts are scaled.
struct Share {
  double S, Z, r;
  bool safe;
  MACDEC_KERNEL Share(double S_, double Z_) : S(S_), Z(Z_), r(S_ / Z_), safe(std::isfinite(r)) {}
  template <class Out, class X, class Y>
  MACDEC_KERNEL void into(Out&& out, double lead, const X& x, const Y& y) const {
    if (safe)
      out = ((r * lead) * x).cwiseProduct(y);
    else
      out = (((lead * x).cwiseProduct(y)) / Z) * S;
  }
  // out += the share, in one pass (the same sums as into() followed by out += g).
  template <class Out, class X, class Y>
  MACDEC_KERNEL void add_to(Out&& out, double lead, const X& x, const Y& y) const {
    if (safe)
      out += ((r * lead) * x).cwiseProduct(y);
    else
      out += (((lead * x).cwiseProduct(y)) / Z) * S;
  }
};

// alphahat_j *= 1 / s, or /= s when 1 / s overflows (s subnormal).
template <class A>
MACDEC_KERNEL void normalize_by(A& a, double s) {
  const double inv = 1.0 / s;
  if (std::isfinite(inv))
    a *= inv;
  else
    a /= s;
}

}  // namespace learning::detail
