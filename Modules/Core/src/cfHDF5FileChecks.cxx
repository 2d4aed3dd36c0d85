#include "cfHDF5FileChecks.h"

#include "cfResourceLimits.h"

#include <hdf5.h>

#include <cstdint>
#include <algorithm>
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

// The header spells HDF5's types without including hdf5.h.
static_assert(std::is_same<hid_t, cf::HDF5Id>::value, "hid_t is int64_t since HDF5 1.10");
static_assert(std::is_same<herr_t, int>::value, "herr_t is int");
static_assert(std::is_same<H5E_auto2_t, int (*)(cf::HDF5Id, void *)>::value, "H5E_auto2_t");

namespace cf
{
namespace
{
using Bytes = std::vector<std::uint8_t>;

/** What is wrong, thrown inside the walk and returned by CheckHDF5File. */
struct Damage
{
  std::string What;
};

[[noreturn]] void
Fail(const std::string & what)
{
  throw Damage{ what };
}

/** HDF5's H5_checksum_lookup3 (Bob Jenkins' hashlittle, read byte by byte), which H5_checksum_metadata uses with
 * an initial value of 0 for every checksummed structure. */
std::uint32_t
Lookup3(const std::uint8_t * k, std::size_t length)
{
  const auto    rot = [](std::uint32_t x, int n) { return (x << n) ^ (x >> (32 - n)); };
  std::uint32_t v[3];
  v[0] = v[1] = v[2] = 0xdeadbeef + static_cast<std::uint32_t>(length);
  // Adds up to 12 bytes to a, b, c as three little-endian words.
  const auto add = [&v](const std::uint8_t * bytes, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
    {
      v[i / 4] += std::uint32_t{ bytes[i] } << (8 * (i % 4));
    }
  };
  while (length > 12)
  {
    add(k, 12);
    // mix(a, b, c): x -= z; x ^= rot(z, r); z += y, the roles turning a, b, c.
    static constexpr int mix[6] = { 4, 6, 8, 16, 19, 4 };
    for (int i = 0; i < 6; ++i)
    {
      std::uint32_t &x = v[i % 3], &y = v[(i + 1) % 3], &z = v[(i + 2) % 3];
      x -= z;
      x ^= rot(z, mix[i]);
      z += y;
    }
    length -= 12;
    k += 12;
  }
  if (length == 0)
  {
    return v[2];
  }
  add(k, length);
  // final(a, b, c): x ^= y; x -= rot(y, r) for (c, b), (a, c), (b, a), ...
  static constexpr int last[7] = { 14, 11, 25, 16, 4, 14, 24 };
  for (int i = 0; i < 7; ++i)
  {
    std::uint32_t &x = v[(i + 2) % 3], &y = v[(i + 1) % 3];
    x ^= y;
    x -= rot(y, last[i]);
  }
  return v[2];
}

/** Little-endian fields of one structure read from the file; reading past its end is damage. */
class Cursor
{
public:
  Cursor(const Bytes & bytes, const char * what)
    : m_Bytes(bytes)
    , m_What(what)
  {}
  std::uint64_t
  Get(std::size_t position, unsigned size) const
  {
    if (position > m_Bytes.size() || size > m_Bytes.size() - position)
    {
      Fail(std::string(m_What) + " is truncated");
    }
    std::uint64_t v = 0;
    for (unsigned i = 0; i < size; ++i)
    {
      v |= std::uint64_t{ m_Bytes[position + i] } << (8 * i);
    }
    return v;
  }

private:
  const Bytes & m_Bytes;
  const char *  m_What;
};

struct LocalHeap
{
  Bytes Data;
};

class Walker
{
public:
  explicit Walker(const std::string & fileName)
    : m_In(fileName, std::ios::binary | std::ios::ate)
  {
    if (!m_In)
    {
      Fail("cannot open");
    }
    m_FileSize = static_cast<std::uint64_t>(m_In.tellg());
    // Each structure is read once; damaged addresses that make structures overlap stop here, not after a
    // quadratic amount of reading.
    m_Budget = 4 * m_FileSize + (1u << 20);
  }

  void
  Run()
  {
    std::uint64_t super = 0;
    for (;;)
    {
      if (super + 8 > m_FileSize)
      {
        Fail("no HDF5 signature");
      }
      const Bytes sig = this->ReadAbsolute(super, 8, "the signature");
      if (std::memcmp(sig.data(), "\x89HDF\r\n\x1a\n", 8) == 0)
      {
        break;
      }
      super = super == 0 ? 512 : 2 * super;
    }
    m_Base = super;
    m_End = m_FileSize - m_Base;
    this->Claim(0, 'S');
    const Bytes head = this->ReadAbsolute(super, std::min<std::uint64_t>(m_FileSize - super, 256), "the superblock");
    Cursor      c(head, "the superblock");
    const auto  version = c.Get(8, 1);
    if (version <= 1)
    {
      this->SuperblockV0(head, static_cast<unsigned>(version));
    }
    else if (version <= 3)
    {
      this->SuperblockV2(head);
    }
    else
    {
      Fail("superblock version " + std::to_string(version) + " (0 to 3 are known)");
    }
  }

