// Example: a head CT -> cranium, mandible and skin surfaces.
//
//   cfExampleCTToSurfaces [CT] [output folder]
//
// CT is any volume ITK reads (NRRD, MetaImage, NIfTI, a DICOM series folder) in Hounsfield units. Without it
// (or with "-") the program renders a synthetic head in-process with cf::HeadPhantomImageSource, at 1.5 mm so that
// it runs in a few seconds. The three surfaces are written as cranium.vtk, mandible.vtk and skin.vtk (legacy
// VTK, LPS millimetres, readable by 3D Slicer) into the output folder (default: the current folder).
//
// For the phantom the example also checks its result against the phantom's ground truth (the exact surfaces
// the CT was rendered from): the median distance from the ground-truth template vertices to each extracted
// surface must be below half a voxel, or the program fails (see "The phantom as test data" in
// Documentation/CppGuide.md).
#include "cfCraniofacialSurfacesFilter.h" // Surface: the composite CT -> 3 meshes filter
#include "cfHeadPhantomGroundTruth.h"     // Phantom: ground-truth meshes of a subject
#include "cfHeadPhantomImageSource.h"     // Phantom: the synthetic CT
#include "cfImageIO.h"                    // IO: cf::ReadImage
#include "cfMeshIO.h"                     // IO: cf::WriteMesh / cf::ReadMesh

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

