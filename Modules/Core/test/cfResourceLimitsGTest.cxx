#include "cfResourceLimits.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace
{
/** Sets CRANIOFACE_MEMORY_LIMIT for one test and restores the previous value. */
class ScopedMemoryLimit
{
public:
  explicit ScopedMemoryLimit(const char * value)
  {
    if (const char * old = std::getenv(cf::ResourceLimits::MemoryLimitVariable))
    {
      m_Old = old;
      m_HadOld = true;
    }
    setenv(cf::ResourceLimits::MemoryLimitVariable, value, 1);
  }
  ~ScopedMemoryLimit()
  {
    if (m_HadOld)
    {
      setenv(cf::ResourceLimits::MemoryLimitVariable, m_Old.c_str(), 1);
    }
    else
    {
      unsetenv(cf::ResourceLimits::MemoryLimitVariable);
    }
  }

private:
  std::string m_Old;
  bool        m_HadOld{ false };
};
} // namespace

TEST(ResourceLimits, SizesParseInPowersOf1024AndNonsenseIsRefused)
{
  EXPECT_EQ(cf::ResourceLimits::ParseSize("123"), 123u);
  EXPECT_EQ(cf::ResourceLimits::ParseSize("48G"), 48ull << 30);
  EXPECT_EQ(cf::ResourceLimits::ParseSize("512m"), 512ull << 20);
  EXPECT_EQ(cf::ResourceLimits::ParseSize("1.5T"), 3ull << 39);
  EXPECT_EQ(cf::ResourceLimits::ParseSize("2GB"), 2ull << 30);
  for (const char * bad : { "", "G", "-1G", "0", "12Q", "nan", "1e400", "4 G" })
  {
    EXPECT_THROW(cf::ResourceLimits::ParseSize(bad), std::invalid_argument) << bad;
  }
}

TEST(ResourceLimits, AbsurdCountsSaturateInsteadOfWrapping)
{
  EXPECT_EQ(cf::ResourceLimits::SaturatingBytes({ 512, 512, 300 }, 2), 512ull * 512 * 300 * 2);
  EXPECT_EQ(cf::ResourceLimits::SaturatingBytes({ 1ull << 40, 1ull << 40 }, 2),
            std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(cf::ResourceLimits::SaturatingBytes({ 0, 1ull << 63 }, 8), 0u);
}

TEST(ResourceLimits, AnAllocationOverTheLimitIsRefusedSayingHowToRaiseIt)
{
  {
    const ScopedMemoryLimit limit("1G");
    EXPECT_EQ(cf::ResourceLimits::MemoryLimit(), 1ull << 30);
    EXPECT_NO_THROW(cf::ResourceLimits::CheckAllocation(1ull << 29, "'a.nrrd': a volume"));
    try
    {
      cf::ResourceLimits::CheckAllocation(17'179'869'184ull, "'a.nrrd': a volume of 2048 x 2048 x 2048 voxels");
      FAIL() << "no error";
    }
    catch (const std::length_error & e)
    {
      EXPECT_STREQ(e.what(),
                   "'a.nrrd': a volume of 2048 x 2048 x 2048 voxels needs 17.2 GB, more than the 1.07 GB "
                   "memory limit; set CRANIOFACE_MEMORY_LIMIT (e.g. =64G) to raise it");
    }
  }
  {
    const ScopedMemoryLimit limit("lots");
    EXPECT_THROW(cf::ResourceLimits::MemoryLimit(), std::invalid_argument);
  }
  // Without the variable: three quarters of the machine (or of the address-space limit), never zero.
  const ScopedMemoryLimit restore("1");
  unsetenv(cf::ResourceLimits::MemoryLimitVariable);
  EXPECT_GT(cf::ResourceLimits::MemoryLimit(), 100ull << 20);
}
