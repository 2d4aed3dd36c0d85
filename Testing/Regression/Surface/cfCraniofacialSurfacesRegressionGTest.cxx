// Runs the CraniofacialSurfaces CLI as a user would: real data against recorded baselines, and bad input
// (each must give one line on stderr, a non-zero exit code and no output file).
#include "cfMeshIO.h"
#include "cfTriangleMeshPointLocator.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../Common/cfCLITestRunner.h"

namespace fs = std::filesystem;

namespace
{
using RunResult = cf::regression::CLIRunResult;

fs::path
WorkDir(const std::string & name)
{
  return cf::regression::FreshTestFolder("CraniofacialSurfaces", name);
}

RunResult
RunCLI(const std::string & arguments, const fs::path & dir)
{
  return cf::regression::RunCLI(CRANIOFACE_SURFACES_CLI, arguments, dir);
}

std::string
HeadsqPath()
{
  const std::string dir = CRANIOFACE_DATA_DIR;
  const std::string path = dir + "/headsq/headsq.nhdr";
  return (!dir.empty() && fs::exists(path)) ? path : std::string();
}

// A raw NRRD written by hand, so the bad-input tests need no writer and no real data.
void
WriteNRRD(const fs::path & path, const std::string & header, const std::vector<std::int16_t> & data,
          std::size_t truncateTo = SIZE_MAX)
{
  std::ofstream out(path, std::ios::binary);
  out << "NRRD0004\n" << header << "encoding: raw\nendian: little\n\n";
  const std::size_t bytes = std::min(truncateTo, data.size() * sizeof(std::int16_t));
  out.write(reinterpret_cast<const char *>(data.data()), static_cast<std::streamsize>(bytes));
}

// A 24³ head-like volume in HU: air, a soft-tissue ball and a bone ball inside it.
std::vector<std::int16_t>
SmallHead()
{
  std::vector<std::int16_t> v;
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i)
      {
        const double r = std::sqrt((i - 11.5) * (i - 11.5) + (j - 11.5) * (j - 11.5) + (k - 11.5) * (k - 11.5));
        v.push_back(static_cast<std::int16_t>(r < 5 ? 1200 : (r < 9 ? 40 : -1000)));
      }
  return v;
}

const std::string SmallHeader = "type: short\ndimension: 3\nspace: left-posterior-superior\nsizes: 24 24 24\n"
                                "space directions: (2,0,0) (0,2,0) (0,0,2)\nspace origin: (0,0,0)\n";

void
ExpectCleanFailure(const RunResult & r, const std::vector<fs::path> & outputs, const std::string & mention)
{
  EXPECT_NE(r.ExitCode, 0);
  ASSERT_EQ(r.StderrLines.size(), 1u) << "expected one line on stderr";
  EXPECT_NE(r.StderrLines[0].find(mention), std::string::npos) << r.StderrLines[0];
  for (const auto & o : outputs)
  {
    EXPECT_FALSE(fs::exists(o)) << o << " must not be written";
  }
}

struct Summary
{
  double Vertices{ 0 };
  double Bounds[6]{};
};

std::map<std::string, Summary>
ReadBaseline(const fs::path & path)
{
  std::map<std::string, Summary> rows;
  std::ifstream                  in(path);
  for (std::string line; std::getline(in, line);)
  {
    if (line.empty() || line[0] == '#' || line.rfind("surface,", 0) == 0)
    {
      continue;
    }
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    std::string        name;
    Summary            s;
    ss >> name >> s.Vertices;
    for (double & b : s.Bounds)
    {
      ss >> b;
    }
    rows[name] = s;
  }
  return rows;
}
} // namespace

