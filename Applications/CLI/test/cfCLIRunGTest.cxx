// Run() in process: how a command line becomes values, what reaches stdout/stderr, exit codes, and the
// all-or-nothing handling of outputs and return parameters.
#include "cfCLIRun.h"
#include "cfSlicerXMLChecker.h"

#include "itkOutputWindow.h"
#include "itkProcessObject.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace
{
// The tool's defaults, as a library object would hold them: what a run without the options must get.
constexpr double    DefaultThreshold = 300.0;
constexpr long long DefaultCount = 3;

cf::cli::ModuleDescription
Declaration()
{
  cf::cli::ModuleDescription m("TestTool");
  m.Title("Test Tool").Category("CranioFace.Testing").Description("A tool").Version("1.2.3");
  m.Group("IO");
  m.AddGeometry("inputMesh", "Input").Index(0);
  m.AddGeometry("outputMesh", "Output").Index(1).Output();
  m.AddFile("extraInput", "Extra input").LongFlag("extra");
  m.AddDirectory("outputFolder", "Output folder").LongFlag("outputFolder").Output();
  m.Group("Parameters");
  m.AddDouble("threshold", "Threshold")
    .Flag("t")
    .LongFlag("threshold")
    .Default(DefaultThreshold)
    .Constraints(-1000, 3000, 1);
  m.AddInteger("count", "Count").LongFlag("count").Default(DefaultCount);
  m.AddBoolean("verbose", "Verbose").Flag("v").LongFlag("verbose");
  m.AddStringEnumeration("mode", "Mode", { "auto", "plane" }).LongFlag("mode");
  m.AddDoubleVector("origin", "Origin").LongFlag("origin");
  m.AddPoint("seed", "Seed").LongFlag("seed").Multiple();
  m.AddString("tag", "Tag").Flag("g");
  m.AddReturnInteger("n", "N");
  m.AddReturnDouble("mean", "Mean");
  return m;
}

struct Result
{
  int         Code{ -1 };
  std::string Out;
  std::string Err;
  bool        BodyRan{ false };
};

Result
RunTool(const std::vector<std::string> & args, const cf::cli::ModuleBody & body = nullptr)
{
  Result             r;
  std::ostringstream out, err;
  const auto         m = Declaration();
  r.Code = cf::cli::Run(
    args,
    m,
    [&](cf::cli::Context & ctx) {
      r.BodyRan = true;
      return body ? body(ctx) : 0;
    },
    out,
    err);
  r.Out = out.str();
  r.Err = err.str();
  return r;
}

/** A temporary folder holding an input file "in.vtk". */
class CLIRun : public ::testing::Test
{
protected:
  void
  SetUp() override
  {
    m_Folder = fs::path(CRANIOFACE_TEST_OUTPUT_DIR) /
               ("cfCLIRun-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(m_Folder);
    fs::create_directories(m_Folder);
    std::ofstream(m_Folder / "in.vtk") << "not read by these tests\n";
  }
  void
  TearDown() override
  {
    fs::remove_all(m_Folder);
  }
  std::string
  P(const std::string & name) const
  {
    return (m_Folder / name).string();
  }
  /** Names in the folder, to prove nothing (temporary or final) was left behind. */
  std::vector<std::string>
  Listing() const
  {
    std::vector<std::string> names;
    for (const auto & e : fs::directory_iterator(m_Folder))
    {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path m_Folder;
};

/** A process object that reports progress 1000 times, as a fine-grained ITK filter would. */
class ChattyProcess : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ChattyProcess);
  using Self = ChattyProcess;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  itkNewMacro(Self);
  itkTypeMacro(ChattyProcess, ProcessObject);
  void
  Run()
  {
    this->InvokeEvent(itk::StartEvent());
    for (int i = 1; i <= 1000; ++i)
    {
      this->UpdateProgress(static_cast<float>(i) / 1000.0f);
    }
    this->InvokeEvent(itk::EndEvent());
  }

protected:
  ChattyProcess() = default;
  ~ChattyProcess() override = default;
};

std::size_t
Count(const std::string & s, const std::string & what)
{
  std::size_t n = 0;
  for (auto i = s.find(what); i != std::string::npos; i = s.find(what, i + 1))
  {
    ++n;
  }
  return n;
}
} // namespace

TEST_F(CLIRun, XMLFirstPrintsDescriptionOnlyAndNothingOnStderr)
{
  const Result r = RunTool({ "--xml" });
  EXPECT_EQ(r.Code, 0);
  EXPECT_TRUE(r.Err.empty());
  EXPECT_FALSE(r.BodyRan);
  EXPECT_EQ(r.Out, Declaration().ToXML());
  EXPECT_TRUE(cf::slicer::CheckModuleDescription(r.Out).empty());
}

TEST_F(CLIRun, HelpPrintsUsageAndRunsNothing)
{
  const Result r = RunTool({ "--help" });
  EXPECT_EQ(r.Code, 0);
  EXPECT_FALSE(r.BodyRan);
  EXPECT_TRUE(r.Err.empty());
  EXPECT_NE(r.Out.find("USAGE"), std::string::npos);
  EXPECT_NE(r.Out.find("--threshold"), std::string::npos);
  EXPECT_NE(r.Out.find("Range [-1000, 3000]"), std::string::npos);
  EXPECT_NE(r.Out.find("--returnparameterfile"), std::string::npos);
  EXPECT_NE(RunTool({ "--version" }).Out.find("1.2.3"), std::string::npos);
}

TEST_F(CLIRun, ParsesSlicerStyleAndTerminalStyleArguments)
{
  std::map<std::string, std::string> seen;
  double                             threshold = 0;
  long long                          count = 0;
  bool                               verbose = false;
  std::vector<double>                origin;
  std::vector<std::array<double, 3>> seeds;
  const Result                       r = RunTool({ "--threshold",
                                                   "-250.5",
                                                   "--count=7",
                                                   "-v",
                                                   "--mode",
                                                   "plane",
                                                   "--origin",
                                                   "1,2.5,-3",
                                                   "--seed",
                                                   "1,2,3",
                                                   "--seed=4,5,6",
                                                   "-g",
                                                   "skull",
                                                   "--processinformationaddress",
                                                   "0x7ffd1234",
                                                   P("in.vtk"),
                                                   P("out.vtk") },
                           [&](cf::cli::Context & ctx) {
                             threshold = ctx.GetDouble("threshold");
                             count = ctx.GetInteger("count");
                             verbose = ctx.GetBoolean("verbose");
                             origin = ctx.GetDoubleVector("origin");
                             seeds = ctx.GetPoints("seed");
                             seen["mode"] = ctx.GetString("mode");
                             seen["tag"] = ctx.GetString("tag");
                             seen["in"] = ctx.GetString("inputMesh");
                             seen["out"] = ctx.GetString("outputMesh");
                             std::ofstream(ctx.OutputPath("outputMesh")) << "x";
                             return 0;
                           });
  ASSERT_EQ(r.Code, 0) << r.Err;
  EXPECT_TRUE(r.Err.empty()) << r.Err;
  EXPECT_DOUBLE_EQ(threshold, -250.5);
  EXPECT_EQ(count, 7);
  EXPECT_TRUE(verbose);
  EXPECT_EQ(origin, (std::vector<double>{ 1, 2.5, -3 }));
  ASSERT_EQ(seeds.size(), 2u);
  EXPECT_EQ(seeds[1][2], 6.0);
  EXPECT_EQ(seen["mode"], "plane");
  EXPECT_EQ(seen["tag"], "skull");
  EXPECT_EQ(seen["in"], P("in.vtk"));
  EXPECT_EQ(seen["out"], P("out.vtk"));
}

TEST_F(CLIRun, DefaultsApplyWhenOptionsAreAbsent)
{
  bool         ok = false;
  const Result r = RunTool({ P("in.vtk"), P("out.vtk") }, [&](cf::cli::Context & ctx) {
    ok = ctx.GetDouble("threshold") == DefaultThreshold && ctx.GetInteger("count") == DefaultCount &&
         !ctx.GetBoolean("verbose") && ctx.GetString("mode") == "auto" && ctx.GetPoints("seed").empty() &&
         !ctx.IsSet("extraInput") && !ctx.WasGiven("threshold") && ctx.IsSet("threshold") &&
         !ctx.IsSet("outputFolder") && !ctx.IsAnySet({ "extraInput", "outputFolder" }) &&
         ctx.IsAnySet({ "extraInput", "threshold" });
    ctx.RequireSet("threshold", "has a default");
    try
    {
      ctx.RequireSet("extraInput", "--extraInput needed");
      ok = false;
    }
    catch (const itk::ExceptionObject & e)
    {
      ok = ok && std::string(e.GetDescription()) == "--extraInput needed";
    }
    std::ofstream(ctx.OutputPath("outputMesh")) << "x";
    return 0;
  });
  EXPECT_EQ(r.Code, 0) << r.Err;
  EXPECT_TRUE(ok);
}

TEST_F(CLIRun, CommandLineMistakesFailFastWithOneLine)
{
  const std::vector<std::vector<std::string>> bad{
    { "--threshold", "abc", P("in.vtk"), P("out.vtk") },
    { "--threshold", "5000", P("in.vtk"), P("out.vtk") },
    { "--count", "2.5", P("in.vtk"), P("out.vtk") },
    { "--mode", "cube", P("in.vtk"), P("out.vtk") },
    { "--seed", "1,2", P("in.vtk"), P("out.vtk") },
    { "--origin", "1,,2", P("in.vtk"), P("out.vtk") },
    { "--nothere", "1", P("in.vtk"), P("out.vtk") },
    { P("in.vtk") },
    { P("in.vtk"), P("out.vtk"), "extra" },
    { "--threshold" },
  };
  for (const auto & args : bad)
  {
    const Result r = RunTool(args);
    EXPECT_EQ(r.Code, 2) << args[0];
    EXPECT_FALSE(r.BodyRan) << args[0];
    EXPECT_EQ(r.Err.rfind("TestTool: ", 0), 0u) << r.Err;
    EXPECT_EQ(Count(r.Err, "\n"), 1u) << r.Err;
  }
  EXPECT_NE(RunTool({ "--threshold", "5000", P("in.vtk"), P("out.vtk") }).Err.find("--threshold: 5000 is outside"),
            std::string::npos);
  EXPECT_NE(RunTool({ "--mode", "cube", P("in.vtk"), P("out.vtk") }).Err.find("'cube' is not one of auto, plane"),
            std::string::npos);
}

TEST_F(CLIRun, MissingInputsAndUnwritableOutputsFailBeforeWork)
{
  Result r = RunTool({ P("nothere.vtk"), P("out.vtk") });
  EXPECT_EQ(r.Code, 1);
  EXPECT_FALSE(r.BodyRan);
  EXPECT_EQ(r.Err, "TestTool: " + P("nothere.vtk") + ": no such file\n");

  r = RunTool({ "--extra", P("nothere.txt"), P("in.vtk"), P("out.vtk") });
  EXPECT_EQ(r.Err, "TestTool: " + P("nothere.txt") + ": no such file\n");

  // A folder that does not exist, and a "folder" that is a file: both fail for root too.
  r = RunTool({ P("in.vtk"), P("missing/out.vtk") });
  EXPECT_EQ(r.Code, 1);
  EXPECT_FALSE(r.BodyRan);
  EXPECT_NE(r.Err.find("does not exist"), std::string::npos);
  r = RunTool({ P("in.vtk"), P("in.vtk/out.vtk") });
  EXPECT_FALSE(r.BodyRan);
  r = RunTool({ P("in.vtk"), P("out.vtk"), "--returnparameterfile", P("missing/rp.txt") });
  EXPECT_FALSE(r.BodyRan);
  EXPECT_NE(r.Err.find("rp.txt: folder"), std::string::npos);
  r = RunTool({ P("in.vtk"), P("in.vtk"), "--outputFolder", P("in.vtk") });
  EXPECT_FALSE(r.BodyRan);

  if (::geteuid() != 0) // root may write anywhere
  {
    fs::create_directories(m_Folder / "readonly");
    fs::permissions(m_Folder / "readonly", fs::perms::owner_read | fs::perms::owner_exec);
    r = RunTool({ P("in.vtk"), P("readonly/out.vtk") });
    fs::permissions(m_Folder / "readonly", fs::perms::owner_all);
    EXPECT_FALSE(r.BodyRan);
    EXPECT_NE(r.Err.find("is not writable"), std::string::npos);
  }
  EXPECT_EQ(Listing(), std::vector<std::string>({ "in.vtk" }));
}

TEST_F(CLIRun, OutputsAndReturnParametersAppearOnlyOnSuccess)
{
  const Result r =
    RunTool({ P("in.vtk"), P("out.vtk"), "--outputFolder", P("report"), "--returnparameterfile", P("rp.txt") },
            [&](cf::cli::Context & ctx) {
              const std::string tmp = ctx.OutputPath("outputMesh");
              EXPECT_NE(tmp, P("out.vtk"));
              EXPECT_EQ(fs::path(tmp).filename(), "out.vtk"); // writers see the real name
              EXPECT_EQ(ctx.OutputPath("outputMesh"), tmp);   // asked twice, same path
              std::ofstream(tmp) << "mesh";
              std::ofstream(ctx.OutputPath("outputFolder") + "/a.txt") << "a";
              EXPECT_FALSE(fs::exists(P("out.vtk")));
              ctx.SetReturn("n", std::int64_t{ 42 });
              ctx.SetReturn("mean", 0.1);
              return 0;
            });
  ASSERT_EQ(r.Code, 0) << r.Err;
  EXPECT_TRUE(r.Err.empty());
  std::ifstream in(P("rp.txt"));
  std::string   content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "n = 42\nmean = 0.1\n");
  EXPECT_TRUE(fs::exists(P("report/a.txt")));
  EXPECT_EQ(Listing(), std::vector<std::string>({ "in.vtk", "out.vtk", "report", "rp.txt" }));
}

