#ifndef cfIOTestFolder_h
#define cfIOTestFolder_h

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace cf
{
namespace iotest
{
/** A folder of its own for each test (CRANIOFACE_TEST_OUTPUT_DIR/IO/<area>/<Suite.Test>), so that tests running
 * in parallel (ctest -j) never see each other's temporary outputs. */
inline std::filesystem::path
TestFolder(const char * area)
{
  const auto * info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string  name = std::string(info->test_suite_name()) + "." + info->name();
  for (auto & c : name)
  {
    c = (c == '/' ? '_' : c);
  }
  const auto dir = std::filesystem::path(CRANIOFACE_TEST_OUTPUT_DIR) / "IO" / area / name;
  std::filesystem::create_directories(dir);
  return dir;
}
} // namespace iotest
} // namespace cf

#endif
