// One libFuzzer harness per reader, chosen by cfFuzzHarnessName (cfFuzzHarnessName.cxx, compiled per harness with its
// name): this file is compiled once for all of them. Each input is
// written to a temporary file with the reader's extension and read through the public entry point a user's file
// goes through. A finding (abort) is: an exception not derived from std::exception; an error message that is empty,
// not one line, holds control bytes or does not name the file (or its folder); anything written on stderr during
// the read. Sanitizer reports go to a copy of the real stderr, since fd 2 is redirected during each read.
#include "cfFuzzData.h"

#include "cfCraniofacialCohortFitter.h"
#include "cfCraniofacialTemplates.h"
#include "cfFaceCovariates.h"
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfImageIO.h"
#include "cfLandmarkIO.h"
#include "cfMeshIO.h"
#include "cfOctreeTrilinearTransform.h"
#include "cfShapeModelHDF5IO.h"

#include "itkOutputWindow.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>

#include <hdf5.h>

namespace fs = std::filesystem;

// Provided by the sanitizer runtimes; absent (null) in a build without sanitizers.
extern "C" void
__sanitizer_set_report_fd(void * fd) __attribute__((weak));

// The harness of this program (a name of cf::fuzz::HarnessNames()).
extern "C" const char cfFuzzHarnessName[];

namespace
{
struct Reader
{
  std::string                                   Extension; ///< of the file the input is written to
  std::function<void(const std::string & path)> Read;
  /** Set up once: the folder the fuzzed file lives in gets the valid files around it; returns the input's path. */
  std::function<std::string(const fs::path & dir)> Prepare;
  bool                                             ClosesHDF5{ false };
};

using ImageType = itk::Image<short, 3>;

/** The model with what face prediction keeps beside it: its calibrations and covariate model. */
void
ReadPredictionModel(const std::string & path)
{
  cf::FacePredictionCalibrationHDF5IO::Contents contents;
  cf::FacePredictionCalibrationHDF5IO::Read(path, contents);
}

void
ReadTransform(const std::string & path)
{
  cf::OctreeTrilinearTransform::ReadFromFile(path);
}

const std::map<std::string, Reader> &
Readers()
{
  const auto                                 mesh = [](const std::string & p) { cf::ReadMesh(p); };
  const auto                                 landmarks = [](const std::string & p) { cf::ReadLandmarks(p); };
  const auto                                 image = [](const std::string & p) { cf::ReadImage<ImageType>(p); };
  static const std::map<std::string, Reader> readers{
    { "vtk", { ".vtk", [](const std::string & p) { cf::ReadTemplateMesh(p); }, {} } },
    { "vtp", { ".vtp", mesh, {} } },
    { "stl", { ".stl", mesh, {} } },
    { "ply", { ".ply", mesh, {} } },
    { "obj", { ".obj", mesh, {} } },
    { "mrkjson", { ".mrk.json", landmarks, {} } },
    { "fcsv", { ".fcsv", landmarks, {} } },
    { "model", { ".h5", [](const std::string & p) { cf::ShapeModelHDF5IO::Read(p); }, {}, true } },
    { "calibration", { ".h5", ReadPredictionModel, {}, true } },
    { "covariates", { ".csv", [](const std::string & p) { cf::ReadFaceCovariateTable(p); }, {} } },
    { "transformh5", { ".h5", ReadTransform, {} } },
    { "transformtfm", { ".tfm", ReadTransform, {} } },
    { "templates",
      { "",
        [](const std::string & p) { cf::CraniofacialTemplates::Read(fs::path(p).parent_path().string()); },
        [](const fs::path & dir) {
          cf::fuzz::WriteTemplatesFolder((dir / "templates").string());
          return (dir / "templates" / "template.json").string();
        } } },
    { "cohortlist",
      { "",
        [](const std::string & p) { cf::CraniofacialCohortFitter::FindSubjects(p); },
        [](const fs::path & dir) {
          cf::fuzz::WriteCohortFiles((dir / "cohort").string());
          return (dir / "cohort" / "subjects.txt").string();
        } } },
    { "nrrd", { ".nrrd", image, {} } },
    { "mha", { ".mha", image, {} } },
    { "nii", { ".nii", image, {} } },
    { "niigz", { ".nii.gz", image, {} } },
    { "dicom",
      { "",
        [](const std::string & p) { cf::ReadImage<ImageType>(fs::path(p).parent_path().string()); },
        [](const fs::path & dir) { return cf::fuzz::WriteDICOMFolder((dir / "series").string())[1]; } } },
  };
  return readers;
}

/** ITK's output window during the reads: a warning (a repair the reader made) is allowed, the way the CLIs print
 * it, when its message is one line without control bytes; anything else ITK prints is a finding. */
class RecordingOutputWindow : public itk::OutputWindow
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(RecordingOutputWindow);
  using Self = RecordingOutputWindow;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);

  void
  DisplayText(const char * text) override
  {
    std::string message = text != nullptr ? text : "";
    // "WARNING: In <file>, line <n>\n<Class> (0x...): <message>\n\n"; the generic macro has no class.
    if (message.rfind("WARNING: In ", 0) == 0 && message.find('\n') != std::string::npos)
    {
      message = message.substr(message.find('\n') + 1);
      const auto object = message.find(" (0x");
      const auto colon = message.find("): ");
      if (object != std::string::npos && colon != std::string::npos && object < colon &&
          message.find_first_of(" \n") == object)
      {
        message = message.substr(colon + 3);
      }
      while (!message.empty() && message.back() == '\n')
      {
        message.pop_back();
      }
      const bool oneLine = !message.empty() && std::none_of(message.begin(), message.end(), [](char c) {
        return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
      });
      if (oneLine)
      {
        return;
      }
    }
    Problems += "ITK output that is not a one-line warning: " + std::string(text != nullptr ? text : "") + "\n";
  }

  std::string Problems;

