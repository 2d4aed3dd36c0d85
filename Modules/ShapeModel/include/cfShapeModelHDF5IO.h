#ifndef cfShapeModelHDF5IO_h
#define cfShapeModelHDF5IO_h

#include "cfShapeModel.h"

#include <string>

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
 * \ingroup CranioFaceShapeModel
 */
class ShapeModelHDF5IO
{
public:
  /** Throws naming the file on failure; never leaves a partial file at `fileName`. */
  static void
  Write(const ShapeModel * model, const std::string & fileName);
  static ShapeModel::Pointer
  Read(const std::string & fileName);

  ShapeModelHDF5IO() = delete;
};
} // namespace cf

#endif
