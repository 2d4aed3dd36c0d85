#include "cfCraniofacialSurfacesFilter.h"
#include "cfOuterSkinMaskImageFilter.h"
#include "cfMeshMeasures.h"
#include "cfSurfaceTestUtilities.h"

#include "itkImageRegionIteratorWithIndex.h"

#include <limits>

#include <gtest/gtest.h>

namespace
{
using ShortImage = itk::Image<short, 3>;
using UShortImage = itk::Image<unsigned short, 3>;
using FilterType = cf::CraniofacialSurfacesFilter<ShortImage>;
using Phantom = cf::test::HeadPhantom;

FilterType::Pointer
MakeFilter(const ShortImage * image)
{
  auto f = FilterType::New();
  f->SetInput(image);
  f->SetThresholdMode(FilterType::ThresholdModeType::Fixed);
  f->SetBoneThreshold(300);
  f->SetSkinThreshold(-500);
  return f;
}

const ShortImage *
PhantomImage(bool touching)
{
  static ShortImage::Pointer images[2];
  auto &                     image = images[touching ? 1 : 0];
  if (!image)
  {
    Phantom p;
    p.Touching = touching;
    image = p.Make<ShortImage>();
  }
  return image;
}
} // namespace

TEST(CraniofacialSurfacesFilter, SeparatesDisconnectedMandibleAndDropsTableCavityAndVertebra)
{
  auto f = MakeFilter(PhantomImage(false));
  f->Update();
  EXPECT_EQ(f->GetSeparationMethod(), FilterType::SeparationType::Disconnected);

  const auto cranium = f->GetCraniumOutput()->GetBounds();
  EXPECT_NEAR(cranium[0], -Phantom::SkullA, 1.5);
  EXPECT_NEAR(cranium[1], Phantom::SkullA, 1.5);
  EXPECT_NEAR(cranium[3], Phantom::SkullB, 1.5);
  EXPECT_NEAR(cranium[4], -Phantom::SkullC, 1.5) << "the vertebra below must not be part of the cranium";
  EXPECT_TRUE(cf::ComputeEdgeTopology(*f->GetCraniumOutput()).IsClosedManifold());

  const auto   mandible = f->GetMandibleOutput()->GetBounds();
  const double outer = Phantom::MandibleR + Phantom::MandibleTube;
  EXPECT_NEAR(mandible[0], -outer, 1.5);
  EXPECT_NEAR(mandible[1], outer, 1.5);
  EXPECT_NEAR(mandible[2], -outer, 1.5);
  EXPECT_NEAR(mandible[4], Phantom::MandibleZ - Phantom::MandibleTube, 1.5);
  EXPECT_NEAR(mandible[5], Phantom::MandibleZ + Phantom::MandibleTube, 1.5);
  EXPECT_TRUE(cf::ComputeEdgeTopology(*f->GetMandibleOutput()).IsClosedManifold());
  EXPECT_GT(cf::ComputeEnclosedVolume(*f->GetMandibleOutput()), 0.0);

  // The vertebra (a 10 mm cylinder at y = 45 below z = -90) is kept apart, as other bone, for a pipeline that knows
  // the head's shape.
  ASSERT_GT(f->GetOtherBoneOutput()->GetNumberOfTriangles(), 0);
  const auto other = f->GetOtherBoneOutput()->GetBounds();
  EXPECT_NEAR(other[0], -10.0, 1.5);
  EXPECT_NEAR(other[1], 10.0, 1.5);
  EXPECT_NEAR(other[2], 35.0, 1.5);
  EXPECT_NEAR(other[3], 55.0, 1.5);
  EXPECT_NEAR(other[5], -90.0, 1.5);

  // Skin: no table behind the head (y up to the head's 100 mm, not the table's 112+), one outer surface, no
  // cavity surface, open only where the volume's bottom cuts the neck.
  const auto * skin = f->GetSkinOutput();
  const auto   b = skin->GetBounds();
  EXPECT_NEAR(b[3], Phantom::HeadCy + Phantom::HeadB, 1.5);
  EXPECT_NEAR(b[5], Phantom::HeadCz + Phantom::HeadC, 1.5);
  EXPECT_NEAR(b[4], -130.0, 0.5); // the volume border; smoothing may move vertices next to the rim slightly
  const Eigen::RowVector3d cavity(0.0, Phantom::CavityY, Phantom::CavityZ);
  EXPECT_GT((skin->GetPoints().rowwise() - cavity).rowwise().norm().minCoeff(), 10.0);
  const auto topology = cf::ComputeEdgeTopology(*skin);
  EXPECT_GT(topology.BoundaryEdges, 0);
  EXPECT_EQ(topology.NonManifoldEdges, 0);
  EXPECT_EQ(topology.InconsistentEdges, 0);
  for (Eigen::Index i = 0; i < skin->GetNumberOfPoints(); ++i)
  {
    if (skin->GetPoints()(i, 2) > -128.0)
    {
      const double y = skin->GetPoints()(i, 1);
      ASSERT_LT(y, Phantom::TableY - 5.0) << "a skin vertex on the table";
    }
  }
}

