// Example: fit the generic face template onto a subject's skin with paired landmarks.
//
//   cfExampleTemplateFitting [subject index]
//
// Everything comes from the phantom module, in memory:
//  - the generic templates are the template-resolution ground truth of the mean phantom subject (what
//    `HeadPhantom --templates` writes): the face template (≈5.9k vertices) and its soft-tissue landmarks, each a
//    fixed template vertex (HeadPhantomGroundTruth::TemplateLandmarks);
//  - the subject (default: subject 3 of cohort 2024) gives its full-resolution skin (≈214k vertices) and the same
//    landmarks on it (HeadPhantomGroundTruth::Landmarks).
// cf::MeshToMeshRegistrationFilter deforms the template onto the skin (similarity start from the landmarks, then
// octree trilinear levels). Because the phantom's meshes are in dense correspondence, the subject's ground-truth
// face template says where every template vertex *should* land: the correspondence error, which a surface
// distance alone cannot show. The program fails when the fit does not bring the template closer to it.
//
// Needs the phantom's canonical meshes: set CRANIOFACE_PHANTOM_CACHE_DIR to a folder to build them once (≈15 s)
// and load them in ≈1.5 s afterwards.
#include "cfMeshMeasures.h"                 // Core: cf::MeanVertexDistance
#include "cfHeadPhantomGroundTruth.h"       // Phantom: ground truth, landmarks
#include "cfMeshToMeshRegistrationFilter.h" // Registration

#include <cstdlib>
#include <iomanip>
#include <iostream>

int
main(int argc, char * argv[])
{
  if (argc > 1 && argv[1][0] == '-' && argv[1][1] != '\0') // --help, --xml, ...: not options of this example
  {
    std::cerr << "usage: cfExampleTemplateFitting [subject index]" << std::endl;
    return 1;
  }
  const std::uint64_t seed = 2024;
  const std::uint64_t index = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 3;
  try
  {
    // 1. The generic template: the mean subject at template resolution (fullResolution = false: fast).
    const cf::HeadPhantomSubject     meanSubject(cf::HeadPhantomLatentModel::Mean());
    const cf::HeadPhantomGroundTruth templates = cf::HeadPhantomGroundTruth::Compute(meanSubject, false);
    const cf::TriangleMesh &         faceTemplate = *templates.FaceTemplate;

    // 2. The subject: full-resolution skin and its landmarks, plus the ground-truth face template (used only to
    // score the fit).
    const cf::HeadPhantomSubject     subject(seed, index);
    const cf::HeadPhantomGroundTruth truth = cf::HeadPhantomGroundTruth::Compute(subject, true);
    std::cout << "template: face " << faceTemplate.GetNumberOfPoints() << " vertices; subject " << index
              << " of cohort " << seed << ": skin " << truth.Skin->GetNumberOfPoints() << " vertices" << std::endl;

    // 3. Landmark pairs, matched by label: the soft-tissue landmarks (on the skin), template vertex vs subject.
    const std::string face = cf::CraniofacialPartName(cf::CraniofacialPart::Face);
    cf::LandmarkList  templateLandmarks, subjectLandmarks;
    for (size_t k = 0; k < truth.Landmarks.size(); ++k)
    {
      if (truth.Landmarks[k].Segment != face)
      {
        continue;
      }
      const cf::Landmark & t = templates.TemplateLandmarks[k]; // the same landmark, on the generic face template
      templateLandmarks.push_back({ t.Label, t.Position });
      subjectLandmarks.push_back({ truth.Landmarks[k].Label, truth.Landmarks[k].Position });
    }
    std::cout << "landmark pairs: " << templateLandmarks.size() << std::endl;

    // 4. The fit. The defaults are those of the TemplateMeshRegistration CLI (symmetric cost, landmark weight 10
    // halved at each level), except 5 octree levels instead of 6: on phantom subject 3 the whole program then takes
    // a third less time (4.9 s instead of 7.6 s of CPU) for a mean surface distance of 0.10 instead of 0.07 mm and the
    // same correspondence error (1.03 vs 1.01 mm).
    auto fit = cf::MeshToMeshRegistrationFilter::New();
    fit->SetMovingMesh(&faceTemplate);
    fit->SetFixedMesh(truth.Skin);
    fit->SetMovingLandmarks(templateLandmarks);
    fit->SetFixedLandmarks(subjectLandmarks);
    fit->SetNumberOfLevels(5);
    fit->Update();
    const cf::TriangleMesh *        fitted = fit->GetOutput();
    const cf::RegistrationSummary & s = fit->GetSummary();

    // 5. Figures: surface distance (what the fit minimises) and correspondence error (what it should achieve).
    const double before = cf::MeanVertexDistance(faceTemplate, *truth.FaceTemplate);
    const double after = cf::MeanVertexDistance(*fitted, *truth.FaceTemplate);
    std::cout << std::fixed << std::setprecision(3);
    std::cout << "fit: mean distance " << s.TemplateToSubjectMean << " mm, max distance " << s.TemplateToSubjectMax
              << " mm, landmark RMS " << s.LandmarkRMS << " mm, " << s.ValidVertices << " valid vertices, "
              << s.Iterations << " iterations, " << s.Seconds << " s" << std::endl;
    std::cout << "correspondence error: " << before << " mm before the fit, " << after << " mm after" << std::endl;
    // The "Distance" point array of the output holds each vertex's distance to the skin (colour map in Slicer).
    std::cout << "output point arrays:";
    for (const auto & a : fitted->GetPointDataArrays())
    {
      std::cout << ' ' << a.first;
    }
    std::cout << std::endl;
    if (!(after < before))
    {
      std::cerr << "the fit did not reduce the correspondence error" << std::endl;
      return 1;
    }
  }
  catch (const itk::ExceptionObject & e)
  {
    std::cerr << e.GetDescription() << std::endl;
    return 1;
  }
  return 0;
}
