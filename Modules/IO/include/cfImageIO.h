#ifndef cfImageIO_h
#define cfImageIO_h

#include "itkImage.h"

#include <string>
#include <vector>

namespace cf
{
/** What an image file or DICOM series holds, read from its header(s) only. \ingroup CranioFaceIO */
struct ImageInformation
{
  unsigned int                     Dimension{ 0 };
  std::string                      ComponentType; ///< ITK's name: "short", "unsigned_short", "float", ...
  std::string                      PixelType;     ///< ITK's name: "scalar", "rgb", "vector", ...
  unsigned int                     NumberOfComponents{ 0 };
  std::vector<std::size_t>         Size;      ///< voxels per axis
  std::vector<double>              Spacing;   ///< mm
  std::vector<double>              Origin;    ///< LPS mm, centre of the first voxel
  std::vector<std::vector<double>> Direction; ///< Direction[r][c]: column c is the direction of axis c
  bool                             IsDICOMSeries{ false };
  std::string                      SeriesUID; ///< GDCM's series identifier (DICOM folders)
  std::vector<std::string>         FileNames; ///< the files read, in slice order (DICOM folders)
};

/** A DICOM folder holding several series, read without a series UID: the series with the most files is taken
 * only when it has at least this many times the files of the next (a head CT beside a localizer or a dose
 * report); otherwise the read fails with one line listing the series (UID, files, description), as a folder with
 * two reconstructions of the same scan is ambiguous. \ingroup CranioFaceIO */
constexpr double DICOMLargestSeriesFactor = 2.0;

/** Reads the header of an image file (any format ITK's ImageIOFactory reads: NRRD, MetaImage, NIfTI, ...)
 * or of a DICOM series in a folder (`seriesUID` chooses the series; by default the largest, under the rule of
 * DICOMLargestSeriesFactor). Throws itk::ExceptionObject with a one-line message naming the path when the path is
 * missing, is not an image, or its header cannot be read. \ingroup CranioFaceIO */
ImageInformation
ReadImageInformation(const std::string & path, const std::string & seriesUID = "");

/** The pixel type a CT is read in at the least memory that keeps its values: unsigned short for unsigned 16-bit data,
 * short for signed 16-bit and 8-bit data (half the memory of float), float for anything else. \ingroup CranioFaceIO */
enum class CTPixelType
{
  UnsignedShort,
  Short,
  Float
};
CTPixelType
CTPixelTypeOf(const ImageInformation & info);

/** Reads the header of the CT at `path` and calls `read(static_cast<TImage *>(nullptr))` with TImage the
 * itk::Image<·, 3> of its CTPixelTypeOf; returns what `read` returns. \ingroup CranioFaceIO */
template <typename TFunction>
auto
VisitCTImageType(const std::string & path, const std::string & seriesUID, TFunction && read)
{
  switch (CTPixelTypeOf(ReadImageInformation(path, seriesUID)))
  {
    case CTPixelType::UnsignedShort:
      return read(static_cast<itk::Image<unsigned short, 3> *>(nullptr));
    case CTPixelType::Short:
      return read(static_cast<itk::Image<short, 3> *>(nullptr));
    default:
      return read(static_cast<itk::Image<float, 3> *>(nullptr));
  }
}

/** Reads a 3D scalar image from a file or a DICOM series folder (GDCM; slices sorted by position along the
 * slice normal; the series `seriesUID` — a SeriesInstanceUID — or, by default, the largest series under the
 * rule of DICOMLargestSeriesFactor). Voxel values are converted to TImage's pixel type. Rejects, with a one-line
 * message naming the path: a missing path, a file that is not an image, truncated or corrupt data, images that are not
 * 3D (2D, or 4D with more than one volume) and multi-component (RGB, vector) images. Instantiated for itk::Image<T, 3>
 * with T = short, unsigned short, unsigned char, float. \ingroup CranioFaceIO */
template <typename TImage>
typename TImage::Pointer
ReadImage(const std::string & path, const std::string & seriesUID = "");

/** Writes an image in the format of the extension (.nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz, ...), through a
 * temporary name renamed on success. Same instantiations as ReadImage. \ingroup CranioFaceIO */
template <typename TImage>
void
WriteImage(const TImage * image, const std::string & path, bool compress = true);

/** DICOM attributes of a written series; UIDs left empty are generated. \ingroup CranioFaceIO */
struct DICOMSeriesOptions
{
  std::string PatientName{ "CranioFace^Phantom" };
  std::string PatientID{ "CRANIOFACE" };
  std::string StudyDescription{ "CranioFace" };
  std::string SeriesDescription{ "CranioFace CT" };
  std::string StudyInstanceUID;
  std::string SeriesInstanceUID;
  int         SeriesNumber{ 1 };
};

/** Writes a 3D CT volume (Hounsfield units) as a DICOM CT series, one file per slice (`IM00001.dcm`, ...) in
 * `folder`, which must not exist or be empty. Every slice carries Image Position (Patient) of its first
 * voxel, the volume's Image Orientation (Patient), pixel spacing, slice thickness, and the same
 * Study/Series/Frame of Reference UIDs. Returns the SeriesInstanceUID. The folder is written under a
 * temporary name and renamed when complete.
 *
 * A left-handed direction matrix (third axis opposite to row × column) is written as is; DICOM readers sort
 * slices along row × column, so such a volume reads back with its slice order and third axis reversed: the
 * same voxels at the same physical positions. \ingroup CranioFaceIO */
std::string
WriteDICOMSeries(const itk::Image<short, 3> * image, const std::string & folder,
                 const DICOMSeriesOptions & options = DICOMSeriesOptions());

/** The series identifiers GDCM finds in a folder (SeriesInstanceUID, followed by more attributes when one
 * series UID holds several differently-shaped stacks), each with its number of files. \ingroup CranioFaceIO */
std::vector<std::pair<std::string, std::size_t>>
GetDICOMSeries(const std::string & folder);
} // namespace cf

#endif
