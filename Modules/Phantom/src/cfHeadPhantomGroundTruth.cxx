#include "cfHeadPhantomGroundTruth.h"

#include "cfDirectedEdgeMap.h"
#include "cfMacro.h"
#include "cfParallelFor.h"
#include "cfMeshMeasures.h"
#include "cfPhantomMath.h"
#include "cfVTKMeshBridge.h"

#include "itkMultiThreaderBase.h"

#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataConnectivityFilter.h>
#include <vtkQuadricDecimation.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include "itksys/SystemTools.hxx"

#include <cstdio>
#include <cstdlib>

#include <algorithm>
#include <functional>
#include <array>
#include <map>
#include <limits>

namespace cf
{
using namespace phantom;
using Field = std::function<double(const Vec3 &)>;
using IndexType = TriangleMesh::IndexType;

const char *
HeadPhantomFaceRegionName(int region)
{
  static const char * names[NumberOfFaceRegions] = { "other", "forehead", "eyes", "nose",    "cheeks",
                                                     "lips",  "chin",     "jaw",  "boundary" };
  return region >= 0 && region < NumberOfFaceRegions ? names[region] : "unknown";
}

namespace
{
Vec3
Gradient(const Field & f, const Vec3 & x, double e = 0.02)
{
  Vec3 g;
  for (int k = 0; k < 3; ++k)
  {
    Vec3 a = x, b = x;
    a[k] += e;
    b[k] -= e;
    g[k] = (f(a) - f(b)) / (2.0 * e);
  }
  return g;
}

Vec3
ProjectOnto(const Field & f, Vec3 x)
{
  for (int it = 0; it < 5; ++it)
  {
    const double v = f(x);
    if (std::abs(v) < 1e-6)
    {
      break;
    }
    Vec3 g;
    for (int k = 0; k < 3; ++k)
    {
      Vec3 a = x;
      a[k] += 0.01;
      g[k] = (f(a) - v) / 0.01;
    }
    const double g2 = g.squaredNorm();
    if (g2 < 1e-12)
    {
      break;
    }
    Vec3         step = v * g / g2;
    const double n = step.norm();
    if (n > 1.0)
    {
      step *= 1.0 / n;
    }
    x -= step;
  }
  return x;
}

void
ProjectMesh(TriangleMesh & mesh, const Field & f)
{
  auto & p = mesh.GetPoints();
  cf::ParallelFor(
    p.rows(),
    [&](IndexType i) {
      const Vec3 x = ProjectOnto(f, Vec3(p.row(i).transpose()));
      p.row(i) = x.transpose();
    },
    256);
  mesh.Modified();
}

// Projects a decimated mesh onto the field's surface. On a curved, thin surface (the real skull's arches, orbital
// rims and temporal lines) the projection can fold a triangle over its neighbours: it then faces inward and pairs
// with the inner surfaces of a CT under the registration's normal rule (the real cranium template had some, one on
// the vault: Documentation/RealHead.md). The vertices of each fold are moved half-way to their neighbours' centroid
// and projected again, up to 20 times; the mesh with the fewest folds is kept.
void
ProjectAndUnfold(TriangleMesh & mesh, const Field & f)
{
  auto &                              p = mesh.GetPoints();
  const auto &                        t = mesh.GetTriangles();
  std::vector<std::vector<IndexType>> neighbours(static_cast<size_t>(p.rows()));
  for (IndexType i = 0; i < t.rows(); ++i)
  {
    for (int k = 0; k < 3; ++k)
    {
      neighbours[static_cast<size_t>(t(i, k))].push_back(t(i, (k + 1) % 3));
      neighbours[static_cast<size_t>(t(i, k))].push_back(t(i, (k + 2) % 3));
    }
  }
  // A fold faces against its edge neighbours (the sum of their normals). The two sides of a zero-thickness wall share
  // no edge.
  const DirectedEdgeMap                 edges(t);
  std::vector<std::array<IndexType, 3>> across(static_cast<size_t>(t.rows()));
  for (IndexType i = 0; i < t.rows(); ++i)
  {
    for (int k = 0; k < 3; ++k)
    {
      across[static_cast<size_t>(i)][static_cast<size_t>(k)] = edges.Holder(t(i, (k + 1) % 3), t(i, k));
    }
  }
  ProjectMesh(mesh, f);
  const auto folded = [&mesh, &t, &across]() {
    const auto             tn = ComputeTriangleNormals(mesh);
    std::vector<IndexType> list;
    for (IndexType i = 0; i < t.rows(); ++i)
    {
      Eigen::RowVector3d m = Eigen::RowVector3d::Zero();
      for (const IndexType j : across[static_cast<size_t>(i)])
      {
        if (j >= 0)
        {
          m += tn.row(j);
        }
      }
      if (tn.row(i).dot(m) < 0)
      {
        list.push_back(i);
      }
    }
    return list;
  };
  std::vector<IndexType>       folds = folded();
  TriangleMesh::PointArrayType best = p;
  size_t                       fewest = folds.size();
  for (int it = 0; it < 20 && !folds.empty(); ++it)
  {
    const TriangleMesh::PointArrayType before = p;
    std::vector<char>                  moved(static_cast<size_t>(p.rows()), 0);
    for (const IndexType i : folds)
    {
      for (int k = 0; k < 3; ++k)
      {
        const IndexType v = t(i, k);
        if (moved[static_cast<size_t>(v)])
        {
          continue;
        }
        moved[static_cast<size_t>(v)] = 1;
        Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
        for (const IndexType n : neighbours[static_cast<size_t>(v)])
        {
          c += before.row(n);
        }
        c /= static_cast<double>(neighbours[static_cast<size_t>(v)].size());
        p.row(v) = ProjectOnto(f, Vec3((0.5 * (c + before.row(v))).transpose())).transpose();
      }
    }
    mesh.Modified();
    folds = folded();
    if (folds.size() < fewest)
    {
      fewest = folds.size();
      best = p;
    }
  }
  p = best; // a relaxation that made things worse is not kept
  mesh.Modified();
}

// Triangles wound so that normals point along the field gradient (outward).
void
Orient(TriangleMesh & mesh, const Field & f)
{
  const auto & p = mesh.GetPoints();
  auto &       t = mesh.GetTriangles();
  const auto   n = ComputeTriangleNormals(mesh);
  int          agree = 0, total = 0;
  for (IndexType i = 0; i < t.rows(); i += std::max<IndexType>(1, t.rows() / 500))
  {
    const Vec3 c = (p.row(t(i, 0)) + p.row(t(i, 1)) + p.row(t(i, 2))).transpose() / 3.0;
    agree += Gradient(f, c, 0.1).dot(n.row(i).transpose()) > 0.0 ? 1 : 0;
    ++total;
  }
  if (2 * agree < total)
  {
    t.col(1).swap(t.col(2));
    mesh.Modified();
  }
}

TriangleMesh::Pointer
Extract(const Field & f, const std::array<double, 6> & b, double h)
{
  const int nx = static_cast<int>(std::ceil((b[3] - b[0]) / h)) + 1;
  const int ny = static_cast<int>(std::ceil((b[4] - b[1]) / h)) + 1;
  const int nz = static_cast<int>(std::ceil((b[5] - b[2]) / h)) + 1;
  auto      image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(nx, ny, nz);
  image->SetOrigin(b[0], b[1], b[2]);
  image->SetSpacing(h, h, h);
  auto values = vtkSmartPointer<vtkFloatArray>::New();
  values->SetNumberOfValues(static_cast<vtkIdType>(nx) * ny * nz);
  float * v = values->GetPointer(0);
  itk::MultiThreaderBase::New()->ParallelizeArray(
    0,
    static_cast<itk::SizeValueType>(nz),
    [&](itk::SizeValueType k) {
      for (int j = 0; j < ny; ++j)
      {
        for (int i = 0; i < nx; ++i)
        {
          const Vec3 x(b[0] + i * h, b[1] + j * h, b[2] + static_cast<double>(k) * h);
          v[i + static_cast<size_t>(nx) * (j + static_cast<size_t>(ny) * k)] = static_cast<float>(f(x));
        }
      }
    },
    nullptr);
  image->GetPointData()->SetScalars(values);
  auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
  fe->SetInputData(image);
  fe->SetValue(0, 0.0);
  fe->ComputeNormalsOff();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOff();
  auto cc = vtkSmartPointer<vtkPolyDataConnectivityFilter>::New();
  cc->SetInputConnection(fe->GetOutputPort());
  cc->SetExtractionModeToLargestRegion();
  cc->Update();
  auto compact = vtkSmartPointer<vtkPolyData>::New();
  compact->DeepCopy(cc->GetOutput());
  // The connectivity filter keeps unused points; drop them.
  auto mesh = WithoutUnusedPoints(*PolyDataToTriangleMesh(compact));
  Orient(*mesh, f);
  ProjectMesh(*mesh, f);
  return mesh;
}

// Quadric decimation leaves a few slivers (a vertex almost on the opposite edge, e.g. 0.03 mm off a 4 mm
// edge): their normal is ill-defined and reverses under any small deformation. Each is removed by flipping
// its longest edge when both new triangles are better shaped and face the same way.
void
FlipSlivers(TriangleMesh & mesh)
{
  auto &       t = mesh.GetTriangles();
  const auto & p = mesh.GetPoints();
  const auto   height = [&p](IndexType a, IndexType b, IndexType c, Eigen::RowVector3d * normal) {
    const Eigen::RowVector3d n = (p.row(b) - p.row(a)).cross(p.row(c) - p.row(a));
    const double             longest =
      std::max({ (p.row(b) - p.row(a)).norm(), (p.row(c) - p.row(b)).norm(), (p.row(a) - p.row(c)).norm() });
    if (normal)
    {
      *normal = n;
    }
    return longest > 0.0 ? n.norm() / (longest * longest) : 0.0; // height over longest edge, halved
  };
  DirectedEdgeMap edges(t);
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    if (height(t(f, 0), t(f, 1), t(f, 2), nullptr) > 0.02)
    {
      continue;
    }
    // Longest edge a -> b, opposite vertex c.
    int    k = 0;
    double best = -1.0;
    for (int j = 0; j < 3; ++j)
    {
      const double l = (p.row(t(f, j)) - p.row(t(f, (j + 1) % 3))).norm();
      if (l > best)
      {
        best = l;
        k = j;
      }
    }
    const IndexType a = t(f, k), b = t(f, (k + 1) % 3), c = t(f, (k + 2) % 3);
    IndexType       g = -1, d = -1;
    if (!edges.FlipCandidate(t, f, k, g, d))
    {
      continue;
    }
    Eigen::RowVector3d n0, n1, nf, ng;
    const double       h0 = height(c, a, d, &n0), h1 = height(c, d, b, &n1);
    const double       hg = height(t(g, 0), t(g, 1), t(g, 2), &ng);
    height(a, b, c, &nf);
    const Eigen::RowVector3d n = (nf + ng).normalized();
    if (std::min(h0, h1) <= std::min(hg, 0.02) || n0.dot(n) <= 0.0 || n1.dot(n) <= 0.0)
    {
      continue;
    }
    edges.Flip(t, f, k, g, d);
  }
  mesh.Modified();
}

TriangleMesh::Pointer
Decimate(const TriangleMesh & mesh, int targetVertices, const Field & f)
{
  TriangleMesh::Pointer out;
  double                reduction = 1.0 - static_cast<double>(targetVertices) / mesh.GetNumberOfPoints();
  const auto            inputBoundary = ComputeEdgeTopology(mesh).BoundaryEdges;
  TriangleMesh::Pointer best;
  for (int attempt = 0; attempt < 8; ++attempt)
  {
    auto q = vtkSmartPointer<vtkQuadricDecimation>::New();
    q->SetInputData(TriangleMeshToPolyData(mesh));
    q->SetTargetReduction(Clamp(reduction, 0.0, 0.999));
    q->VolumePreservationOn();
    q->Update();
    out = WithoutFinTriangles(WithoutUnusedPoints(*PolyDataToTriangleMesh(q->GetOutput())));
    const double ratio = static_cast<double>(out->GetNumberOfPoints()) / targetVertices;
    const auto   topo = ComputeEdgeTopology(*out);
    // Quadric decimation can pinch thin parts into non-manifold edges; another collapse order (a slightly
    // different target) usually avoids it.
    const bool manifold =
      topo.NonManifoldEdges == 0 && topo.InconsistentEdges == 0 && topo.BoundaryEdges <= inputBoundary;
    if (std::abs(ratio - 1.0) < 0.03 && (manifold || !best))
    {
      best = out;
      if (manifold)
      {
        break;
      }
    }
    reduction = std::abs(ratio - 1.0) < 0.03 ? reduction + 0.0007 * (attempt + 1) : 1.0 - (1.0 - reduction) / ratio;
  }
  if (best)
  {
    out = best;
  }
  Orient(*out, f);
  ProjectAndUnfold(*out, f);
  FlipSlivers(*out);
  return out;
}

// Vertex normals smoothed over about `radius` mm: the skin's subject point is searched along them.
void
AddSearchDirections(TriangleMesh & mesh, double radius)
{
  const auto &                 t = mesh.GetTriangles();
  TriangleMesh::PointArrayType n = ComputeVertexNormals(mesh);
  double                       edge = 0.0;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    edge += (mesh.GetPoints().row(t(f, 0)) - mesh.GetPoints().row(t(f, 1))).norm();
  }
  edge /= std::max<IndexType>(1, t.rows());
  const int iterations = static_cast<int>(std::ceil((radius / edge) * (radius / edge)));
  for (int it = 0; it < iterations; ++it)
  {
    TriangleMesh::PointArrayType acc = n;
    for (IndexType f = 0; f < t.rows(); ++f)
    {
      const Eigen::RowVector3d s = n.row(t(f, 0)) + n.row(t(f, 1)) + n.row(t(f, 2));
      for (int k = 0; k < 3; ++k)
      {
        acc.row(t(f, k)) += s;
      }
    }
    n = acc.rowwise().normalized();
  }
  mesh.SetPointData(HeadPhantomCanonicalMeshes::SearchDirectionName, n);
}

