// Scanning conditions: head pose, cervical vertebrae, head-rest and couch, per-subject conditions of a cohort.
#include "cfHeadPhantomCervicalSpine.h"
#include "cfHeadPhantomCohortWriter.h"
#include "cfHeadPhantomImageSource.h"
#include "cfLandmarkIO.h"

#include "itkConnectedComponentImageFilter.h"
#include "itkImageRegionConstIteratorWithIndex.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

namespace
{
using ImageType = cf::HeadPhantomImageSource::OutputImageType;
using Vec3 = Eigen::Vector3d;

const bool kCacheSet = [] {
  setenv("CRANIOFACE_PHANTOM_CACHE_DIR", CRANIOFACE_TEST_OUTPUT_DIR "/phantom-cache", 0);
  return true;
}();

ImageType::Pointer
Render(cf::HeadPhantomImageSource * source)
{
  // The tests re-render one source with a new pose or field of view: as with any ITK source, a plain Update() would
  // keep the previous requested region (and buffer only that part of the new, larger volume).
  source->UpdateLargestPossibleRegion();
  ImageType::Pointer out = source->GetOutput();
  out->DisconnectPipeline();
  EXPECT_EQ(out->GetBufferedRegion(), out->GetLargestPossibleRegion());
  return out;
}

// Trilinear value of the volume at a physical point; false outside (or next to the border).
bool
Sample(const ImageType * image, const Vec3 & p, double & value)
{
  itk::ContinuousIndex<double, 3> c;
  ImageType::PointType            q;
  q[0] = p.x();
  q[1] = p.y();
  q[2] = p.z();
  image->TransformPhysicalPointToContinuousIndex(q, c);
  const auto & size = image->GetBufferedRegion().GetSize();
  long         i0[3];
  double       f[3];
  for (int d = 0; d < 3; ++d)
  {
    i0[d] = static_cast<long>(std::floor(c[d]));
    f[d] = c[d] - i0[d];
    if (i0[d] < 1 || i0[d] + 2 >= static_cast<long>(size[d]))
    {
      return false;
    }
  }
  value = 0.0;
  for (int corner = 0; corner < 8; ++corner)
  {
    ImageType::IndexType idx;
    double               w = 1.0;
    for (int d = 0; d < 3; ++d)
    {
      const int up = (corner >> d) & 1;
      idx[d] = i0[d] + up;
      w *= up ? f[d] : 1.0 - f[d];
    }
    value += w * image->GetPixel(idx);
  }
  return true;
}

// Median |volume - threshold| over the vertices of a mesh that lie inside the volume.
double
MedianDeviation(const ImageType * image, const cf::TriangleMesh & mesh, double threshold, long * count = nullptr)
{
  std::vector<double> dev;
  for (cf::TriangleMesh::IndexType i = 0; i < mesh.GetNumberOfPoints(); ++i)
  {
    double v;
    if (Sample(image, mesh.GetPoints().row(i).transpose(), v))
    {
      dev.push_back(std::abs(v - threshold));
    }
  }
  if (count)
  {
    *count = static_cast<long>(dev.size());
  }
  if (dev.empty())
  {
    return 1e9;
  }
  std::nth_element(dev.begin(), dev.begin() + dev.size() / 2, dev.end());
  return dev[dev.size() / 2];
}

ImageType::IndexType
IndexOf(const ImageType * image, const Vec3 & p)
{
  ImageType::PointType q;
  q[0] = p.x();
  q[1] = p.y();
  q[2] = p.z();
  ImageType::IndexType idx;
  image->TransformPhysicalPointToIndex(q, idx);
  return idx;
}

// 26-connected components of {v >= threshold}.
itk::Image<unsigned int, 3>::Pointer
Components(const ImageType * image, double threshold)
{
  using LabelType = itk::Image<unsigned int, 3>;
  auto mask = LabelType::New();
  mask->CopyInformation(image);
  mask->SetRegions(image->GetLargestPossibleRegion());
  mask->Allocate();
  const size_t n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  for (size_t i = 0; i < n; ++i)
  {
    mask->GetBufferPointer()[i] = image->GetBufferPointer()[i] >= threshold ? 1 : 0;
  }
  auto cc = itk::ConnectedComponentImageFilter<LabelType, LabelType>::New();
  cc->SetInput(mask);
  cc->SetFullyConnected(true);
  cc->Update();
  return cc->GetOutput();
}
} // namespace