  /** `count` variable-length elements at `address` (absolute, as H5Dget_offset gives it) of `baseSize`-byte
   * values, and the global heap collections they point to, as HDF5 1.10.8 would parse them: H5HG_load trusts the
   * collection's size and objects (an object of size 0 loops forever in H5HG__cache_heap_deserialize), H5HG_read
   * trusts the element's object index (an unchecked array index) and copies the object's size into a buffer of the
   * element's declared length. Each collection is parsed once. */
  void
  VariableLengthData(std::uint64_t address, std::uint64_t count, std::uint64_t baseSize)
  {
    if (address < m_Base)
    {
      Fail("variable-length data before the superblock");
    }
    const std::uint64_t element = 4 + m_O + 4; // length, collection address, object index
    if (count > m_End / element)
    {
      Fail("more variable-length elements than the file holds");
    }
    const Bytes  raw = this->Read(address - m_Base, count * element, "variable-length data");
    const Cursor c(raw, "variable-length data");
    for (std::uint64_t i = 0; i < count; ++i)
    {
      const std::size_t   at = static_cast<std::size_t>(i * element);
      const std::uint64_t length = c.Get(at, 4);
      const std::uint64_t collection = c.Get(at + 4, m_O);
      const std::uint64_t index = c.Get(at + 4 + m_O, 4);
      if (collection == 0)
      {
        continue; // a null element: HDF5 reads no heap
      }
      const auto & objects = this->GlobalHeap(collection);
      const auto   object = objects.find(index);
      const auto   where = " of the global heap collection at address " + std::to_string(collection);
      if (index == 0 || object == objects.end())
      {
        Fail("variable-length element " + std::to_string(i) + " refers to object " + std::to_string(index) + ", not" +
             where);
      }
      if (object->second != length * baseSize)
      {
        Fail("variable-length element " + std::to_string(i) + " declares " + std::to_string(length * baseSize) +
             " bytes, object " + std::to_string(index) + where + " holds " + std::to_string(object->second));
      }
    }
  }

private:
  static constexpr unsigned MaximumDepth = 64;
  using Objects = std::map<std::uint64_t, std::uint64_t>; // a global heap collection's: index -> size

  /** The objects (index -> size) of the global heap collection at `address`, checked as H5HG__cache_heap_deserialize
   * walks it: the signature and version, a size of at least HDF5's 4096-byte minimum inside the file, and every
   * object inside the collection with a size that moves the walk forward. */
  const Objects &
  GlobalHeap(std::uint64_t address)
  {
    const auto known = m_GlobalHeaps.find(address);
    if (known != m_GlobalHeaps.end())
    {
      return known->second;
    }
    const std::string what = "the global heap collection at address " + std::to_string(address);
    const unsigned    header = 8 + m_L; // also an object's header: index, references, reserved, size
    const Bytes       head = this->Read(address, header, what);
    const Cursor      h(head, "a global heap collection");
    if (std::memcmp(head.data(), "GCOL", 4) != 0 || h.Get(4, 1) != 1)
    {
      Fail("no global heap collection at address " + std::to_string(address));
    }
    const std::uint64_t size = h.Get(8, m_L);
    if (size < 4096)
    {
      Fail(what + " declares " + std::to_string(size) + " bytes (HDF5 writes at least 4096)");
    }
    this->Claim(address, 'G');
    const Bytes   b = this->Read(address, size, what);
    const Cursor  c(b, "a global heap collection");
    Objects       objects;
    std::uint64_t p = header;
    while (p < size)
    {
      if (size - p < header)
      {
        break; // too small for an object: free space
      }
      const std::uint64_t index = c.Get(static_cast<std::size_t>(p), 2);
      const std::uint64_t bytes = c.Get(static_cast<std::size_t>(p + 8), m_L);
      // Object 0 is the free space, whose size counts its header; the others are padded to 8 bytes.
      const std::uint64_t need = index == 0 ? bytes : (bytes > size ? size : header + (bytes + 7) / 8 * 8);
      if (need < header || need > size - p)
      {
        Fail("object " + std::to_string(index) + " of " + what + " has a size of " + std::to_string(bytes) +
             " bytes (outside its collection)");
      }
      if (index != 0)
      {
        objects[index] = bytes;
      }
      p += need;
    }
    return m_GlobalHeaps.emplace(address, std::move(objects)).first->second;
  }

