#include "cfPCAShapeModelEstimator.h"
#include "cfShapeModelHDF5IO.h"
#include "cfShapeModelTestData.h"

#include <hdf5.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <type_traits>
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
  model->SetLandmarks({ { "nasion", {}, "", "face", 12 }, { "gnathion", {}, "", "mandible", 3 } });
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

/** The statismo fixtures (../shared/data/statismo), or "" when the shared data is absent. */
std::string
StatismoFixture(const std::string & name)
{
  const std::string path = std::string(CRANIOFACE_DATA_DIR) + "/statismo/" + name;
  return std::string(CRANIOFACE_DATA_DIR).empty() || !std::ifstream(path).good() ? std::string() : path;
}

/** Exactly what single precision keeps of `a` (HDF5 converts with the hardware's rounding, as a cast does). */
Eigen::MatrixXd
Float32(const Eigen::MatrixXd & a)
{
  return a.cast<float>().cast<double>();
}

std::string
TypeName(hid_t type)
{
  const size_t size = H5Tget_size(type);
  switch (H5Tget_class(type))
  {
    case H5T_FLOAT:
      return "float" + std::to_string(8 * size);
    case H5T_INTEGER:
      return std::string(H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(8 * size);
    case H5T_STRING:
      return H5Tis_variable_str(type) > 0              ? "string(variable)"
             : H5Tget_strpad(type) == H5T_STR_NULLTERM ? "string(nullterm)"
                                                       : "string(nullpad)";
    default:
      return "other";
  }
}

/** Every group, dataset (type, rank) and attribute (type, value) of a file, one line each, without our /cranioface
 * group and with the per-subject URI_i folded into one line: what must agree with what statismo writes. */
std::set<std::string>
Layout(const std::string & fileName)
{
  std::set<std::string> lines;
  const hid_t           file = H5Fopen(fileName.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0)
  {
    return lines;
  }
  H5Ovisit2(
    file,
    H5_INDEX_NAME,
    H5_ITER_INC,
    [](hid_t root, const char * name, const H5O_info_t * info, void * data) -> herr_t {
      auto &            out = *static_cast<std::set<std::string> *>(data);
      const std::string path = "/" + std::string(name);
      if (path == "/." || path.rfind("/cranioface", 0) == 0)
      {
        return 0;
      }
      const std::string shown = std::regex_replace(path, std::regex("URI_[0-9]+$"), "URI_i");
      if (info->type == H5O_TYPE_GROUP)
      {
        out.insert("group " + shown);
      }
      else if (info->type == H5O_TYPE_DATASET)
      {
        const hid_t d = H5Dopen2(root, name, H5P_DEFAULT);
        const hid_t t = H5Dget_type(d);
        const hid_t sp = H5Dget_space(d);
        out.insert("dataset " + shown + " " + TypeName(t) + " rank " + std::to_string(H5Sget_simple_extent_ndims(sp)));
        H5Sclose(sp);
        H5Tclose(t);
        H5Dclose(d);
      }
      const hid_t o = H5Oopen(root, name, H5P_DEFAULT);
      for (hsize_t k = 0; k < info->num_attrs; ++k)
      {
        const hid_t a = H5Aopen_by_idx(o, ".", H5_INDEX_NAME, H5_ITER_INC, k, H5P_DEFAULT, H5P_DEFAULT);
        char        attribute[256] = { 0 };
        H5Aget_name(a, sizeof(attribute), attribute);
        const hid_t       t = H5Aget_type(a);
        std::string       value;
        const std::string type = TypeName(t);
        if (type == "string(nullterm)" || type == "string(nullpad)")
        {
          std::vector<char> buffer(H5Tget_size(t) + 1, '\0');
          H5Aread(a, t, buffer.data());
          value = buffer.data();
        }
        out.insert("attribute " + shown + "@" + attribute + " " + type + " = " + value);
        H5Tclose(t);
        H5Aclose(a);
      }
      H5Oclose(o);
      return 0;
    },
    &lines,
    H5O_INFO_ALL);
  H5Fclose(file);
  return lines;
}

std::string
Joined(const std::set<std::string> & lines)
{
  std::string s;
  for (const auto & l : lines)
  {
    s += l + "\n";
  }
  return s;
}

/** A whole dataset as floats or doubles (HDF5 converts), as statismo or we read it. */
template <typename T>
std::vector<T>
ReadValues(const std::string & fileName, const char * path)
{
  const hid_t    f = H5Fopen(fileName.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t    d = H5Dopen2(f, path, H5P_DEFAULT);
  const hid_t    s = H5Dget_space(d);
  std::vector<T> values(static_cast<size_t>(std::max<hssize_t>(0, H5Sget_simple_extent_npoints(s))));
  if (H5Dread(d,
              std::is_same<T, float>::value ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE,
              H5S_ALL,
              H5S_ALL,
              H5P_DEFAULT,
              values.data()) < 0)
  {
    values.clear();
  }
  H5Sclose(s);
  H5Dclose(d);
  H5Fclose(f);
  return values;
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

// statismo's datasets are float32: a round trip keeps exactly what single precision keeps, and our own group
// (segments, Region labels, landmarks, subject names) comes back unchanged.
TEST(ShapeModelHDF5IO, RoundTripKeepsFloat32PrecisionAndLayoutIsStatismo)
{
  auto              model = MakeModel();
  const std::string file = Output("cfShapeModelRoundTrip.h5");
  ShapeModelHDF5IO::Write(model, file);
  auto back = ShapeModelHDF5IO::Read(file);
  EXPECT_TRUE(back->GetMean() == Float32(model->GetMean()));
  EXPECT_TRUE(back->GetBasis() == Float32(model->GetBasis()));
  EXPECT_TRUE(back->GetVariance() == Float32(model->GetVariance()));
  EXPECT_EQ(back->GetNoiseVariance(), static_cast<double>(static_cast<float>(model->GetNoiseVariance())));
  EXPECT_TRUE(back->GetScores() == Float32(model->GetScores()));
  EXPECT_LT((back->GetMean() - model->GetMean()).cwiseAbs().maxCoeff(),
            std::ldexp(model->GetMean().cwiseAbs().maxCoeff(), -24) * 1.0001);
  EXPECT_EQ(back->GetSubjectNames(), model->GetSubjectNames());
  EXPECT_TRUE(back->GetRepresenter()->IsEquivalentTo(*model->GetRepresenter()));
  EXPECT_EQ(back->GetRepresenter()->GetSegmentNames(), model->GetRepresenter()->GetSegmentNames());
  const auto & regionA = model->GetRepresenter()->GetSegmentMesh(2)->GetPointData("Region");
  const auto & regionB = back->GetRepresenter()->GetSegmentMesh(2)->GetPointData("Region");
  EXPECT_EQ((regionA - regionB).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(back->GetLandmarks().size(), 2u);
  EXPECT_EQ(back->GetLandmarks()[1].Label, "gnathion");
  EXPECT_EQ(back->GetLandmarks()[1].Segment, "mandible");
  EXPECT_EQ(back->GetLandmarks()[1].Vertex, 3);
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

/** Replaces the dataset `path` of `file` by one of `dims` doubles holding `values` (none written when empty:
 * a chunked dataset whose declared dimensions the file stores nothing for). */
void
ReplaceDataset(const std::string & file, const char * path, const std::vector<hsize_t> & dims,
               const std::vector<double> & values)
{
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  H5Ldelete(f, path, H5P_DEFAULT);
  const hid_t s = dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(int(dims.size()), dims.data(), nullptr);
  const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  if (values.empty())
  {
    std::vector<hsize_t> chunk(dims.size(), 1);
    H5Pset_chunk(plist, int(chunk.size()), chunk.data());
  }
  const hid_t d = H5Dcreate2(f, path, H5T_IEEE_F64LE, s, H5P_DEFAULT, plist, H5P_DEFAULT);
  if (!values.empty())
  {
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  }
  H5Dclose(d);
  H5Pclose(plist);
  H5Sclose(s);
  H5Fclose(f);
}

TEST(ShapeModelHDF5IO, DamagedNumbersAndDimensionsAreOneLineErrorsWithNothingOnStderr)
{
  auto                model = MakeModel();
  const auto          n = static_cast<hsize_t>(model->GetDimension());
  const auto          m = static_cast<hsize_t>(model->GetNumberOfModes());
  std::vector<double> mean(model->GetMean().data(), model->GetMean().data() + n);
  std::vector<double> variance(model->GetVariance().data(), model->GetVariance().data() + m);
  const struct
  {
    const char *         name;
    const char *         path;
    std::vector<hsize_t> dims;
    std::vector<double>  values;
    const char *         expected;
  } cases[] = {
    { "nan-mean",
      "/model/mean",
      { n },
      [&] {
        auto v = mean;
        v[5] = std::nan("");
        return v;
      }(),
      "non-finite" },
    { "negative-variance",
      "/model/pcaVariance",
      { m },
      [&] {
        auto v = variance;
        v[1] = -2.0;
        return v;
      }(),
      "negative variance" },
    { "negative-noise", "/model/noiseVariance", {}, { -0.5 }, "negative variance" },
    // A count that is not a whole number must not reach an integer cast.
    { "nan-count", "/cranioface/numberOfSegments", {}, { std::nan("") }, "a whole number from 0 to" },
    { "huge-count", "/cranioface/segment_0/numberOfPoints", {}, { 1e300 }, "a whole number from 0 to" },
    // Declared dimensions of 3N x 10^9 doubles with nothing stored: refused before allocating.
    { "huge-basis", "/model/pcaBasis", { n, 1000000000 }, {}, "damaged dimensions" },
    { "huge-mean", "/model/mean", { 4000000000000 }, {}, "damaged dimensions" },
  };
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.name);
    const std::string file = Output(std::string("cfShapeModelDamaged-") + c.name + ".h5");
    ShapeModelHDF5IO::Write(model, file);
    ReplaceDataset(file, c.path, c.dims, c.values);
    ::testing::internal::CaptureStderr();
    const std::string message = ReadError(file);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(message.rfind(file, 0), 0u) << message;
    EXPECT_NE(message.find(c.expected), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(err, "");
  }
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
  EXPECT_TRUE(back->GetMean() == Float32(model->GetMean()));

  const std::string failed = Output("cfShapeModelExtraGroupsFailed.h5");
  std::remove(failed.c_str());
  EXPECT_THROW(
    ShapeModelHDF5IO::Write(model, failed, [](ShapeModelHDF5IO::GroupWriter & w) { w.Int("/no/such/group/value", 1); }),
    itk::ExceptionObject);
  EXPECT_FALSE(std::ifstream(failed).good());
  EXPECT_FALSE(std::ifstream(failed + ".tmp" + std::to_string(static_cast<long>(::getpid()))).good());
}

namespace
{
/** The layout statismo 0.12 writes for a triangle-mesh model built by our PCA, as its loader needs it
 * (../shared/data/statismo/phantom-model-saved-by-statismo.layout.txt), written down so that the test stands without
 * the shared data: a name under /modelinfo holding "builderInfo" or "dataInfo" anywhere else makes statismo take the
 * file for the 0.8 layout and fail. */
const std::set<std::string> StatismoLayout = {
  "group /model",
  "dataset /model/mean float32 rank 1",
  "dataset /model/noiseVariance float32 rank 0",
  "dataset /model/pcaBasis float32 rank 2",
  "dataset /model/pcaVariance float32 rank 1",
  "group /modelinfo",
  "dataset /modelinfo/build-time string(nullterm) rank 0",
  "group /modelinfo/modelBuilder-0",
  "dataset /modelinfo/modelBuilder-0/buildTime string(nullterm) rank 0",
  "dataset /modelinfo/modelBuilder-0/builderName string(nullterm) rank 0",
  "group /modelinfo/modelBuilder-0/dataInfo",
  "dataset /modelinfo/modelBuilder-0/dataInfo/URI_i string(nullterm) rank 0",
  "group /modelinfo/modelBuilder-0/parameters",
  "dataset /modelinfo/modelBuilder-0/parameters/method string(nullterm) rank 0",
  "dataset /modelinfo/modelBuilder-0/parameters/missingDataMethod string(nullterm) rank 0",
  "dataset /modelinfo/modelBuilder-0/parameters/modeSelection string(nullterm) rank 0",
  "dataset /modelinfo/modelBuilder-0/parameters/noiseVariance string(nullterm) rank 0",
  "dataset /modelinfo/modelBuilder-0/parameters/noiseVarianceMode string(nullterm) rank 0",
  "dataset /modelinfo/modelBuilder-0/parameters/numberOfModes string(nullterm) rank 0",
  "dataset /modelinfo/modelBuilder-0/parameters/numberOfSubjects string(nullterm) rank 0",
  "dataset /modelinfo/modelBuilder-0/parameters/retainedVariance string(nullterm) rank 0",
  "dataset /modelinfo/scores float32 rank 2",
  "group /representer",
  "attribute /representer@datasetType string(nullterm) = POLYGON_MESH",
  "attribute /representer@name string(nullterm) = vtkStandardMeshRepresenter",
  "attribute /representer@version string(nullterm) = 1.0",
  "group /representer/cellData",
  "dataset /representer/cells uint32 rank 2",
  "group /representer/pointData",
  "dataset /representer/points float32 rank 2",
  "group /version",
  "dataset /version/majorVersion int32 rank 0",
  "dataset /version/minorVersion int32 rank 0",
};

} // namespace

TEST(ShapeModelHDF5IO, WritesExactlyStatismosLayout)
{
  auto              model = MakeModel();
  const std::string file = Output("cfShapeModelLayout.h5");
  ShapeModelHDF5IO::Write(model, file);
  const auto ours = Layout(file);
  EXPECT_EQ(Joined(ours), Joined(StatismoLayout));

  // Against the file statismo itself saved: the same names and types, group by group.
  const std::string fixture = StatismoFixture("phantom-model-saved-by-statismo.h5");
  if (fixture.empty())
  {
    GTEST_SKIP() << "statismo's own files are not available (CRANIOFACE_DATA_DIR='" << CRANIOFACE_DATA_DIR
                 << "' has no statismo/): compared with the layout written in this test only";
  }
  EXPECT_EQ(Joined(ours), Joined(Layout(fixture)));
}

TEST(ShapeModelHDF5IO, ReadsStatismosTriangleModel)
{
  const std::string fixture = StatismoFixture("phantom-model-saved-by-statismo.h5");
  if (fixture.empty())
  {
    GTEST_SKIP() << "../shared/data/statismo is not available";
  }
  auto model = ShapeModelHDF5IO::Read(fixture);
  ASSERT_EQ(model->GetRepresenter()->GetNumberOfSegments(), 1u); // no /cranioface: one segment
  EXPECT_EQ(model->GetRepresenter()->GetSegmentName(0), "shape");
  EXPECT_EQ(model->GetRepresenter()->GetCellSize(), 3u);
  EXPECT_EQ(model->GetRepresenter()->GetNumberOfPoints(), 10435);
  EXPECT_EQ(model->GetRepresenter()->GetSegmentMesh(0)->GetNumberOfTriangles(), 20668);
  EXPECT_EQ(model->GetNumberOfModes(), 9);
  EXPECT_EQ(model->GetNoiseVariance(), 0.0);
  EXPECT_EQ(model->GetScores().rows(), 9);
  EXPECT_EQ(model->GetScores().cols(), 10);
  EXPECT_EQ(model->GetSubjectNames().at(3), "subject_00003"); // from dataInfo/URI_3
  EXPECT_EQ(model->GetBuilderParameters().at("missingDataMethod"), "MinimalFittingVolume");
  // the values are the file's, read here with plain HDF5 as floats
  const auto mean = ReadValues<float>(fixture, "/model/mean");
  const auto basis = ReadValues<float>(fixture, "/model/pcaBasis");
  const auto variance = ReadValues<float>(fixture, "/model/pcaVariance");
  ASSERT_EQ(mean.size(), 31305u);
  ASSERT_EQ(basis.size(), 31305u * 9u);
  ASSERT_EQ(variance.size(), 9u);
  EXPECT_TRUE(model->GetMean() == Eigen::Map<const Eigen::VectorXf>(mean.data(), 31305).cast<double>());
  EXPECT_TRUE(
    model->GetBasis() ==
    (Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(basis.data(), 31305, 9)
       .cast<double>()));
  EXPECT_TRUE(model->GetVariance() == Eigen::Map<const Eigen::VectorXf>(variance.data(), 9).cast<double>());
}

TEST(ShapeModelHDF5IO, ReadsStatismosLineModel)
{
  const std::string fixture = StatismoFixture("statismo-hand-model.h5");
  if (fixture.empty())
  {
    GTEST_SKIP() << "../shared/data/statismo is not available";
  }
  auto                     model = ShapeModelHDF5IO::Read(fixture);
  const ShapeRepresenter * rep = model->GetRepresenter();
  EXPECT_EQ(rep->GetCellSize(), 2u);
  ASSERT_EQ(rep->GetNumberOfSegments(), 1u);
  EXPECT_EQ(rep->GetNumberOfPoints(), 1590);
  EXPECT_EQ(rep->GetSegmentLines(0).rows(), 1590);
  EXPECT_EQ(rep->CreateUnionCells().cols(), 2);
  EXPECT_EQ(rep->GetSegmentMesh(0)->GetNumberOfTriangles(), 0);
  EXPECT_EQ(model->GetNumberOfModes(), 16);
  EXPECT_NEAR(model->GetNoiseVariance(), 0.01, 1e-9);
  EXPECT_EQ(model->GetSubjectNames().at(0), "hand-10.vtk");
  EXPECT_EQ(model->GetBuilderName(), "PCAModelBuilder");
  // a generic use: the mean and a mode as meshes with their lines
  Eigen::VectorXd e0 = Eigen::VectorXd::Zero(16);
  e0[0] = 2.0;
  EXPECT_EQ(model->VectorToMesh(model->DrawSample(e0), "shape")->GetNumberOfPoints(), 1590);
  // a skull–face use refuses it in one line naming the file
  try
  {
    rep->RequireTriangleCells(fixture);
    ADD_FAILURE() << "a line-mesh model was accepted where triangles are needed";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_EQ(std::string(e.GetDescription()),
              fixture + " is a line-mesh model (2-point cells); a skull–face model of triangle meshes is needed");
  }
}

// Line models we write keep their lines (in /representer/cells as statismo writes them, and in our segment table).
TEST(ShapeModelHDF5IO, LineModelRoundTrip)
{
  auto              model = test::MakeContourModel(40);
  const std::string file = Output("cfShapeModelLines.h5");
  ShapeModelHDF5IO::Write(model, file);
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_EQ(DatasetShape(f, "/representer/cells"), std::vector<hsize_t>({ 2, 40 }));
  H5Fclose(f);
  auto back = ShapeModelHDF5IO::Read(file);
  EXPECT_EQ(back->GetRepresenter()->GetCellSize(), 2u);
  EXPECT_TRUE(back->GetRepresenter()->IsEquivalentTo(*model->GetRepresenter()));
  EXPECT_TRUE(back->GetMean() == Float32(model->GetMean()));
}

TEST(ShapeModelHDF5IO, ReadsTheFirstCranioFaceLayout)
{
  // Written by BuildCraniofacialModel before the statismo layout (Modules/ShapeModel/test/data/README.md): float64,
  // /modelinfo/builderInfo/builder_0.
  const std::string file = std::string(CF_SHAPEMODEL_TEST_DATA_DIR) + "/cranioface-layout-1-model.h5";
  auto              model = ShapeModelHDF5IO::Read(file);
  EXPECT_EQ(model->GetRepresenter()->GetSegmentNames(), std::vector<std::string>({ "cranium", "mandible", "face" }));
  EXPECT_EQ(model->GetRepresenter()->GetNumberOfPoints(), 224);
  EXPECT_EQ(model->GetNumberOfModes(), 7);
  EXPECT_EQ(model->GetSubjectNames().size(), 8u);
  EXPECT_EQ(model->GetSubjectNames()[7], "subject_07");
  EXPECT_EQ(model->GetBuilderName(), "cf::PCAShapeModelEstimator");
  EXPECT_EQ(model->GetBuilderParameters().at("numberOfSubjects"), "8");
  EXPECT_TRUE(model->GetRepresenter()->GetSegmentMesh(2)->HasPointData("Region"));
  // float64 values come back bit for bit
  const auto values = ReadValues<double>(file, "/model/pcaVariance");
  ASSERT_EQ(values.size(), 7u);
  const Eigen::VectorXd variance = Eigen::Map<const Eigen::VectorXd>(values.data(), 7);
  EXPECT_TRUE(model->GetVariance() == variance);
  EXPECT_NE(model->GetVariance()[0], static_cast<double>(static_cast<float>(variance[0]))); // really float64
}

// What statismo computes from our file (its DrawSample(e0) − DrawMean() = √λ₀·U₀, in floats) is what our model
// computes for the coefficient e0, to single precision.
TEST(ShapeModelHDF5IO, StatismosSampleOfOurFileIsOurs)
{
  auto              model = MakeModel();
  const std::string file = Output("cfShapeModelDrawSample.h5");
  ShapeModelHDF5IO::Write(model, file);
  const Eigen::Index d = model->GetDimension();
  const Eigen::Index m = model->GetNumberOfModes();
  const auto         mean = ReadValues<float>(file, "/model/mean");
  const auto         basis = ReadValues<float>(file, "/model/pcaBasis");
  const auto         variance = ReadValues<float>(file, "/model/pcaVariance");
  ASSERT_EQ(basis.size(), static_cast<size_t>(d * m));
  Eigen::VectorXf sample(d);
  for (Eigen::Index i = 0; i < d; ++i)
  {
    sample[i] = mean[static_cast<size_t>(i)] + std::sqrt(variance[0]) * basis[static_cast<size_t>(i * m)];
  }
  Eigen::VectorXd e0 = Eigen::VectorXd::Zero(m);
  e0[0] = 1.0;
  const Eigen::VectorXd ours = model->DrawSample(e0);
  const double          scale = ours.cwiseAbs().maxCoeff();
  EXPECT_LT((sample.cast<double>() - ours).cwiseAbs().maxCoeff(), 4.0 * std::ldexp(scale, -24));
  EXPECT_GT((ours - model->GetMean()).norm(), 1.0); // the mode moves the shape: the comparison is not empty
}