// A posed volume is the same head moved: its bone and skin iso-surfaces are the posed ground truth (the truth carried
// by the pose), not the anatomical-frame truth.
TEST(HeadPhantomScanningConditions, PosedVolumeHasThePosedTruthOnItsIsoSurfaces)
{
  cf::HeadPhantomScannerPose pose;
  pose.RotationDegrees = Vec3(30.0, 15.0, 10.0);
  pose.Translation = Vec3(40.0, -60.0, 25.0);
  auto source = cf::HeadPhantomImageSource::New();
  source->SetSeed(7);
  source->SetSubjectIndex(3);
  source->SetSpacing(2.0);
  const auto plain = Render(source);
  source->SetHeadPose(pose);
  const auto posed = Render(source);
  EXPECT_EQ(posed->GetDirection(), plain->GetDirection()); // still axial

  auto       truth = cf::HeadPhantomGroundTruth::Compute(source->MakeSubject(), false);
  const auto anatomical = cf::HeadPhantomGroundTruth::Compute(source->MakeSubject(), false);
  truth.ApplyPose(pose);
  constexpr double Tb = cf::HeadAnatomy::BoneThresholdHU, Ts = cf::HeadAnatomy::SkinThresholdHU;
  long             nb = 0, ns = 0;
  const double     bone = MedianDeviation(posed, *truth.CraniumTemplate, Tb, &nb);
  const double     skin = MedianDeviation(posed, *truth.FaceTemplate, Ts, &ns);
  const double     bone0 = MedianDeviation(plain, *anatomical.CraniumTemplate, Tb);
  const double     skin0 = MedianDeviation(plain, *anatomical.FaceTemplate, Ts);
  const double     wrongFrame = MedianDeviation(posed, *anatomical.CraniumTemplate, Tb);
  std::cout << "median |HU - threshold| at the truth vertices, posed / unposed: cranium " << bone << " / " << bone0
            << " (" << nb << " vertices), face " << skin << " / " << skin0 << " (" << ns
            << "); unposed truth in the posed volume " << wrongFrame << '\n';
  // The whole head is in the posed field of view.
  EXPECT_EQ(nb, truth.CraniumTemplate->GetNumberOfPoints());
  EXPECT_EQ(ns, truth.FaceTemplate->GetNumberOfPoints());
  // At 2 mm the profile is 130 HU/mm (bone) and 220 HU/mm (skin): a few HU is a few hundredths of a millimetre.
  EXPECT_LT(bone, 15.0);
  EXPECT_LT(skin, 15.0);
  EXPECT_LT(bone, bone0 + 5.0);
  EXPECT_LT(skin, skin0 + 5.0);
  EXPECT_GT(wrongFrame, 300.0);
  // Landmarks moved with the meshes.
  for (const auto lists : { std::make_pair(&truth.Landmarks, &anatomical.Landmarks),
                            std::make_pair(&truth.TemplateLandmarks, &anatomical.TemplateLandmarks) })
  {
    for (size_t i = 0; i < lists.first->size(); ++i)
    {
      const Vec3 posed = Vec3::Map((*lists.first)[i].Position.data());
      EXPECT_LT((posed - pose.ToScanner(Vec3::Map((*lists.second)[i].Position.data()))).norm(), 1e-9);
    }
  }
}