IndexType
NearestVertex(const TriangleMesh & mesh, const Vec3 & x)
{
  IndexType best = -1;
  double    bd = std::numeric_limits<double>::infinity();
  for (IndexType i = 0; i < mesh.GetNumberOfPoints(); ++i)
  {
    const double d = (mesh.GetPoints().row(i).transpose() - x).squaredNorm();
    if (d < bd)
    {
      bd = d;
      best = i;
    }
  }
  return best;
}

Vec3
PositionOf(const Landmark & l)
{
  return Vec3(l.Position[0], l.Position[1], l.Position[2]);
}

void
SetPosition(Landmark & l, const Vec3 & x)
{
  l.Position = { { x.x(), x.y(), x.z() } };
}

/** `l` bound to vertex `vertex` of `mesh`, at that vertex. */
Landmark
AtVertex(Landmark l, const TriangleMesh & mesh, IndexType vertex)
{
  l.Vertex = vertex;
  SetPosition(l, mesh.GetPoints().row(vertex).transpose());
  return l;
}

struct LandmarkRule
{
  const char *     Name;
  const char *     Description;
  CraniofacialPart Part;
  bool             Ray; // true: first crossing along Direction from Origin; false: extremal vertex in a box
  Vec3             Direction;
  Vec3             Origin; // ray start, or box low corner
  Vec3             High;   // box high corner
};

