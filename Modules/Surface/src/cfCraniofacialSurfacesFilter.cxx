#include "cfCraniofacialSurfacesFilter.hxx"

namespace cf
{
template class CraniofacialSurfacesFilter<itk::Image<short, 3>>;
template class CraniofacialSurfacesFilter<itk::Image<unsigned short, 3>>;
template class CraniofacialSurfacesFilter<itk::Image<float, 3>>;
} // namespace cf