// Baseline: Testing/Regression/Surface/Baseline/headsq.csv. Tolerances: vertex counts ±2%, bounds ±1 mm.
TEST(CraniofacialSurfacesCLI, HeadsqMatchesTheBaseline)
{
  const std::string input = HeadsqPath();
  if (input.empty())
  {
    GTEST_SKIP() << "headsq not available (CRANIOFACE_DATA_DIR='" << CRANIOFACE_DATA_DIR << "')";
  }
  const auto dir = WorkDir("headsq");
  const auto r =
    RunCLI("\"" + input + "\" --cranium \"" + (dir / "cranium.vtk").string() + "\" --skin \"" +
             (dir / "skin.vtp").string() + "\" --returnparameterfile \"" + (dir / "ret.txt").string() + "\"",
           dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  EXPECT_TRUE(r.StderrLines.empty());

  const auto baseline = ReadBaseline(fs::path(CRANIOFACE_SURFACE_BASELINE_DIR) / "headsq.csv");
  ASSERT_EQ(baseline.count("cranium"), 1u);
  ASSERT_EQ(baseline.count("skin"), 1u);
  for (const std::string name : { "cranium", "skin" })
  {
    auto         mesh = cf::ReadMesh((dir / (name + (name == "skin" ? ".vtp" : ".vtk"))).string());
    const auto   b = mesh->GetBounds();
    const auto & e = baseline.at(name);
    std::cout << name << "," << mesh->GetNumberOfPoints() << "," << b[0] << "," << b[1] << "," << b[2] << "," << b[3]
              << "," << b[4] << "," << b[5] << '\n';
    EXPECT_NEAR(static_cast<double>(mesh->GetNumberOfPoints()), e.Vertices, 0.02 * e.Vertices) << name;
    for (int i = 0; i < 6; ++i)
    {
      EXPECT_NEAR(b[i], e.Bounds[i], 1.0) << name << " bound " << i;
    }
  }
  std::ifstream ret(dir / "ret.txt");
  std::string   text((std::istreambuf_iterator<char>(ret)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("mandibleSeparation = not separated"), std::string::npos) << text;
}

// headsq's mandible touches the cranium at this resolution: asking for it fails cleanly, and the cutting-plane
// fallback gives a mandible below the plane.
TEST(CraniofacialSurfacesCLI, HeadsqMandibleNeedsTheFallbackAndTheFallbackWorks)
{
  const std::string input = HeadsqPath();
  if (input.empty())
  {
    GTEST_SKIP() << "headsq not available";
  }
  const auto dir = WorkDir("headsq-mandible");
  const auto mandible = dir / "mandible.vtk", cranium = dir / "cranium.vtk";
  auto       r =
    RunCLI("\"" + input + "\" --cranium \"" + cranium.string() + "\" --mandible \"" + mandible.string() + "\"", dir);
  ExpectCleanFailure(r, { mandible, cranium }, "the mandible could not be separated");

  r = RunCLI("\"" + input + "\" --cranium \"" + cranium.string() + "\" --mandible \"" + mandible.string() +
               "\" --mandibleMethod plane --mandiblePlaneOrigin 0,0,40 --mandiblePlaneNormal 0,0,-1",
             dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  const auto m = cf::ReadMesh(mandible.string())->GetBounds();
  const auto c = cf::ReadMesh(cranium.string())->GetBounds();
  EXPECT_LT(m[5], 40.0 + 1.0);
  EXPECT_GT(c[4], 40.0 - 1.0);

  // With the templates, the closed bite is split by them: the mandible from the condyles (about z = 30; headsq's z
  // grows toward the feet) to the chin in the last slices, the cervical spine behind it left with the cranium.
  r = RunCLI("\"" + input + "\" --cranium \"" + cranium.string() + "\" --mandible \"" + mandible.string() +
               "\" --templates \"" CF_TEMPLATES "\" --returnparameterfile \"" + (dir / "ret.txt").string() + "\"",
             dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  const auto jaw = cf::ReadMesh(mandible.string());
  const auto jb = jaw->GetBounds();
  std::cout << "headsq mandible by the templates: " << jaw->GetNumberOfPoints() << " vertices, x " << jb[0] << " to "
            << jb[1] << ", y " << jb[2] << " to " << jb[3] << ", z " << jb[4] << " to " << jb[5] << "\n";
  EXPECT_GT(jaw->GetNumberOfPoints(), 2000);
  EXPECT_GT(jb[1] - jb[0], 80.0); // from gonion to gonion
  EXPECT_LT(jb[4], 50.0);         // up to the condyles
  EXPECT_GT(jb[5], 125.0);        // down to the chin
}

// A phantom CT with a closed bite (the jaw turned 2° past occlusion: the teeth pressed together, no bone-free gap):
// the image method cannot separate it, the templates can, and the mandible they cut is the true one.
TEST(CraniofacialSurfacesCLI, ClosedBiteIsSplitByTheTemplates)
{
  const auto dir = WorkDir("closed-bite");
  const auto ct = dir / "ct.nrrd", truth = dir / "true-mandible.vtk";
  const auto mandible = dir / "mandible.vtk", cranium = dir / "cranium.vtk";
  const auto phantom = cf::regression::RunCLI(CF_HEADPHANTOM_CLI,
                                              "--index 3 --spacing 1.5 --mouthOpening -2 --outputVolume \"" +
                                                ct.string() + "\" --mandible \"" + truth.string() + "\"",
                                              dir);
  ASSERT_EQ(phantom.ExitCode, 0) << (phantom.StderrLines.empty() ? "" : phantom.StderrLines[0]);
  auto r = RunCLI("\"" + ct.string() + "\" --skinThreshold -400 --cranium \"" + cranium.string() + "\" --mandible \"" +
                    mandible.string() + "\"",
                  dir);
  ExpectCleanFailure(r, { mandible, cranium }, "--templates");
  r = RunCLI("\"" + ct.string() + "\" --skinThreshold -400 --cranium \"" + cranium.string() + "\" --mandible \"" +
               mandible.string() + "\" --templates \"" CF_TEMPLATES "\"",
             dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  const auto cut = cf::ReadMesh(mandible.string());
  const auto locator = cf::TriangleMeshPointLocator::New();
  locator->Build(*cf::ReadMesh(truth.string()));
  std::vector<cf::TriangleMeshPointLocator::Result> res;
  locator->FindClosestPoints(cut->GetPoints(), res);
  double sum = 0, worst = 0;
  for (const auto & q : res)
  {
    sum += std::sqrt(q.SquaredDistance);
    worst = std::max(worst, std::sqrt(q.SquaredDistance));
  }
  std::cout << "closed bite: mandible " << cut->GetNumberOfPoints() << " vertices, mean " << sum / res.size()
            << " mm, max " << worst << " mm from the true mandible\n";
  EXPECT_LE(sum / res.size(), 0.3);
  EXPECT_LE(worst, 3.0) << "a tooth on the wrong side";
}

TEST(CraniofacialSurfacesCLI, SmallSyntheticHeadSucceeds)
{
  const auto dir = WorkDir("small");
  WriteNRRD(dir / "head.nrrd", SmallHeader, SmallHead());
  const auto r = RunCLI("\"" + (dir / "head.nrrd").string() + "\" --skin \"" + (dir / "skin.ply").string() +
                          "\" --cranium \"" + (dir / "bone.obj").string() + "\"",
                        dir);
  ASSERT_EQ(r.ExitCode, 0) << (r.StderrLines.empty() ? "" : r.StderrLines[0]);
  const auto skin = cf::ReadMesh((dir / "skin.ply").string())->GetBounds();
  EXPECT_NEAR(skin[1] - skin[0], 2 * 2 * 9.0, 2.0); // a 9-voxel (18 mm) radius ball
}

TEST(CraniofacialSurfacesCLI, BadInputGivesOneLineNonZeroExitAndNoOutput)
{
  const auto dir = WorkDir("bad");
  const auto out = dir / "skin.vtk";
  const auto skinArg = " --skin \"" + out.string() + "\"";

  ExpectCleanFailure(RunCLI("\"" + (dir / "missing.nrrd").string() + "\"" + skinArg, dir), { out }, "missing.nrrd");

  std::ofstream(dir / "notes.nrrd") << "this is not an image\n";
  ExpectCleanFailure(RunCLI("\"" + (dir / "notes.nrrd").string() + "\"" + skinArg, dir), { out }, "notes.nrrd");

  WriteNRRD(dir / "truncated.nrrd", SmallHeader, SmallHead(), 1000);
  ExpectCleanFailure(RunCLI("\"" + (dir / "truncated.nrrd").string() + "\"" + skinArg, dir), { out }, "truncated.nrrd");

  WriteNRRD(dir / "slice.nrrd",
            "type: short\ndimension: 2\nspace dimension: 2\nsizes: 24 24\nspace directions: (1,0) (0,1)\n",
            std::vector<std::int16_t>(24 * 24, 100));
  ExpectCleanFailure(RunCLI("\"" + (dir / "slice.nrrd").string() + "\"" + skinArg, dir), { out }, "slice.nrrd");

  {
    std::ofstream rgb(dir / "colour.nrrd", std::ios::binary);
    rgb << "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 8 8 8\nkinds: RGB-color domain domain domain\n"
           "encoding: raw\n\n";
    const std::vector<char> bytes(3 * 8 * 8 * 8, 7);
    rgb.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  ExpectCleanFailure(RunCLI("\"" + (dir / "colour.nrrd").string() + "\"" + skinArg, dir), { out }, "colour.nrrd");

  WriteNRRD(dir / "head.nrrd", SmallHeader, SmallHead());
  const auto cranium = dir / "cranium.vtk";
  ExpectCleanFailure(RunCLI("\"" + (dir / "head.nrrd").string() + "\"" + skinArg + " --cranium \"" + cranium.string() +
                              "\" --thresholdMode fixed --boneThreshold 30000",
                            dir),
                     { out, cranium },
                     "no bone surface at threshold 30000");

  const auto unwritable = dir / "no-such-folder" / "skin.vtk";
  ExpectCleanFailure(RunCLI("\"" + (dir / "head.nrrd").string() + "\" --skin \"" + unwritable.string() + "\"", dir),
                     { unwritable },
                     "no-such-folder");
}