namespace
{
using ImageType = itk::Image<short, 3>;
using SurfacesFilterType = cf::CraniofacialSurfacesFilter<ImageType>;

// Distances from every `stride`-th vertex of `truth` to the surface `mesh` (exact point-triangle distances; a
// subsample keeps the brute-force search fast), sorted.
std::vector<double>
DistancesToSurface(const cf::TriangleMesh & truth, const cf::TriangleMesh & mesh, cf::TriangleMesh::IndexType stride)
{
  std::vector<double> d;
  for (cf::TriangleMesh::IndexType i = 0; i < truth.GetNumberOfPoints(); i += stride)
  {
    d.push_back(cf::PointToMeshDistance(truth.GetPoints().row(i).transpose(), mesh));
  }
  std::sort(d.begin(), d.end());
  return d;
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc > 1 && argv[1][0] == '-' && argv[1][1] != '\0') // --help, --xml, ...: not options of this example
  {
    std::cerr << "usage: cfExampleCTToSurfaces [CT file | -] [output folder]" << std::endl;
    return 1;
  }
  const std::string ctPath = argc > 1 ? argv[1] : "-";
  const std::string outputFolder = argc > 2 ? argv[2] : ".";
  const bool        usePhantom = (ctPath == "-");
  // 1.5 mm keeps the run to a few seconds. At 2 mm the phantom's jaws were not separated with the default erosion
  // (2 voxels), and with 3 voxels only part of the mandible came out (3.9k instead of about 11k vertices).
  constexpr double phantomSpacing = 1.5; // mm
  try
  {
    // 1. The CT volume: a file, or subject 0 of phantom cohort 2024 rendered at 1.5 mm.
    ImageType::Pointer ct;
    if (usePhantom)
    {
      auto phantom = cf::HeadPhantomImageSource::New();
      phantom->SetSeed(2024);
      phantom->SetSubjectIndex(0);
      phantom->SetSpacing(phantomSpacing);
      phantom->Update();
      ct = phantom->GetOutput();
      std::cout << "CT: phantom subject 0 of cohort 2024, " << phantomSpacing << " mm" << std::endl;
    }
    else
    {
      ct = cf::ReadImage<ImageType>(ctPath);
      std::cout << "CT: " << ctPath << std::endl;
    }
    const auto size = ct->GetLargestPossibleRegion().GetSize();
    std::cout << "  " << size[0] << " x " << size[1] << " x " << size[2] << " voxels" << std::endl;

    // 2. The surfaces filter. Parameters are set with ITK Set methods; nothing runs before Update().
    auto surfaces = SurfacesFilterType::New();
    surfaces->SetInput(ct);
    surfaces->SetInputName(usePhantom ? "phantom CT" : ctPath); // used in error messages
    if (usePhantom)
    {
      // The phantom's CT crosses 300 HU exactly on the bone ground truth and -400 HU on the skin ground truth,
      // so use those values as they are (Fixed: no histogram analysis).
      surfaces->SetThresholdMode(SurfacesFilterType::ThresholdModeType::Fixed);
      surfaces->SetBoneThreshold(300.0);
      surfaces->SetSkinThreshold(-400.0);
    }
    // Otherwise the defaults: Automatic thresholds (bone 300 HU, skin -500 HU, mapped through the histogram's
    // air and soft-tissue peaks when the data are not calibrated), automatic mandible separation.
    surfaces->Update();

    std::cout << "thresholds: bone " << surfaces->GetChosenBoneThreshold() << ", skin "
              << surfaces->GetChosenSkinThreshold() << std::endl;

    // 3. Write the outputs. WriteMesh writes to a temporary name and renames it, so a failed run leaves no partial
    // file. A mandible that could not be separated is not an error: its output is empty and the cranium holds the
    // whole skull (e.g. VTK's headsq, 64 x 64 x 93 voxels); it is then not written.
    std::filesystem::create_directories(outputFolder);
    const char * names[3] = { "cranium", "mandible", "skin" };
    for (unsigned int i = 0; i < 3; ++i)
    {
      const cf::TriangleMesh * mesh = surfaces->GetOutput(i);
      if (mesh->GetNumberOfPoints() == 0)
      {
        std::cout << names[i] << ": not separated, not written (the cranium holds the whole skull)" << std::endl;
        continue;
      }
      const std::string path = (std::filesystem::path(outputFolder) / (std::string(names[i]) + ".vtk")).string();
      cf::WriteMesh(mesh, path);
      // Read the file back: what a user (or Slicer) gets is what was computed.
      const auto back = cf::ReadMesh(path);
      std::cout << names[i] << ": " << mesh->GetNumberOfPoints() << " vertices, " << mesh->GetNumberOfTriangles()
                << " triangles -> " << path << " (read back: " << back->GetNumberOfPoints() << " vertices)"
                << std::endl;
      if (back->GetNumberOfPoints() != mesh->GetNumberOfPoints())
      {
        std::cerr << path << ": written mesh does not match the computed one" << std::endl;
        return 1;
      }
    }

    // 4. Phantom only: compare with the ground truth (template-resolution meshes: a few thousand vertices each).
    if (usePhantom)
    {
      const cf::HeadPhantomSubject     subject(2024, 0);
      const cf::HeadPhantomGroundTruth truth = cf::HeadPhantomGroundTruth::Compute(subject, false);
      const cf::TriangleMesh * truths[3] = { truth.CraniumTemplate, truth.MandibleTemplate, truth.FaceTemplate };
      bool                     ok = true;
      for (unsigned int i = 0; i < 3; ++i)
      {
        // The median is tested, robust to the few vertices in sub-voxel features and to local defects of the
        // phantom's face ground truth (Modules/Phantom/README.md, Known limitations); the mean is printed too.
        if (surfaces->GetOutput(i)->GetNumberOfPoints() == 0)
        {
          std::cout << names[i] << ": no surface FAIL" << std::endl;
          ok = false;
          continue;
        }
        const std::vector<double> d = DistancesToSurface(*truths[i], *surfaces->GetOutput(i), 3);
        const double              median = d[d.size() / 2];
        const double              mean = std::accumulate(d.begin(), d.end(), 0.0) / d.size();
        const bool                pass = median < 0.5 * phantomSpacing;
        ok = ok && pass;
        std::cout << names[i] << ": distance from the ground truth: median " << std::fixed << std::setprecision(3)
                  << median << " mm (limit " << 0.5 * phantomSpacing << " mm), mean " << mean << " mm "
                  << (pass ? "PASS" : "FAIL") << std::endl;
      }
      if (!ok)
      {
        return 1;
      }
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e.GetDescription() << std::endl;
    return 1;
  }
  return 0;
}