// The renderer classifies blocks of voxels by bounds (air, deep soft tissue, far from bone, far from the head-rest):
// with a pose, the vertebrae and the head-rest that must stay invisible, and the output must not depend on threads.
TEST(HeadPhantomScanningConditions, BlockRenderingEqualsVoxelByVoxelEvaluationAtAnyThreadCount)
{
  cf::HeadPhantomScannerPose pose;
  pose.RotationDegrees = Vec3(-35.0, 20.0, 40.0);
  pose.Translation = Vec3(-30.0, 50.0, -20.0);
  struct Case
  {
    double Spacing;
    bool   Whole;
  };
  for (const Case c : { Case{ 3.0, true }, Case{ 1.0, false } })
  {
    auto source = cf::HeadPhantomImageSource::New();
    source->SetSeed(21);
    source->SetSubjectIndex(5);
    source->SetSpacing(c.Spacing);
    source->SetHeadPose(pose);
    source->SetVertebrae(true);
    source->SetHeadRest(true);
    if (!c.Whole)
    {
      // Around the posed atlas: cranium, vertebrae and soft tissue close together.
      const Vec3 atlas =
        pose.ToScanner(source->MakeSubject().Map(cf::HeadPhantomCervicalSpine::Instance().GetAtlasFacetCenter(1)));
      source->SetAutomaticFieldOfView(false);
      const auto                           n = static_cast<itk::SizeValueType>(40 / c.Spacing);
      cf::HeadPhantomImageSource::SizeType size = { { n, n, n } };
      source->SetSize(size);
      cf::HeadPhantomImageSource::PointType origin;
      for (int d = 0; d < 3; ++d)
      {
        origin[d] = atlas[d] - 20.0;
      }
      source->SetOrigin(origin);
    }
    source->SetNumberOfWorkUnits(1);
    const auto one = Render(source);
    source->SetNumberOfWorkUnits(5);
    source->Modified();
    const auto   five = Render(source);
    const size_t n = one->GetLargestPossibleRegion().GetNumberOfPixels();
    EXPECT_EQ(0, std::memcmp(one->GetBufferPointer(), five->GetBufferPointer(), n * sizeof(short)));

    auto subject = source->MakeSubject();
    subject.PrepareInverse();
    const double width = c.Spacing / subject.GetScale().minCoeff();
    const auto & scene = source->GetHeadRestGeometry();
    long         differ = 0, total = 0, bone = 0, rest = 0;
    for (itk::ImageRegionConstIteratorWithIndex<ImageType> it(one, one->GetLargestPossibleRegion()); !it.IsAtEnd();
         ++it)
    {
      ImageType::PointType p;
      one->TransformIndexToPhysicalPoint(it.GetIndex(), p);
      const Vec3   y(p[0], p[1], p[2]);
      const double body = subject.Value(pose.ToAnatomical(y), width);
      const double v = scene.Apply(y, body, c.Spacing);
      const auto   expected = static_cast<short>(std::lround(std::max(-1024.0, std::min(3071.0, v))));
      differ += std::abs(it.Get() - expected) > 1; // the two paths round the pose differently
      ++total;
      bone += v > cf::HeadAnatomy::BoneThresholdHU;
      rest += v != body;
    }
    std::cout << c.Spacing << " mm: " << differ << " of " << total << " voxels differ\n";
    EXPECT_LE(differ, total / 20000) << c.Spacing << " mm";
    EXPECT_GT(bone, total / 200); // the field of view does cross bone
    if (c.Whole)
    {
      EXPECT_GT(rest, total / 100); // the head-rest and the couch are in the volume
    }
  }
}

