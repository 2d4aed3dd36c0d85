// HeadPhantom: synthetic head CT volumes with ground truth (one subject, a cohort, or the generic templates).
// A thin shell over cf::HeadPhantomCohortWriter (Modules/Phantom); user guide: Documentation/HeadPhantom.md.
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfHeadAnatomy.h"
#include "cfHeadPhantomCLIOptions.h"
#include "cfHeadPhantomCohortWriter.h"
#include "cfMacro.h"
#include "cfMeshIO.h"


namespace
{
/** The one-subject meshes: parameter, flag, label, description. */
struct OneSubjectMesh
{
  const char *Name, *Flag, *Label, *Description;
};
const OneSubjectMesh OneSubjectMeshes[] = {
  { "craniumMesh", "cranium", "Cranium", "Full-resolution cranium (about 236k vertices)" },
  { "mandibleMesh", "mandible", "Mandible", "Full-resolution mandible" },
  { "skinMesh", "skin", "Skin", "Full-resolution skin with point data 'region'" },
  { "craniumTemplateMesh",
    "craniumTemplate",
    "Cranium (template resolution)",
    "Cranium at template resolution, vertex i = the same anatomical point in every subject" },
  { "mandibleTemplateMesh", "mandibleTemplate", "Mandible (template resolution)", "Mandible at template resolution" },
  { "faceTemplateMesh",
    "faceTemplate",
    "Face (template resolution)",
    "Face at template resolution with point data 'region' (1 forehead .. 8 boundary)" }
};

cf::cli::ModuleDescription
Describe()
{
  // Every default is the library's.
  const auto                 defaults = cf::HeadPhantomCohortWriter::New();
  cf::cli::ModuleDescription m("HeadPhantom");
  cf::cli::DescribeCranioFaceModule(
    m,
    "Head Phantom",
    "Synthetic head CT volumes (Hounsfield units) with exact ground truth: cranium, mandible and "
    "skin meshes in dense correspondence, 36 landmarks, face regions and anthropometric measures. "
    "Writes one subject (outputs chosen one by one), a cohort (one complete folder per subject, "
    "resumable) or the generic templates (the mean subject's template meshes).");

  m.Group("Subject", "Which subjects of which cohort");
  m.AddInteger("seed", "Cohort seed")
    .LongFlag("seed")
    .Default(static_cast<long long>(defaults->GetSeed()))
    .Description("Seed of the cohort; subject (seed, index) is always the same head");
  m.AddInteger("index", "Subject index")
    .LongFlag("index")
    .Default(static_cast<long long>(defaults->GetFirstIndex()))
    .Description("Index of the subject (of the first subject with --count)");
  m.AddInteger("count", "Number of subjects")
    .LongFlag("count")
    .Default(static_cast<long long>(defaults->GetNumberOfSubjects()))
    .Constraints(1, 1000000, 1)
    .Description("Cohort mode (with --outputDirectory): subjects index .. index + count - 1");

  m.Group("One subject", "Outputs of one subject; give any of them");
  m.AddImage("outputVolume", "CT volume")
    .LongFlag("outputVolume")
    .Output()
    .FileExtensions(".nrrd,.nhdr,.mha,.mhd,.nii.gz,.nii")
    .Description("CT volume in HU (short), LPS, written by extension");
  m.AddDirectory("outputDICOM", "CT as DICOM series")
    .LongFlag("outputDICOM")
    .Output()
    .Description("The CT as a DICOM series (one file per slice) in a new or empty folder");
  for (const auto & mesh : OneSubjectMeshes)
  {
    cf::cli::AddMeshOutput(m, mesh.Name, mesh.Label).LongFlag(mesh.Flag).Description(mesh.Description);
  }
  m.AddPointFile("landmarks", "Landmarks")
    .LongFlag("landmarks")
    .Output()
    .FileExtensions(".mrk.json,.fcsv,.json")
    .Description("The 36 ground-truth landmarks (Slicer markups, LPS)");
  m.AddFile("subjectDescription", "Subject description")
    .LongFlag("subjectDescription")
    .Output()
    .FileExtensions(".json")
    .Description("JSON: seed, index, sex, latent vector with factor names, measures, scanner, volume geometry");

  m.Group("Cohort and templates", "Many subjects, or the generic templates");
  m.AddDirectory("outputDirectory", "Cohort folder")
    .LongFlag("outputDirectory")
    .Description("Existing folder receiving one folder per subject (subject_00000, ...); complete subject "
                 "folders from an earlier run with the same parameters are kept (resume)");
  m.AddStringEnumeration("volumeFormat", "Volume format", { "nrrd", "dicom" })
    .LongFlag("volumeFormat")
    .Default("nrrd")
    .Description("Cohort volumes as ct.nrrd or as a DICOM series ct_dicom/");
  m.AddStringEnumeration("meshFormat", "Mesh format", { "vtk", "vtp", "stl", "ply", "obj" })
    .LongFlag("meshFormat")
    .Default("vtk")
    .Description("Cohort and template meshes (stl, ply, obj drop the region array)");
  m.AddBoolean("templateResolutionOnly", "Template resolution only")
    .LongFlag("templateResolutionOnly")
    .Default(false)
    .Description("Cohort: leave out the full-resolution meshes (about 10 MB per subject)");
  m.AddDirectory("templateDirectory", "Generic templates")
    .LongFlag("templates")
    .Output()
    .Description("Writes the generic templates (mean subject's template meshes, landmarks, regions) into this "
                 "new or empty folder");

  m.AddStringEnumeration("anatomy", "Anatomy", { "schematic", "real" })
    .LongFlag("anatomy")
    .Default(cf::HeadAnatomyKindName(cf::HeadAnatomy::GetDefaultKind()))
    .Description("Mean head the subjects and templates are built on: real (the bone of a real skull, CC BY 3.0, and "
                 "headsq's face carried onto it; Documentation/RealHead.md) or schematic (analytic parts)");

  cf::cli::AddHeadPhantomAcquisitionOptions(m);

  m.AddReturnInteger("numberOfSubjectsWritten", "Subjects written");
  m.AddReturnInteger("numberOfSubjectsSkipped", "Subjects skipped (complete from an earlier run)");
  m.AddReturnString("volumeSize", "Size of the (last) volume in voxels, i,j,k");
  m.AddReturnString("sex", "Sex of the subject (one subject; n/a otherwise)");
  return m;
}

std::uint64_t
NonNegative(cf::cli::Context & ctx, const char * name)
{
  const long long v = ctx.GetInteger(name);
  if (v < 0)
  {
    cfThrowMacro("--" << name << ": must not be negative, got " << v);
  }
  return static_cast<std::uint64_t>(v);
}

/** The one-subject outputs and the file each names. */
const std::pair<const char *, std::string cf::HeadPhantomSubjectFiles::*> OneSubjectOutputs[] = {
  { "outputVolume", &cf::HeadPhantomSubjectFiles::Volume },
  { "outputDICOM", &cf::HeadPhantomSubjectFiles::DICOMFolder },
  { "craniumMesh", &cf::HeadPhantomSubjectFiles::Cranium },
  { "mandibleMesh", &cf::HeadPhantomSubjectFiles::Mandible },
  { "skinMesh", &cf::HeadPhantomSubjectFiles::Skin },
  { "craniumTemplateMesh", &cf::HeadPhantomSubjectFiles::CraniumTemplate },
  { "mandibleTemplateMesh", &cf::HeadPhantomSubjectFiles::MandibleTemplate },
  { "faceTemplateMesh", &cf::HeadPhantomSubjectFiles::FaceTemplate },
  { "landmarks", &cf::HeadPhantomSubjectFiles::Landmarks },
  { "subjectDescription", &cf::HeadPhantomSubjectFiles::Description }
};

std::string
SizeText(const std::array<std::size_t, 3> & size)
{
  return std::to_string(size[0]) + "," + std::to_string(size[1]) + "," + std::to_string(size[2]);
}

int
OneSubject(cf::cli::Context & ctx, cf::HeadPhantomCohortWriter * writer)
{
  const std::uint64_t index = writer->GetFirstIndex();
  if (ctx.GetInteger("count") != 1)
  {
    cfThrowMacro("--count: needs --outputDirectory (one-subject outputs hold one subject)");
  }
  cf::HeadPhantomSubjectFiles files;
  for (const auto & [name, file] : OneSubjectOutputs)
  {
    if (ctx.IsSet(name))
    {
      files.*file = ctx.OutputPath(name);
    }
  }
  ctx.Observe(writer, "Subject", "subject " + std::to_string(index) + ": CT volume and ground truth");
  writer->InvokeEvent(itk::StartEvent());
  writer->WriteSubjectFiles(index, files);
  writer->InvokeEvent(itk::EndEvent());
  if (files.NeedsVolume())
  {
    ctx.SetReturn("volumeSize", SizeText(writer->GetLastVolumeSize()));
  }
  ctx.SetReturn("sex", std::string(writer->MakeSubject(index).IsMale() ? "male" : "female"));
  ctx.SetReturn("numberOfSubjectsWritten", 1);
  return 0;
}
} // namespace

