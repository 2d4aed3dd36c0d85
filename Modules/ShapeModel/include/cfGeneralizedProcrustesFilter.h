#ifndef cfGeneralizedProcrustesFilter_h
#define cfGeneralizedProcrustesFilter_h

#include "cfShapeSampleSet.h"

#include "itkProcessObject.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace cf
{
/** \class GeneralizedProcrustesFilter
 * \brief Aligns the subjects of a ShapeSampleSet to their iterated mean on the points of some segments
 * (default "cranium"), with a similarity (7 dof) or rigid (6 dof) transform per subject, and applies each
 * subject's transform to all its segments so that the skull–face relation is kept.
 *
 * Only points valid in a subject and in the alignment segments drive its transform (partial scans). The mean at
 * a point averages the subjects in which it is valid. The frame is fixed by the first subject: each new mean is
 * rigidly aligned to it, and, with scaling, rescaled so that the subjects' scale factors have geometric mean 1
 * (the aligned shapes stay in millimetres). Each subject's transform is Eigen::umeyama on its valid points.
 * \ingroup CranioFaceShapeModel
 */
class GeneralizedProcrustesFilter : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(GeneralizedProcrustesFilter);

  using Self = GeneralizedProcrustesFilter;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(GeneralizedProcrustesFilter, ProcessObject);

  /** x' = Scale·R·x + t. */
  struct SimilarityTransform
  {
    double          Scale{ 1.0 };
    Eigen::Matrix3d Rotation{ Eigen::Matrix3d::Identity() };
    Eigen::Vector3d Translation{ Eigen::Vector3d::Zero() };
    Eigen::Matrix4d
    GetMatrix() const;
  };

  void
  SetInput(const ShapeSampleSet * samples);
  const ShapeSampleSet *
  GetInput() const;
  ShapeSampleSet *
  GetOutput();

  /** Segments whose valid points drive the alignment (all segments when empty). */
  void
  SetAlignmentSegments(const std::vector<std::string> & segments);
  const std::vector<std::string> &
  GetAlignmentSegments() const
  {
    return m_AlignmentSegments;
  }
  /** true: similarity (7 dof); false: rigid (6 dof). */
  itkSetMacro(Scaling, bool);
  itkGetConstMacro(Scaling, bool);
  itkBooleanMacro(Scaling);
  itkSetMacro(MaximumNumberOfIterations, unsigned);
  itkGetConstMacro(MaximumNumberOfIterations, unsigned);
  /** Stops when the RMS change of the mean (mm) is below this. */
  itkSetMacro(Tolerance, double);
  itkGetConstMacro(Tolerance, double);

  /** After Update(): one transform per subject (input → aligned), iterations, and the RMS distance (mm) of the
   * aligned alignment points to the mean. */
  const std::vector<SimilarityTransform> &
  GetTransforms() const
  {
    return m_Transforms;
  }
  itkGetConstMacro(NumberOfIterations, unsigned);
  itkGetConstMacro(ResidualRMS, double);

protected:
  GeneralizedProcrustesFilter();
  ~GeneralizedProcrustesFilter() override = default;
  void
  GenerateData() override;
  itk::DataObject::Pointer
  MakeOutput(DataObjectPointerArraySizeType idx) override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  std::vector<std::string>         m_AlignmentSegments{ "cranium" };
  bool                             m_Scaling{ true };
  unsigned                         m_MaximumNumberOfIterations{ 100 };
  double                           m_Tolerance{ 1e-7 };
  std::vector<SimilarityTransform> m_Transforms;
  unsigned                         m_NumberOfIterations{ 0 };
  double                           m_ResidualRMS{ 0.0 };
};
} // namespace cf

#endif
