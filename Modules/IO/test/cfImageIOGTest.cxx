#include "cfImageIO.h"

#include "itkEuler3DTransform.h"
#include "itkImageFileWriter.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkOutputWindow.h"
#include "itkRGBPixel.h"

#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>
#include <gdcmImageWriter.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <type_traits>

namespace fs = std::filesystem;

#include "cfIOTestFolder.h"

namespace
{
using ShortImage = itk::Image<short, 3>;
using FloatImage = itk::Image<float, 3>;

using cf::iotest::TestFolder;

std::string
OutputPath(const std::string & name)
{
  return (TestFolder("Image") / name).string();
}

/** A small CT-like volume: oblique (rotated about all three axes, right-handed), anisotropic, off-origin,
 * with values that identify each voxel. */
ShortImage::Pointer
MakeObliqueImage()
{
  auto                  image = ShortImage::New();
  ShortImage::SizeType  size = { { 12, 10, 7 } };
  ShortImage::IndexType start = { { 0, 0, 0 } };
  image->SetRegions(ShortImage::RegionType(start, size));
  const double spacing[3] = { 0.8, 0.9, 2.5 };
  image->SetSpacing(spacing);
  const double origin[3] = { -100.25, 42.5, 310.0 };
  image->SetOrigin(origin);
  auto rotation = itk::Euler3DTransform<double>::New();
  rotation->SetRotation(0.3, -0.2, 0.5);
  image->SetDirection(rotation->GetMatrix());
  image->Allocate();
  itk::ImageRegionIteratorWithIndex<ShortImage> it(image, image->GetLargestPossibleRegion());
  for (; !it.IsAtEnd(); ++it)
  {
    const auto i = it.GetIndex();
    it.Set(static_cast<short>(-1000 + 7 * i[0] + 100 * i[1] + 1000 * i[2]));
  }
  return image;
}

template <typename TA, typename TB>
void
ExpectSameGeometry(const TA * a, const TB * b, double tolerance)
{
  ASSERT_EQ(a->GetLargestPossibleRegion().GetSize(), b->GetLargestPossibleRegion().GetSize());
  for (unsigned i = 0; i < 3; ++i)
  {
    EXPECT_NEAR(a->GetSpacing()[i], b->GetSpacing()[i], tolerance) << "spacing " << i;
    EXPECT_NEAR(a->GetOrigin()[i], b->GetOrigin()[i], tolerance) << "origin " << i;
    for (unsigned j = 0; j < 3; ++j)
    {
      EXPECT_NEAR(a->GetDirection()(i, j), b->GetDirection()(i, j), tolerance) << "direction " << i << j;
    }
  }
}

template <typename TA, typename TB>
double
MaxDifference(const TA * a, const TB * b)
{
  const auto n = a->GetLargestPossibleRegion().GetNumberOfPixels();
  double     worst = 0.0;
  for (size_t k = 0; k < n; ++k)
  {
    worst = std::max(worst, std::abs(static_cast<double>(a->GetBufferPointer()[k]) - b->GetBufferPointer()[k]));
  }
  return worst;
}

std::string
ExpectThrowNaming(const std::function<void()> & f, const std::string & path)
{
  try
  {
    f();
    ADD_FAILURE() << "no exception for " << path;
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string message = e.GetDescription();
    EXPECT_EQ(message.rfind(path, 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    return message;
  }
  return "";
}

TEST(ImageIO, CTPixelTypeKeepsTheValuesAtTheLeastMemory)
{
  const auto of = [](const char * component) {
    cf::ImageInformation info;
    info.ComponentType = component;
    return cf::CTPixelTypeOf(info);
  };
  EXPECT_EQ(of("unsigned_short"), cf::CTPixelType::UnsignedShort);
  EXPECT_EQ(of("short"), cf::CTPixelType::Short);
  EXPECT_EQ(of("char"), cf::CTPixelType::Short);
  EXPECT_EQ(of("unsigned_char"), cf::CTPixelType::Short);
  for (const char * wide : { "int", "unsigned_int", "float", "double" })
  {
    EXPECT_EQ(of(wide), cf::CTPixelType::Float) << wide;
  }
  // The visitor reads the header and gives the image type.
  const std::string path = OutputPath("ctPixelType.nrrd");
  cf::WriteImage(MakeObliqueImage().GetPointer(), path);
  EXPECT_TRUE(cf::VisitCTImageType(
    path, "", [](auto * image) { return std::is_same_v<decltype(image), itk::Image<short, 3> *>; }));
}

class ImageRoundTrip : public ::testing::TestWithParam<std::string>
{};

TEST_P(ImageRoundTrip, ObliqueGeometryAndValuesSurvive)
{
  const std::string path = OutputPath("oblique" + GetParam());
  auto              image = MakeObliqueImage();
  cf::WriteImage(image.GetPointer(), path);
  const auto info = cf::ReadImageInformation(path);
  EXPECT_EQ(info.Dimension, 3u);
  EXPECT_EQ(info.NumberOfComponents, 1u);
  EXPECT_EQ(info.ComponentType, "short");
  EXPECT_FALSE(info.IsDICOMSeries);
  EXPECT_EQ(info.Size, (std::vector<std::size_t>{ 12, 10, 7 }));
  EXPECT_NEAR(info.Spacing[2], 2.5, 1e-6);
  EXPECT_NEAR(info.Direction[0][1], image->GetDirection()(0, 1), 1e-6);

  auto back = cf::ReadImage<ShortImage>(path);
  // NIfTI stores the orientation as a float quaternion (qform) and float sform.
  ExpectSameGeometry(image.GetPointer(), back.GetPointer(), GetParam().find(".nii") != std::string::npos ? 1e-4 : 1e-9);
  EXPECT_EQ(MaxDifference(image.GetPointer(), back.GetPointer()), 0.0);
  auto asFloat = cf::ReadImage<FloatImage>(path); // converted on reading
  EXPECT_EQ(MaxDifference(image.GetPointer(), asFloat.GetPointer()), 0.0);
  for (const auto & entry : fs::directory_iterator(fs::path(path).parent_path()))
  {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, ImageRoundTrip,
                         ::testing::Values(".nrrd", ".nhdr", ".mha", ".mhd", ".nii", ".nii.gz"));

TEST(ImageIO, DICOMSeriesWrittenAndReadBackWithSameGeometryAndValues)
{
  const std::string folder = OutputPath("dicom-series");
  fs::remove_all(folder);
  auto                   image = MakeObliqueImage();
  cf::DICOMSeriesOptions options;
  options.PatientID = "PHANTOM01";
  const std::string uid = cf::WriteDICOMSeries(image.GetPointer(), folder, options);
  EXPECT_EQ(uid.rfind("2.25.", 0), 0u);
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator()), 7);

  const auto series = cf::GetDICOMSeries(folder);
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series[0].second, 7u);
  EXPECT_EQ(series[0].first.rfind(uid, 0), 0u) << series[0].first;

  const auto info = cf::ReadImageInformation(folder);
  EXPECT_TRUE(info.IsDICOMSeries);
  EXPECT_EQ(info.FileNames.size(), 7u);
  EXPECT_EQ(info.Size, (std::vector<std::size_t>{ 12, 10, 7 }));

  auto back = cf::ReadImage<ShortImage>(folder);
  ExpectSameGeometry(image.GetPointer(), back.GetPointer(), 1e-5);
  EXPECT_EQ(MaxDifference(image.GetPointer(), back.GetPointer()), 0.0);
  auto byUID = cf::ReadImage<ShortImage>(folder, uid);
  EXPECT_EQ(MaxDifference(image.GetPointer(), byUID.GetPointer()), 0.0);
  ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(folder, "1.2.3.4"); }, folder);
  // A second series must not overwrite the first.
  ExpectThrowNaming([&] { cf::WriteDICOMSeries(image.GetPointer(), folder); }, folder);
}