  // ---------------------------------------------------------------------------------------- file access
  Bytes
  ReadAbsolute(std::uint64_t address, std::uint64_t size, const char * what)
  {
    if (address > m_FileSize || size > m_FileSize - address)
    {
      Fail(std::string(what) + " lies beyond the end of the file");
    }
    if (size > m_Budget)
    {
      Fail("metadata structures overlap (more metadata read than the file holds)");
    }
    m_Budget -= size;
    Bytes bytes(static_cast<std::size_t>(size));
    m_In.seekg(static_cast<std::streamoff>(address));
    if (size > 0 && !m_In.read(reinterpret_cast<char *>(bytes.data()), static_cast<std::streamsize>(size)))
    {
      Fail(std::string("cannot read ") + what);
    }
    return bytes;
  }

  bool
  Undefined(std::uint64_t address) const
  {
    return address == (m_O == 8 ? ~std::uint64_t{ 0 } : (std::uint64_t{ 1 } << (8 * m_O)) - 1);
  }

  /** A structure of `size` bytes at a file address (relative to the superblock) must lie inside the file. */
  void
  Inside(std::uint64_t address, std::uint64_t size, const std::string & what) const
  {
    if (this->Undefined(address) || address > m_End || size > m_End - address)
    {
      Fail(what + " at address " + std::to_string(address) + " (" + std::to_string(size) +
           " bytes) lies beyond the end of the file (" + std::to_string(m_End) + " bytes)");
    }
  }

  Bytes
  Read(std::uint64_t address, std::uint64_t size, const std::string & what)
  {
    this->Inside(address, size, what);
    return this->ReadAbsolute(m_Base + address, size, what.c_str());
  }

  void
  Sizes(std::uint64_t offsets, std::uint64_t lengths)
  {
    if ((offsets != 2 && offsets != 4 && offsets != 8) || (lengths != 2 && lengths != 4 && lengths != 8))
    {
      Fail("superblock declares " + std::to_string(offsets) + "-byte addresses and " + std::to_string(lengths) +
           "-byte lengths (2, 4 or 8 are supported)");
    }
    m_O = static_cast<unsigned>(offsets);
    m_L = static_cast<unsigned>(lengths);
  }

  void
  EndOfFile(std::uint64_t eof)
  {
    if (eof > m_End)
    {
      Fail("truncated file: the superblock declares " + std::to_string(eof) + " bytes, the file has " +
           std::to_string(m_End));
    }
    m_End = eof;
  }

  // ---------------------------------------------------------------------------------------- superblocks
  void
  SuperblockV0(const Bytes & head, unsigned version)
  {
    Cursor c(head, "the superblock");
    if (c.Get(9, 1) != 0 || c.Get(10, 1) != 0 || c.Get(12, 1) != 0)
    {
      Fail("superblock v0/v1 with unknown free-space, symbol-table or shared-header version");
    }
    this->Sizes(c.Get(13, 1), c.Get(14, 1));
    m_LeafK = static_cast<unsigned>(c.Get(16, 2));
    m_NodeK = static_cast<unsigned>(c.Get(18, 2));
    if (m_LeafK == 0 || m_NodeK == 0)
    {
      Fail("superblock declares a group B-tree rank of 0");
    }
    std::size_t p = version == 1 ? 28 : 24;
    p += m_O; // base address: HDF5 uses where the signature is
    p += m_O; // free-space info (unused by HDF5 1.10)
    const auto eof = c.Get(p, m_O);
    p += m_O;
    const auto driver = c.Get(p, m_O);
    p += m_O;
    this->EndOfFile(eof);
    if (!this->Undefined(driver))
    {
      this->Claim(driver, 'I');
      const Bytes  d = this->Read(driver, 16, "driver information block");
      const Cursor dc(d, "the driver information block");
      this->Inside(driver, 16 + dc.Get(4, 4), "driver information block");
    }
    // The root group's symbol-table entry; its name offset refers to no heap.
    this->Entry(c, p, nullptr, 0);
  }

  void
  SuperblockV2(const Bytes & head)
  {
    Cursor c(head, "the superblock");
    this->Sizes(c.Get(9, 1), c.Get(10, 1));
    const std::size_t size = 12 + 4 * std::size_t{ m_O };
    const auto        stored = static_cast<std::uint32_t>(c.Get(size, 4));
    if (Lookup3(head.data(), size) != stored)
    {
      Fail("superblock checksum mismatch");
    }
    const auto extension = c.Get(12 + m_O, m_O);
    this->EndOfFile(c.Get(12 + 2 * m_O, m_O));
    const auto root = c.Get(12 + 3 * m_O, m_O);
    if (!this->Undefined(extension))
    {
      this->ObjectHeader(extension, 0);
    }
    this->ObjectHeader(root, 0);
  }

  // ---------------------------------------------------------------------------------------- object headers
  /** HDF5's metadata cache holds one structure per address: a second kind at an address fails in H5C_protect. */
  bool
  Claim(std::uint64_t address, char kind)
  {
    const auto [at, added] = m_Kinds.emplace(address, kind);
    if (!added && at->second != kind)
    {
      Fail("two different structures at address " + std::to_string(address));
    }
    return added;
  }

