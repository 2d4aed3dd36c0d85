#include "cfShapeModelModesFiles.h"

#include "cfMeshIO.h"
#include "cfSVGPlot.h"

#include <filesystem>

namespace cf
{
CSVTable
ModeVarianceTable(const std::vector<ModeVariance> & rows)
{
  CSVTable table({ "mode", "variance", "standard_deviation", "explained_fraction", "cumulative_fraction" });
  for (const auto & r : rows)
  {
    table.AddRow({ CSVTable::Format(static_cast<long long>(r.Mode)),
                   CSVTable::Format(r.Variance),
                   CSVTable::Format(r.StandardDeviation),
                   CSVTable::Format(r.ExplainedFraction),
                   CSVTable::Format(r.CumulativeFraction) });
  }
  return table;
}

void
WriteModeVariancePlot(const std::vector<ModeVariance> & rows, const std::string & title, const std::string & path)
{
  SVGPlot::Series bars{ "explained fraction", {}, {}, "#1f77b4", true };
  SVGPlot::Series cumulative{ "cumulative fraction", {}, {}, "#d62728" };
  for (const auto & r : rows)
  {
    bars.X.push_back(r.Mode);
    bars.Y.push_back(r.ExplainedFraction);
    cumulative.X.push_back(r.Mode);
    cumulative.Y.push_back(r.CumulativeFraction);
  }
  SVGPlot plot(title, "mode", "fraction of the model's variance");
  plot.Add(bars);
  plot.Add(cumulative);
  plot.Write(path);
}

void
WriteModelShape(const ShapeModelModes & modes, const TriangleMesh * mesh, const std::string & path)
{
  const auto lines = modes.MakeLines(modes.GetSegments());
  if (lines.rows() > 0)
  {
    WriteLineMesh(mesh, lines, path);
  }
  else
  {
    WriteMesh(mesh, path);
  }
}

void
WriteSkullModeShapes(const ShapeModelModes & modes, SkullFaceModes & skull, unsigned mode, double k,
                     const std::string & skullPath, const std::string & facePath)
{
  const ShapeModel::VectorType x = skull.GetSkullModeShape(mode, k);
  if (!skullPath.empty())
  {
    WriteModelShape(modes, modes.MakeMesh(x, skull.GetKnownSegments()), skullPath);
  }
  if (!facePath.empty())
  {
    WriteModelShape(modes, skull.MakeFaceMesh(skull.PredictFace(x)), facePath);
  }
}

void
WriteModesFolder(const ShapeModelModes & modes, SkullFaceModes * skull, const std::vector<unsigned> & batch,
                 const std::string & folder, const std::string & extension, const std::string & modelName)
{
  const std::filesystem::path dir = folder;
  const double                k = modes.GetStandardDeviations();
  WriteModelShape(modes, modes.MakeMesh(modes.GetModel()->GetMean()), (dir / ("mean" + extension)).string());
  for (const unsigned j : batch)
  {
    for (const double kj : { -k, k })
    {
      WriteModelShape(
        modes, modes.MakeMesh(modes.GetModeShape(j, kj)), (dir / (modes.MakeShapeName(j, kj) + extension)).string());
    }
  }
  const auto variances = modes.GetModeVariances();
  ModeVarianceTable(variances).Write((dir / "variance.csv").string());
  WriteModeVariancePlot(variances, modelName + ": explained variance", (dir / "variance.svg").string());
  if (!skull)
  {
    return;
  }
  for (const unsigned j : batch)
  {
    if (j > skull->GetNumberOfSkullModes())
    {
      break;
    }
    for (const double kj : { -k, k })
    {
      const std::string name = modes.MakeShapeName(j, kj, "skullmode");
      WriteSkullModeShapes(modes,
                           *skull,
                           j,
                           kj,
                           (dir / (name + "_skull" + extension)).string(),
                           (dir / (name + "_face" + extension)).string());
    }
  }
  ModeVarianceTable(ComputeModeVariances(skull->GetSkullVariance())).Write((dir / "skull_variance.csv").string());
}
} // namespace cf