TEST(CraniofacialSurfacesFilter, SplitsTouchingJawsByErosionSeedsOrPlane)
{
  auto f = MakeFilter(PhantomImage(true));
  f->Update();
  ASSERT_EQ(f->GetSeparationMethod(), FilterType::SeparationType::Eroded);
  EXPECT_GE(f->GetMandibleSeparationFilter()->GetErosionRadiusUsed(), 1u);
  const auto   mandible = f->GetMandibleOutput()->GetBounds();
  const double outer = Phantom::MandibleR + Phantom::MandibleTube;
  EXPECT_NEAR(mandible[0], -outer, 1.5);
  EXPECT_NEAR(mandible[4], Phantom::MandibleZ - Phantom::MandibleTube, 1.5);
  // The bridges are split along the contact: the mandible reaches at most part way up them.
  EXPECT_LT(mandible[5], -55.0);
  EXPECT_GT(f->GetCraniumOutput()->GetBounds()[4], -Phantom::SkullC - 1.5 - 30.0);
  EXPECT_TRUE(cf::ComputeEdgeTopology(*f->GetMandibleOutput()).IsClosedManifold());

  // Seeds on the mandible pick it even with the position rule out of the way.
  FilterType::PointType seed;
  seed[0] = 0.0;
  seed[1] = -Phantom::MandibleR;
  seed[2] = Phantom::MandibleZ;
  f->SetMandibleSeeds({ seed });
  f->Update();
  EXPECT_EQ(f->GetSeparationMethod(), FilterType::SeparationType::Eroded);
  EXPECT_NEAR(f->GetMandibleOutput()->GetBounds()[2], -outer, 1.5);

  // No erosion allowed: not separated, an empty mandible and the whole skull as cranium.
  f->SetMaximumErosionRadius(0);
  f->Update();
  EXPECT_EQ(f->GetSeparationMethod(), FilterType::SeparationType::NotSeparated);
  EXPECT_EQ(f->GetMandibleOutput()->GetNumberOfPoints(), 0);
  EXPECT_NEAR(f->GetCraniumOutput()->GetBounds()[4], Phantom::MandibleZ - Phantom::MandibleTube, 1.5);

  // The manual fallback: a cutting plane at z = -70, mandible below.
  f->SetMandibleMethod(FilterType::MandibleMethodType::CuttingPlane);
  FilterType::PointType o;
  o.Fill(0.0);
  o[2] = -70.0;
  f->SetMandiblePlaneOrigin(o);
  FilterType::VectorType down;
  down.Fill(0.0);
  down[2] = -1.0;
  f->SetMandiblePlaneNormal(down);
  f->Update();
  EXPECT_EQ(f->GetSeparationMethod(), FilterType::SeparationType::CuttingPlane);
  EXPECT_LT(f->GetMandibleOutput()->GetBounds()[5], -68.0);
  EXPECT_NEAR(f->GetMandibleOutput()->GetBounds()[4], Phantom::MandibleZ - Phantom::MandibleTube, 1.5);
  EXPECT_GT(f->GetCraniumOutput()->GetBounds()[4], -72.0);
}

