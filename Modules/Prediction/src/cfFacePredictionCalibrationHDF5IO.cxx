#include "cfFacePredictionCalibrationHDF5IO.h"

#include "cfMacro.h"
#include "cfShapeModelHDF5IO.h"

#include <cmath>

namespace cf
{
namespace
{
const std::string Group = "/cranioface/prediction";
const std::string CovariateCalibrations = Group + "/givenCovariates";
const std::string CovariateGroup = "/cranioface/covariates";

std::string
Joined(const std::vector<std::string> & names, const char * separator)
{
  std::string s;
  for (const auto & n : names)
  {
    s += (s.empty() ? "" : separator) + n;
  }
  return s;
}

void
WriteCalibration(ShapeModelHDF5IO::GroupWriter & w, const std::string & group, const FacePredictionCalibration & c)
{
  const std::string g = group + "/";
  w.Group(group);
  w.String(g + "targetSegment", c.TargetSegment);
  w.Lines(g + "knownSegments", c.KnownSegments);
  w.Int(g + "numberOfModes", static_cast<int>(c.NumberOfModes));
  w.Double(g + "noiseVariance", c.NoiseVariance);
  w.Double(g + "uncertaintyScale", c.UncertaintyScale);
  w.Int(g + "numberOfFolds", static_cast<int>(c.NumberOfFolds));
  w.Double(g + "meanError", c.MeanError);
  w.Double(g + "leastSquaresMeanError", c.LeastSquaresMeanError);
  w.Double(g + "fractionWithin2Sd", c.FractionWithin2Sd);
  w.Int(g + "skullWarpControlPoints", static_cast<int>(c.SkullWarp.Enabled ? c.SkullWarp.ControlPoints : 0u));
  w.Double(g + "skullWarpSmoothing", c.SkullWarp.Smoothing);
  if (!c.KnownCovariates.empty())
  {
    w.Lines(g + "knownCovariates", c.KnownCovariates);
  }
}

FacePredictionCalibration
ReadCalibration(const ShapeModelHDF5IO::GroupReader & r, const std::string & group, const ShapeModel & m)
{
  const std::string         g = group + "/";
  FacePredictionCalibration c;
  c.TargetSegment = r.String(g + "targetSegment");
  c.KnownSegments = r.Lines(g + "knownSegments");
  c.NumberOfModes = static_cast<ShapeModel::IndexType>(r.Count(g + "numberOfModes", 1e9));
  c.NoiseVariance = r.Scalar(g + "noiseVariance");
  c.UncertaintyScale = r.Scalar(g + "uncertaintyScale");
  c.NumberOfFolds = static_cast<unsigned>(r.Count(g + "numberOfFolds", 1e9));
  c.MeanError = r.Scalar(g + "meanError");
  c.LeastSquaresMeanError = r.Scalar(g + "leastSquaresMeanError");
  c.FractionWithin2Sd = r.Scalar(g + "fractionWithin2Sd");
  if (r.Exists(g + "skullWarpControlPoints")) // absent in files written before the skull warp
  {
    c.SkullWarp.ControlPoints = static_cast<unsigned>(r.Count(g + "skullWarpControlPoints", 1e9));
    c.SkullWarp.Enabled = c.SkullWarp.ControlPoints > 0;
    c.SkullWarp.Smoothing = r.Scalar(g + "skullWarpSmoothing");
  }
  if (r.Exists(g + "knownCovariates"))
  {
    c.KnownCovariates = r.Lines(g + "knownCovariates");
  }
  try
  {
    c.Validate(m);
  }
  catch (const itk::ExceptionObject & e)
  {
    cfThrowMacro(r.GetFileName() << ": " << group << ": " << e.GetDescription());
  }
  return c;
}

void
WriteCovariateModel(ShapeModelHDF5IO::GroupWriter & w, const FaceCovariateModel & cm)
{
  const std::string g = CovariateGroup + "/";
  w.Group(CovariateGroup);
  w.Lines(g + "names", cm.Names);
  w.DoubleMatrix(g + "mean", cm.Mean);
  w.DoubleMatrix(g + "scale", cm.Scale);
  w.DoubleMatrix(g + "minimum", cm.Minimum);
  w.DoubleMatrix(g + "maximum", cm.Maximum);
  Eigen::MatrixXd terms(static_cast<Eigen::Index>(cm.Terms.size()), 4);
  for (size_t j = 0; j < cm.Terms.size(); ++j)
  {
    const auto & t = cm.Terms[j];
    terms.row(static_cast<Eigen::Index>(j)) << static_cast<double>(t.Covariate), t.Power, t.Mean, t.Scale;
  }
  w.Double(g + "numberOfTerms", static_cast<double>(cm.Terms.size()));
  w.DoubleMatrix(g + "terms", terms);
  w.DoubleMatrix(g + "covariance", cm.Covariance);
  w.DoubleMatrix(g + "shapeCovariance", cm.ShapeCovariance);
  w.DoubleMatrix(g + "subjectValues", cm.SubjectValues);
  w.Double(g + "noiseVariance", cm.NoiseVariance);
}

FaceCovariateModel
ReadCovariateModel(const ShapeModelHDF5IO::GroupReader & r, const ShapeModel & m)
{
  const std::string  g = CovariateGroup + "/";
  FaceCovariateModel cm;
  cm.Names = r.Lines(g + "names");
  const auto q = static_cast<Eigen::Index>(cm.Names.size());
  if (q > static_cast<Eigen::Index>(NumberOfFaceCovariates))
  {
    cfThrowMacro(r.GetFileName() << ": " << CovariateGroup << ": " << q << " covariates, at most "
                                 << NumberOfFaceCovariates << " are known");
  }
  cm.Mean = r.DoubleMatrix(g + "mean", q, 1);
  cm.Scale = r.DoubleMatrix(g + "scale", q, 1);
  cm.Minimum = r.DoubleMatrix(g + "minimum", q, 1);
  cm.Maximum = r.DoubleMatrix(g + "maximum", q, 1);
  // A file written before the terms were stored has the linear terms.
  cm.Terms = FaceCovariateModel::LinearTerms(q);
  if (r.Exists(g + "terms"))
  {
    const double count = r.Scalar(g + "numberOfTerms");
    if (!(count >= q && count <= q * (1.0 + FaceCovariateDesign::MaximumDegree)) || count != std::floor(count))
    {
      cfThrowMacro(r.GetFileName() << ": " << CovariateGroup << ": " << count << " terms for " << q << " covariates");
    }
    const Eigen::MatrixXd terms = r.DoubleMatrix(g + "terms", static_cast<Eigen::Index>(count), 4);
    cm.Terms.resize(static_cast<size_t>(count));
    for (Eigen::Index j = 0; j < terms.rows(); ++j)
    {
      if (terms(j, 0) != std::floor(terms(j, 0)) || terms(j, 1) != std::floor(terms(j, 1)) || terms(j, 0) < 0 ||
          terms(j, 0) >= q || terms(j, 1) < 1 || terms(j, 1) > FaceCovariateDesign::MaximumDegree)
      {
        cfThrowMacro(r.GetFileName() << ": " << CovariateGroup << ": term " << j << " names covariate " << terms(j, 0)
                                     << " to the power " << terms(j, 1));
      }
      cm.Terms[static_cast<size_t>(j)] = {
        static_cast<Eigen::Index>(terms(j, 0)), static_cast<unsigned>(terms(j, 1)), terms(j, 2), terms(j, 3)
      };
    }
  }
  const auto p = static_cast<Eigen::Index>(cm.Terms.size());
  cm.Covariance = r.DoubleMatrix(g + "covariance", p, p);
  cm.ShapeCovariance = r.DoubleMatrix(g + "shapeCovariance", m.GetNumberOfModes(), p);
  cm.SubjectValues = r.DoubleMatrix(g + "subjectValues", p, m.GetScores().cols(), true);
  cm.NoiseVariance = r.Scalar(g + "noiseVariance");
  try
  {
    cm.Validate(m);
  }
  catch (const itk::ExceptionObject & e)
  {
    cfThrowMacro(r.GetFileName() << ": " << CovariateGroup << ": " << e.GetDescription());
  }
  return cm;
}

void
ReadContents(const ShapeModelHDF5IO::GroupReader & r, const ShapeModel & m,
             FacePredictionCalibrationHDF5IO::Contents & contents)
{
  if (r.Exists(Group))
  {
    contents.Calibrations.push_back(ReadCalibration(r, Group, m));
  }
  if (r.Exists(CovariateGroup))
  {
    contents.Covariates = ReadCovariateModel(r, m);
  }
  if (!contents.Calibrations.empty() && contents.Covariates)
  {
    for (const auto & subset : AllFaceCovariateSubsets())
    {
      const std::string group = CovariateCalibrations + "/" + Joined(subset, "+");
      if (!subset.empty() && r.Exists(group))
      {
        contents.Calibrations.push_back(ReadCalibration(r, group, m));
        if (contents.Calibrations.back().KnownCovariates != subset)
        {
          cfThrowMacro(r.GetFileName() << ": " << group << ": calibrated for other covariates");
        }
      }
    }
  }
}
} // namespace

void
FacePredictionCalibrationHDF5IO::Write(const ShapeModel * model, const Contents & contents,
                                       const std::string & fileName)
{
  if (contents.Calibrations.empty() && !contents.Covariates)
  {
    ShapeModelHDF5IO::Write(model, fileName);
    return;
  }
  if (!contents.Calibrations.empty() && !contents.Calibrations.front().KnownCovariates.empty())
  {
    cfThrowMacro(fileName << ": the skull-only calibration must come first");
  }
  if (model != nullptr && model->GetRepresenter() != nullptr) // else ShapeModelHDF5IO::Write says there is no model
  {
    for (const auto & c : contents.Calibrations)
    {
      c.Validate(*model);
    }
    if (contents.Covariates)
    {
      contents.Covariates->Validate(*model);
    }
  }
  ShapeModelHDF5IO::Write(model, fileName, [&contents](ShapeModelHDF5IO::GroupWriter & w) {
    if (contents.Covariates)
    {
      WriteCovariateModel(w, *contents.Covariates);
    }
    for (size_t i = 0; i < contents.Calibrations.size(); ++i)
    {
      const auto & c = contents.Calibrations[i];
      if (i == 0)
      {
        WriteCalibration(w, Group, c);
        if (contents.Calibrations.size() > 1)
        {
          w.Group(CovariateCalibrations);
        }
        continue;
      }
      WriteCalibration(w, CovariateCalibrations + "/" + Joined(c.KnownCovariates, "+"), c);
    }
  });
}

void
FacePredictionCalibrationHDF5IO::Write(const ShapeModel *                               model,
                                       const std::optional<FacePredictionCalibration> & calibration,
                                       const std::string &                              fileName)
{
  Contents contents;
  if (calibration)
  {
    contents.Calibrations.push_back(*calibration);
  }
  Write(model, contents, fileName);
}

ShapeModel::Pointer
FacePredictionCalibrationHDF5IO::Read(const std::string & fileName, Contents & contents)
{
  auto model = ReadAnyModel(fileName, contents);
  model->GetRepresenter()->RequireTriangleCells(fileName);
  return model;
}

ShapeModel::Pointer
FacePredictionCalibrationHDF5IO::ReadAnyModel(const std::string & fileName, Contents & contents)
{
  Contents read;
  auto     model = ShapeModelHDF5IO::Read(
    fileName, [&read](const ShapeModelHDF5IO::GroupReader & r, const ShapeModel & m) { ReadContents(r, m, read); });
  contents = std::move(read);
  return model;
}

ShapeModel::Pointer
FacePredictionCalibrationHDF5IO::Read(const std::string &                        fileName,
                                      std::optional<FacePredictionCalibration> & calibration)
{
  Contents contents;
  auto     model = Read(fileName, contents);
  calibration = contents.Calibrations.empty() ? std::nullopt : std::make_optional(contents.Calibrations.front());
  return model;
}

ShapeModel::Pointer
FacePredictionCalibrationHDF5IO::ReadAnyModel(const std::string &                        fileName,
                                              std::optional<FacePredictionCalibration> & calibration)
{
  Contents contents;
  auto     model = ReadAnyModel(fileName, contents);
  calibration = contents.Calibrations.empty() ? std::nullopt : std::make_optional(contents.Calibrations.front());
  return model;
}
} // namespace cf
