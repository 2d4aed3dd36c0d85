// A downstream program built against CranioFace's package with the components Surface and ShapeModel: the
// iso-surface of a ball, and the shape model of three scaled copies of it, whose one mode is the scale.
#include "cfIsoSurfaceMeshFilter.h"
#include "cfPCAShapeModelEstimator.h"
#include "cfShapeRepresenter.h"
#include "cfShapeSampleSet.h"

#include "itkImageRegionIteratorWithIndex.h"

#include <iostream>

int
main()
{
  using ImageType = itk::Image<short, 3>;
  auto image = ImageType::New();
  image->SetRegions(ImageType::SizeType{ { 24, 24, 24 } });
  image->Allocate();
  for (itk::ImageRegionIteratorWithIndex<ImageType> it(image, image->GetBufferedRegion()); !it.IsAtEnd(); ++it)
  {
    double r2 = 0.0;
    for (unsigned d = 0; d < 3; ++d)
    {
      r2 += (it.GetIndex()[d] - 11.5) * (it.GetIndex()[d] - 11.5);
    }
    it.Set(r2 < 64.0 ? 1000 : 0);
  }
  auto iso = cf::IsoSurfaceMeshFilter<ImageType>::New();
  iso->SetInput(image);
  iso->SetIsoValue(500.0);
  iso->Update();
  const cf::TriangleMesh * ball = iso->GetOutput();

  auto representer = cf::ShapeRepresenter::New();
  representer->AddSegment("ball", ball);
  auto samples = cf::ShapeSampleSet::New();
  samples->SetRepresenter(representer);
  for (double scale : { 0.9, 1.0, 1.1 })
  {
    auto copy = cf::TriangleMesh::New();
    copy->DeepCopy(ball);
    copy->SetPoints(scale * ball->GetPoints());
    samples->AddSubject("scale" + std::to_string(scale), { copy.GetPointer() });
  }
  const auto   model = cf::PCAShapeModelEstimator::New()->Estimate(*samples);
  const double explained = model->GetVariance()(0) / model->GetVariance().sum();
  std::cout << "ball triangles " << ball->GetNumberOfTriangles() << ", modes " << model->GetNumberOfModes()
            << ", mode 0 explains " << explained << std::endl;
  return ball->GetNumberOfTriangles() > 100 && explained > 0.99 ? 0 : 1;
}