namespace
{
ShortImage::Pointer
FilledImage(unsigned slices, short value)
{
  auto image = ShortImage::New();
  image->SetRegions(ShortImage::SizeType{ { 8, 8, slices } });
  image->Allocate();
  image->FillBuffer(value);
  return image;
}

/** A folder holding the two images as two DICOM series written by ITK's GDCMImageIO; returns their UIDs. */
std::pair<std::string, std::string>
TwoSeriesFolder(const std::string & name, const ShortImage * first, const ShortImage * second)
{
  const std::string folder = OutputPath(name);
  const std::string a = OutputPath(name + "-a");
  const std::string b = OutputPath(name + "-b");
  for (const auto & f : { folder, a, b })
  {
    fs::remove_all(f);
  }
  const std::string      firstUID = cf::WriteDICOMSeries(first, a);
  cf::DICOMSeriesOptions options;
  options.SeriesNumber = 2;
  options.SeriesDescription = "Second reconstruction";
  const std::string secondUID = cf::WriteDICOMSeries(second, b, options);
  fs::create_directory(folder);
  for (const auto & f : { a, b })
  {
    for (const auto & entry : fs::directory_iterator(f))
    {
      fs::copy(entry.path(), fs::path(folder) / (fs::path(f).filename().string() + entry.path().filename().string()));
    }
  }
  return { firstUID, secondUID };
}
} // namespace

TEST(ImageIO, DICOMFolderWithTwoSeriesChoosesTheLargestOrTheOneAsked)
{
  auto large = MakeObliqueImage();
  auto small = FilledImage(3, 5);
  // 7 slices beside 3: more than twice as many, so the largest is taken by default.
  const auto [largeUID, smallUID] = TwoSeriesFolder("dicom-two-series", large.GetPointer(), small.GetPointer());
  const std::string folder = OutputPath("dicom-two-series");
  EXPECT_EQ(cf::GetDICOMSeries(folder).size(), 2u);
  EXPECT_EQ(cf::ReadImage<ShortImage>(folder)->GetLargestPossibleRegion().GetSize()[2], 7u);
  auto chosen = cf::ReadImage<ShortImage>(folder, smallUID);
  EXPECT_EQ(chosen->GetLargestPossibleRegion().GetSize()[2], 3u);
  EXPECT_EQ(chosen->GetBufferPointer()[0], 5);
  EXPECT_NE(largeUID, smallUID);
}

TEST(ImageIO, DICOMFolderWithoutAClearlyLargestSeriesNeedsAUIDAndListsTheSeries)
{
  // 6 and 5 slices: neither is clearly the head, so without a UID the read fails in one line listing both.
  auto six = FilledImage(6, 1);
  auto five = FilledImage(5, 2);
  const auto [sixUID, fiveUID] = TwoSeriesFolder("dicom-ambiguous", six.GetPointer(), five.GetPointer());
  const std::string folder = OutputPath("dicom-ambiguous");
  const std::string message = ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(folder); }, folder);
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find("--seriesUID"), std::string::npos) << message;
  EXPECT_NE(message.find(sixUID), std::string::npos) << message;
  EXPECT_NE(message.find(fiveUID), std::string::npos) << message;
  EXPECT_NE(message.find("6 files"), std::string::npos) << message;
  EXPECT_NE(message.find("5 files"), std::string::npos) << message;
  EXPECT_NE(message.find("\"Second reconstruction\""), std::string::npos) << message;
  EXPECT_THROW(cf::ReadImageInformation(folder), itk::ExceptionObject);
  // Each is read by its UID.
  EXPECT_EQ(cf::ReadImage<ShortImage>(folder, sixUID)->GetBufferPointer()[0], 1);
  EXPECT_EQ(cf::ReadImage<ShortImage>(folder, fiveUID)->GetBufferPointer()[0], 2);
  const std::string unknown = ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(folder, "1.2.3"); }, folder);
  EXPECT_NE(unknown.find(sixUID), std::string::npos) << unknown;
}

