#ifndef cfShapeSampleSet_h
#define cfShapeSampleSet_h

#include "cfShapeRepresenter.h"

#include "itkDataObject.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace cf
{
/** \class ShapeSampleSet
 * \brief A cohort of shapes in correspondence: a d×n matrix (one stacked shape vector per column) with a
 * per-point validity matrix (points × subjects), subject names and the representer that made the vectors.
 *
 * Columns are contiguous (column-major), so one subject's shape is one contiguous vector. This is what
 * Procrustes, the PCA estimator and the evaluation read; meshes enter only through AddSubject, which uses the
 * representer.
 * \ingroup CranioFaceShapeModel
 */
class ShapeSampleSet : public itk::DataObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ShapeSampleSet);

  using Self = ShapeSampleSet;
  using Superclass = itk::DataObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ShapeSampleSet, DataObject);

  using IndexType = ShapeRepresenter::IndexType;
  using VectorType = ShapeRepresenter::VectorType;
  using ValidityType = ShapeRepresenter::ValidityType;
  using MatrixType = Eigen::MatrixXd;
  using ValidityMatrixType = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>;

  /** Setting a representer clears the subjects. */
  void
  SetRepresenter(const ShapeRepresenter * representer);
  const ShapeRepresenter *
  GetRepresenter() const
  {
    return m_Representer.GetPointer();
  }

  /** Adds a subject from one mesh per segment, in the representer's segment order (null = segment missing).
   * Throws naming the subject when a mesh is not in correspondence or a valid point is not finite. */
  void
  AddSubject(const std::string & name, const std::vector<const TriangleMesh *> & segments);
  /** Adds a subject from a stacked vector; `valid` may be empty (every point valid). */
  void
  AddSubjectVector(const std::string & name, const VectorType & x, const ValidityType & valid = ValidityType());
  /** Replaces all subjects at once (d×n data, points×n validity or empty = all valid, n names or empty). */
  void
  SetData(MatrixType data, ValidityMatrixType validity = ValidityMatrixType(),
          std::vector<std::string> names = std::vector<std::string>());

  IndexType
  GetNumberOfSubjects() const
  {
    return m_NumberOfSubjects;
  }
  IndexType
  GetDimension() const
  {
    return m_Data.rows();
  }
  /** d×n (leading columns of a buffer that grows geometrically as subjects are added). */
  Eigen::Ref<const MatrixType>
  GetData() const
  {
    return m_Data.leftCols(m_NumberOfSubjects);
  }
  Eigen::Ref<MatrixType>
  GetData()
  {
    return m_Data.leftCols(m_NumberOfSubjects);
  }
  Eigen::Ref<const ValidityMatrixType>
  GetValidity() const
  {
    return m_Validity.leftCols(m_NumberOfSubjects);
  }
  const std::vector<std::string> &
  GetSubjectNames() const
  {
    return m_Names;
  }
  /** True when some point is invalid in some subject. */
  bool
  HasMissingData() const;
  /** Points valid in every subject (the minimal fitting volume). */
  ValidityType
  GetCommonValidity() const;

  /** A new set holding the listed subjects, in that order. */
  Pointer
  CreateSubset(const std::vector<IndexType> & subjects) const;
  /** A new set without subject `subject` (leave-one-out). */
  Pointer
  CreateLeaveOneOut(IndexType subject) const;

  /** The meshes of one subject (one per segment), with a "Valid" point data array when data are missing. */
  std::vector<TriangleMesh::Pointer>
  GetSubjectMeshes(IndexType subject) const;

  void
  DeepCopy(const ShapeSampleSet * other);

  // itk::DataObject
  void
  Initialize() override;
  void
  Graft(const itk::DataObject * data) override;

protected:
  ShapeSampleSet() = default;
  ~ShapeSampleSet() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  void
  Reserve(IndexType columns);

  ShapeRepresenter::ConstPointer m_Representer;
  MatrixType                     m_Data;
  ValidityMatrixType             m_Validity;
  std::vector<std::string>       m_Names;
  IndexType                      m_NumberOfSubjects{ 0 };
};
} // namespace cf

#endif