  /** What H5O_protect needs to load every chunk of an object header: HDF5 1.10.8 leaks the chunk's memory when it
   * fails there, so its checks are repeated (H5O__prefix_deserialize, H5O__chunk_deserialize). */
  void
  ObjectHeader(std::uint64_t address, unsigned depth)
  {
    if (depth > MaximumDepth)
    {
      Fail("groups nested more than " + std::to_string(MaximumDepth) + " deep");
    }
    if (!this->Claim(address, 'O'))
    {
      return; // a hard link to an object already checked (links may form cycles in valid files)
    }
    const std::string what = "object header";
    this->Inside(address, 16, what);
    // The longest v2 prefix: signature, version, flags, times, attribute limits, an 8-byte chunk size.
    const Bytes  prefix = this->Read(address, std::min<std::uint64_t>(34, m_End - address), what);
    const Cursor c(prefix, "an object header");
    const bool   v2 = std::memcmp(prefix.data(), "OHDR", 4) == 0;
    // Continuation blocks still to parse: address, length.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> blocks;
    std::uint64_t                                        flags = 0;
    if (v2)
    {
      flags = c.Get(5, 1);
      if (c.Get(4, 1) != 2 || (flags & ~std::uint64_t{ 0x3f }) != 0)
      {
        Fail("object header at address " + std::to_string(address) + " has an unknown version or flags");
      }
      std::size_t    p = 6 + ((flags & 0x20) ? 16 : 0) + ((flags & 0x10) ? 4 : 0);
      const unsigned sizeBytes = 1u << (flags & 3);
      const auto     chunk = c.Get(p, sizeBytes);
      p += sizeBytes;
      this->Inside(address, chunk, what);
      const Bytes h = this->Read(address, p + chunk + 4, what);
      this->Checksum(h, address, what);
      this->Messages(h, p, p + static_cast<std::size_t>(chunk), true, flags, blocks, depth);
    }
    else
    {
      if (c.Get(0, 1) != 1)
      {
        Fail("no object header at address " + std::to_string(address) + " (unknown version " +
             std::to_string(c.Get(0, 1)) + ")");
      }
      const auto messages = c.Get(2, 2), size = c.Get(8, 4);
      if ((messages > 0 && size < 8) || (messages == 0 && size > 0))
      {
        Fail("object header at address " + std::to_string(address) + " has a bad chunk size");
      }
      this->Inside(address, 16 + size, what);
      const Bytes h = this->Read(address + 16, size, what);
      this->Messages(h, 0, h.size(), false, 0, blocks, depth);
    }
    for (std::size_t i = 0; i < blocks.size(); ++i)
    {
      const auto [at, length] = blocks[i];
      const std::string block = "object header continuation block";
      if (!this->Claim(at, 'C'))
      {
        Fail(block + "s form a cycle (address " + std::to_string(at) + " reached twice)");
      }
      const Bytes b = this->Read(at, length, block);
      if (length < 8 || (v2 && std::memcmp(b.data(), "OCHK", 4) != 0))
      {
        Fail(block + " at address " + std::to_string(at) + " is too short or has no OCHK signature");
      }
      if (v2)
      {
        this->Checksum(b, at, block);
      }
      this->Messages(b, v2 ? 4 : 0, v2 ? b.size() - 4 : b.size(), v2, flags, blocks, depth);
    }
  }

  void
  Checksum(const Bytes & b, std::uint64_t address, const std::string & what) const
  {
    const Cursor c(b, what.c_str());
    const auto   stored = static_cast<std::uint32_t>(c.Get(b.size() < 4 ? b.size() : b.size() - 4, 4));
    if (Lookup3(b.data(), b.size() - 4) != stored)
    {
      Fail(what + " at address " + std::to_string(address) + ": checksum mismatch");
    }
  }

  /** The message flags H5O__chunk_deserialize refuses (read-only): shared with don't-share, "was unknown" with
   * "fail if unknown and open for write" or without "mark if unknown", shareable on a class that is not, an
   * unknown type marked "fail if unknown always"; a reference count outside a v2 header or of another version. */
  static bool
  BadMessage(std::uint64_t type, std::uint64_t flags, bool v2, const Cursor & c, std::size_t p)
  {
    const bool known = type < 0x19 && type != 0x09; // 0x09 (bogus) exists only in HDF5's debug builds
    const bool shareable = type == 0x01 || type == 0x03 || type == 0x04 || type == 0x05 || type == 0x0B || type == 0x0C;
    return ((flags & 0x02) && (flags & 0x04)) || ((flags & 0x20) && (flags & 0x08)) ||
           ((flags & 0x20) && !(flags & 0x10)) || ((flags & 0x40) && known && !shareable) ||
           (!known && (flags & 0x80)) || (type == 0x16 && (!v2 || c.Get(p, 1) != 0));
  }

