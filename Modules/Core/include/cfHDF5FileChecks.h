#ifndef cfHDF5FileChecks_h
#define cfHDF5FileChecks_h

#include <cstdint>
#include <functional>
#include <string>

namespace cf
{
/** \file
 * What every reader of an HDF5 file (the statismo model, ITK's transform files) does before and while it hands
 * the file to HDF5 1.10 (Debian 12): walk the structures HDF5 trusts blindly, switch HDF5's error printing off,
 * close every identifier on every path, and read strings and dataset sizes without trusting the file. The
 * header needs no HDF5 include; a module that calls HDF5 itself links HDF5 (PRIVATE) and includes <hdf5.h>.
 * \ingroup CranioFaceCore */

/** Walks the metadata of an HDF5 file the way HDF5 1.10 would reach it from the superblock, without the HDF5
 * library, and returns "" when nothing it would trust blindly is damaged, else what is wrong (one line, no raw
 * bytes). Run it before H5Fopen (or anything that opens the file through HDF5).
 *
 * Why: HDF5 1.10.8 (Debian 12) trusts the old-format structures that carry no checksum: a damaged local heap size
 * becomes a malloc of exabytes in H5HL_protect, a link name without its NUL terminator is read past its buffer by
 * H5MM_strdup. Checked: the superblock (versions 0-3 at 0, 512, 1024, ...; end-of-file address within the file;
 * the v2/v3 checksum), object headers v1 (message sizes, continuation blocks) and v2 (the lookup3 checksum of
 * every chunk), and old-style groups (symbol-table message): every v1 B-tree node, symbol-table node and local
 * heap, every link name inside its heap and NUL-terminated, keys, siblings and children inside the file, no cycle,
 * bounded depth. Each structure is read once, so the walk is linear in the file. Not walked (HDF5 verifies their
 * checksums): new-style dense groups (fractal heap, v2 B-trees) and what lies beneath them, chunked datasets'
 * index, shared-message tables, and the global heap that holds variable-length data (which a reader checks with
 * CheckHDF5VariableLengthData before it reads such data). */
std::string
CheckHDF5File(const std::string & fileName);

/** CheckHDF5File, then the `count` variable-length elements of `baseSize`-byte values (1 for strings) stored at
 * `address` (a contiguous dataset's H5Dget_offset) and the global heap collections they point to, as HDF5 1.10.8
 * parses them when it reads the data: "" when reading them through HDF5 is safe, else what is wrong. Why: HDF5 1.10.8
 * trusts the collections (no checksum): a damaged object size loops forever in H5HG__cache_heap_deserialize, a
 * damaged object index is an unchecked array index in H5HG_read, and an object larger than the element's declared
 * length overflows the buffer it is copied into. */
std::string
CheckHDF5VariableLengthData(const std::string & fileName, std::uint64_t address, std::uint64_t count,
                            std::uint64_t baseSize = 1);

/** An HDF5 identifier: hid_t (int64_t since HDF5 1.10). */
using HDF5Id = std::int64_t;

/** Closes an HDF5 identifier on scope exit (H5Fclose, H5Dclose, ...: HDF5's close functions have this type). An
 * identifier that failed to open (negative) is not closed. */
class HDF5Handle
{
public:
  HDF5Handle(HDF5Id id, int (*close)(HDF5Id))
    : m_Id(id)
    , m_Close(close)
  {}
  ~HDF5Handle()
  {
    if (m_Id >= 0)
    {
      m_Close(m_Id);
    }
  }
  HDF5Handle(const HDF5Handle &) = delete;
  HDF5Handle &
  operator=(const HDF5Handle &) = delete;
  HDF5Id
  get() const
  {
    return m_Id;
  }
  bool
  ok() const
  {
    return m_Id >= 0;
  }

private:
  HDF5Id m_Id;
  int (*m_Close)(HDF5Id);
};

/** HDF5's automatic error printing is switched off while a reader works: it reports its own one-line errors.
 *
 * It stays off after a failed read (the scope left by an exception): HDF5 1.10's H5Dopen2 on a damaged object
 * header keeps an internal reference to the file although every identifier was closed, so the library cannot shut
 * down at exit and, with printing on, writes "infinite loop closing library" and a list of its interfaces to
 * stderr after the reader's one-line error. */
class HDF5ErrorSilencer
{
public:
  HDF5ErrorSilencer();
  ~HDF5ErrorSilencer();
  HDF5ErrorSilencer(const HDF5ErrorSilencer &) = delete;
  HDF5ErrorSilencer &
  operator=(const HDF5ErrorSilencer &) = delete;

private:
  int m_Exceptions;
  int (*m_Function)(HDF5Id, void *){ nullptr }; // H5E_auto2_t
  void * m_Data{ nullptr };
};

/** A string dataset's or attribute's value, and whether it was a variable-length string stored as NULL. */
struct HDF5String
{
  std::string Value;
  bool        Null{ false };
};

/** Reads the string of type `fileType` (a dataset's or an attribute's: H5Dget_type, H5Aget_type) through `read`,
 * which calls H5Dread or H5Aread with the memory type and buffer it is given, fixed-length or variable-length.
 * Throws std::runtime_error saying what is wrong (no file name, no raw bytes) when the type is not a string, a
 * fixed length exceeds `fileSize` (a damaged datatype), or the read fails. A variable-length string stored as NULL
 * comes back empty with Null set. Check variable-length data with CheckHDF5VariableLengthData first. */
HDF5String
ReadHDF5String(HDF5Id fileType, std::uint64_t fileSize, const std::function<int(HDF5Id, void *)> & read);

/** The number of values of `dataset` (the product of its dimensions), once the bytes they declare (times the
 * file type's size) are known to fit in what the file stores for the dataset: all of them when contiguous or
 * compact, at most zlib's ~1100:1 when chunked (compressed), and never more than ~1100 times `fileSize`. Throws
 * std::runtime_error "dimensions A x B declare N bytes but the file stores M for it (...)" otherwise, or when
 * the dataspace cannot be read: a damaged dimension must not make a reader allocate terabytes. */
std::uint64_t
CheckedHDF5ValueCount(HDF5Id dataset, std::uint64_t fileSize);
} // namespace cf

#endif
