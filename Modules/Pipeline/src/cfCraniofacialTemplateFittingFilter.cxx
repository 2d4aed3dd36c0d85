#include "cfCraniofacialTemplateFittingFilter.hxx"

namespace cf
{
template class CraniofacialTemplateFittingFilter<itk::Image<short, 3>>;
template class CraniofacialTemplateFittingFilter<itk::Image<float, 3>>;
} // namespace cf
