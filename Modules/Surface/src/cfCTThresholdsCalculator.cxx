#include "cfCTThresholdsCalculator.hxx"

namespace cf
{
template class CTThresholdsCalculator<itk::Image<short, 3>>;
template class CTThresholdsCalculator<itk::Image<unsigned short, 3>>;
template class CTThresholdsCalculator<itk::Image<float, 3>>;
} // namespace cf
