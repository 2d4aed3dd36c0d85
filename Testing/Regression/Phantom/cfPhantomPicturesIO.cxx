// ITK image IO kept in a translation unit without Eigen: ITK 5.2's IO headers pull in ITK's bundled Eigen,
// which clashes with the system Eigen 3.4 used everywhere else.
#include "itkImageFileWriter.h"
#include "itkRGBPixel.h"

#include <iostream>
#include <string>

void
WriteRGBPicture(const unsigned char * rgb, unsigned width, unsigned height, const std::string & file)
{
  using RGB = itk::RGBPixel<unsigned char>;
  using PictureType = itk::Image<RGB, 2>;
  auto                    p = PictureType::New();
  PictureType::RegionType r;
  r.SetSize({ { width, height } });
  p->SetRegions(r);
  p->Allocate();
  RGB * out = p->GetBufferPointer();
  for (size_t i = 0; i < static_cast<size_t>(width) * height; ++i)
  {
    out[i][0] = rgb[3 * i];
    out[i][1] = rgb[3 * i + 1];
    out[i][2] = rgb[3 * i + 2];
  }
  auto w = itk::ImageFileWriter<PictureType>::New();
  w->SetInput(p);
  w->SetFileName(file);
  w->Update();
  std::cout << "wrote " << file << '\n';
}
