#include "cfSkullFaceModelSkull.h"
#include "cfSyntheticMeshes.h"

#include <gtest/gtest.h>

using namespace cf;

namespace
{
/** A model's segments: spheres of different resolutions stand in for the parts. */
ShapeRepresenter::Pointer
Representer(bool withMandible, bool withFace = true)
{
  auto rep = ShapeRepresenter::New();
  rep->AddSegment("cranium", test::Sphere(80.0, 12));
  if (withMandible)
  {
    rep->AddSegment("mandible", test::Sphere(40.0, 8));
  }
  if (withFace)
  {
    rep->AddSegment("face", test::Sphere(90.0, 10));
  }
  return rep;
}

CraniofacialTemplates
Templates()
{
  CraniofacialTemplates t;
  t.Folder = "templates";
  t.Meshes[static_cast<unsigned>(CraniofacialPart::Cranium)] = test::Sphere(80.0, 12);
  t.Meshes[static_cast<unsigned>(CraniofacialPart::Mandible)] = test::Sphere(40.0, 8);
  t.Meshes[static_cast<unsigned>(CraniofacialPart::Face)] = test::Sphere(90.0, 10);
  return t;
}

} // namespace

TEST(SkullFaceModelSkull, AModelWithoutFaceOrCraniumIsNotASkullFaceModel)
{
  EXPECT_NO_THROW(RequireSkullFaceModel(*Representer(true), "model.h5"));
  try
  {
    RequireSkullFaceModel(*Representer(true, false), "model.h5");
    ADD_FAILURE() << "a model without a face passed";
  }
  catch (const itk::ExceptionObject & e)
  {
    EXPECT_STREQ(e.GetDescription(), "model.h5: not a skull-face model (no segment 'face')");
  }
  EXPECT_EQ(ModelBoneParts(*Representer(true)).size(), 2u);
  ASSERT_EQ(ModelBoneParts(*Representer(false)).size(), 1u);
  EXPECT_EQ(ModelBoneParts(*Representer(false)).front(), CraniofacialPart::Cranium);
}

TEST(SkullFaceModelSkull, TemplatesMustHaveTheModelsVertexCounts)
{
  const auto rep = Representer(true);
  auto       templates = Templates();
  EXPECT_NO_THROW(RequireModelTemplates(templates, *rep));
  templates.Meshes[static_cast<unsigned>(CraniofacialPart::Mandible)] = test::Sphere(40.0, 9);
  EXPECT_THROW(RequireModelTemplates(templates, *rep), itk::ExceptionObject);
  // A model without a mandible does not look at the mandible template.
  EXPECT_NO_THROW(RequireModelTemplates(templates, *Representer(false)));
}

TEST(SkullFaceModelSkull, FittedSurfacesPassThroughAsTheModelsSegments)
{
  const auto rep = Representer(true);
  auto       fitter = CraniofacialSurfacesFittingFilter::New();
  auto       cranium = test::Sphere(80.0, 12);
  fitter->SetSurface(CraniofacialPart::Cranium, cranium, "cranium.vtk");
  SetModelFittedNumberOfPoints(*fitter, *rep);
  fitter->Update();
  const auto skull = ModelSkullSegments(*fitter);
  ASSERT_EQ(skull.size(), 1u);
  ASSERT_EQ(skull.count("cranium"), 1u);
  EXPECT_EQ(skull.at("cranium")->GetNumberOfPoints(), cranium->GetNumberOfPoints());
  EXPECT_FALSE(fitter->GetFitted(CraniofacialPart::Cranium));

  // A mandible for a model that has none.
  fitter->SetSurface(CraniofacialPart::Mandible, test::Sphere(40.0, 8), "mandible.vtk");
  EXPECT_THROW(SetModelFittedNumberOfPoints(*fitter, *Representer(false)), itk::ExceptionObject);
}