  void
  Messages(const Bytes & b, std::size_t p, std::size_t end, bool v2, std::uint64_t flags,
           std::vector<std::pair<std::uint64_t, std::uint64_t>> & blocks, unsigned depth)
  {
    const Cursor      c(b, "an object header");
    const std::size_t headerSize = v2 ? ((flags & 0x04) ? 6 : 4) : 8;
    while (end - p >= headerSize) // a shorter remainder is a gap (v2)
    {
      const auto type = v2 ? c.Get(p, 1) : c.Get(p, 2);
      const auto size = v2 ? c.Get(p + 1, 2) : c.Get(p + 2, 2);
      const auto mflags = v2 ? c.Get(p + 3, 1) : c.Get(p + 4, 1);
      p += headerSize;
      if (size > end - p || (!v2 && size % 8 != 0))
      {
        Fail("object header message of " + std::to_string(size) + " bytes runs past the end of its header");
      }
      if (BadMessage(type, mflags, v2, c, p))
      {
        Fail("object header message of type " + std::to_string(type) + " with bad flags or version");
      }
      const Bytes data(b.begin() + static_cast<std::ptrdiff_t>(p), b.begin() + static_cast<std::ptrdiff_t>(p + size));
      p += static_cast<std::size_t>(size);
      if (mflags & 0x02)
      {
        continue; // a shared message: a reference, decoded by HDF5 against its own checks
      }
      this->Message(type, data, blocks, depth);
    }
    if (!v2 && p != end)
    {
      Fail("object header chunk not filled by its messages");
    }
  }

  void
  Message(std::uint64_t type, const Bytes & data, std::vector<std::pair<std::uint64_t, std::uint64_t>> & blocks,
          unsigned depth)
  {
    const Cursor c(data, "an object header message");
    switch (type)
    {
      case 0x0002: // link info: dense storage, whose structures HDF5 checksums
      {
        std::size_t p = 2 + ((c.Get(1, 1) & 1) ? 8 : 0);
        for (int i = 0; i < ((c.Get(1, 1) & 2) ? 3 : 2); ++i, p += m_O)
        {
          const auto a = c.Get(p, m_O);
          if (!this->Undefined(a))
          {
            this->Inside(a, 4, "dense link storage");
            this->Claim(a, i == 0 ? 'F' : 'B');
          }
        }
        break;
      }
      case 0x0006:
        this->Link(c, data.size(), depth);
        break;
      case 0x0008:
        this->Layout(c);
        break;
      case 0x000C:
        this->Attribute(c, data.size());
        break;
      case 0x0010: {
        const auto at = c.Get(0, m_O);
        const auto length = c.Get(m_O, m_L);
        this->Inside(at, length, "object header continuation block");
        blocks.emplace_back(at, length);
        break;
      }
      case 0x0011:
        this->OldGroup(c.Get(0, m_O), c.Get(m_O, m_O), depth);
        break;
      default:
        break;
    }
  }

  void
  Link(const Cursor & c, std::size_t size, unsigned depth)
  {
    if (c.Get(0, 1) != 1)
    {
      Fail("link message version " + std::to_string(c.Get(0, 1)));
    }
    const auto    flags = c.Get(1, 1);
    std::size_t   p = 2;
    std::uint64_t linkType = 0;
    if (flags & 0x08)
    {
      linkType = c.Get(p++, 1);
    }
    p += ((flags & 0x04) ? 8 : 0) + ((flags & 0x10) ? 1 : 0);
    const unsigned lengthBytes = 1u << (flags & 3);
    const auto     nameLength = c.Get(p, lengthBytes);
    p += lengthBytes;
    if (nameLength == 0 || nameLength > size - p)
    {
      Fail("link message with a name of " + std::to_string(nameLength) + " bytes in a message of " +
           std::to_string(size));
    }
    p += static_cast<std::size_t>(nameLength);
    if (linkType == 0)
    {
      this->ObjectHeader(c.Get(p, m_O), depth + 1);
    }
    else if (c.Get(p, 2) > size - p - 2)
    {
      Fail("link message value runs past the end of its message");
    }
  }

  void
  Layout(const Cursor & c)
  {
    if (c.Get(0, 1) != 3 && c.Get(0, 1) != 4)
    {
      return; // versions 1 and 2 (HDF5 1.4 and earlier) are decoded by HDF5 itself
    }
    if (c.Get(1, 1) == 1)
    {
      const auto at = c.Get(2, m_O);
      if (!this->Undefined(at))
      {
        this->Inside(at, c.Get(2 + m_O, m_L), "contiguous dataset storage");
      }
    }
    else if (c.Get(1, 1) == 2 && c.Get(0, 1) == 3)
    {
      const auto at = c.Get(3, m_O);
      if (!this->Undefined(at))
      {
        this->Inside(at, 8, "chunk index");
      }
    }
  }