protected:
  RecordingOutputWindow() = default;
};

RecordingOutputWindow::Pointer g_ITKWindow;

const Reader * g_Reader = nullptr;
std::string    g_Input;        // the fuzzed file
std::string    g_Named;        // what an error must name: the file, or the folder for a folder reader
fs::path       g_Dir;          // the harness's temporary folder
int            g_ReportFd = 2; // the real stderr
int            g_CaptureFd = -1;

void
Report(const std::string & text)
{
  const std::string line = "cfFuzz[" + std::string(cfFuzzHarnessName) + "]: " + text + "\n";
  if (::write(g_ReportFd, line.data(), line.size()) < 0)
  {
    std::perror("cfFuzz");
  }
}

void
RemoveDir()
{
  std::error_code ec;
  fs::remove_all(g_Dir, ec);
}

[[noreturn]] void
Finding(const std::string & what)
{
  // libFuzzer prints its crash lines and writes the crash file after the signal: on the real stderr.
  ::dup2(g_ReportFd, 2);
  Report("FINDING: " + what);
  RemoveDir(); // abort() runs no atexit handler
  std::abort();
}


/** What went to fd 2 since the last call, and empties the capture. */
std::string
TakeCaptured()
{
  std::fflush(stderr);
  std::cerr.flush();
  const off_t size = ::lseek(g_CaptureFd, 0, SEEK_END);
  std::string text(size > 0 ? static_cast<std::size_t>(size) : 0, '\0');
  if (size > 0 && ::pread(g_CaptureFd, text.data(), text.size(), 0) < 0)
  {
    text = "(the captured stderr could not be read)";
  }
  if (::ftruncate(g_CaptureFd, 0) != 0 || ::lseek(g_CaptureFd, 0, SEEK_SET) != 0)
  {
    Finding("cannot empty the stderr capture");
  }
  return text;
}

std::string
CheckMessage(const std::string & message)
{
  if (message.empty())
  {
    return "empty error message";
  }
  for (const char c : message)
  {
    if (c == '\n' || c == '\r')
    {
      return "error message of more than one line";
    }
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
    {
      return "control byte in the error message";
    }
  }
  if (message.find(g_Named) == std::string::npos)
  {
    return "error message does not name " + g_Named;
  }
  return "";
}
} // namespace

extern "C" int
LLVMFuzzerInitialize(int *, char ***)
{
  const auto it = Readers().find(cfFuzzHarnessName);
  if (it == Readers().end())
  {
    std::fprintf(stderr, "cfFuzz: no reader for harness '%s'\n", cfFuzzHarnessName);
    std::exit(2);
  }
  g_Reader = &it->second;
  cf::OctreeTrilinearTransform::RegisterWithTransformFactory();
  g_ITKWindow = RecordingOutputWindow::New();
  itk::OutputWindow::SetInstance(g_ITKWindow);
  const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  g_Dir = base / ("cfFuzz-" + std::string(cfFuzzHarnessName) + "-" + std::to_string(::getpid()));
  fs::remove_all(g_Dir);
  fs::create_directories(g_Dir);
  std::atexit(RemoveDir);
  g_Input = g_Reader->Prepare ? g_Reader->Prepare(g_Dir) : (g_Dir / ("input" + g_Reader->Extension)).string();
  g_Named = g_Reader->Prepare ? fs::path(g_Input).parent_path().string() : g_Input;

  g_ReportFd = ::dup(2);
  if (__sanitizer_set_report_fd)
  {
    __sanitizer_set_report_fd(reinterpret_cast<void *>(static_cast<std::intptr_t>(g_ReportFd)));
  }
  g_CaptureFd = ::memfd_create("cfFuzz-stderr", 0);
  if (g_ReportFd < 0 || g_CaptureFd < 0)
  {
    std::perror("cfFuzz: stderr capture");
    std::exit(2);
  }
  return 0;
}

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  {
    std::ofstream out(g_Input, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char *>(data), static_cast<std::streamsize>(size));
    if (!out)
    {
      Finding("cannot write the input to " + g_Input);
    }
  }
  std::fflush(stderr);
  std::cerr.flush();
  ::dup2(g_CaptureFd, 2);
  std::string problem;
  try
  {
    g_Reader->Read(g_Input);
  }
  catch (const itk::ExceptionObject & e)
  {
    problem = CheckMessage(e.GetDescription());
    if (!problem.empty())
    {
      problem += ": " + std::string(e.GetDescription());
    }
  }
  catch (const std::exception & e)
  {
    problem = CheckMessage(e.what());
    if (!problem.empty())
    {
      problem += ": " + std::string(e.what());
    }
  }
  catch (...)
  {
    problem = "an exception not derived from std::exception";
  }
  std::string captured = TakeCaptured();
  captured += g_ITKWindow->Problems;
  g_ITKWindow->Problems.clear();
  // HDF5 reports identifiers left open only when the library closes, at exit, long after the read that left them
  // (HDF5 1.10 cannot count dataspaces or property lists): close it after each read of our models; the next read
  // opens it again. Not for the transforms: ITK's HDF5 C++ layer keeps identifiers of its own.
  std::string leftOpen;
  if (g_Reader->ClosesHDF5)
  {
    H5close();
    leftOpen = TakeCaptured();
  }
  ::dup2(g_ReportFd, 2);
  if (!captured.empty())
  {
    Finding("written on stderr during the read:\n" + captured);
  }
  if (!problem.empty())
  {
    Finding(problem);
  }
  if (!leftOpen.empty())
  {
    Finding("HDF5 identifiers left open by the read (H5close printed):\n" + leftOpen);
  }
  return 0;
}
