// HeadPhantom: synthetic head CT volumes with ground truth (one subject, a cohort, or the generic templates).
// A thin shell over cf::HeadPhantomCohortWriter (Modules/Phantom); user guide: Documentation/HeadPhantom.md.
#include "cfCLIModule.h"
#include "cfCLIOptionGroups.h"
#include "cfHeadAnatomy.h"
#include "cfHeadPhantomCohortWriter.h"
#include "cfMacro.h"
#include "cfMeshIO.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace
{
std::string
Number(double v)
{
  std::ostringstream o;
  o << std::setprecision(3) << v;
  return o.str();
}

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
  m.Title("Head Phantom")
    .Category("CranioFace")
    .Description("Synthetic head CT volumes (Hounsfield units) with exact ground truth: cranium, mandible and "
                 "skin meshes in dense correspondence, 36 landmarks, face regions and anthropometric measures. "
                 "Writes one subject (outputs chosen one by one), a cohort (one complete folder per subject, "
                 "resumable) or the generic templates (the mean subject's template meshes).")
    .Version("0.1.0")
    .Contributor("CranioFace developers")
    .License("Apache-2.0");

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

  m.Group("Scanner", "Acquisition of the CT volume");
  m.AddDouble("spacing", "Spacing (mm)")
    .LongFlag("spacing")
    .Default(defaults->GetSpacing())
    .Constraints(0.2, 10.0, 0.1)
    .Description("Voxel spacing (in-plane, and along z unless --sliceSpacing); the field of view covers the whole "
                 "head");
  m.AddDouble("noiseSigma", "Noise (HU)")
    .LongFlag("noiseSigma")
    .Default(defaults->GetNoiseSigma())
    .Constraints(0.0, 2000.0, 1.0)
    .Description("Standard deviation of additive Gaussian noise");
  m.AddDouble("blurSigma", "Blur (mm)")
    .LongFlag("blurSigma")
    .Default(defaults->GetBlurSigma())
    .Constraints(0.0, 20.0, 0.1)
    .Description("Gaussian point-spread function applied before the noise; 0 = none");
  m.AddDouble("partialVolumeWidth", "Partial-volume width (mm)")
    .LongFlag("partialVolumeWidth")
    .Default(defaults->GetPartialVolumeWidth())
    .Constraints(0.0, 20.0, 0.1)
    .Description("Width of the linear ramp across each surface; 0 = the spacing");
  m.AddDouble("vaultCutHeight", "Vault cut height (mm)")
    .LongFlag("vaultCutHeight")
    .Description("Nothing above this height (z, LPS mm; the ear canals are at 0) is scanned; unset = whole head");
  m.AddDouble("mouthOpening", "Mouth opening (degrees)")
    .LongFlag("mouthOpening")
    .Constraints(-10.0, 30.0, 0.5)
    .Description("Every subject's jaw opening about the condylar axis instead of its own (0 to 6 degrees); 0 puts "
                 "the teeth in occlusion, a negative angle presses them together (a closed bite with no gap in the "
                 "CT); unset = each subject's own");
  m.AddBoolean("metalArtifacts", "Metal streaks")
    .LongFlag("metalArtifacts")
    .Default(defaults->GetMetalArtifacts())
    .Description("Two amalgam fillings with streak artifacts (every subject)");

  m.Group("Scanning conditions",
          "How the head lies in the scanner and what else the CT shows (Documentation/HeadPhantom.md, \"Scanning "
          "conditions\"); meshes and landmarks are written in the volume's (scanner) frame");
  m.AddBoolean("clinical", "Clinical conditions")
    .LongFlag("clinical")
    .Default(false)
    .Description("Preset: rotations up to " + Number(cf::HeadPhantomCohortWriter::ClinicalMaximumRotationDegrees) +
                 " degrees and translations up to " + Number(cf::HeadPhantomCohortWriter::ClinicalMaximumTranslation) +
                 " mm per axis, closed jaws in " + Number(cf::HeadPhantomCohortWriter::ClinicalClosedJawFraction) +
                 " and fillings in " + Number(cf::HeadPhantomCohortWriter::ClinicalFillingFraction) +
                 " of the subjects, head-rest and couch, vertebrae; the flags below given too override it");
  m.AddDouble("sliceSpacing", "Slice spacing (mm)")
    .LongFlag("sliceSpacing")
    .Default(defaults->GetSliceSpacing())
    .Constraints(0.0, 10.0, 0.1)
    .Description("Spacing along z (anisotropic voxels, e.g. --spacing 0.45 --sliceSpacing 2.5); 0 = --spacing");
  m.AddDoubleVector("rotation", "Head rotation (degrees)")
    .LongFlag("rotation")
    .Default(cf::cli::AsDoubleVector(defaults->GetHeadRotationDegrees()))
    .Description("rx,ry,rz: the head's rotation about x (chin to chest), then y (ear to shoulder), then z (turning "
                 "the face), about the point between the ear canals; added to each subject's draw");
  m.AddDoubleVector("translation", "Head translation (mm)")
    .LongFlag("translation")
    .Default(cf::cli::AsDoubleVector(defaults->GetHeadTranslation()))
    .Description("x,y,z: the head's offset in the scanner after the rotation (LPS mm); added to each subject's draw");
  m.AddDouble("maxRotation", "Maximum rotation (degrees)")
    .LongFlag("maxRotation")
    .Default(defaults->GetMaximumRotationDegrees())
    .Constraints(0.0, 180.0, 1.0)
    .Description("Per subject, each angle drawn uniform in +-this (from the seed and the index)");
  m.AddDouble("maxTranslation", "Maximum translation (mm)")
    .LongFlag("maxTranslation")
    .Default(defaults->GetMaximumTranslation())
    .Constraints(0.0, 1000.0, 1.0)
    .Description("Per subject, each offset drawn uniform in +-this");
  m.AddDouble("closedJawFraction", "Closed-jaw fraction")
    .LongFlag("closedJawFraction")
    .Default(defaults->GetClosedJawFraction())
    .Constraints(0.0, 1.0, 0.05)
    .Description("This fraction of the subjects has a closed bite (teeth pressed together, mouth opening " +
                 Number(cf::HeadPhantomCohortWriter::ClosedBiteMouthOpeningDegrees) + " degrees)");
  m.AddDouble("fillingFraction", "Filling fraction")
    .LongFlag("fillingFraction")
    .Default(defaults->GetFillingFraction())
    .Constraints(0.0, 1.0, 0.05)
    .Description("This fraction of the subjects has two amalgam fillings with streaks");
  m.AddBoolean("vertebrae", "Vertebrae C1-C3")
    .LongFlag("vertebrae")
    .Default(defaults->GetVertebrae())
    .Description("Cervical vertebrae C1-C3 as bone, the atlas touching the occipital condyles (not in the ground "
                 "truth)");
  m.AddBoolean("headRest", "Head-rest and couch")
    .LongFlag("headRest")
    .Default(defaults->GetHeadRest())
    .Description("A head-rest trough under the back of the head (the skin pressing into it) on a couch slab, both "
                 "below the bone threshold");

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

/** The scanning conditions a flag given on the command line sets over the --clinical preset. */
const std::pair<const char *, void (cf::HeadPhantomCohortWriter::*)(double)> PresetOverrides[] = {
  { "sliceSpacing", &cf::HeadPhantomCohortWriter::SetSliceSpacing },
  { "maxRotation", &cf::HeadPhantomCohortWriter::SetMaximumRotationDegrees },
  { "maxTranslation", &cf::HeadPhantomCohortWriter::SetMaximumTranslation },
  { "closedJawFraction", &cf::HeadPhantomCohortWriter::SetClosedJawFraction },
  { "fillingFraction", &cf::HeadPhantomCohortWriter::SetFillingFraction }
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
    writer->SetSpacing(ctx.GetDouble("spacing"));
    writer->SetNoiseSigma(ctx.GetDouble("noiseSigma"));
    writer->SetBlurSigma(ctx.GetDouble("blurSigma"));
    writer->SetPartialVolumeWidth(ctx.GetDouble("partialVolumeWidth"));
    if (ctx.IsSet("vaultCutHeight"))
    {
      writer->SetVaultCutHeight(ctx.GetDouble("vaultCutHeight"));
    }
    writer->SetMetalArtifacts(ctx.GetBoolean("metalArtifacts"));
    if (ctx.IsSet("mouthOpening"))
    {
      writer->SetMouthOpeningDegrees(ctx.GetDouble("mouthOpening"));
    }
    if (ctx.GetBoolean("clinical"))
    {
      writer->SetClinicalScanningConditions();
    }
    // A flag given on the command line overrides the preset; without the preset its default is the writer's.
    for (const auto & [name, set] : PresetOverrides)
    {
      if (ctx.WasGiven(name))
      {
        (writer->*set)(ctx.GetDouble(name));
      }
    }
    writer->SetHeadRotationDegrees(cf::cli::GetItkVector(ctx, "rotation"));
    writer->SetHeadTranslation(cf::cli::GetItkVector(ctx, "translation"));
    if (ctx.GetBoolean("vertebrae"))
    {
      writer->SetVertebrae(true);
    }
    if (ctx.GetBoolean("headRest"))
    {
      writer->SetHeadRest(true);
    }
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
