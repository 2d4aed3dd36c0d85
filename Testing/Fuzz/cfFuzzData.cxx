#include "cfFuzzData.h"

#include "cfCraniofacialCohortFitter.h"
#include "cfCraniofacialTemplates.h"
#include "cfFaceCovariateModel.h"
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfFacePredictionCalibrator.h"
#include "cfImageIO.h"
#include "cfLandmarkIO.h"
#include "cfMacro.h"
#include "cfMeshFileWriter.h"
#include "cfOctreeTrilinearTransform.h"
#include "cfShapeModelHDF5IO.h"
#include "cfShapeModelTestData.h"
#include "cfSyntheticMeshes.h"

#include "itkImageRegionIteratorWithIndex.h"
#include "itkTransformFileWriter.h"

#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>
#include <gdcmImageWriter.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <random>

namespace fs = std::filesystem;

namespace cf
{
namespace fuzz
{
namespace
{
// Few points and voxels: libFuzzer executes small inputs many times faster, and mutations hit the headers more often.
TriangleMesh::Pointer
SmallMesh(double radius = 40.0)
{
  return test::Sphere(radius, 5);
}

using ImageType = itk::Image<short, 3>;

ImageType::Pointer
SmallImage(unsigned int slices)
{
  auto                  image = ImageType::New();
  ImageType::RegionType region;
  region.SetSize({ { 6, 5, slices } });
  image->SetRegions(region);
  image->Allocate();
  const double spacing[3] = { 0.8, 0.9, 1.5 };
  const double origin[3] = { -2.4, 10.0, -30.0 };
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  short value = -1000;
  for (itk::ImageRegionIteratorWithIndex<ImageType> it(image, region); !it.IsAtEnd(); ++it, value += 37)
  {
    it.Set(value);
  }
  return image;
}

void
WriteMeshAs(const std::string & path, bool binary, int version = 42)
{
  auto writer = MeshFileWriter::New();
  writer->SetInput(SmallMesh());
  writer->SetFileName(path);
  writer->SetBinary(binary);
  writer->SetFileVersion(version);
  writer->Update();
}

LandmarkSet
SmallLandmarks()
{
  LandmarkSet set;
  set.Name = "F";
  set.Add("nasion", { 1.5, -80.25, 20.0 }, "soft tissue nasion");
  set.Add("pogonion", { 0.0, -75.0, -60.5 });
  set.Add("tragus,left", { 70.0, 0.0, 0.0 }, "a label with a comma");
  return set;
}

ShapeModel::Pointer
SmallModel(ShapeSampleSet::Pointer & samples)
{
  auto            rep = test::MakeCraniofacialRepresenter(3);
  auto            truth = test::MakeGaussianShapeModel(rep, 2, 0.3, 1);
  std::mt19937_64 g(1);
  samples = truth.DrawSamples(6, g);
  auto model = test::BuildModel(samples, 2);
  model->SetLandmarks({ { "nasion", {}, "", "face", 2 }, { "gnathion", {}, "", "mandible", 1 } });
  return model;
}

/** Sex, age and BMI of SmallModel's six subjects (one unknown BMI). */
std::vector<FaceCovariateValues>
SmallCovariates()
{
  std::vector<FaceCovariateValues> v(6);
  for (size_t i = 0; i < v.size(); ++i)
  {
    v[i].Set(FaceCovariate::Sex, i % 2 ? 1.0 : -1.0, "seed");
    v[i].Set(FaceCovariate::Age, 30.0 + 5.0 * static_cast<double>(i), "seed");
    if (i != 2)
    {
      v[i].Set(FaceCovariate::BodyMassIndex, 20.0 + static_cast<double>(i), "seed");
    }
  }
  return v;
}

void
WriteTransform(const std::string & path)
{
  OctreeTrilinearTransform::RegisterWithTransformFactory();
  auto                                     t = OctreeTrilinearTransform::New();
  OctreeTrilinearTransform::InputPointType origin;
  origin[0] = -50;
  origin[1] = -40;
  origin[2] = -30;
  t->SetGrid(origin, 100.0, 2);
  t->ActivateCells(0, { 0 });
  t->ActivateCells(1, { 0, 3, 5 });
  auto p = t->GetParameters();
  for (unsigned int i = 0; i < p.GetSize(); ++i)
  {
    p[i] += 0.01 * static_cast<double>(i % 7);
  }
  t->SetParameters(p);
  auto writer = itk::TransformFileWriterTemplate<double>::New();
  writer->SetInput(t);
  writer->SetFileName(path);
  writer->Update();
}

void
WriteText(const fs::path & path, const std::string & text)
{
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out)
  {
    cfThrowMacro(path.string() << ": cannot write");
  }
}
} // namespace

const std::vector<std::string> &
HarnessNames()
{
  static const std::vector<std::string> names{ "vtk",         "vtp",          "stl",       "ply",         "obj",
                                               "mrkjson",     "fcsv",         "model",     "calibration", "covariates",
                                               "transformh5", "transformtfm", "templates", "cohortlist",  "nrrd",
                                               "mha",         "nii",          "niigz",     "dicom" };
  return names;
}

void
WriteTemplatesFolder(const std::string & folder)
{
  CraniofacialTemplates t;
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    t.Meshes[p] = SmallMesh(40.0 + 10.0 * p);
    t.Landmarks[p] = { Landmark{ "L" + std::to_string(p), { 0.0, 0.0, 40.0 + 10.0 * p }, "" } };
  }
  t.Write(folder, ".vtk", "cfFuzzSeeds");
}