TEST(ImageIO, RejectsWhatIsNotASingleScalarVolume)
{
  // 2D
  using Image2D = itk::Image<short, 2>;
  auto flat = Image2D::New();
  flat->SetRegions(Image2D::SizeType{ { 6, 5 } });
  flat->Allocate();
  flat->FillBuffer(1);
  const std::string flatPath = OutputPath("flat.nrrd");
  itk::WriteImage(flat, flatPath);
  EXPECT_NE(ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(flatPath); }, flatPath).find("2D"), std::string::npos);

  // RGB
  using RGBImage = itk::Image<itk::RGBPixel<unsigned char>, 3>;
  auto rgb = RGBImage::New();
  rgb->SetRegions(RGBImage::SizeType{ { 4, 4, 4 } });
  rgb->Allocate();
  rgb->FillBuffer(itk::RGBPixel<unsigned char>(10));
  const std::string rgbPath = OutputPath("rgb.mha");
  itk::WriteImage(rgb, rgbPath);
  EXPECT_NE(ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(rgbPath); }, rgbPath).find("components"),
            std::string::npos);

  // Truncated data: an uncompressed NRRD cut in the middle of its voxels.
  const std::string whole = OutputPath("whole.nrrd");
  cf::WriteImage(MakeObliqueImage().GetPointer(), whole, false);
  std::ifstream     in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string truncated = OutputPath("truncated.nrrd");
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() - 300);
  ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(truncated); }, truncated);
  // Truncated compressed NRRD.
  const std::string wholeGz = OutputPath("whole-gz.nrrd");
  cf::WriteImage(MakeObliqueImage().GetPointer(), wholeGz, true);
  std::ifstream     inGz(wholeGz, std::ios::binary);
  const std::string bytesGz((std::istreambuf_iterator<char>(inGz)), std::istreambuf_iterator<char>());
  const std::string truncatedGz = OutputPath("truncated-gz.nrrd");
  std::ofstream(truncatedGz, std::ios::binary) << bytesGz.substr(0, bytesGz.size() * 2 / 3);
  ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(truncatedGz); }, truncatedGz);

  // Not an image, missing, empty folder.
  const std::string text = OutputPath("notes.txt");
  std::ofstream(text) << "not an image\n";
  ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(text); }, text);
  const std::string missing = OutputPath("missing.nrrd");
  ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(missing); }, missing);
  const std::string emptyFolder = OutputPath("empty-folder");
  fs::create_directories(emptyFolder);
  ExpectThrowNaming([&] { cf::ReadImage<ShortImage>(emptyFolder); }, emptyFolder);
}

TEST(ImageIO, WriteFailuresNameThePathAndLeaveNoFile)
{
  auto              image = MakeObliqueImage();
  const std::string noFolder = OutputPath("no-such-folder/out.nrrd");
  ExpectThrowNaming([&] { cf::WriteImage(image.GetPointer(), noFolder); }, noFolder);
  const std::string unknown = OutputPath("out.unknownext");
  ExpectThrowNaming([&] { cf::WriteImage(image.GetPointer(), unknown); }, unknown);
  EXPECT_FALSE(fs::exists(unknown));
}

TEST(ImageIO, ReadsHeadsqWhenAvailable)
{
  const std::string dataDir = CRANIOFACE_DATA_DIR;
  if (dataDir.empty())
  {
    GTEST_SKIP() << "CRANIOFACE_DATA_DIR is empty: headsq not available";
  }
  const std::string path = dataDir + "/headsq/headsq.nhdr";
  const auto        info = cf::ReadImageInformation(path);
  EXPECT_EQ(info.ComponentType, "unsigned_short");
  auto       image = cf::ReadImage<ShortImage>(path);
  const auto size = image->GetLargestPossibleRegion().GetSize();
  EXPECT_EQ(size[0], 64u);
  EXPECT_EQ(size[1], 64u);
  EXPECT_EQ(size[2], 93u);
  EXPECT_DOUBLE_EQ(image->GetSpacing()[0], 3.2);
  EXPECT_DOUBLE_EQ(image->GetSpacing()[1], 3.2);
  EXPECT_DOUBLE_EQ(image->GetSpacing()[2], 1.5);
  // Bone (≈1150) and skin (≈500) are there.
  const short * p = image->GetBufferPointer();
  const auto    n = image->GetLargestPossibleRegion().GetNumberOfPixels();
  EXPECT_GT(*std::max_element(p, p + n), 1100);
}

// ------------------------------------------------------------------------------------------ damaged files
// Each case is a small valid file the project writes, with the mutation the fuzzer found in a big one; the
// reader must throw one line naming the file and what is wrong, with nothing on stderr from ITK.

