// Builds the real-head data the phantom ships (Modules/Phantom/data/RealHead/) from the real skull surface in
// ../shared/data/real-skull: the skull in LPS millimetres on the phantom's Frankfurt frame, split into cranium and
// mandible, and both parts as signed distance grids. Run by Testing/Tools/RealHead/make_real_head_data.sh.
//
//   cfMakeRealHeadData skull.obj phantom-templates/ output-folder/ [work-folder/]
//
// The steps (Documentation/RealHead.md explains the choices):
//  1. the raw mesh (+y superior, +z anterior, +x left, arbitrary units) → LPS with the README's rough scale;
//  2. the schematic phantom's mean cranium + mandible templates fitted onto the fused skull (similarity, then a
//     coarse octree): their 26 bone landmarks land on the real skull;
//  3. the similarity that best maps those landmarks onto the schematic mean's puts the real skull in the phantom's
//     frame (origin between the porions on the Frankfurt horizontal) at the size of the phantom's mean, which the
//     phantom's tests hold to published craniometric means; the Frankfurt plane and the mid-sagittal plane are
//     then levelled exactly from porion, orbitale and the paired landmarks;
//  4. the fused skull is cut into cranium and mandible along the surface midway between the fitted cranium and
//     mandible templates (signed distances), which runs along the occlusal contact and through the temporo-
//     mandibular joints, leaving a gap;
//  5. each part's signed distance is sampled on a grid (int16, 1/100 mm, narrow band exact, clamped far away).
#include "cfRealHeadTools.h"

#include "cfCraniofacialTemplates.h"
#include "cfImageIO.h"
#include "cfMeshIO.h"
#include "cfMeshMeasures.h"
#include "cfMeshToMeshRegistrationFilter.h"
#include "cfVTKImageBridge.h"
#include "cfVTKMeshBridge.h"

#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkBinaryThresholdImageFilter.h>
#include <itkImageRegionIteratorWithIndex.h>
#include <itkLinearInterpolateImageFunction.h>
#include <itkMorphologicalWatershedFromMarkersImageFilter.h>
#include <itkMultiThreaderBase.h>
#include <itkSignedMaurerDistanceMapImageFilter.h>
#include <itkSmoothingRecursiveGaussianImageFilter.h>

