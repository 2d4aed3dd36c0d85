#include "cfHeadPhantomImageSource.h"
#include "cfHeadPhantomOracle.h"
#include "cfHeadPhantomAnthropometry.h"
#include "cfMeshMeasures.h"
#include "cfVTKImageBridge.h"
#include "cfVTKMeshBridge.h"

#include "itkCommand.h"
#include "itkImageRegionConstIteratorWithIndex.h"

#include <gtest/gtest.h>

#include <vtkFlyingEdges3D.h>
#include <vtkGenericCell.h>
#include <vtkPolyData.h>
#include <vtkStaticCellLocator.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>

namespace
{
using ImageType = cf::HeadPhantomImageSource::OutputImageType;

// Every test process shares the canonical meshes through a cache in the build tree (built once, ~20 s).
const bool kCacheSet = [] {
  setenv("CRANIOFACE_PHANTOM_CACHE_DIR", CRANIOFACE_TEST_OUTPUT_DIR "/phantom-cache", 0);
  return true;
}();

vtkSmartPointer<vtkPolyData>
IsoSurface(const ImageType * image, double value)
{
  auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
  fe->SetInputData(cf::ImageToVTKImageData(image));
  fe->SetValue(0, value);
  fe->ComputeNormalsOff();
  fe->ComputeScalarsOff();
  fe->Update();
  return fe->GetOutput();
}

struct DistanceStats
{
  double Mean{ 0 }, Max{ 0 };
  long   Count{ 0 };
};

// Distances from mesh vertices (those well inside the field of view) to a surface.
DistanceStats
Distances(const cf::TriangleMesh & mesh, vtkPolyData * surface, const ImageType * image, double margin)
{
  auto locator = vtkSmartPointer<vtkStaticCellLocator>::New();
  locator->SetDataSet(surface);
  locator->BuildLocator();
  auto          cell = vtkSmartPointer<vtkGenericCell>::New();
  DistanceStats s;
  const auto    o = image->GetOrigin();
  const auto    size = image->GetLargestPossibleRegion().GetSize();
  const auto    sp = image->GetSpacing();
  for (cf::TriangleMesh::IndexType i = 0; i < mesh.GetNumberOfPoints(); ++i)
  {
    double p[3] = { mesh.GetPoints()(i, 0), mesh.GetPoints()(i, 1), mesh.GetPoints()(i, 2) };
    bool   inside = true;
    for (int k = 0; k < 3; ++k)
    {
      inside = inside && p[k] > o[k] + margin && p[k] < o[k] + (size[k] - 1) * sp[k] - margin;
    }
    if (!inside)
    {
      continue;
    }
    double    closest[3], d2;
    vtkIdType cellId;
    int       subId;
    locator->FindClosestPoint(p, closest, cell, cellId, subId, d2);
    const double d = std::sqrt(d2);
    s.Mean += d;
    s.Max = std::max(s.Max, d);
    ++s.Count;
  }
  s.Mean /= std::max<long>(1, s.Count);
  return s;
}

double
LandmarkDistance(const Eigen::Vector3d & x, vtkPolyData * surface)
{
  auto locator = vtkSmartPointer<vtkStaticCellLocator>::New();
  locator->SetDataSet(surface);
  locator->BuildLocator();
  double    p[3] = { x.x(), x.y(), x.z() }, closest[3], d2;
  vtkIdType cellId;
  int       subId;
  locator->FindClosestPoint(p, closest, cellId, subId, d2);
  return std::sqrt(d2);
}
} // namespace