std::string
FileBytes(const std::string & path)
{
  std::ifstream      in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void
WriteBytes(const std::string & path, const std::string & bytes)
{
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

/** The bytes of the oblique volume written by the project in a format. */
std::string
ValidFile(const std::string & path, bool compress = false)
{
  cf::WriteImage(MakeObliqueImage().GetPointer(), path, compress);
  return FileBytes(path);
}

std::string
Replaced(std::string text, const std::string & from, const std::string & to)
{
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the valid file";
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

/** Reads `path` as a user's CT and returns the error, checking it is one line naming the file, contains
 * `expected`, and that nothing reached stderr (the fd: ITK and its C libraries write there directly). */
void
ExpectDamaged(const std::string & path, const std::string & expected)
{
  std::string message;
  ::testing::internal::CaptureStderr();
  try
  {
    cf::ReadImage<ShortImage>(path);
  }
  catch (const itk::ExceptionObject & e)
  {
    message = e.GetDescription();
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_FALSE(message.empty()) << path << ": read without an error";
  EXPECT_EQ(message.rfind(path, 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find(expected), std::string::npos) << message;
  EXPECT_EQ(err, "") << path;
}

TEST(ImageFileChecks, NRRDWithoutTheBlankLineAfterItsHeaderIsRefusedBeforeITKOverflows)
{
  const std::string valid = ValidFile(OutputPath("valid.nrrd"));
  const auto        end = valid.find("\n\n");
  ASSERT_NE(end, std::string::npos);
  // The fuzzer's file: the origin line runs into the voxels (NrrdIO's error text overflowed its buffer).
  const auto        origin = valid.rfind(")", end);
  const std::string intoOrigin = OutputPath("origin-into-data.nrrd");
  WriteBytes(intoOrigin, valid.substr(0, origin) + valid.substr(end + 2));
  ExpectDamaged(intoOrigin, "blank line");
  const std::string noBlank = OutputPath("no-blank-line.nrrd");
  WriteBytes(noBlank, valid.substr(0, end + 1) + valid.substr(end + 2));
  ExpectDamaged(noBlank, "blank line");
  // A field line longer than NrrdIO's message buffers, in text.
  const std::string longLine = OutputPath("long-line.nrrd");
  WriteBytes(longLine, Replaced(valid, "space origin: (", "space origin: (" + std::string(5000, '1')));
  ExpectDamaged(longLine, "characters long");
}

TEST(ImageFileChecks, NRRDSizesLargerThanTheDataAreRefusedBeforeAllocating)
{
  const std::string valid = ValidFile(OutputPath("valid.nrrd"));
  // The fuzzer's 40 TB: one size mutated to 2^32 - 1.
  const std::string huge = OutputPath("huge-sizes.nrrd");
  WriteBytes(huge, Replaced(valid, "sizes: 12 10 7", "sizes: 4294967295 10 7"));
  ExpectDamaged(huge, "truncated file or damaged sizes");
  const std::string truncated = OutputPath("truncated.nrrd");
  WriteBytes(truncated, valid.substr(0, valid.size() - 10));
  ExpectDamaged(truncated, "truncated file");
  // Compressed: at most zlib's ratio of the bytes present.
  const std::string gzip = ValidFile(OutputPath("valid-gzip.nrrd"), true);
  const std::string hugeGzip = OutputPath("huge-sizes-gzip.nrrd");
  WriteBytes(hugeGzip, Replaced(gzip, "sizes: 12 10 7", "sizes: 12 10 7000000"));
  ExpectDamaged(hugeGzip, "compressed data");
  // A detached header whose data file is gone.
  ValidFile(OutputPath("detached.nhdr"));
  for (const auto & entry : fs::directory_iterator(TestFolder("Image")))
  {
    if (entry.path().filename().string().rfind("detached.", 0) == 0 && entry.path().extension() != ".nhdr")
    {
      fs::remove(entry.path());
    }
  }
  ExpectDamaged(OutputPath("detached.nhdr"), "does not exist");
}

TEST(ImageFileChecks, NRRDWithADataFileListStillReads)
{
  // "data file: LIST": the header ends there and the lines after it name one file per slice.
  const std::string header = ValidFile(OutputPath("list.nhdr"));
  std::string       raw;
  for (const auto & entry : fs::directory_iterator(TestFolder("Image")))
  {
    const std::string name = entry.path().filename().string();
    if (name.rfind("list.", 0) == 0 && entry.path().extension() != ".nhdr")
    {
      raw = FileBytes(entry.path().string());
      fs::remove(entry.path());
    }
  }
  ASSERT_EQ(raw.size(), 12u * 10u * 7u * 2u);
  std::string list = header.substr(0, header.find("data file:")) + "data file: LIST\n";
  for (int k = 0; k < 7; ++k)
  {
    const std::string slice = "list-" + std::to_string(k) + ".raw";
    WriteBytes(OutputPath(slice), raw.substr(k * 240, 240));
    list += slice + "\n";
  }
  WriteBytes(OutputPath("list.nhdr"), list);
  const auto image = cf::ReadImage<ShortImage>(OutputPath("list.nhdr"));
  EXPECT_EQ(MaxDifference(MakeObliqueImage().GetPointer(), image.GetPointer()), 0.0);
}

/** One header line of a valid file replaced (the line starting with `field`), and the words the error must say. */
struct LineMutation
{
  const char * name;
  const char * field;
  const char * line;
  const char * expected;
};

void
ExpectLineMutationsRefused(const std::string & extension, const std::vector<LineMutation> & cases)
{
  const std::string valid = ValidFile(OutputPath("valid" + extension));
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.name);
    const auto start = valid.find(std::string("\n") + c.field);
    ASSERT_NE(start, std::string::npos) << c.field;
    const auto        end = valid.find('\n', start + 1);
    const std::string path = OutputPath(std::string(c.name) + extension);
    WriteBytes(path, valid.substr(0, start + 1) + c.line + valid.substr(end));
    ExpectDamaged(path, c.expected);
  }
}

TEST(ImageFileChecks, NRRDFieldsThatAreNotWhatNrrdIOParsesAreRefused)
{
  ExpectLineMutationsRefused(
    ".nrrd",
    {
      { "unknown-field", "kinds:", "colour: domain domain domain", "not a NRRD field" },
      { "twice", "kinds:", "sizes: 12 10 7", "appears twice" },
      { "type", "type:", "type: block", "not a scalar type" },
      { "dimension", "dimension:", "dimension: 99", "dimension" },
      { "encoding", "encoding:", "encoding: jpeg", "encoding" },
      { "sizes-count", "sizes:", "sizes: 12 10", "do not give 3 sizes" },
      { "sizes-negative", "sizes:", "sizes: 12 -10 7", "positive integers" },
      { "origin-nan", "space origin:", "space origin: (nan,42.5,310)", "non-finite" },
      { "direction-zero", "space directions:", "space directions: (0,0,0) (0,1,0) (0,0,1)", "spacing of 0" },
    });
}

TEST(ImageFileChecks, MetaImageHeadersAreCheckedBeforeMetaIOAllocates)
{
  ExpectLineMutationsRefused(".mha",
                             {
                               { "dimsize", "DimSize", "DimSize = 12 10 70000000", "truncated file or damaged sizes" },
                               { "dimsize-count", "DimSize", "DimSize = 12 10", "does not give NDims" },
                               { "type", "ElementType", "ElementType = MET_PIXEL", "ElementType" },
                               { "spacing-nan", "ElementSpacing", "ElementSpacing = nan 0.9 2.5", "ElementSpacing" },
                               { "ndims", "NDims", "NDims = 300", "NDims" },
                               { "datafile", "ElementDataFile", "ElementDataFile = missing.raw", "does not exist" },
                             });
}

TEST(ImageFileChecks, NIfTIHeadersAreCheckedBeforeNiftilibAllocates)
{
  const std::string valid = ValidFile(OutputPath("valid.nii"));
  ASSERT_GT(valid.size(), 352u);
  const auto patched = [&valid](std::size_t offset, const std::string & bytes) {
    std::string damaged = valid;
    damaged.replace(offset, bytes.size(), bytes);
    return damaged;
  };
  const auto int16 = [](std::int16_t v) { return std::string(reinterpret_cast<const char *>(&v), 2); };
  const struct
  {
    const char * name;
    std::size_t  offset;
    std::string  bytes;
    const char * expected;
  } cases[] = {
    { "dim3", 46, int16(30000), "truncated file or damaged sizes" },
    { "dim0", 40, int16(12), "dim[0]" },
    { "dim2", 44, int16(-4), "dim[2]" },
    { "datatype", 70, int16(9999), "datatype" },
    { "sizeof-hdr", 0, std::string("\x01\x02\x03\x04", 4), "not a NIfTI file" },
  };
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.name);
    const std::string path = OutputPath(std::string(c.name) + ".nii");
    WriteBytes(path, patched(c.offset, c.bytes));
    ExpectDamaged(path, c.expected);
  }
  const std::string truncated = OutputPath("truncated.nii");
  WriteBytes(truncated, valid.substr(0, 200));
  ExpectDamaged(truncated, "not an image file"); // ITK's NIfTI IO does not recognise a short header
}

/** A MetaImage of 4 x 3 x 2 shorts with the given geometry fields. */
std::string
WriteMetaImage(const std::string & name, const std::string & spacing, const std::string & matrix,
               const std::string & offset = "0 0 0")
{
  const std::string path = OutputPath(name + ".mha");
  std::string       header = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
                             "CompressedData = False\nTransformMatrix = " +
                       matrix + "\nOffset = " + offset + "\nElementSpacing = " + spacing +
                       "\nDimSize = 4 3 2\nElementType = MET_SHORT\nElementDataFile = LOCAL\n";
  WriteBytes(path, header + std::string(4 * 3 * 2 * 2, '\0'));
  return path;
}

TEST(ImageFileChecks, CTGeometryThatPlacesVoxelsNowhereIsRefused)
{
  const std::string identity = "1 0 0 0 1 0 0 0 1";
  EXPECT_NO_THROW(cf::ReadImage<ShortImage>(WriteMetaImage("valid", "1 1 2", identity)));
  ExpectDamaged(WriteMetaImage("spacing-zero", "1 0 2", identity), "spacing along axis 1 is 0");
  ExpectDamaged(WriteMetaImage("spacing-negative", "1 1 -2", identity), "spacing along axis 2 is -2");
  ExpectDamaged(WriteMetaImage("spacing-inf", "1 1 1e999", identity), "ElementSpacing");
  ExpectDamaged(WriteMetaImage("origin-nan", "1 1 1", identity, "0 nan 0"), "Offset");
  ExpectDamaged(WriteMetaImage("singular", "1 1 1", "1 0 0 1 0 0 0 0 1"), "singular");
  ExpectDamaged(WriteMetaImage("sheared", "1 1 1", "1 0 0 0.3 1 0 0 0 1"), "not orthonormal");
}

/** Keeps what ITK's warnings say (ITK's default window writes them to stdout, a CLI's to stderr). */
class RecordingOutputWindow : public itk::OutputWindow
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RecordingOutputWindow);
  using Self = RecordingOutputWindow;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  void
  DisplayText(const char * text) override
  {
    Text += text;
  }
  std::string Text;