TEST_F(CLIRun, FailureRemovesEveryTemporaryAndPrintsOneLine)
{
  for (const bool throwIt : { true, false })
  {
    const Result r =
      RunTool({ P("in.vtk"), P("out.vtk"), "--outputFolder", P("report"), "--returnparameterfile", P("rp.txt") },
              [&](cf::cli::Context & ctx) {
                std::ofstream(ctx.OutputPath("outputMesh")) << "half a mesh";
                std::ofstream(ctx.OutputPath("outputFolder") + "/a.txt") << "a";
                ctx.SetReturn("n", 1);
                if (throwIt)
                {
                  itkGenericExceptionMacro(<< "deliberate\nfailure");
                }
                return 3;
              });
    EXPECT_EQ(r.Code, throwIt ? 1 : 3);
    EXPECT_EQ(Count(r.Err, "\n"), 1u) << r.Err;
    EXPECT_EQ(r.Err.rfind("TestTool: ", 0), 0u);
    EXPECT_EQ(Listing(), std::vector<std::string>({ "in.vtk" }));
  }
  const Result e = RunTool({ P("in.vtk"), P("out.vtk") },
                           [](cf::cli::Context &) -> int { throw std::runtime_error("plain std::exception"); });
  EXPECT_EQ(e.Err, "TestTool: plain std::exception\n");
}