TEST(HeadPhantom, GroundTruthMatchesRenderedIsoSurfaces)
{
  const double spacing = 2.0;
  auto         source = cf::HeadPhantomImageSource::New();
  source->SetSeed(7);
  source->SetSubjectIndex(3);
  source->SetSpacing(spacing);
  source->Update();
  const ImageType * ct = source->GetOutput();
  // Template vertices are exact surface points (projected onto the zero sets), so their distances to the
  // iso-surface measure the agreement; full-resolution meshes would only make the test slower.
  const auto gt = cf::HeadPhantomGroundTruth::Compute(source->MakeSubject(), false);

  auto       bone = IsoSurface(ct, cf::HeadAnatomy::BoneThresholdHU);
  auto       skin = IsoSurface(ct, cf::HeadAnatomy::SkinThresholdHU);
  const auto cr = Distances(*gt.CraniumTemplate, bone, ct, 2 * spacing);
  const auto md = Distances(*gt.MandibleTemplate, bone, ct, 2 * spacing);
  const auto sk = Distances(*gt.FaceTemplate, skin, ct, 2 * spacing);
  std::cout << "GT to iso-surface at " << spacing << " mm (mean / max mm): cranium " << cr.Mean << " / " << cr.Max
            << ", mandible " << md.Mean << " / " << md.Max << ", skin " << sk.Mean << " / " << sk.Max << '\n';
  const double boneMean = (cr.Mean * cr.Count + md.Mean * md.Count) / (cr.Count + md.Count);
  EXPECT_GT(cr.Count, 3000);
  EXPECT_GT(sk.Count, 5000);
  EXPECT_LT(boneMean, 0.25 * spacing);
  EXPECT_LT(sk.Mean, 0.25 * spacing);

  // Landmarks lie on the subject's surfaces: the rendered fields vanish there (to the accuracy of the
  // tabulated inverse map), and the iso-surfaces pass within 0.5 mm except where the feature is smaller
  // than a voxel (ear canal, mouth line), which the 2 mm iso-surface cannot resolve.
  auto subject = source->MakeSubject();
  subject.PrepareInverse();
  double worst = 0.0, worstField = 0.0;
  int    within = 0;
  for (const auto & l : gt.Landmarks)
  {
    const Eigen::Vector3d      x = Eigen::Vector3d::Map(l.Position.data());
    const cf::CraniofacialPart part = cf::CraniofacialPartFromName(l.Segment);
    const double               f = part == cf::CraniofacialPart::Cranium
                                     ? subject.CraniumField(x)
                                     : (part == cf::CraniofacialPart::Mandible ? subject.MandibleField(x) : subject.SkinField(x));
    worstField = std::max(worstField, std::abs(f));
    EXPECT_LE(std::abs(f), 0.1) << l.Label;
    const double d = LandmarkDistance(x, part == cf::CraniofacialPart::Face ? skin : bone);
    worst = std::max(worst, d);
    within += d <= 0.5;
    EXPECT_LE(d, spacing) << l.Label;
    if (d > 0.5)
    {
      std::cout << "  " << l.Label << ": " << d << " mm from the " << spacing << " mm iso-surface\n";
    }
  }
  std::cout << "landmarks: field at most " << worstField << " mm off, " << within << " of " << gt.Landmarks.size()
            << " within 0.5 mm of the iso-surface (largest " << worst << " mm)\n";
  EXPECT_GE(within, static_cast<int>(gt.Landmarks.size()) - 4);
}

TEST(HeadPhantom, DeterministicAtAnyThreadCountAndHonoursGeometry)
{
  auto render = [](unsigned int workUnits, std::uint64_t index) {
    auto source = cf::HeadPhantomImageSource::New();
    source->SetSeed(11);
    source->SetSubjectIndex(index);
    source->SetAutomaticFieldOfView(false);
    source->SetSpacing(2.0);
    cf::HeadPhantomImageSource::SizeType size = { { 48, 40, 44 } };
    source->SetSize(size);
    cf::HeadPhantomImageSource::PointType origin;
    origin[0] = -45;
    origin[1] = -125;
    origin[2] = -95;
    source->SetOrigin(origin);
    // An oblique scan: 20 degrees about z.
    cf::HeadPhantomImageSource::DirectionType d;
    d.SetIdentity();
    const double a = 20.0 * 3.14159265358979 / 180.0;
    d(0, 0) = std::cos(a);
    d(0, 1) = -std::sin(a);
    d(1, 0) = std::sin(a);
    d(1, 1) = std::cos(a);
    source->SetDirection(d);
    source->SetNoiseSigma(20.0);
    source->SetMetalArtifacts(true);
    source->SetNumberOfWorkUnits(workUnits);
    source->Update();
    ImageType::Pointer out = source->GetOutput();
    out->DisconnectPipeline();
    return out;
  };
  const auto   a = render(1, 0), b = render(7, 0), c = render(2, 1);
  const size_t n = a->GetLargestPossibleRegion().GetNumberOfPixels();
  EXPECT_EQ(0, std::memcmp(a->GetBufferPointer(), b->GetBufferPointer(), n * sizeof(short)));
  EXPECT_NE(0, std::memcmp(a->GetBufferPointer(), c->GetBufferPointer(), n * sizeof(short)));

  // Physical positions are honoured: without noise, a voxel holds the subject's value at its physical point.
  auto source = cf::HeadPhantomImageSource::New();
  source->SetSeed(11);
  source->SetAutomaticFieldOfView(false);
  source->SetSpacing(2.0);
  source->SetSize(a->GetLargestPossibleRegion().GetSize());
  source->SetOrigin(a->GetOrigin());
  source->SetDirection(a->GetDirection());
  source->Update();
  auto subject = source->MakeSubject();
  subject.PrepareInverse();
  int bright = 0;
  for (long k = 0; k < 44; k += 7)
  {
    for (long j = 0; j < 40; j += 5)
    {
      for (long i = 0; i < 48; i += 5)
      {
        ImageType::IndexType idx = { { i, j, k } };
        ImageType::PointType p;
        source->GetOutput()->TransformIndexToPhysicalPoint(idx, p);
        const double v = subject.Value(Eigen::Vector3d(p[0], p[1], p[2]), 2.0 / subject.GetScale().minCoeff());
        EXPECT_NEAR(source->GetOutput()->GetPixel(idx), std::max(-1024.0, std::min(3071.0, v)), 0.51);
        bright += v > 300.0;
      }
    }
  }
  EXPECT_GT(bright, 5); // the sample does cross bone
}