protected:
  RecordingOutputWindow() = default;
};

TEST(ImageFileChecks, ANearlyOrthonormalDirectionIsOrthonormalizedWithOneWarning)
{
  // A scanner's rounding: the second axis off by 1e-3.
  const std::string path = WriteMetaImage("rounded", "1 1 1", "1 0 0 0.001 1 0 0 0 1");
  const auto        previous = itk::OutputWindow::GetInstance();
  const auto        recorder = RecordingOutputWindow::New();
  itk::OutputWindow::SetInstance(recorder);
  const auto image = cf::ReadImage<ShortImage>(path);
  itk::OutputWindow::SetInstance(previous);
  EXPECT_NE(recorder->Text.find("orthonormalized"), std::string::npos) << recorder->Text;
  EXPECT_NE(recorder->Text.find(path), std::string::npos) << recorder->Text;
  EXPECT_EQ(recorder->Text.find("WARNING"), recorder->Text.rfind("WARNING")) << "one warning: " << recorder->Text;
  const auto d = image->GetDirection().GetVnlMatrix();
  const auto gram = d.transpose() * d;
  double     worst = 0.0;
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned c = 0; c < 3; ++c)
    {
      worst = std::max(worst, std::abs(gram(r, c) - (r == c ? 1.0 : 0.0)));
    }
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(std::abs(d(1, 0)), 0.0005, 1e-4) << "the nearest rotation splits the error between the two axes";
  EXPECT_NEAR(std::abs(d(0, 1)), 0.0005, 1e-4);
}

