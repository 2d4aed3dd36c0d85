// The harness without libFuzzer (any compiler): runs each file given, and each file in each folder given (sorted),
// once, as libFuzzer would. A finding aborts, like under libFuzzer. ctest runs it over the regressions and seeds.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int
LLVMFuzzerInitialize(int * argc, char *** argv);
extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size);

int
main(int argc, char * argv[])
{
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i)
  {
    if (fs::is_directory(argv[i]))
    {
      std::vector<fs::path> files;
      for (const auto & e : fs::recursive_directory_iterator(argv[i]))
      {
        if (e.is_regular_file() && e.path().filename().string()[0] != '.')
        {
          files.push_back(e.path());
        }
      }
      std::sort(files.begin(), files.end());
      inputs.insert(inputs.end(), files.begin(), files.end());
    }
    else if (fs::is_regular_file(argv[i]))
    {
      inputs.emplace_back(argv[i]);
    }
    else
    {
      std::fprintf(stderr, "%s: %s: no such file or folder\n", argv[0], argv[i]);
      return 2;
    }
  }
  LLVMFuzzerInitialize(&argc, &argv);
  for (const auto & p : inputs)
  {
    std::ifstream                   in(p, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::printf("%s (%zu bytes)\n", p.string().c_str(), bytes.size());
    std::fflush(stdout);
    LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
  }
  std::printf("replayed %zu inputs: no finding\n", inputs.size());
  return 0;
}
