#ifndef cfShapeModelHDF5IO_h
#define cfShapeModelHDF5IO_h

#include "cfShapeModel.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace cf
{
/** \class ShapeModelHDF5IO
 * \brief Reads and writes ShapeModel files in statismo's v0.9 HDF5 layout, exactly as statismo 0.12 writes it, so
 * statismo and scalismo load them.
 *
 * Written (the layout of ../shared/data/statismo/phantom-model-saved-by-statismo.h5, which statismo saved):
 * /version/{majorVersion=0, minorVersion=9} (int32); /representer with string attributes name
 * ("vtkStandardMeshRepresenter"), version ("1.0"), datasetType ("POLYGON_MESH") and points (float32 3×N), cells
 * (uint32 3×F, or 2×L for a line mesh) and empty pointData/ and cellData/ groups, all segments side by side;
 * /model/{mean (3N), pcaBasis (3N×m, orthonormal columns), pcaVariance (m), noiseVariance (scalar)}, float32;
 * /modelinfo/{scores (float32 m×n), build-time, modelBuilder-0/{builderName, buildTime, parameters/...,
 * dataInfo/URI_i}}. Strings are fixed-length and NUL-terminated, as statismo's. No name under /modelinfo may contain
 * "builderInfo" or "dataInfo" at another level: statismo would take the file for the 0.8 layout and fail.
 * CranioFace's extra information lives in /cranioface (segment table, template ids and cells, per-vertex arrays
 * such as "Region", landmarks, subject names; float64 where real), which other tools ignore. The float32 datasets
 * round the model's statistics to single precision.
 *
 * Read: these files; statismo's own (one segment named "shape" without /cranioface, subject names from dataInfo);
 * CranioFace's first layout (float64, /modelinfo/builderInfo/builder_0); version 0.8 (scaled basis). Line meshes
 * (2×L cells, e.g. statismo's hand contours) are read into a line-mesh representer (ShapeRepresenter::GetCellSize()
 * = 2), which generic uses can show; uses that need triangles refuse it (ShapeRepresenter::RequireTriangleCells).
 *
 * The reader rejects, with a one-line message naming the file: files that are not HDF5 or are truncated,
 * HDF5 files of another kind (no statismo groups), versions other than 0.8/0.9, representers that are not
 * polygon or line meshes, and datasets whose shapes disagree, hold non-finite values, negative variances, cell
 * indices out of range or a basis that is not orthonormal; and, before HDF5 opens the file, damaged HDF5 metadata
 * that HDF5 1.10 would trust blindly (a structural walk of superblock, object headers and old-style groups:
 * Modules/ShapeModel/README.md). Written in the HDF5 1.8 format (checksummed metadata, compact groups), which
 * statismo and scalismo read. Writing goes to a temporary name renamed when complete.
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
    /** A matrix of doubles (rows × columns, row-major; a vector is one column). */
    virtual void
    DoubleMatrix(const std::string & path, const Eigen::MatrixXd & matrix) = 0;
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
    /** A numeric dataset of rank 2 (or rank 1, as one column) with exactly `rows` × `columns` values; throws naming
     * the file and the dataset when its shape differs or a value is infinite, or NaN unless `allowNaN` (a value
     * written as unknown). */
    virtual Eigen::MatrixXd
    DoubleMatrix(const std::string & path, Eigen::Index rows, Eigen::Index columns, bool allowNaN = false) const = 0;
    /** A numeric dataset holding a whole number from 0 to `maximum`; anything else (NaN, 1e300, 2.5, -1) throws
     * naming the file and the dataset before it is cast to an integer. */
    std::uint64_t
    Count(const std::string & path, double maximum) const;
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