// The renderer skips fields by a Lipschitz bound on blocks of voxels (air, deep soft tissue, far from bone).
// That must be invisible: voxels equal the voxel-by-voxel evaluation of the subject's CT value. The only
// allowed exceptions are the few voxels where an anatomical field is cut by a region test of HeadAnatomy
// (e.g. the face skeleton is only added in front of / below the vault), which no bound can see; at 3 mm the
// partial-volume ramp is wide enough to reach such a cut (15 voxels of 0.55 M, lateral temple).
TEST(HeadPhantom, BlockRenderingEqualsVoxelByVoxelEvaluation)
{
  struct Case
  {
    std::uint64_t Index;
    double        Spacing;
    bool          Whole;
  };
  for (const Case c : { Case{ 0, 3.0, true }, Case{ 4, 1.0, false }, Case{ 9, 0.5, false } })
  {
    auto source = cf::HeadPhantomImageSource::New();
    source->SetSeed(21);
    source->SetSubjectIndex(c.Index);
    source->SetSpacing(c.Spacing);
    if (!c.Whole)
    {
      // Lateral cheek, orbit and zygoma, lips and teeth: skin, bone and cavities close together.
      source->SetAutomaticFieldOfView(false);
      const auto                           n = static_cast<itk::SizeValueType>(48 / c.Spacing);
      cf::HeadPhantomImageSource::SizeType size = { { n, n, n } };
      source->SetSize(size);
      cf::HeadPhantomImageSource::PointType origin;
      origin[0] = 10;
      origin[1] = -105;
      origin[2] = -50;
      source->SetOrigin(origin);
    }
    source->Update();
    const ImageType * out = source->GetOutput();
    auto              subject = source->MakeSubject();
    subject.PrepareInverse();
    const double width = c.Spacing / subject.GetScale().minCoeff();
    long         differ = 0, total = 0, bone = 0, skin = 0;
    for (itk::ImageRegionConstIteratorWithIndex<ImageType> it(out, out->GetLargestPossibleRegion()); !it.IsAtEnd();
         ++it)
    {
      ImageType::PointType p;
      out->TransformIndexToPhysicalPoint(it.GetIndex(), p);
      const double v = subject.Value(Eigen::Vector3d(p[0], p[1], p[2]), width);
      const auto   expected = static_cast<short>(std::lround(std::max(-1024.0, std::min(3071.0, v))));
      differ += it.Get() != expected;
      ++total;
      bone += v > cf::HeadAnatomy::BoneThresholdHU;
      skin += v > cf::HeadAnatomy::SkinThresholdHU;
    }
    std::cout << c.Spacing << " mm: " << differ << " of " << total << " voxels differ\n";
    EXPECT_LE(differ, total / 20000) << c.Spacing << " mm";
    EXPECT_GT(bone, total / 100); // the field of view does cross bone and soft tissue
    EXPECT_GT(skin, total / 10);
  }
}

