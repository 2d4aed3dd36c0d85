#ifndef cfShapeModelModes_h
#define cfShapeModelModes_h

#include "cfShapeModel.h"

#include "itkObject.h"

#include <string>
#include <vector>

namespace cf
{
/** The share of a model's variance one mode holds (a row of a scree table). */
struct ModeVariance
{
  unsigned Mode{ 0 };                 ///< numbered from 1
  double   Variance{ 0.0 };           ///< λ (mm²)
  double   StandardDeviation{ 0.0 };  ///< √λ (mm)
  double   ExplainedFraction{ 0.0 };  ///< λ / Σλ
  double   CumulativeFraction{ 0.0 }; ///< Σ_{j ≤ mode} λ_j / Σλ
};

/** Rows of a scree table for the variances of a basis (decreasing), fractions of their sum (the noise σ² is not a
 * mode and is left out, as statismo and scalismo report it). Throws when a variance is negative or all are 0.
 * \ingroup CranioFaceShapeModel */
std::vector<ModeVariance>
ComputeModeVariances(const Eigen::VectorXd & variances);

/** \class ShapeModelModes
 * \brief What a user looks at in a model: its mean and the shapes mean ± k·σ along chosen modes, as meshes, and the
 * variance each mode explains.
 *
 * Modes are numbered from 1 as users read them (mode 1 has the largest variance; statismo's index 0). The shape of
 * mode j at k standard deviations is μ + k·√λ_j·u_j, statismo's DrawPCABasisSample(j − 1) scaled by k. A model of
 * several segments (cranium, mandible, face) gives one mesh holding the segments side by side, as statismo's
 * representer holds them, with the point data array "Segment" (the segment's index in the model) so a viewer can
 * colour or split them; SetSegments limits the meshes to the named segments.
 * \ingroup CranioFaceShapeModel
 */
class ShapeModelModes : public itk::Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(ShapeModelModes);

  using Self = ShapeModelModes;
  using Superclass = itk::Object;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(ShapeModelModes, Object);

  using VectorType = ShapeModel::VectorType;

  /** The point data array that labels each vertex with its segment's index. */
  static constexpr const char * SegmentArrayName = "Segment";

  /** `name` names the model in error messages (its file). */
  void
  SetModel(const ShapeModel * model, const std::string & name = "the model");
  const ShapeModel *
  GetModel() const
  {
    return m_Model.GetPointer();
  }

  /** The mode shown by default (numbered from 1; default 1). Checked against the model by RequireMode. */
  itkSetMacro(Mode, unsigned);
  itkGetConstMacro(Mode, unsigned);
  /** k, the standard deviations either side of the mean (default 3); throws unless finite and > 0. */
  void
  SetStandardDeviations(double k);
  itkGetConstMacro(StandardDeviations, double);
  /** How many of the first modes a batch shows (default 3; fewer when the model has fewer). */
  itkSetMacro(NumberOfModes, unsigned);
  itkGetConstMacro(NumberOfModes, unsigned);
  /** Segments the meshes hold (empty, the default: all). Throws naming an unknown segment. */
  void
  SetSegments(const std::vector<std::string> & segments);
  const std::vector<std::string> &
  GetSegments() const
  {
    return m_Segments;
  }

  /** Throws one line naming the model when `mode` is not 1 … the number of modes. */
  void
  RequireMode(unsigned mode) const;
  /** The modes of a batch: `modes` when not empty (each checked), else 1 … min(NumberOfModes, the model's). */
  std::vector<unsigned>
  GetBatchModes(const std::vector<unsigned> & modes = {}) const;

  /** μ + k·√λ_mode·u_mode for any finite k (negative: the minus side). */
  VectorType
  GetModeShape(unsigned mode, double k) const;
  std::vector<ModeVariance>
  GetModeVariances() const;

  /** The mesh of a shape vector of the model: the chosen segments side by side with "Segment" and the point data the
   * segments share (e.g. "Region"). */
  TriangleMesh::Pointer
  MakeMesh(const VectorType & x) const;
  /** The same for an explicit list of segments (empty: all). */
  TriangleMesh::Pointer
  MakeMesh(const VectorType & x, const std::vector<std::string> & segments) const;
  /** For a line-mesh model (ShapeRepresenter::GetCellSize() = 2): the 2-point cells of MakeMesh's mesh for the same
   * segments (empty: all), as indices into its points; the mesh itself then carries no triangles. Empty for a
   * triangle model. */
  ShapeRepresenter::LineArrayType
  MakeLines(const std::vector<std::string> & segments) const;

  /** "mode_01_plus3sd"-like names that sort: mean, then each mode's minus and plus side; `prefix` replaces "mode". */
  std::string
  MakeShapeName(unsigned mode, double k, const std::string & prefix = "mode") const;

protected:
  ShapeModelModes() = default;
  ~ShapeModelModes() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  const ShapeModel &
  RequireModel() const;

  ShapeModel::ConstPointer m_Model;
  std::string              m_ModelName{ "the model" };
  unsigned                 m_Mode{ 1 };
  double                   m_StandardDeviations{ 3.0 };
  unsigned                 m_NumberOfModes{ 3 };
  std::vector<std::string> m_Segments;
};
} // namespace cf

#endif
