#include "cfHeadPhantomCohortWriter.h"

#include "cfHeadAnatomy.h"
#include "cfStringUtilities.h"

#include "cfHeadPhantomImageSource.h"
#include "cfImageIO.h"
#include "cfLandmarkIO.h"
#include "cfMacro.h"
#include "cfMeshIO.h"
#include "cfTemporaryOutputPath.h"

#include "itkSmoothingRecursiveGaussianImageFilter.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace cf
{
namespace
{
std::uint64_t
SplitMix64(std::uint64_t x)
{
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double
Uniform(std::uint64_t h)
{
  return (static_cast<double>(h >> 11) + 0.5) * (1.0 / 9007199254740992.0); // (0, 1)
}

/** A DICOM UID under the UUID-derived root 2.25 (ITU-T X.667), reproducible from the subject. */
std::string
DerivedUID(std::uint64_t a, std::uint64_t b, std::uint64_t kind)
{
  const std::uint64_t h = SplitMix64(SplitMix64(SplitMix64(a) ^ b) ^ kind);
  return "2.25." + std::to_string(h | 1ULL); // never a leading-zero component
}

const char *
SurfaceName(CraniofacialPart part)
{
  return part == CraniofacialPart::Face ? "skin" : CraniofacialPartName(part);
}

/** Writes a copy without the internal search directions (meaningless outside the phantom). */
void
WriteCleanMesh(const TriangleMesh * mesh, const std::string & path)
{
  auto copy = TriangleMesh::New();
  copy->DeepCopy(mesh);
  if (copy->HasPointData(HeadPhantomCanonicalMeshes::SearchDirectionName))
  {
    copy->RemovePointData(HeadPhantomCanonicalMeshes::SearchDirectionName);
  }
  WriteMesh(copy, path);
}

nlohmann::json
Number(double v)
{
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

void
WriteJSON(const nlohmann::json & j, const std::string & path)
{
  std::ofstream out(path);
  out << j.dump(2) << '\n';
  out.close();
  if (!out)
  {
    cfThrowMacro(path << ": cannot write");
  }
}

bool
ProcessIsAlive(long pid)
{
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

/** Removes `.subject_*.tmp-<pid>-<n>` folders left by runs that were killed (their process is gone). */
void
RemoveStaleTemporaries(const fs::path & dir)
{
  std::error_code ec;
  for (const auto & e : fs::directory_iterator(dir, ec))
  {
    const std::string name = e.path().filename().string();
    const auto        tmp = name.find(".tmp-");
    if (name.rfind(".subject_", 0) != 0 || tmp == std::string::npos || !e.is_directory(ec))
    {
      continue;
    }
    const long pid = std::strtol(name.c_str() + tmp + 5, nullptr, 10);
    if (!ProcessIsAlive(pid))
    {
      fs::remove_all(e.path(), ec);
    }
  }
}
} // namespace

HeadPhantomCohortWriter::HeadPhantomCohortWriter()
{
  // Not a pipeline filter: Update() writes files and produces no data object.
  this->SetNumberOfRequiredInputs(0);
  this->SetNumberOfRequiredOutputs(0);
}

std::string
HeadPhantomCohortWriter::SubjectFolderName(std::uint64_t index)
{
  std::ostringstream s;
  s << "subject_" << std::setw(5) << std::setfill('0') << index;
  return s.str();
}

void
HeadPhantomCohortWriter::CheckParameters() const
{
  if (!(m_Acquisition.Spacing > 0.0) || !std::isfinite(m_Acquisition.Spacing))
  {
    cfThrowMacro("spacing: must be a positive number of mm, got " << m_Acquisition.Spacing);
  }
  if (m_Acquisition.Spacing < 0.2)
  {
    cfThrowMacro("spacing: " << m_Acquisition.Spacing
                             << " mm would need over 2 G voxels for a head; use 0.2 mm or more");
  }
  if (!(m_Acquisition.NoiseSigma >= 0.0) || !std::isfinite(m_Acquisition.NoiseSigma))
  {
    cfThrowMacro("noiseSigma: must be zero or positive (HU), got " << m_Acquisition.NoiseSigma);
  }
  if (!(m_Acquisition.BlurSigma >= 0.0) || !std::isfinite(m_Acquisition.BlurSigma))
  {
    cfThrowMacro("blurSigma: must be zero or positive (mm), got " << m_Acquisition.BlurSigma);
  }
  if (!(m_Acquisition.PartialVolumeWidth >= 0.0) || !std::isfinite(m_Acquisition.PartialVolumeWidth))
  {
    cfThrowMacro("partialVolumeWidth: must be zero or positive (mm), got " << m_Acquisition.PartialVolumeWidth);
  }
  if (std::isnan(m_Acquisition.VaultCutHeight))
  {
    cfThrowMacro("vaultCutHeight: not a number");
  }
  if (!(m_Acquisition.SliceSpacing >= 0.0) || !std::isfinite(m_Acquisition.SliceSpacing) ||
      (m_Acquisition.SliceSpacing > 0.0 && m_Acquisition.SliceSpacing < 0.2))
  {
    cfThrowMacro("sliceSpacing: must be 0 (the spacing) or at least 0.2 mm, got " << m_Acquisition.SliceSpacing);
  }
  for (unsigned int i = 0; i < 3; ++i)
  {
    if (!std::isfinite(m_Acquisition.HeadRotationDegrees[i]))
    {
      cfThrowMacro("rotation: must be three finite angles (degrees), got " << m_Acquisition.HeadRotationDegrees);
    }
    if (!std::isfinite(m_Acquisition.HeadTranslation[i]))
    {
      cfThrowMacro("translation: must be three finite offsets (mm), got " << m_Acquisition.HeadTranslation);
    }
  }
  if (!(m_Acquisition.MaximumRotationDegrees >= 0.0 && m_Acquisition.MaximumRotationDegrees <= 180.0))
  {
    cfThrowMacro("maxRotation: must lie within 0 to 180 degrees, got " << m_Acquisition.MaximumRotationDegrees);
  }
  if (!(m_Acquisition.MaximumTranslation >= 0.0) || !std::isfinite(m_Acquisition.MaximumTranslation))
  {
    cfThrowMacro("maxTranslation: must be zero or positive (mm), got " << m_Acquisition.MaximumTranslation);
  }
  if (!(m_Acquisition.ClosedJawFraction >= 0.0 && m_Acquisition.ClosedJawFraction <= 1.0))
  {
    cfThrowMacro("closedJawFraction: must lie within 0 to 1, got " << m_Acquisition.ClosedJawFraction);
  }
  if (!(m_Acquisition.FillingFraction >= 0.0 && m_Acquisition.FillingFraction <= 1.0))
  {
    cfThrowMacro("fillingFraction: must lie within 0 to 1, got " << m_Acquisition.FillingFraction);
  }
  if (m_NumberOfSubjects == 0)
  {
    cfThrowMacro("count: at least one subject is needed, got 0");
  }
  if (m_FirstIndex > std::numeric_limits<std::uint64_t>::max() - m_NumberOfSubjects)
  {
    cfThrowMacro("index: " << m_FirstIndex << " + count " << m_NumberOfSubjects << " overflows");
  }
  if (!MeshFileWriterExtensionIsKnown(m_MeshExtension))
  {
    cfThrowMacro("meshExtension: '" << m_MeshExtension << "' is not one of .vtk, .vtp, .stl, .ply, .obj");
  }
}

bool
HeadPhantomCohortWriter::MeshFileWriterExtensionIsKnown(const std::string & ext)
{
  const std::string e = ToLower(ext);
  return e == ".vtk" || e == ".vtp" || e == ".stl" || e == ".ply" || e == ".obj";
}

void
HeadPhantomCohortWriter::SetClinicalScanningConditions()
{
  this->SetMaximumRotationDegrees(ClinicalMaximumRotationDegrees);
  this->SetMaximumTranslation(ClinicalMaximumTranslation);
  this->SetClosedJawFraction(ClinicalClosedJawFraction);
  this->SetFillingFraction(ClinicalFillingFraction);
  this->SetHeadRest(true);
  this->SetVertebrae(true);
}

void
HeadPhantomCohortWriter::SetAcquisition(const AcquisitionSettings & settings)
{
  m_Acquisition = settings;
  this->Modified();
}

bool
HeadPhantomCohortWriter::HasScanningConditions() const
{
  const itk::Vector<double, 3> zero(0.0);
  return m_Acquisition.HeadRotationDegrees != zero || m_Acquisition.HeadTranslation != zero ||
         m_Acquisition.MaximumRotationDegrees > 0.0 || m_Acquisition.MaximumTranslation > 0.0 ||
         m_Acquisition.ClosedJawFraction > 0.0 || m_Acquisition.FillingFraction > 0.0 || m_Acquisition.Vertebrae ||
         m_Acquisition.HeadRest || m_Acquisition.SliceSpacing > 0.0;
}

HeadPhantomCohortWriter::ScanningConditions
HeadPhantomCohortWriter::GetScanningConditions(std::uint64_t index) const
{
  // Counter-based: every draw is a hash of (seed, index, what), so a subject's conditions do not depend on FirstIndex,
  // the count or the order of the subjects.
  const std::uint64_t key = SplitMix64(m_Seed ^ 0x7363616e636f6e64ULL); // "scancond"
  auto uniform = [key, index](std::uint64_t what) { return Uniform(SplitMix64(SplitMix64(key ^ index) ^ what)); };
  ScanningConditions c;
  for (int i = 0; i < 3; ++i)
  {
    c.Pose.RotationDegrees[i] =
      m_Acquisition.HeadRotationDegrees[i] + (m_Acquisition.MaximumRotationDegrees > 0.0
                                                ? m_Acquisition.MaximumRotationDegrees * (2.0 * uniform(1 + i) - 1.0)
                                                : 0.0);
    c.Pose.Translation[i] =
      m_Acquisition.HeadTranslation[i] +
      (m_Acquisition.MaximumTranslation > 0.0 ? m_Acquisition.MaximumTranslation * (2.0 * uniform(4 + i) - 1.0) : 0.0);
  }
  // Low-discrepancy fractions: frac(u + index * alpha) < fraction, u from the seed, alpha irrational (the golden
  // ratio's and sqrt(2)'s fractional parts, so that the two conditions are not correlated).
  auto share = [key](std::uint64_t what, double alpha, std::uint64_t index, double fraction) {
    const double u = Uniform(SplitMix64(key ^ what));
    const double t = std::fmod(u + std::fmod(static_cast<double>(index) * alpha, 1.0), 1.0);
    return t < fraction;
  };
  c.ClosedBite = share(11, 0.6180339887498949, index, m_Acquisition.ClosedJawFraction);
  c.Fillings = m_Acquisition.MetalArtifacts || share(12, 0.4142135623730950, index, m_Acquisition.FillingFraction);
  c.Vertebrae = m_Acquisition.Vertebrae;
  c.HeadRest = m_Acquisition.HeadRest;
  return c;
}

HeadPhantomSubject
HeadPhantomCohortWriter::MakeSubject(std::uint64_t index) const
{
  HeadPhantomSubject       subject(m_Seed, index);
  const ScanningConditions c = this->GetScanningConditions(index);
  if (c.ClosedBite)
  {
    subject.SetMouthOpeningDegrees(ClosedBiteMouthOpeningDegrees);
  }
  else if (!std::isnan(m_Acquisition.MouthOpeningDegrees))
  {
    subject.SetMouthOpeningDegrees(m_Acquisition.MouthOpeningDegrees);
  }
  subject.SetVertebrae(c.Vertebrae);
  return subject;
}

HeadPhantomGroundTruth
HeadPhantomCohortWriter::ComputeGroundTruth(std::uint64_t index, bool fullResolution) const
{
  HeadPhantomGroundTruth truth = HeadPhantomGroundTruth::Compute(this->MakeSubject(index), fullResolution);
  truth.ApplyPose(this->GetScanningConditions(index).Pose);
  return truth;
}

HeadPhantomCohortWriter::ImageType::Pointer
HeadPhantomCohortWriter::RenderVolume(std::uint64_t index, float progressStart, float progressEnd)
{
  this->CheckParameters();
  const ScanningConditions conditions = this->GetScanningConditions(index);
  auto                     source = HeadPhantomImageSource::New();
  source->SetSeed(m_Seed);
  source->SetSubjectIndex(index);
  HeadPhantomImageSource::SpacingType spacing;
  spacing.Fill(m_Acquisition.Spacing);
  if (m_Acquisition.SliceSpacing > 0.0)
  {
    spacing[2] = m_Acquisition.SliceSpacing;
  }
  source->SetSpacing(spacing);
  source->SetPartialVolumeWidth(m_Acquisition.PartialVolumeWidth);
  source->SetVaultCutHeight(m_Acquisition.VaultCutHeight);
  source->SetMetalArtifacts(conditions.Fillings);
  source->SetMouthOpeningDegrees(conditions.ClosedBite ? ClosedBiteMouthOpeningDegrees
                                                       : m_Acquisition.MouthOpeningDegrees);
  source->SetHeadPose(conditions.Pose);
  source->SetVertebrae(conditions.Vertebrae);
  source->SetHeadRest(conditions.HeadRest);
  // With blur the noise is added after it (own generator), as the detector noise of a real scanner is not
  // blurred by the focal spot.
  const bool blur = m_Acquisition.BlurSigma > 0.0;
  source->SetNoiseSigma(blur ? 0.0 : m_Acquisition.NoiseSigma);
  const float renderEnd = blur ? progressStart + 0.8f * (progressEnd - progressStart) : progressEnd;
  source->AddObserver(itk::ProgressEvent(), [this, &source, progressStart, renderEnd](const itk::EventObject &) {
    this->UpdateProgress(progressStart + (renderEnd - progressStart) * source->GetProgress());
  });
  source->Update();
  ImageType::Pointer image = source->GetOutput();
  image->DisconnectPipeline();
  for (unsigned int d = 0; d < 3; ++d)
  {
    m_LastVolumeSize[d] = image->GetLargestPossibleRegion().GetSize(d);
  }
  if (!blur)
  {
    return image;
  }

  using BlurType = itk::SmoothingRecursiveGaussianImageFilter<ImageType, ImageType>;
  auto smoother = BlurType::New();
  smoother->SetInput(image);
  smoother->SetSigma(m_Acquisition.BlurSigma);
  smoother->Update();
  ImageType::Pointer blurred = smoother->GetOutput();
  blurred->DisconnectPipeline();
  this->UpdateProgress(progressStart + 0.9f * (progressEnd - progressStart));

  if (m_Acquisition.NoiseSigma > 0.0)
  {
    // Counter-based (keyed by seed, subject and voxel), so the values do not depend on the thread count.
    const std::uint64_t key = SplitMix64(SplitMix64(m_Seed ^ 0x626c75726e6f6973ULL) ^ index);
    short *             v = blurred->GetBufferPointer();
    const std::size_t   n = blurred->GetBufferedRegion().GetNumberOfPixels();
    for (std::size_t i = 0; i < n; ++i)
    {
      if (v[i] == HeadPhantomImageSource::PaddingValue)
      {
        continue;
      }
      const std::uint64_t h = SplitMix64(key ^ (2 * i));
      const double g = std::sqrt(-2.0 * std::log(Uniform(h))) * std::cos(6.283185307179586 * Uniform(SplitMix64(h)));
      const double x = std::round(v[i] + m_Acquisition.NoiseSigma * g);
      v[i] = static_cast<short>(std::clamp(x, -32768.0, 32767.0));
    }
  }
  this->UpdateProgress(progressEnd);
  return blurred;
}

void
HeadPhantomCohortWriter::WriteLandmarks(const HeadPhantomGroundTruth & truth, const std::string & path)
{
  LandmarkSet set;
  set.Name = "PhantomLandmarks";
  for (size_t k = 0; k < truth.Landmarks.size(); ++k)
  {
    const Landmark &   l = truth.Landmarks[k];
    std::ostringstream d;
    d << l.Description << " (" << SurfaceName(CraniofacialPartFromName(l.Segment)) << " vertex " << l.Vertex
      << ", template vertex " << truth.TemplateLandmarks[k].Vertex << ")";
    set.Add(l.Label, l.Position, d.str());
  }
  cf::WriteLandmarks(set, path, CoordinateSystem::LPS);
}

std::string
HeadPhantomCohortWriter::ScannerDescription() const
{
  nlohmann::json s;
  s["spacing"] = m_Acquisition.Spacing;
  s["noiseSigma"] = m_Acquisition.NoiseSigma;
  s["blurSigma"] = m_Acquisition.BlurSigma;
  s["partialVolumeWidth"] = m_Acquisition.PartialVolumeWidth;
  s["vaultCutHeight"] = Number(m_Acquisition.VaultCutHeight);
  s["metalArtifacts"] = m_Acquisition.MetalArtifacts;
  if (!std::isnan(m_Acquisition.MouthOpeningDegrees))
  {
    s["mouthOpeningDegrees"] = m_Acquisition.MouthOpeningDegrees;
  }
  // The scanning conditions only when asked for, so that a cohort without them has the description it always had.
  if (this->HasScanningConditions())
  {
    nlohmann::json c;
    c["sliceSpacing"] = m_Acquisition.SliceSpacing;
    c["headRotationDegrees"] = { m_Acquisition.HeadRotationDegrees[0],
                                 m_Acquisition.HeadRotationDegrees[1],
                                 m_Acquisition.HeadRotationDegrees[2] };
    c["headTranslation"] = { m_Acquisition.HeadTranslation[0],
                             m_Acquisition.HeadTranslation[1],
                             m_Acquisition.HeadTranslation[2] };
    c["maximumRotationDegrees"] = m_Acquisition.MaximumRotationDegrees;
    c["maximumTranslation"] = m_Acquisition.MaximumTranslation;
    c["closedJawFraction"] = m_Acquisition.ClosedJawFraction;
    c["fillingFraction"] = m_Acquisition.FillingFraction;
    c["vertebrae"] = m_Acquisition.Vertebrae;
    c["headRest"] = m_Acquisition.HeadRest;
    s["scanningConditions"] = c;
  }
  s["volumeFormat"] = m_VolumeFormat == VolumeFormatEnum::DICOM ? "dicom" : "nrrd";
  s["fullResolutionMeshes"] = m_FullResolutionMeshes;
  s["meshExtension"] = m_MeshExtension;
  return s.dump();
}

void
HeadPhantomCohortWriter::WriteSubjectDescription(const HeadPhantomSubject & subject, std::uint64_t index,
                                                 const HeadPhantomGroundTruth & truth, const ImageType * volume,
                                                 const std::string & path) const
{
  nlohmann::json j;
  j["format"] = "CranioFace phantom subject";
  j["formatVersion"] = 1;
  j["coordinateSystem"] = "LPS";
  j["units"] = "mm";
  j["anatomy"] = HeadAnatomy::Instance().GetSignature();
  j["seed"] = m_Seed;
  j["index"] = index;
  j["sex"] = subject.IsMale() ? "male" : "female";
  j["sexScore"] = subject.GetSexScore();
  j["age"] = subject.GetAge();
  j["bmi"] = subject.GetBodyMassIndex();
  j["mouthOpeningDegrees"] = subject.GetMouthOpeningDegrees();
  nlohmann::json latent = nlohmann::json::array();
  const auto &   factors = HeadPhantomLatentModel::GetFactors();
  const auto &   z = subject.GetLatentVector();
  for (std::size_t i = 0; i < factors.size(); ++i)
  {
    latent.push_back({ { "name", factors[i].Name },
                       { "value", z[static_cast<Eigen::Index>(i)] },
                       { "skull", factors[i].Skull },
                       { "description", factors[i].Description } });
  }
  j["latent"] = latent;
  nlohmann::json measures = nlohmann::json::object();
  for (const auto & m : truth.Measures)
  {
    measures[m.first] = Number(m.second);
  }
  j["measures"] = measures;
  j["scanner"] = nlohmann::json::parse(this->ScannerDescription());
  if (this->HasScanningConditions())
  {
    // Everything in the folder is in the scanner frame (the volume's); this maps the anatomical frame onto it.
    const ScanningConditions c = this->GetScanningConditions(index);
    const Eigen::Matrix4d    m = c.Pose.Matrix();
    nlohmann::json           sc;
    sc["rotationDegrees"] = { c.Pose.RotationDegrees.x(), c.Pose.RotationDegrees.y(), c.Pose.RotationDegrees.z() };
    sc["rotationOrder"] = "x, then y, then z about the scanner axes: R = Rz * Ry * Rx";
    sc["translation"] = { c.Pose.Translation.x(), c.Pose.Translation.y(), c.Pose.Translation.z() };
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 4; ++r)
    {
      rows.push_back({ m(r, 0), m(r, 1), m(r, 2), m(r, 3) });
    }
    sc["anatomicalToScanner"] = rows;
    sc["frame"] = "meshes, landmarks and volume are in the scanner frame; anatomical = R^T (scanner - translation)";
    sc["closedBite"] = c.ClosedBite;
    sc["fillings"] = c.Fillings;
    sc["vertebrae"] = c.Vertebrae;
    sc["headRest"] = c.HeadRest;
    j["scanningConditions"] = sc;
  }
  if (volume != nullptr)
  {
    const auto &   r = volume->GetLargestPossibleRegion();
    nlohmann::json v;
    v["size"] = { r.GetSize(0), r.GetSize(1), r.GetSize(2) };
    v["spacing"] = { volume->GetSpacing()[0], volume->GetSpacing()[1], volume->GetSpacing()[2] };
    v["origin"] = { volume->GetOrigin()[0], volume->GetOrigin()[1], volume->GetOrigin()[2] };
    nlohmann::json d = nlohmann::json::array();
    for (unsigned int row = 0; row < 3; ++row)
    {
      d.push_back({ volume->GetDirection()[row][0], volume->GetDirection()[row][1], volume->GetDirection()[row][2] });
    }
    v["direction"] = d;
    v["units"] = "HU";
    j["volume"] = v;
  }
  // The folder's files, so a reader finds them without knowing the naming rules.
  nlohmann::json  files = nlohmann::json::object();
  std::error_code ec;
  const fs::path  folder = fs::path(path).parent_path();
  for (const auto & e : fs::directory_iterator(folder.empty() ? fs::path(".") : folder, ec))
  {
    const std::string name = e.path().filename().string();
    if (name[0] != '.' && name != fs::path(path).filename().string())
    {
      files[name.substr(0, name.find('.'))] = name; // landmarks.mrk.json -> landmarks
    }
  }
  if (!files.empty())
  {
    j["files"] = files;
  }
  WriteJSON(j, path);
}

void
HeadPhantomCohortWriter::WriteSubject(std::uint64_t index, const std::string & folder, float progressStart,
                                      float progressEnd)
{
  const fs::path          dir(folder);
  const std::string &     ext = m_MeshExtension;
  HeadPhantomSubjectFiles files;
  (m_VolumeFormat == VolumeFormatEnum::DICOM ? files.DICOMFolder : files.Volume) =
    (dir / (m_VolumeFormat == VolumeFormatEnum::DICOM ? "ct_dicom" : "ct.nrrd")).string();
  if (m_FullResolutionMeshes)
  {
    files.Cranium = (dir / ("cranium" + ext)).string();
    files.Mandible = (dir / ("mandible" + ext)).string();
    files.Skin = (dir / ("skin" + ext)).string();
  }
  files.CraniumTemplate = (dir / ("cranium_template" + ext)).string();
  files.MandibleTemplate = (dir / ("mandible_template" + ext)).string();
  files.FaceTemplate = (dir / ("face_template" + ext)).string();
  files.Landmarks = (dir / "landmarks.mrk.json").string();
  // A subject.json present means every other file was written (WriteSubjectFiles writes it last).
  files.Description = (dir / "subject.json").string();
  this->WriteSubjectFiles(index, files, progressStart, progressEnd);
}

void
HeadPhantomCohortWriter::WriteSubjectFiles(std::uint64_t index, const HeadPhantomSubjectFiles & files,
                                           float progressStart, float progressEnd)
{
  const float              mid = progressStart + 0.6f * (progressEnd - progressStart);
  const HeadPhantomSubject subject = this->MakeSubject(index);
  ImageType::Pointer       volume;
  if (files.NeedsVolume())
  {
    volume = this->RenderVolume(index, progressStart, mid);
  }
  if (!files.DICOMFolder.empty())
  {
    DICOMSeriesOptions options;
    options.PatientName = "Phantom^" + SubjectFolderName(index);
    options.PatientID = SubjectFolderName(index);
    options.SeriesDescription = "CranioFace phantom CT, seed " + std::to_string(m_Seed);
    options.StudyInstanceUID = DerivedUID(m_Seed, index, 1);
    options.SeriesInstanceUID = DerivedUID(m_Seed, index, 2);
    WriteDICOMSeries(volume, files.DICOMFolder, options);
  }
  if (!files.Volume.empty())
  {
    WriteImage<ImageType>(volume, files.Volume);
  }
  this->UpdateProgress(mid + 0.1f * (progressEnd - progressStart));
  if (!files.NeedsGroundTruth())
  {
    this->UpdateProgress(progressEnd);
    return;
  }

  const HeadPhantomGroundTruth truth = this->ComputeGroundTruth(index, files.NeedsFullResolution());
  this->UpdateProgress(mid + 0.25f * (progressEnd - progressStart));
  for (const auto & [mesh, path] : { std::pair{ truth.Cranium, &files.Cranium },
                                     std::pair{ truth.Mandible, &files.Mandible },
                                     std::pair{ truth.Skin, &files.Skin },
                                     std::pair{ truth.CraniumTemplate, &files.CraniumTemplate },
                                     std::pair{ truth.MandibleTemplate, &files.MandibleTemplate },
                                     std::pair{ truth.FaceTemplate, &files.FaceTemplate } })
  {
    if (!path->empty())
    {
      WriteCleanMesh(mesh, *path);
    }
  }
  if (!files.Landmarks.empty())
  {
    WriteLandmarks(truth, files.Landmarks);
  }
  if (!files.Description.empty())
  {
    this->WriteSubjectDescription(subject, index, truth, volume, files.Description);
  }
  this->UpdateProgress(progressEnd);
}

bool
HeadPhantomCohortWriter::IsComplete(const std::string & folder, std::uint64_t index) const
{
  std::error_code ec;
  if (!fs::exists(folder, ec))
  {
    return false;
  }
  const std::string description = (fs::path(folder) / "subject.json").string();
  std::ifstream     in(description);
  nlohmann::json    j;
  try
  {
    in >> j;
  }
  catch (const std::exception &)
  {
    cfThrowMacro(folder << ": exists but is not a complete phantom subject folder (no readable subject.json); "
                           "remove it or choose another output directory");
  }
  if (!j.is_object() || j.value("seed", std::uint64_t(0)) != m_Seed || j.value("index", ~std::uint64_t(0)) != index)
  {
    cfThrowMacro(folder << ": holds another subject (seed " << j.value("seed", std::uint64_t(0)) << ", index "
                        << j.value("index", ~std::uint64_t(0)) << "); choose another output directory");
  }
  // Folders written before the real head existed carry no anatomy: they are schematic.
  const std::string anatomy = j.value("anatomy", std::string("schematic"));
  if (anatomy != HeadAnatomy::Instance().GetSignature())
  {
    cfThrowMacro(folder << ": was written with another phantom anatomy (" << anatomy << ", this run "
                        << HeadAnatomy::Instance().GetSignature() << "); choose another output directory");
  }
  // A folder of an earlier version of the phantom (other factors, other distributions) draws another subject.
  {
    const auto & factors = HeadPhantomLatentModel::GetFactors();
    const auto   z = HeadPhantomSubject(m_Seed, index).GetLatentVector();
    bool         same = j.contains("latent") && j["latent"].is_array() && j["latent"].size() == factors.size();
    for (std::size_t i = 0; same && i < factors.size(); ++i)
    {
      const auto & f = j["latent"][i];
      same = f.is_object() && f.value("name", std::string()) == factors[i].Name &&
             std::abs(f.value("value", 1e300) - z[static_cast<Eigen::Index>(i)]) < 1e-9;
    }
    if (!same)
    {
      cfThrowMacro(folder << ": was written by another version of the phantom (its latent factors differ from this "
                             "run's); choose another output directory");
    }
  }
  if (!j.contains("scanner") || j["scanner"] != nlohmann::json::parse(this->ScannerDescription()))
  {
    cfThrowMacro(folder << ": was written with other scanner parameters ("
                        << (j.contains("scanner") ? j["scanner"].dump() : "none")
                        << "); choose another output directory");
  }
  return true;
}

void
HeadPhantomCohortWriter::Update()
{
  this->InvokeEvent(itk::StartEvent());
  this->UpdateProgress(0.0f);
  this->GenerateData();
  this->UpdateProgress(1.0f);
  this->InvokeEvent(itk::EndEvent());
}

void
HeadPhantomCohortWriter::GenerateData()
{
  m_NumberOfSubjectsWritten = 0;
  m_NumberOfSubjectsSkipped = 0;
  if (m_OutputDirectory.empty())
  {
    cfThrowMacro("outputDirectory: not set");
  }
  this->CheckParameters();
  const fs::path  out(m_OutputDirectory);
  std::error_code ec;
  bool            created = false;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
  {
    cfThrowMacro(m_OutputDirectory << ": is a file, not a folder");
  }
  if (!fs::exists(out, ec))
  {
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, ec))
    {
      cfThrowMacro(m_OutputDirectory << ": folder " << parent.string() << " does not exist");
    }
    if (!fs::create_directory(out, ec))
    {
      cfThrowMacro(m_OutputDirectory << ": cannot create the folder (" << ec.message() << ")");
    }
    created = true;
  }
  if (::access(out.c_str(), W_OK | X_OK) != 0)
  {
    cfThrowMacro(m_OutputDirectory << ": folder is not writable");
  }
  RemoveStaleTemporaries(out);

  const double share = 1.0 / static_cast<double>(m_NumberOfSubjects);
  try
  {
    for (std::uint64_t k = 0; k < m_NumberOfSubjects; ++k)
    {
      const std::uint64_t index = m_FirstIndex + k;
      const std::string   folder = (out / SubjectFolderName(index)).string();
      const auto          start = static_cast<float>(k * share);
      const auto          end = static_cast<float>((k + 1) * share);
      if (this->IsComplete(folder, index))
      {
        ++m_NumberOfSubjectsSkipped;
        this->UpdateProgress(end);
        continue;
      }
      TemporaryOutputPath tmp(folder);
      fs::create_directories(tmp.GetPath());
      this->WriteSubject(index, tmp.GetPath(), start, end);
      tmp.Commit();
      ++m_NumberOfSubjectsWritten;
    }
  }
  catch (...)
  {
    // A folder this run created and left empty would look like the start of a cohort: leave nothing.
    if (created && m_NumberOfSubjectsWritten == 0 && fs::is_empty(out, ec))
    {
      fs::remove(out, ec);
    }
    throw;
  }
}

void
HeadPhantomCohortWriter::WriteTemplates(const std::string & folder, const std::string & meshExtension)
{
  if (!MeshFileWriterExtensionIsKnown(meshExtension))
  {
    cfThrowMacro("meshExtension: '" << meshExtension << "' is not one of .vtk, .vtp, .stl, .ply, .obj");
  }
  TemporaryOutputPath tmp(folder);
  fs::create_directories(tmp.GetPath());
  const fs::path dir(tmp.GetPath());

  const HeadPhantomSubject     mean(HeadPhantomLatentModel::Mean());
  const HeadPhantomGroundTruth truth = HeadPhantomGroundTruth::Compute(mean, false);
  const std::string &          ext = meshExtension;
  WriteCleanMesh(truth.CraniumTemplate, (dir / ("cranium_template" + ext)).string());
  WriteCleanMesh(truth.MandibleTemplate, (dir / ("mandible_template" + ext)).string());
  WriteCleanMesh(truth.FaceTemplate, (dir / ("face_template" + ext)).string());
  WriteLandmarks(truth, (dir / "landmarks.mrk.json").string());

  nlohmann::json j;
  j["format"] = "CranioFace phantom templates";
  j["formatVersion"] = 1;
  j["coordinateSystem"] = "LPS";
  j["units"] = "mm";
  j["meshes"] = { { "cranium", "cranium_template" + ext },
                  { "mandible", "mandible_template" + ext },
                  { "face", "face_template" + ext } };
  j["anatomy"] = HeadAnatomy::Instance().GetSignature();
  j["numberOfVertices"] = { { "cranium", truth.CraniumTemplate->GetNumberOfPoints() },
                            { "mandible", truth.MandibleTemplate->GetNumberOfPoints() },
                            { "face", truth.FaceTemplate->GetNumberOfPoints() } };
  nlohmann::json regions = nlohmann::json::array();
  for (int r = 0; r < NumberOfFaceRegions; ++r)
  {
    regions.push_back({ { "label", r }, { "name", HeadPhantomFaceRegionName(r) } });
  }
  j["regionArray"] = "region";
  j["regions"] = regions;
  nlohmann::json landmarks = nlohmann::json::array();
  for (size_t k = 0; k < truth.Landmarks.size(); ++k)
  {
    const Landmark & l = truth.Landmarks[k];
    landmarks.push_back({ { "name", l.Label },
                          { "description", l.Description },
                          { "mesh", l.Segment },
                          { "templateVertex", truth.TemplateLandmarks[k].Vertex },
                          { "position", { l.Position[0], l.Position[1], l.Position[2] } } });
  }
  j["landmarks"] = landmarks;
  WriteJSON(j, (dir / "template.json").string());
  tmp.Commit();
}

void
HeadPhantomCohortWriter::PrintSelf(std::ostream & os, itk::Indent indent) const
{
  Superclass::PrintSelf(os, indent);
  os << indent << "OutputDirectory: " << m_OutputDirectory << '\n';
  os << indent << "Seed: " << m_Seed << '\n';
  os << indent << "FirstIndex: " << m_FirstIndex << '\n';
  os << indent << "NumberOfSubjects: " << m_NumberOfSubjects << '\n';
  os << indent << "Spacing: " << m_Acquisition.Spacing << '\n';
  os << indent << "NoiseSigma: " << m_Acquisition.NoiseSigma << '\n';
  os << indent << "BlurSigma: " << m_Acquisition.BlurSigma << '\n';
  os << indent << "PartialVolumeWidth: " << m_Acquisition.PartialVolumeWidth << '\n';
  os << indent << "VaultCutHeight: " << m_Acquisition.VaultCutHeight << '\n';
  os << indent << "MetalArtifacts: " << m_Acquisition.MetalArtifacts << '\n';
  os << indent << "MouthOpeningDegrees: " << m_Acquisition.MouthOpeningDegrees << '\n';
  os << indent << "SliceSpacing: " << m_Acquisition.SliceSpacing << '\n';
  os << indent << "HeadRotationDegrees: " << m_Acquisition.HeadRotationDegrees << '\n';
  os << indent << "HeadTranslation: " << m_Acquisition.HeadTranslation << '\n';
  os << indent << "MaximumRotationDegrees: " << m_Acquisition.MaximumRotationDegrees << '\n';
  os << indent << "MaximumTranslation: " << m_Acquisition.MaximumTranslation << '\n';
  os << indent << "ClosedJawFraction: " << m_Acquisition.ClosedJawFraction << '\n';
  os << indent << "FillingFraction: " << m_Acquisition.FillingFraction << '\n';
  os << indent << "Vertebrae: " << m_Acquisition.Vertebrae << '\n';
  os << indent << "HeadRest: " << m_Acquisition.HeadRest << '\n';
  os << indent << "VolumeFormat: " << (m_VolumeFormat == VolumeFormatEnum::DICOM ? "DICOM" : "NRRD") << '\n';
  os << indent << "FullResolutionMeshes: " << m_FullResolutionMeshes << '\n';
  os << indent << "MeshExtension: " << m_MeshExtension << '\n';
  os << indent << "NumberOfSubjectsWritten: " << m_NumberOfSubjectsWritten << '\n';
  os << indent << "NumberOfSubjectsSkipped: " << m_NumberOfSubjectsSkipped << '\n';
}
} // namespace cf
