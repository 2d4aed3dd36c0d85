#include "cfOctreeTrilinearTransform.h"

#include "itkAffineTransform.h"
#include "itkTransformFileReader.h"
#include "itkTransformFileWriter.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <sstream>

namespace
{
using TransformType = cf::OctreeTrilinearTransform;
using PointType = TransformType::InputPointType;

PointType
MakePoint(double x, double y, double z)
{
  PointType p;
  p[0] = x;
  p[1] = y;
  p[2] = z;
  return p;
}

// A transform with three levels, every level partly active and random (moderate) displacements: the
// configuration the registration produces.
TransformType::Pointer
MakeDeformedTransform(unsigned int seed)
{
  auto t = TransformType::New();
  t->SetGrid(MakePoint(-50, -40, -30), 100.0, 4);
  t->SetCenter(MakePoint(1, 2, 3));
  t->ActivateCells(0, { 0 });
  t->ActivateCells(1, { 0, 1, 3, 5, 6 });
  std::vector<TransformType::LinearNodeIndex> cells;
  for (TransformType::LinearNodeIndex c = 0; c < 64; c += 3)
  {
    cells.push_back(c);
  }
  t->ActivateCells(2, cells);
  t->ActivateCells(3, { 100, 101, 140, 300 });
  std::mt19937                           rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto                                   p = t->GetParameters();
  p[0] = 0.05; // versor
  p[1] = -0.03;
  p[2] = 0.02;
  p[3] = 2.0; // translation
  p[4] = -1.0;
  p[5] = 0.5;
  p[6] = 1.05; // scale
  for (unsigned int l = 0; l < t->GetNumberOfLevels(); ++l)
  {
    // Displacements below 0.2 × cell size keep det(I + ∇D) > 0 (trilinear gradients are bounded by 2·max|d|/h
    // per component).
    const double amplitude = 0.08 * t->GetCellSize(l);
    for (size_t i = 0; i < 3 * t->GetActiveNodes(l).size(); ++i)
    {
      p[static_cast<unsigned int>(t->GetLevelParameterOffset(l) + i)] = amplitude * u(rng);
    }
  }
  t->SetParameters(p);
  return t;
}

std::vector<PointType>
RandomPoints(unsigned int count, unsigned int seed)
{
  std::mt19937                           rng(seed);
  std::uniform_real_distribution<double> u(-55.0, 55.0); // also a little outside the box
  std::vector<PointType>                 pts;
  for (unsigned int i = 0; i < count; ++i)
  {
    pts.push_back(MakePoint(u(rng), u(rng) + 10, u(rng) + 20));
  }
  return pts;
}

/** Reads `file` expecting the one error a user sees: one line starting with `start` (the file's name by default)
 * and containing `expected`, nothing on stderr. */
void
ExpectOneLineReadError(const std::string & file, const std::string & expected, const std::string & start = "")
{
  std::string message;
  ::testing::internal::CaptureStderr();
  try
  {
    cf::OctreeTrilinearTransform::ReadFromFile(file);
  }
  catch (const itk::ExceptionObject & e)
  {
    message = e.GetDescription();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << file;
  EXPECT_EQ(message.rfind(start.empty() ? file + ": " : start, 0), 0u) << message;
  EXPECT_NE(message.find(expected), std::string::npos) << message;
  EXPECT_EQ(message.find_first_of("\n\r"), std::string::npos) << message;
}
} // namespace

TEST(OctreeTrilinearTransform, IdentityByDefaultAndParameterLayout)
{
  auto t = TransformType::New();
  t->SetGrid(MakePoint(0, 0, 0), 10.0, 3);
  EXPECT_EQ(t->GetNumberOfParameters(), 7u);
  const auto y = t->TransformPoint(MakePoint(1.5, 2.5, 3.5));
  EXPECT_DOUBLE_EQ(y[0], 1.5);
  EXPECT_DOUBLE_EQ(y[2], 3.5);
  t->ActivateCells(2, { 0 });
  EXPECT_EQ(t->GetNumberOfParameters(), 7u + 8u * 3u);
  EXPECT_EQ(t->GetLevelParameterOffset(2), 7);
  EXPECT_DOUBLE_EQ(t->GetCellSize(2), 2.5);
  EXPECT_THROW(t->SetGrid(MakePoint(0, 0, 0), -1.0, 3), itk::ExceptionObject);
  EXPECT_THROW(t->SetGrid(MakePoint(0, 0, 0), 1.0, 0), itk::ExceptionObject);
  EXPECT_THROW(t->ActivateCells(5, { 0 }), itk::ExceptionObject);
  EXPECT_THROW(t->SetParameters(TransformType::ParametersType(3)), itk::ExceptionObject);
}

TEST(OctreeTrilinearTransform, ActivatingCellsKeepsExistingDisplacements)
{
  auto       t = MakeDeformedTransform(1);
  const auto x = MakePoint(3, -4, 5);
  const auto before = t->TransformPoint(x);
  t->ActivateCells(3, { 0, 511 }); // far from x: new nodes start at zero
  const auto after = t->TransformPoint(x);
  for (unsigned int a = 0; a < 3; ++a)
  {
    EXPECT_DOUBLE_EQ(before[a], after[a]);
  }
}

TEST(OctreeTrilinearTransform, ParameterJacobianMatchesFiniteDifferences)
{
  auto         t = MakeDeformedTransform(2);
  const auto   p0 = t->GetParameters();
  const double h = 1e-6;
  double       worst = 0.0;
  for (const auto & x : RandomPoints(20, 3))
  {
    TransformType::JacobianType j;
    t->ComputeJacobianWithRespectToParameters(x, j);
    ASSERT_EQ(j.cols(), p0.size());
    for (unsigned int k = 0; k < p0.size(); ++k)
    {
      auto pp = p0, pm = p0;
      pp[k] += h;
      pm[k] -= h;
      t->SetParameters(pp);
      const auto yp = t->TransformPoint(x);
      t->SetParameters(pm);
      const auto ym = t->TransformPoint(x);
      for (unsigned int r = 0; r < 3; ++r)
      {
        worst = std::max(worst, std::abs((yp[r] - ym[r]) / (2 * h) - j(r, k)));
      }
    }
    t->SetParameters(p0);
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(OctreeTrilinearTransform, SparseNodeWeightsMatchDenseJacobian)
{
  auto         t = MakeDeformedTransform(4);
  const auto & M = t->GetSimilarityTransform()->GetMatrix();
  for (const auto & x : RandomPoints(50, 5))
  {
    TransformType::JacobianType j;
    t->ComputeJacobianWithRespectToParameters(x, j);
    TransformType::NodeWeights w;
    t->ComputeNodeWeights(x, w);
    vnl_matrix<double> rebuilt(3, j.cols(), 0.0);
    for (unsigned int i = 0; i < w.Count; ++i)
    {
      for (unsigned int a = 0; a < 3; ++a)
      {
        for (unsigned int r = 0; r < 3; ++r)
        {
          rebuilt(r, static_cast<unsigned int>(w.Parameter[i]) + a) += w.Weight[i] * M(r, a);
        }
      }
    }
    for (unsigned int c = TransformType::NumberOfSimilarityParameters; c < j.cols(); ++c)
    {
      for (unsigned int r = 0; r < 3; ++r)
      {
        ASSERT_NEAR(rebuilt(r, c), j(r, c), 1e-14);
      }
    }
  }
}

TEST(OctreeTrilinearTransform, SpatialJacobianMatchesFiniteDifferencesAndIsPositive)
{
  auto         t = MakeDeformedTransform(6);
  const double h = 1e-5;
  double       worst = 0.0, minDet = 1e9;
  for (const auto & x : RandomPoints(200, 7))
  {
    TransformType::JacobianPositionType j;
    t->ComputeJacobianWithRespectToPosition(x, j);
    for (unsigned int c = 0; c < 3; ++c)
    {
      auto xp = x, xm = x;
      xp[c] += h;
      xm[c] -= h;
      const auto yp = t->TransformPoint(xp), ym = t->TransformPoint(xm);
      for (unsigned int r = 0; r < 3; ++r)
      {
        worst = std::max(worst, std::abs((yp[r] - ym[r]) / (2 * h) - j(r, c)));
      }
    }
    minDet = std::min(minDet, t->ComputeJacobianDeterminant(x));
  }
  // Points on a cell face have one-sided derivatives; random points almost surely avoid them.
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(minDet, 0.0);
}

TEST(OctreeTrilinearTransform, ContinuousAcrossCubeBorders)
{
  // The largest jump of T across any cell face of any level, probed just on both sides of the face.
  auto                                   t = MakeDeformedTransform(8);
  const double                           eps = 1e-9;
  double                                 largestJump = 0.0;
  std::mt19937                           rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (unsigned int l = 1; l < t->GetNumberOfLevels(); ++l)
  {
    const double h = t->GetCellSize(l);
    const auto   cells = static_cast<int>(t->GetNodesPerAxis(l)) - 1;
    for (int axis = 0; axis < 3; ++axis)
    {
      for (int face = 1; face < cells; ++face)
      {
        for (int s = 0; s < 20; ++s)
        {
          PointType x;
          for (int a = 0; a < 3; ++a)
          {
            x[a] = t->GetGridOrigin()[a] + t->GetGridSide() * u(rng);
          }
          x[axis] = t->GetGridOrigin()[axis] + face * h;
          auto xm = x, xp = x;
          xm[axis] -= eps;
          xp[axis] += eps;
          const auto ym = t->TransformPoint(xm), yp = t->TransformPoint(xp);
          largestJump = std::max(largestJump, (ym - yp).GetNorm());
        }
      }
    }
  }
  // 2e-9 mm apart the displacement may differ by |∇T|·2e-9 ≈ 2e-9 mm; a discontinuity would be ≥ 1e-3 mm.
  EXPECT_LT(largestJump, 1e-7);
}

TEST(OctreeTrilinearTransform, InverseRoundTripBelowOneNanometre)
{
  auto   t = MakeDeformedTransform(10);
  double worst = 0.0;
  for (const auto & x : RandomPoints(500, 11))
  {
    const auto y = t->TransformPoint(x);
    const auto back = t->TransformPointInverse(y);
    worst = std::max(worst, (back - x).GetNorm());
  }
  EXPECT_LT(worst, 1e-6);
}

namespace
{
void
ExpectSameTransform(const TransformType * a, const TransformType * b)
{
  ASSERT_EQ(a->GetNumberOfParameters(), b->GetNumberOfParameters());
  for (unsigned int i = 0; i < a->GetNumberOfParameters(); ++i)
  {
    ASSERT_EQ(a->GetParameters()[i], b->GetParameters()[i]) << "parameter " << i;
  }
  ASSERT_EQ(a->GetFixedParameters().size(), b->GetFixedParameters().size());
  for (unsigned int i = 0; i < a->GetFixedParameters().size(); ++i)
  {
    ASSERT_EQ(a->GetFixedParameters()[i], b->GetFixedParameters()[i]) << "fixed parameter " << i;
  }
  for (const auto & x : RandomPoints(100, 12))
  {
    const auto ya = a->TransformPoint(x), yb = b->TransformPoint(x);
    for (unsigned int r = 0; r < 3; ++r)
    {
      ASSERT_EQ(ya[r], yb[r]);
    }
  }
}

TransformType::Pointer
WriteAndRead(const TransformType * t, const std::string & file)
{
  cf::OctreeTrilinearTransform::RegisterWithTransformFactory();
  auto writer = itk::TransformFileWriterTemplate<double>::New();
  writer->SetInput(t);
  writer->SetFileName(file);
  writer->Update();
  return cf::OctreeTrilinearTransform::ReadFromFile(file);
}
} // namespace

TEST(OctreeTrilinearTransform, SaveLoadRoundTripIsExactInHDF5)
{
  auto t = MakeDeformedTransform(13);
  auto read = WriteAndRead(t, std::string(CRANIOFACE_TEST_OUTPUT_DIR) + "/octree_transform.h5");
  ASSERT_NE(read, nullptr);
  ExpectSameTransform(t, read);
}

TEST(OctreeTrilinearTransform, SaveLoadRoundTripIsExactInText)
{
  auto t = MakeDeformedTransform(14);
  auto read = WriteAndRead(t, std::string(CRANIOFACE_TEST_OUTPUT_DIR) + "/octree_transform.tfm");
  ASSERT_NE(read, nullptr);
  ExpectSameTransform(t, read);
}

/** A transform file whose numbers were damaged: ITK's reader must end in one clear exception (no undefined cast of
 * a NaN or huge count, no allocation the count asks for), with nothing on stderr. */
TEST(OctreeTrilinearTransform, DamagedTransformFileNumbersAreOneLineErrors)
{
  const std::string file = std::string(CRANIOFACE_TEST_OUTPUT_DIR) + "/octree_transform_damaged.tfm";
  ASSERT_NE(WriteAndRead(MakeDeformedTransform(17), file), nullptr);
  std::string valid;
  {
    std::ifstream in(file);
    valid.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // FixedParameters: centre (3), grid origin (3), side, levels, then per level a node count and the nodes.
  const auto replaceFixed = [&valid](std::size_t index, const std::string & value) {
    const auto               start = valid.find("FixedParameters: ") + 17;
    const auto               end = valid.find('\n', start);
    std::istringstream       in(valid.substr(start, end - start));
    std::vector<std::string> words;
    for (std::string w; in >> w;)
    {
      words.push_back(w);
    }
    words.at(index) = value;
    std::string joined;
    for (const auto & w : words)
    {
      joined += (joined.empty() ? "" : " ") + w;
    }
    return valid.substr(0, start) + joined + valid.substr(end);
  };
  const struct
  {
    const char * name;
    std::size_t  index;
    const char * value;
    const char * expected;
  } cases[] = {
    { "huge-count", 8, "1e300", "node count" },   { "fractional-count", 8, "2.5", "node count" },
    { "negative-node", 9, "-3", "node indices" }, { "huge-node", 9, "1e300", "node indices" },
    { "levels", 7, "1e9", "number of levels" },   { "side", 6, "0", "side must be positive" },
  };
  cf::OctreeTrilinearTransform::RegisterWithTransformFactory();
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.name);
    std::ofstream(file) << replaceFixed(c.index, c.value);
    ExpectOneLineReadError(file, c.expected);
  }
  // Parameters that are not numbers are refused when set, not carried into every transformed point.
  auto t = MakeDeformedTransform(18);
  auto p = t->GetParameters();
  p[p.Size() - 1] = std::nan("");
  EXPECT_THROW(t->SetParameters(p), itk::ExceptionObject);
}

TEST(OctreeTrilinearTransform, ReadFromFileRefusesWhatIsNotOneOctreeTransformInOneLine)
{
  const std::string dir = CRANIOFACE_TEST_OUTPUT_DIR;
  const auto        oneLineNaming = [](const std::string & file, const char * expected) {
    ExpectOneLineReadError(file, expected);
  };
  oneLineNaming(dir + "/no-such-transform.h5", "no such transform file");
  std::ofstream(dir + "/empty-transform.h5");
  oneLineNaming(dir + "/empty-transform.h5", "not an HDF5 file");
  std::ofstream(dir + "/garbage-transform.tfm") << "#Insight Transform File V1.0\n\x01\x02\n";
  oneLineNaming(dir + "/garbage-transform.tfm", "cannot read the transform");
  auto affine = itk::AffineTransform<double, 3>::New();
  auto writer = itk::TransformFileWriterTemplate<double>::New();
  writer->SetInput(affine);
  writer->SetFileName(dir + "/affine-transform.tfm");
  writer->Update();
  oneLineNaming(dir + "/affine-transform.tfm", "not a cf::OctreeTrilinearTransform");
}

namespace
{
/** Replaces the dataset at `path` of an HDF5 file by one of `type` and `dims` holding `data` (none written when
 * null: the file then stores no bytes for it), through HDF5's C API. */
void
ReplaceDataset(const std::string & file, const std::string & path, hid_t type, const std::vector<hsize_t> & dims,
               const void * data)
{
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  if (H5Lexists(f, path.c_str(), H5P_DEFAULT) > 0)
  {
    H5Ldelete(f, path.c_str(), H5P_DEFAULT);
  }
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(f, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(d, 0);
  if (data != nullptr)
  {
    EXPECT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0);
  }
  H5Dclose(d);
  H5Sclose(space);
  H5Fclose(f);
}
} // namespace

/** An .h5 transform whose datasets are not what ITK's HDF5TransformIO trusts them to be: each is refused in one
 * line naming the file and the dataset, before ITK reads it (a variable-length TransformType stored as null made
 * ITK pass NULL to strlen: SEGV), with nothing on stderr. */
TEST(OctreeTrilinearTransform, DamagedHDF5TransformDatasetsAreOneLineErrors)
{
  const std::string         dir = CRANIOFACE_TEST_OUTPUT_DIR;
  const std::string         group = "/TransformGroup/0";
  const auto                t = MakeDeformedTransform(19);
  const auto                parameters = t->GetParameters();
  const std::vector<double> fewer(parameters.begin(), parameters.end() - 1);
  const double              values[4] = { 1, 2, 3, 4 };
  const int                 integers[3] = { 1, 2, 3 };
  const char *              null[2] = { nullptr, nullptr };
  const hid_t               vlen = H5Tcopy(H5T_C_S1);
  H5Tset_size(vlen, H5T_VARIABLE);
  const struct
  {
    const char *         name;
    std::string          path;
    hid_t                type;
    std::vector<hsize_t> dims;
    const void *         data;
    std::string          expected;
  } cases[] = {
    { "null-type",
      group + "/TransformType",
      vlen,
      { 1 },
      null,
      "TransformType: a variable-length string stored as null" },
    { "type-not-string", group + "/TransformType", H5T_NATIVE_DOUBLE, { 1 }, values, "TransformType: not a string" },
    { "two-types", group + "/TransformType", vlen, { 2 }, null, "TransformType: 2 values, one string expected" },
    { "parameter-count",
      group + "/TransformParameters",
      H5T_NATIVE_DOUBLE,
      { fewer.size() },
      fewer.data(),
      "TransformParameters: " + std::to_string(fewer.size()) + " values, " + std::to_string(parameters.size()) +
        " expected" },
    { "integer-parameters",
      group + "/TransformParameters",
      H5T_NATIVE_INT,
      { 3 },
      integers,
      "TransformParameters: not a floating-point dataset" },
    { "matrix-parameters",
      group + "/TransformParameters",
      H5T_NATIVE_DOUBLE,
      { 2, 2 },
      values,
      "TransformParameters: 2 dimensions, one expected" },
    { "huge-parameters",
      group + "/TransformParameters",
      H5T_NATIVE_DOUBLE,
      { hsize_t{ 1 } << 40 },
      nullptr,
      "declare 8.8 TB but the file stores 0 bytes for it" },
    { "fixed-parameters",
      group + "/TransformFixedParameters",
      H5T_NATIVE_DOUBLE,
      { 4 },
      values,
      "TransformFixedParameters: OctreeTrilinearTransform fixed parameters: 4 values, at least 8 expected" },
    { "missing-fixed", group + "/TransformFixedParameters", -1, {}, nullptr, "TransformFixedParameters: missing" },
    { "two-transforms", "/TransformGroup/1", -1, {}, nullptr, "holds 2 transforms" },
  };
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.name);
    const std::string file = dir + "/octree_transform_damaged_" + c.name + ".h5";
    ASSERT_NE(WriteAndRead(t, file), nullptr);
    if (c.type >= 0)
    {
      ReplaceDataset(file, c.path, c.type, c.dims, c.data);
    }
    else
    {
      const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      ASSERT_GE(f, 0);
      if (H5Lexists(f, c.path.c_str(), H5P_DEFAULT) > 0)
      {
        H5Ldelete(f, c.path.c_str(), H5P_DEFAULT);
      }
      else
      {
        H5Gclose(H5Gcreate2(f, c.path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      }
      H5Fclose(f);
    }
    ExpectOneLineReadError(file, c.expected);
  }
  H5Tclose(vlen);
}

/** The TransformType string's entry in HDF5's global heap damaged (HDF5 1.10.8 trusts the heap: a free-space object
 * of size 0 loops forever, an object index or size that does not match is an unchecked index or an overflowing copy):
 * refused in one line before HDF5 reads the string, nothing on stderr. */
TEST(OctreeTrilinearTransform, DamagedHDF5GlobalHeapIsAOneLineError)
{
  const std::string dir = CRANIOFACE_TEST_OUTPUT_DIR;
  const auto        t = MakeDeformedTransform(20);
  const std::string good = dir + "/octree_transform_heap.h5";
  ASSERT_NE(WriteAndRead(t, good), nullptr);
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // An object of the collection: index (2 bytes), references (2), reserved (4), size (8), then the bytes.
  const std::size_t type = bytes.find(t->GetTransformTypeAsString());
  ASSERT_NE(bytes.find("GCOL"), std::string::npos);
  ASSERT_NE(type, std::string::npos);
  const std::size_t object = type - 16;
  const auto        put = [](std::string & b, std::size_t at, std::uint64_t value, int size) {
    for (int i = 0; i < size; ++i)
    {
      b[at + i] = static_cast<char>((value >> (8 * i)) & 0xff);
    }
  };
  const struct
  {
    const char *                       name;
    std::function<void(std::string &)> damage;
    const char *                       expected;
  } cases[] = {
    { "free-space-size-zero",
      [&](std::string & b) {
        put(b, object, 0, 2);
        put(b, object + 8, 0, 8);
      },
      "has a size of 0 bytes" },
    { "object-index", [&](std::string & b) { put(b, object, 999, 2); }, "not of the global heap collection" },
    { "object-size",
      [&](std::string & b) { put(b, object + 8, t->GetTransformTypeAsString().size() - 1, 8); },
      "bytes, object" },
    { "collection-size", [&](std::string & b) { put(b, bytes.find("GCOL") + 8, 16, 8); }, "HDF5 writes at least 4096" },
  };
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.name);
    std::string damaged = bytes;
    c.damage(damaged);
    const std::string file = dir + "/octree_transform_heap_" + c.name + ".h5";
    std::ofstream(file, std::ios::binary) << damaged;
    ExpectOneLineReadError(file, c.expected, file + ": damaged HDF5 file (/TransformGroup/0/TransformType: ");
  }
}

TEST(OctreeTrilinearTransform, DisplacementFieldReproducesTheTransformAtGridPoints)
{
  auto                   t = MakeDeformedTransform(15);
  PointType              origin = MakePoint(-40, -30, -20);
  itk::Vector<double, 3> spacing;
  spacing.Fill(4.0);
  itk::Size<3> size = { { 21, 21, 21 } };
  auto         field = t->ComputeDisplacementFieldTransform(origin, spacing, size);
  double       worst = 0.0;
  for (const auto & x : { MakePoint(-40, -30, -20), MakePoint(0, 10, 20), MakePoint(40, 50, 60), MakePoint(-8, 2, 4) })
  {
    worst = std::max(worst, (field->TransformPoint(x) - t->TransformPoint(x)).GetNorm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(OctreeTrilinearTransform, PrintShowsTheOctree)
{
  auto               t = MakeDeformedTransform(16);
  std::ostringstream os;
  t->Print(os);
  EXPECT_NE(os.str().find("GridSide: 100"), std::string::npos);
  EXPECT_NE(os.str().find("Level 3: 8 cells per axis"), std::string::npos);
}