TEST(ImageFileChecks, AVolumeBeyondTheMemoryLimitIsRefusedSayingHowToRaiseIt)
{
  const std::string path = OutputPath("valid.nrrd");
  ValidFile(path);
  ASSERT_EQ(setenv("CRANIOFACE_MEMORY_LIMIT", "1K", 1), 0);
  std::string message;
  try
  {
    cf::ReadImage<ShortImage>(path);
  }
  catch (const itk::ExceptionObject & e)
  {
    message = e.GetDescription();
  }
  unsetenv("CRANIOFACE_MEMORY_LIMIT");
  EXPECT_EQ(message.rfind(path, 0), 0u) << message;
  EXPECT_NE(message.find("12 x 10 x 7"), std::string::npos) << message;
  EXPECT_NE(message.find("CRANIOFACE_MEMORY_LIMIT"), std::string::npos) << message;
  EXPECT_NO_THROW(cf::ReadImage<ShortImage>(path));
}

TEST(ImageFileChecks, TheFuzzersDamagedVolumesWhenAvailable)
{
  const std::string dataDir = CRANIOFACE_DATA_DIR;
  const fs::path    folder = fs::path(dataDir) / "damaged-files";
  if (dataDir.empty() || !fs::is_directory(folder))
  {
    GTEST_SKIP() << "no shared damaged-files folder (CRANIOFACE_DATA_DIR/damaged-files)";
  }
  ExpectDamaged((folder / "nrrd-no-blank-line-after-header.nrrd").string(), "blank line");
  ExpectDamaged((folder / "nrrd-40-TB-sizes.nrrd").string(), "damaged sizes");
}
} // namespace
namespace
{
/** Decision: a damaged slice fails the read with one line naming it. A file GDCM cannot parse (garbage, empty,
 * another size) drops out of the series, and ITK would spread the other slices over the gap with only a warning
 * (a head of the wrong height); a truncated slice reads with undefined voxels. Neither is a CT to measure. */
TEST(ImageFileChecks, DICOMFolderWithADamagedSliceFailsNamingIt)
{
  const struct
  {
    const char * damage;
    const char * expected;
  } cases[] = {
    { "truncated", "slice IM00004.dcm is damaged: the pixel data (7fe0,0010) declares 240 bytes, 50 more than" },
    { "garbage", "a slice is missing between IM00003.dcm and IM00005.dcm" },
    { "empty", "IM00004.dcm" },
  };
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.damage);
    const std::string damage = c.damage;
    const std::string folder = OutputPath("dicom-" + damage);
    fs::remove_all(folder);
    cf::WriteDICOMSeries(MakeObliqueImage().GetPointer(), folder);
    const std::string slice = folder + "/IM00004.dcm";
    const std::string bytes = FileBytes(slice);
    WriteBytes(slice,
               damage == "truncated" ? bytes.substr(0, bytes.size() - 50)
               : damage == "garbage" ? std::string(bytes.size(), 'x')
                                     : std::string());
    const auto previous = itk::OutputWindow::GetInstance();
    const auto recorder = RecordingOutputWindow::New();
    itk::OutputWindow::SetInstance(recorder);
    ExpectDamaged(folder, c.expected);
    itk::OutputWindow::SetInstance(previous);
  }
}
} // namespace

