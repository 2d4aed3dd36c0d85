#ifndef cfResourceLimits_h
#define cfResourceLimits_h

#include <cstdint>
#include <initializer_list>
#include <string>

namespace cf
{
/** \brief How much memory one input may make the project allocate, checked before the allocation.
 *
 * Readers and filters compare what a file or a request needs (a volume's voxels, a mesh's points and cells)
 * with this budget and refuse with one line that says the need, the limit and how to raise it, instead of
 * letting a header that claims 10^12 voxels end in an out-of-memory kill or a bare std::bad_alloc.
 *
 * The budget is, in this order: the environment variable CRANIOFACE_MEMORY_LIMIT (bytes, or a number with
 * a K, M, G or T suffix, powers of 1024: "48G"); else three quarters of the smaller of the physical memory
 * and the process's address-space limit (RLIMIT_AS). A value of CRANIOFACE_MEMORY_LIMIT that is not a size
 * is itself an error (it is a user's setting, not input data). \ingroup CranioFaceCore */
struct ResourceLimits
{
  /** The environment variable that sets the budget. */
  static constexpr const char * MemoryLimitVariable = "CRANIOFACE_MEMORY_LIMIT";

  /** The budget in bytes (see the class comment). Throws std::invalid_argument when the variable is set
   * but is not a size. */
  static std::uint64_t
  MemoryLimit();

  /** Throws std::length_error "<what> needs <size>, more than the <size> memory limit; set
   * CRANIOFACE_MEMORY_LIMIT (e.g. =64G) to raise it" when `bytes` exceeds MemoryLimit(). `what` names the
   * input ("'head.nrrd': a volume of 2048 x 2048 x 2048 voxels of 2 bytes"). */
  static void
  CheckAllocation(std::uint64_t bytes, const std::string & what);

  /** The product of counts times an element size, saturating at UINT64_MAX instead of wrapping, so that a
   * header's absurd counts compare as absurd. */
  static std::uint64_t
  SaturatingBytes(std::initializer_list<std::uint64_t> counts, std::uint64_t elementSize);

  /** "17.2 GB", "512 MB", "3 KB" (powers of 1000, three significant digits). */
  static std::string
  FormatBytes(std::uint64_t bytes);

  /** Parses "123", "48G", "1.5T", "512M" (powers of 1024); throws std::invalid_argument otherwise. */
  static std::uint64_t
  ParseSize(const std::string & text);
};
} // namespace cf

#endif
