#ifndef cfImageFileChecks_h
#define cfImageFileChecks_h

// Private to CranioFaceIO: structural checks of image file headers before ITK's readers see them.

#include <cstdint>
#include <string>

namespace cf
{
namespace detail
{
/** What a checked header declares. */
struct DeclaredImageData
{
  std::uint64_t Voxels{ 0 };        ///< product of the sizes, saturating
  std::uint64_t BytesPerVoxel{ 0 }; ///< component size × components
};

/** Parses the header of a NRRD (.nrrd/.nhdr), MetaImage (.mha/.mhd) or NIfTI (.nii, .nii.gz, .hdr) file the
 * way ITK's readers would, and throws one line naming `path` for what those readers mishandle: malformed or
 * overlong header lines (NrrdIO formats its errors into fixed buffers), unknown types or encodings, counts out
 * of range, non-finite geometry, a missing detached data file, and data smaller than the sizes declare (raw
 * data exactly; compressed data at most zlib's ~1100:1 ratio), so that ITK never allocates what the file cannot
 * hold. `ioClass` is the name of the ImageIO ITK chose ("NrrdImageIO", "MetaImageIO", "NiftiImageIO"); other
 * formats are not checked and return a zero declaration. */
DeclaredImageData
CheckImageFileHeader(const std::string & path, const std::string & ioClass);

/** What in the DICOM file meta information (group 0002) of `path` would make GDCM 3.0's reader assert (abort the
 * program) or read past the end of the file, as one line without `path`; empty when there is nothing of the kind,
 * which includes files that are not DICOM at all (GDCM refuses those cleanly). Walks the group as GDCM does:
 * after the preamble ("DICM" at 128) or from the start of a file without one, explicit VR little endian (implicit
 * when the first element has no VR, as GDCM guesses), and refuses an element whose tag, VR, length or value runs
 * past the end of the file or its group length (0002,0000), an unknown VR code, a sequence (SQ) or undefined
 * length, a group that ends the file (GDCM reads the next tag without checking), and a missing or unreadable
 * transfer syntax UID (0002,0010). */
std::string
DICOMFileMetaProblem(const std::string & path);
} // namespace detail
} // namespace cf

#endif