TEST_F(CLIRun, AnOutputTheBodyNeverWroteIsAnError)
{
  Result r = RunTool({ P("in.vtk"), P("out.vtk") }, [](cf::cli::Context &) { return 0; });
  EXPECT_EQ(r.Code, 1);
  EXPECT_NE(r.Err.find("was not written"), std::string::npos);
  r = RunTool({ P("in.vtk"), P("out.vtk") }, [](cf::cli::Context & ctx) {
    ctx.OutputPath("outputMesh");
    return 0;
  });
  EXPECT_EQ(r.Code, 1);
  EXPECT_NE(r.Err.find("did not write this output"), std::string::npos);
  EXPECT_EQ(Listing(), std::vector<std::string>({ "in.vtk" }));
}

TEST_F(CLIRun, ProgressTagsAreThrottledNestedAndQuietable)
{
  auto body = [](cf::cli::Context & ctx) {
    std::ofstream(ctx.OutputPath("outputMesh")) << "x";
    auto process = ChattyProcess::New();
    ctx.StartStage("All", "Everything");
    ctx.Observe(process, "Chatty", "1000 updates");
    process->Run();
    ctx.Progress(0.5);
    ctx.EndStage();
    return 0;
  };
  const Result r = RunTool({ P("in.vtk"), P("out.vtk") }, body);
  ASSERT_EQ(r.Code, 0) << r.Err;
  int        stages = 0;
  const auto problems = cf::slicer::CheckProgressTags(r.Out, &stages);
  EXPECT_TRUE(problems.empty()) << problems.front() << "\n" << r.Out;
  EXPECT_EQ(stages, 2);
  EXPECT_LE(Count(r.Out, "<filter-progress>"), 103u);
  EXPECT_GE(Count(r.Out, "<filter-progress>"), 50u);
  EXPECT_NE(r.Out.find("<filter-start><filter-name>Chatty</filter-name><filter-comment>1000 updates"
                       "</filter-comment></filter-start>\n"),
            std::string::npos);
  EXPECT_NE(r.Out.find("<filter-progress>1</filter-progress>\n"), std::string::npos);

  const Result quiet = RunTool({ "--quiet", P("in.vtk"), P("out.vtk") }, body);
  EXPECT_EQ(quiet.Code, 0);
  EXPECT_EQ(quiet.Out.find("<filter-"), std::string::npos);
}

