// Builds the real head's face (Modules/Phantom/data/RealHead/face_distance.nrrd and the "face" section of
// real_head.json) from headsq, a real head CT between the eyebrows and the chin (VTK's data, BSD licence). Run by
// Testing/Tools/RealHead/make_real_head_data.sh after cfMakeRealHeadData.
//
//   cfMakeRealHeadFace headsq.nhdr headsq-face.mrk.json schematic-templates/ real-templates/ data-folder/ [work/]
//
// The steps (Documentation/RealHead.md explains the choices):
//  1. headsq's skin surface (the library's automatic thresholds);
//  2. headsq's hand-placed soft-tissue landmarks that lie over bone (pogonion, gnathion, labrale superius,
//     mid-philtrum, zygia) are paired with the real skull's bone landmarks moved out by the phantom's mean tissue
//     depth; a similarity and a thin-plate spline through the pairs carry headsq's skin onto the real skull: the nose,
//     lips, eyelids and ears of a real face, at the real skull's proportions. (A dense warp from fitting the bone
//     templates onto headsq's bone was tried first: headsq's 3.2 mm voxels lose the nasal bones, and the fit's
//     errors there flattened the nose.)
//  3. the lips and nostrils closed, the cavities behind them filled, the side the tube in headsq's mouth runs on
//     mirrored from the other; the solid becomes a smoothed signed distance grid.
// The phantom replaces headsq's tissue depth at the depth anchors by the published depths (cf::HeadAnatomy), so what
// it keeps of headsq is the shape between the anchors.
#include "cfRealHeadTools.h"

#include "cfCraniofacialSurfacesFilter.h"
#include "cfHeadAnatomy.h"
#include "cfImageIO.h"
#include "cfLandmarkIO.h"
#include "cfMeshIO.h"
#include "cfMeshMeasures.h"
#include "cfTriangleMeshPointLocator.h"
#include "cfVTKImageBridge.h"

#include <itkBinaryBallStructuringElement.h>
#include <itkBinaryMorphologicalClosingImageFilter.h>
#include <itkConnectedComponentImageFilter.h>
#include <itkImageRegionIteratorWithIndex.h>
#include <itkLinearInterpolateImageFunction.h>
#include <itkRelabelComponentImageFilter.h>
#include <itkSmoothingRecursiveGaussianImageFilter.h>
#include <itkThinPlateSplineKernelTransform.h>

#include <vtkFlyingEdges3D.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <set>

