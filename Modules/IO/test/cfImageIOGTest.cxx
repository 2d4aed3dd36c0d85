#include "cfImageIO.h"

#include "itkEuler3DTransform.h"
#include "itkImageFileWriter.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkRGBPixel.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
} // namespace