std::vector<LandmarkRule>
Rules()
{
  using P = CraniofacialPart;
  std::vector<LandmarkRule> r = {
    { "glabella",
      "most anterior point of the frontal bone between the brows",
      P::Cranium,
      false,
      { 0, -1, 0 },
      { -3, -130, 25 },
      { 3, -60, 50 } },
    { "nasion",
      "deepest point of the fronto-nasal profile",
      P::Cranium,
      false,
      { 0, 1, 0 },
      { -2, -130, 12 },
      { 2, -80, 32 } },
    { "bregma",
      "top of the vault on the midline over the coronal suture",
      P::Cranium,
      true,
      { 0, 0, -1 },
      { 0, -15, 200 },
      {} },
    { "opisthocranion",
      "most posterior point of the vault on the midline",
      P::Cranium,
      false,
      { 0, 1, 0 },
      { -3, 0, -10 },
      { 3, 160, 90 } },
    { "euryon_L",
      "most lateral point of the vault, left",
      P::Cranium,
      false,
      { 1, 0, 0 },
      { 0, -60, 5 },
      { 110, 110, 95 } },
    { "euryon_R",
      "most lateral point of the vault, right",
      P::Cranium,
      false,
      { -1, 0, 0 },
      { -110, -60, 5 },
      { 0, 110, 95 } },
    { "zygion_L",
      "most lateral point of the zygomatic arch, left",
      P::Cranium,
      false,
      { 1, 0, 0 },
      { 0, -65, -20 },
      { 110, 5, 10 } },
    { "zygion_R",
      "most lateral point of the zygomatic arch, right",
      P::Cranium,
      false,
      { -1, 0, 0 },
      { -110, -65, -20 },
      { 0, 5, 10 } },
    { "orbitale_L", "lowest point of the left orbital margin", P::Cranium, true, { 0, 0, -1 }, { 33, -84, 8 }, {} },
    { "orbitale_R", "lowest point of the right orbital margin", P::Cranium, true, { 0, 0, -1 }, { -33, -84, 8 }, {} },
    { "porion_L", "top of the left external acoustic meatus", P::Cranium, true, { 0, 0, 1 }, { 58, 12, -12 }, {} },
    { "porion_R", "top of the right external acoustic meatus", P::Cranium, true, { 0, 0, 1 }, { -58, 12, -12 }, {} },
    { "rhinion", "lower end of the nasal bones", P::Cranium, false, { 0, -1, 0 }, { -3, -130, -8 }, { 3, -80, 0 } },
    { "subspinale",
      "deepest point of the maxilla between spine and prosthion (mid-philtrum level)",
      P::Cranium,
      true,
      { 0, 1, 0 },
      { 0, -130, -45 },
      {} },
    { "prosthion",
      "most anterior point of the upper alveolar process",
      P::Cranium,
      true,
      { 0, 1, 0 },
      { 0, -130, -53 },
      {} },
    { "pogonion",
      "most anterior point of the chin",
      P::Mandible,
      false,
      { 0, -1, 0 },
      { -3, -130, -100 },
      { 3, -60, -78 } },
    { "gnathion",
      "antero-inferior point of the chin",
      P::Mandible,
      true,
      { 0, 0.70710678, 0.70710678 },
      { 0, -140, -152 },
      {} },
    { "menton", "lowest point of the chin", P::Mandible, false, { 0, 0, -1 }, { -3, -110, -130 }, { 3, -60, -80 } },
    { "gonion_L",
      "angle of the mandible, left",
      P::Mandible,
      false,
      { 0.32, 0.5, -0.8 },
      { 20, -40, -110 },
      { 80, 20, -60 } },
    { "gonion_R",
      "angle of the mandible, right",
      P::Mandible,
      false,
      { -0.32, 0.5, -0.8 },
      { -80, -40, -110 },
      { -20, 20, -60 } },
    { "condylion_L", "top of the left condyle", P::Mandible, false, { 0, 0, 1 }, { 35, -15, -30 }, { 70, 15, 0 } },
    { "condylion_R", "top of the right condyle", P::Mandible, false, { 0, 0, 1 }, { -70, -15, -30 }, { -35, 15, 0 } },
    { "glabella_soft", "soft-tissue glabella", P::Face, false, { 0, -1, 0 }, { -3, -150, 25 }, { 3, -80, 50 } },
    { "nasion_soft", "soft-tissue nasion", P::Face, false, { 0, 1, 0 }, { -2, -150, 5 }, { 2, -85, 30 } },
    { "pronasale", "tip of the nose", P::Face, false, { 0, -1, 0 }, { -3, -160, -40 }, { 3, -90, 10 } },
    { "subnasale",
      "junction of columella and upper lip",
      P::Face,
      false,
      { 0, 1, 0 },
      { -1.5, -150, -42 },
      { 1.5, -90, -35 } },
    { "alare_L",
      "most lateral point of the left nasal ala",
      P::Face,
      false,
      { 1, 0, 0 },
      { 0, -150, -40 },
      { 35, -92, -22 } },
    { "alare_R",
      "most lateral point of the right nasal ala",
      P::Face,
      false,
      { -1, 0, 0 },
      { -35, -150, -40 },
      { 0, -92, -22 } },
    { "midphiltrum_soft", "middle of the philtrum", P::Face, false, { 0, -1, 0 }, { -2, -150, -47 }, { 2, -85, -43 } },
    { "labrale_superius",
      "most anterior point of the upper lip",
      P::Face,
      false,
      { 0, -1, 0 },
      { -3, -150, -62 },
      { 3, -85, -50 } },
    { "stomion", "midpoint of the mouth line", P::Face, false, { 0, 1, 0 }, { -2, -150, -68 }, { 2, -90, -62 } },
    { "labrale_inferius",
      "most anterior point of the lower lip",
      P::Face,
      false,
      { 0, -1, 0 },
      { -3, -150, -80 },
      { 3, -85, -67 } },
    { "pogonion_soft", "soft-tissue pogonion", P::Face, false, { 0, -1, 0 }, { -3, -150, -108 }, { 3, -85, -85 } },
    { "gnathion_soft",
      "soft-tissue gnathion",
      P::Face,
      false,
      { 0, -0.70710678, -0.70710678 },
      { -3, -150, -140 },
      { 3, -60, -90 } },
    { "zygion_soft_L",
      "soft tissue over the left zygion",
      P::Face,
      false,
      { 1, 0, 0 },
      { 0, -60, -15 },
      { 130, -10, 8 } },
    { "zygion_soft_R",
      "soft tissue over the right zygion",
      P::Face,
      false,
      { -1, 0, 0 },
      { -130, -60, -15 },
      { 0, -10, 8 } },
  };
  return r;
}