#include <vtkFlyingEdges3D.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkImplicitPolyDataDistance.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataConnectivityFilter.h>
#include <vtkImageStencilToImage.h>
#include <vtkPolyDataNormals.h>
#include <vtkPolyDataToImageStencil.h>
#include <vtkSmartPointer.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace
{
using namespace cf::realhead;

Vec3
BoxCentre(const TriangleMesh & m)
{
  return 0.5 * (m.GetPoints().colwise().minCoeff() + m.GetPoints().colwise().maxCoeff()).transpose();
}

// Signed distance to a closed mesh (negative inside), one evaluator per thread.
class SignedDistance
{
public:
  explicit SignedDistance(const TriangleMesh & mesh)
  {
    auto normals = vtkSmartPointer<vtkPolyDataNormals>::New();
    normals->SetInputData(cf::TriangleMeshToPolyData(mesh));
    normals->ComputeCellNormalsOn();
    normals->ComputePointNormalsOn();
    normals->SplittingOff();
    normals->ConsistencyOn();
    normals->AutoOrientNormalsOn();
    normals->Update();
    m_PolyData = normals->GetOutput();
  }
  vtkImplicitPolyDataDistance *
  Evaluator()
  {
    thread_local std::map<const SignedDistance *, vtkSmartPointer<vtkImplicitPolyDataDistance>> cache;
    auto &                                                                                      e = cache[this];
    if (!e)
    {
      std::lock_guard<std::mutex> lock(m_Mutex);
      e = vtkSmartPointer<vtkImplicitPolyDataDistance>::New();
      e->SetInput(m_PolyData);
    }
    return e;
  }
  double
  operator()(const Vec3 & x)
  {
    double p[3] = { x.x(), x.y(), x.z() };
    return this->Evaluator()->EvaluateFunction(p);
  }

private:
  vtkSmartPointer<vtkPolyData> m_PolyData;
  std::mutex                   m_Mutex;
};

// The grids hold the signed distance in steps of Step mm, clamped to +-Clamp mm (farther is "at least Clamp").
constexpr double Step = 0.05;
constexpr double Clamp = 8.0;
constexpr double EnvelopeRadius = 12.0; // mm
// The skin is the envelope offset by up to ~30 mm of tissue: its grid stays exact farther out, on a coarser grid
// (it is smooth).
constexpr double EnvelopeClamp = 40.0;
constexpr double EnvelopeSpacing = 1.5;
// Gaussian smoothing (mm) of the envelope's distance map: less leaves the voxel steps as rings on the skin.
constexpr double EnvelopeSmoothing = 3.0;

// Samples f (mm) on a grid over `box` with spacing h (int16, in steps of Step mm). f is evaluated exactly on a coarse
// grid (4h) and, at the fine grid, only where the coarse values say the surface is within `band` mm; farther away the
// coarse interpolation stands in (the phantom only needs the sign and a lower bound of |f| there).
ShortImage::Pointer
SampleField(const std::function<double(const Vec3 &)> & f, const std::array<double, 6> & box, double h, double band)
{
  ShortImage::Pointer     image = ShortImage::New();
  ShortImage::SizeType    size;
  ShortImage::PointType   origin;
  ShortImage::SpacingType spacing;
  for (int k = 0; k < 3; ++k)
  {
    size[k] = static_cast<itk::SizeValueType>(std::ceil((box[k + 3] - box[k]) / h)) + 1;
    origin[k] = box[k];
    spacing[k] = h;
  }
  image->SetRegions(size);
  image->SetOrigin(origin);
  image->SetSpacing(spacing);
  image->Allocate();
  const int           c = 4;
  const size_t        nx = size[0], ny = size[1], nz = size[2];
  const size_t        cx = (nx - 1) / c + 2, cy = (ny - 1) / c + 2, cz = (nz - 1) / c + 2;
  std::vector<double> coarse(cx * cy * cz);
  auto                threader = itk::MultiThreaderBase::New();
  threader->ParallelizeArray(
    0,
    cz,
    [&](itk::SizeValueType k) {
      for (size_t j = 0; j < cy; ++j)
      {
        for (size_t i = 0; i < cx; ++i)
        {
          coarse[i + cx * (j + cy * k)] = f(Vec3(box[0] + i * c * h, box[1] + j * c * h, box[2] + k * c * h));
        }
      }
    },
    nullptr);
  short * v = image->GetBufferPointer();
  threader->ParallelizeArray(
    0,
    nz,
    [&](itk::SizeValueType k) {
      for (size_t j = 0; j < ny; ++j)
      {
        for (size_t i = 0; i < nx; ++i)
        {
          const size_t i0 = i / c, j0 = j / c, k0 = k / c;
          const double u = double(i % c) / c, w = double(j % c) / c, t = double(k % c) / c;
          double       interpolated = 0.0, nearest = 1e9;
          for (int d = 0; d < 8; ++d)
          {
            const double value = coarse[(i0 + (d & 1)) + cx * ((j0 + ((d >> 1) & 1)) + cy * (k0 + (d >> 2)))];
            interpolated += value * ((d & 1) ? u : 1 - u) * (((d >> 1) & 1) ? w : 1 - w) * ((d >> 2) ? t : 1 - t);
            nearest = std::min(nearest, std::abs(value));
          }
          const double d = nearest < band + c * h ? f(Vec3(box[0] + i * h, box[1] + j * h, box[2] + k * h))
                                                  : std::copysign(std::max(band, std::abs(interpolated)), interpolated);
          v[i + nx * (j + ny * k)] = static_cast<short>(std::lround(std::max(-Clamp, std::min(Clamp, d)) / Step));
        }
      }
    },
    nullptr);
  return image;
}

// Where the watershed floods from: 1 = surely cranium, 2 = surely mandible, 0 = to be decided. Phantom frame (LPS,
// origin between the porions): the cranium above the joints and the maxilla above the upper teeth' crowns; the
// mandible below the lower teeth' crowns and the condylar necks below the glenoid fossae.
unsigned char
Marker(const Vec3 & x)
{
  const double ax = std::abs(x.x());
  const bool   joint = ax > 44.0 && ax < 62.0 && x.y() > -24.0 && x.y() < -2.0;
  if (x.z() > (joint ? -10.0 : -5.0) || (x.z() > -50.0 && (x.y() < -45.0 || (ax < 30.0 && x.y() < -20.0))))
  {
    return 1;
  }
  const bool condylarNeck = joint && x.z() < -13.0 && x.z() > -40.0;
  const bool coronoid = ax > 36.0 && ax < 50.0 && x.y() > -40.0 && x.y() < -22.0 && x.z() < -22.0 && x.z() > -45.0;
  if (x.z() < -74.0 || condylarNeck || coronoid)
  {
    return 2;
  }
  return 0;
}

// Cranium (1) and mandible (2) labels of the fused solid's voxels: a watershed of the solid's distance map flooded
// from the markers, so that the two floods meet where the solid is thinnest between them (the occlusal contact
// and the joints).
LabelImage::Pointer
SplitLabels(const LabelImage * solid)
{
  auto distance = SignedDistanceMap(solid);
  auto markers = LabelImage::New();
  markers->CopyInformation(solid);
  markers->SetRegions(solid->GetLargestPossibleRegion());
  markers->Allocate();
  itk::ImageRegionIteratorWithIndex<LabelImage> it(markers, markers->GetLargestPossibleRegion());
  const unsigned char *                         in = solid->GetBufferPointer();
  float *                                       dv = distance->GetBufferPointer();
  for (size_t n = 0; !it.IsAtEnd(); ++it, ++n)
  {
    LabelImage::PointType x;
    markers->TransformIndexToPhysicalPoint(it.GetIndex(), x);
    if (!in[n])
    {
      dv[n] = 1000.0f; // air is flooded last
    }
    it.Set(in[n] ? Marker(Vec3(x[0], x[1], x[2])) : 0);
  }
  auto ws = itk::MorphologicalWatershedFromMarkersImageFilter<FloatImage, LabelImage>::New();
  ws->SetInput(distance);
  ws->SetMarkerImage(markers);
  ws->SetMarkWatershedLine(false);
  ws->SetFullyConnected(false);
  ws->Update();
  LabelImage::Pointer labels = ws->GetOutput();
  unsigned char *     lv = labels->GetBufferPointer();
  for (size_t n = 0; n < labels->GetLargestPossibleRegion().GetNumberOfPixels(); ++n)
  {
    lv[n] = in[n] ? lv[n] : 0;
  }
  return labels;
}

LabelImage::Pointer
Select(const LabelImage * labels, unsigned char value)
{
  auto t = itk::BinaryThresholdImageFilter<LabelImage, LabelImage>::New();
  t->SetInput(labels);
  t->SetLowerThreshold(value);
  t->SetUpperThreshold(value);
  t->SetInsideValue(1);
  t->SetOutsideValue(0);
  t->Update();
  return t->GetOutput();
}

double
Distance(const std::map<std::string, Vec3> & l, const char * a, const char * b)
{
  return (l.at(a) - l.at(b)).norm();
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 4)
  {
    std::cerr << "usage: cfMakeRealHeadData skull.obj phantom-templates/ output-folder/ [work-folder/]\n";
    return 2;
  }
  try
  {
    const std::string out = argv[3];
    const std::string work = argc > 4 ? argv[4] : out;
    auto              raw = cf::ReadMesh(argv[1]);
    auto              templates = cf::CraniofacialTemplates::Read(argv[2]);
    const auto *      cranium = templates.GetMesh(cf::CraniofacialPart::Cranium);
    const auto *      mandible = templates.GetMesh(cf::CraniofacialPart::Mandible);
    auto              bone = Merge(*cranium, *mandible);
    cf::LandmarkList  boneLandmarks = templates.GetLandmarks(cf::CraniofacialPart::Cranium);
    for (const auto & l : templates.GetLandmarks(cf::CraniofacialPart::Mandible))
    {
      boneLandmarks.push_back(l);
    }
    const auto mean = ToMap(boneLandmarks);

    // 1. Raw → LPS (x, −z, y) with the README's rough scale; box centre on the template's.
    Eigen::Matrix3d a;
    a << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    a *= 15.5;
    auto       skull = Transformed(*raw, a, Vec3::Zero());
    const Vec3 shift = BoxCentre(*bone) - BoxCentre(*skull);
    skull = Transformed(*skull, Eigen::Matrix3d::Identity(), shift);
    Eigen::Affine3d total = Eigen::Translation3d(shift) * Eigen::Affine3d(a); // raw file -> phantom frame
    std::cerr << "real skull: " << skull->GetNumberOfPoints() << " vertices\n";

    // 2.-3. Fit, then the landmark similarity into the phantom frame; twice, the second from the first's frame.
    for (int pass = 0; pass < 2; ++pass)
    {
      const Fit                f = FitTemplate(bone, boneLandmarks, skull, 3, false);
      std::vector<std::string> labels;
      for (const auto & l : f.Landmarks)
      {
        labels.push_back(l.first);
      }
      Eigen::Matrix3Xd src(3, labels.size()), dst(3, labels.size());
      for (size_t i = 0; i < labels.size(); ++i)
      {
        src.col(i) = f.Landmarks.at(labels[i]);
        dst.col(i) = mean.at(labels[i]);
      }
      const Eigen::Matrix4d s = Eigen::umeyama(src, dst, true);
      skull = Transformed(*skull, s.topLeftCorner<3, 3>(), s.topRightCorner<3, 1>());
      total = Eigen::Affine3d(s) * total;
      std::cerr << "pass " << pass << ": scale " << s.topLeftCorner<3, 3>().col(0).norm() << "\n";
    }
    cf::WriteMesh(skull, work + "/skull_aligned.vtk");
    const Fit fitted = FitTemplate(bone, boneLandmarks, skull, 5, false);
    cf::WriteMesh(fitted.Mesh, work + "/fitted_bone.vtk");
    std::ofstream lm(work + "/landmarks.txt");
    for (const auto & l : fitted.Landmarks)
    {
      lm << l.second.transpose() << "\n";
      std::cerr << "  " << std::setw(20) << l.first << " " << l.second.transpose() << "   (mean "
                << mean.at(l.first).transpose() << ")\n";
    }
    std::cerr << "g-op " << Distance(fitted.Landmarks, "glabella", "opisthocranion") << ", eu-eu "
              << Distance(fitted.Landmarks, "euryon_L", "euryon_R") << ", zy-zy "
              << Distance(fitted.Landmarks, "zygion_L", "zygion_R") << ", n-gn "
              << Distance(fitted.Landmarks, "nasion", "gnathion") << "\n";

    // 4. Split: watershed labels of the fused solid's lower part; the cut is the surface midway between the
    // cranium and mandible labels.
    const std::array<double, 6> lower{ { -80, -110, -110, 80, 45, 10 } };
    auto                        solid = Voxelize(*skull, lower, 0.5);
    auto                        labels = SplitLabels(solid);
    cf::WriteImage(labels.GetPointer(), work + "/split_labels.nrrd");
    auto craniumSide = SignedDistanceMap(Select(labels, 1));
    auto mandibleSide = SignedDistanceMap(Select(labels, 2));
    using Interpolator = itk::LinearInterpolateImageFunction<FloatImage>;
    auto ic = Interpolator::New();
    ic->SetInputImage(craniumSide);
    auto im = Interpolator::New();
    im->SetInputImage(mandibleSide);
    SignedDistance skullDistance(*skull);
    const double   gap = 1.0;
    const auto     bisector = [&](const Vec3 & x) {
      FloatImage::PointType p;
      for (int k = 0; k < 3; ++k)
      {
        p[k] = x[k];
      }
      if (!ic->IsInsideBuffer(p))
      {
        return -100.0; // the box holds the whole mandible
      }
      return 0.5 * (ic->Evaluate(p) - im->Evaluate(p));
    };
    const auto craniumField = [&](const Vec3 & x) { return std::max(skullDistance(x), bisector(x) + 0.5 * gap); };
    const auto mandibleField = [&](const Vec3 & x) { return std::max(skullDistance(x), -bisector(x) + 0.5 * gap); };
    const auto nc = cranium->GetNumberOfPoints();
    std::vector<TriangleMesh::IndexType> craniumTriangles, mandibleTriangles;
    for (TriangleMesh::IndexType f = 0; f < fitted.Mesh->GetNumberOfTriangles(); ++f)
    {
      (fitted.Mesh->GetTriangles()(f, 0) < nc ? craniumTriangles : mandibleTriangles).push_back(f);
    }
    auto fittedCranium = cf::ExtractTriangles(*fitted.Mesh, craniumTriangles);
    auto fittedMandible = cf::ExtractTriangles(*fitted.Mesh, mandibleTriangles);

    // 5. Grids over each part's box (from the fitted template, with a margin).
    const double h = 1.0;
    for (int part = 0; part < 2; ++part)
    {
      const auto & m = part == 0 ? *fittedCranium : *fittedMandible;
      const auto   box = GridBox(m, 15.0);
      const auto   grid = SampleField(part == 0 ? std::function<double(const Vec3 &)>(craniumField)
                                              : std::function<double(const Vec3 &)>(mandibleField),
                                    box,
                                    h,
                                    6.0);
      cf::WriteImage(grid.GetPointer(), out + (part == 0 ? "/cranium_distance.nrrd" : "/mandible_distance.nrrd"));
      auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
      fe->SetInputData(cf::ImageToVTKImageData(grid.GetPointer()));
      fe->SetValue(0, 0.0);
      auto cc = vtkSmartPointer<vtkPolyDataConnectivityFilter>::New();
      cc->SetInputConnection(fe->GetOutputPort());
      cc->SetExtractionModeToAllRegions();
      cc->ColorRegionsOn();
      cc->Update();
      std::cerr << "  components: " << cc->GetNumberOfExtractedRegions() << "\n";
      cc->SetExtractionModeToLargestRegion();
      cc->Update();
      cf::WriteMesh(cf::PolyDataToTriangleMesh(cc->GetOutput()),
                    work + (part == 0 ? "/cranium_surface.vtk" : "/mandible_surface.vtk"));
      std::cerr << (part == 0 ? "cranium" : "mandible") << " grid " << grid->GetLargestPossibleRegion().GetSize()
                << "\n";
    }
    // The bone envelope the skin drapes over: the fused skull closed with a ball of radius r (orbits, aperture, the
    // notches between the parts and the fossae filled), smoothed; a signed distance like the others.
    {
      const double r = EnvelopeRadius;
      const auto   box = GridBox(*skull, r + 45.0);
      auto         dilated = SignedDistanceMap(Voxelize(*skull, box, EnvelopeSpacing));
      auto         mask = LabelImage::New();
      mask->CopyInformation(dilated);
      mask->SetRegions(dilated->GetLargestPossibleRegion());
      mask->Allocate();
      for (size_t n = 0; n < mask->GetLargestPossibleRegion().GetNumberOfPixels(); ++n)
      {
        mask->GetBufferPointer()[n] = dilated->GetBufferPointer()[n] < r ? 1 : 0;
      }
      auto closed = SignedDistanceMap(mask);
      auto smooth = itk::SmoothingRecursiveGaussianImageFilter<FloatImage, FloatImage>::New();
      smooth->SetInput(closed);
      smooth->SetSigma(EnvelopeSmoothing);
      smooth->Update();
      auto envelope = ShortImage::New();
      envelope->CopyInformation(closed);
      envelope->SetRegions(closed->GetLargestPossibleRegion());
      envelope->Allocate();
      for (size_t n = 0; n < envelope->GetLargestPossibleRegion().GetNumberOfPixels(); ++n)
      {
        const double e = smooth->GetOutput()->GetBufferPointer()[n] + r;
        envelope->GetBufferPointer()[n] =
          static_cast<short>(std::lround(std::max(-EnvelopeClamp, std::min(EnvelopeClamp, e)) / Step));
      }
      cf::WriteImage(envelope.GetPointer(), out + "/envelope_distance.nrrd");
    }

    // 6. What the phantom reads besides the grids, and what the tests need to redo the conversion.
    nlohmann::json d;
    d["source"] = { { "file", "skull.obj" },
                    { "description", "outer surface of a real human skull (cranium with the mandible in occlusion)" },
                    { "licence", "CC BY 3.0" },
                    { "attribution", "YahooJAPAN (Thingiverse thing 182365), remeshed copy from odedstein/meshes" } };
    std::vector<std::vector<double>> m(4, std::vector<double>(4));
    for (int i = 0; i < 4; ++i)
    {
      for (int j = 0; j < 4; ++j)
      {
        m[i][j] = total.matrix()(i, j);
      }
    }
    d["rawToPhantom"] = m;
    d["rawToPhantomScale"] = std::cbrt(total.linear().determinant());
    d["distanceStep"] = Step;
    d["distanceClamp"] = Clamp;
    d["occlusalGap"] = gap;
    d["grids"] = { { "cranium", "cranium_distance.nrrd" },
                   { "mandible", "mandible_distance.nrrd" },
                   { "envelope", "envelope_distance.nrrd" } };
    d["envelopeRadius"] = EnvelopeRadius;
    d["envelopeClamp"] = EnvelopeClamp;
    d["envelopeSmoothing"] = EnvelopeSmoothing;
    nlohmann::json landmarks = nlohmann::json::object();
    for (const auto & l : fitted.Landmarks)
    {
      landmarks[l.first] = { l.second.x(), l.second.y(), l.second.z() };
    }
    d["fittedLandmarks"] = landmarks;
    nlohmann::json schematic = nlohmann::json::object();
    for (const auto & l : mean)
    {
      schematic[l.first] = { l.second.x(), l.second.y(), l.second.z() };
    }
    d["schematicLandmarks"] = schematic; // the same landmarks on the schematic mean
    d["measures"] = { { "g-op", Distance(fitted.Landmarks, "glabella", "opisthocranion") },
                      { "eu-eu", Distance(fitted.Landmarks, "euryon_L", "euryon_R") },
                      { "zy-zy", Distance(fitted.Landmarks, "zygion_L", "zygion_R") },
                      { "n-gn", Distance(fitted.Landmarks, "nasion", "gnathion") } };
    std::ofstream json(out + "/real_head.json");
    json << std::setw(2) << d << "\n";
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfMakeRealHeadData: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