TEST_F(CLIRun, EchoPrintsParsedValues)
{
  const Result r = RunTool({ "--echo", "-t", "12", P("in.vtk"), P("out.vtk") }, [](cf::cli::Context & ctx) {
    std::ofstream(ctx.OutputPath("outputMesh")) << "x";
    return 0;
  });
  EXPECT_EQ(r.Code, 0);
  EXPECT_NE(r.Out.find("threshold = 12"), std::string::npos);
  EXPECT_NE(r.Out.find("mode = auto"), std::string::npos);
}

TEST_F(CLIRun, ProgrammingMistakesInTheBodyAreReported)
{
  Result r = RunTool({ P("in.vtk"), P("out.vtk") }, [](cf::cli::Context & ctx) {
    ctx.GetDouble("nothere");
    return 0;
  });
  EXPECT_EQ(r.Code, 1);
  EXPECT_NE(r.Err.find("'nothere' is not declared"), std::string::npos);
  r = RunTool({ P("in.vtk"), P("out.vtk") }, [](cf::cli::Context & ctx) {
    ctx.SetReturn("threshold", 1.0);
    return 0;
  });
  EXPECT_NE(r.Err.find("not a return parameter"), std::string::npos);

  // A broken declaration fails even for --xml, so its ctest catches it.
  cf::cli::ModuleDescription broken("Broken");
  broken.Title("B").Category("C");
  broken.AddDouble("x", "X");
  std::ostringstream out, err;
  EXPECT_EQ(cf::cli::Run(
              { "--xml" }, broken, [](cf::cli::Context &) { return 0; }, out, err),
            1);
  EXPECT_NE(err.str().find("invalid module description"), std::string::npos);
  EXPECT_TRUE(out.str().empty());
}