// The bone landmark a soft-tissue landmark lies over ("" for a bone landmark).
std::string
UnderlyingBoneLandmark(const std::string & skin)
{
  static const std::map<std::string, std::string> under = {
    { "glabella_soft", "glabella" },      { "nasion_soft", "nasion" },         { "pronasale", "rhinion" },
    { "subnasale", "subspinale" },        { "alare_L", "subspinale" },         { "alare_R", "subspinale" },
    { "midphiltrum_soft", "subspinale" }, { "labrale_superius", "prosthion" }, { "stomion", "prosthion" },
    { "labrale_inferius", "prosthion" },  { "pogonion_soft", "pogonion" },     { "gnathion_soft", "gnathion" },
    { "zygion_soft_L", "zygion_L" },      { "zygion_soft_R", "zygion_R" },
  };
  const auto it = under.find(skin);
  return it == under.end() ? std::string() : it->second;
}

Vec3
RayCrossing(const Field & f, const Vec3 & origin, const Vec3 & dir)
{
  double t = 0.0, fa = f(origin);
  for (; t < 300.0; t += 0.25)
  {
    const double fb = f(origin + (t + 0.25) * dir);
    if ((fa > 0.0) != (fb > 0.0))
    {
      double lo = t, hi = t + 0.25;
      for (int k = 0; k < 50; ++k)
      {
        const double mid = 0.5 * (lo + hi);
        ((f(origin + mid * dir) > 0.0) == (fa > 0.0) ? lo : hi) = mid;
      }
      return origin + 0.5 * (lo + hi) * dir;
    }
    fa = fb;
  }
  cfThrowMacro("phantom landmark: ray from " << origin.transpose() << " does not meet the surface");
}

