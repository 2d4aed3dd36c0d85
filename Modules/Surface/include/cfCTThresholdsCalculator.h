#ifndef cfCTThresholdsCalculator_h
#define cfCTThresholdsCalculator_h

#include "itkImage.h"
#include "itkProcessObject.h"
#include "itkSimpleDataObjectDecorator.h"

namespace cf
{
/** \class CTThresholdsCalculator
 * \brief Analyses a head CT's intensities: is it calibrated in Hounsfield units, where are its air and
 * soft-tissue peaks, and where does a three-class Otsu split put its thresholds?
 *
 * Calibrated means the 1st percentile of the voxels is ≤ −500 (air reads about −1000 HU; uncalibrated scans
 * such as VTK's headsq start at 0). A 256-bin histogram between the 0.1 and 99.9 percentiles (so a few metal
 * or padding voxels do not squeeze the tissue into a few bins) is split in three classes by
 * itk::OtsuMultipleThresholdsCalculator (air | soft tissue | bone); the most frequent bin of the first class
 * is the air peak, that of the second the soft-tissue peak.
 *
 * ChooseThresholds() applies the user's mode:
 *  - Fixed: the given values, in the data's units.
 *  - Automatic: the given values read as Hounsfield units (defaults: bone 300 HU, skin −500 HU). For
 *    uncalibrated data they are mapped through the linear calibration that sends the air peak to −1000 HU
 *    and the soft-tissue peak to 0 HU: value = air + (HU + 1000) / 1000 · (soft − air). On headsq (air peak
 *    ≈ 100, soft tissue ≈ 1075) this gives skin ≈ 590 and bone ≈ 1370 (held by cfHeadsqSurfacesGTest).
 *  - Otsu: Otsu's two thresholds themselves (skin = air|tissue, bone = tissue|bone).
 *
 * The analysis depends on the image only, so changing a user threshold never re-runs this step.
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
  /** Outputs: 0 Otsu's skin threshold, 1 Otsu's bone threshold, 2 calibrated (1) or not (0), 3 the air
   * peak, 4 the soft-tissue peak. */
  using DecoratedType = itk::SimpleDataObjectDecorator<double>;

  enum class ModeType
  {
    Automatic, ///< the user's values in HU, mapped by the peak calibration for uncalibrated data
    Fixed,     ///< the user's values in the data's units
    Otsu       ///< Otsu's values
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
  double
  GetAirPeak() const
  {
    return this->GetDecoratedOutput(3)->Get();
  }
  double
  GetSoftTissuePeak() const
  {
    return this->GetDecoratedOutput(4)->Get();
  }
  /** 0.1 and 99.9 percentiles of the voxels, for messages ("data range"). */
  itkGetConstMacro(LowPercentile, double);
  itkGetConstMacro(HighPercentile, double);

  /** Applies `mode` (see the class description) to the user's values; returns true when the data's
   * histogram decided (Otsu, or the peak calibration). Call after Update() unless the mode is Fixed. */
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