TEST_F(CLIRun, FilePathsMustEndInADeclaredExtension)
{
  cf::cli::ModuleDescription m("ExtensionTool");
  m.Title("Extension Tool").Category("CranioFace.Testing");
  m.Group("IO");
  m.AddGeometry("inputMesh", "Input").Index(0).FileExtensions(".vtk,.vtp");
  m.AddGeometry("outputMesh", "Output").Index(1).Output().FileExtensions(".vtk, .vtp");
  m.AddPointFile("landmarks", "Landmarks").LongFlag("landmarks").FileExtensions(".mrk.json,.fcsv");
  m.AddImage("volume", "Volume").LongFlag("volume").FileExtensions(".nii.gz,.nrrd");
  m.AddFile("notes", "Notes").LongFlag("notes"); // no declared list: any name
  auto run = [&](const std::vector<std::string> & args) {
    Result             r;
    std::ostringstream out, err;
    r.Code = cf::cli::Run(
      args,
      m,
      [&](cf::cli::Context & ctx) {
        r.BodyRan = true;
        std::ofstream(ctx.OutputPath("outputMesh")) << "x";
        return 0;
      },
      out,
      err);
    r.Err = err.str();
    return r;
  };
  for (const std::string name : { "IN.VTK",
                                  "in.vtp",
                                  "in.nii.gz",
                                  "in.mrk.json",
                                  "in.json",
                                  "in.fcsv",
                                  "in.gz",
                                  "notes.whatever",
                                  "XYZAB_vtkMRMLModelNodeB.vtk" })
  {
    std::ofstream(P(name)) << "not read by these tests\n";
  }
  fs::create_directories(m_Folder / "dicom");

  // Case aside, double extensions compared whole, Slicer's temporary names (the first extension), a DICOM folder
  // for an image, and any name where no list is declared.
  for (const std::vector<std::string> & good : std::vector<std::vector<std::string>>{
         { P("IN.VTK"), P("out.vtk") },
         { P("in.vtp"), P("OUT.VTP") },
         { P("XYZAB_vtkMRMLModelNodeB.vtk"), P("ABCDE_vtkMRMLModelNodeC.vtk") },
         { "--landmarks", P("in.mrk.json"), "--volume", P("in.nii.gz"), P("in.vtp"), P("a.vtk") },
         { "--landmarks",
           P("in.fcsv"),
           "--volume",
           P("dicom"),
           "--notes",
           P("notes.whatever"),
           P("in.vtp"),
           P("b.vtk") } })
  {
    const Result r = run(good);
    EXPECT_EQ(r.Code, 0) << r.Err;
    EXPECT_TRUE(r.BodyRan) << good[0];
  }

  // A wrong extension: one line naming the path, the option and the accepted extensions; no work, nothing written.
  const auto before = Listing();
  Result     r = run({ P("in.gz"), P("out.vtk") });
  EXPECT_EQ(r.Code, 1);
  EXPECT_FALSE(r.BodyRan);
  EXPECT_EQ(r.Err, "ExtensionTool: " + P("in.gz") + ": inputMesh must end in one of .vtk,.vtp\n");
  r = run({ "--landmarks", P("in.json"), P("in.vtp"), P("out.vtk") }); // ".json" is not ".mrk.json"
  EXPECT_FALSE(r.BodyRan);
  EXPECT_EQ(r.Err, "ExtensionTool: " + P("in.json") + ": --landmarks must end in one of .mrk.json,.fcsv\n");
  r = run({ "--volume", P("in.gz"), P("in.vtp"), P("out.vtk") }); // ".gz" is not ".nii.gz"
  EXPECT_NE(r.Err.find("--volume must end in one of .nii.gz,.nrrd"), std::string::npos) << r.Err;
  r = run({ P("in.vtp"), P("out.stl") });
  EXPECT_EQ(r.Code, 1);
  EXPECT_FALSE(r.BodyRan);
  EXPECT_EQ(r.Err, "ExtensionTool: " + P("out.stl") + ": outputMesh must end in one of .vtk,.vtp\n");
  r = run({ P("in.vtp"), P("out.vtk.tmp") });
  EXPECT_FALSE(r.BodyRan);
  EXPECT_EQ(Listing(), before);
}