int
FaceRegion(const Vec3 & x, double noseHeight)
{
  const double ax = std::abs(x.x());
  int          r = RegionCheeks;
  if (x.z() > 22.0)
  {
    r = RegionForehead;
  }
  if (x.z() < -62.0 && ax > 24.0)
  {
    r = RegionJaw;
  }
  if (x.z() < -80.0 && ax <= 24.0)
  {
    r = RegionChin;
  }
  if ((x.x() / 27.0) * (x.x() / 27.0) + ((x.z() + 64.0) / 15.0) * ((x.z() + 64.0) / 15.0) < 1.0)
  {
    r = RegionLips;
  }
  if (std::hypot(ax - 33.0, x.z() - 7.0) < 17.0 && x.y() < -78.0)
  {
    r = RegionEyes;
  }
  if (noseHeight > 1.0 && x.z() > -44.0 && ax < 26.0)
  {
    r = RegionNose;
  }
  if (x.z() < -108.0)
  {
    r = RegionBoundary;
  }
  return r;
}

// The real head's cervicomental angle (mm, phantom frame): behind kThroat and below kUnderChin is neck.
constexpr double kThroat = -38.0;
constexpr double kUnderChin = -95.0;

bool
InFace(const Vec3 & x)
{
  // The real head's face stops at the angle between the chin and the neck (its skin there folded between subjects).
  const bool neck = HeadAnatomy::Instance().GetKind() == HeadAnatomyKind::Real && x.z() < kUnderChin && x.y() > kThroat;
  return x.y() < -25.0 && x.z() > -118.0 && x.z() < 75.0 && !neck;
}

// The face: the skin triangles in the face mask (largest component), with region labels.
TriangleMesh::Pointer
CutFace(const TriangleMesh & skin, std::vector<IndexType> * faceToSkin)
{
  const auto &           p = skin.GetPoints();
  const auto &           t = skin.GetTriangles();
  std::vector<IndexType> tris;
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    bool in = true;
    for (int k = 0; k < 3 && in; ++k)
    {
      in = InFace(p.row(t(f, k)).transpose());
    }
    if (in)
    {
      tris.push_back(f);
    }
  }
  // ExtractTriangles keeps points in their original order: the map back to the skin is monotone.
  auto              face = ExtractTriangles(skin, tris);
  std::vector<char> used(static_cast<size_t>(skin.GetNumberOfPoints()), 0);
  for (IndexType f : tris)
  {
    for (int k = 0; k < 3; ++k)
    {
      used[static_cast<size_t>(t(f, k))] = 1;
    }
  }
  if (faceToSkin)
  {
    faceToSkin->clear();
    for (size_t i = 0; i < used.size(); ++i)
    {
      if (used[i])
      {
        faceToSkin->push_back(static_cast<IndexType>(i));
      }
    }
  }
  return face;
}

void
LabelRegions(TriangleMesh & mesh, bool isFace)
{
  const auto &                            anatomy = HeadAnatomy::Instance();
  const HeadAnatomy::SoftTissueParameters mean;
  const auto &                            p = mesh.GetPoints();
  TriangleMesh::DataArrayType             labels(p.rows(), 1);
  cf::ParallelFor(
    p.rows(),
    [&](IndexType i) {
      const Vec3 x = p.row(i).transpose();
      if (!InFace(x))
      {
        labels(i, 0) = RegionOther;
        return;
      }
      const double noseHeight = anatomy.Skin(x, mean, false);
      labels(i, 0) = FaceRegion(x, noseHeight);
    },
    256);
  if (isFace)
  {
    // Boundary band: within 10 mm of the face's border.
    const auto                                     topo = mesh.GetTriangles();
    std::map<std::pair<IndexType, IndexType>, int> edges;
    for (IndexType f = 0; f < topo.rows(); ++f)
    {
      for (int k = 0; k < 3; ++k)
      {
        IndexType a = topo(f, k), b = topo(f, (k + 1) % 3);
        if (a > b)
        {
          std::swap(a, b);
        }
        ++edges[{ a, b }];
      }
    }
    std::vector<Vec3> border;
    for (const auto & e : edges)
    {
      if (e.second == 1)
      {
        border.push_back(p.row(e.first.first).transpose());
      }
    }
    cf::ParallelFor(
      p.rows(),
      [&](IndexType i) {
        const Vec3 x = p.row(i).transpose();
        for (const auto & b : border)
        {
          if ((b - x).squaredNorm() < 100.0)
          {
            labels(i, 0) = RegionBoundary;
            return;
          }
        }
      },
      256);
  }
  mesh.SetPointData("region", std::move(labels), true);
}
} // namespace