TEST(CraniofacialSurfacesFilter, UpdatesLazily)
{
  auto f = MakeFilter(PhantomImage(false));
  using cf::test::CountEvents;
  const itk::StartEvent                        start;
  auto                                         thresholds = CountEvents(f->GetThresholdsCalculator(), start);
  auto                                         separation = CountEvents(f->GetMandibleSeparationFilter(), start);
  auto                                         boneSurface = CountEvents(f->GetBoneSurfaceFilter(), start);
  auto                                         skinMask = CountEvents(f->GetSkinMaskFilter(), start);
  auto                                         skinSurface = CountEvents(f->GetSkinSurfaceFilter(), start);
  std::vector<cf::test::EventCounter::Pointer> smoothing, decimation;
  for (unsigned i = 0; i < 3; ++i)
  {
    smoothing.push_back(CountEvents(f->GetSmoothingFilter(i), start));
    decimation.push_back(CountEvents(f->GetDecimationFilter(i), start));
  }
  auto whole = CountEvents(f, start);

  f->Update();
  EXPECT_EQ(whole->Count, 1);
  EXPECT_EQ(thresholds->Count, 0) << "Fixed thresholds need no image statistics";
  EXPECT_EQ(separation->Count, 1);
  EXPECT_EQ(skinMask->Count, 1);
  for (unsigned i = 0; i < 3; ++i)
  {
    EXPECT_EQ(decimation[i]->Count, 1);
  }
  const auto skinPoints = f->GetSkinOutput()->GetNumberOfPoints();

  f->Update(); // nothing changed: nothing runs
  EXPECT_EQ(whole->Count, 1);
  EXPECT_EQ(separation->Count, 1);
  EXPECT_EQ(skinSurface->Count, 1);

  f->SetSkinThreshold(-300); // only the skin branch re-runs
  f->Update();
  EXPECT_EQ(whole->Count, 2);
  EXPECT_EQ(separation->Count, 1);
  EXPECT_EQ(boneSurface->Count, 1);
  EXPECT_EQ(smoothing[FilterType::Cranium]->Count, 1);
  EXPECT_EQ(decimation[FilterType::Mandible]->Count, 1);
  EXPECT_EQ(skinMask->Count, 2);
  EXPECT_EQ(skinSurface->Count, 2);
  EXPECT_EQ(smoothing[FilterType::Skin]->Count, 2);
  EXPECT_EQ(decimation[FilterType::Skin]->Count, 2);
  EXPECT_NE(f->GetSkinOutput()->GetNumberOfPoints(), skinPoints);

  f->SetCraniumTargetNumberOfPoints(3000); // only the cranium's decimation re-runs
  f->Update();
  EXPECT_EQ(separation->Count, 1);
  EXPECT_EQ(smoothing[FilterType::Cranium]->Count, 1);
  EXPECT_EQ(decimation[FilterType::Cranium]->Count, 2);
  EXPECT_EQ(skinMask->Count, 2);
  EXPECT_EQ(decimation[FilterType::Skin]->Count, 2);
  EXPECT_NEAR(static_cast<double>(f->GetCraniumOutput()->GetNumberOfPoints()), 3000.0, 60.0);
}

TEST(CraniofacialSurfacesFilter, ClipsSkinAndDecimatesToTargets)
{
  auto f = MakeFilter(PhantomImage(false));
  f->SetClipSkin(true);
  FilterType::PointType o;
  o.Fill(0.0);
  o[2] = -100.0;
  f->SetSkinPlaneOrigin(o);
  f->SetSkinTargetNumberOfPoints(2000);
  f->SetMandibleTargetNumberOfPoints(1100);
  f->Update();
  EXPECT_NEAR(f->GetSkinOutput()->GetBounds()[4], -100.0, 0.5);
  EXPECT_NEAR(static_cast<double>(f->GetSkinOutput()->GetNumberOfPoints()), 2000.0, 40.0);
  EXPECT_NEAR(static_cast<double>(f->GetMandibleOutput()->GetNumberOfPoints()), 1100.0, 22.0);
}