  /** HDF5 1.10 copies an attribute's value (element size × points) from its message without comparing it with
   * the message's size. */
  void
  Attribute(const Cursor & c, std::size_t size)
  {
    const auto version = c.Get(0, 1);
    if (version < 1 || version > 3)
    {
      Fail("attribute message version " + std::to_string(version));
    }
    const auto        pad = [version](std::uint64_t n) { return version == 1 ? (n + 7) / 8 * 8 : n; };
    const auto        nameSize = c.Get(2, 2), typeSize = c.Get(4, 2), spaceSize = c.Get(6, 2);
    const std::size_t name = version == 3 ? 9 : 8;
    const std::size_t type = name + pad(nameSize), space = type + pad(typeSize), value = space + pad(spaceSize);
    if (value > size || typeSize < 8)
    {
      Fail("attribute message whose parts run past its end");
    }
    if (nameSize == 0 || c.Get(name + nameSize - 1, 1) != 0)
    {
      Fail("attribute name not NUL-terminated");
    }
    if (version >= 2 && (c.Get(1, 1) & 3) != 0)
    {
      return; // a shared datatype or dataspace: a reference HDF5 resolves itself
    }
    const std::uint64_t element = c.Get(type + 4, 4);
    // Dataspace: version, rank, flags, then (v1) 5 reserved bytes or (v2) the type, then the dimensions.
    const auto     spaceVersion = c.Get(space, 1);
    const unsigned rank = static_cast<unsigned>(c.Get(space + 1, 1));
    if (spaceSize < 4 || (spaceVersion != 1 && spaceVersion != 2) || rank > 32)
    {
      Fail("attribute dataspace damaged");
    }
    std::uint64_t     points = (spaceVersion == 2 && c.Get(space + 3, 1) == 2) ? 0 : 1;
    const std::size_t dims = space + (spaceVersion == 1 ? 8 : 4);
    for (unsigned i = 0; i < rank && points > 0; ++i)
    {
      if (dims + (i + 1) * m_L > space + spaceSize)
      {
        Fail("attribute dataspace damaged");
      }
      const auto n = c.Get(dims + i * m_L, m_L);
      points = n > (size - value) / points ? size + 1 : points * n;
    }
    if (element > 0 && points > (size - value) / element)
    {
      Fail("attribute value runs past the end of its message");
    }
  }

  // ---------------------------------------------------------------------------------------- old-style groups
  /** A symbol-table entry at `p`; names are checked against the group's local heap (none for the root's). */
  void
  Entry(const Cursor & c, std::size_t p, const LocalHeap * heap, unsigned depth)
  {
    if (heap)
    {
      this->Name(*heap, c.Get(p, m_L), "link name");
    }
    const auto header = c.Get(p + m_O, m_O);
    const auto cache = c.Get(p + 2 * m_O, 4);
    const auto scratch = p + 2 * m_O + 8;
    if (cache == 1)
    {
      this->Inside(c.Get(scratch, m_O), 8, "cached group B-tree");
      this->Inside(c.Get(scratch + m_O, m_O), 8, "cached local heap");
    }
    else if (cache == 2)
    {
      if (heap)
      {
        this->Name(*heap, c.Get(scratch, 4), "soft link value");
      }
      return; // a soft link has no object header
    }
    else if (cache != 0)
    {
      Fail("symbol table entry with cache type " + std::to_string(cache));
    }
    this->ObjectHeader(header, depth + 1);
  }

  void
  Name(const LocalHeap & heap, std::uint64_t offset, const char * what) const
  {
    if (offset >= heap.Data.size())
    {
      Fail(std::string(what) + " at offset " + std::to_string(offset) + " lies outside its local heap (" +
           std::to_string(heap.Data.size()) + " bytes)");
    }
    if (std::memchr(heap.Data.data() + offset, 0, heap.Data.size() - static_cast<std::size_t>(offset)) == nullptr)
    {
      Fail(std::string(what) + " at local heap offset " + std::to_string(offset) +
           " is not NUL-terminated inside its heap");
    }
  }

