#include "cfShapeModelTestData.h"

#include "cfPCAShapeModelEstimator.h"

#include <cmath>

namespace cf
{
namespace test
{
TriangleMesh::Pointer
MakeSpherePatch(int nu, int nv, double radius, const Eigen::Vector3d & center, double lat0, double lat1, double lon0,
                double lon1)
{
  TriangleMesh::PointArrayType P(nu * nv, 3);
  TriangleMesh::DataArrayType  region(nu * nv, 1);
  const bool                   closedLongitude = std::abs(lon1 - lon0 - 6.283185307179586) < 1e-9;
  for (int i = 0; i < nu; ++i)
  {
    const double lat = lat0 + (lat1 - lat0) * i / (nu - 1);
    for (int j = 0; j < nv; ++j)
    {
      const double lon = lon0 + (lon1 - lon0) * j / (closedLongitude ? nv : nv - 1);
      const int    k = i * nv + j;
      P.row(k) << center[0] + radius * std::cos(lat) * std::cos(lon),
        center[1] + radius * std::cos(lat) * std::sin(lon), center[2] + radius * std::sin(lat);
      region(k, 0) = std::min(2, 3 * i / nu);
    }
  }
  std::vector<std::array<std::int64_t, 3>> tris;
  for (int i = 0; i + 1 < nu; ++i)
  {
    for (int j = 0; j < (closedLongitude ? nv : nv - 1); ++j)
    {
      const int j1 = (j + 1) % nv;
      const int a = i * nv + j, b = i * nv + j1, c = (i + 1) * nv + j, d = (i + 1) * nv + j1;
      tris.push_back({ a, b, d });
      tris.push_back({ a, d, c });
    }
  }
  TriangleMesh::TriangleArrayType T(static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f)
  {
    T.row(static_cast<Eigen::Index>(f)) << tris[f][0], tris[f][1], tris[f][2];
  }
  auto mesh = TriangleMesh::New();
  mesh->SetPoints(P);
  mesh->SetTriangles(T);
  mesh->SetPointData(ShapeRepresenter::RegionArrayName, region, true);
  return mesh;
}

ShapeRepresenter::Pointer
MakeCraniofacialRepresenter(int r)
{
  auto rep = ShapeRepresenter::New();
  rep->AddSegment("cranium", MakeSpherePatch(r, 2 * r, 80.0, Eigen::Vector3d(0, 0, 20), -0.3, 1.4));
  rep->AddSegment("mandible",
                  MakeSpherePatch(std::max(3, r / 2), r, 45.0, Eigen::Vector3d(0, 30, -50), -0.6, 0.2, -2.4, -0.7));
  rep->AddSegment("face", MakeSpherePatch(r, r, 95.0, Eigen::Vector3d(0, 0, 0), -0.9, 0.5, -2.2, -0.9));
  return rep;
}

Eigen::VectorXd
GaussianShapeModel::Draw(std::mt19937_64 & generator) const
{
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd                  z(W.cols());
  for (Eigen::Index j = 0; j < z.size(); ++j)
  {
    z[j] = normal(generator);
  }
  Eigen::VectorXd x = Mean + W * z;
  for (Eigen::Index i = 0; i < x.size(); ++i)
  {
    x[i] += NoiseSD * normal(generator);
  }
  return x;
}

ShapeSampleSet::Pointer
GaussianShapeModel::DrawSamples(int n, std::mt19937_64 & generator) const
{
  auto samples = ShapeSampleSet::New();
  samples->SetRepresenter(Representer);
  for (int i = 0; i < n; ++i)
  {
    samples->AddSubjectVector("subject" + std::to_string(i), this->Draw(generator));
  }
  return samples;
}

GaussianShapeModel
MakeGaussianShapeModel(const ShapeRepresenter * representer, int q, double noiseSD, unsigned seed)
{
  GaussianShapeModel model;
  model.Representer = ShapeRepresenter::Pointer(const_cast<ShapeRepresenter *>(representer));
  model.NoiseSD = noiseSD;
  const Eigen::Index p = representer->GetNumberOfPoints();
  model.Mean.resize(3 * p);
  for (unsigned s = 0; s < representer->GetNumberOfSegments(); ++s)
  {
    const auto & P = representer->GetSegmentMesh(s)->GetPoints();
    const auto   o = representer->GetSegmentPointOffset(s);
    for (Eigen::Index i = 0; i < P.rows(); ++i)
    {
      model.Mean.segment<3>(3 * (o + i)) = P.row(i).transpose();
    }
  }
  // Each factor is a smooth displacement field: a random affine-plus-sinusoid function of position, scaled so
  // that factor j has standard deviation ≈ 6/(j+1) mm.
  std::mt19937_64                        generator(seed);
  std::normal_distribution<double>       normal(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 6.283185307179586);
  model.W.resize(3 * p, q);
  for (int j = 0; j < q; ++j)
  {
    Eigen::Matrix3d A;
    for (int a = 0; a < 9; ++a)
    {
      A.data()[a] = normal(generator);
    }
    Eigen::Vector3d k(normal(generator), normal(generator), normal(generator));
    k *= 0.04 / k.norm() * (1.0 + 0.3 * j);
    const double    ph = phase(generator);
    Eigen::Vector3d amp(normal(generator), normal(generator), normal(generator));
    for (Eigen::Index i = 0; i < p; ++i)
    {
      const Eigen::Vector3d x = model.Mean.segment<3>(3 * i) / 80.0;
      model.W.col(j).segment<3>(3 * i) = A * x + amp * std::sin(k.dot(model.Mean.segment<3>(3 * i)) + ph);
    }
    model.W.col(j) *= (6.0 / (j + 1)) / (model.W.col(j).norm() / std::sqrt(static_cast<double>(3 * p)));
  }
  return model;
}

void
RemoveVaultInHalf(ShapeSampleSet & samples, const std::string & segment, double z)
{
  const ShapeRepresenter *           rep = samples.GetRepresenter();
  const unsigned                     s = rep->RequireSegment(segment);
  Eigen::MatrixXd                    X = samples.GetData();
  ShapeSampleSet::ValidityMatrixType V = samples.GetValidity();
  const auto &                       P = rep->GetSegmentMesh(s)->GetPoints();
  for (Eigen::Index j = 0; j < X.cols(); j += 2)
  {
    for (Eigen::Index i = 0; i < P.rows(); ++i)
    {
      if (P(i, 2) > z)
      {
        V(rep->GetSegmentPointOffset(s) + i, j) = false;
      }
    }
  }
  samples.SetData(X, V, samples.GetSubjectNames());
}

double
RelativeDifference(const Eigen::MatrixXd & a, const Eigen::MatrixXd & b)
{
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

ShapeModel::Pointer
MakeContourModel(int points)
{
  TriangleMesh::PointArrayType    P(points, 3);
  ShapeRepresenter::LineArrayType L(points, 2);
  for (int i = 0; i < points; ++i)
  {
    const double t = 6.283185307179586 * i / points;
    P.row(i) << 30.0 * std::cos(t), 20.0 * std::sin(t), 0.0;
    L.row(i) << i, (i + 1) % points;
  }
  auto contour = TriangleMesh::New();
  contour->SetPoints(P);
  auto rep = ShapeRepresenter::New();
  rep->AddLineSegment("shape", contour, L);
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(3 * points, 2);
  basis(0, 0) = 1.0;
  basis(4, 1) = 1.0;
  auto model = ShapeModel::New();
  model->SetParameters(
    rep, Eigen::Map<const Eigen::VectorXd>(P.data(), 3 * points), basis, Eigen::Vector2d(4.0, 1.0), 0.01);
  return model;
}

ShapeModel::Pointer
BuildModel(const ShapeSampleSet * samples, unsigned modes)
{
  auto estimator = PCAShapeModelEstimator::New();
  estimator->SetInput(samples);
  if (modes > 0)
  {
    estimator->SetModeSelection(PCAShapeModelEstimator::ModeSelectionType::NumberOfModes);
    estimator->SetNumberOfModes(modes);
  }
  else
  {
    estimator->SetRetainedVariance(1.0);
  }
  estimator->Update();
  ShapeModel::Pointer model = estimator->GetOutput();
  model->DisconnectPipeline();
  return model;
}

test::GaussianShapeModel
MakeSkullFaceModel(const ShapeRepresenter * rep, int shared, int skullOnly, int faceOnly, double noise, unsigned seed)
{
  auto         m = test::MakeGaussianShapeModel(rep, shared + skullOnly + faceOnly, noise, seed);
  const auto   f = rep->RequireSegment("face");
  const auto   o = 3 * rep->GetSegmentPointOffset(f), nf = 3 * rep->GetSegmentNumberOfPoints(f);
  const double rows = static_cast<double>(m.W.rows());
  for (int j = 0; j < m.W.cols(); ++j)
  {
    double rms = 4.0;
    if (j >= shared && j < shared + skullOnly)
    {
      m.W.col(j).segment(o, nf).setZero();
      rms = 2.0;
    }
    else if (j >= shared + skullOnly)
    {
      m.W.col(j).head(o).setZero();
      rms = 1.5;
    }
    m.W.col(j) *= rms / (m.W.col(j).norm() / std::sqrt(rows));
  }
  return m;
}
} // namespace test
} // namespace cf