namespace
{
// Bump when the anatomy or the extraction changes: old cache files are then ignored.
const char * const kCacheVersion = "cfphantom-14";

std::string
CacheFile(const std::string & dir, const char * name)
{
  return dir + "/" + kCacheVersion + "-" + HeadAnatomy::Instance().GetSignature() + "-" + name + ".vtp";
}

TriangleMesh::Pointer
ReadCached(const std::string & file)
{
  if (!itksys::SystemTools::FileExists(file.c_str(), true))
  {
    return nullptr;
  }
  auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  r->SetFileName(file.c_str());
  r->Update();
  if (r->GetErrorCode() != 0 || r->GetOutput()->GetNumberOfPoints() == 0)
  {
    return nullptr;
  }
  return PolyDataToTriangleMesh(r->GetOutput());
}

// Building the canonical meshes takes far longer than loading them (README.md, "Design choices", "Ground truth"), so
// they are cached: in $CRANIOFACE_PHANTOM_CACHE_DIR when set (an empty value disables the cache), otherwise in the
// user's cache folder ($XDG_CACHE_HOME or ~/.cache, then cranioface/phantom).
std::string
CacheDirectory()
{
  if (const char * env = std::getenv("CRANIOFACE_PHANTOM_CACHE_DIR"))
  {
    return env;
  }
  if (const char * xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0')
  {
    return std::string(xdg) + "/cranioface/phantom";
  }
  if (const char * home = std::getenv("HOME"); home != nullptr && *home != '\0')
  {
    return std::string(home) + "/.cache/cranioface/phantom";
  }
  return "";
}

void
WriteCached(const TriangleMesh & mesh, const std::string & file)
{
  // Written under a unique name and renamed: concurrent test processes never see half a file.
  const std::string tmp = file + ".tmp" + std::to_string(Hash(reinterpret_cast<std::uintptr_t>(&mesh), std::rand()));
  auto              w = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
  w->SetInputData(TriangleMeshToPolyData(mesh));
  w->SetFileName(tmp.c_str());
  w->SetDataModeToAppended();
  w->EncodeAppendedDataOff();
  if (w->Write() == 1)
  {
    std::rename(tmp.c_str(), file.c_str());
  }
  else
  {
    std::remove(tmp.c_str());
  }
}
} // namespace

HeadPhantomCanonicalMeshes::HeadPhantomCanonicalMeshes()
{
  const auto &                            a = HeadAnatomy::Instance();
  const HeadAnatomy::SoftTissueParameters mean;
  const Field                             cranium = [&a](const Vec3 & x) { return a.Cranium(x); };
  // The cranium template is the outer surface (what a surface scan of a dry skull shows; a CT's inner table
  // is left to the fit's normal test).
  const Field craniumOuter = [&a](const Vec3 & x) { return a.CraniumOuter(x); };
  const Field mandible = [&a](const Vec3 & x) { return a.Mandible(x); };
  const Field skin = [&a, mean](const Vec3 & x) { return a.Skin(x, mean); };

  const std::string dir = CacheDirectory();
  const char * names[6] = { "cranium", "mandible", "skin", "cranium-template", "mandible-template", "face-template" };
  TriangleMesh::Pointer * slots[6] = { &Cranium, &Mandible, &Skin, &CraniumTemplate, &MandibleTemplate, &FaceTemplate };
  bool                    cached = !dir.empty();
  for (int i = 0; i < 6 && cached; ++i)
  {
    *slots[i] = ReadCached(CacheFile(dir, names[i]));
    cached = slots[i]->IsNotNull();
  }
  if (!cached)
  {
    Cranium = Extract(cranium, HeadAnatomy::CraniumBounds(), CraniumSpacing);
    Mandible = Extract(mandible, HeadAnatomy::MandibleBounds(), CraniumSpacing);
    Skin = Extract(skin, HeadAnatomy::SkinBounds(), SkinSpacing);
    LabelRegions(*Skin, false);

    // Templates: decimations of coarser extractions (same surfaces, a quarter of the decimation work).
    // The real skull has thin parts (arches, orbital rims) that quadric decimation pinches into non-manifold
    // edges: its template is decimated from a coarser extraction of a surface `thicken` outside the bone, then
    // projected onto the bone (Documentation/RealHead.md).
    const bool   real = a.GetKind() == HeadAnatomyKind::Real;
    const double thicken = real ? 1.0 : 0.0;
    const Field  outside = [&a, thicken](const Vec3 & x) { return a.CraniumOuter(x) - thicken; };
    CraniumTemplate = Decimate(
      *Extract(outside, HeadAnatomy::CraniumBounds(), real ? 3.0 : 2.0), CraniumTemplateVertices, craniumOuter);
    MandibleTemplate =
      Decimate(*Extract(mandible, HeadAnatomy::MandibleBounds(), 1.5), MandibleTemplateVertices, mandible);
    FaceTemplate =
      Decimate(*CutFace(*Extract(skin, HeadAnatomy::SkinBounds(), 2.0), nullptr), FaceTemplateVertices, skin);
    LabelRegions(*FaceTemplate, true);
    AddSearchDirections(*Skin, 12.0);
    AddSearchDirections(*FaceTemplate, 12.0);
    if (!dir.empty())
    {
      itksys::SystemTools::MakeDirectory(dir); // a cache that cannot be written is simply not used
      for (int i = 0; i < 6; ++i)
      {
        WriteCached(**slots[i], CacheFile(dir, names[i]));
      }
    }
  }

  if (!Skin->HasPointData(SearchDirectionName) || !FaceTemplate->HasPointData(SearchDirectionName))
  {
    AddSearchDirections(*Skin, 12.0);
    AddSearchDirections(*FaceTemplate, 12.0);
  }
  Face = CutFace(*Skin, &FaceToSkin);
  LabelRegions(*Face, true);
  for (const auto & r : Rules())
  {
    Landmark l;
    l.Label = r.Name;
    l.Description = r.Description;
    l.Segment = CraniofacialPartName(r.Part);
    const TriangleMesh & full =
      r.Part == CraniofacialPart::Cranium ? *Cranium : (r.Part == CraniofacialPart::Mandible ? *Mandible : *Skin);
    const TriangleMesh & tmpl = r.Part == CraniofacialPart::Cranium
                                  ? *CraniumTemplate
                                  : (r.Part == CraniofacialPart::Mandible ? *MandibleTemplate : *FaceTemplate);
    // On the real head the data places the landmark (HeadAnatomy::ApproximateLandmark: the bone landmarks by their
    // definitions on the real bone, the face's from headsq's hand landmarks): its nearest vertex. The rules' boxes
    // and rays are the schematic head's: on real anatomy a box's extreme runs to the box's edge (a nasion 10 mm
    // lateral, a subspinale inside the maxilla).
    Vec3 approximate;
    if (a.ApproximateLandmark(r.Name, approximate))
    {
      l.Vertex = NearestVertex(full, approximate);
    }
    else if (r.Ray)
    {
      // A soft-tissue rule moves with the bone landmark beneath it.
      const Vec3    shift = a.LandmarkOffset(UnderlyingBoneLandmark(r.Name));
      const Field & f =
        r.Part == CraniofacialPart::Cranium ? cranium : (r.Part == CraniofacialPart::Mandible ? mandible : skin);
      l.Vertex = NearestVertex(full, RayCrossing(f, r.Origin + shift, r.Direction.normalized()));
    }
    else
    {
      const Vec3 shift = a.LandmarkOffset(UnderlyingBoneLandmark(r.Name));
      const Vec3 origin = r.Origin + shift, high = r.High + shift;
      double     best = -std::numeric_limits<double>::infinity();
      for (IndexType i = 0; i < full.GetNumberOfPoints(); ++i)
      {
        const Vec3 x = full.GetPoints().row(i).transpose();
        if ((x.array() >= origin.array()).all() && (x.array() <= high.array()).all() && x.dot(r.Direction) > best)
        {
          best = x.dot(r.Direction);
          l.Vertex = i;
        }
      }
      if (l.Vertex < 0)
      {
        cfThrowMacro("phantom landmark " << r.Name << ": no vertex in its search box");
      }
    }
    Landmarks.push_back(AtVertex(l, full, l.Vertex));
    TemplateLandmarks.push_back(AtVertex(l, tmpl, NearestVertex(tmpl, PositionOf(Landmarks.back()))));
  }
}

const HeadPhantomCanonicalMeshes &
HeadPhantomCanonicalMeshes::Get()
{
  static const HeadPhantomCanonicalMeshes meshes;
  return meshes;
}


namespace
{
TriangleMesh::Pointer
MapMesh(const TriangleMesh & canonical, const std::function<Vec3(const Vec3 &)> & map)
{
  auto out = TriangleMesh::New();
  out->DeepCopy(&canonical);
  auto & p = out->GetPoints();
  cf::ParallelFor(
    p.rows(), [&](IndexType i) { p.row(i) = map(Vec3(p.row(i).transpose())).transpose(); }, 256);
  out->Modified();
  return out;
}

TriangleMesh::Pointer
MapSkinMesh(const TriangleMesh & canonical, const HeadPhantomSubject & subject)
{
  auto out = TriangleMesh::New();
  out->DeepCopy(&canonical);
  auto &       p = out->GetPoints();
  const auto & n = canonical.GetPointData(HeadPhantomCanonicalMeshes::SearchDirectionName);
  cf::ParallelFor(
    p.rows(),
    [&](IndexType i) {
      p.row(i) = subject.MapSkin(Vec3(p.row(i).transpose()), Vec3(n.row(i).transpose())).transpose();
    },
    256);
  out->Modified();
  return out;
}

// Closest point on triangle (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3
ClosestOnTriangle(const Vec3 & p, const Vec3 & a, const Vec3 & b, const Vec3 & c)
{
  const Vec3   ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0)
    return a;
  const Vec3   bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3)
    return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
    return a + ab * (d1 / (d1 - d3));
  const Vec3   cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6)
    return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
    return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}
} // namespace

