#ifndef cfSkullFaceModes_h
#define cfSkullFaceModes_h

#include "cfFaceFromSkullReconstructor.h"

#include "itkObject.h"

#include <optional>
#include <string>
#include <vector>

namespace cf
{
/** \class SkullFaceModes
 * \brief The face that goes with each skull mode of a skull–face model: the modes of the skull alone and, for the
 * skull at mean ± k·σ along one, the face the model predicts for it.
 *
 * The skull (the known segments, by default every segment but the target "face") has the marginal distribution
 * s_g ~ N(μ_g, B_g B_gᵀ + σ²I) with B = U·D. Its modes are the eigenvectors w_j of B_g B_gᵀ with variances λ_j, in
 * decreasing order, found through the m×m matrix B_gᵀB_g = V Λ Vᵀ (w_j = B_g v_j / √λ_j), never the skull's d×d
 * covariance; like the model's own, the variances leave the isotropic σ² out. The face of the skull μ_g + k·√λ_j·w_j
 * is the posterior (or least-squares, PLS) prediction of the Prediction module's FaceFromSkullReconstructor, with
 * the model's calibration when given: exactly what ReconstructFace predicts for such a skull in the model's frame.
 * Modes are numbered from 1, as ShapeModelModes numbers the model's.
 * \ingroup CranioFacePrediction
 */
class SkullFaceModes : public itk::Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(SkullFaceModes);

  using Self = SkullFaceModes;
  using Superclass = itk::Object;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(SkullFaceModes, Object);

  using VectorType = ShapeModel::VectorType;
  using MatrixType = ShapeModel::MatrixType;

  /** Throws one line naming the model (`name`, its file) when it is not a skull–face model: no target segment or no
   * other segment. */
  void
  SetModel(const ShapeModel * model, const std::string & name = "the model",
           const std::optional<FacePredictionCalibration> & calibration = std::nullopt);
  const ShapeModel *
  GetModel() const
  {
    return m_Model.GetPointer();
  }
  /** The face's segment (default "face") and the skull's (default: every other segment); set before SetModel. */
  void
  SetTargetSegment(const std::string & segment);
  const std::string &
  GetTargetSegment() const
  {
    return m_TargetSegment;
  }
  void
  SetKnownSegments(const std::vector<std::string> & segments);
  /** The skull's segments in the model's order (after SetModel). */
  const std::vector<std::string> &
  GetKnownSegments() const
  {
    return m_KnownSegments;
  }

  /** The predictor of the face, with the model and calibration set: its method and options can be changed. */
  FaceFromSkullReconstructor *
  GetReconstructor()
  {
    return m_Reconstructor.GetPointer();
  }

  /** Skull modes as full-length vectors of the model (0 off the skull's rows), orthonormal columns. */
  const MatrixType &
  GetSkullBasis() const
  {
    return m_SkullBasis;
  }
  /** λ_j, decreasing (mm²). */
  const VectorType &
  GetSkullVariance() const
  {
    return m_SkullVariance;
  }
  unsigned
  GetNumberOfSkullModes() const
  {
    return static_cast<unsigned>(m_SkullVariance.size());
  }
  /** Throws one line naming the model when `mode` is not 1 … GetNumberOfSkullModes(). */
  void
  RequireSkullMode(unsigned mode) const;

  /** The model's mean with the skull moved to μ_g + k·√λ_mode·w_mode (any finite k). */
  VectorType
  GetSkullModeShape(unsigned mode, double k) const;
  /** The face predicted for the skull rows of `x` (the rest of `x` is not read). */
  FaceFromSkullReconstructor::Prediction
  PredictFace(const VectorType & x);
  /** The predicted face as a mesh with the reconstructor's point data (PredictedStd for the posterior). */
  TriangleMesh::Pointer
  MakeFaceMesh(const FaceFromSkullReconstructor::Prediction & prediction) const;

protected:
  SkullFaceModes();
  ~SkullFaceModes() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  void
  ComputeSkullModes();

  ShapeModel::ConstPointer            m_Model;
  std::string                         m_ModelName{ "the model" };
  std::string                         m_TargetSegment{ "face" };
  std::vector<std::string>            m_RequestedKnownSegments;
  std::vector<std::string>            m_KnownSegments;
  FaceFromSkullReconstructor::Pointer m_Reconstructor;
  MatrixType                          m_SkullBasis;
  VectorType                          m_SkullVariance;
};
} // namespace cf

#endif