namespace
{
/** A 7-slice series written by the project with slice IM00004.dcm's bytes changed by `damage`. */
std::string
DICOMFolderWithDamagedSlice(const std::string & name, const std::function<std::string(std::string)> & damage)
{
  const std::string folder = OutputPath("dicom-" + name);
  fs::remove_all(folder);
  cf::WriteDICOMSeries(MakeObliqueImage().GetPointer(), folder);
  const std::string slice = folder + "/IM00004.dcm";
  WriteBytes(slice, damage(FileBytes(slice)));
  return folder;
}

/** Decision: a slice whose element structure GDCM 3.0 would abort on (its asserts), or whose declared lengths
 * exceed the file (GDCM allocates them first), fails the read before GDCM parses the folder, in one line naming
 * the slice. The first case is the fuzzer's (Testing/Fuzz/Regressions/dicom): the transfer syntax's VR damaged. */
TEST(ImageFileChecks, DICOMSliceWhoseElementsWouldAbortGDCMFailsNamingIt)
{
  const auto le32 = [](std::uint32_t v) {
    return std::string{ static_cast<char>(v & 0xff),
                        static_cast<char>((v >> 8) & 0xff),
                        static_cast<char>((v >> 16) & 0xff),
                        static_cast<char>(v >> 24) };
  };
  const std::string transferSyntax("\x02\x00\x10\x00UI", 6);
  const std::string version("\x02\x00\x01\x00OB\x00\x00\x02\x00\x00\x00", 12);
  const std::string groupLength("\x02\x00\x00\x00UL\x04\x00", 8);
  const std::string modality("\x08\x00\x60\x00\x02\x00\x00\x00", 8); // implicit VR: tag, 32-bit length
  const std::string samples("\x28\x00\x02\x00\x02\x00\x00\x00\x01\x00", 10);
  const struct
  {
    const char *                            name;
    std::function<std::string(std::string)> damage;
    const char *                            expected;
  } cases[] = {
    { "meta-vr",
      [&](std::string b) { return Replaced(b, transferSyntax, transferSyntax.substr(0, 4) + ".4"); },
      "(0002,0010) has VR '.4', not a DICOM VR" },
    { "meta-undefined-length",
      [&](std::string b) { return Replaced(b, version, version.substr(0, 8) + le32(0xffffffffu)); },
      "(0002,0001) has an undefined length" },
    { "meta-sequence",
      [&](std::string b) { return Replaced(b, version, version.substr(0, 4) + "SQ" + version.substr(6)); },
      "(0002,0001) is a sequence (SQ)" },
    { "meta-past-group-length",
      [&](std::string b) { return b.replace(b.find(groupLength) + 8, 4, le32(20)); },
      "past the end of the group length (0002,0000)" },
    { "meta-only",
      [&](std::string b) {
        const auto at = b.find(groupLength) + 8;
        const auto length = static_cast<unsigned char>(b[at]) | static_cast<unsigned char>(b[at + 1]) << 8;
        return b.substr(0, at + 4 + length); // the file ends where the data set would begin
      },
      "ends with its file meta information" },
    { "dicm-only", [](std::string b) { return b.substr(0, 132); }, "ends after its DICM prefix" },
    { "element-length",
      [&](std::string b) { return Replaced(b, modality, modality.substr(0, 4) + le32(0x7fffffffu)); },
      "element (0008,0060) declares 2147483647 bytes" },
    { "samples-per-pixel",
      [&](std::string b) { return Replaced(b, samples, samples.substr(0, 8) + std::string("\x02\x00", 2)); },
      "samples per pixel (0028,0002) is 2, not 1, 3 or 4" },
  };
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.name);
    const std::string folder = DICOMFolderWithDamagedSlice(c.name, c.damage);
    ExpectDamaged(folder, std::string("slice IM00004.dcm is damaged: "));
    ExpectDamaged(folder, c.expected);
  }
  // A single file is read through GDCM's CanReadFile, which parses it: the same check first.
  const std::string single = DICOMFolderWithDamagedSlice("single", cases[0].damage) + "/IM00004.dcm";
  ExpectDamaged(single, "damaged DICOM file: file meta information element 5 (0002,0010) has VR '.4'");
}

/** Explicit VR little endian files made byte by byte beside a valid series: preamble, "DICM", a file meta
 * information of the transfer syntax only, then `dataSet`. */
std::string
ExplicitDICOMFile(const std::string & dataSet)
{
  const std::string uid("1.2.840.10008.1.2.1\0", 20);
  return std::string(128, '\0') + "DICM" + std::string("\x02\x00\x10\x00UI\x14\x00", 8) + uid + dataSet;
}

/** The explicit-VR structures GDCM asserts on, or reads only through its recoveries, fail the folder's read naming
 * the file (GDCM parses every file of the folder). */
TEST(ImageFileChecks, DICOMExplicitVRStructuresGDCMWouldAbortOnFailNamingTheFile)
{
  const std::string undefined("\xff\xff\xff\xff", 4);
  const struct
  {
    const char * name;
    std::string  dataSet;
    const char * expected;
  } cases[] = {
    { "vr-not-the-dictionarys",
      std::string("\x28\x00\x02\x00"
                  "DS\x02\x00"
                  "1 ",
                  10),
      "element (0028,0002) has VR DS, not the US of the DICOM dictionary" },
    { "undefined-length-text",
      std::string("\x08\x00\x60\x00"
                  "UT\x00\x00",
                  8) +
        undefined,
      "element (0008,0060) of VR UT has an undefined length" },
    { "item-outside-sequence",
      std::string("\xfe\xff\x00\xe0", 4) + std::string(4, '\0'),
      "an item tag (fffe,e000) outside a sequence" },
    { "nested-length",
      std::string("\x08\x00\x15\x11"
                  "SQ\x00\x00\x10\x00\x00\x00",
                  12) +
        std::string("\xfe\xff\x00\xe0\x08\x00\x00\x00", 8) +
        std::string("\x08\x00\x50\x11"
                    "UI\xff\x7f",
                    8),
      "element (0008,1150) declares 32767 bytes" },
    { "unknown-vr",
      std::string("\x08\x00\x60\x00"
                  "ZZ\x02\x00"
                  "CT",
                  10),
      "element (0008,0060) has VR 'ZZ', not a DICOM VR" },
  };
  for (const auto & c : cases)
  {
    SCOPED_TRACE(c.name);
    const std::string folder = OutputPath(std::string("dicom-explicit-") + c.name);
    fs::remove_all(folder);
    cf::WriteDICOMSeries(MakeObliqueImage().GetPointer(), folder);
    WriteBytes(folder + "/extra.dcm", ExplicitDICOMFile(c.dataSet));
    ExpectDamaged(folder, std::string("slice extra.dcm is damaged: ") + c.expected);
  }
}

/** The walk before GDCM refuses no valid encoding: the series re-encoded by GDCM in explicit VR little endian and
 * in JPEG lossless (encapsulated pixel data: fragments) reads with the same voxels. */
