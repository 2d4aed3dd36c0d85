// The ShapeModel CLIs end to end on a synthetic cohort (cfMakeSyntheticCraniofacialCohort, 8 subjects from a
// known linear model): build a model, predict a face, evaluate; assertions on the results a user reads.
#include "../Common/cfCLITestRunner.h"
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfMeshIO.h"
#include "cfShapeModelHDF5IO.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <string>

namespace
{
namespace fs = std::filesystem;

// One folder per test: ctest runs the tests of this program in parallel processes.
fs::path Work;

struct Result
{
  int                                rc{ -1 };
  std::map<std::string, std::string> returns;
  std::string                        err;
  std::string                        out;
};

Result
RunCLI(const std::string & exe, const std::string & args)
{
  fs::create_directories(Work);
  const auto run = cf::regression::RunCLI(exe, args + " --quiet", Work, true);
  Result     r;
  r.rc = run.ExitCode;
  r.returns = run.Returns;
  r.out = run.Stdout;
  for (const auto & line : run.StderrLines)
  {
    r.err += line + "\n";
  }
  return r;
}

/** The face-prediction calibration a model file holds, if any. */
std::optional<cf::FacePredictionCalibration>
ReadCalibration(const fs::path & modelFile)
{
  std::optional<cf::FacePredictionCalibration> calibration;
  cf::FacePredictionCalibrationHDF5IO::Read(modelFile.string(), calibration);
  return calibration;
}

double
Number(const Result & r, const std::string & name)
{
  const auto it = r.returns.find(name);
  return it == r.returns.end() ? std::nan("") : std::stod(it->second);
}

void
MakeCohort(const fs::path & folder, int n, const std::string & defect = "")
{
  const std::string cmd =
    std::string(CF_COHORT_GENERATOR) + " " + folder.string() + " " + std::to_string(n) + " " + defect;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

class ShapeModelCLI : public ::testing::Test
{
protected:
  void
  SetUp() override
  {
    Work = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) / "ShapeModelCLIGTest" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(Work);
    fs::create_directories(Work);
    MakeCohort(Work / "cohort", 8);
  }
};

TEST_F(ShapeModelCLI, BuildModelReportsSubjectsModesVariance)
{
  const fs::path model = Work / "model.h5";
  Result r = RunCLI(CF_BUILD_CLI, (Work / "cohort").string() + " " + model.string() + " --retainedVariance 0.9");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(Number(r, "numberOfSubjects"), 8);
  const double modes = Number(r, "numberOfModesUsed");
  EXPECT_GE(modes, 1);
  EXPECT_LE(modes, 7);
  EXPECT_GE(Number(r, "retainedVarianceFraction"), 0.9);
  EXPECT_LE(Number(r, "retainedVarianceFraction"), 1.0 + 1e-12);
  auto m = cf::ShapeModelHDF5IO::Read(model.string());
  EXPECT_EQ(static_cast<double>(m->GetNumberOfModes()), modes);
  EXPECT_EQ(m->GetRepresenter()->GetNumberOfSegments(), 3u);
  // The face prediction is calibrated by 5-fold cross-validation (the default) and the result kept in the file.
  const auto calibration = ReadCalibration(model);
  ASSERT_TRUE(calibration);
  const auto & c = *calibration;
  EXPECT_EQ(c.NumberOfFolds, 5u);
  EXPECT_EQ(c.TargetSegment, "face");
  EXPECT_EQ(Number(r, "predictionNoiseVariance"), c.NoiseVariance);
  EXPECT_EQ(Number(r, "crossValidatedFaceError"), c.MeanError);
  EXPECT_GT(c.MeanError, 0.0);
  EXPECT_LE(c.MeanError, c.LeastSquaresMeanError) << "σ² = 0 (least squares) is a candidate";
  EXPECT_TRUE(c.SkullWarp.Enabled) << "calibrated for the posterior with the skull warp (the default)";
  EXPECT_GT(c.SkullWarp.ControlPoints, 0u);

  // Without calibration; an impossible number of folds is an error that writes nothing.
  r = RunCLI(CF_BUILD_CLI,
             (Work / "cohort").string() + " " + (Work / "uncalibrated.h5").string() + " --calibrationFolds 0");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(Number(r, "crossValidatedFaceError"), -1.0);
  EXPECT_FALSE(ReadCalibration(Work / "uncalibrated.h5"));
  r = RunCLI(CF_BUILD_CLI, (Work / "cohort").string() + " " + (Work / "bad.h5").string() + " --calibrationFolds 1");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("calibrationFolds"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(Work / "bad.h5"));
  // More folds than subjects: leave-one-out.
  r = RunCLI(CF_BUILD_CLI, (Work / "cohort").string() + " " + (Work / "loo.h5").string() + " --calibrationFolds 9");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto loo = ReadCalibration(Work / "loo.h5");
  ASSERT_TRUE(loo);
  EXPECT_EQ(loo->NumberOfFolds, 8u);
  // Too few subjects to calibrate at all: the model is written, uncalibrated, with a one-line warning.
  MakeCohort(Work / "three", 3);
  r = RunCLI(CF_BUILD_CLI, (Work / "three").string() + " " + (Work / "three.h5").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("not calibrated"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(Number(r, "crossValidatedFaceError"), -1.0);

  // A fixed number of modes and rigid alignment.
  r = RunCLI(CF_BUILD_CLI,
             (Work / "cohort").string() + " " + (Work / "model3.h5").string() + " --numberOfModes 3 --alignment rigid");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(Number(r, "numberOfModesUsed"), 3);
  EXPECT_LT(Number(r, "retainedVarianceFraction"), 1.0);
}

TEST_F(ShapeModelCLI, ReconstructFaceFromTrainingSkull)
{
  const fs::path model = Work / "model_all.h5";
  ASSERT_EQ(RunCLI(CF_BUILD_CLI, (Work / "cohort").string() + " " + model.string() + " --numberOfModes 6").rc, 0);
  const fs::path subject = Work / "cohort" / "subject_02";
  const fs::path face = Work / "face.vtk";
  Result         r = RunCLI(CF_RECONSTRUCT_CLI,
                    model.string() + " " + face.string() + " --cranium " + (subject / "cranium.vtk").string() +
                      " --mandible " + (subject / "mandible.vtk").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const double std = Number(r, "meanPredictedStd");
  EXPECT_TRUE(std::isfinite(std) && std > 0.0) << std;
  EXPECT_TRUE(std::isfinite(Number(r, "mahalanobisDistance")));
  EXPECT_EQ(r.returns["outsideModel"], "false");

  // The predicted face is close to the subject's true face (a training subject, in its own frame).
  auto predicted = cf::ReadMesh(face.string());
  auto truth = cf::ReadMesh((subject / "face.vtk").string());
  ASSERT_EQ(predicted->GetNumberOfPoints(), truth->GetNumberOfPoints());
  ASSERT_TRUE(predicted->HasPointData("PredictedStd"));
  const double error = (predicted->GetPoints() - truth->GetPoints()).rowwise().norm().mean();
  // Against the mean face of the cohort (the synthetic subjects share one frame).
  cf::TriangleMesh::PointArrayType meanFace = cf::TriangleMesh::PointArrayType::Zero(truth->GetNumberOfPoints(), 3);
  for (int i = 0; i < 8; ++i)
  {
    meanFace +=
      cf::ReadMesh((Work / "cohort" / ("subject_0" + std::to_string(i)) / "face.vtk").string())->GetPoints() / 8.0;
  }
  const double meanFaceError = (meanFace - truth->GetPoints()).rowwise().norm().mean();
  EXPECT_LT(error, 0.25 * meanFaceError) << "mean error " << error << " mm, mean face " << meanFaceError << " mm";

  // A model calibrated without the skull warp: ReconstructFace with it (the default) warns that the calibration
  // does not apply; with --noSkullWarp it is used, silently.
  const fs::path noWarp = Work / "model_nowarp.h5";
  ASSERT_EQ(
    RunCLI(CF_BUILD_CLI, (Work / "cohort").string() + " " + noWarp.string() + " --numberOfModes 6 --noSkullWarp").rc,
    0);
  const auto noWarpCalibration = ReadCalibration(noWarp);
  ASSERT_TRUE(noWarpCalibration);
  EXPECT_FALSE(noWarpCalibration->SkullWarp.Enabled);
  const std::string skull =
    " --cranium " + (subject / "cranium.vtk").string() + " --mandible " + (subject / "mandible.vtk").string();
  r = RunCLI(CF_RECONSTRUCT_CLI, noWarp.string() + " " + (Work / "face3.vtk").string() + skull);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("calibration"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = RunCLI(CF_RECONSTRUCT_CLI, noWarp.string() + " " + (Work / "face3.vtk").string() + skull + " --noSkullWarp");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const double noWarpError =
    (cf::ReadMesh((Work / "face3.vtk").string())->GetPoints() - truth->GetPoints()).rowwise().norm().mean();
  EXPECT_LT(noWarpError, 0.25 * meanFaceError) << noWarpError;

  for (const char * method : { "leastSquares", "pls" })
  {
    r = RunCLI(CF_RECONSTRUCT_CLI,
               model.string() + " " + (Work / "face2.vtk").string() + " --cranium " +
                 (subject / "cranium.vtk").string() + " --method " + method);
    EXPECT_EQ(r.rc, 0) << method << ": " << r.err;
  }
}

std::string
FileBytes(const fs::path & file)
{
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/** Issue 17 end to end: a covariate table into the model, a prediction given some covariates, posterior samples. */
TEST_F(ShapeModelCLI, CovariatesAndPosteriorSamples)
{
  {
    std::ofstream table(Work / "covariates.csv");
    table << "subject,sex,age,bmi\n";
    for (int i = 0; i < 8; ++i)
    {
      table << "subject_0" << i << "," << (i % 2 ? "male" : "F") << "," << 30 + 5 * i << ","
            << (i == 3 ? "" : std::to_string(20 + i)) << "\n";
    }
    table << "not_in_the_cohort,male,50,25\n";
  }
  const fs::path model = Work / "model_covariates.h5";
  // 6 modes, as ReconstructFaceFromTrainingSkull: with all 7 the cross-validation of so small a cohort chooses σ² = 0
  // (no uncertainty to draw samples from) with one compiler's rounding and not with another's.
  Result r = RunCLI(CF_BUILD_CLI,
                    (Work / "cohort").string() + " " + model.string() + " --numberOfModes 6 --covariates " +
                      (Work / "covariates.csv").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("1 row(s) for subjects not in the cohort"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  cf::FacePredictionCalibrationHDF5IO::Contents contents;
  cf::FacePredictionCalibrationHDF5IO::Read(model.string(), contents);
  ASSERT_TRUE(contents.Covariates);
  EXPECT_EQ(contents.Covariates->Names, (std::vector<std::string>{ "sex", "age", "bmi" }));
  ASSERT_EQ(contents.Calibrations.size(), 8u) << "the skull alone and the 7 sets of covariates";
  EXPECT_EQ(contents.Calibrations.back().KnownCovariates, (std::vector<std::string>{ "sex", "age", "bmi" }));

  const fs::path    subject = Work / "cohort" / "subject_02";
  const std::string skull =
    " --cranium " + (subject / "cranium.vtk").string() + " --mandible " + (subject / "mandible.vtk").string();
  const fs::path face = Work / "face.vtk";
  r = RunCLI(CF_RECONSTRUCT_CLI, model.string() + " " + face.string() + skull + " --sex female --age 40 --bmi 22");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  // Outside the training range: used, with one warning naming the range.
  r = RunCLI(CF_RECONSTRUCT_CLI, model.string() + " " + face.string() + skull + " --bmi 45");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("bmi 45 is outside the model's training range 20 to 27"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;

  // Samples: the files, their spread on the face, the same seed → the same files.
  const fs::path    samples = Work / "samples";
  const std::string sampling = " --samples 3 --sampleSeed 5 --outputSamples " + samples.string();
  r = RunCLI(CF_RECONSTRUCT_CLI, model.string() + " " + face.string() + skull + sampling);
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_GT(Number(r, "meanPredictedStd"), 0.0);
  ASSERT_TRUE(fs::exists(samples / "face_002.vtk"));
  EXPECT_FALSE(fs::exists(samples / "face_003.vtk"));
  EXPECT_TRUE(cf::ReadMesh(face.string())->HasPointData("SampleStd"));
  const std::string first = FileBytes(samples / "face_001.vtk");
  EXPECT_TRUE(first != FileBytes(samples / "face_002.vtk")) << "two draws, two faces";
  fs::remove_all(samples);
  ASSERT_EQ(RunCLI(CF_RECONSTRUCT_CLI, model.string() + " " + face.string() + skull + sampling).rc, 0);
  EXPECT_TRUE(FileBytes(samples / "face_001.vtk") == first) << "the same seed, the same file";

  // Bad input: one line, exit 1, nothing written.
  const fs::path out = Work / "bad_face.vtk";
  for (const std::string & bad : { std::string(" --sex x"),
                                   std::string(" --age 200"),
                                   std::string(" --samples 2"),
                                   " --method leastSquares --samples 2 --outputSamples " + (Work / "s2").string() })
  {
    r = RunCLI(CF_RECONSTRUCT_CLI, model.string() + " " + out.string() + skull + bad);
    EXPECT_NE(r.rc, 0) << bad;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << bad;
    EXPECT_FALSE(fs::exists(Work / "s2")) << bad;
  }
  // A quadratic design asked of 8 subjects: linear in age and BMI, and one warning line that says why.
  const fs::path quadratic = Work / "model_quadratic.h5";
  r = RunCLI(CF_BUILD_CLI,
             (Work / "cohort").string() + " " + quadratic.string() +
               " --numberOfModes 6 --covariateDegree 2 --covariates " + (Work / "covariates.csv").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("age² left out (8 subject(s) with a value, at least 20 needed for a square)"), std::string::npos)
    << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err; // and the row for no subject
  cf::FacePredictionCalibrationHDF5IO::Read(quadratic.string(), contents);
  ASSERT_TRUE(contents.Covariates);
  EXPECT_EQ(contents.Covariates->GetDegree(), 1u);
  // ν chosen by the calibration: one of the candidates, stored in the model, the choice printed; without a
  // calibration to choose, the given --covariateNoiseVariance.
  const fs::path chosen = Work / "model_chosen_nu.h5";
  r = RunCLI(CF_BUILD_CLI,
             (Work / "cohort").string() + " " + chosen.string() +
               " --numberOfModes 6 --covariateNoiseVarianceSelection crossValidated --covariates " +
               (Work / "covariates.csv").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("noise variance chosen by cross-validation, face error given all covariates: 0 -> "),
            std::string::npos)
    << r.out;
  cf::FacePredictionCalibrationHDF5IO::Read(chosen.string(), contents);
  ASSERT_TRUE(contents.Covariates);
  const auto nus = cf::FaceCovariateDesign::NoiseVarianceCandidates();
  EXPECT_NE(std::find(nus.begin(), nus.end(), contents.Covariates->NoiseVariance), nus.end())
    << contents.Covariates->NoiseVariance;
  ASSERT_EQ(RunCLI(CF_RECONSTRUCT_CLI, chosen.string() + " " + face.string() + skull + " --sex female --age 40").rc, 0);
  r = RunCLI(CF_BUILD_CLI,
             (Work / "cohort").string() + " " + chosen.string() +
               " --calibrationFolds 0 --covariateNoiseVariance 0.7 --covariateNoiseVarianceSelection crossValidated "
               "--covariates " +
               (Work / "covariates.csv").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  cf::FacePredictionCalibrationHDF5IO::Read(chosen.string(), contents);
  ASSERT_TRUE(contents.Covariates);
  EXPECT_EQ(contents.Covariates->NoiseVariance, 0.7);
  r = RunCLI(CF_BUILD_CLI,
             (Work / "cohort").string() + " " + (Work / "model_cubic.h5").string() +
               " --covariateDegree 3 --covariates " + (Work / "covariates.csv").string());
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("--covariateDegree: 3 is outside [1, 2]"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Work / "model_cubic.h5"));

  const fs::path plain = Work / "model_plain.h5";
  ASSERT_EQ(RunCLI(CF_BUILD_CLI, (Work / "cohort").string() + " " + plain.string()).rc, 0);
  r = RunCLI(CF_RECONSTRUCT_CLI, plain.string() + " " + out.string() + skull + " --age 40");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("the model has no covariates"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A subject without a row: the build fails naming it, no model.
  {
    std::ofstream table(Work / "short.csv");
    table << "subject,age\nsubject_00,30\n";
  }
  const fs::path none = Work / "model_none.h5";
  r = RunCLI(CF_BUILD_CLI,
             (Work / "cohort").string() + " " + none.string() + " --covariates " + (Work / "short.csv").string());
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("no row for subject subject_01"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(none));
}

TEST_F(ShapeModelCLI, ReconstructFaceBadInputs)
{
  const fs::path model = Work / "model_bad.h5";
  ASSERT_EQ(RunCLI(CF_BUILD_CLI, (Work / "cohort").string() + " " + model.string()).rc, 0);
  const fs::path out = Work / "bad_face.vtk";
  // Another vertex count.
  MakeCohort(Work / "mismatch", 4, "mismatch");
  Result r =
    RunCLI(CF_RECONSTRUCT_CLI,
           model.string() + " " + out.string() + " --cranium " + (Work / "mismatch/subject_03/cranium.vtk").string());
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("vertices"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A file that is not a model.
  r = RunCLI(CF_RECONSTRUCT_CLI,
             (Work / "cohort/subject_00/face.vtk").string() + " " + out.string() + " --cranium " +
               (Work / "cohort/subject_00/cranium.vtk").string());
  EXPECT_NE(r.rc, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A skull no model shape explains (the synthetic templates are sphere patches, so a sphere would not do): a
  // face is written, with a one-line warning naming the Mahalanobis distance.
  MakeCohort(Work / "distorted", 3, "distorted");
  r =
    RunCLI(CF_RECONSTRUCT_CLI,
           model.string() + " " + out.string() + " --cranium " + (Work / "distorted/subject_00/cranium.vtk").string() +
             " --mandible " + (Work / "distorted/subject_00/mandible.vtk").string());
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.returns["outsideModel"], "true");
  EXPECT_NE(r.err.find("Mahalanobis distance"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

/** ReconstructFace on a damaged model: one line on stderr for the whole run, exit included (HDF5 used to print
 * "infinite loop closing library" and its open interfaces when the process exited). */
void
ExpectOneLineFailure(const fs::path & model, const fs::path & cranium)
{
  const fs::path out = Work / "damaged_face.vtk";
  const Result   r = RunCLI(CF_RECONSTRUCT_CLI, model.string() + " " + out.string() + " --cranium " + cranium.string());
  EXPECT_NE(r.rc, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(model.string()), std::string::npos) << r.err;
  // HDF5's own printing (its error stack, or its exit-time list of open objects), not our "damaged HDF5 file".
  EXPECT_EQ(r.err.find("HDF5-DIAG"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("infinite loop"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ShapeModelCLI, ReconstructFaceDamagedModelDatasetIsOneLineUpToExit)
{
  const fs::path model = Work / "model.h5";
  ASSERT_EQ(RunCLI(CF_BUILD_CLI, (Work / "cohort").string() + " " + model.string()).rc, 0);
  // The fuzzer's damage, minimised: a byte of a calibration dataset's object header. Our files are written in
  // HDF5's 1.8 format, whose object headers ('OHDR', version 2) carry a checksum: one byte after the signature.
  // An old-format (version 1) header has no checksum: its size field (byte 8) is damaged instead.
  haddr_t address = HADDR_UNDEF;
  {
    const hid_t f = H5Fopen(model.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5O_info_t info;
    ASSERT_GE(H5Oget_info_by_name2(f, "/cranioface/prediction/skullWarpSmoothing", &info, H5O_INFO_BASIC, H5P_DEFAULT),
              0);
    address = info.addr;
    H5Fclose(f);
  }
  std::string bytes;
  {
    std::ifstream in(model, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_LT(address + 8, bytes.size());
  if (bytes.compare(address, 4, "OHDR") == 0)
  {
    bytes[address + 6] = static_cast<char>(bytes[address + 6] ^ 0xff);
  }
  else
  {
    ASSERT_EQ(bytes[address], 1) << "the object header is neither HDF5's version 1 nor version 2 layout";
    bytes[address + 8] = static_cast<char>(bytes[address + 8] ^ 0xff);
  }
  const fs::path damaged = Work / "model-damaged.h5";
  std::ofstream(damaged, std::ios::binary) << bytes;
  ExpectOneLineFailure(damaged, Work / "cohort/subject_00/cranium.vtk");

  const fs::path shared = fs::path(CRANIOFACE_DATA_DIR) / "damaged-files" / "model-h5-dangling-handles.h5";
  if (std::string(CRANIOFACE_DATA_DIR).empty() || !fs::is_regular_file(shared))
  {
    GTEST_SKIP() << "the shared damaged model is not available (" << shared.string() << ")";
  }
  ExpectOneLineFailure(shared, Work / "cohort/subject_00/cranium.vtk");
}

TEST_F(ShapeModelCLI, EvaluateWritesTablesAndBeatsMeanFace)
{
  const fs::path out = Work / "evaluation";
  // The folder for batch use and the outputs Slicer loads (two tables and a mesh), in one run.
  const fs::path subjects = Work / "loo_subjects.csv", regions = Work / "loo_regions.csv",
                 errorMesh = Work / "loo_error.vtp";
  Result r = RunCLI(CF_EVALUATE_CLI,
                    (Work / "cohort").string() + " --outputDirectory " + out.string() + " --perSubjectTable " +
                      subjects.string() + " --perRegionTable " + regions.string() + " --meanErrorMesh " +
                      errorMesh.string() + " --specificitySamples 20");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(Number(r, "numberOfSubjects"), 8);
  const double loo = Number(r, "looMeanError");
  const double meanFace = Number(r, "meanFaceLooError");
  ASSERT_TRUE(std::isfinite(loo));
  EXPECT_GT(loo, 0.0);
  EXPECT_LT(loo, 0.7 * meanFace) << "leave-one-out " << loo << " mm, mean face " << meanFace << " mm";
  for (const char * file : { "reconstruction_error_vs_modes.csv",
                             "loo_per_subject.csv",
                             "loo_summary.csv",
                             "compactness.csv",
                             "generalization.csv",
                             "specificity.csv",
                             "mean_loo_error.vtk" })
  {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
  }
  std::ifstream in(out / "loo_per_subject.csv");
  std::string   header;
  std::getline(in, header);
  EXPECT_NE(header.find("mean_error_"), std::string::npos) << header;
  int rows = 0;
  for (std::string line; std::getline(in, line);)
  {
    rows += !line.empty();
  }
  EXPECT_EQ(rows, 8);
  auto mesh = cf::ReadMesh((out / "mean_loo_error.vtk").string());
  ASSERT_TRUE(mesh->HasPointData("MeanError"));
  EXPECT_NEAR(mesh->GetPointData("MeanError").mean(), loo, 0.05 * loo + 1e-9);
  // The Slicer outputs hold the same results as the folder.
  auto slicerMesh = cf::ReadMesh(errorMesh.string());
  ASSERT_TRUE(slicerMesh->HasPointData("MeanError"));
  EXPECT_NEAR(slicerMesh->GetPointData("MeanError").mean(), loo, 0.05 * loo + 1e-9);
  std::ifstream perSubject(subjects), inFolder(out / "loo_per_subject.csv");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(perSubject), {}),
            std::string(std::istreambuf_iterator<char>(inFolder), {}));
  std::ifstream regionTable(regions);
  std::string   regionHeader;
  std::getline(regionTable, regionHeader);
  EXPECT_EQ(regionHeader, "region,mean_error_mm");
  int regionRows = 0;
  for (std::string line; std::getline(regionTable, line);)
  {
    regionRows += !line.empty();
  }
  // One row per mean_error_<region> column of the per-subject table.
  int regionColumns = 0;
  for (std::size_t at = header.find("mean_error_"); at != std::string::npos; at = header.find("mean_error_", at + 1))
  {
    regionColumns += header.compare(at, 13, "mean_error_mm") != 0;
  }
  EXPECT_GE(regionColumns, 1) << header;
  EXPECT_EQ(regionRows, regionColumns) << header;
  // No stray temporary folder beside the results.
  for (const auto & e : fs::directory_iterator(Work))
  {
    EXPECT_EQ(e.path().filename().string().find(".evaluation"), std::string::npos) << e.path();
  }
}
} // namespace
