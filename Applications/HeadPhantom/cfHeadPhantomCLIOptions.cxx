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

/** Each flag and the field it sets. */
const std::pair<const char *, Field> Fields[] = { { "spacing", &Settings::Spacing },
                                                  { "noiseSigma", &Settings::NoiseSigma },
                                                  { "blurSigma", &Settings::BlurSigma },
                                                  { "partialVolumeWidth", &Settings::PartialVolumeWidth },
                                                  { "vaultCutHeight", &Settings::VaultCutHeight },
                                                  { "mouthOpening", &Settings::MouthOpeningDegrees },
                                                  { "metalArtifacts", &Settings::MetalArtifacts },
                                                  { "sliceSpacing", &Settings::SliceSpacing },
                                                  { "rotation", &Settings::HeadRotationDegrees },
                                                  { "translation", &Settings::HeadTranslation },
                                                  { "maxRotation", &Settings::MaximumRotationDegrees },
                                                  { "maxTranslation", &Settings::MaximumTranslation },
                                                  { "closedJawFraction", &Settings::ClosedJawFraction },
                                                  { "fillingFraction", &Settings::FillingFraction },
                                                  { "vertebrae", &Settings::Vertebrae },
                                                  { "headRest", &Settings::HeadRest } };

/** The flag `name` of its field's kind, its default the field's (none when not finite: "unset"). */
ParameterDescription &
Add(ModuleDescription & m, const char * name, const char * label)
{
  const Settings defaults;
  for (const auto & [flag, field] : Fields)
  {
    if (std::string(flag) != name)
    {
      continue;
    }
    if (const auto f = std::get_if<double Settings::*>(&field))
    {
      auto & p = m.AddDouble(name, label).LongFlag(name);
      return std::isfinite(defaults.**f) ? p.Default(defaults.**f) : p;
    }
    if (const auto f = std::get_if<bool Settings::*>(&field))
    {
      return m.AddBoolean(name, label).LongFlag(name).Default(defaults.**f);
    }
    const auto f = std::get<HeadPhantomCohortWriter::VectorType Settings::*>(field);
    return m.AddDoubleVector(name, label).LongFlag(name).Default(AsDoubleVector(defaults.*f));
  }
  cfThrowMacro("HeadPhantom: no acquisition field for --" << name);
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
    .Constraints(0.2, 10.0, 0.1)
    .Description("Voxel spacing (in-plane, and along z unless --sliceSpacing); the field of view covers the whole "
                 "head");
  Add(m, "noiseSigma", "Noise (HU)")
    .Constraints(0.0, 2000.0, 1.0)
    .Description("Standard deviation of additive Gaussian noise");
  Add(m, "blurSigma", "Blur (mm)")
    .Constraints(0.0, 20.0, 0.1)
    .Description("Gaussian point-spread function applied before the noise; 0 = none");
  Add(m, "partialVolumeWidth", "Partial-volume width (mm)")
    .Constraints(0.0, 20.0, 0.1)
    .Description("Width of the linear ramp across each surface; 0 = the spacing");
  Add(m, "vaultCutHeight", "Vault cut height (mm)")
    .Description("Nothing above this height (z, LPS mm; the ear canals are at 0) is scanned; unset = whole head");
  Add(m, "mouthOpening", "Mouth opening (degrees)")
    .Constraints(-10.0, 30.0, 0.5)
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
    .Constraints(0.0, 10.0, 0.1)
    .Description("Spacing along z (anisotropic voxels, e.g. --spacing 0.45 --sliceSpacing 2.5); 0 = --spacing");
  Add(m, "rotation", "Head rotation (degrees)")
    .Description("rx,ry,rz: the head's rotation about x (chin to chest), then y (ear to shoulder), then z (turning "
                 "the face), about the point between the ear canals; added to each subject's draw");
  Add(m, "translation", "Head translation (mm)")
    .Description("x,y,z: the head's offset in the scanner after the rotation (LPS mm); added to each subject's draw");
  Add(m, "maxRotation", "Maximum rotation (degrees)")
    .Constraints(0.0, 180.0, 1.0)
    .Description("Per subject, each angle drawn uniform in +-this (from the seed and the index)");
  Add(m, "maxTranslation", "Maximum translation (mm)")
    .Constraints(0.0, 1000.0, 1.0)
    .Description("Per subject, each offset drawn uniform in +-this");
  Add(m, "closedJawFraction", "Closed-jaw fraction")
    .Constraints(0.0, 1.0, 0.05)
    .Description("This fraction of the subjects has a closed bite (teeth pressed together, mouth opening " +
                 Number(Writer::ClosedBiteMouthOpeningDegrees) + " degrees)");
  Add(m, "fillingFraction", "Filling fraction")
    .Constraints(0.0, 1.0, 0.05)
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
  Settings settings = writer.GetAcquisition();
  for (const auto & [name, field] : Fields)
  {
    if (const auto f = std::get_if<bool Settings::*>(&field))
    {
      // A switch can only turn a condition on.
      settings.** f = settings.**f || ctx.GetBoolean(name);
    }
    else if (const auto f = std::get_if<double Settings::*>(&field))
    {
      // A flag without a default (unset = off) applies when it has a value.
      if (std::isfinite(Settings().**f) ? ctx.WasGiven(name) : ctx.IsSet(name))
      {
        settings.** f = ctx.GetDouble(name);
      }
    }
    else if (ctx.WasGiven(name))
    {
      settings.*std::get<HeadPhantomCohortWriter::VectorType Settings::*>(field) = GetItkVector(ctx, name);
    }
  }
  writer.SetAcquisition(settings);
}
} // namespace cli
} // namespace cf
