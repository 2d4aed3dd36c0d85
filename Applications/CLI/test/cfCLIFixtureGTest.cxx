// End to end: the fixture CLI cfCLITestMeshCopy run as a separate process, as Slicer and a shell run it.
#include "cfMeshIO.h"
#include "cfSlicerXMLChecker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
struct Process
{
  int         Code{ -1 };
  std::string Out;
  std::string Err;
};

std::string
ReadText(const fs::path & p)
{
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class CLIFixture : public ::testing::Test
{
protected:
  void
  SetUp() override
  {
    m_Folder = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) /
               ("cfCLIFixture-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(m_Folder);
    fs::create_directories(m_Folder / "work");
  }
  void
  TearDown() override
  {
    fs::remove_all(m_Folder);
  }
  std::string
  P(const std::string & name) const
  {
    return (m_Folder / "work" / name).string();
  }
  /** Runs the fixture with `args` (shell words, already quoted where needed). */
  Process
  Run(const std::string & args) const
  {
    const fs::path    out = m_Folder / "stdout.txt", err = m_Folder / "stderr.txt";
    const std::string command =
      "'" + std::string(CF_CLI_FIXTURE) + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
    const int status = std::system(command.c_str());
    Process   p;
    p.Code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    p.Out = ReadText(out);
    p.Err = ReadText(err);
    return p;
  }
  std::vector<std::string>
  Listing() const
  {
    std::vector<std::string> names;
    for (const auto & e : fs::directory_iterator(m_Folder / "work"))
    {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  /** Starts the fixture writing out.vtk and holding, waits until `ready` (relative to work/, may hold a
   * wildcard `*` for the hidden folder's pid part) exists, sends SIGTERM as Slicer's Cancel does, and returns
   * what is left in work/. */
  std::vector<std::string>
  CancelAfter(const std::vector<std::string> & extraArguments, const std::string & inside) const
  {
    const pid_t pid = fork();
    if (pid == 0)
    {
      const int null = ::open("/dev/null", O_WRONLY);
      dup2(null, 1);
      dup2(null, 2);
      const std::string         out = P("out.vtk");
      std::vector<const char *> argv{ CF_CLI_FIXTURE, out.c_str(), "--holdSeconds", "30" };
      for (const std::string & a : extraArguments)
      {
        argv.push_back(a.c_str());
      }
      argv.push_back(nullptr);
      execv(CF_CLI_FIXTURE, const_cast<char * const *>(argv.data()));
      _exit(127);
    }
    EXPECT_GE(pid, 0);
    bool ready = false;
    for (int i = 0; i < 400 && !ready; ++i) // up to 20 s
    {
      for (const std::string & name : Listing())
      {
        std::error_code ec;
        ready = ready || (name.rfind(".out.vtk.tmp-", 0) == 0 && fs::exists(fs::path(P(name)) / inside, ec));
      }
      if (!ready)
      {
        usleep(50000);
      }
    }
    EXPECT_TRUE(ready) << "the temporary output " << inside << " never appeared";
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
    return Listing();
  }
  fs::path m_Folder;
};
} // namespace

TEST_F(CLIFixture, XMLProbeIsWhatSlicerAccepts)
{
  const Process p = Run("--xml");
  EXPECT_EQ(p.Code, 0);
  EXPECT_TRUE(p.Err.empty()) << p.Err;
  cf::slicer::ModuleXML module;
  const auto            violations = cf::slicer::CheckModuleDescription(p.Out, &module);
  EXPECT_TRUE(violations.empty()) << violations.front();
  EXPECT_EQ(module.Title, "CLI Test: Mesh Copy");
  EXPECT_EQ(module.Parameters.size(), 13u);
}

TEST_F(CLIFixture, SlicerStyleRunWritesMeshProgressAndReturnParameters)
{
  const std::string     xml = Run("--xml").Out;
  cf::slicer::ModuleXML module;
  ASSERT_TRUE(cf::slicer::CheckModuleDescription(xml, &module).empty());
  std::string args;
  for (const std::string & a : cf::slicer::SlicerCommandLine(
         module, { "outputMesh=" + P("big.vtp"), "scale=2", "seed=1,2,3", "seed=4,5,6" }, P("rp.txt")))
  {
    args += "'" + a + "' ";
  }
  const Process p = Run(args);
  ASSERT_EQ(p.Code, 0) << p.Err;
  EXPECT_TRUE(p.Err.empty()) << p.Err;

  int        stages = 0;
  const auto problems = cf::slicer::CheckProgressTags(p.Out, &stages);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_EQ(stages, 2); // Scale, Write mesh
  EXPECT_NE(p.Out.find("<filter-name>Write mesh</filter-name>"), std::string::npos);

  const std::string returned = ReadText(P("rp.txt"));
  EXPECT_TRUE(cf::slicer::CheckReturnParameterFile(module, returned).empty()) << returned;
  EXPECT_NE(returned.find("vertexCount = 12\n"), std::string::npos);
  EXPECT_NE(returned.find("triangleCount = 20\n"), std::string::npos);
  EXPECT_NE(returned.find("seedCount = 2\n"), std::string::npos);

  // The icosahedron spans [-phi, phi] in x; scaled by 2 about its centroid (the origin).
  const auto mesh = cf::ReadMesh(P("big.vtp"));
  ASSERT_EQ(mesh->GetNumberOfPoints(), 12);
  const auto   b = mesh->GetBounds();
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  EXPECT_NEAR(b[1] - b[0], 2 * 2 * phi, 1e-9);

  // Read it back in: the reader is observed too, so three stages.
  const Process again =
    Run("--inputMesh '" + P("big.vtp") + "' '" + P("copy.vtk") + "' --returnparameterfile '" + P("rp2.txt") + "'");
  ASSERT_EQ(again.Code, 0) << again.Err;
  EXPECT_TRUE(cf::slicer::CheckProgressTags(again.Out, &stages).empty());
  EXPECT_EQ(stages, 3);
  EXPECT_EQ(Listing(), std::vector<std::string>({ "big.vtp", "copy.vtk", "rp.txt", "rp2.txt" }));
}

TEST_F(CLIFixture, FailureAfterWritingLeavesNoOutputAndOneLine)
{
  const Process p = Run("'" + P("out.vtk") + "' --reportFolder '" + P("report") + "' --returnparameterfile '" +
                        P("rp.txt") + "' --failAfterWriting");
  EXPECT_EQ(p.Code, 1);
  EXPECT_EQ(p.Err, "cfCLITestMeshCopy: --failAfterWriting: failing after writing, as asked\n");
  EXPECT_TRUE(Listing().empty()) << Listing().front();
}

TEST_F(CLIFixture, BadInputFileGivesOneLineNamingIt)
{
  std::ofstream(P("bad.vtk")) << "this is no mesh\n";
  const Process p = Run("--inputMesh '" + P("bad.vtk") + "' '" + P("out.vtk") + "'");
  EXPECT_NE(p.Code, 0);
  EXPECT_EQ(p.Err.rfind("cfCLITestMeshCopy: " + P("bad.vtk") + ": ", 0), 0u) << p.Err;
  EXPECT_EQ(std::count(p.Err.begin(), p.Err.end(), '\n'), 1);
  EXPECT_EQ(Listing(), std::vector<std::string>({ "bad.vtk" }));
}

TEST_F(CLIFixture, UnwritableOutputFailsBeforeAnyWork)
{
  std::ofstream(P("file")) << "a file, not a folder\n";
  for (const std::string & out : { P("file/out.vtk"), P("missing/out.vtk") })
  {
    const Process p = Run("'" + out + "'");
    EXPECT_NE(p.Code, 0);
    EXPECT_EQ(p.Out.find("<filter-start>"), std::string::npos) << "work started: " << p.Out;
    EXPECT_EQ(std::count(p.Err.begin(), p.Err.end(), '\n'), 1) << p.Err;
  }
  if (::geteuid() != 0)
  {
    fs::create_directories(P("readonly"));
    fs::permissions(P("readonly"), fs::perms::owner_read | fs::perms::owner_exec);
    const Process p = Run("'" + P("readonly/out.vtk") + "'");
    fs::permissions(P("readonly"), fs::perms::owner_all);
    EXPECT_NE(p.Code, 0);
    EXPECT_NE(p.Err.find("is not writable"), std::string::npos);
    EXPECT_EQ(p.Out.find("<filter-start>"), std::string::npos);
  }
  EXPECT_EQ(Listing().size(), ::geteuid() != 0 ? 2u : 1u);
}

TEST_F(CLIFixture, CancelledRunLeavesNoTemporary)
{
  // Wait for the written file itself: the hidden folder exists (and is not empty) while the writer is
  // still at work.
  const std::vector<std::string> left = CancelAfter({}, "out.vtk");
  EXPECT_TRUE(left.empty()) << "leftover " << left.front();
}

TEST_F(CLIFixture, RunCancelledMidWriteLeavesNoTemporary)
{
  // A writer killed mid-write leaves its own hidden folder and companion files inside ours.
  const std::vector<std::string> left =
    CancelAfter({ "--unfinishedWrite" }, "out.vtk.unfinished/.out.vtk.tmp-0-0/out.vtk");
  EXPECT_TRUE(left.empty()) << "leftover " << left.front();
}