double
PointToMeshDistance(const Vec3 & p, const TriangleMesh & mesh)
{
  const auto & v = mesh.GetPoints();
  const auto & t = mesh.GetTriangles();
  double       best = std::numeric_limits<double>::infinity();
  for (IndexType f = 0; f < t.rows(); ++f)
  {
    const Vec3 a = v.row(t(f, 0)).transpose();
    // Cheap reject: a triangle whose first vertex is farther than best + 20 mm (triangle size) cannot win.
    if ((a - p).squaredNorm() > (std::sqrt(best) + 20.0) * (std::sqrt(best) + 20.0) && std::isfinite(best))
    {
      continue;
    }
    const Vec3   q = ClosestOnTriangle(p, a, v.row(t(f, 1)).transpose(), v.row(t(f, 2)).transpose());
    const double d = (q - p).squaredNorm();
    best = std::min(best, d);
  }
  return std::sqrt(best);
}

TriangleMesh::PointArrayType
MapFaceTemplate(const HeadPhantomSubject & subject)
{
  const auto & c = HeadPhantomCanonicalMeshes::Get();
  return MapSkinMesh(*c.FaceTemplate, subject)->GetPoints();
}

const Landmark &
HeadPhantomGroundTruth::GetLandmark(const std::string & name) const
{
  for (const auto & l : Landmarks)
  {
    if (l.Label == name)
    {
      return l;
    }
  }
  cfThrowMacro("phantom landmark '" << name << "': unknown name");
}

