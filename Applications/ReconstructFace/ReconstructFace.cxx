// ReconstructFace: a skull-face model and a subject's fitted cranium (and mandible) -> the predicted face with
// its per-vertex uncertainty (3D Slicer CLI module).
#include "cfCLIModule.h"
#include "cfFaceFromSkullReconstructor.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfShapeModelHDF5IO.h"

#include <iostream>

int
main(int argc, char * argv[])
{
  cf::cli::ModuleDescription m("ReconstructFace");
  m.Title("Reconstruct Face")
    .Category("CranioFace")
    .Version("0.1.0")
    .Description("Predicts the face of a subject from its skull with a skull-face model (BuildCraniofacialModel). "
                 "The cranium (and mandible) must be fitted meshes in dense correspondence with the model's "
                 "templates (TemplateMeshRegistration); they are aligned to the model first and the face comes out "
                 "in the subject's frame, with point data PredictedStd (mm along the normal) for posterior.")
    .Contributor("CranioFace developers")
    .License("Apache 2.0");

  m.Group("Input/Output", "Model and meshes");
  m.AddFile("inputModel", "Model (.h5)").Index(0).FileExtensions(".h5");
  m.AddGeometry("craniumMesh", "Cranium").Index(1).FileExtensions(".vtk,.vtp,.stl,.ply,.obj");
  m.AddGeometry("outputFace", "Predicted face").Index(2).Output().FileExtensions(".vtk,.vtp,.stl,.ply,.obj");
  m.AddGeometry("mandibleMesh", "Mandible")
    .LongFlag("mandible")
    .FileExtensions(".vtk,.vtp,.stl,.ply,.obj")
    .Description("Optional: without it the face is predicted from the cranium alone");

  m.Group("Prediction", "Method");
  m.AddStringEnumeration("method", "Method", { "posterior", "leastSquares", "pls" })
    .LongFlag("method")
    .Description("posterior (Gaussian conditioning, with PredictedStd), leastSquares (the paper), or pls "
                 "(partial least squares)");
  m.AddInteger("numberOfModes", "Number of modes")
    .LongFlag("numberOfModes")
    .Default(0)
    .Constraints(0, 10000, 1)
    .Description("Modes used; 0 = all of the model's");
  m.AddStringEnumeration("alignment", "Alignment to the model", { "similarity", "rigid", "none" })
    .LongFlag("alignment")
    .Description("How the skull is aligned to the model's mean skull before the prediction");

  m.AddReturnDouble("meanPredictedStd", "Mean predicted std (mm)");
  m.AddReturnDouble("mahalanobisDistance", "Mahalanobis distance of the skull");
  m.AddReturnDouble("skullResidualRMS", "Skull RMS residual (mm)");
  m.AddReturnBoolean("outsideModel", "Skull outside the model");

  return cf::cli::Run(argc, argv, m, [](cf::cli::Context & ctx) {
    // The reconstructor's own warning is multi-line ITK text; this CLI prints one line instead.
    itk::Object::GlobalWarningDisplayOff();
    ctx.StartStage("Read inputs");
    const std::string            modelFile = ctx.GetString("inputModel");
    cf::ShapeModel::Pointer      model = cf::ShapeModelHDF5IO::Read(modelFile);
    const cf::ShapeRepresenter * representer = model->GetRepresenter();
    for (const char * segment : { "cranium", "face" })
    {
      if (representer->GetSegmentIndex(segment) < 0)
      {
        cfThrowMacro(modelFile << ": not a skull-face model (no segment '" << segment << "')");
      }
    }
    auto reconstructor = cf::FaceFromSkullReconstructor::New();
    reconstructor->SetModel(model);
    std::vector<std::string>                         known{ "cranium" };
    std::vector<std::pair<std::string, std::string>> inputs{ { "cranium", "craniumMesh" } };
    if (ctx.IsSet("mandibleMesh"))
    {
      if (representer->GetSegmentIndex("mandible") < 0)
      {
        cfThrowMacro(modelFile << ": the model has no mandible, do not give one");
      }
      known.push_back("mandible");
      inputs.emplace_back("mandible", "mandibleMesh");
    }
    std::vector<cf::TriangleMesh::Pointer> meshes;
    for (const auto & [segment, parameter] : inputs)
    {
      const std::string         file = ctx.GetString(parameter);
      cf::TriangleMesh::Pointer mesh = cf::ReadMesh(file);
      const unsigned            s = representer->RequireSegment(segment);
      if (static_cast<cf::TriangleMesh::IndexType>(mesh->GetNumberOfPoints()) !=
          representer->GetSegmentTemplateNumberOfPoints(s))
      {
        cfThrowMacro(file << ": " << mesh->GetNumberOfPoints() << " vertices, the model's " << segment
                          << " template has " << representer->GetSegmentTemplateNumberOfPoints(s)
                          << " (fit the template first)");
      }
      reconstructor->SetSegmentInput(segment, mesh);
      meshes.push_back(mesh);
    }
    reconstructor->SetKnownSegments(known);
    ctx.EndStage();

    const std::string method = ctx.GetString("method");
    reconstructor->SetMethod(method == "leastSquares" ? cf::FaceFromSkullReconstructor::MethodType::LeastSquares
                             : method == "pls"        ? cf::FaceFromSkullReconstructor::MethodType::PartialLeastSquares
                                                      : cf::FaceFromSkullReconstructor::MethodType::Posterior);
    reconstructor->SetNumberOfModes(static_cast<unsigned>(ctx.GetInteger("numberOfModes")));
    const std::string alignment = ctx.GetString("alignment");
    reconstructor->SetAlignToModel(alignment != "none");
    reconstructor->SetAlignmentScaling(alignment == "similarity");
    ctx.Observe(reconstructor, "Face prediction");
    reconstructor->Update();

    ctx.StartStage("Write face");
    cf::WriteMesh(reconstructor->GetOutput(), ctx.OutputPath("outputFace"));
    ctx.EndStage();

    ctx.SetReturn("meanPredictedStd", reconstructor->GetMeanPredictedStd());
    ctx.SetReturn("mahalanobisDistance", reconstructor->GetMahalanobisDistance());
    ctx.SetReturn("skullResidualRMS", reconstructor->GetSkullResidualRMS());
    ctx.SetReturn("outsideModel", reconstructor->GetOutsideModel());
    if (reconstructor->GetOutsideModel())
    {
      std::cerr << "ReconstructFace: warning: " << ctx.GetString("craniumMesh")
                << ": the skull lies far outside the model (Mahalanobis distance "
                << reconstructor->GetMahalanobisDistance() << ", skull RMS residual "
                << reconstructor->GetSkullResidualRMS() << " mm); the face is unreliable" << std::endl;
    }
    return 0;
  });
}
