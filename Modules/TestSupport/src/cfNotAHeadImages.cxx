#include "cfNotAHeadImages.h"

#include "itkImageRegionIterator.h"
#include "itkImageRegionIteratorWithIndex.h"

namespace cf
{
namespace test
{
CTImageType::Pointer
MakeChestCT()
{
  using ImageType = CTImageType;
  auto                   chest = ImageType::New();
  ImageType::SizeType    size{ { 180, 130, 80 } };
  ImageType::SpacingType spacing;
  spacing.Fill(2.0);
  ImageType::PointType origin;
  origin[0] = -180;
  origin[1] = -130;
  origin[2] = -500;
  chest->SetRegions(ImageType::RegionType(size));
  chest->SetSpacing(spacing);
  chest->SetOrigin(origin);
  chest->Allocate();
  itk::ImageRegionIteratorWithIndex<ImageType> it(chest, chest->GetBufferedRegion());
  auto inEllipse = [](double x, double y, double a, double b) { return (x / a) * (x / a) + (y / b) * (y / b); };
  for (; !it.IsAtEnd(); ++it)
  {
    ImageType::PointType p;
    chest->TransformIndexToPhysicalPoint(it.GetIndex(), p);
    const double x = p[0], y = p[1], r = inEllipse(x, y, 160, 110);
    short        v = -1000;
    if (r <= 1.0)
    {
      v = 40;
      if (inEllipse(x - 70, y, 55, 80) < 1 || inEllipse(x + 70, y, 55, 80) < 1)
        v = -850;
      if (inEllipse(x, y - 75, 14, 14) < 1)
        v = 800;
      if (r > 0.85 && r < 0.9)
        v = 700;
    }
    it.Set(v);
  }
  return chest;
}

CTImageType::Pointer
HeadCTAsMR(const CTImageType * ct)
{
  auto mr = CTImageType::New();
  mr->CopyInformation(ct);
  mr->SetRegions(ct->GetBufferedRegion());
  mr->Allocate();
  itk::ImageRegionConstIterator<CTImageType> in(ct, ct->GetBufferedRegion());
  itk::ImageRegionIterator<CTImageType>      out(mr, mr->GetBufferedRegion());
  for (; !in.IsAtEnd(); ++in, ++out)
  {
    const double v = in.Get();
    out.Set(v <= -500 ? 20 : v < -30 ? 900 : v < 100 ? 500 : v < 300 ? 400 : v > 900 ? 80 : 650);
  }
  return mr;
}
} // namespace test
} // namespace cf
