#ifndef cfOctreeTrilinearTransform_h
#define cfOctreeTrilinearTransform_h

// Debian's ITK 5.2 bundles an unmangled Eigen 3.3.9 (itkeigen) that its transforms include; the system
// Eigen 3.4 modules must come first so that one Eigen version is used throughout.
#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "itkDisplacementFieldTransform.h"
#include "itkSimilarity3DTransform.h"
#include "itkTransform.h"

#include <array>
#include <cstdint>
#include <vector>

namespace cf
{
/** \class OctreeTrilinearTransform
 * \brief Similarity start followed by a hierarchy of trilinear (order-1 B-spline) deformations on an octree.
 *
 * The map is y = S(x + D(x)), where S is an itk::Similarity3DTransform (versor, translation, scale) and
 * D(x) = sum over levels l of a piecewise trilinear displacement on a regular grid of 2^l cubic cells per axis
 * over a cubic root box. Only the nodes of the cells the registration refined ("active" nodes) carry
 * parameters; every other node is fixed at zero. Continuity across cube borders therefore holds by
 * construction: each level is a continuous piecewise trilinear function, so there is nothing for a penalty
 * to enforce and no hanging node to constrain (see Modules/Registration/README.md). Outside the root box
 * D is extended by its value on the box border (continuous, zero normal derivative).
 *
 * Parameters: [versor(3), translation(3), scale(1)] then, level by level, (dx, dy, dz) of each active node
 * in increasing linear node index i + n*(j + n*k), n = 2^l + 1.
 * Fixed parameters (they describe the octree): [center(3), box origin(3), box side, number of levels,
 * then for each level: count of active nodes followed by their linear indices].
 *
 * Thread-safe for concurrent const use (no caches).
 * \ingroup CranioFaceRegistration
 */
class OctreeTrilinearTransform : public itk::Transform<double, 3, 3>
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(OctreeTrilinearTransform);

  using Self = OctreeTrilinearTransform;
  using Superclass = itk::Transform<double, 3, 3>;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(OctreeTrilinearTransform, Transform);

  using typename Superclass::ParametersType;
  using typename Superclass::FixedParametersType;
  using typename Superclass::JacobianType;
  using typename Superclass::JacobianPositionType;
  using typename Superclass::InputPointType;
  using typename Superclass::OutputPointType;
  using typename Superclass::InputVectorType;
  using typename Superclass::OutputVectorType;
  using typename Superclass::InputVnlVectorType;
  using typename Superclass::OutputVnlVectorType;
  using typename Superclass::InputCovariantVectorType;
  using typename Superclass::OutputCovariantVectorType;
  using typename Superclass::TransformCategoryEnum;
  using SimilarityTransformType = itk::Similarity3DTransform<double>;
  using DisplacementFieldTransformType = itk::DisplacementFieldTransform<double, 3>;
  using DisplacementFieldType = DisplacementFieldTransformType::DisplacementFieldType;
  using LinearNodeIndex = std::int64_t;

  /** Finest level 7 = 128 cells per axis; the dense node lookup of that level takes 8.6 MB. */
  static constexpr unsigned int MaximumNumberOfLevels = 8;
  /** Number of similarity parameters at the front of the parameter vector. */
  static constexpr unsigned int NumberOfSimilarityParameters = 7;

  /** Weights of the active node parameters that influence one point: Parameter[i] is the index of the node's
   * x parameter (y and z follow), Weight[i] its trilinear weight. At most 8 per level. */
  struct NodeWeights
  {
    unsigned int                                        Count{ 0 };
    std::array<std::int64_t, 8 * MaximumNumberOfLevels> Parameter;
    std::array<double, 8 * MaximumNumberOfLevels>       Weight;
  };

  /** Defines the root box (cubic) and the number of levels; clears every active node and resets D to zero.
   * The similarity part is kept. */
  void
  SetGrid(const InputPointType & origin, double side, unsigned int numberOfLevels);
  /** Root box enclosing `bounds` {xmin,xmax,ymin,ymax,zmin,zmax} with a relative margin on each side. */
  void
  SetGridFromBounds(const std::array<double, 6> & bounds, double margin, unsigned int numberOfLevels);