HeadPhantomGroundTruth
HeadPhantomGroundTruth::Compute(const HeadPhantomSubject & subject, bool fullResolution)
{
  const auto &           c = HeadPhantomCanonicalMeshes::Get();
  HeadPhantomGroundTruth gt;
  const auto             mapCranium = [&subject](const Vec3 & x) { return subject.Map(x); };
  const auto             mapMandible = [&subject](const Vec3 & x) { return subject.MapMandible(x); };
  gt.CraniumTemplate = MapMesh(*c.CraniumTemplate, mapCranium);
  gt.MandibleTemplate = MapMesh(*c.MandibleTemplate, mapMandible);
  gt.FaceTemplate = MapSkinMesh(*c.FaceTemplate, subject);
  if (fullResolution)
  {
    gt.Cranium = MapMesh(*c.Cranium, mapCranium);
    gt.Mandible = MapMesh(*c.Mandible, mapMandible);
    gt.Skin = MapSkinMesh(*c.Skin, subject);
    gt.Face = TriangleMesh::New();
    gt.Face->DeepCopy(c.Face);
    auto & fp = gt.Face->GetPoints();
    for (IndexType i = 0; i < fp.rows(); ++i)
    {
      fp.row(i) = gt.Skin->GetPoints().row(c.FaceToSkin[static_cast<size_t>(i)]);
    }
    gt.Face->Modified();
  }
  const auto & skinDirections = c.Skin->GetPointData(HeadPhantomCanonicalMeshes::SearchDirectionName);
  for (auto l : c.Landmarks)
  {
    const CraniofacialPart part = CraniofacialPartFromName(l.Segment);
    const Vec3             x = PositionOf(l);
    SetPosition(l,
                part == CraniofacialPart::Cranium
                  ? subject.Map(x)
                  : (part == CraniofacialPart::Mandible
                       ? subject.MapMandible(x)
                       : subject.MapSkin(x, Vec3(skinDirections.row(l.Vertex).transpose()))));
    gt.Landmarks.push_back(l);
  }
  const TriangleMesh * templates[NumberOfCraniofacialParts] = { gt.CraniumTemplate,
                                                                gt.MandibleTemplate,
                                                                gt.FaceTemplate };
  for (const auto & l : c.TemplateLandmarks)
  {
    const auto part = static_cast<unsigned int>(CraniofacialPartFromName(l.Segment));
    gt.TemplateLandmarks.push_back(AtVertex(l, *templates[part], l.Vertex));
  }

  // Measures.
  const TriangleMesh & cranium = fullResolution ? *gt.Cranium : *gt.CraniumTemplate;
  const TriangleMesh & skinMesh = fullResolution ? *gt.Face : *gt.FaceTemplate;
  const auto &         cp = cranium.GetPoints();
  const Vec3           g = PositionOf(gt.GetLandmark("glabella"));
  const Vec3           s = subject.GetScale();
  double               length = 0.0, xmin = 1e9, xmax = -1e9, zmin = 1e9, zmax = -1e9;
  for (IndexType i = 0; i < cp.rows(); ++i)
  {
    const Vec3 x = cp.row(i).transpose();
    if (std::abs(x.x() - g.x()) < 5.0 && x.y() > 0.0)
    {
      length = std::max(length, (x - g).norm());
    }
    if (x.z() > 5.0 * s.z() && x.y() > -60.0 * s.y() && x.y() < 90.0 * s.y())
    {
      xmin = std::min(xmin, x.x());
      xmax = std::max(xmax, x.x());
    }
    if (x.z() > -20.0 * s.z() && x.z() < 10.0 * s.z() && x.y() > -65.0 * s.y() && x.y() < 5.0 * s.y())
    {
      zmin = std::min(zmin, x.x());
      zmax = std::max(zmax, x.x());
    }
  }
  auto L = [&gt](const char * n) { return PositionOf(gt.GetLandmark(n)); };
  gt.Measures["maximumCranialLength"] = length;
  gt.Measures["maximumCranialBreadth"] = xmax - xmin;
  gt.Measures["bizygomaticBreadth"] = zmax - zmin;
  gt.Measures["morphologicalFaceHeight"] = (L("nasion") - L("gnathion")).norm();
  gt.Measures["bigonialBreadth"] = (L("gonion_L") - L("gonion_R")).norm();
  gt.Measures["depthGlabella"] = PointToMeshDistance(L("glabella"), skinMesh);
  gt.Measures["depthNasion"] = PointToMeshDistance(L("nasion"), skinMesh);
  gt.Measures["depthMidPhiltrum"] = PointToMeshDistance(L("subspinale"), skinMesh);
  gt.Measures["depthPogonion"] = PointToMeshDistance(L("pogonion"), skinMesh);
  gt.Measures["depthMenton"] = PointToMeshDistance(L("menton"), skinMesh);
  gt.Measures["depthZygion"] =
    0.5 * (PointToMeshDistance(L("zygion_L"), skinMesh) + PointToMeshDistance(L("zygion_R"), skinMesh));
  gt.Measures["depthRhinion"] = PointToMeshDistance(L("rhinion"), skinMesh);
  gt.Measures["depthUpperLip"] = PointToMeshDistance(L("prosthion"), skinMesh);
  gt.Measures["depthInfraorbital"] =
    0.5 * (PointToMeshDistance(L("orbitale_L"), skinMesh) + PointToMeshDistance(L("orbitale_R"), skinMesh));
  gt.Measures["mouthOpeningDegrees"] = subject.GetMouthOpeningDegrees();
  return gt;
}

void
HeadPhantomGroundTruth::ApplyPose(const HeadPhantomScannerPose & pose)
{
  if (pose.IsIdentity())
  {
    return;
  }
  const Eigen::Matrix3d R = pose.Rotation();
  const Vec3            t = pose.Translation;
  for (TriangleMesh * mesh : { Cranium.GetPointer(),
                               Mandible.GetPointer(),
                               Skin.GetPointer(),
                               Face.GetPointer(),
                               CraniumTemplate.GetPointer(),
                               MandibleTemplate.GetPointer(),
                               FaceTemplate.GetPointer() })
  {
    if (mesh == nullptr)
    {
      continue;
    }
    auto & points = mesh->GetPoints();
    for (IndexType i = 0; i < points.rows(); ++i)
    {
      points.row(i) = (R * points.row(i).transpose() + t).transpose();
    }
    if (mesh->HasPointData(HeadPhantomCanonicalMeshes::SearchDirectionName))
    {
      TriangleMesh::DataArrayType d = mesh->GetPointData(HeadPhantomCanonicalMeshes::SearchDirectionName);
      for (IndexType i = 0; i < d.rows(); ++i)
      {
        d.row(i) = (R * d.row(i).transpose()).transpose();
      }
      mesh->SetPointData(HeadPhantomCanonicalMeshes::SearchDirectionName, d);
    }
    mesh->Modified();
  }
  for (LandmarkList * list : { &Landmarks, &TemplateLandmarks })
  {
    for (auto & l : *list)
    {
      SetPosition(l, R * PositionOf(l) + t);
    }
  }
}
} // namespace cf