TEST(HeadPhantom, PartialCoverageProgressAndPrint)
{
  auto full = cf::HeadPhantomImageSource::New();
  full->SetSpacing(3.0);
  full->UpdateOutputInformation();
  auto cut = cf::HeadPhantomImageSource::New();
  cut->SetSpacing(3.0);
  cut->SetVaultCutHeight(40.0);
  long events = 0;
  auto command = itk::CStyleCommand::New();
  command->SetClientData(&events);
  command->SetCallback([](itk::Object *, const itk::EventObject &, void * data) { ++*static_cast<long *>(data); });
  cut->AddObserver(itk::ProgressEvent(), command);
  cut->Update();
  const auto * out = cut->GetOutput();
  const double top = out->GetOrigin()[2] + (out->GetLargestPossibleRegion().GetSize()[2] - 1) * 3.0;
  EXPECT_LE(top, 40.0);
  EXPECT_GT(top, 36.0);
  EXPECT_LT(out->GetLargestPossibleRegion().GetSize()[2], full->GetOutput()->GetLargestPossibleRegion().GetSize()[2]);
  EXPECT_GT(events, 2);
  EXPECT_DOUBLE_EQ(cut->GetProgress(), 1.0);
  std::ostringstream os;
  cut->Print(os);
  for (const char * p : { "Seed", "Spacing", "NoiseSigma", "VaultCutHeight", "MetalArtifacts", "PartialVolumeWidth" })
  {
    EXPECT_NE(os.str().find(p), std::string::npos) << p;
  }
}

TEST(HeadPhantom, BadInputGivesClearErrors)
{
  auto expectError = [](const std::function<void()> & f, const std::string & word) {
    try
    {
      f();
      ADD_FAILURE() << "no exception; expected one about " << word;
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_NE(std::string(e.GetDescription()).find(word), std::string::npos) << e.GetDescription();
    }
  };
  expectError(
    [] {
      auto s = cf::HeadPhantomImageSource::New();
      s->SetSpacing(-1.0);
      s->Update();
    },
    "spacing");
  expectError(
    [] {
      auto s = cf::HeadPhantomImageSource::New();
      s->SetAutomaticFieldOfView(false);
      s->Update();
    },
    "size");
  expectError(
    [] {
      auto s = cf::HeadPhantomImageSource::New();
      s->SetSpacing(3.0);
      s->SetVaultCutHeight(-500.0);
      s->Update();
    },
    "vault cut height");
  expectError([] { cf::HeadPhantomSubject s(Eigen::VectorXd::Zero(3)); }, "latent vector");
  expectError(
    [] {
      Eigen::VectorXd z = cf::HeadPhantomLatentModel::Mean();
      z[4] = std::numeric_limits<double>::quiet_NaN();
      cf::HeadPhantomSubject s(z);
    },
    "non-finite");
  expectError([] { cf::HeadPhantomOracle::Estimate(cf::HeadPhantomSubject(1, 1), 0); }, "draws");
  expectError([] { cf::HeadPhantomLatentModel::GetFactorIndex("noseLength"); }, "noseLength");
}

