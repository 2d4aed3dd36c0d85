#ifndef cfFacePredictionCalibrator_h
#define cfFacePredictionCalibrator_h

#include "cfFaceCovariateModel.h"
#include "cfFacePredictionCalibration.h"
#include "cfShapeModel.h"
#include "cfShapeSampleSet.h"
#include "cfSkullWarpSettings.h"

#include "itkProcessObject.h"

#include <functional>
#include <string>
#include <vector>

namespace cf
{
/** \class FacePredictionCalibrator
 * \brief Chooses the posterior's noise variance σ² and the uncertainty calibration of face prediction by k-fold
 * cross-validation on the training meshes, for storing with the model (FacePredictionCalibration).
 *
 * Why not on the model's own training scores (FaceFromSkullReconstructor's LeaveOneOut): in the model's span a
 * training subject's skull is represented without the variation the modes do not hold, so least squares looks
 * exact there; on the phantom it chose σ² ≈ 0, so the posterior equalled least squares, and far fewer face vertices
 * than 95 % fell within 2σ (the figures are in Modules/Prediction/README.md).
 *
 * For each fold (subject i is in fold i mod k), a model is built from the other subjects with the ModelBuilder (the
 * same one as the final model: Procrustes, PCA, missing-data method), and each held-out subject's face is predicted
 * from its known segments, through the mesh route (the skull aligned to the fold model's mean, the face mapped back),
 * for every candidate σ² (0 = the paper's least squares). The chosen σ² minimises the mean vertex distance to the
 * held-out subjects' own faces over their valid vertices; ties keep the smaller σ². At the chosen σ² the uncertainty
 * scale c = Σ e_n² / Σ sd_n² (errors along the held-out face's normals against the predicted standard deviations)
 * makes the predicted covariance match the observed error.
 *
 * With subject covariates (SetSubjectCovariates) each fold also gets the FaceCovariateModel of its training subjects,
 * and the cross-validation is run for every covariate set asked for (SetCovariateSubsets; default: the skull alone):
 * each held-out subject's face is predicted given those of the set it has, so that every set gets its own σ² and
 * uncertainty scale (GetCalibrations), all from the same k model builds. When the covariate design asks to choose ν
 * (FaceCovariateDesign::ChooseNoiseVariance), each fold's covariate model is first estimated with every candidate ν
 * and the held-out faces predicted given all the covariates of the largest set, at every candidate σ²; the ν whose
 * best σ² gives the smallest error (ties: the first candidate) is the one every set is then calibrated with, and
 * GetCalibratedCovariateDesign() returns it for the final model.
 *
 * Cost: k model builds plus n × candidates predictions per covariate set (and per candidate ν when choosing it)
 * that reuse the fold's factorisation (one pass over the skull rows each). Compute() invokes StartEvent, ProgressEvent
 * after each fold (GetProgress) and EndEvent, as a filter's Update does (it has no data output: the result is
 * GetCalibration). Deterministic. Compute() throws when there are fewer than 2 folds' worth of subjects (k ≥ 2 and
 * every training fold ≥ 3 subjects). \ingroup CranioFacePrediction
 */
class FacePredictionCalibrator : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(FacePredictionCalibrator);

  using Self = FacePredictionCalibrator;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(FacePredictionCalibrator, ProcessObject);

  /** Builds a model from a subset of the samples (the fold's training subjects). */
  using ModelBuilderType = std::function<ShapeModel::Pointer(const ShapeSampleSet *)>;