TEST(ImageFileChecks, DICOMSeriesInExplicitVRAndJPEGLosslessStillRead)
{
  const auto image = MakeObliqueImage();
  for (const auto & syntax :
       { gdcm::TransferSyntax::ExplicitVRLittleEndian, gdcm::TransferSyntax::JPEGLosslessProcess14_1 })
  {
    const std::string name = gdcm::TransferSyntax::GetTSString(syntax);
    SCOPED_TRACE(name);
    const std::string folder = OutputPath("dicom-" + name);
    fs::remove_all(folder);
    cf::WriteDICOMSeries(image.GetPointer(), folder);
    for (const auto & entry : fs::directory_iterator(folder))
    {
      gdcm::ImageReader reader;
      reader.SetFileName(entry.path().string().c_str());
      ASSERT_TRUE(reader.Read());
      gdcm::ImageChangeTransferSyntax change;
      change.SetTransferSyntax(syntax);
      change.SetInput(reader.GetImage());
      ASSERT_TRUE(change.Change());
      gdcm::ImageWriter writer;
      writer.SetFile(reader.GetFile());
      writer.SetImage(change.GetOutput());
      writer.SetFileName(entry.path().string().c_str());
      ASSERT_TRUE(writer.Write());
    }
    ASSERT_NE(FileBytes(folder + "/IM00004.dcm").find(name), std::string::npos);
    const auto read = cf::ReadImage<ShortImage>(folder);
    ASSERT_EQ(read->GetLargestPossibleRegion().GetSize(), image->GetLargestPossibleRegion().GetSize());
    for (const itk::IndexValueType k : { 0, 3, 6 })
    {
      EXPECT_EQ(read->GetPixel({ { 5, 4, k } }), image->GetPixel({ { 5, 4, k } }));
    }
  }
}

/** GDCM reads a file without the 128-byte preamble and "DICM" from its file meta information: it still reads. */
TEST(ImageFileChecks, DICOMSlicesWithoutPreambleStillRead)
{
  const std::string folder = OutputPath("dicom-no-preamble");
  fs::remove_all(folder);
  const auto image = MakeObliqueImage();
  cf::WriteDICOMSeries(image.GetPointer(), folder);
  for (const auto & entry : fs::directory_iterator(folder))
  {
    const std::string bytes = FileBytes(entry.path().string());
    ASSERT_EQ(bytes.substr(128, 4), "DICM");
    WriteBytes(entry.path().string(), bytes.substr(132));
  }
  const auto read = cf::ReadImage<ShortImage>(folder);
  EXPECT_EQ(read->GetLargestPossibleRegion().GetSize(), image->GetLargestPossibleRegion().GetSize());
  EXPECT_EQ(read->GetPixel({ { 5, 4, 3 } }), image->GetPixel({ { 5, 4, 3 } }));
}
} // namespace

namespace
{
template <typename TPixel>
std::string
WriteFourVoxels(const std::string & name, const std::array<TPixel, 4> & values)
{
  using ImageType = itk::Image<TPixel, 3>;
  auto image = ImageType::New();
  image->SetRegions(typename ImageType::SizeType{ { 4, 1, 1 } });
  image->Allocate();
  for (itk::IndexValueType i = 0; i < 4; ++i)
  {
    image->SetPixel({ { i, 0, 0 } }, values[i]);
  }
  const std::string path = OutputPath(name);
  auto              writer = itk::ImageFileWriter<ImageType>::New();
  writer->SetInput(image);
  writer->SetFileName(path);
  writer->Update();
  return path;
}
} // namespace

TEST(ImageIO, WiderVoxelTypesAreClampedToShortWithOneWarningAndNonFiniteVoxelsRefused)
{
  // A CT stored as float (or double, or 32-bit integers): ITK's own conversion to short is undefined behaviour
  // beyond a short's range (the fuzzers' -6.6e35); ours clamps, says so once, and refuses NaN and infinity.
  const std::vector<std::string> paths = {
    WriteFourVoxels<float>("wide-float.nii", { -6.6e35F, 40000.0F, 123.7F, -1024.0F }),
    WriteFourVoxels<double>("wide-double.nrrd", { -1e300, 40000.0, 123.7, -1024.0 }),
    WriteFourVoxels<int>("wide-int.mha", { -2000000000, 40000, 123, -1024 }),
  };
  for (const auto & path : paths)
  {
    const auto previous = itk::OutputWindow::GetInstance();
    const auto recorder = RecordingOutputWindow::New();
    itk::OutputWindow::SetInstance(recorder);
    const auto image = cf::ReadImage<ShortImage>(path);
    itk::OutputWindow::SetInstance(previous);
    EXPECT_EQ(image->GetPixel({ { 0, 0, 0 } }), -32768) << path;
    EXPECT_EQ(image->GetPixel({ { 1, 0, 0 } }), 32767) << path;
    EXPECT_EQ(image->GetPixel({ { 2, 0, 0 } }), 123) << path;
    EXPECT_EQ(image->GetPixel({ { 3, 0, 0 } }), -1024) << path;
    EXPECT_NE(recorder->Text.find("2 of 4 voxels"), std::string::npos) << recorder->Text;
    EXPECT_EQ(recorder->Text.find("WARNING"), recorder->Text.rfind("WARNING")) << "one warning: " << recorder->Text;
  }
  // A MetaImage keeps the NaN as written (ITK 5.2's NIfTI reader does not hand NaN voxels on: it reads them as
  // numbers).
  const std::string nan = WriteFourVoxels<float>("nan-float.mha", { 1.0F, std::nanf(""), 2.0F, 3.0F });
  try
  {
    cf::ReadImage<ShortImage>(nan);
    FAIL() << "a NaN voxel was read";
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string message = e.GetDescription();
    EXPECT_NE(message.find(nan), std::string::npos) << message;
    EXPECT_NE(message.find("NaN"), std::string::npos) << message;
  }
  // Read as float, a float file is ITK's, unchanged.
  const auto asFloat = cf::ReadImage<FloatImage>(paths[0]);
  EXPECT_FLOAT_EQ(asFloat->GetPixel({ { 2, 0, 0 } }), 123.7F);
}
