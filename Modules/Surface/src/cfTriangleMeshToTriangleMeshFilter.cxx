#include "cfTriangleMeshToTriangleMeshFilter.h"

#include "cfMacro.h"

namespace cf
{
const TriangleMesh *
TriangleMeshToTriangleMeshFilter::GetValidatedInput() const
{
  const TriangleMesh * input = this->GetInput();
  if (input == nullptr)
  {
    cfThrowMacro(m_InputName << ": no mesh");
  }
  input->Validate(m_InputName);
  return input;
}

void
TriangleMeshToTriangleMeshFilter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "InputName: " << m_InputName << '\n';
}
} // namespace cf