TEST_F(CLIRun, TheBodyKnowsWhetherItIsQuiet)
{
  for (const bool quiet : { false, true })
  {
    bool                     seen = !quiet;
    std::vector<std::string> args{ P("in.vtk"), P("out.vtk") };
    if (quiet)
    {
      args.insert(args.begin(), "--quiet");
    }
    const Result r = RunTool(args, [&](cf::cli::Context & ctx) {
      seen = ctx.IsQuiet();
      std::ofstream(ctx.OutputPath("outputMesh")) << "x";
      return 0;
    });
    EXPECT_EQ(r.Code, 0) << r.Err;
    EXPECT_EQ(seen, quiet);
  }
}

namespace
{
/** A run of four stages: planned, an ITK object, a planned stage with a nested unplanned one, an unplanned one. */
void
RunStages(cf::cli::Context & ctx, std::vector<double> * runProgressAfterEachStage)
{
  ctx.PlanStages({ { "Read", 1 }, { "Chatty", 2 }, { "Write", 1 } });
  ctx.StartStage("Read");
  ctx.Progress(0.5);
  ctx.EndStage();
  runProgressAfterEachStage->push_back(ctx.GetRunProgress());
  auto process = ChattyProcess::New();
  ctx.Observe(process, "Chatty", "1000 updates");
  process->Run();
  runProgressAfterEachStage->push_back(ctx.GetRunProgress());
  ctx.StartStage("Unplanned");
  ctx.Progress(0.9);
  ctx.EndStage();
  runProgressAfterEachStage->push_back(ctx.GetRunProgress());
  ctx.StartStage("Write");
  ctx.StartStage("Inner");
  ctx.Progress(0.5);
  ctx.EndStage();
  ctx.Progress(0.2); // behind what the inner stage reached: the bar must not go back
  ctx.EndStage();
  runProgressAfterEachStage->push_back(ctx.GetRunProgress());
  ctx.FinishProgress(true);
}

std::vector<double>
ProgressValues(const std::string & out)
{
  std::vector<double> values;
  const std::string   open = "<filter-progress>";
  for (auto i = out.find(open); i != std::string::npos; i = out.find(open, i + 1))
  {
    values.push_back(std::stod(out.substr(i + open.size())));
  }
  return values;
}
} // namespace

