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
} // namespace detail
} // namespace cf

#endif
