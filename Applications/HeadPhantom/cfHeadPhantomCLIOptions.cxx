// HeadPhantom's acquisition flags: one per field of HeadPhantomCohortWriter::AcquisitionSettings.
#include "cfHeadPhantomCLIOptions.h"

#include "cfCLIOptionGroups.h"
#include "cfMacro.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <variant>

namespace cf
{
namespace cli
{
namespace
{
using Settings = HeadPhantomCohortWriter::AcquisitionSettings;
using Field = std::variant<double Settings::*, bool Settings::*, HeadPhantomCohortWriter::VectorType Settings::*>;

/** Each flag, the field it sets and its range (none when Step is 0). */
struct Flag
{
  const char * Name;
  Field        Member;
  double       Minimum = 0.0, Maximum = 0.0, Step = 0.0;
};
const Flag Flags[] = { { "spacing", &Settings::Spacing, 0.2, 10.0, 0.1 },
                       { "noiseSigma", &Settings::NoiseSigma, 0.0, 2000.0, 1.0 },
                       { "blurSigma", &Settings::BlurSigma, 0.0, 20.0, 0.1 },
                       { "partialVolumeWidth", &Settings::PartialVolumeWidth, 0.0, 20.0, 0.1 },
                       { "vaultCutHeight", &Settings::VaultCutHeight },
                       { "mouthOpening", &Settings::MouthOpeningDegrees, -10.0, 30.0, 0.5 },
                       { "metalArtifacts", &Settings::MetalArtifacts },
                       { "sliceSpacing", &Settings::SliceSpacing, 0.0, 10.0, 0.1 },
                       { "rotation", &Settings::HeadRotationDegrees },
                       { "translation", &Settings::HeadTranslation },
                       { "maxRotation", &Settings::MaximumRotationDegrees, 0.0, 180.0, 1.0 },
                       { "maxTranslation", &Settings::MaximumTranslation, 0.0, 1000.0, 1.0 },
                       { "closedJawFraction", &Settings::ClosedJawFraction, 0.0, 1.0, 0.05 },
                       { "fillingFraction", &Settings::FillingFraction, 0.0, 1.0, 0.05 },
                       { "vertebrae", &Settings::Vertebrae },
                       { "headRest", &Settings::HeadRest } };

/** The flag `name` of its field's kind with its range, its default the field's (none when not finite: "unset"). */
ParameterDescription &
Add(ModuleDescription & m, const char * name, const char * label)
{
  const Settings defaults;
  for (const Flag & flag : Flags)
  {
    if (std::string(flag.Name) != name)
    {
      continue;
    }
    if (const auto f = std::get_if<bool Settings::*>(&flag.Member))
    {
      return m.AddBoolean(name, label).LongFlag(name).Default(defaults.*(*f));
    }
    if (const auto f = std::get_if<HeadPhantomCohortWriter::VectorType Settings::*>(&flag.Member))
    {
      return m.AddDoubleVector(name, label).LongFlag(name).Default(AsDoubleVector(defaults.*(*f)));
    }
    const double value = defaults.*std::get<double Settings::*>(flag.Member);
    auto &       p = m.AddDouble(name, label).LongFlag(name);
    if (std::isfinite(value))
    {
      p.Default(value);
    }
    return flag.Step > 0.0 ? p.Constraints(flag.Minimum, flag.Maximum, flag.Step) : p;
  }
  cfThrowMacro("no acquisition field for --" << name);
}

std::string
Number(double v)
{
  std::ostringstream o;
  o << std::setprecision(3) << v;
  return o.str();
}
} // namespace

void
AddHeadPhantomAcquisitionOptions(ModuleDescription & m)
{
  using Writer = HeadPhantomCohortWriter;
  m.Group("Scanner", "Acquisition of the CT volume");
  Add(m, "spacing", "Spacing (mm)")
    .Description("Voxel spacing (in-plane, and along z unless --sliceSpacing); the field of view covers the whole "
                 "head");
  Add(m, "noiseSigma", "Noise (HU)").Description("Standard deviation of additive Gaussian noise");
  Add(m, "blurSigma", "Blur (mm)").Description("Gaussian point-spread function applied before the noise; 0 = none");
  Add(m, "partialVolumeWidth", "Partial-volume width (mm)")
    .Description("Width of the linear ramp across each surface; 0 = the spacing");
  Add(m, "vaultCutHeight", "Vault cut height (mm)")
    .Description("Nothing above this height (z, LPS mm; the ear canals are at 0) is scanned; unset = whole head");
  Add(m, "mouthOpening", "Mouth opening (degrees)")
    .Description("Every subject's jaw opening about the condylar axis instead of its own (0 to 6 degrees); 0 puts "
                 "the teeth in occlusion, a negative angle presses them together (a closed bite with no gap in the "
                 "CT); unset = each subject's own");
  Add(m, "metalArtifacts", "Metal streaks").Description("Two amalgam fillings with streak artifacts (every subject)");

  m.Group("Scanning conditions",
          "How the head lies in the scanner and what else the CT shows (Documentation/HeadPhantom.md, \"Scanning "
          "conditions\"); meshes and landmarks are written in the volume's (scanner) frame");
  m.AddBoolean("clinical", "Clinical conditions")
    .LongFlag("clinical")
    .Default(false)
    .Description("Preset: rotations up to " + Number(Writer::ClinicalMaximumRotationDegrees) +
                 " degrees and translations up to " + Number(Writer::ClinicalMaximumTranslation) +
                 " mm per axis, closed jaws in " + Number(Writer::ClinicalClosedJawFraction) + " and fillings in " +
                 Number(Writer::ClinicalFillingFraction) +
                 " of the subjects, head-rest and couch, vertebrae; the flags below given too override it");
  Add(m, "sliceSpacing", "Slice spacing (mm)")
    .Description("Spacing along z (anisotropic voxels, e.g. --spacing 0.45 --sliceSpacing 2.5); 0 = --spacing");
  Add(m, "rotation", "Head rotation (degrees)")
    .Description("rx,ry,rz: the head's rotation about x (chin to chest), then y (ear to shoulder), then z (turning "
                 "the face), about the point between the ear canals; added to each subject's draw");
  Add(m, "translation", "Head translation (mm)")
    .Description("x,y,z: the head's offset in the scanner after the rotation (LPS mm); added to each subject's draw");
  Add(m, "maxRotation", "Maximum rotation (degrees)")
    .Description("Per subject, each angle drawn uniform in +-this (from the seed and the index)");
  Add(m, "maxTranslation", "Maximum translation (mm)").Description("Per subject, each offset drawn uniform in +-this");
  Add(m, "closedJawFraction", "Closed-jaw fraction")
    .Description("This fraction of the subjects has a closed bite (teeth pressed together, mouth opening " +
                 Number(Writer::ClosedBiteMouthOpeningDegrees) + " degrees)");
  Add(m, "fillingFraction", "Filling fraction")
    .Description("This fraction of the subjects has two amalgam fillings with streaks");
  Add(m, "vertebrae", "Vertebrae C1-C3")
    .Description("Cervical vertebrae C1-C3 as bone, the atlas touching the occipital condyles (not in the ground "
                 "truth)");
  Add(m, "headRest", "Head-rest and couch")
    .Description("A head-rest trough under the back of the head (the skin pressing into it) on a couch slab, both "
                 "below the bone threshold");
}

void
ApplyHeadPhantomAcquisitionOptions(const Context & ctx, HeadPhantomCohortWriter & writer)
{
  if (ctx.GetBoolean("clinical"))
  {
    writer.SetClinicalScanningConditions();
  }
  Settings       settings = writer.GetAcquisition();
  const Settings defaults;
  for (const Flag & flag : Flags)
  {
    if (const auto f = std::get_if<bool Settings::*>(&flag.Member))
    {
      // A switch can only turn a condition on.
      settings.*(*f) = settings.*(*f) || ctx.GetBoolean(flag.Name);
    }
    else if (const auto f = std::get_if<double Settings::*>(&flag.Member))
    {
      // A flag declared without a default ("unset") applies when it has a value.
      if (std::isfinite(defaults.*(*f)) ? ctx.WasGiven(flag.Name) : ctx.IsSet(flag.Name))
      {
        settings.*(*f) = ctx.GetDouble(flag.Name);
      }
    }
    else if (ctx.WasGiven(flag.Name))
    {
      settings.*std::get<HeadPhantomCohortWriter::VectorType Settings::*>(flag.Member) = GetItkVector(ctx, flag.Name);
    }
  }
  writer.SetAcquisition(settings);
}
} // namespace cli
} // namespace cf