TEST(CLIProgress, OneBarForTheWholeRunNeverGoingBack)
{
  const cf::cli::ModuleDescription m = Declaration();
  std::ostringstream               out;
  std::vector<double>              after;
  {
    cf::cli::Context ctx(m, out, false);
    RunStages(ctx, &after);
  }
  // Weights 1:2:1 → Read ends at 1/4, Chatty at 3/4; the unplanned stage waits; Write ends the run.
  ASSERT_EQ(after.size(), 4u);
  EXPECT_DOUBLE_EQ(after[0], 0.25);
  EXPECT_DOUBLE_EQ(after[1], 0.75);
  EXPECT_DOUBLE_EQ(after[2], 0.75);
  EXPECT_DOUBLE_EQ(after[3], 1.0);
  const std::vector<double> values = ProgressValues(out.str());
  ASSERT_GE(values.size(), 50u);
  EXPECT_LE(values.size(), 103u);
  EXPECT_TRUE(std::is_sorted(values.begin(), values.end())) << out.str();
  EXPECT_DOUBLE_EQ(values.front(), 0.125);
  EXPECT_DOUBLE_EQ(values.back(), 1.0);
  int        stages = 0;
  const auto problems = cf::slicer::CheckProgressTags(out.str(), &stages);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_EQ(stages, 5);
}

TEST(CLIProgress, TerminalGetsOneLineRewrittenInPlace)
{
  const cf::cli::ModuleDescription m = Declaration();
  std::ostringstream               out;
  std::vector<double>              after;
  {
    cf::cli::Context ctx(m, out, false, /*terminal=*/true);
    RunStages(ctx, &after);
  }
  const std::string text = out.str();
  EXPECT_EQ(text.find("<filter-"), std::string::npos) << text;
  EXPECT_EQ(Count(text, "\n"), 1u) << text; // the final newline only
  EXPECT_EQ(text.back(), '\n');
  EXPECT_GE(Count(text, "\r"), 5u);
  EXPECT_NE(text.find("TestTool: Chatty"), std::string::npos) << text;
  EXPECT_NE(text.find("elapsed 0:00"), std::string::npos) << text;
  EXPECT_NE(text.find("ETA"), std::string::npos) << text;
  // The last line drawn is the whole run done.
  const std::string last = text.substr(text.rfind('\r') + 1);
  EXPECT_NE(last.find("100%"), std::string::npos) << last;
}

TEST_F(CLIRun, ITKWarningsAreOneLineNamingTheProgram)
{
  const auto         r = RunTool({ P("in.vtk"), P("out.vtk") }, [](cf::cli::Context &) {
    // What itkWarningMacro prints: a header line with the source file, the class and its address, the message.
    itk::OutputWindowDisplayWarningText("WARNING: In /src/cfThing.cxx, line 42\nProcessObject (0x55d0c0ffee): the "
                                                "skull lies\nfar outside the model\n\n");
    itk::OutputWindowDisplayText("a plain\nmessage");
    return 1; // no outputs to commit
  });
  std::istringstream lines(r.Err);
  std::string        first, second;
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_EQ(first, "TestTool: warning: ProcessObject: the skull lies far outside the model");
  EXPECT_EQ(second, "TestTool: a plain message");
  // The program's own window is gone after the run: ITK's default is back.
  EXPECT_STRNE(itk::OutputWindow::GetInstance()->GetNameOfClass(), "OneLineOutputWindow");
}
