#include "cfMandibleSeparationImageFilter.hxx"

namespace cf
{
template class MandibleSeparationImageFilter<itk::Image<short, 3>>;
template class MandibleSeparationImageFilter<itk::Image<unsigned short, 3>>;
template class MandibleSeparationImageFilter<itk::Image<float, 3>>;
} // namespace cf
