#include "cfOuterSkinMaskImageFilter.hxx"

namespace cf
{
template class OuterSkinMaskImageFilter<itk::Image<short, 3>>;
template class OuterSkinMaskImageFilter<itk::Image<unsigned short, 3>>;
template class OuterSkinMaskImageFilter<itk::Image<float, 3>>;
} // namespace cf
