#include "cfPCAShapeModelEstimator.h"
#include "cfShapeModelHDF5IO.h"
#include "cfShapeModelTestData.h"

#include <hdf5.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace cf;

namespace
{
std::string
Output(const std::string & name)
{
  return std::string(CRANIOFACE_TEST_OUTPUT_DIR) + "/" + name;
}

ShapeModel::Pointer
MakeModel()
{
  auto            rep = test::MakeCraniofacialRepresenter(8);
  auto            truth = test::MakeGaussianShapeModel(rep, 5, 0.3, 2);
  std::mt19937_64 g(1);
  auto            samples = truth.DrawSamples(12, g);
  auto            estimator = PCAShapeModelEstimator::New();
  estimator->SetInput(samples);
  estimator->Update();
  ShapeModel::Pointer model = estimator->GetOutput();
  model->DisconnectPipeline();
  model->SetLandmarks({ { "nasion", "face", 12 }, { "gnathion", "mandible", 3 } });
  return model;
}

std::string
ReadError(const std::string & file)
{
  try
  {
    ShapeModelHDF5IO::Read(file);
  }
  catch (const itk::ExceptionObject & e)
  {
    return e.GetDescription();
  }
  return "";
}

std::vector<hsize_t>
DatasetShape(hid_t file, const char * path)
{
  const hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
  if (d < 0)
  {
    return {};
  }
  const hid_t          s = H5Dget_space(d);
  std::vector<hsize_t> dims(static_cast<size_t>(H5Sget_simple_extent_ndims(s)));
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  H5Sclose(s);
  H5Dclose(d);
  return dims;
}
} // namespace