  unsigned int
  GetNumberOfLevels() const
  {
    return static_cast<unsigned int>(m_Levels.size());
  }
  const InputPointType &
  GetGridOrigin() const
  {
    return m_Origin;
  }
  double
  GetGridSide() const
  {
    return m_Side;
  }
  /** Edge length of a cell at `level`. */
  double
  GetCellSize(unsigned int level) const;
  unsigned int
  GetNodesPerAxis(unsigned int level) const;

  /** Makes exactly these nodes active at `level` (duplicates allowed, any order). Displacements of nodes that
   * stay active are kept, new ones start at zero. */
  void
  SetActiveNodes(unsigned int level, std::vector<LinearNodeIndex> nodes);
  /** Activates the 8 corner nodes of each listed cell (linear cell index i + c*(j + c*k), c = 2^l), keeping
   * the nodes already active at that level. */
  void
  ActivateCells(unsigned int level, const std::vector<LinearNodeIndex> & cells);
  const std::vector<LinearNodeIndex> &
  GetActiveNodes(unsigned int level) const;
  /** Index of the x parameter of the first active node of `level`. */
  std::int64_t
  GetLevelParameterOffset(unsigned int level) const;
  /** Linear index of the cell of `level` containing x (clamped to the box). */
  LinearNodeIndex
  GetCellIndex(unsigned int level, const InputPointType & x) const;

  /** Center of the similarity part (fixed parameter). */
  void
  SetCenter(const InputPointType & center);
  const InputPointType &
  GetCenter() const
  {
    return m_Similarity->GetCenter();
  }
  /** The similarity part S (read-only; change it through SetParameters or SetSimilarityParameters). */
  const SimilarityTransformType *
  GetSimilarityTransform() const
  {
    return m_Similarity;
  }
  /** Sets the first 7 parameters from a similarity transform with the same center convention. */
  void
  SetSimilarityParameters(const SimilarityTransformType::ParametersType & p);

  // itk::Transform
  OutputPointType
  TransformPoint(const InputPointType & x) const override;
  using Superclass::TransformVector;
  OutputVectorType
  TransformVector(const InputVectorType & v, const InputPointType & x) const override;
  OutputVnlVectorType
  TransformVector(const InputVnlVectorType & v, const InputPointType & x) const override;
  using Superclass::TransformCovariantVector;
  OutputCovariantVectorType
  TransformCovariantVector(const InputCovariantVectorType & v, const InputPointType & x) const override;

  void
  SetParameters(const ParametersType & parameters) override;
  void
  SetFixedParameters(const FixedParametersType & fixedParameters) override;
  void
  SetIdentity();

  /** Dense 3 × NumberOfParameters Jacobian; see ComputeNodeWeights for the sparse form the solver uses. */
  void
  ComputeJacobianWithRespectToParameters(const InputPointType & x, JacobianType & jacobian) const override;
  void
  ComputeJacobianWithRespectToPosition(const InputPointType & x, JacobianPositionType & jacobian) const override;
  using Superclass::ComputeJacobianWithRespectToPosition;

  /** Sparse Jacobian of the deformation: dy/d(node parameter p+a) = Weight * M.col(a), M = scale × rotation
   * of S. Only levels [firstLevel, lastLevel] are listed. */
  void
  ComputeNodeWeights(const InputPointType & x, NodeWeights & weights, unsigned int firstLevel = 0,
                     unsigned int lastLevel = MaximumNumberOfLevels) const;

  /** D(x), the displacement before the similarity. */
  itk::Vector<double, 3>
  ComputeDeformation(const InputPointType & x) const;

  /** The part of D and of its gradient ∇D (row-major, gradient[3*r+c] = dD_r/dx_c) due to levels
   * [firstLevel, lastLevel]. The registration keeps the coarser, frozen levels of each point and re-evaluates only the
   * level it optimises. */
  void
  ComputeDeformationAndGradient(const double x[3], double d[3], double gradient[9], unsigned int firstLevel = 0,
                                unsigned int lastLevel = MaximumNumberOfLevels) const;

  /** det(dy/dx): scale³ · det(I + ∇D(x)). */
  double
  ComputeJacobianDeterminant(const InputPointType & x) const;

  /** T⁻¹(y) by Newton iteration on x + D(x) = S⁻¹(y). Throws when it does not converge (folded transform). */
  InputPointType
  TransformPointInverse(const OutputPointType & y, double tolerance = 1e-10, unsigned int maximumIterations = 50) const;