namespace
{
using namespace cf::realhead;

constexpr double kProfileHalfWidth = 100.0; // mm: the top cut's height profile spans x in +-this
constexpr double kProfileStep = 4.0;        // mm
constexpr double kBeyondCuts = 10.0;        // mm
constexpr double kBehindEars = 30.0;        // mm behind the line `back` (10 mm behind the ear canals): the ears' backs
constexpr double FaceStep = 0.05;           // mm per int16 step, as the other grids
constexpr double FaceClamp = 20.0;          // mm; beyond, only the sign matters (the depth correction is smaller)
constexpr double MaskSpacing = 0.5;         // mm, voxelisation of the warped skin
constexpr double GridSpacing = 1.0;         // mm, the shipped grid
constexpr double Smoothing = 1.5;           // mm; headsq's 3.2 mm voxels leave terraces on its skin
constexpr double LipClosing = 4.0;          // mm; radius that closes the lips over the tube
constexpr double kTubeSide = 16.0;          // mm from the midline: the tube lies within
constexpr double SplineStiffness = 0.0;     // ITK's kernel-transform regularisation

// headsq's soft-tissue landmarks that lie over a bone landmark of the templates.
const std::map<std::string, std::string> kSoftOverBone{
  { "pogonion", "pogonion_soft" },      { "gnathion", "gnathion_soft" }, { "prosthion", "labrale_superius" },
  { "subspinale", "midphiltrum_soft" }, { "zygion_L", "zygion_soft_L" }, { "zygion_R", "zygion_soft_R" }
};

std::map<std::string, Vec3>
Landmarks(const cf::LandmarkList & l)
{
  std::map<std::string, Vec3> m;
  for (const auto & p : l)
  {
    m[p.Label] = Vec3(p.Position[0], p.Position[1], p.Position[2]);
  }
  return m;
}

using Spline = itk::ThinPlateSplineKernelTransform<double, 3>;

// The boundary loops of a mesh, each as its vertices in order.
std::vector<std::vector<cf::TriangleMesh::IndexType>>
BoundaryLoops(const cf::TriangleMesh & mesh)
{
  using Index = cf::TriangleMesh::IndexType;
  std::map<std::pair<Index, Index>, int> edges; // directed edge -> count of its undirected twin
  const auto &                           t = mesh.GetTriangles();
  for (Eigen::Index f = 0; f < t.rows(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      const Index a = t(f, k), b = t(f, (k + 1) % 3);
      ++edges[{ std::min(a, b), std::max(a, b) }];
    }
  }
  std::multimap<Index, Index> next;
  for (const auto & e : edges)
  {
    if (e.second == 1)
    {
      next.emplace(e.first.first, e.first.second);
      next.emplace(e.first.second, e.first.first);
    }
  }
  std::vector<std::vector<Index>> loops;
  std::set<Index>                 used;
  for (const auto & start : next)
  {
    if (used.count(start.first))
    {
      continue;
    }
    std::vector<Index> loop{ start.first };
    used.insert(start.first);
    Index previous = -1, current = start.first;
    while (true)
    {
      Index step = -1;
      for (auto r = next.equal_range(current); r.first != r.second; ++r.first)
      {
        if (r.first->second != previous && !used.count(r.first->second))
        {
          step = r.first->second;
          break;
        }
      }
      if (step < 0)
      {
        break;
      }
      loop.push_back(step);
      used.insert(step);
      previous = current;
      current = step;
    }
    loops.push_back(loop);
  }
  return loops;
}

// Closes the open skin for voxelisation: small holes by a fan, the long loops (headsq's top and bottom cuts) by a
// vertical wall `wall` mm beyond their extreme height and a lid.
cf::TriangleMesh::Pointer
Closed(const cf::TriangleMesh & mesh, double wall)
{
  using Index = cf::TriangleMesh::IndexType;
  std::vector<Vec3>                 points;
  std::vector<std::array<Index, 3>> triangles;
  for (Eigen::Index i = 0; i < mesh.GetNumberOfPoints(); ++i)
  {
    points.push_back(mesh.GetPoints().row(i).transpose());
  }
  for (Eigen::Index f = 0; f < mesh.GetNumberOfTriangles(); ++f)
  {
    triangles.push_back({ mesh.GetTriangles()(f, 0), mesh.GetTriangles()(f, 1), mesh.GetTriangles()(f, 2) });
  }
  const double middle = 0.5 * (mesh.GetPoints().col(2).minCoeff() + mesh.GetPoints().col(2).maxCoeff());
  for (const auto & loop : BoundaryLoops(mesh))
  {
    const size_t n = loop.size();
    if (n < 3)
    {
      continue;
    }
    std::vector<Index> ring = loop;
    if (n > 40)
    {
      double mean = 0.0, top = -1e9, bottom = 1e9;
      for (const auto i : loop)
      {
        mean += points[static_cast<size_t>(i)].z() / n;
        top = std::max(top, points[static_cast<size_t>(i)].z());
        bottom = std::min(bottom, points[static_cast<size_t>(i)].z());
      }
      const double z = mean > middle ? top + wall : bottom - wall;
      ring.clear();
      for (const auto i : loop)
      {
        Vec3 p = points[static_cast<size_t>(i)];
        p.z() = z;
        ring.push_back(static_cast<Index>(points.size()));
        points.push_back(p);
      }
      for (size_t k = 0; k < n; ++k)
      {
        const Index a = loop[k], b = loop[(k + 1) % n], c = ring[(k + 1) % n], d = ring[k];
        triangles.push_back({ a, b, c });
        triangles.push_back({ a, c, d });
      }
    }
    Vec3 centre = Vec3::Zero();
    for (const auto i : ring)
    {
      centre += points[static_cast<size_t>(i)] / static_cast<double>(ring.size());
    }
    const Index c = static_cast<Index>(points.size());
    points.push_back(centre);
    for (size_t k = 0; k < ring.size(); ++k)
    {
      triangles.push_back({ ring[k], ring[(k + 1) % ring.size()], c });
    }
  }
  auto                                out = cf::TriangleMesh::New();
  Points                              p(points.size(), 3);
  cf::TriangleMesh::TriangleArrayType t(triangles.size(), 3);
  for (size_t i = 0; i < points.size(); ++i)
  {
    p.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  }
  for (size_t f = 0; f < triangles.size(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      t(static_cast<Eigen::Index>(f), k) = triangles[f][static_cast<size_t>(k)];
    }
  }
  out->SetPoints(p);
  out->SetTriangles(t);
  return out;
}

FloatImage::Pointer
Smooth(const FloatImage * image, double sigma)
{
  auto s = itk::SmoothingRecursiveGaussianImageFilter<FloatImage, FloatImage>::New();
  s->SetInput(image);
  s->SetSigma(sigma);
  s->Update();
  return s->GetOutput();
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 6)
  {
    std::cerr << "usage: cfMakeRealHeadFace headsq.nhdr headsq-face.mrk.json schematic-templates/ real-templates/ "
                 "data-folder/ [work-folder/]\n";
    return 2;
  }
  try
  {
    const std::string out = argv[5];
    const std::string work = argc > 6 ? argv[6] : out;

    // 1. headsq's surfaces.
    using ImageType = itk::Image<unsigned short, 3>;
    auto surfaces = cf::CraniofacialSurfacesFilter<ImageType>::New();
    surfaces->SetInput(cf::ReadImage<ImageType>(argv[1]));
    surfaces->Update();
    cf::TriangleMesh::Pointer skin = surfaces->GetSkinOutput();
    std::cerr << "headsq: skin " << skin->GetNumberOfPoints() << " vertices\n";

    // 2.-3. headsq's soft-tissue landmarks that lie over bone, and where the real head has them: the bone landmark
    // beneath, moved out along the bone's normal by the phantom's mean tissue depth there. A similarity, then a
    // thin-plate spline through the pairs (it stretches headsq's face to the real skull's proportions, and leaves
    // the nose, lips and eyelids between the landmarks as they are).
    auto                        templates = cf::CraniofacialTemplates::Read(argv[4]);
    std::map<std::string, Vec3> headsq;
    for (const auto & l : cf::ReadLandmarks(argv[2]))
    {
      headsq[l.Label] = Vec3(l.Position[0], l.Position[1], l.Position[2]);
    }
    // The depth is looked up where the landmark lies on the schematic head (the depth anchors' own frame).
    const auto &                schematicHead = cf::HeadAnatomy::Instance(cf::HeadAnatomyKind::Schematic);
    std::map<std::string, Vec3> schematic;
    {
      const auto t = cf::CraniofacialTemplates::Read(argv[3]);
      for (const auto part : { cf::CraniofacialPart::Cranium, cf::CraniofacialPart::Mandible })
      {
        for (const auto & l : t.GetLandmarks(part))
        {
          schematic[l.Label] = Vec3(l.Position[0], l.Position[1], l.Position[2]);
        }
      }
    }
    std::vector<std::string> paired;
    std::vector<Vec3>        targets;
    for (const auto part : { cf::CraniofacialPart::Cranium, cf::CraniofacialPart::Mandible })
    {
      const auto & mesh = *templates.GetMesh(part);
      const auto   normals = cf::ComputeVertexNormals(mesh);
      auto         locator = cf::TriangleMeshPointLocator::New();
      locator->Build(mesh);
      for (const auto & l : templates.GetLandmarks(part))
      {
        const auto soft = kSoftOverBone.find(l.Label);
        if (soft == kSoftOverBone.end() || !headsq.count(soft->second))
        {
          continue;
        }
        const Vec3                           x(l.Position[0], l.Position[1], l.Position[2]);
        cf::TriangleMeshPointLocator::Result r;
        locator->FindClosestPoint(l.Position.data(), r);
        const Vec3 n = normals.row(mesh.GetTriangles()(r.Triangle, 0)).transpose().normalized();
        paired.push_back(soft->second);
        std::cerr << "  " << l.Label << " normal " << n.transpose() << " depth "
                  << schematicHead.TissueThickness(schematic.at(l.Label), cf::HeadAnatomy::SoftTissueParameters())
                  << "\n";
        targets.push_back(
          x + schematicHead.TissueThickness(schematic.at(l.Label), cf::HeadAnatomy::SoftTissueParameters()) * n);
      }
    }
    if (paired.size() < 5)
    {
      throw std::runtime_error("fewer than 5 of headsq's landmarks pair with the real head's bone landmarks");
    }
    Eigen::Matrix3Xd src(3, paired.size()), dst(3, paired.size());
    for (size_t i = 0; i < paired.size(); ++i)
    {
      src.col(i) = headsq.at(paired[i]);
      dst.col(i) = targets[i];
    }
    const Eigen::Matrix4d s = Eigen::umeyama(src, dst, true);
    const Eigen::Matrix3d sa = s.topLeftCorner<3, 3>();
    const Vec3            st = s.topRightCorner<3, 1>();
    skin = Transformed(*skin, sa, st);
    cf::WriteMesh(skin, work + "/headsq_skin.vtk");
    std::cerr << paired.size() << " landmark pairs; similarity scale " << sa.col(0).norm() << ", rms "
              << std::sqrt(((sa * src).colwise() + st - dst).colwise().squaredNorm().mean()) << " mm\n";
    auto sourcePoints = Spline::PointSetType::New();
    auto targetPoints = Spline::PointSetType::New();
    for (size_t k = 0; k < paired.size(); ++k)
    {
      Spline::InputPointType a, b;
      const Vec3             y = sa * src.col(k) + st;
      for (int c = 0; c < 3; ++c)
      {
        a[c] = y[c];
        b[c] = dst(c, k);
      }
      sourcePoints->SetPoint(k, a);
      targetPoints->SetPoint(k, b);
    }
    auto spline = Spline::New();
    spline->SetSourceLandmarks(sourcePoints);
    spline->SetTargetLandmarks(targetPoints);
    spline->SetStiffness(SplineStiffness);
    spline->ComputeWMatrix();
    auto warp = [&spline](const Vec3 & x) {
      Spline::InputPointType p;
      for (int c = 0; c < 3; ++c)
      {
        p[c] = x[c];
      }
      const auto q = spline->TransformPoint(p);
      return Vec3(q[0], q[1], q[2]);
    };
    for (size_t k = 0; k < paired.size(); ++k)
    {
      std::cerr << "  " << paired[k] << ": " << (warp(sa * src.col(k) + st) - dst.col(k)).norm()
                << " mm from its target\n";
    }
    std::map<std::string, Vec3> bone;
    for (const auto & l : templates.GetLandmarks(cf::CraniofacialPart::Cranium))
    {
      bone[l.Label] = Vec3(l.Position[0], l.Position[1], l.Position[2]);
    }
    const double back = 0.5 * (bone.at("porion_L").y() + bone.at("porion_R").y()) + 10.0; // in front of the ear canals
    auto         warped = cf::TriangleMesh::New();
    warped->DeepCopy(skin);
    {
      auto p = warped->GetPoints();
      for (Eigen::Index i = 0; i < p.rows(); ++i)
      {
        p.row(i) = warp(p.row(i).transpose()).transpose();
      }
      warped->SetPoints(p);
    }
    cf::WriteMesh(warped, work + "/headsq_skin_warped.vtk");
    std::map<std::string, Vec3> warpedLandmarks;
    for (const auto & l : headsq)
    {
      warpedLandmarks[l.first] = warp(sa * l.second + st);
    }

    // Where headsq's skin is whole: below its top cut (a height profile across x, taken in front of the ear canals)
    // and above its bottom cut.
    const double        middle = 0.5 * (warped->GetPoints().col(2).minCoeff() + warped->GetPoints().col(2).maxCoeff());
    std::vector<double> topByX(static_cast<size_t>(2 * kProfileHalfWidth / kProfileStep) + 1, 1e9);
    double              coverageBottom = -1e9;
    for (const auto & loop : BoundaryLoops(*warped))
    {
      for (const auto i : loop)
      {
        const Vec3 p = warped->GetPoints().row(i).transpose();
        if (loop.size() <= 40 || p.y() > back)
        {
          continue;
        }
        if (p.z() > middle)
        {
          const auto bin = static_cast<long>(std::lround((p.x() + kProfileHalfWidth) / kProfileStep));
          if (bin >= 0 && bin < static_cast<long>(topByX.size()))
          {
            topByX[static_cast<size_t>(bin)] = std::min(topByX[static_cast<size_t>(bin)], p.z());
          }
        }
        else
        {
          coverageBottom = std::max(coverageBottom, p.z());
        }
      }
    }
    std::cerr << "headsq covers z from " << coverageBottom << "; its top cut at x = 0: " << topByX[topByX.size() / 2]
              << "\n";

    // Bins without a cut point (beyond the face) take the nearest bin's height.
    std::vector<double> profile = topByX;
    for (int pass = 0; pass < 2; ++pass)
    {
      for (size_t k = 1; k < profile.size(); ++k)
      {
        if (profile[k] > 1e8 && profile[k - 1] < 1e8)
        {
          profile[k] = profile[k - 1];
        }
      }
      std::reverse(profile.begin(), profile.end());
    }

    // 3. The solid under the warped skin (closed for the voxelisation), repaired at the mouth and nose; a
    // smoothed signed distance.
    const auto closed = Closed(*warped, 15.0);
    const auto box = GridBox(*closed, 10.0);
    auto       solid = Voxelize(*closed, box, MaskSpacing);
    {
      // The tube hangs from between the lips in front of the chin: the lips are closed over it (a closing in the
      // mouth), then the side it runs on is replaced by the mirror image of the other.
      const Vec3 ls = warpedLandmarks.at("labrale_superius");
      const Vec3 li = warpedLandmarks.at("labrale_inferius");
      const Vec3 gn = warpedLandmarks.at("gnathion_soft");
      const auto mouth = [&](const LabelImage::PointType & p) {
        return std::abs(p[0] - li.x()) < 30.0 && p[2] > li.z() - 3.0 && p[2] < ls.z() + 3.0 && p[1] < ls.y() + 25.0;
      };
      using Ball = itk::BinaryBallStructuringElement<unsigned char, 3>;
      const auto replaceIn = [&solid](const LabelImage *                                         by,
                                      const std::function<bool(const LabelImage::PointType &)> & in) {
        unsigned int changed = 0;
        for (itk::ImageRegionIteratorWithIndex<LabelImage> it(solid, solid->GetLargestPossibleRegion()); !it.IsAtEnd();
             ++it)
        {
          LabelImage::PointType p;
          solid->TransformIndexToPhysicalPoint(it.GetIndex(), p);
          if (in(p))
          {
            const auto v = by->GetPixel(it.GetIndex());
            changed += (it.Get() != v);
            it.Set(v);
          }
        }
        return changed;
      };
      Ball closeBall;
      closeBall.SetRadius(static_cast<unsigned long>(std::lround(LipClosing / MaskSpacing)));
      closeBall.CreateStructuringElement();
      auto close = itk::BinaryMorphologicalClosingImageFilter<LabelImage, LabelImage, Ball>::New();
      close->SetInput(solid);
      close->SetKernel(closeBall);
      close->SetForegroundValue(1);
      close->Update();
      // The nostrils too: closed, the nasal cavity and the airway behind them are a cavity inside the solid, which
      // is filled below (the phantom draws its own airway in the real skull).
      const Vec3 prn = warpedLandmarks.at("pronasale");
      const Vec3 sn = warpedLandmarks.at("subnasale");
      const Vec3 alL = warpedLandmarks.at("alare_L");
      const Vec3 alR = warpedLandmarks.at("alare_R");
      const auto nostrils = [&](const LabelImage::PointType & p) {
        return p[0] > alR.x() - 6.0 && p[0] < alL.x() + 6.0 && p[2] > sn.z() - 6.0 && p[2] < prn.z() + 4.0 &&
               p[1] < sn.y() + 15.0;
      };
      const auto closedVoxels =
        replaceIn(close->GetOutput(), [&](const LabelImage::PointType & p) { return mouth(p) || nostrils(p); });
      // The tube runs on the left of the midline: there the lips and the chin are the mirror image of the right side.
      const double mid = 0.5 * (alL.x() + alR.x());
      auto         mirrored = LabelImage::New();
      mirrored->CopyInformation(solid);
      mirrored->SetRegions(solid->GetLargestPossibleRegion());
      mirrored->Allocate();
      mirrored->FillBuffer(0);
      for (itk::ImageRegionIteratorWithIndex<LabelImage> it(mirrored, mirrored->GetLargestPossibleRegion());
           !it.IsAtEnd();
           ++it)
      {
        LabelImage::PointType p;
        mirrored->TransformIndexToPhysicalPoint(it.GetIndex(), p);
        p[0] = 2.0 * mid - p[0];
        LabelImage::IndexType q;
        if (solid->TransformPhysicalPointToIndex(p, q))
        {
          it.Set(solid->GetPixel(q));
        }
      }
      const auto openedVoxels = replaceIn(mirrored, [&](const LabelImage::PointType & p) {
        return p[0] > mid && p[0] < mid + kTubeSide && p[2] > gn.z() - 25.0 && p[2] < ls.z() + 3.0 &&
               p[1] < ls.y() + 25.0;
      });
      // Bits of the ears' rims that headsq's voxels left apart from the head.
      auto components = itk::ConnectedComponentImageFilter<LabelImage, itk::Image<unsigned int, 3>>::New();
      components->SetInput(solid);
      auto relabel = itk::RelabelComponentImageFilter<itk::Image<unsigned int, 3>, itk::Image<unsigned int, 3>>::New();
      relabel->SetInput(components->GetOutput());
      relabel->Update();
      const auto * largest = relabel->GetOutput();
      for (itk::ImageRegionIteratorWithIndex<LabelImage> it(solid, solid->GetLargestPossibleRegion()); !it.IsAtEnd();
           ++it)
      {
        it.Set(largest->GetPixel(it.GetIndex()) == 1 ? 1 : 0);
      }
      // Cavities: background not connected to the box's corner.
      {
        auto inverted = LabelImage::New();
        inverted->CopyInformation(solid);
        inverted->SetRegions(solid->GetLargestPossibleRegion());
        inverted->Allocate();
        const size_t n = solid->GetLargestPossibleRegion().GetNumberOfPixels();
        for (size_t i = 0; i < n; ++i)
        {
          inverted->GetBufferPointer()[i] = solid->GetBufferPointer()[i] ? 0 : 1;
        }
        auto background = itk::ConnectedComponentImageFilter<LabelImage, itk::Image<unsigned int, 3>>::New();
        background->SetInput(inverted);
        background->Update();
        const unsigned int outside = background->GetOutput()->GetBufferPointer()[0];
        size_t             filled = 0;
        for (size_t i = 0; i < n; ++i)
        {
          if (!solid->GetBufferPointer()[i] && background->GetOutput()->GetBufferPointer()[i] != outside)
          {
            solid->GetBufferPointer()[i] = 1;
            ++filled;
          }
        }
        std::cerr << "cavities: " << filled << " voxels filled\n";
      }
      std::cerr << "mouth: " << closedVoxels << " voxels closed; tube side: " << openedVoxels << " voxels mirrored; "
                << relabel->GetNumberOfObjects() - 1 << " loose pieces dropped\n";
    }
    auto distance = Smooth(SignedDistanceMap(solid), Smoothing);
    auto interpolator = itk::LinearInterpolateImageFunction<FloatImage>::New();
    interpolator->SetInputImage(distance);
    // The shipped grid holds what the phantom blends in: in front of the ears' backs, between the cuts.
    const double topMost = *std::max_element(profile.begin(), profile.end());
    // (The phantom blends it in up to kBeyondCuts mm beyond the cuts, over the walls that close the skin.)
    const std::array<double, 6> gridBox{ { box[0],
                                           box[1],
                                           std::floor(coverageBottom - kBeyondCuts - 2.0),
                                           box[3],
                                           std::ceil(back + kBehindEars + 5.0),
                                           std::ceil(topMost + kBeyondCuts + 2.0) } };
    auto                        grid = ShortImage::New();
    {
      ShortImage::SizeType  size;
      ShortImage::PointType origin;
      for (int k = 0; k < 3; ++k)
      {
        origin[k] = gridBox[k];
        size[k] = static_cast<itk::SizeValueType>(std::floor((gridBox[k + 3] - gridBox[k]) / GridSpacing)) + 1;
      }
      grid->SetRegions(size);
      grid->SetOrigin(origin);
      grid->SetSpacing(GridSpacing);
      grid->Allocate();
      for (itk::ImageRegionIteratorWithIndex<ShortImage> it(grid, grid->GetLargestPossibleRegion()); !it.IsAtEnd();
           ++it)
      {
        ShortImage::PointType p;
        grid->TransformIndexToPhysicalPoint(it.GetIndex(), p);
        const double d = interpolator->IsInsideBuffer(p) ? interpolator->Evaluate(p) : FaceClamp;
        it.Set(static_cast<short>(std::lround(std::max(-FaceClamp, std::min(FaceClamp, d)) / FaceStep)));
      }
    }
    cf::WriteImage(grid.GetPointer(), out + "/face_distance.nrrd");
    std::cerr << "face grid " << grid->GetLargestPossibleRegion().GetSize() << "\n";
    {
      auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
      fe->SetInputData(cf::ImageToVTKImageData(grid.GetPointer()));
      fe->SetValue(0, 0.0);
      fe->Update();
      cf::WriteMesh(cf::PolyDataToTriangleMesh(fe->GetOutput()), work + "/face_surface.vtk");
    }

    // The face section of real_head.json (read, extended, written whole).
    nlohmann::json d;
    {
      std::ifstream in(out + "/real_head.json");
      if (!in)
      {
        throw std::runtime_error(out + "/real_head.json not found: run cfMakeRealHeadData first");
      }
      in >> d;
    }
    nlohmann::json landmarks = nlohmann::json::object();
    for (const auto & l : warpedLandmarks)
    {
      landmarks[l.first] = { l.second.x(), l.second.y(), l.second.z() };
    }
    d["grids"]["face"] = "face_distance.nrrd";
    d["face"] = { { "source",
                    { { "file", "headsq (quarter.1 ... quarter.93)" },
                      { "description", "VTK's quarter-resolution head CT, the face between the eyebrows and the chin" },
                      { "licence", "BSD (VTK)" } } },
                  { "clamp", FaceClamp },
                  { "smoothing", Smoothing },
                  { "coverageTopByX", { { "start", -kProfileHalfWidth }, { "step", kProfileStep }, { "z", profile } } },
                  { "coverageBottom", coverageBottom },
                  { "back", back + kBehindEars },
                  { "landmarkPairs", paired.size() },
                  { "splineStiffness", SplineStiffness },
                  { "landmarks", landmarks } };
    std::ofstream json(out + "/real_head.json");
    json << std::setw(2) << d << "\n";
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfMakeRealHeadFace: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
