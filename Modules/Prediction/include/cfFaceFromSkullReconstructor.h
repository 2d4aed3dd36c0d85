#ifndef cfFaceFromSkullReconstructor_h
#define cfFaceFromSkullReconstructor_h

#include "cfFaceCovariateModel.h"
#include "cfFacePredictionCalibration.h"
#include "cfShapeModel.h"
#include "cfSkullWarpSettings.h"

#include "itkProcessObject.h"

#include <Eigen/LU>

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace cf
{
/** \class FaceFromSkullReconstructor
 * \brief Predicts the face (the target segment) of a subject from its skull (the known segments, in
 * correspondence with the model's templates and aligned to the model's frame) with a ShapeModel.
 *
 * With B = U·D (k modes), Q = B_g its rows on the valid known points g, r = s_g − μ_g:
 * - LeastSquares (the paper): ᾱ = (QᵀQ)⁺Qᵀr, face = μ_f + B_f ᾱ.
 * - Posterior (Gaussian conditioning of the PPCA model): M = QᵀQ + σ²I, ᾱ = M⁻¹Qᵀr, coefficient covariance
 *   σ²M⁻¹. σ² comes by default from the model's FacePredictionCalibration (SetCalibration: a k-fold
 *   cross-validation on the training meshes, FacePredictionCalibrator, run by BuildCraniofacialModel and stored in
 *   the model file; 0, i.e. least squares, is a candidate, so the choice is never worse than least squares on that
 *   criterion), else from an inner leave-one-out on the training scores, or is fixed. Each face vertex v gets the
 *   predictive covariance Σ_v = c·B_v σ²M⁻¹ B_vᵀ + τ²I (τ² the model's noise variance, c a calibration factor
 *   from the same leave-one-out: observed / predicted squared face error), written as point data "PredictedStd"
 *   (mm, along the vertex normal: the error a surface distance measures) and "PredictedStd3D" (mm, √tr Σ_v).
 * - SkullWarp (Posterior, on by default, SkullWarpSettings): the coefficients ᾱ explain only part of a new skull's
 *   deviation from the mean (the rest lies outside the modes or is shrunk away by σ²). The face follows that
 *   residual too, as soft tissue follows bone: a thin-plate spline on the model mean (3-D kernel |r| plus the affine
 *   part; control points c: ControlPoints (≥ 10) farthest-point samples of the valid skull points; smoothing λ =
 *   Smoothing mm, −λ on the diagonal as |r| is conditionally negative definite) carries the residual at c onto the
 *   face vertices: face = μ_f + B_f ᾱ + W·(s_c − μ_c − B_c ᾱ). This is the same Gaussian conditioning written for
 *   the face's offset from the warped mean face (f − W·s): regression coefficients shrunk towards the warp instead
 *   of towards zero. The uncertainty uses B_f − W·B_c in place of B_f. Its effect on the phantom is in
 *   Modules/Prediction/README.md.
 * - PartialLeastSquares: kernel PLS2 from skull to face coordinates on the model's training shapes, the number
 *   of components by 10-fold cross-validation unless set.
 *
 * The leave-one-out and PLS work on the training subjects' model coordinates (ShapeModel::GetScores), in the
 * model's m-dimensional space, so they cost O(n·m³), never a pass over the meshes per fold; a model without
 * scores falls back to σ² = the model's noise variance. Results are cached per model, parameters and validity
 * mask: a prediction for a new skull with the same mask costs two products with the basis (see the benchmark).
 *
 * Covariates (SetCovariateModel, SetCovariates: the subject's sex, age and BMI, any of them): the prediction runs on
 * the model conditioned on the known ones (FaceCovariateModel::Condition: the same Gaussian framework, the unknown
 * ones marginalised), with the model's calibration for that set of covariates. Samples (SetNumberOfSamples): faces
 * drawn from the posterior predictive, face = predicted + G·ξ + τ·ε (G the face factor of the predicted covariance
 * above, calibrated, ξ ~ N(0, I_k), ε ~ N(0, I) per coordinate), seeded (SetSampleSeed) and reproducible; their
 * spread along the normals is written on the output as "SampleStd".
 *
 * The skull's Mahalanobis distance ‖ᾱ‖ and its RMS residual after fitting are reported. The skull lies far
 * outside the model (GetOutsideModel() is true and a warning is issued) when the residual exceeds twice the
 * skull's typical deviation from the mean under the model, or when ‖ᾱ‖² exceeds the 99.9 % quantile of χ²_k
 * inflated by (n² − 1)/(n(n − k)) (Hotelling's T² for a new subject; used when n − k ≥ 5).
 * \ingroup CranioFacePrediction
 */
class FaceFromSkullReconstructor : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(FaceFromSkullReconstructor);

  using Self = FaceFromSkullReconstructor;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(FaceFromSkullReconstructor, ProcessObject);

  enum class MethodType
  {
    LeastSquares,
    Posterior,
    PartialLeastSquares
  };
  /** How the posterior's σ² (and the uncertainty calibration) is chosen. Automatic: the model's calibration
   * (SetCalibration; cross-validated on the training meshes when the model was built) when it is for this
   * prediction's segments, modes and skull warp, else LeaveOneOut with a warning. LeaveOneOut: the inner leave-one-out
   * on the training scores (in-sample: it favours small σ² and under-states the uncertainty; kept for models without a
   * calibration). Fixed: NoiseVariance, uncalibrated unless the model's calibration scale is applied by hand. */
  enum class NoiseVarianceSelectionType
  {
    Automatic,
    LeaveOneOut,
    Fixed
  };

  using IndexType = ShapeRepresenter::IndexType;
  using VectorType = Eigen::VectorXd;
  using ValidityType = ShapeRepresenter::ValidityType;

  /** Point data arrays written on the output face. */
  static constexpr const char * PredictedStdArrayName = "PredictedStd";
  static constexpr const char * PredictedStd3DArrayName = "PredictedStd3D";
  static constexpr const char * SampleStdArrayName = "SampleStd";

  void
  SetModel(const ShapeModel * model);
  const ShapeModel *
  GetModel() const;
  /** The subject's mesh of a known segment, at template resolution (a "Valid" array marks partial scans). */
  void
  SetSegmentInput(const std::string & segment, const TriangleMesh * mesh);
  const TriangleMesh *
  GetSegmentInput(const std::string & segment) const;
  /** The predicted target segment with the uncertainty arrays. */
  TriangleMesh *
  GetOutput();

  /** Segments used as known (default: every segment but the target). */
  void
  SetKnownSegments(const std::vector<std::string> & segments);
  const std::vector<std::string> &
  GetKnownSegments() const
  {
    return m_KnownSegments;
  }
  void
  SetTargetSegment(const std::string & segment);
  const std::string &
  GetTargetSegment() const
  {
    return m_TargetSegment;
  }
  itkSetMacro(Method, MethodType);
  itkGetConstMacro(Method, MethodType);
  /** Modes used (0 = all the model's). */
  itkSetMacro(NumberOfModes, unsigned);
  itkGetConstMacro(NumberOfModes, unsigned);
  itkSetMacro(NoiseVarianceSelection, NoiseVarianceSelectionType);
  itkGetConstMacro(NoiseVarianceSelection, NoiseVarianceSelectionType);
  /** σ² (mm²) with NoiseVarianceSelection = Fixed. */
  itkSetMacro(NoiseVariance, double);
  itkGetConstMacro(NoiseVariance, double);
  /** Scale the predicted covariance by the leave-one-out calibration factor c (default on). */
  itkSetMacro(CalibrateUncertainty, bool);
  itkGetConstMacro(CalibrateUncertainty, bool);
  itkBooleanMacro(CalibrateUncertainty);
  /** Compute the per-vertex predicted standard deviations (Posterior; default on). Off skips their cost, e.g. in a
   * sweep over σ². */
  itkSetMacro(ComputeUncertainty, bool);
  itkGetConstMacro(ComputeUncertainty, bool);
  itkBooleanMacro(ComputeUncertainty);
  /** Update() (the mesh route) first aligns the skull's valid points to the model mean's skull by a similarity
   * (or rigid, AlignmentScaling off) transform, predicts in the model's frame and maps the face back, so the
   * face comes out in the subject's frame and size (default on). Predict() works in the model's frame. */
  itkSetMacro(AlignToModel, bool);
  itkGetConstMacro(AlignToModel, bool);
  itkBooleanMacro(AlignToModel);
  itkSetMacro(AlignmentScaling, bool);
  itkGetConstMacro(AlignmentScaling, bool);
  itkBooleanMacro(AlignmentScaling);
  /** The skull warp of the Posterior (see the class comment; SkullWarpSettings holds the defaults). */
  itkSetMacro(SkullWarp, SkullWarpSettings);
  itkGetConstReferenceMacro(SkullWarp, SkullWarpSettings);
  /** Switches the warp on or off, keeping its other settings (the CLIs' --noSkullWarp). */
  void
  SetSkullWarp(bool enabled);
  itkBooleanMacro(SkullWarp);
  /** The model's calibration (FacePredictionCalibrator, or FacePredictionCalibrationHDF5IO::Read from the model
   * file), used by NoiseVarianceSelection Automatic when it is for this prediction; std::nullopt: none. */
  void
  SetCalibration(const std::optional<FacePredictionCalibration> & calibration);
  /** All the model's calibrations (FacePredictionCalibrationHDF5IO::Contents): the one for this prediction's
   * segments, modes, warp and known covariates is used. */
  void
  SetCalibrations(const std::vector<FacePredictionCalibration> & calibrations);
  const std::vector<FacePredictionCalibration> &
  GetCalibrations() const
  {
    return m_Calibrations;
  }
  /** The model's covariate model (from the model file); std::nullopt: the model has none. */
  void
  SetCovariateModel(const std::optional<FaceCovariateModel> & covariateModel);
  const std::optional<FaceCovariateModel> &
  GetCovariateModel() const
  {
    return m_CovariateModel;
  }
  /** The subject's known covariates (default: none known). Known covariates the covariate model lacks (or a model
   * without one) make the prediction throw one line; values outside the training range are used
   * (GetCovariateWarnings). */
  void
  SetCovariates(const FaceCovariateValues & covariates);
  const FaceCovariateValues &
  GetCovariates() const
  {
    return m_Covariates;
  }
  /** Faces drawn from the posterior (Posterior only; 0 = none, the default). */
  itkSetMacro(NumberOfSamples, unsigned);
  itkGetConstMacro(NumberOfSamples, unsigned);
  itkSetMacro(SampleSeed, unsigned);
  itkGetConstMacro(SampleSeed, unsigned);
  /** After Update(): the drawn faces, in the subject's frame like the output. */
  const std::vector<TriangleMesh::Pointer> &
  GetSamples() const
  {
    return m_Samples;
  }
  /** Known covariates outside the model's training range, one line each, for the caller to report (a calibration
   * or an evaluation predicts many subjects and would repeat them). */
  const std::vector<std::string> &
  GetCovariateWarnings() const
  {
    return m_CovariateWarnings;
  }
  /** The mean of the prior the last prediction used: the model's, or its mean given the known covariates. Update()
   * aligns the skull to its skull part. */
  const VectorType &
  GetPredictionMean() const;
  /** PLS components (0 = chosen by 10-fold cross-validation, at most 20). */
  itkSetMacro(NumberOfPLSComponents, unsigned);
  itkGetConstMacro(NumberOfPLSComponents, unsigned);

  /** After a prediction. */
  itkGetConstMacro(SelectedNoiseVariance, double);
  itkGetConstMacro(UncertaintyScale, double);
  /** True when σ² and the uncertainty scale came from the calibration (SetCalibration). */
  itkGetConstMacro(UsedModelCalibration, bool);
  itkGetConstMacro(SelectedNumberOfPLSComponents, unsigned);
  /** Cross-validated face error at the selected σ² or PLS size (mm per vertex): the inner leave-one-out RMS, or the
   * mean error of the calibration when that was used; 0 when not run. */
  itkGetConstMacro(LeaveOneOutRMS, double);
  itkGetConstMacro(MahalanobisDistance, double);
  itkGetConstMacro(SkullResidualRMS, double);
  itkGetConstMacro(OutsideModel, bool);
  itkGetConstMacro(MeanPredictedStd, double);

  /** A prediction in the model's vector space. */
  struct Prediction
  {
    VectorType Shape;          ///< full predicted shape (all segments)
    VectorType PredictedStd;   ///< per target point, along the normal (empty for LS and PLS)
    VectorType PredictedStd3D; ///< per target point, √tr Σ_v (empty for LS and PLS)
    double     MahalanobisDistance{ 0.0 };
    double     SkullResidualRMS{ 0.0 };
    bool       OutsideModel{ false };
  };
  /** Predicts from a shape vector of the model's representer (in the frame of GetPredictionMean(): the model's,
   * conditioned on the known covariates); only the valid points of the known segments are read. Throws when fewer
   * than 3 such points are valid or a value is not finite. */
  Prediction
  Predict(const VectorType & x, const ValidityType & valid);
  /** `count` target-segment vectors drawn from the posterior of the last Predict (`p`), in the model's frame, with
   * a generator seeded by `seed`. Throws unless the method is Posterior. */
  std::vector<VectorType>
  DrawPosteriorSamples(const Prediction & p, unsigned count, unsigned seed);

protected:
  FaceFromSkullReconstructor();
  ~FaceFromSkullReconstructor() override = default;
  void
  GenerateData() override;
  itk::DataObject::Pointer
  MakeOutput(DataObjectPointerArraySizeType idx) override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  void
  Prepare(const ValidityType & observed);
  void
  SelectNoiseVariance();
  void
  SelectNoiseVarianceByLeaveOneOut();
  void
  UpdateStdFactor();
  const Eigen::MatrixXd &
  FaceGram();
  /** B −= W·S⁻¹·(U_c·right) on the face rows of each coordinate, U_c the rows of U at the spline's control points
   * (`right` empty: U_c itself). */
  void
  SubtractSplineResponse(Eigen::MatrixXd & B, const Eigen::Ref<const Eigen::MatrixXd> & U,
                         const Eigen::MatrixXd & right = Eigen::MatrixXd()) const;
  void
  PreparePLS();
  void
  PrepareSkullWarp();
  /** Offsets from the predicted target segment drawn from the last prediction's posterior (model frame), one
   * sample per column. */
  const Eigen::MatrixXd &
  DrawPosteriorOffsets(unsigned count, unsigned seed);
  /** Builds (or reuses) the conditional modes and mean for the known covariates. */
  void
  UpdatePrior();
  /** NumberOfModes of the model's modes (0 or more than it has: all). */
  IndexType
  RequestedNumberOfModes() const;
  /** The prior's modes, its variances and the training subjects' coordinates in them: the model's first
   * RequestedNumberOfModes (all of them for the coordinates), or the conditional modes, which are combinations of
   * those (FaceCovariateModel::ConditionModes). */
  IndexType
  PriorNumberOfModes() const;
  Eigen::VectorXd
  PriorVariance() const;
  Eigen::MatrixXd
  PriorTrainingCoordinates() const;
  /** Coefficients on the prior's modes (one column each) as coefficients on the model's basis columns: the
   * conditional modes' rotation applied, or the coefficients themselves. */
  Eigen::MatrixXd
  ToModelBasis(const Eigen::MatrixXd & coefficients) const;
  /** The model's basis columns the prior's modes combine: the rotation's rows, or the prior's modes. */
  IndexType
  PriorBasisColumns() const;

  std::vector<std::string>               m_KnownSegments;
  std::string                            m_TargetSegment{ "face" };
  MethodType                             m_Method{ MethodType::Posterior };
  unsigned                               m_NumberOfModes{ 0 };
  NoiseVarianceSelectionType             m_NoiseVarianceSelection{ NoiseVarianceSelectionType::Automatic };
  double                                 m_NoiseVariance{ 1.0 };
  bool                                   m_CalibrateUncertainty{ true };
  bool                                   m_ComputeUncertainty{ true };
  unsigned                               m_NumberOfPLSComponents{ 0 };
  bool                                   m_AlignToModel{ true };
  bool                                   m_AlignmentScaling{ true };
  SkullWarpSettings                      m_SkullWarp;
  std::vector<FacePredictionCalibration> m_Calibrations;
  std::optional<FaceCovariateModel>      m_CovariateModel;
  FaceCovariateValues                    m_Covariates;
  unsigned                               m_NumberOfSamples{ 0 };
  unsigned                               m_SampleSeed{ 1 };
  std::vector<TriangleMesh::Pointer>     m_Samples;
  Eigen::MatrixXd                        m_SampleOffsets; // the last draw (3·n_f × samples), reused as a buffer
  /** The prior given the known covariates (none known: unset): the conditional modes as a rotation of the model's, so
   * that no basis of the model's size is made for a prediction, and the conditional mean. */
  std::optional<FaceCovariateModel::ConditionalModes> m_ConditionalModes;
  VectorType                                          m_ConditionalMean;
  itk::ModifiedTimeType                               m_ConditionalModelKeyTime{ 0 };
  const ShapeModel *                                  m_ConditionalModelBase{ nullptr };
  std::vector<double>      m_ConditionalModelKey; // which covariates are known, and the modes
  FaceCovariateValues      m_ConditionalModelValues;
  unsigned long            m_ConditionalModesVersion{ 0 }; // counts conditional models built
  std::vector<std::string> m_CovariateWarnings;

  double   m_SelectedNoiseVariance{ 0.0 };
  double   m_UncertaintyScale{ 1.0 };
  bool     m_UsedModelCalibration{ false };
  unsigned m_SelectedNumberOfPLSComponents{ 0 };
  double   m_LeaveOneOutRMS{ 0.0 };
  double   m_MahalanobisDistance{ 0.0 };
  double   m_SkullResidualRMS{ 0.0 };
  bool     m_OutsideModel{ false };
  double   m_MeanPredictedStd{ 0.0 };

  /** Everything that depends on the model, the parameters and the observed mask only. */
  struct Cache
  {
    const ShapeModel *                   Model{ nullptr };
    itk::ModifiedTimeType                ModelTime{ 0 };
    itk::ModifiedTimeType                ParametersTime{ 0 };
    unsigned long                        ConditionalModesVersion{ 0 }; // of the conditional model prepared (0: none)
    ValidityType                         Observed;
    bool                                 Valid{ false };
    IndexType                            K{ 0 };
    std::vector<IndexType>               ObservedRows;
    std::vector<IndexType>               TargetRows;
    Eigen::MatrixXd                      Cg;        // U_gᵀU_g, all m modes
    Eigen::MatrixXd                      Cf;        // U_fᵀU_f, all m modes; made when first needed (FaceGram)
    Eigen::MatrixXd                      E;         // eigenvectors of P = D_k Cg_k D_k
    Eigen::VectorXd                      Lambda;    // eigenvalues of P
    Eigen::MatrixXd                      StdFactor; // B_f·L with Σα = L·Lᵀ (3·n_f × k), for σ² and c below
    double                               StdFactorNoiseVariance{ -1.0 };
    double                               StdFactorScale{ -1.0 };
    bool                                 LeaveOneOutDone{ false };
    double                               LeaveOneOutNoiseVariance{ 0.0 };
    double                               LeaveOneOutScale{ 1.0 };
    double                               LeaveOneOutError{ 0.0 };
    bool                                 WarnedAboutCalibration{ false };
    Eigen::MatrixXd                      PLSMap; // m×m map of model coordinates of the skull to the predicted ones
    std::vector<IndexType>               WarpControlPoints; // point ids of the spline's control points
    Eigen::PartialPivLU<Eigen::MatrixXd> WarpSystem;        // the spline's (n_c + 4)² system on the mean skull
    Eigen::MatrixXd                      WarpEvaluation;  // n_f × (n_c + 4): kernel and affine terms at the mean face
    Eigen::MatrixXd                      WarpedFaceBasis; // U_f − W·U_c (3·n_f × k), for the uncertainty
  };
  Cache                 m_Cache;
  itk::ModifiedTimeType m_ParametersTime{ 0 };
  std::vector<double>   m_LastParameters;
};

std::ostream &
operator<<(std::ostream & os, FaceFromSkullReconstructor::MethodType v);
/** "posterior", "leastSquares", "pls": the names the CLIs take. \ingroup CranioFacePrediction */
const char *
FacePredictionMethodName(FaceFromSkullReconstructor::MethodType method);
/** The method named `name`; throws naming the valid names otherwise. */
FaceFromSkullReconstructor::MethodType
FacePredictionMethodFromName(const std::string & name);
std::ostream &
operator<<(std::ostream & os, FaceFromSkullReconstructor::NoiseVarianceSelectionType v);
} // namespace cf

#endif