// Real CTs show the top of the spine, and partial volume fuses the atlanto-occipital joints: at the bone threshold the
// cranium and C1 are one bone at 1 mm. The vertebrae are not part of the cranium's ground truth.
TEST(HeadPhantomScanningConditions, VertebraeJoinTheCraniumAtTheBoneThresholdAndStayOutOfTheTruth)
{
  const auto & spine = cf::HeadPhantomCervicalSpine::Instance();
  const auto & b = spine.GetBounds();
  auto         source = cf::HeadPhantomImageSource::New();
  source->SetSeed(1);
  source->SetSubjectIndex(0);
  source->SetSpacing(1.0);
  source->SetVertebrae(true);
  const auto subject = source->MakeSubject();
  const Vec3 s = subject.GetScale();
  // The craniovertebral region only (1 mm over the whole head would take seconds).
  source->SetAutomaticFieldOfView(false);
  cf::HeadPhantomImageSource::PointType origin;
  cf::HeadPhantomImageSource::SizeType  size;
  for (int d = 0; d < 3; ++d)
  {
    origin[d] = b[d] * s[d] - 6.0;
    size[d] = static_cast<itk::SizeValueType>((b[d + 3] - b[d]) * s[d] + 24.0);
  }
  source->SetOrigin(origin);
  source->SetSize(size);
  const auto ct = Render(source);

  const auto labels = Components(ct, cf::HeadAnatomy::BoneThresholdHU);
  // Points deep in each bone (canonical, carried by the subject map).
  const Vec3 base =
    subject.Map(Vec3(cf::HeadPhantomCervicalSpine::kLateralMassX, spine.GetCanalY(), spine.GetFacetHeight() + 2.5));
  const Vec3 atlas = subject.Map(spine.GetAtlasFacetCenter(1) - Vec3(0.0, 0.0, 7.0));
  const Vec3 atlasRight = subject.Map(spine.GetAtlasFacetCenter(-1) - Vec3(0.0, 0.0, 7.0));
  const Vec3 c3 = subject.Map(Vec3(0.0, spine.GetCanalY() - 6.0, spine.GetFacetHeight() - 53.0));
  const auto label = [&](const Vec3 & p) { return labels->GetPixel(IndexOf(ct, p)); };
  EXPECT_GE(ct->GetPixel(IndexOf(ct, base)), cf::HeadAnatomy::BoneThresholdHU);
  EXPECT_GE(ct->GetPixel(IndexOf(ct, atlas)), cf::HeadAnatomy::BoneThresholdHU);
  EXPECT_GE(ct->GetPixel(IndexOf(ct, c3)), cf::HeadAnatomy::BoneThresholdHU); // C3 is there
  ASSERT_NE(label(base), 0u);
  EXPECT_EQ(label(atlas), label(base)) << "C1 is not connected to the cranium at the bone threshold";
  EXPECT_EQ(label(atlasRight), label(base));

  // Without the vertebrae the same points are soft tissue.
  source->SetVertebrae(false);
  const auto none = Render(source);
  EXPECT_LT(none->GetPixel(IndexOf(none, atlas)), cf::HeadAnatomy::BoneThresholdHU);
  EXPECT_LT(none->GetPixel(IndexOf(none, c3)), cf::HeadAnatomy::BoneThresholdHU);

  // The cranium's truth has no vertex on the vertebrae below the joint (the canonical mesh: the subjects carry it).
  const auto & cranium = cf::HeadPhantomCanonicalMeshes::Get().Cranium->GetPoints();
  long         onSpine = 0;
  for (cf::TriangleMesh::IndexType i = 0; i < cranium.rows(); ++i)
  {
    const Vec3 x = cranium.row(i).transpose();
    onSpine += x.z() < spine.GetFacetHeight() - 3.0 && std::abs(spine.Field(x)) < 1.0;
  }
  EXPECT_EQ(onSpine, 0);
  // The vertebrae lie inside the neck, clear of the pharynx and the mandible, in thin and heavy subjects alike.
  double       minDepth = 1e9, minAir = 1e9, minMandible = 1e9;
  const auto & anatomy = cf::HeadAnatomy::Instance();
  for (std::uint64_t index = 0; index < 20; ++index)
  {
    const cf::HeadPhantomSubject other(11, index);
    for (double x = b[0]; x <= b[3]; x += 2.0)
    {
      for (double y = b[1]; y <= b[4]; y += 2.0)
      {
        for (double z = b[2]; z <= b[5]; z += 2.0)
        {
          const Vec3 p(x, y, z);
          if (spine.Field(p) > 0.0)
          {
            continue;
          }
          minDepth = std::min(minDepth, -anatomy.Skin(other.JawUnwarp(p), other.GetSoftTissueParameters()));
          if (index == 0)
          {
            minAir = std::min(minAir, anatomy.Airway(p));
            minMandible = std::min(minMandible, anatomy.Mandible(p));
          }
        }
      }
    }
  }
  std::cout << "vertebrae: at least " << minDepth << " mm under the skin, " << minAir << " mm from the airway, "
            << minMandible << " mm from the mandible\n";
  EXPECT_GT(minDepth, 4.0);
  EXPECT_GT(minAir, 5.0);
  EXPECT_GT(minMandible, 5.0);
  // Sizes: the atlas' transverse processes span 75-85 mm, the C2 and C3 bodies are 15-20 mm tall.
  auto extent = [&spine](int vertebra, int axis, double lo, double hi) {
    double a = 1e9, z = -1e9;
    for (double t = lo; t <= hi; t += 0.25)
    {
      Vec3 p(0.0, spine.GetCanalY() - 7.0, spine.GetFacetHeight() - 30.0);
      if (vertebra == 1)
      {
        p = Vec3(t, spine.GetCanalY() - 0.5, spine.GetFacetHeight() - 9.5);
      }
      else
      {
        p[axis] = t;
        p.y() = spine.GetCanalY() - (vertebra == 2 ? 7.0 : 6.0);
      }
      if (spine.Field(p) < 0.0 && spine.VertebraAt(p) == vertebra)
      {
        a = std::min(a, t);
        z = std::max(z, t);
      }
    }
    return z - a;
  };
  const double atlasWidth = extent(1, 0, -60.0, 60.0);
  const double c2 = extent(2, 2, spine.GetFacetHeight() - 45.0, spine.GetFacetHeight() - 19.0);
  const double c3Height = extent(3, 2, spine.GetFacetHeight() - 70.0, spine.GetFacetHeight() - 40.0);
  std::cout << "atlas width " << atlasWidth << " mm, C2 body " << c2 << " mm, C3 body " << c3Height << " mm tall\n";
  EXPECT_GT(atlasWidth, 75.0);
  EXPECT_LT(atlasWidth, 85.0);
  EXPECT_GT(c3Height, 15.0);
  EXPECT_LT(c3Height, 20.0);
}

