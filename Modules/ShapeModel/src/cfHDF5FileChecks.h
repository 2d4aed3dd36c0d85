#ifndef cfHDF5FileChecks_h
#define cfHDF5FileChecks_h

// Private to CranioFaceShapeModel.

#include <string>

namespace cf
{
namespace detail
{
/** Walks the metadata of an HDF5 file the way HDF5 1.10 would reach it from the superblock, without the HDF5
 * library, and returns "" when nothing it would trust blindly is damaged, else what is wrong (one line, no raw
 * bytes).
 *
 * Why: HDF5 1.10.8 (Debian 12) trusts the old-format structures that carry no checksum: a damaged local heap size
 * becomes a malloc of exabytes in H5HL_protect, a link name without its NUL terminator is read past its buffer by
 * H5MM_strdup. Checked: the superblock (versions 0-3 at 0, 512, 1024, ...; end-of-file address within the file;
 * the v2/v3 checksum), object headers v1 (message sizes, continuation blocks) and v2 (the lookup3 checksum of
 * every chunk), and old-style groups (symbol-table message): every v1 B-tree node, symbol-table node and local
 * heap, every link name inside its heap and NUL-terminated, keys, siblings and children inside the file, no cycle,
 * bounded depth. Each structure is read once, so the walk is linear in the file. Not walked (HDF5 verifies their
 * checksums): new-style dense groups (fractal heap, v2 B-trees) and what lies beneath them, chunked datasets'
 * index, shared-message tables. */
std::string
CheckHDF5File(const std::string & fileName);
} // namespace detail
} // namespace cf

#endif