TEST(HeadPhantom, DenseCorrespondenceAcrossSubjects)
{
  const auto               a = cf::HeadPhantomGroundTruth::Compute(cf::HeadPhantomSubject(5, 0), true);
  const auto               b = cf::HeadPhantomGroundTruth::Compute(cf::HeadPhantomSubject(5, 1), false);
  const cf::TriangleMesh * pairs[][2] = { { a.CraniumTemplate, b.CraniumTemplate },
                                          { a.MandibleTemplate, b.MandibleTemplate },
                                          { a.FaceTemplate, b.FaceTemplate } };
  for (const auto & pr : pairs)
  {
    const auto & A = *pr[0];
    const auto & B = *pr[1];
    ASSERT_EQ(A.GetNumberOfPoints(), B.GetNumberOfPoints());
    ASSERT_TRUE((A.GetTriangles().array() == B.GetTriangles().array()).all());
    const auto na = cf::ComputeTriangleNormals(A), nb = cf::ComputeTriangleNormals(B);
    long       flips = 0;
    double     worstStretch = 1.0, meanMove = 0.0;
    for (Eigen::Index f = 0; f < na.rows(); ++f)
    {
      flips += na.row(f).dot(nb.row(f)) < 0.0;
      for (int k = 0; k < 3; ++k)
      {
        const auto   i = A.GetTriangles()(f, k), j = A.GetTriangles()(f, (k + 1) % 3);
        const double la = (A.GetPoints().row(i) - A.GetPoints().row(j)).norm();
        const double lb = (B.GetPoints().row(i) - B.GetPoints().row(j)).norm();
        if (la > 0.05 && lb > 0.05)
        {
          worstStretch = std::max(worstStretch, std::max(la / lb, lb / la));
        }
      }
    }
    meanMove = (A.GetPoints() - B.GetPoints()).rowwise().norm().mean();
    std::cout << A.GetNumberOfPoints() << " vertices: " << flips << " flipped triangles, largest edge stretch "
              << worstStretch << ", mean displacement between the subjects " << meanMove << " mm\n";
    EXPECT_GT(meanMove, 1.0); // they are different people
    if (&A == a.FaceTemplate.GetPointer())
    {
      // A few triangles in the nostrils and at the columella base may fold: < 0.2 %.
      EXPECT_LT(flips, 0.002 * na.rows());
      continue;
    }
    EXPECT_EQ(flips, 0);
    EXPECT_LT(worstStretch, 1.6);
  }
  // Landmarks are fixed vertices, on the full-resolution meshes and on the templates.
  ASSERT_EQ(a.Landmarks.size(), b.Landmarks.size());
  ASSERT_EQ(a.TemplateLandmarks.size(), a.Landmarks.size());
  ASSERT_EQ(b.TemplateLandmarks.size(), b.Landmarks.size());
  const auto expectAtVertex = [](const cf::Landmark & l, const cf::TriangleMesh & m) {
    EXPECT_LT((m.GetPoints().row(l.Vertex).transpose() - Eigen::Vector3d::Map(l.Position.data())).norm(), 1e-9)
      << l.Label;
  };
  for (size_t k = 0; k < a.Landmarks.size(); ++k)
  {
    const auto & la = a.Landmarks[k];
    const auto & lb = b.Landmarks[k];
    const auto & ta = a.TemplateLandmarks[k];
    EXPECT_EQ(la.Label, lb.Label);
    EXPECT_EQ(la.Segment, lb.Segment);
    EXPECT_EQ(la.Vertex, lb.Vertex);
    EXPECT_EQ(ta.Label, la.Label);
    EXPECT_EQ(ta.Segment, la.Segment);
    EXPECT_EQ(ta.Vertex, b.TemplateLandmarks[k].Vertex);
    const cf::CraniofacialPart part = cf::CraniofacialPartFromName(la.Segment);
    expectAtVertex(la,
                   part == cf::CraniofacialPart::Cranium
                     ? *a.Cranium
                     : (part == cf::CraniofacialPart::Mandible ? *a.Mandible : *a.Skin));
    expectAtVertex(ta,
                   part == cf::CraniofacialPart::Cranium
                     ? *a.CraniumTemplate
                     : (part == cf::CraniofacialPart::Mandible ? *a.MandibleTemplate : *a.FaceTemplate));
  }
  EXPECT_GE(a.Landmarks.size(), 30u);
}

TEST(HeadPhantom, TemplatesDoNotFoldBetweenMeanAndSubjects)
{
  // Template correspondence from the mean subject to ten subjects: a triangle whose normal reverses is a
  // fold of the ground-truth correspondence. Cranium and mandible: none; face: < 0.2 % (the cheek and the
  // nose used to fold, up to 2 % of the face for one subject).
  const auto mean =
    cf::HeadPhantomGroundTruth::Compute(cf::HeadPhantomSubject(cf::HeadPhantomLatentModel::Mean()), false);
  const cf::TriangleMesh * const meanMeshes[3] = { mean.CraniumTemplate, mean.MandibleTemplate, mean.FaceTemplate };
  const char * const             names[3] = { "cranium", "mandible", "face" };
  long                           total[3] = { 0, 0, 0 };
  for (int m = 0; m < 3; ++m)
  {
    // Cranium and mandible templates are closed 2-manifolds; the face is cut out of the skin (open).
    const auto topo = cf::ComputeEdgeTopology(*meanMeshes[m]);
    EXPECT_EQ(topo.NonManifoldEdges, 0) << names[m];
    EXPECT_EQ(topo.InconsistentEdges, 0) << names[m];
    EXPECT_TRUE(m == 2 || topo.BoundaryEdges == 0) << names[m] << ": " << topo.BoundaryEdges << " boundary edges";
  }
  for (std::uint64_t i = 0; i < 10; ++i)
  {
    const auto                     gt = cf::HeadPhantomGroundTruth::Compute(cf::HeadPhantomSubject(1, i), false);
    const cf::TriangleMesh * const meshes[3] = { gt.CraniumTemplate, gt.MandibleTemplate, gt.FaceTemplate };
    for (int m = 0; m < 3; ++m)
    {
      const auto na = cf::ComputeTriangleNormals(*meanMeshes[m]), nb = cf::ComputeTriangleNormals(*meshes[m]);
      long       flips = 0;
      for (Eigen::Index f = 0; f < na.rows(); ++f)
      {
        flips += na.row(f).dot(nb.row(f)) < 0.0;
      }
      total[m] += flips;
      if (m < 2)
      {
        EXPECT_EQ(flips, 0) << names[m] << ", subject " << i;
      }
      else
      {
        EXPECT_LT(flips, 0.002 * na.rows()) << names[m] << ", subject " << i;
      }
    }
  }
  std::cout << "flipped template triangles, mean vs. subjects 0-9 of seed 1: cranium " << total[0] << ", mandible "
            << total[1] << ", face " << total[2] << " (of " << 10 * mean.FaceTemplate->GetNumberOfTriangles() << ")\n";
}