TEST(CraniofacialSurfacesFilter, ChoosesThresholdsForUncalibratedDataAndRejectsImpossibleOnes)
{
  // The same head stored without calibration (air at 0, as in VTK's headsq): Otsu's thresholds.
  Phantom p;
  auto    raw = p.Make<UShortImage>(nullptr, 1000.0);
  auto    f = cf::CraniofacialSurfacesFilter<UShortImage>::New();
  f->SetInput(raw);
  f->Update();
  EXPECT_TRUE(f->GetUsedOtsu());
  EXPECT_GT(f->GetChosenSkinThreshold(), 100.0);  // above air (0)
  EXPECT_LT(f->GetChosenSkinThreshold(), 1000.0); // below soft tissue (1040)
  EXPECT_GT(f->GetChosenBoneThreshold(), 1100.0); // above soft tissue
  EXPECT_LT(f->GetChosenBoneThreshold(), 2100.0); // below bone (2200)
  EXPECT_EQ(f->GetSeparationMethod(), cf::MandibleSeparationImageFilter<UShortImage>::SeparationType::Disconnected);

  // Calibrated data in Automatic mode use the fixed Hounsfield values.
  auto g = FilterType::New();
  g->SetInput(PhantomImage(false));
  g->Update();
  EXPECT_FALSE(g->GetUsedOtsu());
  EXPECT_EQ(g->GetChosenBoneThreshold(), 300.0);
  EXPECT_EQ(g->GetChosenSkinThreshold(), -500.0);

  auto h = MakeFilter(PhantomImage(false));
  h->SetInputName("head.nrrd");
  h->SetBoneThreshold(5000);
  try
  {
    h->Update();
    FAIL() << "a bone threshold above the data must be an error";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_EQ(std::string(e.GetDescription()).rfind("head.nrrd: no bone surface at threshold 5000", 0), 0u)
      << e.GetDescription();
  }
}

TEST(CraniofacialSurfacesFilter, RemovesATouchingHeadRestAndKeepsTheEars)
{
  Phantom p;
  p.HeadRestAndEar = true;
  const auto image = p.Make<ShortImage>();
  auto       f = MakeFilter(image);
  f->Update();
  // By default the plate under the head (y 99 to 103, 160 × 100 mm) goes but for its foot: where it pressed into the
  // head (a patch of about 25 × 35 mm around x = 0, z = -20) plate and head are one thick body; the ear stays.
  auto outsideTheFoot = [](const cf::TriangleMesh & skin) {
    long n = 0;
    for (Eigen::Index i = 0; i < skin.GetNumberOfPoints(); ++i)
    {
      const auto p = skin.GetPoints().row(i);
      n += p[1] > Phantom::HeadCy + Phantom::HeadB + 0.5 && (std::abs(p[0]) > 25.0 || std::abs(p[2] + 20.0) > 30.0);
    }
    return n;
  };
  EXPECT_EQ(outsideTheFoot(*f->GetSkinOutput()), 0) << "the head-rest is still on the skin";
  const auto b = f->GetSkinOutput()->GetBounds();
  EXPECT_NEAR(b[1], Phantom::EarX, 1.5) << "the ear must stay";
  EXPECT_NEAR(b[0], -Phantom::HeadA, 1.5);

  // Without the opening the plate is part of the skin; with a reach of 0 and no size test every thin part goes, the
  // ear too.
  f->SetSkinOpeningRadius(0.0);
  f->Update();
  EXPECT_NEAR(f->GetSkinOutput()->GetBounds()[3], Phantom::HeadRestY + 4, 1.5);
  EXPECT_GT(outsideTheFoot(*f->GetSkinOutput()), 1000);
  f->SetSkinOpeningRadius(2.5);
  f->SetSkinMaximumDistanceFromBone(0.0);
  f->Update();
  EXPECT_LT(f->GetSkinOutput()->GetBounds()[1], Phantom::HeadA + 3.0) << "every thin part goes";
}

