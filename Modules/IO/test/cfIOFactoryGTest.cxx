// Built as its own program, with no ITK IO header included here: it shows that linking CranioFaceIO is enough
// for ITK's image IO factories to be registered (Debian's ITK registers them through ITK_USE_FILE's
// register manager, which must end up in a translation unit of the library).
#include "cfImageIO.h"

#include "itkObjectFactoryBase.h"

#include <gtest/gtest.h>

#include <filesystem>

TEST(IOFactories, LinkingTheIOLibraryRegistersNrrdMetaNiftiAndGDCM)
{
  std::set<std::string> names;
  for (auto * factory : itk::ObjectFactoryBase::GetRegisteredFactories())
  {
    names.insert(factory->GetNameOfClass());
  }
  for (const char * expected :
       { "NrrdImageIOFactory", "MetaImageIOFactory", "NiftiImageIOFactory", "GDCMImageIOFactory" })
  {
    EXPECT_EQ(names.count(expected), 1u) << expected << " not registered";
  }
  using ImageType = itk::Image<float, 3>;
  auto image = ImageType::New();
  image->SetRegions(ImageType::SizeType{ { 3, 4, 5 } });
  image->Allocate();
  image->FillBuffer(2.5f);
  const std::filesystem::path dir = std::filesystem::path(CRANIOFACE_TEST_OUTPUT_DIR) / "IO" / "Factory";
  std::filesystem::create_directories(dir);
  for (const char * ext : { ".nrrd", ".mha", ".nii.gz" })
  {
    const std::string path = (dir / (std::string("image") + ext)).string();
    cf::WriteImage(image.GetPointer(), path);
    EXPECT_EQ(cf::ReadImage<ImageType>(path)->GetBufferPointer()[7], 2.5f) << path;
  }
}