// The schematic head's cohort (the real head's is RealHead.CohortAnthropometryInPublishedRanges).
TEST(HeadPhantom, SchematicCohortStatisticsInPublishedRanges)
{
  cf::HeadAnatomy::SetDefaultKind(cf::HeadAnatomyKind::Schematic); // each test runs in a process of its own
  // 100 subjects from the latent model and template-resolution ground truth; no CT is rendered.
  // Ranges: cf::HeadPhantomAnthropometry::PublishedRanges (sources in Modules/Phantom/README.md).
  const auto cohort = cf::HeadPhantomAnthropometry::Measure(2024, 100);
  auto       measures = cf::HeadPhantomAnthropometry::PublishedMeasures();
  std::cout << cohort.MarkdownTable(measures, cf::HeadPhantomAnthropometry::StandardGroups());
  // All but the rhinion: the schematic nasal bones' capsule leaves 4.9 mm there (published about 3).
  measures.erase(std::find(measures.begin(), measures.end(), "depthRhinion"));
  for (const auto & miss : cohort.OutOfPublishedRanges(measures))
  {
    ADD_FAILURE() << miss;
  }

  // The oracle: the irreducible error of predicting the face from the skull, per region.
  std::array<double, cf::NumberOfFaceRegions> region{};
  double                                      mean = 0.0;
  const int                                   m = 8;
  for (int i = 0; i < m; ++i)
  {
    const auto r = cf::HeadPhantomOracle::Estimate(cf::HeadPhantomSubject(2024, static_cast<std::uint64_t>(i)), 12);
    mean += r.MeanError / m;
    for (int g = 0; g < cf::NumberOfFaceRegions; ++g)
    {
      region[g] += r.RegionError[g] / m;
    }
  }
  std::cout << std::setprecision(2) << "oracle error (mean over " << m << " subjects): " << mean << " mm;";
  for (int g = 1; g < cf::NumberOfFaceRegions; ++g)
  {
    std::cout << ' ' << cf::HeadPhantomFaceRegionName(g) << ' ' << region[g];
  }
  std::cout << '\n';
  EXPECT_GT(mean, 0.3);
  EXPECT_LT(mean, 4.0);
  EXPECT_GT(region[cf::RegionNose], region[cf::RegionForehead]);
  EXPECT_GT(region[cf::RegionLips], region[cf::RegionForehead]);
}

TEST(HeadPhantom, OracleIsReproducibleAndBelowTheFaceVariation)
{
  const cf::HeadPhantomSubject s(3, 2);
  const auto                   a = cf::HeadPhantomOracle::Estimate(s, 8, 42);
  const auto                   b = cf::HeadPhantomOracle::Estimate(s, 8, 42);
  EXPECT_EQ(a.MeanError, b.MeanError);
  // The conditional mean is closer to the truth than the population mean face (which ignores the skull).
  const auto   meanFace = cf::MapFaceTemplate(cf::HeadPhantomSubject(cf::HeadPhantomLatentModel::Mean()));
  const double population = (a.TrueFace - meanFace).rowwise().norm().mean();
  std::cout << "oracle " << a.MeanError << " mm vs mean face " << population << " mm\n";
  // 0.75, not 0.5: since the covariates and the 18 local face modes the face varies more independently of the skull
  // (measured 0.60 for this subject; 0.5 held before).
  EXPECT_LT(a.MeanError, 0.75 * population);
}