  /** The training subjects, unaligned, as the ModelBuilder takes them. */
  void
  SetSamples(const ShapeSampleSet * samples);
  void
  SetModelBuilder(ModelBuilderType builder);
  itkSetMacro(NumberOfFolds, unsigned);
  itkGetConstMacro(NumberOfFolds, unsigned);
  /** Modes the predictions use (0 = all of each fold's model; the final model's count is recorded). */
  itkSetMacro(NumberOfModes, unsigned);
  itkGetConstMacro(NumberOfModes, unsigned);
  void
  SetTargetSegment(const std::string & segment);
  /** Empty = every segment but the target. */
  void
  SetKnownSegments(const std::vector<std::string> & segments);
  /** The predictions' skull warp (FaceFromSkullReconstructor::SetSkullWarp; SkullWarpSettings holds the defaults);
   * the calibration records it, and a reconstructor uses the calibration only with the same settings. */
  itkSetMacro(SkullWarp, SkullWarpSettings);
  itkGetConstReferenceMacro(SkullWarp, SkullWarpSettings);
  /** Candidate σ² (mm²); the default is 0 and 10^(e/2) for e = −4 … 7 (0.01 … 3162 mm², half a decade apart:
   * the error is flat near its minimum). */
  void
  SetCandidates(const std::vector<double> & candidates);
  const std::vector<double> &
  GetCandidates() const
  {
    return m_Candidates;
  }
  /** The subjects' covariates, in the samples' order (empty: none). */
  void
  SetSubjectCovariates(const std::vector<FaceCovariateValues> & covariates);
  /** The covariate sets to calibrate, each a list of FaceCovariateName (e.g. AllFaceCovariateSubsets()); the
   * default is one empty set (the skull alone). Sets other than the empty one need SetSubjectCovariates. */
  void
  SetCovariateSubsets(const std::vector<std::vector<std::string>> & subsets);
  /** The design (terms and ν) of the fold covariate models: the one the calibrated model's covariates have. */
  void
  SetCovariateDesign(const FaceCovariateDesign & design);
  const FaceCovariateDesign &
  GetCovariateDesign() const
  {
    return m_CovariateDesign;
  }
  /** After Compute(): the design the calibrations were made with, the one to estimate the final model's covariate
   * model with (the set design, with the chosen ν when it was asked to choose). */
  const FaceCovariateDesign &
  GetCalibratedCovariateDesign() const
  {
    return m_CalibratedCovariateDesign;
  }
  /** When Compute() chose ν: the cross-validated mean face error (mm) given all the covariates of each
   * FaceCovariateDesign::NoiseVarianceCandidates(), at its best σ²; empty otherwise. */
  const std::vector<double> &
  GetNoiseVarianceCandidateErrors() const
  {
    return m_NoiseVarianceCandidateErrors;
  }
  /** The folds a calibration of `subjects` subjects can use when `requested` are asked for: at most one per subject
   * (leave-one-out), and 0 when `requested` < 2 or even that leaves fewer than 3 training subjects per fold. The one
   * rule of BuildCraniofacialModel, EvaluateCraniofacialModel and Compute(). */
  static unsigned
  FeasibleNumberOfFolds(unsigned requested, unsigned subjects);

  /** Runs the cross-validation; GetCalibrationFor() then gives the calibration of the final model. */
  void
  Compute();
  /** The result without its NumberOfModes, which belongs to the final model (GetCalibrationFor). */
  const FacePredictionCalibration &
  GetCalibration() const
  {
    return m_Calibration;
  }
  /** Cross-validated mean face vertex error (mm) of each candidate. */
  const std::vector<double> &
  GetCandidateMeanErrors() const
  {
    return m_CandidateMeanErrors;
  }
  /** The calibration of the final `model` (its modes, or NumberOfModes when set), checked against it, for
   * FaceFromSkullReconstructor::SetCalibration and FacePredictionCalibrationHDF5IO::Write: the first covariate set's
   * (the skull alone by default). Throws before Compute(). */
  FacePredictionCalibration
  GetCalibrationFor(const ShapeModel * model) const;
  /** One calibration per covariate set, in SetCovariateSubsets' order, for the final `model`. */
  std::vector<FacePredictionCalibration>
  GetCalibrationsFor(const ShapeModel * model) const;
  /** Cross-validated mean face error (mm) of each candidate σ², per covariate set. */
  const std::vector<std::vector<double>> &
  GetCandidateMeanErrorsPerSubset() const
  {
    return m_SubsetCandidateMeanErrors;
  }

protected:
  FacePredictionCalibrator();
  ~FacePredictionCalibrator() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  ShapeSampleSet::ConstPointer           m_Samples;
  ModelBuilderType                       m_ModelBuilder;
  unsigned                               m_NumberOfFolds{ 5 };
  unsigned                               m_NumberOfModes{ 0 };
  std::string                            m_TargetSegment{ "face" };
  std::vector<std::string>               m_KnownSegments;
  std::vector<double>                    m_Candidates;
  SkullWarpSettings                      m_SkullWarp;
  FacePredictionCalibration              m_Calibration;
  std::vector<double>                    m_CandidateMeanErrors;
  std::vector<FaceCovariateValues>       m_SubjectCovariates;
  std::vector<std::vector<std::string>>  m_CovariateSubsets{ {} };
  FaceCovariateDesign                    m_CovariateDesign;
  FaceCovariateDesign                    m_CalibratedCovariateDesign;
  std::vector<FacePredictionCalibration> m_Calibrations;
  std::vector<std::vector<double>>       m_SubsetCandidateMeanErrors;
  std::vector<double>                    m_NoiseVarianceCandidateErrors;
  bool                                   m_Computed{ false };
};
} // namespace cf

#endif
