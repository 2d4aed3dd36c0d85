#ifndef cfCTThresholdsCalculator_h
#define cfCTThresholdsCalculator_h

#include "itkImage.h"
#include "itkProcessObject.h"
#include "itkSimpleDataObjectDecorator.h"

namespace cf
{
/** \class CTThresholdsCalculator
 * \brief Analyses a head CT's intensities: is it calibrated in Hounsfield units, and where does a
 * three-class Otsu split put the air/soft-tissue and soft-tissue/bone thresholds?
 *
 * Calibrated means the 1st percentile of the voxels is ≤ −500 (air reads about −1000 HU; uncalibrated scans
 * such as VTK's headsq start at 0). The Otsu thresholds come from itk::OtsuMultipleThresholdsCalculator on a
 * 256-bin histogram between the 0.1 and 99.9 percentiles (so a few metal or padding voxels do not squeeze
 * the tissue into a few bins): the lower one separates air from soft tissue (the skin iso-value), the upper
 * one soft tissue from bone. ChooseThresholds() applies the user's mode to these results.
 *
 * The results depend on the image only, so changing a user threshold never re-runs this step.
 * Explicitly instantiated for 3D short, unsigned short and float images.
 * \ingroup CranioFaceSurface
 */
template <typename TInputImage>
class CTThresholdsCalculator : public itk::ProcessObject
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CTThresholdsCalculator);

  using Self = CTThresholdsCalculator;
  using Superclass = itk::ProcessObject;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;

  itkNewMacro(Self);
  itkTypeMacro(CTThresholdsCalculator, ProcessObject);

  using InputImageType = TInputImage;
  /** Output 0: Otsu's skin threshold, 1: Otsu's bone threshold, 2: 1 when calibrated, else 0. */
  using DecoratedType = itk::SimpleDataObjectDecorator<double>;

  enum class ModeType
  {
    Automatic, ///< Fixed for Hounsfield data, Otsu otherwise
    Fixed,     ///< the user's values (defaults 300 HU bone, −500 HU skin)
    Otsu       ///< Otsu's values whatever the calibration
  };

  void
  SetInput(const TInputImage * image);
  const TInputImage *
  GetInput() const;

  double
  GetOtsuSkinThreshold() const
  {
    return this->GetDecoratedOutput(0)->Get();
  }
  double
  GetOtsuBoneThreshold() const
  {
    return this->GetDecoratedOutput(1)->Get();
  }
  bool
  GetIsHounsfield() const
  {
    return this->GetDecoratedOutput(2)->Get() > 0.5;
  }
  /** 0.1 and 99.9 percentiles of the voxels, for messages ("data range"). */
  itkGetConstMacro(LowPercentile, double);
  itkGetConstMacro(HighPercentile, double);

  /** Applies `mode`: returns true when Otsu's values were used; bone and skin receive the thresholds. Call
   * after Update() unless the mode is Fixed. */
  bool
  ChooseThresholds(ModeType mode, double fixedBone, double fixedSkin, double & bone, double & skin) const;

  static const char *
  ModeName(ModeType m);

protected:
  CTThresholdsCalculator();
  ~CTThresholdsCalculator() override = default;
  itk::DataObject::Pointer
  MakeOutput(DataObjectPointerArraySizeType idx) override;
  void
  GenerateData() override;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  const DecoratedType *
  GetDecoratedOutput(unsigned int i) const
  {
    return static_cast<const DecoratedType *>(this->itk::ProcessObject::GetOutput(i));
  }
  double m_LowPercentile{ 0.0 };
  double m_HighPercentile{ 0.0 };
};

extern template class CTThresholdsCalculator<itk::Image<short, 3>>;
extern template class CTThresholdsCalculator<itk::Image<unsigned short, 3>>;
extern template class CTThresholdsCalculator<itk::Image<float, 3>>;
} // namespace cf

#endif
