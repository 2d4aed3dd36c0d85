// Example: from a cohort of skulls and faces to the predicted face of a new skull, as one lazy ITK pipeline.
//
//   cfExamplePipelineLazyUpdate [number of training subjects]
//
//   ShapeSampleSet (12 phantom subjects: cranium, mandible, face in correspondence)
//     -> cf::GeneralizedProcrustesFilter  (similarity alignment on the cranium)
//     -> cf::PCAShapeModelEstimator       (PCA model, modes kept by retained variance)
//     -> cf::FaceFromSkullReconstructor   (face of a held-out skull, posterior with per-vertex sigma)
//
// The subjects are the phantom's ground-truth meshes at template resolution (what fitted templates would be,
// without fitting errors), so the example runs in seconds. The held-out subject's true face gives the
// prediction error.
//
// Then ONE parameter changes (the estimator's retained variance) and Update() is called again on the last
// object. ITK re-executes only what is out of date: the estimator and the reconstructor, not Procrustes. An
// itk::StartEvent observer on each object counts its executions; the program prints the counts and fails when
// they are not what the lazy pipeline promises.
//
// Needs the phantom's canonical meshes: set CRANIOFACE_PHANTOM_CACHE_DIR to build them once (≈15 s) and load
// them in ≈1.5 s afterwards.
#include "cfMeshMeasures.h"                // Core: cf::MeanVertexDistance
#include "cfFaceFromSkullReconstructor.h"  // Prediction
#include "cfGeneralizedProcrustesFilter.h" // ShapeModel
#include "cfHeadPhantomGroundTruth.h"      // Phantom
#include "cfPCAShapeModelEstimator.h"
#include "cfShapeSampleSet.h"

#include "itkCommand.h"

#include <cstdlib>
#include <iomanip>
#include <iostream>

namespace
{
// Counts the executions of a process object: ITK invokes StartEvent at the beginning of every GenerateData run.
struct ExecutionCounter
{
  int Count{ 0 };
  void
  Observe(const itk::Object * object)
  {
    object->AddObserver(itk::StartEvent(), [this](const itk::EventObject &) { ++Count; });
  }
};
} // namespace

int
main(int argc, char * argv[])
{
  if (argc > 1 && argv[1][0] == '-' && argv[1][1] != '\0') // --help, --xml, ...: not options of this example
  {
    std::cerr << "usage: cfExamplePipelineLazyUpdate [number of training subjects (>= 3)]" << std::endl;
    return 1;
  }
  const std::uint64_t seed = 2024;
  const std::uint64_t numberOfSubjects = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 12;
  const std::uint64_t heldOut = numberOfSubjects; // the next subject of the cohort, not used for training
  if (numberOfSubjects < 3)
  {
    std::cerr << "number of training subjects: at least 3 needed, got " << numberOfSubjects << std::endl;
    return 1;
  }
  try
  {
    // 1. The representer: one segment per template mesh. Their vertex order is the correspondence.
    const cf::HeadPhantomGroundTruth templates =
      cf::HeadPhantomGroundTruth::Compute(cf::HeadPhantomSubject(cf::HeadPhantomLatentModel::Mean()), false);
    auto representer = cf::ShapeRepresenter::New();
    representer->AddSegment("cranium", templates.CraniumTemplate);
    representer->AddSegment("mandible", templates.MandibleTemplate);
    representer->AddSegment("face", templates.FaceTemplate);

    // 2. The cohort: one column per subject (meshes in the representer's segment order).
    auto samples = cf::ShapeSampleSet::New();
    samples->SetRepresenter(representer);
    for (std::uint64_t i = 0; i < numberOfSubjects; ++i)
    {
      const auto gt = cf::HeadPhantomGroundTruth::Compute(cf::HeadPhantomSubject(seed, i), false);
      samples->AddSubject("subject_" + std::to_string(i), { gt.CraniumTemplate, gt.MandibleTemplate, gt.FaceTemplate });
    }
    std::cout << "cohort: " << samples->GetNumberOfSubjects() << " subjects, " << representer->GetNumberOfPoints()
              << " points each" << std::endl;

    // 3. The pipeline. Connecting outputs to inputs runs nothing yet.
    auto procrustes = cf::GeneralizedProcrustesFilter::New();
    procrustes->SetInput(samples);
    procrustes->SetAlignmentSegments({ "cranium", "mandible" }); // the skull: what the reconstructor aligns too
    auto estimator = cf::PCAShapeModelEstimator::New();
    estimator->SetInput(procrustes->GetOutput());
    estimator->SetRetainedVariance(0.98);
    auto reconstructor = cf::FaceFromSkullReconstructor::New();
    reconstructor->SetModel(estimator->GetOutput());

    // The held-out skull: its cranium and mandible, in the scanner's frame (the reconstructor aligns them to the
    // model and maps the predicted face back).
    const auto truth = cf::HeadPhantomGroundTruth::Compute(cf::HeadPhantomSubject(seed, heldOut), false);
    reconstructor->SetSegmentInput("cranium", truth.CraniumTemplate);
    reconstructor->SetSegmentInput("mandible", truth.MandibleTemplate);

    ExecutionCounter procrustesRuns, estimatorRuns, reconstructorRuns;
    procrustesRuns.Observe(procrustes);
    estimatorRuns.Observe(estimator);
    reconstructorRuns.Observe(reconstructor);
    const auto printCounts = [&](const char * when) {
      std::cout << "executions " << when << ": Procrustes " << procrustesRuns.Count << ", estimator "
                << estimatorRuns.Count << ", reconstructor " << reconstructorRuns.Count << std::endl;
    };

    std::cout << std::fixed << std::setprecision(3);
    // 4. One Update() on the last object runs the whole chain.
    reconstructor->Update();
    std::cout << "retained variance " << estimator->GetRetainedVariance() << ": "
              << estimator->GetOutput()->GetNumberOfModes() << " modes, predicted face of subject " << heldOut
              << ": mean error " << cf::MeanVertexDistance(*reconstructor->GetOutput(), *truth.FaceTemplate)
              << " mm, mean predicted sigma " << reconstructor->GetMeanPredictedStd() << " mm" << std::endl;
    printCounts("after the first Update");

    // 5. Nothing changed: Update() runs nothing.
    reconstructor->Update();
    printCounts("after a second Update");

    // 6. One estimator parameter changes (itkSetMacro calls Modified()): Procrustes' output is still up to date, so
    // only the estimator and the reconstructor run again. GetMTime() shows why.
    const itk::ModifiedTimeType procrustesTime = procrustes->GetOutput()->GetMTime();
    estimator->SetRetainedVariance(0.80);
    std::cout << "estimator modified after Procrustes' output: "
              << (estimator->GetMTime() > procrustesTime ? "yes" : "no") << std::endl;
    reconstructor->Update();
    std::cout << "retained variance " << estimator->GetRetainedVariance() << ": "
              << estimator->GetOutput()->GetNumberOfModes() << " modes, predicted face of subject " << heldOut
              << ": mean error " << cf::MeanVertexDistance(*reconstructor->GetOutput(), *truth.FaceTemplate)
              << " mm, mean predicted sigma " << reconstructor->GetMeanPredictedStd() << " mm" << std::endl;
    printCounts("after changing the retained variance");

    if (procrustesRuns.Count != 1 || estimatorRuns.Count != 2 || reconstructorRuns.Count != 2)
    {
      std::cerr << "lazy update: expected Procrustes 1, estimator 2, reconstructor 2 executions" << std::endl;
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
