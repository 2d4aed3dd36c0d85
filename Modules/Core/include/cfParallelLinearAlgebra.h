#ifndef cfParallelLinearAlgebra_h
#define cfParallelLinearAlgebra_h

// The big dense products of model building and face prediction on ITK's thread pool, split so that the result
// does not depend on the number of threads: each output tile is computed by one task, with blocks of a fixed size.

#include "cfParallelFor.h"

#include "itkMultiThreaderBase.h"

#include <Eigen/Core>

#include <algorithm>
#include <vector>

namespace cf
{
/** G = XᵀX (n×n) for a d×n matrix, by tiles of the lower triangle. \ingroup CranioFaceCore */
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

/** Y = X·W (d×k) by blocks of rows. \ingroup CranioFaceCore */
inline Eigen::MatrixXd
MultiplyByRowBlocks(const Eigen::Ref<const Eigen::MatrixXd> & X, const Eigen::Ref<const Eigen::MatrixXd> & W)
{
  Eigen::MatrixXd Y(X.rows(), W.cols());
  ParallelForChunks(X.rows(), 2048, 0, [&](Eigen::Index r0, Eigen::Index end) {
    const Eigen::Index nr = end - r0;
    Y.middleRows(r0, nr).noalias() = X.middleRows(r0, nr) * W;
  });
  return Y;
}

/** Y += X·W by blocks of rows, without a temporary of Y's size. \ingroup CranioFaceCore */
inline void
MultiplyAddByRowBlocks(Eigen::Ref<Eigen::MatrixXd> Y, const Eigen::Ref<const Eigen::MatrixXd> & X,
                       const Eigen::Ref<const Eigen::MatrixXd> & W)
{
  ParallelForChunks(X.rows(), 2048, 0, [&](Eigen::Index r0, Eigen::Index end) {
    const Eigen::Index nr = end - r0;
    Y.middleRows(r0, nr).noalias() += X.middleRows(r0, nr) * W;
  });
}

/** Column mean of a d×n matrix and the centred copy, by blocks of rows (each row's sum runs over the columns
 * in order, so the result does not depend on the thread count). \ingroup CranioFaceCore */
inline void
CenterColumns(const Eigen::Ref<const Eigen::MatrixXd> & X, Eigen::VectorXd & mean, Eigen::MatrixXd & X0)
{
  const Eigen::Index d = X.rows(), n = X.cols();
  mean.resize(d);
  X0.resize(d, n);
  ParallelForChunks(d, 4096, 0, [&](Eigen::Index r0, Eigen::Index end) {
    const Eigen::Index nr = end - r0;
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
  });
}

} // namespace cf

#endif
