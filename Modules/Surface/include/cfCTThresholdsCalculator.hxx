#ifndef cfCTThresholdsCalculator_hxx
#define cfCTThresholdsCalculator_hxx

#include "cfCTThresholdsCalculator.h"

#include "cfMacro.h"

#include "itkHistogram.h"
#include "itkOtsuMultipleThresholdsCalculator.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cf
{
template <typename TInputImage>
CTThresholdsCalculator<TInputImage>::CTThresholdsCalculator()
{
  this->SetNumberOfRequiredInputs(1);
  this->SetNumberOfRequiredOutputs(5);
  for (unsigned int i = 0; i < 5; ++i)
  {
    this->SetNthOutput(i, this->MakeOutput(i));
  }
}

template <typename TInputImage>
itk::DataObject::Pointer
CTThresholdsCalculator<TInputImage>::MakeOutput(DataObjectPointerArraySizeType)
{
  return DecoratedType::New().GetPointer();
}

template <typename TInputImage>
void
CTThresholdsCalculator<TInputImage>::SetInput(const TInputImage * image)
{
  this->SetNthInput(0, const_cast<TInputImage *>(image));
}

template <typename TInputImage>
const TInputImage *
CTThresholdsCalculator<TInputImage>::GetInput() const
{
  return static_cast<const TInputImage *>(this->itk::ProcessObject::GetInput(0));
}

template <typename TInputImage>
bool
CTThresholdsCalculator<TInputImage>::ChooseThresholds(ModeType mode, double fixedBone, double fixedSkin, double & bone,
                                                      double & skin) const
{
  bone = fixedBone;
  skin = fixedSkin;
  if (mode == ModeType::Otsu)
  {
    bone = this->GetOtsuBoneThreshold();
    skin = this->GetOtsuSkinThreshold();
    return true;
  }
  if (mode == ModeType::Automatic && !this->GetIsHounsfield())
  {
    const double air = this->GetAirPeak(), scale = (this->GetSoftTissuePeak() - air) / 1000.0;
    bone = air + (fixedBone + 1000.0) * scale;
    skin = air + (fixedSkin + 1000.0) * scale;
    return true;
  }
  return false;
}

template <typename TInputImage>
const char *
CTThresholdsCalculator<TInputImage>::ModeName(ModeType m)
{
  return m == ModeType::Automatic ? "Automatic" : (m == ModeType::Fixed ? "Fixed" : "Otsu");
}

template <typename TInputImage>
void
CTThresholdsCalculator<TInputImage>::GenerateData()
{
  const TInputImage * image = this->GetInput();
  const auto *        v = image->GetBufferPointer();
  const auto          n = static_cast<std::int64_t>(image->GetBufferedRegion().GetNumberOfPixels());
  if (n == 0)
  {
    cfThrowMacro("CT image: no voxels");
  }
  // Percentiles from a regular subsample (at most ~1M voxels): deterministic and cheap.
  const std::int64_t  stride = std::max<std::int64_t>(1, n / 1000000);
  std::vector<double> sample;
  sample.reserve(static_cast<size_t>(n / stride + 1));
  for (std::int64_t i = 0; i < n; i += stride)
  {
    sample.push_back(static_cast<double>(v[i]));
  }
  auto percentile = [&sample](double q) {
    const auto k = static_cast<size_t>(q * static_cast<double>(sample.size() - 1));
    std::nth_element(sample.begin(), sample.begin() + static_cast<std::ptrdiff_t>(k), sample.end());
    return sample[k];
  };
  const double p01 = percentile(0.01);
  const double lo = percentile(0.001);
  const double hi = percentile(0.999);

  m_LowPercentile = lo;
  m_HighPercentile = hi;
  double skin = lo, bone = hi, airPeak = lo, softPeak = hi;
  if (hi > lo)
  {
    // Bin counts in one pass over the buffer, then Otsu on the ITK histogram.
    constexpr int             bins = 256;
    std::vector<std::int64_t> counts(bins, 0);
    const double              scale = bins / (hi - lo);
    for (std::int64_t i = 0; i < n; ++i)
    {
      const auto b = static_cast<int>((std::clamp(static_cast<double>(v[i]), lo, hi) - lo) * scale);
      ++counts[std::min(b, bins - 1)];
    }
    using HistogramType = itk::Statistics::Histogram<double>;
    auto                                 histogram = HistogramType::New();
    HistogramType::SizeType              size(1);
    HistogramType::MeasurementVectorType lower(1), upper(1);
    size[0] = bins;
    lower[0] = lo;
    upper[0] = hi;
    histogram->SetMeasurementVectorSize(1);
    histogram->Initialize(size, lower, upper);
    for (int b = 0; b < bins; ++b)
    {
      histogram->SetFrequency(static_cast<HistogramType::InstanceIdentifier>(b),
                              static_cast<HistogramType::AbsoluteFrequencyType>(counts[b]));
    }
    auto otsu = itk::OtsuMultipleThresholdsCalculator<HistogramType>::New();
    otsu->SetInputHistogram(histogram);
    otsu->SetNumberOfThresholds(2);
    otsu->Compute();
    skin = otsu->GetOutput()[0];
    bone = otsu->GetOutput()[1];
    // Peaks: the most frequent bin (its centre) of the air and of the soft-tissue class.
    auto peak = [&](double from, double to) {
      int best = -1;
      for (int b = 0; b < bins; ++b)
      {
        const double centre = lo + (b + 0.5) / scale;
        if (centre >= from && centre < to && (best < 0 || counts[b] > counts[best]))
        {
          best = b;
        }
      }
      return best < 0 ? 0.5 * (from + to) : lo + (best + 0.5) / scale;
    };
    airPeak = peak(lo, skin);
    softPeak = peak(skin, bone);
  }
  this->UpdateProgress(1.0f);
  static_cast<DecoratedType *>(this->itk::ProcessObject::GetOutput(0))->Set(skin);
  static_cast<DecoratedType *>(this->itk::ProcessObject::GetOutput(1))->Set(bone);
  static_cast<DecoratedType *>(this->itk::ProcessObject::GetOutput(2))->Set(p01 <= -500.0 ? 1.0 : 0.0);
  static_cast<DecoratedType *>(this->itk::ProcessObject::GetOutput(3))->Set(airPeak);
  static_cast<DecoratedType *>(this->itk::ProcessObject::GetOutput(4))->Set(softPeak);
}

template <typename TInputImage>
void
CTThresholdsCalculator<TInputImage>::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "LowPercentile: " << m_LowPercentile << '\n';
  os << indent << "HighPercentile: " << m_HighPercentile << '\n';
}
} // namespace cf

#endif
