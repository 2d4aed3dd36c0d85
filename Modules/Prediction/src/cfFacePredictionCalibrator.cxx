#include "cfFacePredictionCalibrator.h"

#include "cfFaceFromSkullReconstructor.h"
#include "cfMacro.h"
#include "cfMeshMeasures.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

  const size_t        nc = m_Candidates.size();
  std::vector<double> sumError(nc, 0.0);
  double              count = 0.0, sumSquaredNormal = 0.0, sumPredictedVariance = 0.0;
  struct HeldOut
  {
    unsigned                     Subject;
    std::vector<Eigen::Index>    ModelPoint, SamplePoint; // pairs of the fold model's face and the sample's
    TriangleMesh::PointArrayType Normals;
  };
  std::vector<ShapeModel::Pointer>  models(k);
  std::vector<std::vector<HeldOut>> heldOut(k);
  auto                              reconstructor = FaceFromSkullReconstructor::New();
  reconstructor->SetKnownSegments(known);
  reconstructor->SetTargetSegment(m_TargetSegment);
  reconstructor->SetMethod(FaceFromSkullReconstructor::MethodType::Posterior);
  reconstructor->SetNoiseVarianceSelection(FaceFromSkullReconstructor::NoiseVarianceSelectionType::Fixed);
  reconstructor->SetCalibrateUncertainty(false);
  reconstructor->SetNumberOfModes(m_NumberOfModes);
  reconstructor->SetSkullWarp(m_SkullWarp);

  auto setSubject = [&](const std::vector<TriangleMesh::Pointer> & meshes) {
    for (const auto & s : known)
    {
      reconstructor->SetSegmentInput(s, meshes[rep->RequireSegment(s)]);
    }
  };
  auto truthPoint = [&](const HeldOut & h, Eigen::Index j) -> Eigen::Vector3d {
    return data.col(h.Subject).segment<3>(3 * (t0 + j));
  };

  for (unsigned f = 0; f < k; ++f)
  {
    std::vector<ShapeSampleSet::IndexType> train;
    for (unsigned i = 0; i < n; ++i)
    {
      if (i % k != f)
      {
        train.push_back(i);
      }
    }
    models[f] = m_ModelBuilder(samples.CreateSubset(train));
    if (models[f].IsNull() || models[f]->GetRepresenter() == nullptr)
    {
      cfThrowMacro("prediction calibration: the model builder gave no model for fold " << f);
    }
    const ShapeRepresenter * foldRep = models[f]->GetRepresenter();
    const auto &             foldIds = foldRep->GetSegmentTemplatePointIds(foldRep->RequireSegment(m_TargetSegment));
    const Eigen::Index       nf = foldRep->GetSegmentNumberOfPoints(foldRep->RequireSegment(m_TargetSegment));
    reconstructor->SetModel(models[f]);
    for (unsigned i = f; i < n; i += k)
    {
      HeldOut    h;
      const auto meshes = samples.GetSubjectMeshes(i);
      h.Subject = i;
      h.Normals = ComputeVertexNormals(*meshes[target]);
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
      setSubject(meshes);
      reconstructor->SetComputeUncertainty(false);
      for (size_t c = 0; c < nc; ++c)
      {
        reconstructor->SetNoiseVariance(m_Candidates[c]);
        reconstructor->Update();
        const auto & out = reconstructor->GetOutput()->GetPoints();
        for (size_t q = 0; q < h.ModelPoint.size(); ++q)
        {
          sumError[c] += (out.row(h.ModelPoint[q]).transpose() - truthPoint(h, h.SamplePoint[q])).norm();
        }
      }
      count += static_cast<double>(h.ModelPoint.size());
      heldOut[f].push_back(std::move(h));
    }
    this->UpdateProgress(static_cast<float>(0.8 * (f + 1) / k));
  }
  if (count == 0.0)
  {
    cfThrowMacro("prediction calibration: no valid " << m_TargetSegment << " point in any held-out subject");
  }
  size_t best = 0;
  for (size_t c = 1; c < nc; ++c)
  {
    if (sumError[c] < sumError[best] * (1.0 - 1e-12))
    {
      best = c;
    }
  }
  // The uncertainty scale at the chosen σ², along the held-out faces' normals.
  std::vector<double> normalError, predictedStd;
  for (unsigned f = 0; f < k; ++f)
  {
    reconstructor->SetModel(models[f]);
    reconstructor->SetNoiseVariance(m_Candidates[best]);
    reconstructor->SetComputeUncertainty(true);
    for (const auto & h : heldOut[f])
    {
      setSubject(samples.GetSubjectMeshes(h.Subject));
      reconstructor->Update();
      const TriangleMesh * out = reconstructor->GetOutput();
      const auto &         sd = out->GetPointData(FaceFromSkullReconstructor::PredictedStdArrayName);
      for (size_t q = 0; q < h.ModelPoint.size(); ++q)
      {
        const Eigen::Vector3d nv = h.Normals.row(h.SamplePoint[q]).transpose().normalized();
        const Eigen::Vector3d e = out->GetPoints().row(h.ModelPoint[q]).transpose() - truthPoint(h, h.SamplePoint[q]);
        normalError.push_back(e.dot(nv));
        predictedStd.push_back(sd(h.ModelPoint[q], 0));
      }
    }
    models[f] = nullptr;
  }
  for (size_t q = 0; q < normalError.size(); ++q)
  {
    sumSquaredNormal += normalError[q] * normalError[q];
    sumPredictedVariance += predictedStd[q] * predictedStd[q];
  }
  const double scale = sumPredictedVariance > 0.0 ? sumSquaredNormal / sumPredictedVariance : 1.0;
  double       within = 0.0;
  for (size_t q = 0; q < normalError.size(); ++q)
  {
    within += std::abs(normalError[q]) <= 2.0 * std::sqrt(scale) * predictedStd[q] ? 1.0 : 0.0;
  }

  m_CandidateMeanErrors.resize(nc);
  for (size_t c = 0; c < nc; ++c)
  {
    m_CandidateMeanErrors[c] = sumError[c] / count;
  }
  m_Calibration = FacePredictionCalibration();
  m_Calibration.TargetSegment = m_TargetSegment;
  m_Calibration.KnownSegments = known;
  m_Calibration.NoiseVariance = m_Candidates[best];
  m_Calibration.UncertaintyScale = scale > 0.0 && std::isfinite(scale) ? scale : 1.0;
  m_Calibration.NumberOfFolds = k;
  m_Calibration.SkullWarp = m_SkullWarp.Enabled ? m_SkullWarp : SkullWarpSettings::Disabled();
  m_Calibration.MeanError = m_CandidateMeanErrors[best];
  double leastSquares = std::numeric_limits<double>::quiet_NaN();
  for (size_t c = 0; c < nc; ++c)
  {
    if (m_Candidates[c] == 0.0)
    {
      leastSquares = m_CandidateMeanErrors[c];
    }
  }
  m_Calibration.LeastSquaresMeanError = std::isfinite(leastSquares) ? leastSquares : 0.0;
  m_Calibration.FractionWithin2Sd = normalError.empty() ? 0.0 : within / static_cast<double>(normalError.size());
  m_Computed = true;
  this->UpdateProgress(1.0f);
  this->InvokeEvent(itk::EndEvent());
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