// The head lies in a head-rest on the couch: at the skin threshold skin and head-rest are one object (the skin presses
// into it), and neither the head-rest nor the couch is bone.
TEST(HeadPhantomScanningConditions, HeadRestTouchesTheSkinAndIsNotBone)
{
  cf::HeadPhantomScannerPose pose;
  pose.RotationDegrees = Vec3(-10.0, 5.0, 25.0);
  pose.Translation = Vec3(15.0, -20.0, 10.0);
  auto source = cf::HeadPhantomImageSource::New();
  source->SetSeed(2);
  source->SetSubjectIndex(1);
  source->SetSpacing(2.0);
  source->SetHeadPose(pose);
  const auto without = Render(source);
  source->SetHeadRest(true);
  const auto   with = Render(source);
  const auto & g = source->GetHeadRestGeometry();
  // The field of view takes in the couch under the head.
  const double yEnd = with->GetOrigin()[1] + (with->GetLargestPossibleRegion().GetSize(1) - 1) * with->GetSpacing()[1];
  EXPECT_GT(yEnd, g.CouchTop + g.CouchThickness);

  // The head-rest and the head are one component at the skin threshold (the head presses into it); the couch top, a
  // few mm under the head-rest, is tissue too but apart.
  const auto labels = Components(with, cf::HeadAnatomy::SkinThresholdHU);
  const Vec3 rest(
    g.AxisX, g.AxisY + g.InnerRadius + 0.5 * cf::HeadPhantomImageSource::HeadRestThickness, g.Contact.z());
  const Vec3 couch(g.AxisX, g.CouchTop + 0.5 * cf::HeadPhantomImageSource::CouchSkinThickness, g.Contact.z());
  const Vec3 brain = pose.ToScanner(Vec3(0.0, 10.0, 40.0));
  const auto restLabel = labels->GetPixel(IndexOf(with, rest));
  ASSERT_NE(restLabel, 0u);
  EXPECT_EQ(labels->GetPixel(IndexOf(with, brain)), restLabel) << "the skin does not touch the head-rest";
  EXPECT_NE(labels->GetPixel(IndexOf(with, couch)), 0u) << "the couch top is not tissue";

  // Bone is the same with and without them; they add voxels, all below the bone threshold.
  const size_t n = with->GetLargestPossibleRegion().GetNumberOfPixels();
  ASSERT_EQ(without->GetLargestPossibleRegion().GetSize(0), with->GetLargestPossibleRegion().GetSize(0));
  ImageType::IndexType shift;
  with->TransformPhysicalPointToIndex(without->GetOrigin(), shift);
  long added = 0, boneChanged = 0, maximum = -2000;
  for (size_t i = 0; i < n; ++i)
  {
    const ImageType::IndexType idx = with->ComputeIndex(static_cast<ImageType::OffsetValueType>(i));
    ImageType::IndexType       old = idx;
    for (int d = 0; d < 3; ++d)
    {
      old[d] -= shift[d];
    }
    const short v = with->GetBufferPointer()[i];
    const short w = without->GetLargestPossibleRegion().IsInside(old) ? without->GetPixel(old) : short(-1000);
    if (v != w)
    {
      ++added;
      maximum = std::max<long>(maximum, v);
    }
    boneChanged += (v >= cf::HeadAnatomy::BoneThresholdHU) != (w >= cf::HeadAnatomy::BoneThresholdHU);
  }
  std::cout << added << " voxels of head-rest and couch, at most " << maximum << " HU; contact at "
            << g.Contact.transpose() << '\n';
  EXPECT_GT(added, 1000);
  EXPECT_LT(maximum, cf::HeadAnatomy::BoneThresholdHU);
  EXPECT_EQ(boneChanged, 0);
}

