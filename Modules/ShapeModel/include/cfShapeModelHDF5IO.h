#ifndef cfShapeModelHDF5IO_h
#define cfShapeModelHDF5IO_h

#include "cfShapeModel.h"

#include <functional>
#include <string>
#include <vector>

namespace cf
{
/** \class ShapeModelHDF5IO
 * \brief Reads and writes ShapeModel files in statismo's v0.9 HDF5 layout, so statismo and scalismo open them.
 *
 * Written: /version/{majorVersion=0, minorVersion=9}; /representer (attributes name, version,
 * datasetType="POLYGON_MESH"; datasets points 3×N, cells 3×F) holding all segments side by side;
 * /model/{mean (3N), pcaBasis (3N×m, orthonormal columns), pcaVariance (m), noiseVariance (scalar)};
 * /modelinfo/{scores (m×n), build-time, builderInfo/builder_0/{builderName, buildTime, parameters/...}}.
 * CranioFace's extra information lives in /cranioface (segment table, template ids and triangles, per-vertex
 * arrays such as "Region", landmarks, subject names), which other tools ignore. Values are stored as
 * doubles, so a round trip is exact; HDF5 converts them for readers asking for floats.
 *
 * The reader rejects, with a one-line message naming the file: files that are not HDF5 or are truncated,
 * HDF5 files of another kind (no statismo groups), versions other than 0.8/0.9, representers that are not
 * polygon meshes, and datasets whose shapes disagree, hold non-finite values, negative variances, triangle
 * indices out of range or a basis that is not orthonormal. Files from statismo without /cranioface load as one
 * segment named "shape". Writing goes to a temporary name renamed when complete.
 *
 * A module that keeps its own data in the model file (the Prediction module's /cranioface/prediction) passes
 * Write and Read a function that writes or reads its groups through GroupWriter / GroupReader while the file is
 * open: those groups go into the same temporary file before the rename, so they and the model appear together or
 * not at all, and this class needs to know nothing of them.
 * \ingroup CranioFaceShapeModel
 */
class ShapeModelHDF5IO
{
public:
  /** Writes datasets into the model file being written, in the encodings of the model's own datasets (32-bit
   * integers, doubles, fixed-length strings; a list of strings as one newline-separated string). Throws naming the
   * file and the path on failure. */
  class GroupWriter
  {
  public:
    virtual ~GroupWriter() = default;
    virtual void
    Group(const std::string & path) = 0;
    virtual void
    Int(const std::string & path, int value) = 0;
    virtual void
    Double(const std::string & path, double value) = 0;
    virtual void
    String(const std::string & path, const std::string & value) = 0;
    virtual void
    Lines(const std::string & path, const std::vector<std::string> & lines) = 0;
  };
  /** Reads datasets of the model file being read; throws one line naming the file and the path when a dataset is
   * missing or of the wrong kind. */
  class GroupReader
  {
  public:
    virtual ~GroupReader() = default;
    /** True when every component of the path exists. */
    virtual bool
    Exists(const std::string & path) const = 0;
    /** A numeric dataset holding one value. */
    virtual double
    Scalar(const std::string & path) const = 0;
    virtual std::string
    String(const std::string & path) const = 0;
    /** A list written by GroupWriter::Lines (empty for an empty string). */
    virtual std::vector<std::string>
    Lines(const std::string & path) const = 0;
    virtual const std::string &
    GetFileName() const = 0;
  };
  /** Writes the caller's groups after the model's, before the file is closed and renamed into place. */
  using ExtraGroupsWriter = std::function<void(GroupWriter &)>;
  /** Reads the caller's groups once the model's statistics, representer, scores and landmarks are read. */
  using ExtraGroupsReader = std::function<void(const GroupReader &, const ShapeModel &)>;

  /** Throws naming the file on failure; never leaves a partial file at `fileName`. */
  static void
  Write(const ShapeModel * model, const std::string & fileName,
        const ExtraGroupsWriter & extraGroups = ExtraGroupsWriter());
  static ShapeModel::Pointer
  Read(const std::string & fileName, const ExtraGroupsReader & extraGroups = ExtraGroupsReader());

  ShapeModelHDF5IO() = delete;
};
} // namespace cf

#endif
