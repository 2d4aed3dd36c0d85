#ifndef cfTemplateBoneSplitFilter_h
#define cfTemplateBoneSplitFilter_h

// cfTriangleMesh.h first: it includes the system Eigen before any ITK header (Documentation/Architecture.md).
#include "cfTriangleMesh.h"

#include "cfMeshToMeshRegistrationFilter.h"
#include "cfTriangleMeshToTriangleMeshFilter.h"

namespace cf
{
/** \class TemplateBoneSplitFilter
 * \brief Splits a skull surface whose mandible touches the cranium (teeth in occlusion, condyles in their fossae)
 * into cranium (output 0) and mandible (output 1), by the generic templates fitted onto it together.
 *
 * The image-based separation (MandibleSeparationImageFilter) needs a gap of bone-free voxels between the jaws; with
 * the mouth closed there is none. Here the cranium and mandible templates, merged into one mesh (they share the head
 * frame), are fitted onto the whole bone surface (MeshToMeshRegistrationFilter: pose search, then the deformation),
 * and every triangle of the bone goes to the part whose fitted template is nearer to it. The mandible is then the
 * connected piece of the triangles that went to it that is nearest to most of the fitted mandible template (not the
 * largest: a cervical spine fused to the skull base can send more triangles to the mandible than a jaw the fit left
 * in pieces; stray bits near the contacts go back to the cranium), with the pieces that touch nothing and follow
 * the fitted template (fragments of the jaw cut off around a filling), and pieces of cranium enclosed by mandible
 * become mandible. Left out (GetNumberOfDroppedTriangles): connected pieces of the input that lie mostly away from
 * both fitted templates (MaximumDistance), and pieces apart from the jaw that went to the mandible without following
 * its template (a vertebra or the hyoid near the rami). Both outputs are open at the cut; the
 * fits that follow flag the template vertices whose counterparts lie on it (RejectSubjectBoundary).
 *
 * Inputs: the bone surface (input 0; SetInputName names it in errors), the cranium and mandible templates
 * (SetTemplates). GetRegistrationFilter() sets
 * the joint fit's options. \ingroup CranioFacePipeline */
class TemplateBoneSplitFilter : public TriangleMeshToTriangleMeshFilter
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(TemplateBoneSplitFilter);

  using Self = TemplateBoneSplitFilter;
  using Superclass = TriangleMeshToTriangleMeshFilter;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;
  itkNewMacro(Self);
  itkTypeMacro(TemplateBoneSplitFilter, TriangleMeshToTriangleMeshFilter);

  /** The generic cranium and mandible templates (the same frame). */
  void
  SetTemplates(const TriangleMesh * cranium, const TriangleMesh * mandible);

  /** Input 0 from a CT's surface stage: its cranium (which holds a jaw the image could not separate) with its
   * mandible and other bone when they are not empty (a jaw the position rule did not recognise may be among the
   * other bone; what fits neither template, a vertebra, is left out of both outputs). */
  void
  SetInputBone(const TriangleMesh * cranium, const TriangleMesh * mandible, const TriangleMesh * otherBone);

  /** A connected piece of the bone of which most lies farther than this (mm) from both fitted templates is neither
   * cranium nor mandible (a vertebra, the hyoid, a loose fragment) and is left out of both outputs; 10 by default. */
  itkSetMacro(MaximumDistance, double);
  itkGetConstMacro(MaximumDistance, double);
  /** Bone triangles left out by the last update. */
  itkGetConstMacro(NumberOfDroppedTriangles, TriangleMesh::IndexType);

  MeshToMeshRegistrationFilter *
  GetRegistrationFilter()
  {
    return m_Registration;
  }
  /** The merged templates fitted onto the bone (valid after Update()). */
  const TriangleMesh *
  GetFittedTemplates() const
  {
    return m_Registration->GetOutput();
  }

  TriangleMesh *
  GetCraniumOutput()
  {
    return this->GetOutput(0);
  }
  TriangleMesh *
  GetMandibleOutput()
  {
    return static_cast<TriangleMesh *>(this->itk::ProcessObject::GetOutput(1));
  }

  itk::ModifiedTimeType
  GetMTime() const override;

protected:
  TemplateBoneSplitFilter();
  ~TemplateBoneSplitFilter() override = default;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  TriangleMesh::Pointer                 m_JointTemplate;
  TriangleMesh::IndexType               m_CraniumPoints{ 0 }, m_CraniumTriangles{ 0 };
  double                                m_MaximumDistance{ 10.0 };
  TriangleMesh::IndexType               m_NumberOfDroppedTriangles{ 0 };
  MeshToMeshRegistrationFilter::Pointer m_Registration;
};
} // namespace cf

#endif