TEST(OuterSkinGreyImageFilter, MasksInItsOwnBufferOrInPlaceWithTheSameResultAsTheLabelRoute)
{
  Phantom p;
  auto    image = p.Make<ShortImage>();
  auto    copy = cf::OuterSkinGreyImageFilter<ShortImage>::New();
  copy->SetInput(image);
  copy->SetSkinThreshold(-500);
  copy->Update();
  EXPECT_NE(copy->GetOutput()->GetBufferPointer(), image->GetBufferPointer());

  // The reference: the 8-bit mask and LabelIsoSurfaceMeshFilter, the route this filter replaces.
  auto mask = cf::OuterSkinMaskImageFilter<ShortImage>::New();
  mask->SetInput(image);
  mask->SetSkinThreshold(-500);
  auto label = cf::LabelIsoSurfaceMeshFilter<ShortImage>::New();
  label->SetInput(image);
  label->SetLabelImage(mask->GetOutput());
  label->SetIsoValue(-500);
  label->Update();
  auto iso = cf::IsoSurfaceMeshFilter<ShortImage>::New();
  iso->SetInput(copy->GetOutput());
  iso->SetIsoValue(-500);
  iso->Update();
  ASSERT_GT(label->GetOutput()->GetNumberOfPoints(), 1000);
  EXPECT_EQ(iso->GetOutput()->GetNumberOfPoints(), label->GetOutput()->GetNumberOfPoints());
  EXPECT_EQ(iso->GetOutput()->GetNumberOfTriangles(), label->GetOutput()->GetNumberOfTriangles());
  // The label route contours a crop: flying edges' float index coordinates then differ in the last bits.
  EXPECT_LT(cf::test::HausdorffDistance(*iso->GetOutput(), *label->GetOutput()), 1e-4);
  EXPECT_EQ(copy->GetNumberOfTissueVoxels(), mask->GetNumberOfTissueVoxels());

  // Every voxel: the table (outside, above the threshold) is pushed below it, the airway (inside, below it)
  // above it, the rest unchanged; the mask bytes left in the buffer by the expansion would break this.
  const auto * m = mask->GetOutput()->GetBufferPointer();
  const auto * g = copy->GetOutput()->GetBufferPointer();
  const auto * v = image->GetBufferPointer();
  const auto   n = image->GetBufferedRegion().GetNumberOfPixels();
  size_t       wrong = 0, pushedDown = 0, pushedUp = 0;
  for (size_t i = 0; i < n; ++i)
  {
    const bool reaches = v[i] >= -500;
    wrong += (m[i] == 1) != (g[i] >= -500);
    pushedDown += m[i] == 0 && reaches;
    pushedUp += m[i] == 1 && !reaches;
    wrong += (m[i] == 1) == reaches && g[i] != v[i];
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_GT(pushedDown, 0u) << "the table should be outside";
  EXPECT_GT(pushedUp, 0u) << "the airway should be inside";

  // In place: the same voxels, in the input's buffer, and the input is released afterwards.
  std::vector<short> expected(g, g + n);
  const short *      buffer = image->GetBufferPointer();
  auto               inPlace = cf::OuterSkinGreyImageFilter<ShortImage>::New();
  inPlace->SetInput(image);
  inPlace->SetSkinThreshold(-500);
  inPlace->InPlaceOn();
  inPlace->Update();
  EXPECT_EQ(inPlace->GetOutput()->GetBufferPointer(), buffer);
  EXPECT_EQ(image->GetBufferPointer(), nullptr);
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), inPlace->GetOutput()->GetBufferPointer()));
}

TEST(CraniofacialSurfacesFilter, ReleaseInputDataGivesTheSameSurfacesAndConsumesTheInput)
{
  const auto reference = MakeFilter(PhantomImage(false));
  reference->Update();

  Phantom p;
  auto    image = p.Make<ShortImage>();
  auto    f = MakeFilter(image);
  f->SetInputName("head.nrrd");
  f->ReleaseIntermediateDataOn();
  f->ReleaseInputDataOn();
  f->Update();
  EXPECT_EQ(image->GetBufferPointer(), nullptr) << "the skin stage should have taken over the CT's buffer";
  for (unsigned i = 0; i < 3; ++i)
  {
    EXPECT_EQ(f->GetOutput(i)->GetNumberOfPoints(), reference->GetOutput(i)->GetNumberOfPoints()) << i;
    EXPECT_LT(cf::test::HausdorffDistance(*f->GetOutput(i), *reference->GetOutput(i)), 1e-9) << i;
  }
  f->SetSkinThreshold(-300);
  try
  {
    f->Update();
    FAIL() << "an update after the input was consumed must fail";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_NE(std::string(e.GetDescription()).find("head.nrrd: the image holds no voxels"), std::string::npos)
      << e.GetDescription();
  }
}

