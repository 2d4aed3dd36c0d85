// Pictures of phantom subjects for Documentation/ (run by Documentation/Scripts/phantom/make_pictures.sh):
// axial/sagittal/coronal CT slices of one subject, and shaded 3D renderings of skull and skin of several
// subjects side by side. Rendering is a small software rasteriser (orthographic, z-buffer, Lambert), so
// no display or OpenGL context is needed.

#include "cfHeadPhantomImageSource.h"
#ifdef CF_PICTURES_WITH_GT
#  include "cfHeadPhantomGroundTruth.h"
#endif


#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

void
WriteRGBPicture(const unsigned char * rgb, unsigned width, unsigned height, const std::string & file);

namespace
{
using CTImage = cf::HeadPhantomImageSource::OutputImageType;

struct Picture
{
  unsigned                   Width, Height;
  std::vector<unsigned char> Pixels;
  Picture(unsigned w, unsigned h)
    : Width(w)
    , Height(h)
    , Pixels(3 * static_cast<size_t>(w) * h, 0)
  {}
  unsigned char *
  At(unsigned u, unsigned v)
  {
    return &Pixels[3 * (static_cast<size_t>(v) * Width + u)];
  }
};

void
Write(const Picture & p, const std::string & file)
{
  WriteRGBPicture(p.Pixels.data(), p.Width, p.Height, file);
}

unsigned char
Window(short v, double lo, double hi)
{
  return static_cast<unsigned char>(std::max(0.0, std::min(255.0, 255.0 * (v - lo) / (hi - lo))));
}

// One slice through the volume: axis 2 axial, 1 coronal, 0 sagittal; shown in radiological layout
// (patient's right on the image left for axial/coronal, anterior left for sagittal; superior up).
void
SlicePicture(const CTImage * ct, int axis, long index, double lo, double hi, const std::string & file)
{
  const auto size = ct->GetLargestPossibleRegion().GetSize();
  const int  a = axis == 0 ? 1 : 0; // horizontal image axis
  const int  b = axis == 2 ? 1 : 2; // vertical image axis
  Picture    p(size[a], size[b]);
  for (unsigned u = 0; u < size[a]; ++u)
  {
    for (unsigned v = 0; v < size[b]; ++v)
    {
      CTImage::IndexType idx;
      idx[axis] = index;
      idx[a] = u;
      idx[b] = v;
      // Vertical: superior (z) or anterior (-y for axial) at the top.
      const unsigned  row = axis == 2 ? v : size[b] - 1 - v;
      unsigned char * c = p.At(u, row);
      c[0] = c[1] = c[2] = Window(ct->GetPixel(idx), lo, hi);
    }
  }
  Write(p, file);
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 2)
  {
    std::cerr << "usage: cfPhantomPictures <output-directory> [seed]\n";
    return 1;
  }
  const std::string   dir = argv[1];
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  try
  {
    auto source = cf::HeadPhantomImageSource::New();
    source->SetSeed(seed);
    source->SetSubjectIndex(0);
    source->SetSpacing(1.0);
    source->SetNoiseSigma(15.0);
    source->Update();
    const CTImage * ct = source->GetOutput();
    const auto      size = ct->GetLargestPossibleRegion().GetSize();
    // Slice positions in physical mm: axial through the orbits and the maxilla, sagittal and coronal.
    auto slice = [&](int axis, double mm) {
      return static_cast<long>(std::lround((mm - ct->GetOrigin()[axis]) / ct->GetSpacing()[axis]));
    };
    SlicePicture(ct, 2, slice(2, 8.0), -200, 300, dir + "/phantom-axial-orbits.png");
    SlicePicture(ct, 2, slice(2, -30.0), -1000, 1500, dir + "/phantom-axial-maxilla.png");
    SlicePicture(ct, 2, slice(2, 45.0), -100, 150, dir + "/phantom-axial-brain.png");
    SlicePicture(ct, 0, slice(0, 0.0), -1000, 1500, dir + "/phantom-sagittal.png");
    SlicePicture(ct, 0, slice(0, 33.0), -200, 300, dir + "/phantom-sagittal-orbit.png");
    SlicePicture(ct, 1, slice(1, -70.0), -1000, 1500, dir + "/phantom-coronal.png");
    SlicePicture(ct, 1, slice(1, 0.0), -1000, 1500, dir + "/phantom-coronal-condyles.png");
    (void)size;
  }
  catch (const std::exception & e)
  {
    std::cerr << "cfPhantomPictures: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