// A cohort's scanning conditions: within their bounds, the same for a subject whatever run writes it, fractions
// honoured, recorded in subject.json, and a cohort without them unchanged.
TEST(HeadPhantomScanningConditions, CohortConditionsAreBoundedReproducibleAndRecorded)
{
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) / "phantom-scanning-conditions";
  fs::remove_all(dir);
  fs::create_directories(dir);

  auto writer = cf::HeadPhantomCohortWriter::New();
  writer->SetSeed(2024);
  writer->SetClinicalScanningConditions();
  int closed = 0, fillings = 0;
  for (std::uint64_t index = 0; index < 30; ++index)
  {
    // subject.json alone (no volume): the conditions are the writer's, not the renderer's.
    const auto path = (dir / ("subject_" + std::to_string(index) + ".json")).string();
    writer->WriteSubjectDescription(
      writer->MakeSubject(index), index, writer->ComputeGroundTruth(index, false), nullptr, path);
    std::ifstream  in(path);
    nlohmann::json j;
    in >> j;
    ASSERT_TRUE(j.contains("scanningConditions"));
    const auto & c = j["scanningConditions"];
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_LE(std::abs(c["rotationDegrees"][a].get<double>()), 45.0);
      EXPECT_LE(std::abs(c["translation"][a].get<double>()), 150.0);
      EXPECT_DOUBLE_EQ(c["anatomicalToScanner"][a][3].get<double>(), c["translation"][a].get<double>());
    }
    EXPECT_TRUE(c["vertebrae"].get<bool>());
    EXPECT_TRUE(c["headRest"].get<bool>());
    closed += c["closedBite"].get<bool>();
    fillings += c["fillings"].get<bool>();
    EXPECT_EQ(c["closedBite"].get<bool>(), j["mouthOpeningDegrees"].get<double>() < 0.0);
  }
  std::cout << "30 clinical subjects: " << closed << " closed bites, " << fillings << " with fillings\n";
  EXPECT_NEAR(closed, 15, 2);
  EXPECT_NEAR(fillings, 10, 2);

  // Two runs writing subject 1 (first index 0 and 1) write the same pose, landmarks and volume; coarse and template
  // resolution only, to keep the test short.
  auto run = [&dir](std::uint64_t first, std::uint64_t count, const std::string & name) {
    auto w = cf::HeadPhantomCohortWriter::New();
    w->SetSeed(2024);
    w->SetFirstIndex(first);
    w->SetNumberOfSubjects(count);
    w->SetSpacing(6.0);
    w->SetSliceSpacing(8.0);
    w->SetMaximumRotationDegrees(45.0);
    w->SetMaximumTranslation(150.0);
    w->SetFullResolutionMeshes(false);
    w->SetOutputDirectory((dir / name).string());
    w->Update();
    return dir / name / cf::HeadPhantomCohortWriter::SubjectFolderName(1);
  };
  const fs::path a = run(0, 2, "a"), b = run(1, 1, "b");
  auto           read = [](const fs::path & p) {
    std::ifstream      in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  EXPECT_EQ(read(a / "landmarks.mrk.json"), read(b / "landmarks.mrk.json"));
  EXPECT_EQ(read(a / "ct.nrrd"), read(b / "ct.nrrd"));
  std::ifstream  in(a / "subject.json");
  nlohmann::json j;
  in >> j;
  EXPECT_EQ(j["volume"]["spacing"][2].get<double>(), 8.0);
  // The folder is in the scanner frame: its landmarks are the anatomical ones carried by the recorded matrix.
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      m(r, c) = j["scanningConditions"]["anatomicalToScanner"][r][c].get<double>();
    }
  }
  const auto landmarks = cf::ReadLandmarks((a / "landmarks.mrk.json").string());
  const auto anatomical = cf::HeadPhantomGroundTruth::Compute(cf::HeadPhantomSubject(2024, 1), false);
  ASSERT_EQ(landmarks.Size(), anatomical.Landmarks.size());
  for (size_t i = 0; i < anatomical.Landmarks.size(); ++i)
  {
    const Vec3 expected = (m * Vec3::Map(anatomical.Landmarks[i].Position.data()).homogeneous()).head<3>();
    const Vec3 got = Vec3::Map(landmarks[i].Position.data());
    EXPECT_LT((got - expected).norm(), 1e-3) << anatomical.Landmarks[i].Label;
  }

  // Without conditions (or with each set to its default) the volume is the image source's own, bit for bit, and
  // subject.json has no scanningConditions.
  auto plain = cf::HeadPhantomCohortWriter::New();
  auto defaults = cf::HeadPhantomCohortWriter::New();
  defaults->SetMaximumRotationDegrees(plain->GetMaximumRotationDegrees());
  defaults->SetMaximumTranslation(plain->GetMaximumTranslation());
  defaults->SetClosedJawFraction(plain->GetClosedJawFraction());
  defaults->SetFillingFraction(plain->GetFillingFraction());
  defaults->SetVertebrae(plain->GetVertebrae());
  defaults->SetHeadRest(plain->GetHeadRest());
  defaults->SetSliceSpacing(plain->GetSliceSpacing());
  defaults->SetHeadRotationDegrees(plain->GetHeadRotationDegrees());
  defaults->SetHeadTranslation(plain->GetHeadTranslation());
  EXPECT_FALSE(defaults->HasScanningConditions());
  for (auto * w : { plain.GetPointer(), defaults.GetPointer() })
  {
    w->SetSpacing(4.0);
  }
  auto source = cf::HeadPhantomImageSource::New();
  source->SetSpacing(4.0);
  const auto   reference = Render(source);
  const auto   x = plain->RenderVolume(0), y = defaults->RenderVolume(0);
  const size_t n = reference->GetLargestPossibleRegion().GetNumberOfPixels();
  ASSERT_EQ(x->GetLargestPossibleRegion(), reference->GetLargestPossibleRegion());
  ASSERT_EQ(y->GetLargestPossibleRegion(), reference->GetLargestPossibleRegion());
  EXPECT_EQ(0, std::memcmp(x->GetBufferPointer(), reference->GetBufferPointer(), n * sizeof(short)));
  EXPECT_EQ(0, std::memcmp(y->GetBufferPointer(), reference->GetBufferPointer(), n * sizeof(short)));
  const auto path = (dir / "plain.json").string();
  plain->WriteSubjectDescription(plain->MakeSubject(0), 0, plain->ComputeGroundTruth(0, false), x, path);
  std::ifstream  pin(path);
  nlohmann::json pj;
  pin >> pj;
  EXPECT_FALSE(pj.contains("scanningConditions"));
  EXPECT_FALSE(pj["scanner"].contains("scanningConditions"));
}