TEST(CraniofacialSurfacesFilter, CutsTheSlicesAroundMetalOutOfEverySurface)
{
  // The test head with an amalgam ball (3071 HU, radius 2 mm) in the mandible's front: every surface loses the
  // region within 40 mm of it in its slices (4 mm across them), and keeps the rest.
  Phantom      p;
  auto         image = p.Make<ShortImage>();
  const double m[3] = { 0.0, -Phantom::MandibleR, Phantom::MandibleZ };
  for (itk::ImageRegionIteratorWithIndex<ShortImage> it(image, image->GetBufferedRegion()); !it.IsAtEnd(); ++it)
  {
    ShortImage::PointType q;
    image->TransformIndexToPhysicalPoint(it.GetIndex(), q);
    if (std::hypot(q[0] - m[0], q[1] - m[1], q[2] - m[2]) <= 2.0)
    {
      it.Set(3071);
    }
  }
  auto f = MakeFilter(image);
  f->Update();
  ASSERT_EQ(f->GetMetalArtifactRegions().size(), 1u);
  auto inRegion = [&](const cf::TriangleMesh & mesh) {
    long n = 0;
    for (Eigen::Index i = 0; i < mesh.GetNumberOfPoints(); ++i)
    {
      const auto v = mesh.GetPoints().row(i);
      n += std::abs(v[2] - m[2]) < 4.0 && std::hypot(v[0] - m[0], v[1] - m[1]) < 38.0;
    }
    return n;
  };
  EXPECT_EQ(inRegion(*f->GetMandibleOutput()), 0);
  EXPECT_EQ(inRegion(*f->GetSkinOutput()), 0);
  EXPECT_GT(f->GetMandibleOutput()->GetNumberOfPoints(), 1000) << "the rest of the mandible stays";

  f->SetMetalThreshold(std::numeric_limits<double>::infinity());
  f->Update();
  EXPECT_TRUE(f->GetMetalArtifactRegions().empty());
  EXPECT_GT(inRegion(*f->GetMandibleOutput()), 100);
}

TEST(CraniofacialSurfacesFilter, RefusesAnMRImageByTheDepthOfTheBoneUnderTheSkin)
{
  // A CT head: bone lies under centimetres of soft tissue, the skull under the scalp.
  auto ct = FilterType::New();
  ct->SetInput(PhantomImage(false));
  ct->Update();
  std::cout << "CT phantom: median soft-tissue depth " << ct->GetSoftTissueDepth() << " mm\n";
  EXPECT_GT(ct->GetSoftTissueDepth(), 3.0 * ct->GetMinimumSoftTissueDepth());

  // The same head as a T1 MR image shows it (not in Hounsfield units: air reads 20): a bright layer of fat right under
  // the skin, dark cortical bone, grey brain. Otsu's brightest class, taken for bone, is the fat.
  using P = Phantom;
  UShortImage::SizeType      size;
  UShortImage::SpacingType   spacing;
  UShortImage::PointType     origin;
  UShortImage::DirectionType direction;
  direction.SetIdentity();
  spacing.Fill(2.0);
  size[0] = 101;
  size[1] = 123;
  size[2] = 121;
  origin[0] = -100;
  origin[1] = -120;
  origin[2] = -130;
  auto mr = cf::test::SampleField<UShortImage>(size, spacing, origin, direction, [](const UShortImage::PointType & p) {
    const double x = p[0], y = p[1], z = p[2];
    double       v = 20.0;
    auto         put = [&v](double sd, double value) { v += P::Occupancy(sd) * (value - v); };
    const double head = P::EllipsoidDistance(x, y - P::HeadCy, z - P::HeadCz, P::HeadA, P::HeadB, P::HeadC);
    put(head, 500.0);
    put(std::max(head, -(head + 4.0)), 900.0); // subcutaneous fat
    const double outer = P::EllipsoidDistance(x, y, z, P::SkullA, P::SkullB, P::SkullC);
    const double inner = P::EllipsoidDistance(
      x, y, z, P::SkullA - P::SkullThickness, P::SkullB - P::SkullThickness, P::SkullC - P::SkullThickness);
    put(std::max(outer, -inner), 50.0);
    put(inner, 600.0);
    return v;
  });
  auto f = cf::CraniofacialSurfacesFilter<UShortImage>::New();
  f->SetInput(mr);
  f->SetInputName("t1.nrrd");
  try
  {
    f->Update();
    FAIL() << "an MR image must not pass for a head CT";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string message = e.GetDescription();
    EXPECT_EQ(message.rfind("t1.nrrd: not a head CT: the bone lies right under the skin", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  EXPECT_LT(f->GetSoftTissueDepth(), f->GetMinimumSoftTissueDepth());
  f->SetMinimumSoftTissueDepth(0.0); // the check off: the fat comes out as "bone"
  f->Update();
  EXPECT_GT(f->GetCraniumOutput()->GetNumberOfPoints(), 0);
}
