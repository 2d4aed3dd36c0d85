#ifndef cfTemporaryOutputPath_h
#define cfTemporaryOutputPath_h

#include <string>

namespace cf
{
/** \class TemporaryOutputPath
 * \brief Where to write an output so that a failure never leaves a half-written file under the final name.
 *
 * The constructor creates a hidden folder beside the final path, `<folder>/.<name>.tmp-<pid>-<n>/`, and
 * GetPath() returns `<that folder>/<name>`: the writer sees the real file name and extension, so formats that
 * write companion files (.nhdr + .raw.gz, .mhd + .raw) or whole folders (DICOM series) record the right
 * names. Commit() renames everything written there into the final folder (the main file last, so companions
 * exist when it appears; each rename is atomic on one file system) and removes the hidden folder. Without
 * Commit(), the destructor removes the hidden folder and all it holds.
 *
 * Errors (missing output folder, final path is an existing folder where a file is expected, a non-empty
 * folder in the way of a folder output) throw itk::ExceptionObject naming the final path.
 * \ingroup CranioFaceIO */
class TemporaryOutputPath
{
public:
  explicit TemporaryOutputPath(const std::string & finalPath);
  ~TemporaryOutputPath();
  TemporaryOutputPath(const TemporaryOutputPath &) = delete;
  TemporaryOutputPath &
  operator=(const TemporaryOutputPath &) = delete;

  /** Path to write to (same file name as the final path, inside the hidden folder). */
  const std::string &
  GetPath() const
  {
    return m_Path;
  }
  const std::string &
  GetFinalPath() const
  {
    return m_FinalPath;
  }

  /** Moves what was written into place; throws naming the final path when nothing was written at GetPath(). */
  void
  Commit();

private:
  std::string m_FinalPath;
  std::string m_Folder;
  std::string m_Path;
  bool        m_Committed{ false };
};
} // namespace cf

#endif
