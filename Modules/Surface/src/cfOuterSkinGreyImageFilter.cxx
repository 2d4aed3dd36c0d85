#include "cfOuterSkinGreyImageFilter.hxx"

namespace cf
{
template class OuterSkinGreyImageFilter<itk::Image<short, 3>>;
template class OuterSkinGreyImageFilter<itk::Image<unsigned short, 3>>;
template class OuterSkinGreyImageFilter<itk::Image<float, 3>>;
} // namespace cf
