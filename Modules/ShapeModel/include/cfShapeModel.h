#ifndef cfShapeModel_h
#define cfShapeModel_h

#include "cfLandmark.h"
#include "cfShapeRepresenter.h"

#include "itkDataObject.h"

#include <Eigen/Core>

#include <map>
#include <random>
#include <string>
#include <vector>

namespace cf
{
/** \class ShapeModel
 * \brief A linear Gaussian shape model, statismo's probabilistic PCA form: s = μ + U·D·α + ε with
 * α ~ N(0, I), ε ~ N(0, σ²I), U orthonormal (d×m), D² = variances (m), σ² = noise variance.
 *
 * Holds the representer (the topology of every segment, with its "Region" labels), landmark vertex ids,
 * the training scores (m×n, statismo's modelinfo/scores) and the builder's parameters. Shapes go in and out
 * as stacked vectors; the representer turns them into meshes. Written and read by ShapeModelHDF5IO in
 * statismo's v0.9 layout.
 * \ingroup CranioFaceShapeModel
 */
class ShapeModel : public itk::DataObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ShapeModel);

  using Self = ShapeModel;
  using Superclass = itk::DataObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ShapeModel, DataObject);

  using IndexType = ShapeRepresenter::IndexType;
  using VectorType = Eigen::VectorXd;
  using MatrixType = Eigen::MatrixXd;
  using ValidityType = ShapeRepresenter::ValidityType;

  /** Sets the statistics; throws when sizes disagree with each other or with the representer, or when a value
   * is not finite or a variance negative. */
  void
  SetParameters(const ShapeRepresenter * representer, VectorType mean, MatrixType basis, VectorType variance,
                double noiseVariance);

  const ShapeRepresenter *
  GetRepresenter() const
  {
    return m_Representer.GetPointer();
  }
  const VectorType &
  GetMean() const
  {
    return m_Mean;
  }
  /** Moves the model (a new mean of the same dimension, the modes unchanged), e.g. a model conditioned on other
   * values of the same variables; throws when the length differs or a value is not finite. */
  void
  SetMean(VectorType mean);
  /** Orthonormal columns (statismo v0.9's /model/pcaBasis). */
  const MatrixType &
  GetBasis() const
  {
    return m_Basis;
  }
  /** Variance of each mode (D², statismo's /model/pcaVariance), decreasing. */
  const VectorType &
  GetVariance() const
  {
    return m_Variance;
  }
  double
  GetNoiseVariance() const
  {
    return m_NoiseVariance;
  }
  IndexType
  GetNumberOfModes() const
  {
    return m_Basis.cols();
  }
  IndexType
  GetDimension() const
  {
    return m_Mean.size();
  }
  /** U·D (first `numberOfModes` columns; 0 = all). */
  MatrixType
  GetScaledBasis(IndexType numberOfModes = 0) const;

  /** Coefficients of training subjects (m×n), as ComputeCoefficients gives them; may be empty. */
  void
  SetScores(MatrixType scores, std::vector<std::string> subjectNames = {});
  const MatrixType &
  GetScores() const
  {
    return m_Scores;
  }
  const std::vector<std::string> &
  GetSubjectNames() const
  {
    return m_SubjectNames;
  }
  /** Training shapes in the orthonormal basis, y = Uᵀ(x − μ) (m×n), recovered from the scores. */
  MatrixType
  GetTrainingCoordinates() const;

  /** Named vertices of the segments (e.g. anthropometric landmarks on the template): each landmark's Segment names
   * a segment and its Vertex is a point of that segment; their positions are not used (a shape gives them). Throws
   * when a segment is unknown or a vertex outside it. */
  void
  SetLandmarks(LandmarkList landmarks);
  const LandmarkList &
  GetLandmarks() const
  {
    return m_Landmarks;
  }

  /** Free-form record of how the model was built (statismo's /modelinfo/modelBuilder-0). */
  void
  SetBuilderInfo(const std::string & builderName, std::map<std::string, std::string> parameters,
                 const std::string & buildTime = "");
  const std::string &
  GetBuilderName() const
  {
    return m_BuilderName;
  }
  const std::map<std::string, std::string> &
  GetBuilderParameters() const
  {
    return m_BuilderParameters;
  }
  const std::string &
  GetBuildTime() const
  {
    return m_BuildTime;
  }

  /** statismo's coefficients of a full shape: α = (D² + σ²I)⁻¹ D Uᵀ (x − μ). */
  VectorType
  ComputeCoefficients(const VectorType & x) const;
  /** Coefficients from the valid points only (least squares with σ² regularisation; `noiseVariance` < 0 uses
   * the model's). `numberOfModes` = 0 uses all modes. */
  VectorType
  ComputeCoefficientsForPartialShape(const VectorType & x, const ValidityType & valid, IndexType numberOfModes = 0,
                                     double noiseVariance = -1.0) const;
  /** μ + U·D·α (α may be shorter than the number of modes). */
  VectorType
  DrawSample(const VectorType & coefficients) const;
  /** A random shape: α ~ N(0, I) on the first `numberOfModes` modes (0 = all), plus noise when asked. */
  VectorType
  DrawRandomSample(std::mt19937_64 & generator, IndexType numberOfModes = 0, bool addNoise = false) const;
  /** Orthogonal projection onto the first k modes: μ + U_k U_kᵀ (x − μ). */
  VectorType
  Project(const VectorType & x, IndexType numberOfModes = 0) const;
  /** ‖α‖ of ComputeCoefficients (statismo's Mahalanobis distance). */
  double
  ComputeMahalanobisDistance(const VectorType & x) const;

  /** Meshes of a shape vector, one per segment. */
  std::vector<TriangleMesh::Pointer>
  VectorToMeshes(const VectorType & x) const;
  TriangleMesh::Pointer
  VectorToMesh(const VectorType & x, const std::string & segment) const;

  /** A copy keeping the first `numberOfModes` modes; the dropped variance is not moved into σ². */
  Pointer
  CreateTruncated(IndexType numberOfModes) const;

  void
  DeepCopy(const ShapeModel * other);

  // itk::DataObject
  void
  Initialize() override;
  void
  Graft(const itk::DataObject * data) override;

protected:
  ShapeModel() = default;
  ~ShapeModel() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  ShapeRepresenter::ConstPointer     m_Representer;
  VectorType                         m_Mean;
  MatrixType                         m_Basis;
  VectorType                         m_Variance;
  double                             m_NoiseVariance{ 0.0 };
  MatrixType                         m_Scores;
  std::vector<std::string>           m_SubjectNames;
  LandmarkList                       m_Landmarks;
  std::string                        m_BuilderName;
  std::map<std::string, std::string> m_BuilderParameters;
  std::string                        m_BuildTime;
};
} // namespace cf

#endif
