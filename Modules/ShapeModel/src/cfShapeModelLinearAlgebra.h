#ifndef cfShapeModelLinearAlgebra_h
#define cfShapeModelLinearAlgebra_h

// Private to CranioFaceShapeModel: the two big products of model building, threaded so that the result does
// not depend on the number of threads (each output tile is computed by one task in a fixed order).

#include "itkMultiThreaderBase.h"

#include <Eigen/Core>

#include <algorithm>
#include <vector>

namespace cf
{
namespace detail
{
/** G = XᵀX (n×n) for a d×n matrix, by tiles of the lower triangle. */
inline Eigen::MatrixXd
ComputeGram(const Eigen::Ref<const Eigen::MatrixXd> & X)
{
  const Eigen::Index n = X.cols();
  Eigen::MatrixXd    G(n, n);
  const Eigen::Index tile = std::max<Eigen::Index>(32, std::min<Eigen::Index>(256, (n + 3) / 4));
  const Eigen::Index nt = (n + tile - 1) / tile;
  std::vector<std::pair<Eigen::Index, Eigen::Index>> tiles;
  for (Eigen::Index I = 0; I < nt; ++I)
  {
    for (Eigen::Index J = 0; J <= I; ++J)
    {
      tiles.emplace_back(I, J);
    }
  }
  auto threader = itk::MultiThreaderBase::New();
  threader->ParallelizeArray(
    0,
    tiles.size(),
    [&](itk::SizeValueType t) {
      const Eigen::Index i0 = tiles[t].first * tile, j0 = tiles[t].second * tile;
      const Eigen::Index ni = std::min(tile, n - i0), nj = std::min(tile, n - j0);
      G.block(i0, j0, ni, nj).noalias() = X.middleCols(i0, ni).transpose() * X.middleCols(j0, nj);
    },
    nullptr);
  G.triangularView<Eigen::StrictlyUpper>() = G.transpose();
  return G;
}

/** Y = X·W (d×k) by blocks of rows. */
inline Eigen::MatrixXd
MultiplyByRowBlocks(const Eigen::Ref<const Eigen::MatrixXd> & X, const Eigen::Ref<const Eigen::MatrixXd> & W)
{
  const Eigen::Index d = X.rows();
  Eigen::MatrixXd    Y(d, W.cols());
  const Eigen::Index block = 2048;
  const Eigen::Index nb = (d + block - 1) / block;
  auto               threader = itk::MultiThreaderBase::New();
  threader->ParallelizeArray(
    0,
    static_cast<itk::SizeValueType>(nb),
    [&](itk::SizeValueType b) {
      const Eigen::Index r0 = static_cast<Eigen::Index>(b) * block;
      const Eigen::Index nr = std::min(block, d - r0);
      Y.middleRows(r0, nr).noalias() = X.middleRows(r0, nr) * W;
    },
    nullptr);
  return Y;
}

/** Column mean of a d×n matrix and the centred copy, by blocks of rows (each row's sum runs over the columns
 * in order, so the result does not depend on the thread count). */
inline void
CenterColumns(const Eigen::Ref<const Eigen::MatrixXd> & X, Eigen::VectorXd & mean, Eigen::MatrixXd & X0)
{
  const Eigen::Index d = X.rows(), n = X.cols();
  mean.resize(d);
  X0.resize(d, n);
  const Eigen::Index block = 4096;
  const Eigen::Index nb = (d + block - 1) / block;
  auto               threader = itk::MultiThreaderBase::New();
  threader->ParallelizeArray(
    0,
    static_cast<itk::SizeValueType>(nb),
    [&](itk::SizeValueType b) {
      const Eigen::Index r0 = static_cast<Eigen::Index>(b) * block;
      const Eigen::Index nr = std::min(block, d - r0);
      Eigen::VectorXd    s = Eigen::VectorXd::Zero(nr);
      for (Eigen::Index j = 0; j < n; ++j)
      {
        s += X.col(j).segment(r0, nr);
      }
      s /= static_cast<double>(n);
      mean.segment(r0, nr) = s;
      for (Eigen::Index j = 0; j < n; ++j)
      {
        X0.col(j).segment(r0, nr) = X.col(j).segment(r0, nr) - s;
      }
    },
    nullptr);
}

} // namespace detail
} // namespace cf

#endif