  const LocalHeap &
  Heap(std::uint64_t address)
  {
    const auto found = m_Heaps.find(address);
    if (found != m_Heaps.end())
    {
      return found->second;
    }
    const std::string what = "local heap";
    const Bytes       h = this->Read(address, 8 + 2 * m_L + m_O, what);
    const Cursor      c(h, "a local heap");
    if (std::memcmp(h.data(), "HEAP", 4) != 0 || c.Get(4, 1) != 0)
    {
      Fail("no local heap at address " + std::to_string(address));
    }
    const auto size = c.Get(8, m_L);
    auto       freeBlock = c.Get(8 + m_L, m_L);
    const auto data = c.Get(8 + 2 * m_L, m_O);
    if (this->Undefined(data) || data > m_End || size > m_End - data)
    {
      Fail("local heap at address " + std::to_string(address) + " declares a data segment of " + std::to_string(size) +
           " bytes beyond the end of the file");
    }
    this->Claim(address, 'H');
    this->Claim(data, 'D');
    LocalHeap & heap = m_Heaps[address];
    heap.Data = this->Read(data, size, what);
    // The free list, which HDF5 follows without a bound: each block inside the segment, no cycle.
    const Cursor  d(heap.Data, "a local heap's free list");
    std::uint64_t blocks = 0;
    while (freeBlock != 1) // H5HL_FREE_NULL
    {
      if (freeBlock >= size || 2 * m_L > size - freeBlock || ++blocks > size / (2 * m_L))
      {
        Fail("local heap at address " + std::to_string(address) + " has a damaged free list");
      }
      const auto next = d.Get(static_cast<std::size_t>(freeBlock), m_L);
      const auto length = d.Get(static_cast<std::size_t>(freeBlock) + m_L, m_L);
      if (length > size - freeBlock)
      {
        Fail("local heap at address " + std::to_string(address) + " has a damaged free list");
      }
      freeBlock = next;
    }
    return heap;
  }

  void
  OldGroup(std::uint64_t tree, std::uint64_t heapAddress, unsigned depth)
  {
    const LocalHeap & heap = this->Heap(heapAddress);
    this->GroupNode(tree, -1, heap, depth);
  }

  void
  GroupNode(std::uint64_t address, int level, const LocalHeap & heap, unsigned depth)
  {
    if (!this->Claim(address, 'T'))
    {
      Fail("group B-tree nodes form a cycle (node at address " + std::to_string(address) + " reached twice)");
    }
    // HDF5 reads the node's full allocated size: 2K children and 2K+1 keys.
    const std::uint64_t size = 8 + 2 * m_O + 2 * std::uint64_t{ m_NodeK } * (m_O + m_L) + m_L;
    const Bytes         b = this->Read(address, size, "group B-tree node");
    const Cursor        c(b, "a group B-tree node");
    if (std::memcmp(b.data(), "TREE", 4) != 0 || c.Get(4, 1) != 0)
    {
      Fail("no group B-tree node at address " + std::to_string(address));
    }
    const auto nodeLevel = static_cast<int>(c.Get(5, 1));
    const auto entries = c.Get(6, 2);
    if ((level >= 0 && nodeLevel != level) || nodeLevel > static_cast<int>(MaximumDepth))
    {
      Fail("group B-tree node at address " + std::to_string(address) + " has level " + std::to_string(nodeLevel));
    }
    if (entries > 2 * std::uint64_t{ m_NodeK })
    {
      Fail("group B-tree node at address " + std::to_string(address) + " uses " + std::to_string(entries) +
           " entries (at most " + std::to_string(2 * m_NodeK) + ")");
    }
    for (int i = 0; i < 2; ++i)
    {
      const auto sibling = c.Get(8 + i * m_O, m_O);
      if (!this->Undefined(sibling))
      {
        this->Inside(sibling, size, "group B-tree sibling");
      }
    }
    std::size_t p = 8 + 2 * m_O;
    for (std::uint64_t i = 0; i <= entries; ++i)
    {
      this->Name(heap, c.Get(p, m_L), "group B-tree key");
      p += m_L;
      if (i == entries)
      {
        break;
      }
      const auto child = c.Get(p, m_O);
      p += m_O;
      if (nodeLevel > 0)
      {
        this->GroupNode(child, nodeLevel - 1, heap, depth);
      }
      else
      {
        this->SymbolNode(child, heap, depth);
      }
    }
  }

  void
  SymbolNode(std::uint64_t address, const LocalHeap & heap, unsigned depth)
  {
    if (!this->Claim(address, 'N'))
    {
      Fail("symbol table nodes form a cycle (node at address " + std::to_string(address) + " reached twice)");
    }
    const std::uint64_t entry = 2 * m_O + 24;
    const Bytes         b = this->Read(address, 8 + 2 * std::uint64_t{ m_LeafK } * entry, "symbol table node");
    const Cursor        c(b, "a symbol table node");
    if (std::memcmp(b.data(), "SNOD", 4) != 0 || c.Get(4, 1) != 1)
    {
      Fail("no symbol table node at address " + std::to_string(address));
    }
    const auto symbols = c.Get(6, 2);
    if (symbols > 2 * std::uint64_t{ m_LeafK })
    {
      Fail("symbol table node at address " + std::to_string(address) + " holds " + std::to_string(symbols) +
           " symbols (at most " + std::to_string(2 * m_LeafK) + ")");
    }
    for (std::uint64_t i = 0; i < symbols; ++i)
    {
      this->Entry(c, static_cast<std::size_t>(8 + i * entry), &heap, depth);
    }
  }