  /** T⁻¹(y) without throwing: false when Newton does not reach `tolerance` (x is then the best iterate found). */
  bool
  TransformPointInverse(const OutputPointType & y, InputPointType & x, double tolerance,
                        unsigned int maximumIterations) const;

  /** Samples y - x on a grid (origin, spacing, size; identity direction) as a displacement field transform
   * that ITK and 3D Slicer read (write it with itk::TransformFileWriter as .h5 or the field as .nrrd).
   * The grid is in template space and the vectors move template points into subject space: the mesh direction. */
  DisplacementFieldTransformType::Pointer
  ComputeDisplacementFieldTransform(const InputPointType & origin, const itk::Vector<double, 3> & spacing,
                                    const itk::Size<3> & size) const;

  /** The inverse in ITK's resampling convention, the one 3D Slicer expects of a grid transform file: the grid
   * (origin, spacing, size; identity direction) lies in subject (fixed) space and the vector at subject point p is
   * T⁻¹(p) − p, from the subject to the corresponding template (moving) point, in LPS millimetres. Slicer loads it
   * as a grid transform; applied to the template model it moves the template onto the subject, and resampling an
   * image in template space through it brings the image into subject space. Newton per grid point, in parallel
   * (`threads`, 0 = ITK's default); `unconverged` (optional) counts points where the inverse did not converge
   * (folds in empty space far from the template), which get their best Newton iterate. */
  DisplacementFieldTransformType::Pointer
  ComputeInverseDisplacementFieldTransform(const InputPointType & origin, const itk::Vector<double, 3> & spacing,
                                           const itk::Size<3> & size, unsigned int threads = 0,
                                           std::int64_t * unconverged = nullptr) const;

  /** The same inverse on a grid of `spacing` mm covering `bounds` ({xmin, xmax, ymin, ymax, zmin, zmax} in subject
   * space, e.g. the fitted template's) with a margin of max(10 mm, 10 % of the extent) per side. Throws when the
   * spacing is not positive or the grid would exceed MaximumDisplacementFieldVoxels. */
  DisplacementFieldTransformType::Pointer
  ComputeInverseDisplacementFieldTransform(const std::array<double, 6> & bounds, double spacing,
                                           unsigned int threads = 0, std::int64_t * unconverged = nullptr) const;
  /** The grid spacing (mm) of a displacement field by default: finer than the fit's finest cubes on a head. */
  static constexpr double DefaultDisplacementFieldSpacing = 2.0;
  /** The largest displacement field grid sampled (a 3-vector of doubles per voxel: 1.5 GB). */
  static constexpr double MaximumDisplacementFieldVoxels = 64e6;

  TransformCategoryEnum
  GetTransformCategory() const override
  {
    return TransformCategoryEnum::UnknownTransformCategory;
  }

  /** Registers this class with itk::TransformFactory so that itk::TransformFileReader can create it. Safe to
   * call more than once. */
  static void
  RegisterWithTransformFactory();

  /** Reads a transform file written by itk::TransformFileWriter (.h5, .tfm, .txt, .mat) that holds one
   * OctreeTrilinearTransform. Throws itk::ExceptionObject with one line naming the file when it is missing,
   * damaged, holds another transform class or several, or its parameters are impossible. */
  static Pointer
  ReadFromFile(const std::string & fileName);

protected:
  OctreeTrilinearTransform();
  ~OctreeTrilinearTransform() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  struct Level
  {
    unsigned int                 Cells{ 1 };
    double                       CellSize{ 1.0 };
    std::vector<LinearNodeIndex> ActiveNodes;
    std::vector<std::int32_t>    Lookup; // node linear index -> active rank, -1 when inactive
    std::int64_t                 Offset{ 0 };
  };

  /** D(x) and, if `gradient` is given, ∇D (row-major 3×3: gradient[3*r+c] = dD_r/dx_c). */
  void
  EvaluateDeformation(const double x[3], double d[3], double * gradient, unsigned int firstLevel = 0,
                      unsigned int lastLevel = MaximumNumberOfLevels) const;
  void
  RebuildLayout(const std::vector<std::vector<double>> & keptValues);
  void
  UpdateFixedParameters();
  std::vector<std::vector<double>>
  CollectNodeValues() const;

  SimilarityTransformType::Pointer m_Similarity;
  InputPointType                   m_Origin;
  double                           m_Side{ 1.0 };
  std::vector<Level>               m_Levels;
};
} // namespace cf

#endif
