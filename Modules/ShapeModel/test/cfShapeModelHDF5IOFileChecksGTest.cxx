#include "cfShapeModelHDF5IO.h"
#include "cfShapeModelTestData.h"

#include <Eigen/QR>
#include <hdf5.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

using namespace cf;

namespace
{
std::string
Output(const std::string & name)
{
  return std::string(CRANIOFACE_TEST_OUTPUT_DIR) + "/" + name;
}

std::string
Load(const std::string & file)
{
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void
Save(const std::string & file, const std::string & bytes)
{
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

void
Put(std::string & bytes, std::size_t at, std::uint64_t value, unsigned size)
{
  for (unsigned i = 0; i < size; ++i)
  {
    bytes[at + i] = static_cast<char>((value >> (8 * i)) & 0xff);
  }
}

std::uint64_t
Get(const std::string & bytes, std::size_t at, unsigned size)
{
  std::uint64_t v = 0;
  for (unsigned i = 0; i < size; ++i)
  {
    v |= std::uint64_t{ static_cast<unsigned char>(bytes[at + i]) } << (8 * i);
  }
  return v;
}

/** A small file in HDF5's original format (HDF5's default: superblock 0, groups as symbol tables with a v1 B-tree,
 * symbol-table nodes and a local heap, none of them checksummed), as statismo and older tools write it. */
std::string
OldFormatFile()
{
  const std::string file = Output("cfHDF5FileChecksOld.h5");
  const hid_t       f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  for (const char * g : { "/model", "/representer" })
  {
    H5Gclose(H5Gcreate2(f, g, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  }
  const double  values[3] = { 1, 2, 3 };
  const hsize_t n = 3;
  const hid_t   space = H5Screate_simple(1, &n, nullptr);
  for (const char * d : { "/model/mean", "/model/pcaVariance" })
  {
    const hid_t id = H5Dcreate2(f, d, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
    H5Dclose(id);
  }
  H5Sclose(space);
  H5Fclose(f);
  return file;
}

/** Writes `bytes` changed by `damage` (given the position of the first `signature`) and returns the read's error,
 * checking it is one line naming the file, from the pre-check, with nothing on stderr. */
std::string
DamagedReadError(const std::string & bytes, const std::string & name, const std::string & signature,
                 const std::function<void(std::string &, std::size_t)> & damage)
{
  const std::size_t at = bytes.find(signature);
  EXPECT_NE(at, std::string::npos) << signature;
  if (at == std::string::npos)
  {
    return "";
  }
  std::string damaged = bytes;
  damage(damaged, at);
  const std::string file = Output(name);
  Save(file, damaged);
  std::string message;
  testing::internal::CaptureStderr();
  try
  {
    ShapeModelHDF5IO::Read(file);
  }
  catch (const itk::ExceptionObject & e)
  {
    message = e.GetDescription();
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_NE(message.find(file + ": damaged HDF5 file ("), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  return message;
}
} // namespace

/** Each structure HDF5 1.10 reads without a checksum, damaged as the fuzz harness found it (a local heap's size, a
 * name without its NUL, a B-tree's entry count, a B-tree node its own child, an address past the end), is refused by
 * the pre-check in one line before HDF5 sees the file. */
TEST(ShapeModelHDF5IOFileChecks, RefusesDamagedOldFormatStructuresInOneLine)
{
  const std::string good = Load(OldFormatFile());
  ASSERT_EQ(Get(good, 8, 1), 0u) << "HDF5's default is no longer superblock 0";
  // The undamaged file gets past the pre-check to the reader's own verdict.
  {
    const std::string file = Output("cfHDF5FileChecksGood.h5");
    Save(file, good);
    try
    {
      ShapeModelHDF5IO::Read(file);
      ADD_FAILURE() << "not a model, yet read";
    }
    catch (const itk::ExceptionObject & e)
    {
      EXPECT_EQ(std::string(e.GetDescription()).find("damaged HDF5 file"), std::string::npos) << e.GetDescription();
    }
  }
  // Local heap: signature, version, 3 reserved bytes, data segment size, free-list offset, data segment address.
  EXPECT_NE(DamagedReadError(good,
                             "cfHDF5FileChecksHeapSize.h5",
                             "HEAP",
                             [](std::string & b, std::size_t at) { Put(b, at + 8, 0x706d6f4300000160, 8); })
              .find("local heap"),
            std::string::npos);
  EXPECT_NE(DamagedReadError(good,
                             "cfHDF5FileChecksNameWithoutNUL.h5",
                             "HEAP",
                             [](std::string & b, std::size_t at) {
                               const auto size = Get(b, at + 8, 8), data = Get(b, at + 24, 8);
                               Put(b, at + 16, 1, 8); // no free list: every byte of the segment is names
                               b.replace(data, size, size, 'x');
                             })
              .find("not NUL-terminated"),
            std::string::npos);
  // Group B-tree node: signature, type, level, entries used (at most 2K), siblings, keys and children; a child
  // that is the node itself (a cycle HDF5's cache refuses, leaking memory).
  EXPECT_NE(DamagedReadError(good,
                             "cfHDF5FileChecksTreeEntries.h5",
                             "TREE",
                             [](std::string & b, std::size_t at) { Put(b, at + 6, 0xffff, 2); })
              .find("65535 entries"),
            std::string::npos);
  EXPECT_NE(
    DamagedReadError(
      good, "cfHDF5FileChecksTreeCycle.h5", "TREE", [](std::string & b, std::size_t at) { Put(b, at + 32, at, 8); })
      .find("two different structures at address " + std::to_string(good.find("TREE"))),
    std::string::npos);
  // Symbol-table node: its first entry's object header address (after the name offset) past the end.
  EXPECT_NE(DamagedReadError(good,
                             "cfHDF5FileChecksAddressBeyondEnd.h5",
                             "SNOD",
                             [](std::string & b, std::size_t at) { Put(b, at + 16, 0x10000000, 8); })
              .find("beyond the end of the file"),
            std::string::npos);
  // The root's object header (v1, after the superblock), its first message's flags: "was unknown" without "mark if
  // unknown", which H5O_protect refuses after allocating the chunk it then leaks.
  EXPECT_NE(DamagedReadError(good,
                             "cfHDF5FileChecksMessageFlags.h5",
                             "\x89HDF",
                             [](std::string & b, std::size_t at) { b[at + 96 + 16 + 4] = 0x20; })
              .find("bad flags"),
            std::string::npos);
  // Superblock 0: the end-of-file address (after the base and free-space addresses) beyond the file's size.
  EXPECT_NE(DamagedReadError(good,
                             "cfHDF5FileChecksTruncated.h5",
                             "\x89HDF",
                             [](std::string & b, std::size_t at) { Put(b, at + 40, b.size() + 4096, 8); })
              .find("truncated file"),
            std::string::npos);
}

/** Our own files (HDF5 1.8 format) carry checksums: damage to the superblock or an object header is refused by
 * the pre-check, which verifies them with HDF5's lookup3. */
TEST(ShapeModelHDF5IOFileChecks, RefusesOurFilesWithAChecksumMismatch)
{
  auto                  rep = test::MakeCraniofacialRepresenter(4);
  auto                  truth = test::MakeGaussianShapeModel(rep, 3, 0.3, 2);
  const Eigen::MatrixXd basis =
    truth.W.householderQr().householderQ() * Eigen::MatrixXd::Identity(truth.W.rows(), truth.W.cols());
  auto model = ShapeModel::New();
  model->SetParameters(rep, truth.Mean, basis, Eigen::VectorXd::Constant(truth.W.cols(), 1.0), 0.1);
  const std::string file = Output("cfHDF5FileChecksOurs.h5");
  ShapeModelHDF5IO::Write(model, file);
  EXPECT_NO_THROW(ShapeModelHDF5IO::Read(file));
  const std::string good = Load(file);
  ASSERT_EQ(Get(good, 8, 1), 2u) << "the writer no longer writes the 1.8 format";
  EXPECT_NE(DamagedReadError(good,
                             "cfHDF5FileChecksSuperblockChecksum.h5",
                             "\x89HDF",
                             [](std::string & b, std::size_t at) { b[at + 11] ^= 0x40; })
              .find("superblock checksum mismatch"),
            std::string::npos);
  // The first object header's access time (after signature, version and flags; our writer keeps times).
  EXPECT_NE(
    DamagedReadError(
      good, "cfHDF5FileChecksHeaderChecksum.h5", "OHDR", [](std::string & b, std::size_t at) { b[at + 8] ^= 0x01; })
      .find("checksum mismatch"),
    std::string::npos);
}
