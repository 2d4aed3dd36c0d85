#include "cfShapeModelEvaluation.h"

#include "cfFacePredictionCalibrator.h"

#include "cfMacro.h"
#include "cfMeshMeasures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>

namespace cf
{
namespace
{
using IndexType = ShapeRepresenter::IndexType;

/** Template id of every point of a segment. */
std::vector<IndexType>
TemplateIds(const ShapeRepresenter & rep, unsigned s)
{
  std::vector<IndexType> ids = rep.GetSegmentTemplatePointIds(s);
  if (ids.empty())
  {
    for (IndexType i = 0; i < rep.GetSegmentNumberOfPoints(s); ++i)
    {
      ids.push_back(i);
    }
  }
  return ids;
}

ShapeRepresenter::ValidityType
SegmentMask(const ShapeRepresenter & rep, const std::string & segment)
{
  if (segment.empty())
  {
    return ShapeRepresenter::ValidityType::Constant(rep.GetNumberOfPoints(), true);
  }
  return rep.GetSegmentsMask({ segment });
}

/** Mean and max point distance over the flagged points (NaN when none). */
std::pair<double, double>
MeanMaxDistance(const Eigen::VectorXd & a, const Eigen::VectorXd & b, const ShapeRepresenter::ValidityType & mask)
{
  double    sum = 0.0, mx = 0.0;
  IndexType c = 0;
  for (IndexType i = 0; i < mask.size(); ++i)
  {
    if (mask[i])
    {
      const double e = (a.segment<3>(3 * i) - b.segment<3>(3 * i)).norm();
      sum += e;
      mx = std::max(mx, e);
      ++c;
    }
  }
  if (c == 0)
  {
    return { std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN() };
  }
  return { sum / static_cast<double>(c), mx };
}

std::pair<double, double>
MeanSD(const std::vector<double> & v)
{
  if (v.empty())
  {
    return { std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN() };
  }
  double m = 0.0;
  for (const double x : v)
  {
    m += x;
  }
  m /= static_cast<double>(v.size());
  double s = 0.0;
  for (const double x : v)
  {
    s += (x - m) * (x - m);
  }
  return { m, v.size() > 1 ? std::sqrt(s / static_cast<double>(v.size() - 1)) : 0.0 };
}

/** Accumulates per-template-vertex results of face predictions. */
struct FaceAccumulator
{
  std::vector<double>    ErrorSum, StdSum;
  std::vector<IndexType> Count, StdCount;
  std::vector<int>       Regions; // sorted distinct labels
  bool                   Initialised{ false };
};

void
EvaluateInto(const ShapeModel & model, const ShapeSampleSet & samplesIn, FaceFromSkullReconstructor * reconstructor,
             FaceAccumulator & acc, CSVTable & table)
{
  model.GetRepresenter()->RequireTriangleCells("model evaluation: the model");
  const ShapeRepresenter * rep = model.GetRepresenter();
  const std::string &      targetName = reconstructor->GetTargetSegment();
  const unsigned           target = rep->RequireSegment(targetName);
  const auto               samples = MapSamplesToRepresenter(samplesIn, rep);
  const auto               ids = TemplateIds(*rep, target);
  const TriangleMesh *     targetMesh = rep->GetSegmentMesh(target);
  const IndexType          offset = rep->GetSegmentPointOffset(target);
  const IndexType          nt = rep->GetSegmentNumberOfPoints(target);
  std::vector<int>         labels(static_cast<size_t>(nt), 0);
  if (targetMesh->HasPointData(ShapeRepresenter::RegionArrayName))
  {
    const auto & R = targetMesh->GetPointData(ShapeRepresenter::RegionArrayName);
    for (IndexType v = 0; v < nt; ++v)
    {
      labels[static_cast<size_t>(v)] = static_cast<int>(std::lround(R(v, 0)));
    }
  }
  if (!acc.Initialised)
  {
    const IndexType ntp = rep->GetSegmentTemplateNumberOfPoints(target);
    acc.ErrorSum.assign(static_cast<size_t>(ntp), 0.0);
    acc.StdSum.assign(static_cast<size_t>(ntp), 0.0);
    acc.Count.assign(static_cast<size_t>(ntp), 0);
    acc.StdCount.assign(static_cast<size_t>(ntp), 0);
    std::set<int> distinct(labels.begin(), labels.end());
    acc.Regions.assign(distinct.begin(), distinct.end());
    std::vector<std::string> columns{ "subject", "mean_error_mm", "max_error_mm" };
    if (acc.Regions.size() > 1)
    {
      for (const int r : acc.Regions)
      {
        columns.push_back("mean_error_region_" + std::to_string(r));
      }
    }
    for (const char * c : { "within_2sd", "mean_predicted_std_mm", "mahalanobis", "outside_model", "noise_variance" })
    {
      columns.emplace_back(c);
    }
    table = CSVTable(columns);
    acc.Initialised = true;
  }
  reconstructor->SetModel(&model);
  for (IndexType j = 0; j < samples->GetNumberOfSubjects(); ++j)
  {
    const Eigen::VectorXd                       truth = samples->GetData().col(j);
    const ShapeRepresenter::ValidityType        valid = samples->GetValidity().col(j);
    const auto                                  p = reconstructor->Predict(truth, valid);
    auto                                        predicted = rep->VectorToMesh(p.Shape, target);
    const auto                                  normals = ComputeVertexNormals(*predicted);
    std::map<int, std::pair<double, IndexType>> regionSums;
    double                                      sum = 0.0, mx = 0.0;
    IndexType                                   count = 0, within = 0;
    for (IndexType v = 0; v < nt; ++v)
    {
      if (!valid[offset + v])
      {
        continue;
      }
      const Eigen::Vector3d e = truth.segment<3>(3 * (offset + v)) - p.Shape.segment<3>(3 * (offset + v));
      const double          dist = e.norm();
      sum += dist;
      mx = std::max(mx, dist);
      ++count;
      auto & rs = regionSums[labels[static_cast<size_t>(v)]];
      rs.first += dist;
      ++rs.second;
      const size_t t = static_cast<size_t>(ids[static_cast<size_t>(v)]);
      acc.ErrorSum[t] += dist;
      ++acc.Count[t];
      if (p.PredictedStd.size() == nt)
      {
        const double en = std::abs(normals.row(v).dot(e.transpose()));
        within += en <= 2.0 * p.PredictedStd[v] ? 1 : 0;
        acc.StdSum[t] += p.PredictedStd[v];
        ++acc.StdCount[t];
      }
    }
    std::vector<std::string> row{ samples->GetSubjectNames()[static_cast<size_t>(j)],
                                  CSVTable::Format(count ? sum / static_cast<double>(count) : std::nan("")),
                                  CSVTable::Format(mx) };
    if (acc.Regions.size() > 1)
    {
      for (const int r : acc.Regions)
      {
        const auto it = regionSums.find(r);
        row.push_back(CSVTable::Format(it == regionSums.end() || it->second.second == 0
                                         ? std::nan("")
                                         : it->second.first / static_cast<double>(it->second.second)));
      }
    }
    const bool hasStd = p.PredictedStd.size() == nt;
    row.push_back(hasStd && count ? CSVTable::Format(static_cast<double>(within) / static_cast<double>(count)) : "");
    row.push_back(hasStd ? CSVTable::Format(p.PredictedStd.mean()) : "");
    row.push_back(CSVTable::Format(p.MahalanobisDistance));
    row.push_back(p.OutsideModel ? "1" : "0");
    row.push_back(CSVTable::Format(reconstructor->GetSelectedNoiseVariance()));
    table.AddRow(row);
  }
}

FacePredictionEvaluation
Finish(const ShapeRepresenter & rep, const std::string & targetName, const FaceAccumulator & acc, CSVTable table)
{
  FacePredictionEvaluation out;
  out.PerSubject = std::move(table);
  // Summary: means of the numeric columns.
  std::vector<std::string> columns(out.PerSubject.GetColumns().begin() + 1, out.PerSubject.GetColumns().end());
  columns.insert(columns.begin(), "subjects");
  out.Summary = CSVTable(columns);
  std::vector<std::string> summary{ std::to_string(out.PerSubject.GetNumberOfRows()) };
  for (size_t c = 1; c < out.PerSubject.GetColumns().size(); ++c)
  {
    double sum = 0.0;
    size_t count = 0;
    for (size_t r = 0; r < out.PerSubject.GetNumberOfRows(); ++r)
    {
      const std::string & cell = out.PerSubject.GetRow(r)[c];
      if (!cell.empty() && cell != "nan")
      {
        sum += std::stod(cell);
        ++count;
      }
    }
    summary.push_back(count ? CSVTable::Format(sum / static_cast<double>(count)) : "");
  }
  out.Summary.AddRow(summary);
  // Error mesh on the full template of the target segment.
  const unsigned target = rep.RequireSegment(targetName);
  auto           mesh = TriangleMesh::New();
  mesh->DeepCopy(rep.GetSegmentMesh(target));
  const auto                  ids = TemplateIds(rep, target);
  TriangleMesh::DataArrayType err(mesh->GetNumberOfPoints(), 1), sd(mesh->GetNumberOfPoints(), 1);
  bool                        anyStd = false;
  for (IndexType v = 0; v < mesh->GetNumberOfPoints(); ++v)
  {
    const size_t t = static_cast<size_t>(ids[static_cast<size_t>(v)]);
    const bool   inRange = t < acc.Count.size();
    err(v, 0) = inRange && acc.Count[t] ? acc.ErrorSum[t] / static_cast<double>(acc.Count[t]) : 0.0;
    sd(v, 0) = inRange && acc.StdCount[t] ? acc.StdSum[t] / static_cast<double>(acc.StdCount[t]) : 0.0;
    anyStd = anyStd || (inRange && acc.StdCount[t] > 0);
  }
  mesh->SetPointData("MeanError", err);
  if (anyStd)
  {
    mesh->SetPointData("MeanPredictedStd", sd);
  }
  out.ErrorMesh = mesh;
  return out;
}
} // namespace

ShapeSampleSet::Pointer
MapSamplesToRepresenter(const ShapeSampleSet & samples, const ShapeRepresenter * target)
{
  const ShapeRepresenter * source = samples.GetRepresenter();
  if (target == nullptr || source == nullptr)
  {
    cfThrowMacro("map samples: a representer is missing");
  }
  auto out = ShapeSampleSet::New();
  if (source == target || source->IsEquivalentTo(*target))
  {
    out->DeepCopy(&samples);
    out->SetRepresenter(target);
    out->SetData(samples.GetData(), samples.GetValidity(), samples.GetSubjectNames());
    return out;
  }
  const IndexType n = samples.GetNumberOfSubjects();
  // source row (point) of every target point, -1 when absent
  std::vector<IndexType> from(static_cast<size_t>(target->GetNumberOfPoints()), -1);
  for (unsigned s = 0; s < target->GetNumberOfSegments(); ++s)
  {
    const int ss = source->GetSegmentIndex(target->GetSegmentName(s));
    if (ss < 0)
    {
      continue;
    }
    const auto                     sourceIds = TemplateIds(*source, static_cast<unsigned>(ss));
    std::map<IndexType, IndexType> local;
    for (size_t i = 0; i < sourceIds.size(); ++i)
    {
      local[sourceIds[i]] = static_cast<IndexType>(i);
    }
    const auto targetIds = TemplateIds(*target, s);
    for (size_t i = 0; i < targetIds.size(); ++i)
    {
      const auto it = local.find(targetIds[i]);
      if (it != local.end())
      {
        from[static_cast<size_t>(target->GetSegmentPointOffset(s) + static_cast<IndexType>(i))] =
          source->GetSegmentPointOffset(static_cast<unsigned>(ss)) + it->second;
      }
    }
  }
  Eigen::MatrixXd                    X = Eigen::MatrixXd::Zero(target->GetDimension(), n);
  ShapeSampleSet::ValidityMatrixType V =
    ShapeSampleSet::ValidityMatrixType::Constant(target->GetNumberOfPoints(), n, false);
  const auto Xs = samples.GetData();
  const auto Vs = samples.GetValidity();
  for (IndexType j = 0; j < n; ++j)
  {
    for (size_t i = 0; i < from.size(); ++i)
    {
      if (from[i] >= 0 && Vs(from[i], j))
      {
        X.col(j).segment<3>(3 * static_cast<IndexType>(i)) = Xs.col(j).segment<3>(3 * from[i]);
        V(static_cast<IndexType>(i), j) = true;
      }
    }
  }
  out->SetRepresenter(target);
  out->SetData(std::move(X), std::move(V), samples.GetSubjectNames());
  return out;
}

CSVTable
ComputeCompactness(const ShapeModel & model)
{
  CSVTable     table({ "modes", "variance", "cumulative_fraction" });
  const auto & var = model.GetVariance();
  const double total = var.sum() + model.GetNoiseVariance() * static_cast<double>(model.GetDimension());
  double       cumulative = 0.0;
  for (Eigen::Index j = 0; j < var.size(); ++j)
  {
    cumulative += var[j] + model.GetNoiseVariance();
    table.AddRow(
      { std::to_string(j + 1), CSVTable::Format(var[j]), CSVTable::Format(total > 0 ? cumulative / total : 0.0) });
  }
  return table;
}

CSVTable
ComputeReconstructionErrorVersusModes(const ShapeModel & model, const ShapeSampleSet & samplesIn,
                                      const std::string & segment, unsigned maximumModes)
{
  const auto                           samples = MapSamplesToRepresenter(samplesIn, model.GetRepresenter());
  const ShapeRepresenter::ValidityType mask = SegmentMask(*model.GetRepresenter(), segment);
  const IndexType                      K =
    (maximumModes == 0 || maximumModes > model.GetNumberOfModes()) ? model.GetNumberOfModes() : maximumModes;
  CSVTable table({ "modes", "mean_error_mm", "max_error_mm" });
  for (IndexType k = 0; k <= K; ++k)
  {
    std::vector<double> means;
    double              mx = 0.0;
    for (IndexType j = 0; j < samples->GetNumberOfSubjects(); ++j)
    {
      const Eigen::VectorXd                x = samples->GetData().col(j);
      const ShapeRepresenter::ValidityType valid = samples->GetValidity().col(j);
      const Eigen::VectorXd                s =
        k == 0 ? model.GetMean() : model.DrawSample(model.ComputeCoefficientsForPartialShape(x, valid, k, 0.0));
      const auto mm = MeanMaxDistance(s, x, ShapeRepresenter::ValidityType(mask && valid));
      if (!std::isnan(mm.first))
      {
        means.push_back(mm.first);
        mx = std::max(mx, mm.second);
      }
    }
    table.AddRow({ std::to_string(k), CSVTable::Format(MeanSD(means).first), CSVTable::Format(mx) });
  }
  return table;
}

CSVTable
ComputeGeneralization(const ShapeSampleSet & samples, PCAShapeModelEstimator * estimator, const std::string & segment,
                      unsigned maximumModes, const ShapeRepresenter::ValidityType & evaluationMask)
{
  const IndexType n = samples.GetNumberOfSubjects();
  if (n < 4)
  {
    cfThrowMacro("generalisation: " << n << " subjects; at least 4 are needed (3 to build each model)");
  }
  if (evaluationMask.size() > 0 && evaluationMask.size() != samples.GetRepresenter()->GetNumberOfPoints())
  {
    cfThrowMacro("generalisation: the evaluation mask has " << evaluationMask.size() << " points, the samples "
                                                            << samples.GetRepresenter()->GetNumberOfPoints());
  }
  std::map<IndexType, std::vector<double>> errors;
  std::vector<double>                      coverage;
  IndexType                                K = 0;
  for (IndexType i = 0; i < n; ++i)
  {
    const auto      model = estimator->Estimate(*samples.CreateLeaveOneOut(i));
    const IndexType Ki =
      (maximumModes == 0 || maximumModes > model->GetNumberOfModes()) ? model->GetNumberOfModes() : maximumModes;
    K = i == 0 ? Ki : std::min(K, Ki);
    const auto                           subject = samples.CreateSubset({ i });
    const auto                           left = MapSamplesToRepresenter(*subject, model->GetRepresenter());
    const Eigen::VectorXd                x = left->GetData().col(0);
    const ShapeRepresenter::ValidityType valid = left->GetValidity().col(0);
    // The subject's own valid points of the segment (and of the evaluation mask), in its representer.
    ShapeRepresenter::ValidityType ownMask =
      SegmentMask(*samples.GetRepresenter(), segment) && samples.GetValidity().col(i);
    ShapeRepresenter::ValidityType mask = SegmentMask(*model->GetRepresenter(), segment) && valid;
    if (evaluationMask.size() > 0)
    {
      ownMask = ownMask && evaluationMask;
      // The mask carried onto the model's points as the validity of a copy of the subject.
      ShapeSampleSet::ValidityMatrixType V(ownMask.size(), 1);
      V.col(0) = ownMask;
      subject->SetData(subject->GetData(), V, subject->GetSubjectNames());
      mask = mask && MapSamplesToRepresenter(*subject, model->GetRepresenter())->GetValidity().col(0);
    }
    if (ownMask.count() > 0) // subjects with nothing to evaluate (e.g. a partial scan's vault) do not count
    {
      coverage.push_back(static_cast<double>(mask.count()) / static_cast<double>(ownMask.count()));
    }
    for (IndexType k = 1; k <= Ki; ++k)
    {
      const Eigen::VectorXd s = model->DrawSample(model->ComputeCoefficientsForPartialShape(x, valid, k, 0.0));
      const auto            mm = MeanMaxDistance(s, x, mask);
      if (!std::isnan(mm.first))
      {
        errors[k].push_back(mm.first);
      }
    }
  }
  CSVTable   table({ "modes", "mean_error_mm", "sd_error_mm", "coverage" });
  const auto cov = MeanSD(coverage).first;
  for (IndexType k = 1; k <= K; ++k)
  {
    const auto ms = MeanSD(errors[k]);
    table.AddRow({ std::to_string(k), CSVTable::Format(ms.first), CSVTable::Format(ms.second), CSVTable::Format(cov) });
  }
  return table;
}

CSVTable
ComputeSpecificity(const ShapeModel & model, const ShapeSampleSet & samplesIn, const std::string & segment,
                   unsigned maximumModes, unsigned numberOfSamples, unsigned seed)
{
  const auto                           samples = MapSamplesToRepresenter(samplesIn, model.GetRepresenter());
  const ShapeRepresenter::ValidityType mask = SegmentMask(*model.GetRepresenter(), segment);
  const IndexType                      K =
    (maximumModes == 0 || maximumModes > model.GetNumberOfModes()) ? model.GetNumberOfModes() : maximumModes;
  CSVTable table({ "modes", "mean_error_mm", "sd_error_mm" });
  for (IndexType k = 1; k <= K; ++k)
  {
    std::mt19937_64     generator(seed);
    std::vector<double> best;
    for (unsigned s = 0; s < numberOfSamples; ++s)
    {
      const Eigen::VectorXd y = model.DrawRandomSample(generator, k, false);
      double                closest = std::numeric_limits<double>::infinity();
      for (IndexType j = 0; j < samples->GetNumberOfSubjects(); ++j)
      {
        const ShapeRepresenter::ValidityType valid = samples->GetValidity().col(j);
        const auto mm = MeanMaxDistance(y, samples->GetData().col(j), ShapeRepresenter::ValidityType(mask && valid));
        if (!std::isnan(mm.first))
        {
          closest = std::min(closest, mm.first);
        }
      }
      best.push_back(closest);
    }
    const auto ms = MeanSD(best);
    table.AddRow({ std::to_string(k), CSVTable::Format(ms.first), CSVTable::Format(ms.second) });
  }
  return table;
}

FacePredictionEvaluation
EvaluateFacePrediction(const ShapeModel & model, const ShapeSampleSet & samples,
                       FaceFromSkullReconstructor * reconstructor)
{
  if (reconstructor == nullptr)
  {
    cfThrowMacro("face prediction evaluation: no reconstructor");
  }
  FaceAccumulator acc;
  CSVTable        table;
  EvaluateInto(model, samples, reconstructor, acc, table);
  return Finish(*model.GetRepresenter(), reconstructor->GetTargetSegment(), acc, std::move(table));
}

FacePredictionEvaluation
EvaluateLeaveOneOutFacePrediction(const ShapeSampleSet & samples, PCAShapeModelEstimator * estimator,
                                  FaceFromSkullReconstructor * reconstructor, unsigned calibrationFolds)
{
  return EvaluateLeaveOneOutFacePrediction(samples, {}, { {} }, estimator, reconstructor, calibrationFolds).front();
}

std::vector<FacePredictionEvaluation>
EvaluateLeaveOneOutFacePrediction(const ShapeSampleSet & samples, const std::vector<FaceCovariateValues> & covariates,
                                  const std::vector<std::vector<std::string>> & covariateSets,
                                  PCAShapeModelEstimator * estimator, FaceFromSkullReconstructor * reconstructor,
                                  unsigned calibrationFolds, const FaceCovariateDesign & covariateDesign)
{
  if (reconstructor == nullptr || estimator == nullptr)
  {
    cfThrowMacro("face prediction evaluation: no estimator or reconstructor");
  }
  const IndexType n = samples.GetNumberOfSubjects();
  if (n < 4)
  {
    cfThrowMacro("leave-one-out face prediction: " << n << " subjects; at least 4 are needed");
  }
  const bool withCovariates =
    std::any_of(covariateSets.begin(), covariateSets.end(), [](const auto & set) { return !set.empty(); });
  if (covariateSets.empty() || (withCovariates && static_cast<IndexType>(covariates.size()) != n))
  {
    cfThrowMacro("leave-one-out face prediction: " << covariates.size() << " subjects' covariates for " << n
                                                   << " subjects, " << covariateSets.size() << " covariate sets");
  }
  const size_t                 ns = covariateSets.size();
  std::vector<FaceAccumulator> acc(ns);
  std::vector<CSVTable>        table(ns);
  const ShapeRepresenter *     full = samples.GetRepresenter();
  const unsigned               target = full->RequireSegment(reconstructor->GetTargetSegment());
  if (!full->GetSegmentTemplatePointIds(target).empty())
  {
    cfThrowMacro("leave-one-out face prediction: the samples' target segment must be at template resolution");
  }
  for (IndexType i = 0; i < n; ++i)
  {
    const auto                        others = samples.CreateLeaveOneOut(i);
    const auto                        model = estimator->Estimate(*others);
    std::vector<FaceCovariateValues>  othersCovariates;
    std::optional<FaceCovariateModel> covariateModel;
    if (withCovariates)
    {
      for (IndexType j = 0; j < n; ++j)
      {
        if (j != i)
        {
          othersCovariates.push_back(covariates[static_cast<size_t>(j)]);
        }
      }
      covariateModel = FaceCovariateModel::Estimate(*model, othersCovariates, covariateDesign);
    }
    std::vector<FacePredictionCalibration> calibrations;
    if (calibrationFolds > 0)
    {
      auto calibrator = FacePredictionCalibrator::New();
      calibrator->SetSamples(others);
      calibrator->SetModelBuilder([estimator](const ShapeSampleSet * s) { return estimator->Estimate(*s); });
      calibrator->SetNumberOfFolds(calibrationFolds);
      calibrator->SetKnownSegments(reconstructor->GetKnownSegments());
      calibrator->SetTargetSegment(reconstructor->GetTargetSegment());
      calibrator->SetNumberOfModes(reconstructor->GetNumberOfModes());
      calibrator->SetSkullWarp(reconstructor->GetSkullWarp());
      if (withCovariates)
      {
        calibrator->SetSubjectCovariates(othersCovariates);
        calibrator->SetCovariateSubsets(covariateSets);
        calibrator->SetCovariateDesign(covariateDesign);
      }
      calibrator->Compute();
      calibrations = calibrator->GetCalibrationsFor(model);
      if (withCovariates && covariateDesign.ChooseNoiseVariance)
      {
        covariateModel =
          FaceCovariateModel::Estimate(*model, othersCovariates, calibrator->GetCalibratedCovariateDesign());
      }
    }
    reconstructor->SetCalibrations(calibrations);
    reconstructor->SetCovariateModel(covariateModel);
    for (size_t set = 0; set < ns; ++set)
    {
      // The subject's covariates of the set that the left-out model has (as a user would give them).
      std::vector<std::string> given;
      for (const auto & name : covariateSets[set])
      {
        if (covariateModel && covariateModel->Has(name))
        {
          given.push_back(name);
        }
      }
      reconstructor->SetCovariates(given.empty() ? FaceCovariateValues()
                                                 : covariates[static_cast<size_t>(i)].Restricted(given));
      EvaluateInto(*model, *samples.CreateSubset({ i }), reconstructor, acc[set], table[set]);
    }
  }
  reconstructor->SetCovariates(FaceCovariateValues());
  std::vector<FacePredictionEvaluation> out;
  for (size_t set = 0; set < ns; ++set)
  {
    out.push_back(Finish(*full, reconstructor->GetTargetSegment(), acc[set], std::move(table[set])));
  }
  return out;
}

std::vector<std::vector<std::string>>
EvaluatedCovariateSets(const std::vector<std::string> & available)
{
  std::vector<std::vector<std::string>> sets{ {} };
  std::vector<std::string>              ordered;
  for (unsigned c = 0; c < NumberOfFaceCovariates; ++c)
  {
    const std::string name = FaceCovariateName(static_cast<FaceCovariate>(c));
    if (std::find(available.begin(), available.end(), name) != available.end())
    {
      ordered.push_back(name);
      sets.push_back({ name });
    }
  }
  if (ordered.size() > 1)
  {
    sets.push_back(ordered);
  }
  return sets;
}

CSVTable
CovariateEvaluationTable(const std::vector<std::vector<std::string>> & sets,
                         const std::vector<FacePredictionEvaluation> & evaluations)
{
  if (sets.empty() || sets.size() != evaluations.size() || !sets.front().empty())
  {
    cfThrowMacro("covariate evaluation table: " << sets.size() << " sets for " << evaluations.size()
                                                << " evaluations (the first set must be the skull alone)");
  }
  const CSVTable &         first = evaluations.front().Summary;
  std::vector<std::string> columns{ "given" };
  columns.insert(columns.end(), first.GetColumns().begin(), first.GetColumns().end());
  columns.insert(columns.begin() + 3, "change_vs_skull_only");
  CSVTable     table(columns);
  const double base = first.GetNumber(0, "mean_error_mm");
  for (size_t i = 0; i < sets.size(); ++i)
  {
    std::string given;
    for (const auto & name : sets[i])
    {
      given += (given.empty() ? "" : "+") + name;
    }
    const CSVTable &         summary = evaluations[i].Summary;
    std::vector<std::string> row{ given.empty() ? "skull only" : given };
    row.insert(row.end(), summary.GetRow(0).begin(), summary.GetRow(0).end());
    row.insert(row.begin() + 3, CSVTable::Format(summary.GetNumber(0, "mean_error_mm") / base - 1.0));
    table.AddRow(row);
  }
  return table;
}
} // namespace cf
