#include "cfFacePredictionCalibrator.h"

#include "cfFaceFromSkullReconstructor.h"
#include "cfMacro.h"
#include "cfMeshMeasures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

namespace cf
{
FacePredictionCalibrator::FacePredictionCalibrator()
{
  m_Candidates.push_back(0.0);
  for (int e = -4; e <= 7; ++e)
  {
    m_Candidates.push_back(std::pow(10.0, e / 2.0));
  }
}

void
FacePredictionCalibrator::SetSamples(const ShapeSampleSet * samples)
{
  m_Samples = samples;
  m_Computed = false;
  this->Modified();
}

void
FacePredictionCalibrator::SetModelBuilder(ModelBuilderType builder)
{
  m_ModelBuilder = std::move(builder);
  m_Computed = false;
  this->Modified();
}

void
FacePredictionCalibrator::SetTargetSegment(const std::string & segment)
{
  m_TargetSegment = segment;
  m_Computed = false;
  this->Modified();
}

void
FacePredictionCalibrator::SetKnownSegments(const std::vector<std::string> & segments)
{
  m_KnownSegments = segments;
  m_Computed = false;
  this->Modified();
}

void
FacePredictionCalibrator::SetCandidates(const std::vector<double> & candidates)
{
  if (candidates.empty())
  {
    cfThrowMacro("prediction calibration: no candidate noise variance");
  }
  for (const double c : candidates)
  {
    if (!(std::isfinite(c) && c >= 0.0))
    {
      cfThrowMacro("prediction calibration: candidate noise variance " << c << " must be finite and ≥ 0");
    }
  }
  m_Candidates = candidates;
  m_Computed = false;
  this->Modified();
}

unsigned
FacePredictionCalibrator::FeasibleNumberOfFolds(unsigned requested, unsigned subjects)
{
  const unsigned k = std::min(requested, subjects);
  return (requested < 2 || k < 2 || subjects - (subjects + k - 1) / k < 3) ? 0u : k;
}

void
FacePredictionCalibrator::SetSubjectCovariates(const std::vector<FaceCovariateValues> & covariates)
{
  m_SubjectCovariates = covariates;
  m_Computed = false;
  this->Modified();
}

void
FacePredictionCalibrator::SetCovariateDesign(const FaceCovariateDesign & design)
{
  if (design.NoiseVariance != m_CovariateDesign.NoiseVariance || design.Degree != m_CovariateDesign.Degree ||
      design.ChooseNoiseVariance != m_CovariateDesign.ChooseNoiseVariance)
  {
    m_CovariateDesign = design;
    m_Computed = false;
    this->Modified();
  }
}

void
FacePredictionCalibrator::SetCovariateSubsets(const std::vector<std::vector<std::string>> & subsets)
{
  if (subsets.empty())
  {
    cfThrowMacro("prediction calibration: no covariate set (the skull alone is the empty set)");
  }
  for (const auto & subset : subsets)
  {
    for (const auto & name : subset)
    {
      FaceCovariateFromName(name);
    }
  }
  m_CovariateSubsets = subsets;
  m_Computed = false;
  this->Modified();
}

void
FacePredictionCalibrator::Compute()
{
  if (m_Samples.IsNull() || m_Samples->GetRepresenter() == nullptr)
  {
    cfThrowMacro("prediction calibration: no samples");
  }
  if (!m_ModelBuilder)
  {
    cfThrowMacro("prediction calibration: no model builder");
  }
  m_Samples->GetRepresenter()->RequireTriangleCells("prediction calibration: the cohort");
  this->InvokeEvent(itk::StartEvent());
  this->UpdateProgress(0.0f);
  const ShapeSampleSet &   samples = *m_Samples;
  const ShapeRepresenter * rep = samples.GetRepresenter();
  const auto               n = static_cast<unsigned>(samples.GetNumberOfSubjects());
  const unsigned           k = m_NumberOfFolds;
  if (FeasibleNumberOfFolds(k, n) != k)
  {
    cfThrowMacro("prediction calibration: " << k << "-fold cross-validation of " << n
                                            << " subjects needs k ≥ 2 and at least 3 training subjects per fold");
  }
  const bool withCovariates =
    std::any_of(m_CovariateSubsets.begin(), m_CovariateSubsets.end(), [](const auto & s) { return !s.empty(); });
  if (withCovariates && m_SubjectCovariates.size() != n)
  {
    cfThrowMacro("prediction calibration: covariates of " << m_SubjectCovariates.size() << " subjects for " << n
                                                          << " subjects");
  }
  const unsigned                 target = rep->RequireSegment(m_TargetSegment);
  const std::vector<std::string> known = rep->GetKnownSegmentNames(m_KnownSegments, m_TargetSegment);
  // Template point id → point of the samples' target segment.
  const auto &                      sampleIds = rep->GetSegmentTemplatePointIds(target);
  const ShapeRepresenter::IndexType t0 = rep->GetSegmentPointOffset(target);
  std::unordered_map<ShapeRepresenter::IndexType, ShapeRepresenter::IndexType> sampleOfTemplate;
  for (size_t j = 0; j < sampleIds.size(); ++j)
  {
    sampleOfTemplate[sampleIds[j]] = static_cast<ShapeRepresenter::IndexType>(j);
  }
  const auto data = samples.GetData();
  const auto validity = samples.GetValidity();

  const size_t                     nc = m_Candidates.size();
  const size_t                     ns = m_CovariateSubsets.size();
  std::vector<std::vector<double>> sumError(ns, std::vector<double>(nc, 0.0));
  double                           count = 0.0;
  struct HeldOut
  {
    unsigned                     Subject;
    std::vector<Eigen::Index>    ModelPoint, SamplePoint; // pairs of the fold model's face and the sample's
    TriangleMesh::PointArrayType Normals;
  };
  std::vector<ShapeModel::Pointer>               models(k);
  std::vector<std::optional<FaceCovariateModel>> covariateModels(k);
  std::vector<std::vector<HeldOut>>              heldOut(k);
  auto                                           reconstructor = FaceFromSkullReconstructor::New();
  reconstructor->SetKnownSegments(known);
  reconstructor->SetTargetSegment(m_TargetSegment);
  reconstructor->SetMethod(FaceFromSkullReconstructor::MethodType::Posterior);
  reconstructor->SetNoiseVarianceSelection(FaceFromSkullReconstructor::NoiseVarianceSelectionType::Fixed);
  reconstructor->SetCalibrateUncertainty(false);
  reconstructor->SetNumberOfModes(m_NumberOfModes);
  reconstructor->SetSkullWarp(m_SkullWarp);

  // A held-out subject is given the covariates of the set that it has and that its fold's model has (a fold's
  // training subjects may be too few for one).
  auto setSubject = [&](unsigned fold, unsigned subject, size_t subset) {
    const auto meshes = samples.GetSubjectMeshes(subject);
    for (const auto & s : known)
    {
      reconstructor->SetSegmentInput(s, meshes[rep->RequireSegment(s)]);
    }
    std::vector<std::string> given;
    for (const auto & name : m_CovariateSubsets[subset])
    {
      if (covariateModels[fold] && covariateModels[fold]->Has(name))
      {
        given.push_back(name);
      }
    }
    reconstructor->SetCovariates(given.empty() ? FaceCovariateValues()
                                               : m_SubjectCovariates[subject].Restricted(given));
  };
  auto truthPoint = [&](const HeldOut & h, Eigen::Index j) -> Eigen::Vector3d {
    return data.col(h.Subject).segment<3>(3 * (t0 + j));
  };
  auto setFold = [&](unsigned f) {
    reconstructor->SetModel(models[f]);
    reconstructor->SetCovariateModel(covariateModels[f]);
  };

  // The fold models and their held-out subjects; with covariates, the fold's covariate model for every candidate ν
  // (one unless it is to be chosen).
  const std::vector<double>                    nuCandidates = withCovariates && m_CovariateDesign.ChooseNoiseVariance
                                                                ? FaceCovariateDesign::NoiseVarianceCandidates()
                                                                : std::vector<double>{ m_CovariateDesign.NoiseVariance };
  std::vector<std::vector<FaceCovariateModel>> nuCovariateModels(k);
  for (unsigned f = 0; f < k; ++f)
  {
    std::vector<ShapeSampleSet::IndexType> train;
    std::vector<FaceCovariateValues>       trainCovariates;
    for (unsigned i = 0; i < n; ++i)
    {
      if (i % k != f)
      {
        train.push_back(i);
        if (withCovariates)
        {
          trainCovariates.push_back(m_SubjectCovariates[i]);
        }
      }
    }
    models[f] = m_ModelBuilder(samples.CreateSubset(train));
    if (models[f].IsNull() || models[f]->GetRepresenter() == nullptr)
    {
      cfThrowMacro("prediction calibration: the model builder gave no model for fold " << f);
    }
    if (withCovariates)
    {
      for (const double nu : nuCandidates)
      {
        FaceCovariateDesign design = m_CovariateDesign;
        design.NoiseVariance = nu;
        nuCovariateModels[f].push_back(FaceCovariateModel::Estimate(*models[f], trainCovariates, design));
      }
      covariateModels[f] = nuCovariateModels[f].front();
    }
    const ShapeRepresenter * foldRep = models[f]->GetRepresenter();
    const auto &             foldIds = foldRep->GetSegmentTemplatePointIds(foldRep->RequireSegment(m_TargetSegment));
    const Eigen::Index       nf = foldRep->GetSegmentNumberOfPoints(foldRep->RequireSegment(m_TargetSegment));
    for (unsigned i = f; i < n; i += k)
    {
      HeldOut h;
      h.Subject = i;
      h.Normals = ComputeVertexNormals(*samples.GetSubjectMeshes(i)[target]);
      for (Eigen::Index p = 0; p < nf; ++p)
      {
        const ShapeRepresenter::IndexType tid = foldIds.empty() ? p : foldIds[static_cast<size_t>(p)];
        Eigen::Index                      j = tid;
        if (!sampleIds.empty())
        {
          const auto it = sampleOfTemplate.find(tid);
          if (it == sampleOfTemplate.end())
          {
            continue;
          }
          j = it->second;
        }
        if (validity.size() > 0 && !validity(t0 + j, i))
        {
          continue;
        }
        h.ModelPoint.push_back(p);
        h.SamplePoint.push_back(j);
      }
      count += static_cast<double>(h.ModelPoint.size());
      heldOut[f].push_back(std::move(h));
    }
  }

  if (count == 0.0)
  {
    cfThrowMacro("prediction calibration: no valid " << m_TargetSegment << " point in any held-out subject");
  }

  // The error of every candidate σ² of one covariate set over the held-out subjects of fold f, added to `sum`.
  reconstructor->SetComputeUncertainty(false);
  auto addErrors = [&](unsigned f, size_t subset, std::vector<double> & sum) {
    setFold(f);
    for (const auto & h : heldOut[f])
    {
      setSubject(f, h.Subject, subset);
      for (size_t c = 0; c < nc; ++c)
      {
        reconstructor->SetNoiseVariance(m_Candidates[c]);
        reconstructor->Update();
        const auto & out = reconstructor->GetOutput()->GetPoints();
        for (size_t q = 0; q < h.ModelPoint.size(); ++q)
        {
          sum[c] += (out.row(h.ModelPoint[q]).transpose() - truthPoint(h, h.SamplePoint[q])).norm();
        }
      }
    }
  };

  // ν: the candidate whose best σ² predicts the held-out faces best given every covariate of the largest set.
  m_NoiseVarianceCandidateErrors.clear();
  size_t bestNu = 0;
  if (nuCandidates.size() > 1)
  {
    const size_t largest =
      static_cast<size_t>(std::max_element(m_CovariateSubsets.begin(),
                                           m_CovariateSubsets.end(),
                                           [](const auto & a, const auto & b) { return a.size() < b.size(); }) -
                          m_CovariateSubsets.begin());
    for (size_t v = 0; v < nuCandidates.size(); ++v)
    {
      std::vector<double> sum(nc, 0.0);
      for (unsigned f = 0; f < k; ++f)
      {
        covariateModels[f] = nuCovariateModels[f][v];
        addErrors(f, largest, sum);
      }
      m_NoiseVarianceCandidateErrors.push_back(*std::min_element(sum.begin(), sum.end()) / count);
      if (m_NoiseVarianceCandidateErrors[v] < m_NoiseVarianceCandidateErrors[bestNu] * (1.0 - 1e-12))
      {
        bestNu = v;
      }
      this->UpdateProgress(static_cast<float>(0.4 * (v + 1) / nuCandidates.size()));
    }
  }
  m_CalibratedCovariateDesign = m_CovariateDesign;
  m_CalibratedCovariateDesign.NoiseVariance = nuCandidates[bestNu];
  for (unsigned f = 0; f < k; ++f)
  {
    if (withCovariates)
    {
      covariateModels[f] = nuCovariateModels[f][bestNu];
    }
    nuCovariateModels[f].clear();
  }

  // Set by set: the subjects of one set share the conditional model's modes and so the reconstructor's
  // factorisations.
  const float searched = nuCandidates.size() > 1 ? 0.4f : 0.0f;
  for (unsigned f = 0; f < k; ++f)
  {
    for (size_t subset = 0; subset < ns; ++subset)
    {
      addErrors(f, subset, sumError[subset]);
    }
    this->UpdateProgress(searched + static_cast<float>((0.8 - searched) * (f + 1) / k));
  }
  std::vector<size_t> best(ns, 0);
  for (size_t subset = 0; subset < ns; ++subset)
  {
    for (size_t c = 1; c < nc; ++c)
    {
      if (sumError[subset][c] < sumError[subset][best[subset]] * (1.0 - 1e-12))
      {
        best[subset] = c;
      }
    }
  }
  // The uncertainty scale at the chosen σ², along the held-out faces' normals.
  std::vector<std::vector<double>> normalError(ns), predictedStd(ns);
  for (unsigned f = 0; f < k; ++f)
  {
    setFold(f);
    reconstructor->SetComputeUncertainty(true);
    for (size_t subset = 0; subset < ns; ++subset)
    {
      for (const auto & h : heldOut[f])
      {
        setSubject(f, h.Subject, subset);
        reconstructor->SetNoiseVariance(m_Candidates[best[subset]]);
        reconstructor->Update();
        const TriangleMesh * out = reconstructor->GetOutput();
        const auto &         sd = out->GetPointData(FaceFromSkullReconstructor::PredictedStdArrayName);
        for (size_t q = 0; q < h.ModelPoint.size(); ++q)
        {
          const Eigen::Vector3d nv = h.Normals.row(h.SamplePoint[q]).transpose().normalized();
          const Eigen::Vector3d e = out->GetPoints().row(h.ModelPoint[q]).transpose() - truthPoint(h, h.SamplePoint[q]);
          normalError[subset].push_back(e.dot(nv));
          predictedStd[subset].push_back(sd(h.ModelPoint[q], 0));
        }
      }
    }
    models[f] = nullptr;
  }
  m_Calibrations.clear();
  m_SubsetCandidateMeanErrors.assign(ns, std::vector<double>(nc, 0.0));
  for (size_t subset = 0; subset < ns; ++subset)
  {
    double sumSquaredNormal = 0.0, sumPredictedVariance = 0.0;
    for (size_t q = 0; q < normalError[subset].size(); ++q)
    {
      sumSquaredNormal += normalError[subset][q] * normalError[subset][q];
      sumPredictedVariance += predictedStd[subset][q] * predictedStd[subset][q];
    }
    const double scale = sumPredictedVariance > 0.0 ? sumSquaredNormal / sumPredictedVariance : 1.0;
    double       within = 0.0;
    for (size_t q = 0; q < normalError[subset].size(); ++q)
    {
      within += std::abs(normalError[subset][q]) <= 2.0 * std::sqrt(scale) * predictedStd[subset][q] ? 1.0 : 0.0;
    }
    auto & errors = m_SubsetCandidateMeanErrors[subset];
    for (size_t c = 0; c < nc; ++c)
    {
      errors[c] = sumError[subset][c] / count;
    }
    FacePredictionCalibration calibration;
    calibration.TargetSegment = m_TargetSegment;
    calibration.KnownSegments = known;
    calibration.KnownCovariates = m_CovariateSubsets[subset];
    calibration.NoiseVariance = m_Candidates[best[subset]];
    calibration.UncertaintyScale = scale > 0.0 && std::isfinite(scale) ? scale : 1.0;
    calibration.NumberOfFolds = k;
    calibration.SkullWarp = m_SkullWarp.Enabled ? m_SkullWarp : SkullWarpSettings::Disabled();
    calibration.MeanError = errors[best[subset]];
    double leastSquares = std::numeric_limits<double>::quiet_NaN();
    for (size_t c = 0; c < nc; ++c)
    {
      if (m_Candidates[c] == 0.0)
      {
        leastSquares = errors[c];
      }
    }
    calibration.LeastSquaresMeanError = std::isfinite(leastSquares) ? leastSquares : 0.0;
    calibration.FractionWithin2Sd =
      normalError[subset].empty() ? 0.0 : within / static_cast<double>(normalError[subset].size());
    m_Calibrations.push_back(calibration);
  }
  m_Calibration = m_Calibrations.front();
  m_CandidateMeanErrors = m_SubsetCandidateMeanErrors.front();
  m_Computed = true;
  this->UpdateProgress(1.0f);
  this->InvokeEvent(itk::EndEvent());
}

std::vector<FacePredictionCalibration>
FacePredictionCalibrator::GetCalibrationsFor(const ShapeModel * model) const
{
  std::vector<FacePredictionCalibration> out;
  const FacePredictionCalibration        first = this->GetCalibrationFor(model);
  for (auto c : m_Calibrations)
  {
    c.NumberOfModes = first.NumberOfModes;
    c.Validate(*model);
    out.push_back(c);
  }
  return out;
}

FacePredictionCalibration
FacePredictionCalibrator::GetCalibrationFor(const ShapeModel * model) const
{
  if (!m_Computed)
  {
    cfThrowMacro("prediction calibration: Compute() has not run");
  }
  if (model == nullptr)
  {
    cfThrowMacro("prediction calibration: no model");
  }
  FacePredictionCalibration c = m_Calibration;
  const auto                m = model->GetNumberOfModes();
  c.NumberOfModes = (m_NumberOfModes == 0 || m_NumberOfModes > m) ? m : m_NumberOfModes;
  c.Validate(*model);
  return c;
}

void
FacePredictionCalibrator::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfFolds: " << m_NumberOfFolds << '\n';
  os << indent << "NumberOfModes: " << m_NumberOfModes << '\n';
  os << indent << "TargetSegment: " << m_TargetSegment << '\n';
  os << indent << "Candidates: " << m_Candidates.size() << '\n';
  os << indent << "SkullWarp: " << m_SkullWarp << '\n';
  if (m_Computed)
  {
    os << indent << "NoiseVariance: " << m_Calibration.NoiseVariance << '\n';
    os << indent << "UncertaintyScale: " << m_Calibration.UncertaintyScale << '\n';
    os << indent << "MeanError: " << m_Calibration.MeanError << '\n';
  }
}
} // namespace cf
