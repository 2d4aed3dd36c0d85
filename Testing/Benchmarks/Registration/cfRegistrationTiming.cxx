// One template fit of a synthetic pair, timed: the program to run under an external whole-process timer, and with
// --trace to see where the time goes (the filter's DebugOn timers on stderr).
//   cfRegistrationTiming face|cranium [--threads N] [--trace] [--levels L] [--subject-points M] [--normal-angle A]
//   cfRegistrationTiming files --template T --subject S [--truth G] [...]   (a real pair, e.g. a phantom skin and the
//   face template; G: the subject's ground truth at template resolution, vertex i = template vertex i)
// Prints the filter's own wall time, the process CPU time and the accuracy (mean/max distance, valid vertices, and with
// --truth the mean correspondence error). --normal-angle 180 turns the orientation rule off.
#include "cfSyntheticRegistrationPairs.h"

#include "cfMeshIO.h"
#include "cfMeshToMeshRegistrationFilter.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <string>
#include <vector>

int
main(int argc, char * argv[])
{
  if (argc < 2)
  {
    std::cerr << "usage: " << argv[0]
              << " face|cranium|files [--template T --subject S] [--threads N] [--trace] [--levels L] "
                 "[--subject-points M]\n";
    return 2;
  }
  const std::string which = argv[1];
  unsigned int      threads = 0;
  bool              trace = false;
  int               levels = -1, subjectPoints = -1;
  double            normalAngle = -1;
  std::string       templateFile, subjectFile, truthFile;
  for (int i = 2; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc)
      threads = static_cast<unsigned int>(std::atoi(argv[++i]));
    else if (a == "--trace")
      trace = true;
    else if (a == "--levels" && i + 1 < argc)
      levels = std::atoi(argv[++i]);
    else if (a == "--subject-points" && i + 1 < argc)
      subjectPoints = std::atoi(argv[++i]);
    else if (a == "--template" && i + 1 < argc)
      templateFile = argv[++i];
    else if (a == "--subject" && i + 1 < argc)
      subjectFile = argv[++i];
    else if (a == "--truth" && i + 1 < argc)
      truthFile = argv[++i];
    else if (a == "--normal-angle" && i + 1 < argc)
      normalAngle = std::atof(argv[++i]);
  }
  cf::bench::RegistrationPair pair;
  if (which == "files")
  {
    if (templateFile.empty() || subjectFile.empty())
    {
      std::cerr << "files: --template and --subject are needed\n";
      return 2;
    }
    pair.Template = cf::ReadMesh(templateFile);
    pair.Subject = cf::ReadMesh(subjectFile);
  }
  else
  {
    pair = cf::bench::MakeRegistrationPair(which == "cranium" ? 0 : 1);
  }
  auto filter = cf::MeshToMeshRegistrationFilter::New();
  filter->SetMovingMesh(pair.Template);
  filter->SetFixedMesh(pair.Subject);
  filter->SetNumberOfThreads(threads);
  if (levels >= 0)
    filter->SetNumberOfLevels(static_cast<unsigned int>(levels));
  if (subjectPoints >= 0)
    filter->SetMaximumNumberOfSubjectPoints(static_cast<unsigned int>(subjectPoints));
  if (normalAngle > 0)
    filter->SetMaximumNormalAngle(normalAngle);
  filter->SetDebug(trace);
  filter->GlobalWarningDisplayOff();
  const auto    t0 = std::chrono::steady_clock::now();
  const clock_t c0 = std::clock();
  filter->Update();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto & s = filter->GetSummary();
  std::cout << which << ": template " << pair.Template->GetNumberOfPoints() << " vertices, subject "
            << pair.Subject->GetNumberOfPoints() << " vertices; fit " << wall << " s wall, " << cpu
            << " s CPU; template->subject mean " << s.TemplateToSubjectMean << " max " << s.TemplateToSubjectMax
            << " mm; subject->template mean " << s.SubjectToTemplateMean << " max " << s.SubjectToTemplateMax
            << " mm; valid " << s.ValidVertices << "; iterations " << s.Iterations << ", evaluations " << s.Evaluations
            << ", parameters " << s.NumberOfParameters << "; normal angle " << filter->GetMaximumNormalAngle() << "\n";
  if (!truthFile.empty())
  {
    const auto   truth = cf::ReadMesh(truthFile);
    const auto & Y = filter->GetOutput()->GetPoints();
    if (truth->GetNumberOfPoints() != Y.rows())
    {
      std::cerr << "truth: " << truth->GetNumberOfPoints() << " points, template " << Y.rows() << "\n";
      return 1;
    }
    const Eigen::VectorXd e = (Y - truth->GetPoints()).rowwise().norm();
    std::vector<double>   sorted(e.data(), e.data() + e.size());
    std::sort(sorted.begin(), sorted.end());
    std::cout << "correspondence error (vertex -> true point): mean " << e.mean() << " p95 "
              << sorted[static_cast<size_t>(0.95 * static_cast<double>(sorted.size() - 1))] << " max " << e.maxCoeff()
              << " mm\n";
  }
  return 0;
}