TEST(ShapeModelHDF5IO, RoundTripIsExactAndLayoutIsStatismo)
{
  auto              model = MakeModel();
  const std::string file = Output("cfShapeModelRoundTrip.h5");
  ShapeModelHDF5IO::Write(model, file);
  auto back = ShapeModelHDF5IO::Read(file);
  EXPECT_EQ((back->GetMean() - model->GetMean()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((back->GetBasis() - model->GetBasis()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((back->GetVariance() - model->GetVariance()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(back->GetNoiseVariance(), model->GetNoiseVariance());
  EXPECT_EQ((back->GetScores() - model->GetScores()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(back->GetSubjectNames(), model->GetSubjectNames());
  EXPECT_TRUE(back->GetRepresenter()->IsEquivalentTo(*model->GetRepresenter()));
  EXPECT_EQ(back->GetRepresenter()->GetSegmentNames(), model->GetRepresenter()->GetSegmentNames());
  const auto & regionA = model->GetRepresenter()->GetSegmentMesh(2)->GetPointData("Region");
  const auto & regionB = back->GetRepresenter()->GetSegmentMesh(2)->GetPointData("Region");
  EXPECT_EQ((regionA - regionB).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(back->GetLandmarks().size(), 2u);
  EXPECT_EQ(back->GetLandmarks()[1].Name, "gnathion");
  EXPECT_EQ(back->GetLandmarks()[1].Segment, "mandible");
  EXPECT_EQ(back->GetLandmarks()[1].PointId, 3);
  EXPECT_EQ(back->GetBuilderName(), "cf::PCAShapeModelEstimator");
  EXPECT_EQ(back->GetBuilderParameters().at("missingDataMethod"), "MinimalFittingVolume");

  // The statismo datasets with the right shapes, read with plain HDF5.
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hsize_t d = static_cast<hsize_t>(model->GetDimension());
  const hsize_t m = static_cast<hsize_t>(model->GetNumberOfModes());
  EXPECT_EQ(DatasetShape(f, "/model/mean"), std::vector<hsize_t>({ d }));
  EXPECT_EQ(DatasetShape(f, "/model/pcaBasis"), std::vector<hsize_t>({ d, m }));
  EXPECT_EQ(DatasetShape(f, "/model/pcaVariance"), std::vector<hsize_t>({ m }));
  EXPECT_EQ(DatasetShape(f, "/model/noiseVariance"), std::vector<hsize_t>());
  EXPECT_EQ(DatasetShape(f, "/representer/points"), std::vector<hsize_t>({ 3, d / 3 }));
  EXPECT_EQ(DatasetShape(f, "/modelinfo/scores"), std::vector<hsize_t>({ m, 12 }));
  int         version[2] = { -1, -1 };
  const hid_t maj = H5Dopen2(f, "/version/majorVersion", H5P_DEFAULT);
  const hid_t min = H5Dopen2(f, "/version/minorVersion", H5P_DEFAULT);
  H5Dread(maj, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, &version[0]);
  H5Dread(min, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, &version[1]);
  H5Dclose(maj);
  H5Dclose(min);
  EXPECT_EQ(version[0], 0);
  EXPECT_EQ(version[1], 9);
  // statismo readers ask for floats: HDF5 converts
  std::vector<float> meanFloat(d);
  const hid_t        md = H5Dopen2(f, "/model/mean", H5P_DEFAULT);
  EXPECT_GE(H5Dread(md, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, meanFloat.data()), 0);
  H5Dclose(md);
  EXPECT_NEAR(meanFloat[4], model->GetMean()[4], 1e-4);
  H5Fclose(f);
}

TEST(ShapeModelHDF5IO, RejectsMalformedFiles)
{
  auto              model = MakeModel();
  const std::string good = Output("cfShapeModelGood.h5");
  ShapeModelHDF5IO::Write(model, good);

  // missing
  EXPECT_NE(ReadError(Output("no-such-model.h5")).find("no such file"), std::string::npos);
  // not HDF5
  const std::string text = Output("cfShapeModelText.h5");
  std::ofstream(text) << "this is not a model\n";
  EXPECT_NE(ReadError(text).find("not an HDF5 file"), std::string::npos) << ReadError(text);
  // truncated
  const std::string truncated = Output("cfShapeModelTruncated.h5");
  {
    std::ifstream     in(good, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const std::string et = ReadError(truncated);
  EXPECT_NE(et.find(truncated), std::string::npos) << et;
  EXPECT_FALSE(et.empty());
  // HDF5 of another kind (an ITK-transform-like file)
  const std::string other = Output("cfShapeModelOther.h5");
  {
    const hid_t f = H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(H5Gcreate2(f, "/TransformGroup", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Fclose(f);
  }
  EXPECT_NE(ReadError(other).find("not a statismo shape model"), std::string::npos) << ReadError(other);
  // inconsistent: a mean one value short
  const std::string bad = Output("cfShapeModelInconsistent.h5");
  ShapeModelHDF5IO::Write(model, bad);
  {
    const hid_t f = H5Fopen(bad.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(f, "/model/mean", H5P_DEFAULT);
    const hsize_t   n = static_cast<hsize_t>(model->GetDimension() - 1);
    const hid_t     s = H5Screate_simple(1, &n, nullptr);
    const hid_t     d = H5Dcreate2(f, "/model/mean", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    Eigen::VectorXd v = model->GetMean().head(n);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(d);
    H5Sclose(s);
    H5Fclose(f);
  }
  const std::string ei = ReadError(bad);
  EXPECT_NE(ei.find("/model/mean"), std::string::npos) << ei;
  // a basis that is not orthonormal
  const std::string skew = Output("cfShapeModelSkew.h5");
  auto              skewed = ShapeModel::New();
  Eigen::MatrixXd   B = model->GetBasis();
  B.col(1) += 0.5 * B.col(0);
  skewed->SetParameters(model->GetRepresenter(), model->GetMean(), B, model->GetVariance(), 0.1);
  ShapeModelHDF5IO::Write(skewed, skew);
  EXPECT_NE(ReadError(skew).find("orthonormal"), std::string::npos) << ReadError(skew);
  // writing into a missing folder fails cleanly and leaves nothing
  EXPECT_THROW(ShapeModelHDF5IO::Write(model, Output("no-such-folder/model.h5")), itk::ExceptionObject);
}

// Another module's groups (the Prediction module's calibration) go into the same file through the hooks, and a
// failure while writing them leaves nothing behind, as a failure while writing the model does.
TEST(ShapeModelHDF5IO, ExtraGroupsShareTheModelsAtomicWrite)
{
  auto              model = MakeModel();
  const std::string file = Output("cfShapeModelExtraGroups.h5");
  ShapeModelHDF5IO::Write(model, file, [](ShapeModelHDF5IO::GroupWriter & w) {
    w.Group("/extra");
    w.Int("/extra/count", 3);
    w.Double("/extra/value", 0.25);
    w.String("/extra/name", "face");
    w.Lines("/extra/list", { "cranium", "mandible" });
    w.Lines("/extra/none", {});
  });
  bool read = false;
  auto back = ShapeModelHDF5IO::Read(file, [&](const ShapeModelHDF5IO::GroupReader & r, const ShapeModel & m) {
    read = true;
    EXPECT_EQ(m.GetNumberOfModes(), model->GetNumberOfModes());
    EXPECT_EQ(m.GetLandmarks().size(), 2u);
    EXPECT_EQ(r.GetFileName(), file);
    EXPECT_TRUE(r.Exists("/extra/count"));
    EXPECT_FALSE(r.Exists("/extra/missing"));
    EXPECT_FALSE(r.Exists("/missing/count"));
    EXPECT_EQ(r.Scalar("/extra/count"), 3.0);
    EXPECT_EQ(r.Scalar("/extra/value"), 0.25);
    EXPECT_EQ(r.String("/extra/name"), "face");
    EXPECT_EQ(r.Lines("/extra/list"), std::vector<std::string>({ "cranium", "mandible" }));
    EXPECT_TRUE(r.Lines("/extra/none").empty());
    EXPECT_THROW(r.Scalar("/extra/missing"), itk::ExceptionObject);
  });
  EXPECT_TRUE(read);
  EXPECT_EQ((back->GetMean() - model->GetMean()).cwiseAbs().maxCoeff(), 0.0);

  const std::string failed = Output("cfShapeModelExtraGroupsFailed.h5");
  std::remove(failed.c_str());
  EXPECT_THROW(
    ShapeModelHDF5IO::Write(model, failed, [](ShapeModelHDF5IO::GroupWriter & w) { w.Int("/no/such/group/value", 1); }),
    itk::ExceptionObject);
  EXPECT_FALSE(std::ifstream(failed).good());
  EXPECT_FALSE(std::ifstream(failed + ".tmp" + std::to_string(static_cast<long>(::getpid()))).good());
}
