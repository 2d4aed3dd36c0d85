#include "cfCraniofacialModelBuilder.h"

#include "cfFacePredictionCalibrator.h"

#include "cfGeneralizedProcrustesFilter.h"
#include "cfMacro.h"
#include "cfPCAShapeModelEstimator.h"

#include <algorithm>

namespace cf
{
PCAShapeModelEstimator::Pointer
NewCraniofacialPCAEstimator(const CraniofacialModelOptions & options)
{
  auto estimator = PCAShapeModelEstimator::New();
  if (options.NumberOfModes > 0)
  {
    estimator->SetModeSelection(PCAShapeModelEstimator::ModeSelectionType::NumberOfModes);
    estimator->SetNumberOfModes(options.NumberOfModes);
  }
  else
  {
    estimator->SetModeSelection(PCAShapeModelEstimator::ModeSelectionType::RetainedVariance);
    estimator->SetRetainedVariance(options.RetainedVariance);
  }
  estimator->SetMissingDataMethod(options.PPCA ? PCAShapeModelEstimator::MissingDataMethodType::PPCA
                                               : PCAShapeModelEstimator::MissingDataMethodType::MinimalFittingVolume);
  return estimator;
}

CraniofacialModelResult
BuildCraniofacialShapeModel(const ShapeSampleSet * samples, const CraniofacialModelOptions & options,
                            const std::function<void(itk::Object *, const std::string &)> & observe)
{
  return BuildCraniofacialShapeModel(samples, std::vector<FaceCovariateValues>(), options, observe);
}

CraniofacialModelResult
BuildCraniofacialShapeModel(const ShapeSampleSet * samples, const std::vector<FaceCovariateValues> & covariates,
                            const CraniofacialModelOptions &                                options,
                            const std::function<void(itk::Object *, const std::string &)> & observe)
{
  if (options.Alignment != "similarity" && options.Alignment != "rigid" && options.Alignment != "none")
  {
    cfThrowMacro("alignment: '" << options.Alignment << "' is not one of similarity, rigid, none");
  }
  if (samples != nullptr && samples->GetRepresenter() != nullptr)
  {
    samples->GetRepresenter()->RequireTriangleCells("skull–face model: the cohort");
  }
  auto                                 estimator = NewCraniofacialPCAEstimator(options);
  GeneralizedProcrustesFilter::Pointer procrustes;
  if (options.Alignment == "none")
  {
    estimator->SetInput(samples);
  }
  else
  {
    procrustes = GeneralizedProcrustesFilter::New();
    procrustes->SetInput(samples);
    // The whole skull, as ReconstructFace aligns a new skull to the model: the same frame for both.
    procrustes->SetAlignmentSegments({ "cranium", "mandible" });
    procrustes->SetScaling(options.Alignment == "similarity");
    if (observe)
    {
      observe(procrustes, "Procrustes alignment");
    }
    estimator->SetInput(procrustes->GetOutput());
  }
  const auto subjects = static_cast<unsigned>(samples->GetNumberOfSubjects());
  if (!covariates.empty() && covariates.size() != subjects)
  {
    cfThrowMacro("covariates: " << covariates.size() << " subjects' covariates for a cohort of " << subjects);
  }
  if (options.NumberOfModes > 0 && options.NumberOfModes + 1 > subjects)
  {
    cfThrowMacro("numberOfModes: " << options.NumberOfModes << " modes need at least " << options.NumberOfModes + 1
                                   << " subjects, the cohort has " << subjects);
  }
  if (observe)
  {
    observe(estimator, "PCA");
  }
  estimator->Update();

  CraniofacialModelResult result;
  result.Model = estimator->GetOutput();
  result.AlignedSamples =
    procrustes ? ShapeSampleSet::ConstPointer(procrustes->GetOutput()) : ShapeSampleSet::ConstPointer(samples);
  result.NumberOfSubjects = subjects;
  const Eigen::VectorXd & lambda = estimator->GetSampleEigenvalues();
  const double            total = lambda.sum();
  const auto              m = static_cast<Eigen::Index>(result.Model->GetNumberOfModes());
  result.RetainedVarianceFraction = total > 0.0 ? lambda.head(std::min(m, lambda.size())).sum() / total : 1.0;
  std::vector<std::vector<std::string>> subsets{ {} };
  if (!covariates.empty())
  {
    FaceCovariateModel covariateModel =
      FaceCovariateModel::Estimate(*result.Model, covariates, options.CovariateDesign);
    result.CovariateNote = covariateModel.GetNote();
    if (!covariateModel.Empty())
    {
      subsets.clear();
      for (const auto & subset : AllFaceCovariateSubsets())
      {
        if (std::all_of(subset.begin(), subset.end(), [&](const auto & c) { return covariateModel.Has(c); }))
        {
          subsets.push_back(subset);
        }
      }
      result.Covariates = covariateModel;
    }
  }

  if (options.CalibrationFolds > 0)
  {
    // A cohort smaller than the number of folds gets leave-one-out.
    const unsigned folds = FacePredictionCalibrator::FeasibleNumberOfFolds(options.CalibrationFolds, subjects);
    if (folds == 0)
    {
      result.CalibrationNote = "face prediction not calibrated: cross-validation of " + std::to_string(subjects) +
                               " subjects leaves fewer than 3 training subjects per fold";
      return result;
    }
    CraniofacialModelOptions foldOptions = options;
    foldOptions.CalibrationFolds = 0;
    auto calibrator = FacePredictionCalibrator::New();
    calibrator->SetSamples(samples);
    calibrator->SetKnownSegments({ "cranium", "mandible" });
    calibrator->SetTargetSegment("face");
    calibrator->SetModelBuilder([foldOptions](const ShapeSampleSet * fold) {
      CraniofacialModelOptions o = foldOptions;
      const auto               n = static_cast<unsigned>(fold->GetNumberOfSubjects());
      o.NumberOfModes = std::min(o.NumberOfModes, n - 1); // a fixed count the fold's subjects can carry
      return BuildCraniofacialShapeModel(fold, o).Model;
    });
    calibrator->SetNumberOfFolds(folds);
    if (result.Covariates)
    {
      calibrator->SetSubjectCovariates(covariates);
      calibrator->SetCovariateSubsets(subsets);
      calibrator->SetCovariateDesign(options.CovariateDesign);
    }
    calibrator->SetSkullWarp(options.SkullWarp);
    if (observe)
    {
      observe(calibrator, "Calibrate face prediction");
    }
    calibrator->Compute();
    if (result.Covariates && options.CovariateDesign.ChooseNoiseVariance)
    {
      // The same covariates, conditioned with the ν the calibration chose.
      result.Covariates =
        FaceCovariateModel::Estimate(*result.Model, covariates, calibrator->GetCalibratedCovariateDesign());
      result.CovariateNoiseVarianceErrors = calibrator->GetNoiseVarianceCandidateErrors();
    }
    result.Calibration = calibrator->GetCalibrationFor(result.Model);
    result.Calibrations = calibrator->GetCalibrationsFor(result.Model);
    result.CalibrationCandidates = calibrator->GetCandidates();
    result.CalibrationMeanErrors = calibrator->GetCandidateMeanErrors();
  }
  return result;
}
} // namespace cf
