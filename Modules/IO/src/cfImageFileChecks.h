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

/** What in DICOM file `path` would make GDCM 3.0's reader assert (abort the program), allocate more than the file
 * holds or read past its end, as one line without `path`; empty when there is nothing of the kind, which includes
 * files that are not DICOM at all (GDCM refuses those cleanly). Walks the file as GDCM does. The file meta
 * information (group 0002), after the preamble ("DICM" at 128) or from the start of a file without one: explicit
 * VR little endian (implicit when the first element has no VR, as GDCM guesses); refused are an element whose tag,
 * VR, length or value runs past the end of the file or its group length (0002,0000), an unknown VR code, a
 * sequence (SQ) or undefined length, a group that ends the file (GDCM reads the next tag unchecked), and a missing
 * or unreadable transfer syntax UID (0002,0010). The data set (little-endian syntaxes; big endian and deflate are
 * not walked): a defined length longer than the rest of the file, an undefined length on an explicit VR that
 * cannot have one, sequences nested deeper than 32; a structure the walk does not follow (GDCM's recoveries for
 * non-conforming writers) ends the walk without a refusal. */
std::string
DICOMFileProblem(const std::string & path);
} // namespace detail
} // namespace cf

#endif
