#ifndef cfCraniofacialModelBuilder_h
#define cfCraniofacialModelBuilder_h

#include "cfFaceCovariateModel.h"
#include "cfFacePredictionCalibration.h"
#include "cfFacePredictionCalibrationHDF5IO.h"
#include "cfPCAShapeModelEstimator.h"
#include "cfShapeModel.h"
#include "cfShapeSampleSet.h"
#include "cfSkullWarpSettings.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace itk
{
class Object;
}

namespace cf
{
/** Options of a skull-face model (BuildCraniofacialModel's). \ingroup CranioFacePipeline */
struct CraniofacialModelOptions
{
  /** Generalised Procrustes alignment on the skull (cranium and mandible): "similarity", "rigid" or "none". */
  std::string Alignment{ "similarity" };
  /** Fraction of the variance kept (when NumberOfModes is 0). All modes by default: the low-variance modes carry
   * much of the skull–face coupling, and the calibrated posterior keeps them from overfitting (README.md,
   * "Choices"). */
  double   RetainedVariance{ 1.0 };
  unsigned NumberOfModes{ 0 }; ///< fixed number of modes; 0 = by RetainedVariance
  bool     PPCA{ false };      ///< partial subjects by probabilistic PCA (else minimal fitting volume)
  /** Folds of the cross-validation that calibrates the face prediction (FacePredictionCalibrator: σ² of the
   * posterior and its uncertainty scale, stored with the model); 0 = none. A cohort with fewer subjects than folds
   * gets leave-one-out; one too small for that (fewer than 4 subjects) is left uncalibrated, with a note in the
   * result. */
  unsigned CalibrationFolds{ 5 };
  /** The skull warp of the calibrated predictions; a reconstructor uses the stored calibration only with the same
   * settings. */
  SkullWarpSettings SkullWarp;
  /** How the covariates enter the model: their terms (degree) and ν (0 conditions on known covariates exactly), or
   * ν chosen by the calibration's cross-validation (ChooseNoiseVariance). */
  FaceCovariateDesign CovariateDesign;
};

/** The model and the figures BuildCraniofacialModel reports. \ingroup CranioFacePipeline */
struct CraniofacialModelResult
{
  ShapeModel::Pointer                      Model;
  ShapeSampleSet::ConstPointer             AlignedSamples; ///< the cohort as the model saw it (after Procrustes)
  std::optional<FacePredictionCalibration> Calibration;    ///< the model's, skull only
  /** Every calibration: the skull-only one first, then one per set of the model's covariates. */
  std::vector<FacePredictionCalibration> Calibrations;
  std::optional<FaceCovariateModel>      Covariates;    ///< when the cohort came with covariates
  std::string                            CovariateNote; ///< covariates left out of the model and why
  /** When the calibration chose ν: the cross-validated face error given all the covariates (mm) of each of
   * FaceCovariateDesign::NoiseVarianceCandidates(); the model's ν is Covariates->NoiseVariance. */
  std::vector<double> CovariateNoiseVarianceErrors;
  unsigned            NumberOfSubjects{ 0 };
  double              RetainedVarianceFraction{ 1.0 }; ///< of the sample variance, by the modes
  std::string         CalibrationNote;                 ///< why there is no calibration, when there is none
  std::vector<double> CalibrationCandidates;           ///< σ² tried (mm²)
  std::vector<double> CalibrationMeanErrors;           ///< cross-validated mean face error of each (mm)

  /** What FacePredictionCalibrationHDF5IO::Write stores beside the model. */
  FacePredictionCalibrationHDF5IO::Contents
  GetFileContents() const
  {
    return { Calibrations, Covariates };
  }
};

/** A PCA estimator set up as BuildCraniofacialShapeModel sets up its own (modes, missing data), without input: for
 * models built on parts of the cohort, e.g. leave-one-out. */
PCAShapeModelEstimator::Pointer
NewCraniofacialPCAEstimator(const CraniofacialModelOptions & options);

/** Builds the statistical skull-face model of a cohort (ReadCraniofacialCohort): Procrustes alignment on the
 * skull, then PCA, then (CalibrationFolds > 0) the cross-validated calibration of face-from-skull prediction, each
 * fold's model built by this same function. Write the model with its calibration by
 * FacePredictionCalibrationHDF5IO::Write. The one code path of BuildCraniofacialModel and FitCraniofacialCohort
 * --outputModel. `observe` (may be empty) is called with each process object before it runs (Procrustes, PCA) and a
 * stage name, for progress reporting. Throws when NumberOfModes needs more subjects than the cohort has. \ingroup
 * CranioFacePipeline */
CraniofacialModelResult
BuildCraniofacialShapeModel(const ShapeSampleSet * samples, const CraniofacialModelOptions & options,
                            const std::function<void(itk::Object *, const std::string &)> & observe =
                              std::function<void(itk::Object *, const std::string &)>());
/** The same with each subject's covariates (in the samples' order; empty: none): the model gets its
 * FaceCovariateModel, and the calibration covers every set of the covariates it has (2^q sets, all from the same
 * folds). Throws when the counts differ. \ingroup CranioFacePipeline */
CraniofacialModelResult
BuildCraniofacialShapeModel(const ShapeSampleSet * samples, const std::vector<FaceCovariateValues> & covariates,
                            const CraniofacialModelOptions &                                options,
                            const std::function<void(itk::Object *, const std::string &)> & observe =
                              std::function<void(itk::Object *, const std::string &)>());
} // namespace cf

#endif