int
main(int argc, char * argv[])
{
  const auto description = Describe();
  return cf::cli::Run(argc, argv, description, [](cf::cli::Context & ctx) {
    bool oneSubject = false;
    for (const auto & output : OneSubjectOutputs)
    {
      oneSubject = oneSubject || ctx.IsSet(output.first);
    }
    const bool cohort = ctx.IsSet("outputDirectory");
    const bool templates = ctx.IsSet("templateDirectory");
    if (int(oneSubject) + int(cohort) + int(templates) != 1)
    {
      cfThrowMacro((oneSubject || cohort || templates ? "choose one mode: " : "no output requested: give ")
                   << "one-subject outputs (--outputVolume, --faceTemplate, ...), --outputDirectory (cohort) or "
                      "--templates (generic templates)");
    }
    cf::HeadAnatomy::SetDefaultKind(cf::HeadAnatomyKindFromName(ctx.GetString("anatomy")));
    const std::string meshExtension = "." + ctx.GetString("meshFormat");
    // Every return parameter gets a value in every mode (Slicer shows them all).
    ctx.SetReturn("numberOfSubjectsWritten", 0);
    ctx.SetReturn("numberOfSubjectsSkipped", 0);
    ctx.SetReturn("volumeSize", std::string("0,0,0"));
    ctx.SetReturn("sex", std::string("n/a"));
    if (templates)
    {
      ctx.StartStage("Templates", "the mean subject's template meshes");
      cf::HeadPhantomCohortWriter::WriteTemplates(ctx.OutputPath("templateDirectory"), meshExtension);
      ctx.EndStage();
      return 0;
    }

    auto writer = cf::HeadPhantomCohortWriter::New();
    writer->SetSeed(NonNegative(ctx, "seed"));
    writer->SetFirstIndex(NonNegative(ctx, "index"));
    writer->SetNumberOfSubjects(static_cast<std::uint64_t>(ctx.GetInteger("count")));
    cf::cli::ApplyHeadPhantomAcquisitionOptions(ctx, *writer);
    writer->SetMeshExtension(meshExtension);
    writer->CheckParameters();
    if (oneSubject)
    {
      return OneSubject(ctx, writer);
    }

    writer->SetOutputDirectory(ctx.GetString("outputDirectory"));
    writer->SetVolumeFormat(ctx.GetString("volumeFormat") == "dicom"
                              ? cf::HeadPhantomCohortWriter::VolumeFormatEnum::DICOM
                              : cf::HeadPhantomCohortWriter::VolumeFormatEnum::NRRD);
    writer->SetFullResolutionMeshes(!ctx.GetBoolean("templateResolutionOnly"));
    ctx.Observe(writer, "Cohort", std::to_string(ctx.GetInteger("count")) + " subjects");
    writer->Update();
    ctx.SetReturn("numberOfSubjectsWritten", writer->GetNumberOfSubjectsWritten());
    ctx.SetReturn("numberOfSubjectsSkipped", writer->GetNumberOfSubjectsSkipped());
    ctx.SetReturn("volumeSize", SizeText(writer->GetLastVolumeSize()));
    return 0;
  });
}
