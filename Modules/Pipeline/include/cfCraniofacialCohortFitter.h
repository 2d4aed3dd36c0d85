#ifndef cfCraniofacialCohortFitter_h
#define cfCraniofacialCohortFitter_h

#include "cfCTDefaultThresholds.h"
#include "cfCraniofacialTemplates.h"

#include "itkObject.h"
#include "itkObjectFactory.h"

#include <functional>
#include <string>
#include <vector>

namespace cf
{
/** One subject of a cohort to fit. \ingroup CranioFacePipeline */
struct CraniofacialCohortSubject
{
  std::string Name;              ///< the subject's output folder name
  std::string ImagePath;         ///< a CT file ITK reads or a DICOM series folder
  std::string LandmarksPath;     ///< optional: .mrk.json / .fcsv landmarks guiding the fits ("" = none)
  std::string GroundTruthFolder; ///< optional: a folder with HeadPhantom's *_template.vtk ("" = none)
};

/** What became of a subject in CraniofacialCohortFitter::Run(). \ingroup CranioFacePipeline */
struct CraniofacialCohortOutcome
{
  enum class StatusType
  {
    Fitted, ///< fitted in this run
    Reused, ///< a complete folder from an earlier run with the same settings
    Failed  ///< Reason says why
  };
  std::string Name;
  std::string ImagePath;
  StatusType  Status{ StatusType::Failed };
  std::string Reason;       ///< one line, for Failed
  double      Seconds{ 0 }; ///< wall-clock seconds of the fit (0 when reused)
};

/** Progress of a run, passed to the callback after each subject. \ingroup CranioFacePipeline */
struct CraniofacialCohortProgress
{
  std::size_t                       Done{ 0 };
  std::size_t                       Total{ 0 };
  const CraniofacialCohortOutcome * Last{ nullptr }; ///< the subject just finished
  double                            ElapsedSeconds{ 0 };
  double RemainingSeconds{ 0 }; ///< estimate (mean fit time so far × subjects left / workers)
};

/** \class CraniofacialCohortFitter
 * \brief Fits the generic templates onto every CT of a cohort (CraniofacialTemplateFittingFilter per subject), in
 * parallel over subjects, resumable, one failure not stopping the others.
 *
 * For each subject, Run() writes `<OutputDirectory>/<name>/` with `cranium.vtk`, `mandible.vtk`, `face.vtk` (the
 * fitted templates, point arrays Distance and Valid) and `fit.json` (settings, chosen thresholds, the three
 * registration summaries, stage times, and — when the subject has a ground-truth folder — the correspondence
 * error: mean / p95 / max distance of fitted vertex i to true vertex i over the valid vertices). Each folder is
 * written as the hidden `.<name>.partial` and renamed when complete, so a folder with the final name is always
 * complete.
 *
 * Resume: a complete folder whose fit.json has the same settings (templates, thresholds, landmarks file) is
 * reused, not recomputed; a folder with other settings is refitted. Hidden `.*.partial` folders of an interrupted
 * run are removed first.
 *
 * Failures (unreadable or corrupt volume, no bone, mandible not separated, ...) are recorded with their one-line
 * reason, the other subjects continue; `<OutputDirectory>/failures.csv` (subject,input,reason; header only when
 * none failed) is rewritten at the end of every run.
 *
 * Parallelism: NumberOfWorkers subjects at a time (0 = the machine's cores), each fit single-threaded (ITK's
 * global default number of threads is 1 during Run()), so the results are identical at any number of workers.
 * The progress callback is called after each subject, one call at a time (under a lock) from the workers.
 *
 * Run() throws only for a run that cannot start: no templates, output folder not writable, two subjects with one
 * name. \ingroup CranioFacePipeline
 */
class CraniofacialCohortFitter : public itk::Object
{
public:
  ITK_DISALLOW_COPY_AND_MOVE(CraniofacialCohortFitter);

  using Self = CraniofacialCohortFitter;
  using Superclass = itk::Object;
  using Pointer = itk::SmartPointer<Self>;
  using ConstPointer = itk::SmartPointer<const Self>;
  using ProgressCallbackType = std::function<void(const CraniofacialCohortProgress &)>;

  itkNewMacro(Self);
  itkTypeMacro(CraniofacialCohortFitter, itk::Object);

  void
  SetSubjects(const std::vector<CraniofacialCohortSubject> & subjects)
  {
    m_Subjects = subjects;
    this->Modified();
  }
  const std::vector<CraniofacialCohortSubject> &
  GetSubjects() const
  {
    return m_Subjects;
  }

  void
  SetTemplates(const CraniofacialTemplates & templates)
  {
    m_Templates = templates;
    this->Modified();
  }

  itkSetStringMacro(OutputDirectory);
  itkGetStringMacro(OutputDirectory);

  /** Subjects fitted at a time; 0 = std::thread::hardware_concurrency(). */
  itkSetMacro(NumberOfWorkers, unsigned int);
  itkGetConstMacro(NumberOfWorkers, unsigned int);

  /** Iso-values of the surface stage (HU, CraniofacialSurfacesFilter's automatic mode). Phantom CTs need a skin
   * threshold of -400 HU; real CTs the default -500. */
  itkSetMacro(BoneThreshold, double);
  itkGetConstMacro(BoneThreshold, double);
  itkSetMacro(SkinThreshold, double);
  itkGetConstMacro(SkinThreshold, double);

  void
  SetProgressCallback(const ProgressCallbackType & callback)
  {
    m_ProgressCallback = callback;
  }

  /** Fits every subject (see the class comment). */
  void
  Run();

  /** One per subject, in the order of SetSubjects(). */
  const std::vector<CraniofacialCohortOutcome> &
  GetOutcomes() const
  {
    return m_Outcomes;
  }
  std::size_t
  GetNumberOf(CraniofacialCohortOutcome::StatusType status) const;

  /** The subjects of a cohort input, sorted by name:
   * - a folder: each non-hidden entry is a subject — a CT file (.nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz; other
   *   files are ignored) named by its stem, a HeadPhantom subject folder (`ct.nrrd` or `ct_dicom/`, with
   *   `landmarks.mrk.json` and ground truth when present) or any other folder, read as a DICOM series, named by
   *   the folder;
   * - a text file: one CT file or folder per line (relative to the list's folder; blank lines and `#` comments
   *   skipped), classified as above; a CT file named `ct.*` takes its folder's name.
   * A CT file's landmarks are `<stem>.mrk.json` beside it when present. Throws one line naming the input: not a
   * folder or file, no subjects, a listed path that does not exist, two subjects with one name. */
  static std::vector<CraniofacialCohortSubject>
  FindSubjects(const std::string & input);

  /** The file names of a subject's output folder. */
  static const std::vector<std::string> &
  SubjectFileNames();

protected:
  CraniofacialCohortFitter() = default;
  ~CraniofacialCohortFitter() override = default;
  void
  PrintSelf(std::ostream & os, itk::Indent indent) const override;

private:
  std::vector<CraniofacialCohortSubject> m_Subjects;
  CraniofacialTemplates                  m_Templates;
  std::string                            m_OutputDirectory;
  unsigned int                           m_NumberOfWorkers{ 0 };
  double                                 m_BoneThreshold{ DefaultBoneThresholdHU };
  double                                 m_SkinThreshold{ DefaultSkinThresholdHU };
  ProgressCallbackType                   m_ProgressCallback;
  std::vector<CraniofacialCohortOutcome> m_Outcomes;
};
} // namespace cf

#endif
