#include "cfLabelIsoSurfaceMeshFilter.hxx"

namespace cf
{
template class LabelIsoSurfaceMeshFilter<itk::Image<short, 3>>;
template class LabelIsoSurfaceMeshFilter<itk::Image<unsigned short, 3>>;
template class LabelIsoSurfaceMeshFilter<itk::Image<float, 3>>;
} // namespace cf