std::vector<std::string>
WriteDICOMFolder(const std::string & folder)
{
  WriteDICOMSeries(SmallImage(3), folder);
  std::vector<std::string> files;
  for (const auto & e : fs::directory_iterator(folder))
  {
    files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

void
WriteCohortFiles(const std::string & folder)
{
  fs::create_directories(fs::path(folder) / "s1");
  WriteImage(SmallImage(2).GetPointer(), (fs::path(folder) / "a.nrrd").string());
  WriteImage(SmallImage(2).GetPointer(), (fs::path(folder) / "s1" / "ct.nrrd").string());
}

void
WriteSeeds(const std::string & harness, const std::string & folder)
{
  const fs::path dir(folder);
  fs::create_directories(dir);
  const auto file = [&dir](const std::string & name) { return (dir / name).string(); };
  if (harness == "vtk")
  {
    WriteMeshAs(file("v42-binary.vtk"), true, 42);
    WriteMeshAs(file("v42-ascii.vtk"), false, 42);
    WriteMeshAs(file("v51-binary.vtk"), true, 51);
    WriteMeshAs(file("v51-ascii.vtk"), false, 51);
  }
  else if (harness == "vtp" || harness == "stl" || harness == "ply")
  {
    WriteMeshAs(file("binary." + harness), true);
    WriteMeshAs(file("ascii." + harness), false);
  }
  else if (harness == "obj")
  {
    WriteMeshAs(file("mesh.obj"), false);
  }
  else if (harness == "mrkjson" || harness == "fcsv")
  {
    const std::string ext = harness == "fcsv" ? ".fcsv" : ".mrk.json";
    WriteLandmarks(SmallLandmarks(), file("lps" + ext), CoordinateSystem::LPS);
    WriteLandmarks(SmallLandmarks(), file("ras" + ext), CoordinateSystem::RAS);
  }
  else if (harness == "model" || harness == "calibration")
  {
    ShapeSampleSet::Pointer samples;
    auto                    model = SmallModel(samples);
    if (harness == "model")
    {
      ShapeModelHDF5IO::Write(model, file("model.h5"));
      return;
    }
    auto calibrator = FacePredictionCalibrator::New();
    calibrator->SetSamples(samples);
    calibrator->SetModelBuilder([](const ShapeSampleSet * s) { return test::BuildModel(s, 2); });
    calibrator->SetKnownSegments({ "cranium", "mandible" });
    calibrator->SetTargetSegment("face");
    calibrator->SetNumberOfFolds(2);
    calibrator->Compute();
    FacePredictionCalibrationHDF5IO::Write(model, calibrator->GetCalibrationFor(model), file("calibrated.h5"));
    FacePredictionCalibrationHDF5IO::Write(model, std::nullopt, file("uncalibrated.h5"));
    // With covariates: their model's group and a calibration given them.
    FacePredictionCalibrationHDF5IO::Contents contents;
    contents.Calibrations = { calibrator->GetCalibrationFor(model), calibrator->GetCalibrationFor(model) };
    contents.Calibrations[1].KnownCovariates = { "sex", "age", "bmi" };
    contents.Covariates = FaceCovariateModel::Estimate(*model, SmallCovariates());
    FacePredictionCalibrationHDF5IO::Write(model, contents, file("covariates.h5"));
  }
  else if (harness == "covariates")
  {
    std::vector<std::string> subjects;
    for (size_t i = 0; i < SmallCovariates().size(); ++i)
    {
      subjects.push_back("subject_" + std::to_string(i));
    }
    WriteFaceCovariateTable(file("covariates.csv"), subjects, SmallCovariates());
    WriteText(dir / "spreadsheet.csv",
              "\xEF\xBB\xBFSubject,Sex,Age,BMI,Notes\r\ns1,M,34.5,22.1,\"a, b\"\r\ns2,f,,NA,\r\n\"s 3\",,61,31,x\r\n");
  }
  else if (harness == "transformh5" || harness == "transformtfm")
  {
    WriteTransform(file(harness == "transformh5" ? "octree.h5" : "octree.tfm"));
  }
  else if (harness == "templates")
  {
    const fs::path tmp = dir / ".templates";
    fs::remove_all(tmp);
    WriteTemplatesFolder(tmp.string());
    fs::copy_file(tmp / "template.json", dir / "template.json", fs::copy_options::overwrite_existing);
    fs::remove_all(tmp);
  }
  else if (harness == "cohortlist")
  {
    WriteText(dir / "files.txt", "a.nrrd\ns1\n");
    WriteText(dir / "comments.txt", "# subjects of a cohort\n\na.nrrd\ns1/ct.nrrd\n");
  }
  else if (harness == "nrrd" || harness == "mha" || harness == "nii")
  {
    WriteImage(SmallImage(4).GetPointer(), file("raw." + harness), false);
    WriteImage(SmallImage(4).GetPointer(), file("compressed." + harness), true);
  }
  else if (harness == "niigz")
  {
    WriteImage(SmallImage(4).GetPointer(), file("ct.nii.gz"), true);
  }
  else if (harness == "dicom")
  {
    const fs::path tmp = dir / ".series";
    fs::remove_all(tmp);
    const auto slices = WriteDICOMFolder(tmp.string());
    fs::copy_file(slices[1], dir / "slice.dcm", fs::copy_options::overwrite_existing);
    // ITK's GDCM IO writes implicit VR; the same slice in explicit VR little endian (GDCM's own conversion, as
    // gdcmconv does) reaches the explicit-VR reading, where GDCM has most of its asserts.
    gdcm::ImageReader reader;
    reader.SetFileName(slices[1].c_str());
    gdcm::ImageChangeTransferSyntax change;
    change.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
    gdcm::ImageWriter writer;
    if (!reader.Read() || (change.SetInput(reader.GetImage()), !change.Change()))
    {
      cfThrowMacro(slices[1] << ": cannot convert to explicit VR for the dicom seeds");
    }
    writer.SetFile(reader.GetFile());
    writer.SetImage(change.GetOutput());
    writer.SetFileName((dir / "slice-explicit.dcm").string().c_str());
    if (!writer.Write())
    {
      cfThrowMacro(dir.string() << ": cannot write slice-explicit.dcm for the dicom seeds");
    }
    fs::remove_all(tmp);
  }
  else
  {
    cfThrowMacro("no fuzz harness named '" << harness << "'");
  }
}
} // namespace fuzz
} // namespace cf