  std::ifstream                      m_In;
  std::uint64_t                      m_FileSize{ 0 };
  std::uint64_t                      m_Budget{ 0 };
  std::uint64_t                      m_Base{ 0 };
  std::uint64_t                      m_End{ 0 };
  unsigned                           m_O{ 8 };
  unsigned                           m_L{ 8 };
  unsigned                           m_LeafK{ 4 };
  unsigned                           m_NodeK{ 16 };
  std::map<std::uint64_t, char>      m_Kinds;
  std::map<std::uint64_t, LocalHeap> m_Heaps;
  std::map<std::uint64_t, Objects>   m_GlobalHeaps;
};
} // namespace

std::string
CheckHDF5File(const std::string & fileName)
{
  try
  {
    Walker w(fileName);
    w.Run();
    return "";
  }
  catch (const Damage & d)
  {
    return d.What;
  }
}

std::string
CheckHDF5VariableLengthData(const std::string & fileName, std::uint64_t address, std::uint64_t count,
                            std::uint64_t baseSize)
{
  try
  {
    Walker w(fileName);
    w.Run();
    w.VariableLengthData(address, count, baseSize);
    return "";
  }
  catch (const Damage & d)
  {
    return d.What;
  }
}

HDF5ErrorSilencer::HDF5ErrorSilencer()
  : m_Exceptions(std::uncaught_exceptions())
{
  H5Eget_auto2(H5E_DEFAULT, &m_Function, &m_Data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

HDF5ErrorSilencer::~HDF5ErrorSilencer()
{
  if (std::uncaught_exceptions() == m_Exceptions)
  {
    H5Eset_auto2(H5E_DEFAULT, m_Function, m_Data);
  }
}

HDF5String
ReadHDF5String(HDF5Id fileType, std::uint64_t fileSize, const std::function<int(HDF5Id, void *)> & read)
{
  if (H5Tget_class(fileType) != H5T_STRING)
  {
    throw std::runtime_error("not a string");
  }
  HDF5String out;
  if (H5Tis_variable_str(fileType) > 0)
  {
    HDF5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    char * s = nullptr;
    if (read(mem.get(), &s) < 0)
    {
      throw std::runtime_error("cannot be read");
    }
    out.Null = s == nullptr;
    out.Value = s ? s : "";
    H5free_memory(s);
    return out;
  }
  const size_t size = H5Tget_size(fileType);
  // A damaged datatype may declare any length; the file holds the string's bytes (never compressed).
  if (size > fileSize)
  {
    throw std::runtime_error("a string of " + ResourceLimits::FormatBytes(size) + " in a file of " +
                             ResourceLimits::FormatBytes(fileSize) + " (damaged datatype)");
  }
  std::vector<char> buffer(size + 1, '\0');
  HDF5Handle        mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), size);
  // NULLPAD keeps every byte; the buffer's extra zero terminates the string.
  H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);
  if (read(mem.get(), buffer.data()) < 0)
  {
    throw std::runtime_error("cannot be read");
  }
  out.Value = buffer.data();
  return out;
}

std::uint64_t
CheckedHDF5ValueCount(HDF5Id dataset, std::uint64_t fileSize)
{
  HDF5Handle space(H5Dget_space(dataset), H5Sclose);
  HDF5Handle type(H5Dget_type(dataset), H5Tclose);
  const int  rank = space.ok() ? H5Sget_simple_extent_ndims(space.get()) : -1;
  if (rank < 0 || !type.ok())
  {
    throw std::runtime_error("unreadable dataspace or datatype");
  }
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  std::uint64_t count = 1;
  for (const hsize_t n : dims)
  {
    count = ResourceLimits::SaturatingBytes({ count, static_cast<std::uint64_t>(n) }, 1);
  }
  if (count == 0)
  {
    return 0;
  }
  const std::uint64_t declared = ResourceLimits::SaturatingBytes({ count }, H5Tget_size(type.get()));
  const std::uint64_t stored = H5Dget_storage_size(dataset);
  HDF5Handle          plist(H5Dget_create_plist(dataset), H5Pclose);
  const bool          chunked = plist.ok() && H5Pget_layout(plist.get()) == H5D_CHUNKED;
  const std::uint64_t bound = chunked ? ResourceLimits::SaturatingBytes({ stored }, 1100) + 4096 : stored;
  if (declared > bound || declared > ResourceLimits::SaturatingBytes({ fileSize }, chunked ? 1100 : 1) + 4096)
  {
    std::ostringstream dimensions;
    for (size_t i = 0; i < dims.size(); ++i)
    {
      dimensions << (i ? " x " : "") << dims[i];
    }
    throw std::runtime_error("dimensions " + dimensions.str() + " declare " + ResourceLimits::FormatBytes(declared) +
                             " but the file stores " + ResourceLimits::FormatBytes(stored) +
                             " for it (damaged dimensions or truncated file)");
  }
  return count;
}
} // namespace cf
