// ReconstructFace's raw paths (the CT; raw skull surfaces) on a HeadPhantom subject outside the cohort, with the
// model FitCraniofacialCohort built from the cohort's fitted meshes (fixture PipelineFittedCohort).
#include "cfPipelineCLITestHelpers.h"
#include "cfShapeModelHDF5IO.h"

using namespace cfPipelineTest;
namespace
{
const fs::path Model = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) / "PipelineCLI" / "fit" / "model.h5";

/** The template vertex id of each vertex of the model's face (its minimal fitting volume may be a subset). */
std::vector<cf::TriangleMesh::IndexType>
ModelFaceVertexIds()
{
  const cf::ShapeModel::Pointer            model = cf::ShapeModelHDF5IO::Read(Model.string());
  const cf::ShapeRepresenter *             r = model->GetRepresenter();
  const unsigned                           face = r->RequireSegment("face");
  std::vector<cf::TriangleMesh::IndexType> ids = r->GetSegmentTemplatePointIds(face);
  if (ids.empty())
  {
    for (cf::TriangleMesh::IndexType i = 0; i < r->GetSegmentTemplateNumberOfPoints(face); ++i)
    {
      ids.push_back(i);
    }
  }
  return ids;
}

/** Mean distance of the model-face vertices of `face` (template ids `ids`, or all when `face` has every template
 * vertex) to the same vertices of the true face. */
double
FaceError(const cf::TriangleMesh & face, const cf::TriangleMesh & truth,
          const std::vector<cf::TriangleMesh::IndexType> & ids)
{
  const bool full = face.GetNumberOfPoints() == truth.GetNumberOfPoints();
  EXPECT_TRUE(full || face.GetNumberOfPoints() == static_cast<decltype(face.GetNumberOfPoints())>(ids.size()));
  double sum = 0;
  for (std::size_t j = 0; j < ids.size(); ++j)
  {
    const auto row = full ? ids[j] : static_cast<cf::TriangleMesh::IndexType>(j);
    sum += (face.GetPoints().row(row) - truth.GetPoints().row(ids[j])).norm();
  }
  return sum / double(ids.size());
}

/** Mean error of taking a cohort subject's true face for the held-out one's: a prediction must beat it. */
double
OtherSubjectsFaceError(const cf::TriangleMesh & truth, const std::vector<cf::TriangleMesh::IndexType> & ids)
{
  double sum = 0;
  for (int i = 0; i < 4; ++i)
  {
    sum +=
      FaceError(*cf::ReadMesh((Data / "cohort" / ("subject_0000" + std::to_string(i)) / "face_template.vtk").string()),
                truth,
                ids);
  }
  return sum / 4.0;
}
} // namespace

// ReconstructFace from the CT (surfaces and template fits first) with the model of the cohort's fitted meshes, on a
// subject outside the cohort; then from the raw full-resolution skull surfaces (templates fitted onto them).
TEST(ReconstructFaceCLI, PredictsTheFaceFromACTOrRawSkullSurfaces)
{
  const fs::path dir = FreshTestFolder("PipelineCLI", "reconstruct");
  const fs::path subject = Data / "heldout" / "subject_00004";
  const auto     truth = cf::ReadMesh((subject / "face_template.vtk").string());
  const auto     ids = ModelFaceVertexIds();
  const double   baseline = OtherSubjectsFaceError(*truth, ids);

  CLIRunResult r =
    RunTimed(CF_RECONSTRUCT_CLI,
             Q(Model) + " " + Q(dir / "face_ct.vtk") + " --inputVolume " + Q(subject / "ct.nrrd") + " --templates " +
               Q(Templates) + " --skinThreshold -400 --outputCranium " + Q(dir / "cranium_ct.vtk"),
             dir);
  ASSERT_EQ(r.ExitCode, 0) << Errors(r);
  EXPECT_TRUE(r.StderrLines.empty()) << Errors(r);
  const double fromCT = FaceError(*cf::ReadMesh((dir / "face_ct.vtk").string()), *truth, ids);
  EXPECT_EQ(cf::ReadMesh((dir / "cranium_ct.vtk").string())->GetNumberOfPoints(),
            cf::ReadMesh((subject / "cranium_template.vtk").string())->GetNumberOfPoints());

  r = RunTimed(CF_RECONSTRUCT_CLI,
               Q(Model) + " " + Q(dir / "face_raw.vtk") + " --cranium " + Q(subject / "cranium.vtk") + " --mandible " +
                 Q(subject / "mandible.vtk") + " --templates " + Q(Templates),
               dir);
  ASSERT_EQ(r.ExitCode, 0) << Errors(r);
  EXPECT_TRUE(r.StderrLines.empty()) << Errors(r);
  const double fromSurfaces = FaceError(*cf::ReadMesh((dir / "face_raw.vtk").string()), *truth, ids);
  std::cout << "face error: from the CT " << fromCT << " mm, from raw skull surfaces " << fromSurfaces
            << " mm; another subject's face " << baseline << " mm\n";
  EXPECT_LT(fromCT, baseline);
  EXPECT_LT(fromSurfaces, baseline);

  // A raw surface without the templates: one line saying what to do.
  r = RunTimed(
    CF_RECONSTRUCT_CLI, Q(Model) + " " + Q(dir / "face_bad.vtk") + " --cranium " + Q(subject / "cranium.vtk"), dir);
  EXPECT_NE(r.ExitCode, 0);
  ASSERT_EQ(r.StderrLines.size(), 1u) << Errors(r);
  EXPECT_NE(r.StderrLines[0].find("vertices"), std::string::npos) << r.StderrLines[0];
  EXPECT_NE(r.StderrLines[0].find("--templates"), std::string::npos) << r.StderrLines[0];
  EXPECT_FALSE(fs::exists(dir / "face_bad.vtk"));
}

// A scan that is not a head CT (empty, a chest, the vault only, an MR image): one line saying what is wrong, a
// non-zero exit, no face written.
TEST(ReconstructFaceCLI, ScansThatAreNotAHeadCTAreOneLineErrors)
{
  const fs::path dir = FreshTestFolder("PipelineCLI", "reconstruct-notahead");
  for (const auto & [name, what] : WriteScansThatAreNotAHeadCT(dir))
  {
    const fs::path     face = dir / (name + "_face.vtk");
    const CLIRunResult r = RunTimed(CF_RECONSTRUCT_CLI,
                                    Q(Model) + " " + Q(face) + " --inputVolume " + Q(dir / (name + ".nrrd")) +
                                      " --templates " + Q(Templates) + " --skinThreshold -400",
                                    dir);
    EXPECT_NE(r.ExitCode, 0) << name;
    ASSERT_EQ(r.StderrLines.size(), 1u) << Errors(r);
    EXPECT_NE(r.StderrLines[0].find(what), std::string::npos) << r.StderrLines[0];
    EXPECT_FALSE(fs::exists(face)) << name;
  }
}
