#include "cfIsoSurfaceMeshFilter.hxx"

namespace cf
{
template class IsoSurfaceMeshFilter<itk::Image<unsigned char, 3>>;
template class IsoSurfaceMeshFilter<itk::Image<short, 3>>;
template class IsoSurfaceMeshFilter<itk::Image<unsigned short, 3>>;
template class IsoSurfaceMeshFilter<itk::Image<float, 3>>;
} // namespace cf
