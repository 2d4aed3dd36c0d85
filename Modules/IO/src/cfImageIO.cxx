#include "cfImageIO.h"

#include "cfCapturedStderr.h"

#include "cfImageFileChecks.h"
#include "cfMacro.h"
#include "cfResourceLimits.h"
#include "cfStringUtilities.h"
#include "cfTemporaryOutputPath.h"

// Including the reader brings in ITK's IO factory register manager (ITK_USE_FILE defines
// ITK_IO_FACTORY_REGISTER_MANAGER), so loading this library registers the NRRD, Meta, NIfTI, GDCM, ... IOs.
#include "itkGDCMImageIO.h"
#include "itkGDCMSeriesFileNames.h"
#include "itkImageFileReader.h"
#include "itkImageFileWriter.h"
#include "itkImageIOFactory.h"
#include "itkImageSeriesReader.h"
#include "itkImageSeriesWriter.h"
#include "itkMetaDataObject.h"

#include <gdcmAttribute.h>
#include <gdcmFileMetaInformation.h>
#include <gdcmReader.h>
#include <gdcmScanner.h>
#include <gdcmTrace.h>

#include <Eigen/Dense>

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <cstdio>
#include <iomanip>
#include <map>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace cf
{
namespace
{
/** ITK's descriptions run over several lines and start with "itk::ERROR: NrrdImageIO(0x...): "; a user needs
 * the first sentence. */
std::string
ShortMessage(const itk::ExceptionObject & e)
{
  std::string text = e.GetDescription();
  const auto  marker = text.find("): ");
  if (text.rfind("itk::ERROR", 0) == 0 && marker != std::string::npos)
  {
    text = text.substr(marker + 3);
  }
  std::istringstream lines(text);
  std::string        line;
  std::string        first;
  while (std::getline(lines, line))
  {
    const auto start = line.find_first_not_of(" \t\r");
    if (start != std::string::npos)
    {
      first = line.substr(start);
      break;
    }
  }
  while (!first.empty() && (first.back() == '\r' || first.back() == ' '))
  {
    first.pop_back();
  }
  if (first.size() > 160)
  {
    first = first.substr(0, 157) + "...";
  }
  return first.empty() ? std::string("unknown error") : first;
}

/** " (the reader printed: ...)" for an error message, or nothing. */
std::string
Printed(const std::string & captured)
{
  return captured.empty() ? std::string() : "; the reader printed: " + captured;
}

/** After a read that succeeded, what the reader printed is a one-line warning. */
void
WarnPrinted(const std::string & path, const std::string & captured)
{
  if (!captured.empty())
  {
    itkGenericOutputMacro(<< path << ": the image reader reported: " << captured);
  }
}

std::vector<std::pair<std::string, std::vector<std::string>>>
ScanDICOMFolder(const std::string & folder)
{
  auto names = itk::GDCMSeriesFileNames::New();
  // Series details split one SeriesInstanceUID into stacks of equal orientation and size (a localizer filed
  // under the same UID would otherwise be read as a slice of the volume).
  names->SetUseSeriesDetails(true);
  // GDCM's warnings about a folder's other files are not the user's business; the switch is global in ITK, so
  // it is restored for the warnings that are (ITK's "missing slices", our own).
  const bool warnings = itk::Object::GetGlobalWarningDisplay();
  itk::Object::SetGlobalWarningDisplay(false);
  const auto restore = [warnings] { itk::Object::SetGlobalWarningDisplay(warnings); };
  std::vector<std::pair<std::string, std::vector<std::string>>> series;
  // GDCM parses every file of the folder, and damaged element lengths make it assert (abort) or allocate what the
  // file cannot hold: each file is walked first, and a damaged one fails the read naming it, as a damaged slice does.
  std::vector<fs::path> files;
  std::error_code       ec;
  for (const auto & entry : fs::directory_iterator(folder, ec))
  {
    if (entry.is_regular_file(ec))
    {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto & file : files)
  {
    const std::string problem = detail::DICOMFileProblem(file.string());
    if (!problem.empty())
    {
      restore();
      cfThrowMacro(folder << ": slice " << file.filename().string() << " is damaged: " << problem);
    }
  }
  try
  {
    names->SetDirectory(folder);
    for (const auto & uid : names->GetSeriesUIDs())
    {
      series.emplace_back(uid, names->GetFileNames(uid)); // sorted by position along the slice normal
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    restore();
    cfThrowMacro(folder << ": cannot scan DICOM folder (" << ShortMessage(e) << ")");
  }
  restore();
  return series;
}

/** "UID (N files, "description"); ..." for an error message, largest first. */
std::string
DescribeSeries(std::vector<std::pair<std::string, std::vector<std::string>>> series)
{
  std::sort(
    series.begin(), series.end(), [](const auto & a, const auto & b) { return a.second.size() > b.second.size(); });
  std::ostringstream text;
  for (std::size_t i = 0; i < series.size(); ++i)
  {
    text << (i ? "; " : "") << series[i].first << " (" << series[i].second.size() << " files";
    if (!series[i].second.empty())
    {
      auto        io = itk::GDCMImageIO::New();
      std::string description;
      try
      {
        io->SetFileName(series[i].second.front());
        io->ReadImageInformation();
        io->GetValueFromTag("0008|103e", description);
      }
      catch (const itk::ExceptionObject &)
      {
        description.clear(); // the description only helps to choose; a file GDCM cannot parse has none
      }
      while (!description.empty() && (description.back() == ' ' || description.back() == '\0'))
      {
        description.pop_back();
      }
      std::replace(description.begin(), description.end(), '\n', ' ');
      if (!description.empty())
      {
        text << ", \"" << description << '"';
      }
    }
    text << ")";
  }
  return text.str();
}

std::pair<std::string, std::vector<std::string>>
ChooseDICOMSeries(const std::string & folder, const std::string & seriesUID)
{
  const auto series = ScanDICOMFolder(folder);
  if (series.empty())
  {
    cfThrowMacro(folder << ": folder holds no DICOM series (and a folder is not an image file)");
  }
  const std::pair<std::string, std::vector<std::string>> * best = nullptr;
  for (const auto & s : series)
  {
    // With series details GDCM appends attributes to the UID ("<SeriesInstanceUID>.<more>").
    const bool matches = seriesUID.empty() || s.first == seriesUID ||
                         (s.first.size() > seriesUID.size() && s.first.compare(0, seriesUID.size(), seriesUID) == 0 &&
                          s.first[seriesUID.size()] == '.');
    if (matches && (best == nullptr || s.second.size() > best->second.size()))
    {
      best = &s;
    }
  }
  if (best == nullptr)
  {
    cfThrowMacro(folder << ": no DICOM series with UID " << seriesUID << " (" << DescribeSeries(series) << ")");
  }
  if (seriesUID.empty() && series.size() > 1)
  {
    std::size_t next = 0;
    for (const auto & s : series)
    {
      next = &s == best ? next : std::max(next, s.second.size());
    }
    if (static_cast<double>(best->second.size()) < DICOMLargestSeriesFactor * static_cast<double>(next))
    {
      cfThrowMacro(folder << ": " << series.size() << " DICOM series and none clearly the largest; choose one by its "
                          << "UID (CLIs: --seriesUID): " << DescribeSeries(series));
    }
  }
  if (best->second.empty())
  {
    cfThrowMacro(folder << ": DICOM series " << best->first << " has no readable files");
  }
  return *best;
}

/** GDCM's own warnings and errors off while we read a folder (they go to stderr, and we report one line). */
class QuietGDCM
{
public:
  QuietGDCM()
    : m_Warning(gdcm::Trace::GetWarningFlag())
    , m_Error(gdcm::Trace::GetErrorFlag())
  {
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
  }
  ~QuietGDCM()
  {
    gdcm::Trace::SetWarning(m_Warning);
    gdcm::Trace::SetError(m_Error);
  }
  QuietGDCM(const QuietGDCM &) = delete;
  QuietGDCM &
  operator=(const QuietGDCM &) = delete;

private:
  bool m_Warning;
  bool m_Error;
};

/** A gap between consecutive slices of at least this many times the usual spacing is a missing slice. */
constexpr double DICOMMissingSliceGap = 1.5;

/** Refuses a series with a missing slice (a damaged or non-DICOM file among the slices drops out of the series,
 * and ITK would spread the remaining slices over the gap with a warning only: a head of the wrong height).
 * `normal` is the slice normal; the files are in slice order. */
void
CheckDICOMSliceGaps(const std::string & folder, const std::vector<std::string> & files, const double normal[3])
{
  if (files.size() < 3)
  {
    return;
  }
  gdcm::Scanner   scanner;
  const gdcm::Tag position(0x0020, 0x0032);
  scanner.AddTag(position);
  if (!scanner.Scan(files))
  {
    return; // ITK has read these headers already; positions it could not read leave its own spacing
  }
  std::vector<double> along;
  for (const auto & f : files)
  {
    const char * value = scanner.GetValue(f.c_str(), position);
    double       p[3] = { 0, 0, 0 };
    if (value == nullptr || std::sscanf(value, "%lf\\%lf\\%lf", &p[0], &p[1], &p[2]) != 3)
    {
      return;
    }
    along.push_back(p[0] * normal[0] + p[1] * normal[1] + p[2] * normal[2]);
  }
  std::vector<double> gaps;
  for (std::size_t i = 1; i < along.size(); ++i)
  {
    gaps.push_back(std::abs(along[i] - along[i - 1]));
  }
  std::vector<double> sorted = gaps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double usual = sorted[sorted.size() / 2];
  for (std::size_t i = 0; i < gaps.size(); ++i)
  {
    if (usual > 0.0 && gaps[i] > DICOMMissingSliceGap * usual)
    {
      std::set<std::string> inSeries;
      for (const auto & f : files)
      {
        inSeries.insert(fs::path(f).filename().string());
      }
      std::string     others;
      std::error_code ec;
      for (const auto & entry : fs::directory_iterator(folder, ec))
      {
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file() && inSeries.count(name) == 0 && others.size() < 120)
        {
          others += (others.empty() ? "" : ", ") + name;
        }
      }
      cfThrowMacro(
        folder << ": a slice is missing between " << fs::path(files[i]).filename().string() << " and "
               << fs::path(files[i + 1]).filename().string() << " (" << gaps[i] << " mm apart, " << usual
               << " mm elsewhere)"
               << (others.empty() ? std::string() : "; files not read as slices of the series (damaged?): " + others));
    }
  }
}

/** Refuses a slice whose file ends before the pixel data its rows, columns and bits allocated need (a truncated
 * file, which GDCM reads with a warning on stderr, leaving the rest of the slice's voxels undefined). GDCM stops
 * at the start of the pixel data's value when asked to skip it: the headers only are read. */
void
CheckDICOMPixelData(const std::string & folder, const std::vector<std::string> & files)
{
  const gdcm::Tag pixelData(0x7fe0, 0x0010);
  for (const auto & f : files)
  {
    const std::string name = fs::path(f).filename().string();
    gdcm::Reader      reader;
    reader.SetFileName(f.c_str());
    if (!reader.ReadUpToTag(pixelData, { pixelData }))
    {
      cfThrowMacro(folder << ": slice " << name << " cannot be read as DICOM");
    }
    if (reader.GetFile().GetHeader().GetDataSetTransferSyntax().IsEncapsulated())
    {
      continue; // compressed pixel data: their decoder checks them
    }
    const gdcm::DataSet &           data = reader.GetFile().GetDataSet();
    gdcm::Attribute<0x0028, 0x0010> rows{ 0 };
    gdcm::Attribute<0x0028, 0x0011> columns{ 0 };
    gdcm::Attribute<0x0028, 0x0100> bits{ 0 };
    gdcm::Attribute<0x0028, 0x0002> samples{ 1 };
    rows.SetFromDataSet(data);
    columns.SetFromDataSet(data);
    bits.SetFromDataSet(data);
    samples.SetFromDataSet(data);
    const std::uint64_t needed =
      ResourceLimits::SaturatingBytes({ rows.GetValue(), columns.GetValue(), samples.GetValue() }, bits.GetValue()) / 8;
    std::error_code     ec;
    const std::uint64_t size = fs::file_size(f, ec);
    const std::uint64_t start = std::min<std::uint64_t>(size, reader.GetStreamCurrentPosition());
    if (!ec && size - start < needed)
    {
      cfThrowMacro(folder << ": slice " << name << " ends " << needed - (size - start)
                          << " bytes short of its pixel data (truncated file)");
    }
  }
}

/** A DICOM UID under the 2.25 root (ISO/IEC 9834-8: a random 128-bit UUID written as one decimal number). */
std::string
GenerateUID()
{
  std::random_device                           device;
  std::uniform_int_distribution<std::uint64_t> draw;
  unsigned __int128 value = (static_cast<unsigned __int128>(draw(device)) << 64) | draw(device);
  value &= ~(static_cast<unsigned __int128>(0xF000) << 48); // UUID version 4 ...
  value |= static_cast<unsigned __int128>(0x4000) << 48;
  std::string digits;
  do
  {
    digits.insert(digits.begin(), static_cast<char>('0' + static_cast<int>(value % 10)));
    value /= 10;
  } while (value != 0);
  return "2.25." + digits;
}

bool
IsFolder(const std::string & path)
{
  std::error_code ec;
  return fs::is_directory(path, ec);
}

void
CheckExists(const std::string & path)
{
  std::error_code ec;
  if (path.empty())
  {
    cfThrowMacro("image path is empty");
  }
  if (!fs::exists(path, ec))
  {
    cfThrowMacro(path << ": file or folder does not exist");
  }
}

void
FillGeometry(ImageInformation & info, const itk::ImageIOBase * io)
{
  info.Dimension = io->GetNumberOfDimensions();
  info.ComponentType = itk::ImageIOBase::GetComponentTypeAsString(io->GetComponentType());
  info.PixelType = itk::ImageIOBase::GetPixelTypeAsString(io->GetPixelType());
  info.NumberOfComponents = io->GetNumberOfComponents();
  info.Size.clear();
  info.Spacing.clear();
  info.Origin.clear();
  info.Direction.assign(info.Dimension, std::vector<double>(info.Dimension, 0.0));
  for (unsigned d = 0; d < info.Dimension; ++d)
  {
    info.Size.push_back(io->GetDimensions(d));
    info.Spacing.push_back(io->GetSpacing(d));
    info.Origin.push_back(io->GetOrigin(d));
    const auto column = io->GetDirection(d);
    for (unsigned r = 0; r < info.Dimension && r < column.size(); ++r)
    {
      info.Direction[r][d] = column[r];
    }
  }
}

void
CheckScalarVolume(const ImageInformation & info, const std::string & path)
{
  if (info.NumberOfComponents != 1)
  {
    cfThrowMacro(path << ": " << info.PixelType << " image with " << info.NumberOfComponents
                      << " components per voxel; a scalar (grey-level) volume is needed");
  }
  if (info.Dimension < 3)
  {
    cfThrowMacro(path << ": " << info.Dimension << "D image; a 3D volume is needed");
  }
  for (unsigned d = 3; d < info.Dimension; ++d)
  {
    if (info.Size[d] > 1)
    {
      cfThrowMacro(path << ": " << info.Dimension << "D image with " << info.Size[d]
                        << " volumes; a single 3D volume is needed");
    }
  }
}

/** Below this, max |DᵀD − I| is the round-off of directions stored in single precision (NIfTI's quaternions)
 * or with six decimals (DICOM's Image Orientation): accepted as is. */
constexpr double DirectionRoundOff = 1e-5;
/** Up to this, a direction is a scanner's or converter's rounding of a rotation and is orthonormalized with a
 * warning; beyond it the axes are sheared or scaled and the volume's geometry cannot be trusted. */
constexpr double DirectionRepairable = 1e-2;

/** Refuses spacing, origin and direction that would place voxels nowhere (0, negative, NaN, infinite,
 * singular); orthonormalizes a direction that is a rotation up to rounding. Returns true when it repaired the
 * direction (in `info`). */
bool
CheckInformation(ImageInformation & info, const std::string & path, bool warn)
{
  const unsigned n = std::min(info.Dimension, 3u);
  for (unsigned d = 0; d < n; ++d)
  {
    if (!(std::isfinite(info.Spacing[d]) && info.Spacing[d] > 0.0))
    {
      cfThrowMacro(path << ": voxel spacing along axis " << d << " is " << info.Spacing[d]
                        << " (a positive number of mm is needed)");
    }
    if (!std::isfinite(info.Origin[d]))
    {
      cfThrowMacro(path << ": origin coordinate " << d << " is " << info.Origin[d] << " (a finite number is needed)");
    }
  }
  if (n < 3)
  {
    return false; // CheckScalarVolume refuses it with its own message
  }
  Eigen::Matrix3d direction;
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned c = 0; c < 3; ++c)
    {
      direction(r, c) = info.Direction[r][c];
    }
  }
  if (!direction.allFinite())
  {
    cfThrowMacro(path << ": direction matrix holds non-finite numbers");
  }
  const double determinant = direction.determinant();
  const double error = (direction.transpose() * direction - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (std::abs(determinant) < 1e-6)
  {
    cfThrowMacro(path << ": direction matrix is singular (determinant " << determinant
                      << "): two axes are parallel or one is zero");
  }
  if (!(error <= DirectionRepairable))
  {
    cfThrowMacro(path << ": direction matrix is not orthonormal (max |DᵀD − I| = " << error
                      << "): sheared or scaled axes are not a scanner's geometry");
  }
  if (error <= DirectionRoundOff)
  {
    return false;
  }
  // The nearest rotation (or reflection): the polar factor U Vᵀ of the SVD.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(direction, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d                   repaired = svd.matrixU() * svd.matrixV().transpose();
  for (unsigned r = 0; r < 3; ++r)
  {
    for (unsigned c = 0; c < 3; ++c)
    {
      info.Direction[r][c] = repaired(r, c);
    }
  }
  if (warn)
  {
    itkGenericOutputMacro(<< path << ": direction matrix is not orthonormal (max |DᵀD − I| = " << error
                          << "), orthonormalized to the nearest rotation");
  }
  return true;
}

/** Bytes per voxel component of ITK's component type name. */
std::uint64_t
ComponentSize(const std::string & type)
{
  if (type == "char" || type == "unsigned_char")
  {
    return 1;
  }
  if (type == "short" || type == "unsigned_short")
  {
    return 2;
  }
  if (type == "int" || type == "unsigned_int" || type == "float")
  {
    return 4;
  }
  return 8;
}

std::string
JoinNumbers(std::initializer_list<double> values)
{
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << std::setprecision(10);
  bool first = true;
  for (const double v : values)
  {
    out << (first ? "" : "\\") << (std::abs(v) < 1e-12 ? 0.0 : v);
    first = false;
  }
  return out.str();
}
} // namespace

namespace
{
/** ReadImageInformation, and whether the direction was repaired (see CheckGeometry). `warn` false keeps the
 * repair's warning for the read of the voxels. */
ImageInformation
ReadCheckedInformation(const std::string & path, const std::string & seriesUID, bool warn, bool & repaired)
{
  CheckExists(path);
  ImageInformation info;
  if (IsFolder(path))
  {
    // GDCM prints its own errors ("Serious bug" for some damaged slices) on stderr, outside ITK's output window.
    CapturedStderr capture;
    const auto     series = ChooseDICOMSeries(path, seriesUID);
    using SeriesReaderType = itk::ImageSeriesReader<itk::Image<float, 3>>;
    auto io = itk::GDCMImageIO::New();
    auto reader = SeriesReaderType::New();
    reader->SetImageIO(io);
    reader->SetFileNames(series.second);
    try
    {
      reader->UpdateOutputInformation(); // reads headers; spacing along the normal from slice positions
    }
    catch (const itk::ExceptionObject & e)
    {
      cfThrowMacro(path << ": cannot read DICOM series header (" << ShortMessage(e) << ")");
    }
    FillGeometry(info, io);
    const auto * output = reader->GetOutput();
    info.Dimension = 3;
    info.Size.assign(3, 0);
    info.Spacing.assign(3, 0.0);
    info.Origin.assign(3, 0.0);
    info.Direction.assign(3, std::vector<double>(3, 0.0));
    for (unsigned d = 0; d < 3; ++d)
    {
      info.Size[d] = output->GetLargestPossibleRegion().GetSize()[d];
      info.Spacing[d] = output->GetSpacing()[d];
      info.Origin[d] = output->GetOrigin()[d];
      for (unsigned r = 0; r < 3; ++r)
      {
        info.Direction[r][d] = output->GetDirection()(r, d);
      }
    }
    info.IsDICOMSeries = true;
    info.SeriesUID = series.first;
    info.FileNames = series.second;
    {
      const double    normal[3] = { info.Direction[0][2], info.Direction[1][2], info.Direction[2][2] };
      const QuietGDCM quiet;
      CheckDICOMSliceGaps(path, info.FileNames, normal);
    }
    WarnPrinted(path, capture.Take());
    repaired = CheckInformation(info, path, warn);
    return info;
  }
  itk::ImageIOBase::Pointer io;
  {
    // GDCM's CanReadFile parses a DICOM file, asserting (aborting) on some damage.
    const std::string problem = detail::DICOMFileProblem(path);
    if (!problem.empty())
    {
      cfThrowMacro(path << ": damaged DICOM file: " << problem);
    }
  }
  {
    CapturedStderr capture; // the IOs' CanReadFile parse the header too
    io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::ImageIOFactory::IOFileModeEnum::ReadMode);
    const std::string printed = capture.Take();
    if (io.IsNull())
    {
      cfThrowMacro(path << ": not an image file ITK can read" << Printed(printed));
    }
    WarnPrinted(path, printed);
  }
  {
    // ITK picks the IO by the file's contents when the one of its extension cannot read it: a damaged .nii.gz may
    // be handed to the PNG IO, whose libpng aborts the program on a bad chunk. A file named as one of the volume
    // formats is read by that format's IO only.
    std::string name = fs::path(path).filename().string();
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    const auto endsWith = [&name](const std::string & suffix) {
      return name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    std::string expected;
    if (endsWith(".nii") || endsWith(".nii.gz") || endsWith(".hdr") || endsWith(".img") || endsWith(".img.gz"))
    {
      expected = "NiftiImageIO";
    }
    else if (endsWith(".nrrd") || endsWith(".nhdr"))
    {
      expected = "NrrdImageIO";
    }
    else if (endsWith(".mha") || endsWith(".mhd"))
    {
      expected = "MetaImageIO";
    }
    if (!expected.empty() && expected != io->GetNameOfClass())
    {
      cfThrowMacro(path << ": not a " << expected.substr(0, expected.size() - 7)
                        << " file its name says it is (damaged header; ITK would read it as " << io->GetNameOfClass()
                        << ")");
    }
  }
  io->SetFileName(path);
  // ITK's NRRD, MetaImage and NIfTI readers trust the header's text and counts (an overlong field overflows
  // NrrdIO's error buffer; damaged sizes make them allocate terabytes): check it first.
  detail::CheckImageFileHeader(path, io->GetNameOfClass());
  {
    CapturedStderr capture;
    try
    {
      io->ReadImageInformation();
    }
    catch (const itk::ExceptionObject & e)
    {
      const std::string printed = capture.Take();
      cfThrowMacro(path << ": cannot read image header (" << ShortMessage(e) << Printed(printed) << ")");
    }
    WarnPrinted(path, capture.Take());
  }
  FillGeometry(info, io);
  info.FileNames = { path };
  repaired = CheckInformation(info, path, warn);
  return info;
}
} // namespace

CTPixelType
CTPixelTypeOf(const ImageInformation & info)
{
  const std::string & c = info.ComponentType;
  if (c == "unsigned_short")
  {
    return CTPixelType::UnsignedShort;
  }
  if (c == "short" || c == "char" || c == "unsigned_char")
  {
    return CTPixelType::Short;
  }
  return CTPixelType::Float;
}

ImageInformation
ReadImageInformation(const std::string & path, const std::string & seriesUID)
{
  bool repaired = false;
  return ReadCheckedInformation(path, seriesUID, false, repaired);
}

namespace
{
/** Reads the voxels as TFileImage's pixel type (ITK converts from the file's type when they differ). */
template <typename TFileImage>
typename TFileImage::Pointer
ReadVoxels(const std::string & path, const ImageInformation & info)
{
  typename TFileImage::Pointer image;
  CapturedStderr               capture;
  try
  {
    if (info.IsDICOMSeries)
    {
      auto reader = itk::ImageSeriesReader<TFileImage>::New();
      reader->SetImageIO(itk::GDCMImageIO::New());
      reader->SetFileNames(info.FileNames);
      reader->Update();
      image = reader->GetOutput();
    }
    else
    {
      auto reader = itk::ImageFileReader<TFileImage>::New();
      reader->SetFileName(path);
      reader->Update();
      image = reader->GetOutput();
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    const std::string printed = capture.Take();
    cfThrowMacro(path << ": cannot read image data, file truncated or corrupt (" << ShortMessage(e) << Printed(printed)
                      << ")");
  }
  WarnPrinted(path, capture.Take());
  image->DisconnectPipeline();
  return image;
}

/** The range of ITK's component type `type` (name of GetComponentTypeAsString). */
std::pair<long double, long double>
ComponentRange(const std::string & type)
{
  const auto range = [](auto v) {
    using T = decltype(v);
    return std::pair<long double, long double>(std::numeric_limits<T>::lowest(), std::numeric_limits<T>::max());
  };
  static const std::map<std::string, std::pair<long double, long double>> ranges{
    { "unsigned_char", range(std::uint8_t{}) },
    { "char", range(std::int8_t{}) },
    { "unsigned_short", range(std::uint16_t{}) },
    { "short", range(std::int16_t{}) },
    { "unsigned_int", range(std::uint32_t{}) },
    { "int", range(std::int32_t{}) },
    { "unsigned_long", range(static_cast<unsigned long>(0)) },
    { "long", range(0L) },
    { "unsigned_long_long", range(0ULL) },
    { "long_long", range(0LL) },
    { "float", range(0.0F) },
    { "double", range(0.0) },
  };
  const auto it = ranges.find(type);
  return it != ranges.end() ? it->second : range(0.0);
}

/** The voxels of `in` in TImage's type: NaN and infinite voxels refused, values outside the type's range clamped
 * to it with a one-line warning (a CT stored as float may pad outside its field of view with huge negative
 * values; HU beyond a short's range are not tissue), the rest cast (truncated toward zero, as ITK's conversion).
 * No conversion of a value that does not fit (undefined behaviour for a floating-point value). */
template <typename TImage, typename TFileImage>
typename TImage::Pointer
ConvertVoxels(const TFileImage * in, const std::string & path, const std::string & fileType)
{
  using PixelType = typename TImage::PixelType;
  auto out = TImage::New();
  out->SetRegions(in->GetLargestPossibleRegion());
  out->SetSpacing(in->GetSpacing());
  out->SetOrigin(in->GetOrigin());
  out->SetDirection(in->GetDirection());
  out->Allocate();
  const auto *      source = in->GetBufferPointer();
  auto *            target = out->GetBufferPointer();
  const std::size_t count = in->GetLargestPossibleRegion().GetNumberOfPixels();
  const long double lowest = std::numeric_limits<PixelType>::lowest();
  const long double highest = std::numeric_limits<PixelType>::max();
  std::uint64_t     clamped = 0;
  for (std::size_t i = 0; i < count; ++i)
  {
    const long double v = static_cast<long double>(source[i]);
    if (!std::isfinite(v))
    {
      const auto index = in->ComputeIndex(static_cast<typename TFileImage::OffsetValueType>(i));
      cfThrowMacro(path << ": voxel [" << index[0] << ", " << index[1] << ", " << index[2] << "] is "
                        << (std::isnan(v) ? "NaN" : "infinite") << " (" << fileType
                        << " file); a CT needs a finite value in every voxel");
    }
    if (v < lowest)
    {
      target[i] = std::numeric_limits<PixelType>::lowest();
      ++clamped;
    }
    else if (v > highest)
    {
      target[i] = std::numeric_limits<PixelType>::max();
      ++clamped;
    }
    else
    {
      target[i] = static_cast<PixelType>(source[i]);
    }
  }
  if (clamped > 0)
  {
    itkGenericOutputMacro(<< path << ": " << clamped << " of " << count << " voxels of this " << fileType
                          << " file are outside the range of "
                          << itk::ImageIOBase::GetComponentTypeAsString(
                               itk::ImageIOBase::MapPixelType<PixelType>::CType)
                          << " [" << lowest << ", " << highest << "] and were clamped to it");
  }
  return out;
}

/** The voxels in TImage's type. ITK's own conversion is used only where every value of the file's type fits
 * (ConvertPixelBuffer static_casts: a float beyond a short's range is undefined behaviour); a float file is
 * otherwise read as float, any other as double, and converted by ConvertVoxels. */
template <typename TPixel>
std::uint64_t
IntermediateBytes(const std::string & fileType)
{
  const auto [fileLowest, fileHighest] = ComponentRange(fileType);
  const bool fits = static_cast<long double>(std::numeric_limits<TPixel>::lowest()) <= fileLowest &&
                    fileHighest <= static_cast<long double>(std::numeric_limits<TPixel>::max()) &&
                    (std::is_floating_point<TPixel>::value || !(fileType == "float" || fileType == "double"));
  return fits ? 0 : fileType == "float" ? sizeof(float) : sizeof(double);
}

template <typename TImage>
typename TImage::Pointer
ReadVoxelsAs(const std::string & path, const ImageInformation & info)
{
  const std::uint64_t intermediate = IntermediateBytes<typename TImage::PixelType>(info.ComponentType);
  if (intermediate == 0)
  {
    return ReadVoxels<TImage>(path, info);
  }
  if (intermediate == sizeof(float))
  {
    const auto voxels = ReadVoxels<itk::Image<float, 3>>(path, info);
    return ConvertVoxels<TImage>(voxels.GetPointer(), path, info.ComponentType);
  }
  const auto voxels = ReadVoxels<itk::Image<double, 3>>(path, info);
  return ConvertVoxels<TImage>(voxels.GetPointer(), path, info.ComponentType);
}
} // namespace

template <typename TImage>
typename TImage::Pointer
ReadImage(const std::string & path, const std::string & seriesUID)
{
  static_assert(TImage::ImageDimension == 3, "ReadImage reads 3D volumes");
  bool                   repaired = false;
  const ImageInformation info = ReadCheckedInformation(path, seriesUID, true, repaired);
  CheckScalarVolume(info, path);
  {
    // ITK allocates the output and, when the file's type differs, a buffer of the file's voxels as well; a
    // conversion of ours (ReadVoxelsAs) reads into float or double first.
    const std::uint64_t voxels = ResourceLimits::SaturatingBytes({ info.Size[0], info.Size[1], info.Size[2] }, 1);
    const std::uint64_t fileBytes = ComponentSize(info.ComponentType);
    const std::uint64_t intermediate = IntermediateBytes<typename TImage::PixelType>(info.ComponentType);
    const std::uint64_t readBytes = intermediate == 0 ? sizeof(typename TImage::PixelType) : intermediate;
    const std::uint64_t perVoxel = readBytes + (fileBytes == readBytes ? 0 : fileBytes) +
                                   (intermediate == 0 ? 0 : sizeof(typename TImage::PixelType));
    try
    {
      ResourceLimits::CheckAllocation(ResourceLimits::SaturatingBytes({ voxels }, perVoxel),
                                      path + ": a volume of " + std::to_string(info.Size[0]) + " x " +
                                        std::to_string(info.Size[1]) + " x " + std::to_string(info.Size[2]) +
                                        " voxels");
    }
    catch (const std::length_error & e)
    {
      cfThrowMacro(e.what());
    }
  }
  if (info.IsDICOMSeries)
  {
    const QuietGDCM quiet;
    CheckDICOMPixelData(path, info.FileNames);
  }
  typename TImage::Pointer image = ReadVoxelsAs<TImage>(path, info);
  image->DisconnectPipeline();
  if (repaired)
  {
    typename TImage::DirectionType direction;
    for (unsigned r = 0; r < 3; ++r)
    {
      for (unsigned c = 0; c < 3; ++c)
      {
        direction(r, c) = info.Direction[r][c];
      }
    }
    image->SetDirection(direction);
  }
  return image;
}

template <typename TImage>
void
WriteImage(const TImage * image, const std::string & path, bool compress)
{
  if (image == nullptr)
  {
    cfThrowMacro(path << ": no image to write");
  }
  if (image->GetLargestPossibleRegion().GetNumberOfPixels() == 0)
  {
    cfThrowMacro(path << ": image to write is empty");
  }
  if (IsFolder(path))
  {
    cfThrowMacro(path << ": is a folder (use WriteDICOMSeries for a DICOM series)");
  }
  itk::ImageIOBase::Pointer io =
    itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::ImageIOFactory::IOFileModeEnum::WriteMode);
  if (io.IsNull())
  {
    cfThrowMacro(path << ": no image writer for this extension (e.g. .nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz)");
  }
  TemporaryOutputPath output(path);
  try
  {
    auto writer = itk::ImageFileWriter<TImage>::New();
    writer->SetInput(image);
    writer->SetFileName(output.GetPath());
    writer->SetUseCompression(compress);
    writer->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    cfThrowMacro(path << ": cannot write image (" << ShortMessage(e) << ")");
  }
  output.Commit();
}

std::string
WriteDICOMSeries(const itk::Image<short, 3> * image, const std::string & folder, const DICOMSeriesOptions & options)
{
  using ImageType = itk::Image<short, 3>;
  using SliceType = itk::Image<short, 2>;
  if (image == nullptr)
  {
    cfThrowMacro(folder << ": no image to write");
  }
  const auto region = image->GetLargestPossibleRegion();
  const auto size = region.GetSize();
  if (region.GetNumberOfPixels() == 0)
  {
    cfThrowMacro(folder << ": image to write is empty");
  }
  if (IsFolder(folder) && !fs::is_empty(folder))
  {
    cfThrowMacro(folder << ": folder exists and is not empty; a DICOM series needs a new or empty folder");
  }
  if (fs::exists(folder) && !IsFolder(folder))
  {
    cfThrowMacro(folder << ": exists and is a file; a DICOM series is written to a folder");
  }

  const std::string studyUID = options.StudyInstanceUID.empty() ? GenerateUID() : options.StudyInstanceUID;
  const std::string seriesUID = options.SeriesInstanceUID.empty() ? GenerateUID() : options.SeriesInstanceUID;
  if (seriesUID.size() > 57)
  {
    cfThrowMacro(folder << ": SeriesInstanceUID longer than 57 characters (instance UIDs append up to 7)");
  }
  // Instance and frame-of-reference UIDs derive from the series UID: given the study and series UIDs, the
  // files written are identical from run to run.
  const std::string frameUID = seriesUID + ".0";

  const auto &      direction = image->GetDirection();
  const auto &      spacing = image->GetSpacing();
  const double      normal[3] = { direction(1, 0) * direction(2, 1) - direction(2, 0) * direction(1, 1),
                                  direction(2, 0) * direction(0, 1) - direction(0, 0) * direction(2, 1),
                                  direction(0, 0) * direction(1, 1) - direction(1, 0) * direction(0, 1) };
  const std::string orientation = JoinNumbers(
    { direction(0, 0), direction(1, 0), direction(2, 0), direction(0, 1), direction(1, 1), direction(2, 1) });

  // One dictionary per slice: the GDCM IO takes position, orientation and spacing from these tags
  // (a 2D slice has no 3D origin of its own).
  std::vector<itk::MetaDataDictionary>                              dictionaries(size[2]);
  itk::ImageSeriesWriter<ImageType, SliceType>::DictionaryArrayType dictionaryPointers;
  std::vector<std::string>                                          fileNames;
  TemporaryOutputPath                                               output(folder);
  std::error_code                                                   ec;
  fs::create_directory(output.GetPath(), ec);
  if (ec)
  {
    cfThrowMacro(folder << ": cannot create folder (" << ec.message() << ")");
  }
  for (unsigned k = 0; k < size[2]; ++k)
  {
    auto & d = dictionaries[k];
    auto   index = region.GetIndex();
    index[2] += k;
    ImageType::PointType position;
    image->TransformIndexToPhysicalPoint(index, position);
    std::ostringstream instance;
    instance << std::setw(5) << std::setfill('0') << k + 1;
    itk::EncapsulateMetaData<std::string>(d, "0008|0016", "1.2.840.10008.5.1.4.1.1.2"); // CT Image Storage
    itk::EncapsulateMetaData<std::string>(d, "0008|0018", seriesUID + "." + std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(d, "0008|0060", "CT");
    itk::EncapsulateMetaData<std::string>(d, "0008|1030", options.StudyDescription);
    itk::EncapsulateMetaData<std::string>(d, "0008|103e", options.SeriesDescription);
    itk::EncapsulateMetaData<std::string>(d, "0010|0010", options.PatientName);
    itk::EncapsulateMetaData<std::string>(d, "0010|0020", options.PatientID);
    itk::EncapsulateMetaData<std::string>(d, "0020|000d", studyUID);
    itk::EncapsulateMetaData<std::string>(d, "0020|000e", seriesUID);
    itk::EncapsulateMetaData<std::string>(d, "0020|0052", frameUID);
    itk::EncapsulateMetaData<std::string>(d, "0020|0011", std::to_string(options.SeriesNumber));
    itk::EncapsulateMetaData<std::string>(d, "0020|0013", std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(d, "0020|0032", JoinNumbers({ position[0], position[1], position[2] }));
    itk::EncapsulateMetaData<std::string>(d, "0020|0037", orientation);
    itk::EncapsulateMetaData<std::string>(
      d, "0020|1041", JoinNumbers({ position[0] * normal[0] + position[1] * normal[1] + position[2] * normal[2] }));
    itk::EncapsulateMetaData<std::string>(d, "0028|0030", JoinNumbers({ spacing[1], spacing[0] })); // row\column
    itk::EncapsulateMetaData<std::string>(d, "0018|0050", JoinNumbers({ spacing[2] }));
    itk::EncapsulateMetaData<std::string>(d, "0028|0004", "MONOCHROME2");
    itk::EncapsulateMetaData<std::string>(d, "0028|1052", "0"); // rescale intercept: values are HU already
    itk::EncapsulateMetaData<std::string>(d, "0028|1053", "1");
    itk::EncapsulateMetaData<std::string>(d, "0028|1054", "HU");
    dictionaryPointers.push_back(&d);
    fileNames.push_back((fs::path(output.GetPath()) / ("IM" + instance.str() + ".dcm")).string());
  }
  try
  {
    auto io = itk::GDCMImageIO::New();
    io->KeepOriginalUIDOn(); // use the UIDs above, so that every slice belongs to the same series
    auto writer = itk::ImageSeriesWriter<ImageType, SliceType>::New();
    writer->SetInput(image);
    writer->SetImageIO(io);
    writer->SetFileNames(fileNames);
    writer->SetMetaDataDictionaryArray(&dictionaryPointers);
    writer->Update();
  }
  catch (const itk::ExceptionObject & e)
  {
    cfThrowMacro(folder << ": cannot write DICOM series (" << ShortMessage(e) << ")");
  }
  output.Commit();
  return seriesUID;
}

std::vector<std::pair<std::string, std::size_t>>
GetDICOMSeries(const std::string & folder)
{
  CheckExists(folder);
  if (!IsFolder(folder))
  {
    cfThrowMacro(folder << ": not a folder");
  }
  std::vector<std::pair<std::string, std::size_t>> result;
  for (const auto & s : ScanDICOMFolder(folder))
  {
    result.emplace_back(s.first, s.second.size());
  }
  return result;
}

#define CF_INSTANTIATE_IMAGE_IO(T)                                                                                     \
  template itk::Image<T, 3>::Pointer ReadImage<itk::Image<T, 3>>(const std::string &, const std::string &);            \
  template void                      WriteImage<itk::Image<T, 3>>(const itk::Image<T, 3> *, const std::string &, bool)

CF_INSTANTIATE_IMAGE_IO(short);
CF_INSTANTIATE_IMAGE_IO(unsigned short);
CF_INSTANTIATE_IMAGE_IO(unsigned char);
CF_INSTANTIATE_IMAGE_IO(float);
} // namespace cf