// The acquisition set as one struct (as the CLI does) is the acquisition set field by field: the same subject.json,
// and an impossible value in the struct is refused by CheckParameters, naming its flag.
TEST(HeadPhantomScanningConditions, AcquisitionSettingsAreTheSingleSetters)
{
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) / "phantom-acquisition-settings";
  fs::remove_all(dir);
  fs::create_directories(dir);

  cf::HeadPhantomCohortWriter::AcquisitionSettings settings;
  settings.Spacing = 3.0;
  settings.NoiseSigma = 12.0;
  settings.BlurSigma = 0.7;
  settings.PartialVolumeWidth = 1.5;
  settings.VaultCutHeight = 70.0;
  settings.MouthOpeningDegrees = 4.0;
  settings.MetalArtifacts = true;
  settings.SliceSpacing = 2.5;
  settings.HeadRotationDegrees[0] = 5.0;
  settings.HeadTranslation[2] = -8.0;
  settings.MaximumRotationDegrees = 10.0;
  settings.MaximumTranslation = 20.0;
  settings.ClosedJawFraction = 0.25;
  settings.FillingFraction = 0.75;
  settings.Vertebrae = true;
  settings.HeadRest = true;

  auto bySetters = cf::HeadPhantomCohortWriter::New();
  bySetters->SetSpacing(3.0);
  bySetters->SetNoiseSigma(12.0);
  bySetters->SetBlurSigma(0.7);
  bySetters->SetPartialVolumeWidth(1.5);
  bySetters->SetVaultCutHeight(70.0);
  bySetters->SetMouthOpeningDegrees(4.0);
  bySetters->MetalArtifactsOn();
  bySetters->SetSliceSpacing(2.5);
  bySetters->SetHeadRotationDegrees(settings.HeadRotationDegrees);
  bySetters->SetHeadTranslation(settings.HeadTranslation);
  bySetters->SetMaximumRotationDegrees(10.0);
  bySetters->SetMaximumTranslation(20.0);
  bySetters->SetClosedJawFraction(0.25);
  bySetters->SetFillingFraction(0.75);
  bySetters->VertebraeOn();
  bySetters->HeadRestOn();

  auto       byStruct = cf::HeadPhantomCohortWriter::New();
  const auto before = byStruct->GetMTime();
  byStruct->SetAcquisition(settings);
  EXPECT_GT(byStruct->GetMTime(), before);
  std::string text[2];
  int         n = 0;
  for (auto * w : { bySetters.GetPointer(), byStruct.GetPointer() })
  {
    w->SetSeed(11);
    // A folder each: subject.json lists the files beside it.
    fs::create_directories(dir / std::to_string(n));
    const auto path = (dir / std::to_string(n) / "subject.json").string();
    w->WriteSubjectDescription(w->MakeSubject(3), 3, w->ComputeGroundTruth(3, false), nullptr, path);
    std::ifstream     in(path);
    std::stringstream s;
    s << in.rdbuf();
    text[n++] = s.str();
  }
  EXPECT_NE(text[0].find("\"noiseSigma\": 12.0"), std::string::npos);
  EXPECT_NE(text[0].find("scanningConditions"), std::string::npos);
  EXPECT_EQ(text[0], text[1]);

  settings.MaximumRotationDegrees = 200.0;
  byStruct->SetAcquisition(settings);
  try
  {
    byStruct->CheckParameters();
    ADD_FAILURE() << "a maximum rotation of 200 degrees was accepted";
  }
  catch (const std::exception & e)
  {
    EXPECT_NE(std::string(e.what()).find("maxRotation"), std::string::npos) << e.what();
  }
}
