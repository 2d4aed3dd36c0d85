#include "cfShapeModelHDF5IO.h"

#include "cfHDF5FileChecks.h"
#include "cfMacro.h"
#include "cfResourceLimits.h"
#include "cfStringUtilities.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace cf
{
namespace
{
using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMajorIndexMatrix = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/** The builder record as statismo writes it, and where CranioFace's first layout put it (still read). */
constexpr const char * StatismoBuilderGroup = "/modelinfo/modelBuilder-0";
constexpr const char * FirstLayoutBuilderGroup = "/modelinfo/builderInfo/builder_0";

/** Long enough for the model's own paths; link names from a damaged file are cut there. */
constexpr size_t MaximumQuotedPath = 200;

/** H5Pset_link_phase_change's largest number of links a group keeps in its object header. */
constexpr unsigned MaximumCompactLinks = 65535;

using ErrorSilencer = HDF5ErrorSilencer;
using Handle = HDF5Handle;

std::string
JoinLines(const std::vector<std::string> & v)
{
  std::string s;
  for (size_t i = 0; i < v.size(); ++i)
  {
    s += (i ? "\n" : "") + v[i];
  }
  return s;
}

std::vector<std::string>
SplitLines(const std::string & s, size_t expected)
{
  std::vector<std::string> out;
  if (expected == 0)
  {
    return out;
  }
  std::istringstream is(s);
  std::string        line;
  while (std::getline(is, line))
  {
    out.push_back(line);
  }
  while (out.size() < expected)
  {
    out.emplace_back();
  }
  return out;
}

// ---------------------------------------------------------------------------------------------- writing
class Writer final : public ShapeModelHDF5IO::GroupWriter
{
public:
  Writer(hid_t file, std::string fileName)
    : m_File(file)
    , m_FileName(std::move(fileName))
  {}

  void
  Group(const std::string & path) override
  {
    // Compact groups (links in the group's object header) up to HDF5's limit, never the dense storage (fractal heap)
    // HDF5 1.8 switches to past 8 links: the read's pre-check follows link messages and verifies every object
    // header's checksum, while HDF5 1.10 leaks memory on a damaged object header found through dense storage.
    Handle create(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
    H5Pset_link_phase_change(create.get(), MaximumCompactLinks, MaximumCompactLinks);
    Handle g(H5Gcreate2(m_File, path.c_str(), H5P_DEFAULT, create.get(), H5P_DEFAULT), H5Gclose);
    this->Check(g.ok(), path);
  }

  void
  Dataset(const std::string & path, hid_t fileType, hid_t memType, const std::vector<hsize_t> & dims, const void * data)
  {
    Handle space(dims.empty() ? H5Screate(H5S_SCALAR)
                              : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                 H5Sclose);
    this->Check(space.ok(), path);
    Handle d(H5Dcreate2(m_File, path.c_str(), fileType, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
    this->Check(d.ok(), path);
    bool empty = false;
    for (const hsize_t n : dims)
    {
      empty = empty || n == 0;
    }
    if (!empty)
    {
      this->Check(H5Dwrite(d.get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0, path);
    }
  }

  void
  Int(const std::string & path, int value) override
  {
    this->Dataset(path, H5T_STD_I32LE, H5T_NATIVE_INT, {}, &value);
  }
  void
  Double(const std::string & path, double value) override
  {
    this->Dataset(path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, &value);
  }
  /** statismo's own datasets, as statismo writes them (scalismo casts them to floats). */
  void
  Float(const std::string & path, double value)
  {
    this->Dataset(path, H5T_IEEE_F32LE, H5T_NATIVE_DOUBLE, {}, &value);
  }
  void
  Vector(const std::string & path, const Eigen::VectorXd & v, hid_t fileType = H5T_IEEE_F64LE)
  {
    this->Dataset(path, fileType, H5T_NATIVE_DOUBLE, { static_cast<hsize_t>(v.size()) }, v.data());
  }
  void
  Matrix(const std::string & path, const Eigen::Ref<const RowMajorMatrix> & m, hid_t fileType = H5T_IEEE_F64LE)
  {
    const RowMajorMatrix c = m;
    this->Dataset(
      path, fileType, H5T_NATIVE_DOUBLE, { static_cast<hsize_t>(c.rows()), static_cast<hsize_t>(c.cols()) }, c.data());
  }
  void
  IndexMatrix(const std::string & path, const RowMajorIndexMatrix & m)
  {
    this->Dataset(path,
                  H5T_STD_I64LE,
                  H5T_NATIVE_INT64,
                  { static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols()) },
                  m.data());
  }
  void
  IndexVector(const std::string & path, const std::vector<std::int64_t> & v)
  {
    this->Dataset(path, H5T_STD_I64LE, H5T_NATIVE_INT64, { static_cast<hsize_t>(v.size()) }, v.data());
  }
  void
  String(const std::string & path, const std::string & value) override
  {
    Handle type(StringType(value), H5Tclose);
    this->Dataset(path, type.get(), type.get(), {}, value.c_str());
  }
  void
  Lines(const std::string & path, const std::vector<std::string> & lines) override
  {
    this->String(path, JoinLines(lines));
  }
  void
  DoubleMatrix(const std::string & path, const Eigen::MatrixXd & matrix) override
  {
    this->Matrix(path, matrix);
  }
  void
  StringAttribute(const std::string & object, const std::string & name, const std::string & value)
  {
    Handle o(H5Oopen(m_File, object.c_str(), H5P_DEFAULT), H5Oclose);
    this->Check(o.ok(), object);
    Handle type(StringType(value), H5Tclose);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle a(H5Acreate2(o.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    this->Check(a.ok(), object + "@" + name);
    this->Check(H5Awrite(a.get(), type.get(), value.c_str()) >= 0, object + "@" + name);
  }

private:
  /** statismo's string encoding: fixed length, NUL-terminated, the terminator counted in the size. */
  static hid_t
  StringType(const std::string & value)
  {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, value.size() + 1);
    H5Tset_strpad(type, H5T_STR_NULLTERM);
    return type;
  }
  void
  Check(bool ok, const std::string & path) const
  {
    if (!ok)
    {
      cfThrowMacro(m_FileName << ": cannot write " << path << " (disk full or not writable?)");
    }
  }
  hid_t       m_File;
  std::string m_FileName;
};

// ---------------------------------------------------------------------------------------------- reading
class Reader final : public ShapeModelHDF5IO::GroupReader
{
public:
  Reader(hid_t file, std::string fileName)
    : m_File(file)
    , m_FileName(std::move(fileName))
  {
    std::ifstream in(m_FileName, std::ios::binary | std::ios::ate);
    m_FileSize = in ? static_cast<std::uint64_t>(in.tellg()) : 0;
  }

  /** True when every component of the path exists. */
  bool
  Exists(const std::string & path) const override
  {
    std::string partial;
    size_t      start = 1;
    while (start <= path.size())
    {
      const size_t slash = path.find('/', start);
      partial = path.substr(0, slash == std::string::npos ? path.size() : slash);
      if (H5Lexists(m_File, partial.c_str(), H5P_DEFAULT) <= 0)
      {
        return false;
      }
      if (slash == std::string::npos)
      {
        break;
      }
      start = slash + 1;
    }
    return true;
  }

  std::vector<hsize_t>
  Dims(const std::string & path) const
  {
    Handle    d(this->Open(path), H5Dclose);
    Handle    space(H5Dget_space(d.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0)
    {
      this->Fail(path, "unreadable dataspace");
    }
    std::vector<hsize_t> dims(static_cast<size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    return dims;
  }

  /** Reads a numeric dataset of rank 0, 1 or 2 as doubles (row-major), checking it is numeric. */
  std::vector<double>
  Doubles(const std::string & path, std::vector<hsize_t> & dims) const
  {
    Handle            d(this->Open(path), H5Dclose);
    Handle            type(H5Dget_type(d.get()), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    {
      this->Fail(path, "not a numeric dataset");
    }
    dims = this->Dims(path);
    const size_t        count = this->CheckedCount(path, d.get(), sizeof(double));
    std::vector<double> values(count);
    if (count > 0 && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    {
      this->Fail(path, "cannot be read (truncated or corrupt file)");
    }
    return values;
  }

  std::vector<std::int64_t>
  Int64s(const std::string & path, std::vector<hsize_t> & dims) const
  {
    Handle d(this->Open(path), H5Dclose);
    Handle type(H5Dget_type(d.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_INTEGER)
    {
      this->Fail(path, "not an integer dataset");
    }
    dims = this->Dims(path);
    const size_t              count = this->CheckedCount(path, d.get(), sizeof(std::int64_t));
    std::vector<std::int64_t> values(count);
    if (count > 0 && H5Dread(d.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    {
      this->Fail(path, "cannot be read (truncated or corrupt file)");
    }
    return values;
  }

  double
  Scalar(const std::string & path) const override
  {
    std::vector<hsize_t> dims;
    const auto           v = this->Doubles(path, dims);
    if (v.size() != 1)
    {
      this->Fail(path, "a single value was expected, found " + std::to_string(v.size()));
    }
    return v[0];
  }

  std::string
  String(const std::string & path) const override
  {
    Handle d(this->Open(path), H5Dclose);
    Handle type(H5Dget_type(d.get()), H5Tclose);
    return this->ReadString(path, type.get(), [&](hid_t mem, void * buf) {
      return H5Dread(d.get(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    });
  }

  std::string
  StringAttribute(const std::string & object, const std::string & name) const
  {
    if (H5Aexists_by_name(m_File, object.c_str(), name.c_str(), H5P_DEFAULT) <= 0)
    {
      this->Fail(object, "attribute '" + name + "' is missing");
    }
    Handle a(H5Aopen_by_name(m_File, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(a.get()), H5Tclose);
    return this->ReadString(
      object + "@" + name, type.get(), [&](hid_t mem, void * buf) { return H5Aread(a.get(), mem, buf); });
  }

  [[noreturn]] void
  Fail(const std::string & path, const std::string & problem) const
  {
    // Paths hold link names read from the file.
    cfThrowMacro(m_FileName << ": " << QuoteInputBytes(path, MaximumQuotedPath) << ": " << problem);
  }

  std::vector<std::string>
  Lines(const std::string & path) const override
  {
    const std::string s = this->String(path);
    if (s.empty())
    {
      return {};
    }
    return SplitLines(s, static_cast<size_t>(std::count(s.begin(), s.end(), '\n') + 1));
  }

  const std::string &
  GetFileName() const override
  {
    return m_FileName;
  }

  Eigen::MatrixXd
  DoubleMatrix(const std::string & path, Eigen::Index rows, Eigen::Index columns, bool allowNaN) const override
  {
    std::vector<hsize_t> dims;
    const auto           v = this->Doubles(path, dims);
    const bool           shaped =
      (dims.size() == 2 && dims[0] == static_cast<hsize_t>(rows) && dims[1] == static_cast<hsize_t>(columns)) ||
      (dims.size() == 1 && columns == 1 && dims[0] == static_cast<hsize_t>(rows));
    if (!shaped)
    {
      this->Fail(path, "a " + std::to_string(rows) + " x " + std::to_string(columns) + " matrix was expected");
    }
    Eigen::MatrixXd m = Eigen::Map<const RowMajorMatrix>(v.data(), rows, columns);
    if ((allowNaN ? m.array().isInf().any() : !m.allFinite()))
    {
      this->Fail(path, "holds a value that is not finite");
    }
    return m;
  }

private:
  /** The number of values of a dataset, once its declared dimensions are known to fit in the bytes the file
   * stores for it (all of them when contiguous; at most zlib's ~1100:1 when chunked and compressed) and the
   * values to read fit in the memory limit: damaged dimensions must not make us allocate terabytes. */
  size_t
  CheckedCount(const std::string & path, hid_t dataset, size_t memorySize) const
  {
    std::uint64_t count = 0;
    try
    {
      count = CheckedHDF5ValueCount(dataset, m_FileSize);
    }
    catch (const std::runtime_error & e)
    {
      this->Fail(path, e.what());
    }
    if (count == 0)
    {
      return 0;
    }
    try
    {
      ResourceLimits::CheckAllocation(ResourceLimits::SaturatingBytes({ count }, memorySize),
                                      m_FileName + ": " + QuoteInputBytes(path, MaximumQuotedPath));
    }
    catch (const std::length_error & e)
    {
      cfThrowMacro(e.what());
    }
    return static_cast<size_t>(count);
  }

  hid_t
  Open(const std::string & path) const
  {
    if (!this->Exists(path))
    {
      this->Fail(path, "missing");
    }
    const hid_t d = H5Dopen2(m_File, path.c_str(), H5P_DEFAULT);
    if (d < 0)
    {
      this->Fail(path, "not a dataset");
    }
    return d;
  }

  template <typename F>
  std::string
  ReadString(const std::string & path, hid_t fileType, F && read) const
  {
    try
    {
      return ReadHDF5String(fileType, m_FileSize, read).Value;
    }
    catch (const std::runtime_error & e)
    {
      this->Fail(path, e.what());
    }
  }

  hid_t         m_File;
  std::string   m_FileName;
  std::uint64_t m_FileSize{ 0 };
};
} // namespace

void
ShapeModelHDF5IO::Write(const ShapeModel * model, const std::string & fileName, const ExtraGroupsWriter & extraGroups)
{
  if (model == nullptr || model->GetRepresenter() == nullptr || model->GetDimension() == 0)
  {
    cfThrowMacro(fileName << ": no model to write");
  }
  const ShapeRepresenter * rep = model->GetRepresenter();
  const std::string        temporary = fileName + ".tmp" + std::to_string(static_cast<long>(::getpid()));
  ErrorSilencer            silence;
  {
    // The 1.8 format: checksummed metadata, so HDF5 itself refuses damage to our files' structures; HDF5 1.8 and
    // later (statismo, scalismo) read it.
    Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(access.get(), H5F_LIBVER_V18, H5F_LIBVER_V18);
    Handle file(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), H5Fclose);
    if (!file.ok())
    {
      cfThrowMacro(fileName << ": cannot create the file (folder missing or not writable?)");
    }
    try
    {
      Writer w(file.get(), fileName);
      w.Group("/version");
      w.Int("/version/majorVersion", 0);
      w.Int("/version/minorVersion", 9);

      // What statismo 0.12's vtkStandardMeshRepresenter writes (../shared/data/statismo/*.layout.txt), line meshes
      // included (statismo's hand model): the same attributes, 2×L cells.
      const auto union_ = rep->CreateUnionMesh();
      w.Group("/representer");
      w.StringAttribute("/representer", "name", "vtkStandardMeshRepresenter");
      w.StringAttribute("/representer", "version", "1.0");
      w.StringAttribute("/representer", "datasetType", "POLYGON_MESH");
      w.Matrix("/representer/points", Eigen::MatrixXd(union_->GetPoints().transpose()), H5T_IEEE_F32LE);
      {
        Eigen::Matrix<std::uint32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cells =
          rep->CreateUnionCells().transpose().cast<std::uint32_t>();
        w.Dataset("/representer/cells",
                  H5T_STD_U32LE,
                  H5T_NATIVE_UINT32,
                  { static_cast<hsize_t>(cells.rows()), static_cast<hsize_t>(cells.cols()) },
                  cells.data());
      }
      w.Group("/representer/pointData");
      w.Group("/representer/cellData");

      w.Group("/model");
      w.Vector("/model/mean", model->GetMean(), H5T_IEEE_F32LE);
      w.Matrix("/model/pcaBasis", model->GetBasis(), H5T_IEEE_F32LE);
      w.Vector("/model/pcaVariance", model->GetVariance(), H5T_IEEE_F32LE);
      w.Float("/model/noiseVariance", model->GetNoiseVariance());

      // statismo's ModelInfo::Load takes any name under /modelinfo containing "builderInfo" or "dataInfo" for the
      // 0.8 layout, and it reads the scores unconditionally (m×0 when the model has none).
      w.Group("/modelinfo");
      w.Matrix("/modelinfo/scores",
               model->GetScores().size() > 0 ? model->GetScores() : Eigen::MatrixXd(model->GetNumberOfModes(), 0),
               H5T_IEEE_F32LE);
      w.String("/modelinfo/build-time", model->GetBuildTime());
      const std::string b0 = std::string(StatismoBuilderGroup) + "/";
      w.Group(StatismoBuilderGroup);
      w.String(b0 + "builderName", model->GetBuilderName());
      w.String(b0 + "buildTime", model->GetBuildTime());
      w.Group(b0 + "parameters");
      for (const auto & kv : model->GetBuilderParameters())
      {
        w.String(b0 + "parameters/" + kv.first, kv.second);
      }
      w.Group(b0 + "dataInfo");
      for (size_t i = 0; i < model->GetSubjectNames().size(); ++i)
      {
        w.String(b0 + "dataInfo/URI_" + std::to_string(i), model->GetSubjectNames()[i]);
      }

      w.Group("/cranioface");
      w.Int("/cranioface/formatVersion", 1);
      w.Int("/cranioface/numberOfSegments", static_cast<int>(rep->GetNumberOfSegments()));
      for (unsigned s = 0; s < rep->GetNumberOfSegments(); ++s)
      {
        const std::string    g = "/cranioface/segment_" + std::to_string(s);
        const TriangleMesh * mesh = rep->GetSegmentMesh(s);
        w.Group(g);
        w.String(g + "/name", rep->GetSegmentName(s));
        w.Int(g + "/pointOffset", static_cast<int>(rep->GetSegmentPointOffset(s)));
        w.Int(g + "/numberOfPoints", static_cast<int>(rep->GetSegmentNumberOfPoints(s)));
        w.Int(g + "/templateNumberOfPoints", static_cast<int>(rep->GetSegmentTemplateNumberOfPoints(s)));
        w.IndexVector(g + "/templatePointIds", rep->GetSegmentTemplatePointIds(s));
        w.IndexMatrix(g + "/cells", mesh->GetTriangles());
        w.IndexMatrix(g + "/templateCells", rep->GetSegmentTemplateTriangles(s));
        if (rep->GetSegmentLines(s).rows() > 0)
        {
          w.IndexMatrix(g + "/lines", rep->GetSegmentLines(s));
        }
        w.Group(g + "/pointData");
        for (const auto & kv : mesh->GetPointDataArrays())
        {
          const std::string path = g + "/pointData/" + kv.first;
          w.Matrix(path, kv.second.Values);
          w.StringAttribute(path, "integral", kv.second.Integral ? "true" : "false");
        }
      }
      std::vector<std::string>  names, segments;
      std::vector<std::int64_t> ids;
      for (const auto & l : model->GetLandmarks())
      {
        names.push_back(l.Label);
        segments.push_back(l.Segment);
        ids.push_back(l.Vertex);
      }
      w.Int("/cranioface/numberOfLandmarks", static_cast<int>(ids.size()));
      w.Lines("/cranioface/landmarkNames", names);
      w.Lines("/cranioface/landmarkSegments", segments);
      w.IndexVector("/cranioface/landmarkPointIds", ids);
      w.Lines("/cranioface/subjectNames", model->GetSubjectNames());
      if (extraGroups)
      {
        extraGroups(w);
      }
    }
    catch (...)
    {
      std::remove(temporary.c_str());
      throw;
    }
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0)
    {
      std::remove(temporary.c_str());
      cfThrowMacro(fileName << ": cannot write the file (disk full?)");
    }
  }
  if (std::rename(temporary.c_str(), fileName.c_str()) != 0)
  {
    std::remove(temporary.c_str());
    cfThrowMacro(fileName << ": cannot rename the temporary file into place");
  }
}

std::uint64_t
ShapeModelHDF5IO::GroupReader::Count(const std::string & path, double maximum) const
{
  const double value = this->Scalar(path);
  if (!(value >= 0.0 && value <= maximum) || value != std::floor(value))
  {
    cfThrowMacro(this->GetFileName() << ": " << path << " is " << value << " (a whole number from 0 to " << maximum
                                     << " was expected)");
  }
  return static_cast<std::uint64_t>(value);
}

ShapeModel::Pointer
ShapeModelHDF5IO::Read(const std::string & fileName, const ExtraGroupsReader & extraGroups)
{
  {
    std::ifstream probe(fileName, std::ios::binary);
    if (!probe)
    {
      cfThrowMacro(fileName << ": cannot open (no such file or not readable)");
    }
  }
  ErrorSilencer silence;
  if (H5Fis_hdf5(fileName.c_str()) <= 0)
  {
    cfThrowMacro(fileName << ": not an HDF5 file");
  }
  // HDF5 1.10 trusts its old-format metadata (no checksums): damage there crashes the library, so it is walked first.
  const std::string damage = CheckHDF5File(fileName);
  if (!damage.empty())
  {
    cfThrowMacro(fileName << ": damaged HDF5 file (" << damage << ")");
  }
  Handle file(H5Fopen(fileName.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok())
  {
    cfThrowMacro(fileName << ": cannot be read as HDF5 (truncated or corrupt file)");
  }
  Reader r(file.get(), fileName);
  if (!r.Exists("/model") || !r.Exists("/representer"))
  {
    cfThrowMacro(fileName << ": not a statismo shape model (no /model and /representer groups)");
  }
  int major = 0, minor = 8;
  if (r.Exists("/version"))
  {
    major = static_cast<int>(r.Count("/version/majorVersion", 1000));
    minor = static_cast<int>(r.Count("/version/minorVersion", 1000));
  }
  if (!(major == 0 && (minor == 8 || minor == 9)))
  {
    cfThrowMacro(fileName << ": statismo format version " << major << "." << minor << " (0.8 or 0.9 expected)");
  }
  const std::string datasetType = r.StringAttribute("/representer", "datasetType");
  // statismo writes line meshes as POLYGON_MESH too; scalismo calls them LINE_MESH.
  if (datasetType != "POLYGON_MESH" && datasetType != "LINE_MESH")
  {
    cfThrowMacro(fileName << ": the model describes '" << QuoteInputBytes(datasetType)
                          << "' data, not a polygon or line mesh");
  }

  // Representer mesh.
  std::vector<hsize_t> dims;
  const auto           pts = r.Doubles("/representer/points", dims);
  if (dims.size() != 2 || dims[0] != 3 || dims[1] == 0)
  {
    r.Fail("/representer/points", "a 3×N array was expected");
  }
  const Eigen::Index           N = static_cast<Eigen::Index>(dims[1]);
  TriangleMesh::PointArrayType points = Eigen::Map<const RowMajorMatrix>(pts.data(), 3, N).transpose();
  const auto                   cellsRaw = r.Int64s("/representer/cells", dims);
  if (dims.size() != 2 || (dims[0] != 3 && dims[0] != 2))
  {
    r.Fail("/representer/cells", "a 3×F (triangles) or 2×L (lines) array was expected");
  }
  const RowMajorIndexMatrix cells = Eigen::Map<const RowMajorIndexMatrix>(cellsRaw.data(),
                                                                          static_cast<Eigen::Index>(dims[0]),
                                                                          static_cast<Eigen::Index>(dims[1]))
                                      .transpose();
  if (cells.size() > 0 && (cells.minCoeff() < 0 || cells.maxCoeff() >= N))
  {
    r.Fail("/representer/cells", "a cell refers to a point outside [0, " + std::to_string(N) + ")");
  }
  if (!points.allFinite())
  {
    r.Fail("/representer/points", "non-finite coordinate");
  }

  // Statistics.
  const auto meanRaw = r.Doubles("/model/mean", dims);
  if (dims.size() != 1 || static_cast<Eigen::Index>(dims[0]) != 3 * N)
  {
    r.Fail("/model/mean",
           "length " + (dims.empty() ? std::string("0") : std::to_string(dims[0])) + " but the representer has " +
             std::to_string(N) + " points (3N = " + std::to_string(3 * N) + " expected)");
  }
  Eigen::VectorXd mean = Eigen::Map<const Eigen::VectorXd>(meanRaw.data(), 3 * N);
  const auto      basisRaw = r.Doubles("/model/pcaBasis", dims);
  if (dims.size() != 2 || static_cast<Eigen::Index>(dims[0]) != 3 * N)
  {
    r.Fail("/model/pcaBasis", "a 3N×m array with 3N = " + std::to_string(3 * N) + " rows was expected");
  }
  const Eigen::Index m = static_cast<Eigen::Index>(dims[1]);
  Eigen::MatrixXd    basis = Eigen::Map<const RowMajorMatrix>(basisRaw.data(), 3 * N, m);
  const auto         varRaw = r.Doubles("/model/pcaVariance", dims);
  if (dims.size() != 1 || static_cast<Eigen::Index>(dims[0]) != m)
  {
    r.Fail("/model/pcaVariance",
           "length " + (dims.empty() ? std::string("0") : std::to_string(dims[0])) + " for " + std::to_string(m) +
             " modes");
  }
  Eigen::VectorXd variance = Eigen::Map<const Eigen::VectorXd>(varRaw.data(), m);
  const double    noise = r.Scalar("/model/noiseVariance");
  if (!mean.allFinite() || !basis.allFinite() || !variance.allFinite() || !std::isfinite(noise))
  {
    cfThrowMacro(fileName << ": /model holds non-finite values (NaN or infinity)");
  }
  if ((m > 0 && variance.minCoeff() < 0.0) || noise < 0.0)
  {
    cfThrowMacro(fileName << ": /model holds a negative variance");
  }
  if (minor == 8)
  {
    // statismo 0.8 stored U·D.
    for (Eigen::Index j = 0; j < m; ++j)
    {
      if (variance[j] > 0.0)
      {
        basis.col(j) /= std::sqrt(variance[j]);
      }
    }
  }
  {
    // Files written in single precision (scalismo, statismo's float option) hold an orthonormal basis to about
    // 1e-6: float32 rounds each entry to 6e-8 relative, and a Gram entry sums 3N such products, so even a model
    // of 10^6 points stays below 1e-4. A basis stored as U·D (statismo 0.8 read as 0.9), or damaged, is off by
    // far more than 1e-3.
    const Eigen::MatrixXd gram = basis.transpose() * basis;
    const double          error = (gram - Eigen::MatrixXd::Identity(m, m)).cwiseAbs().maxCoeff();
    if (m > 0 && !(error < 1e-3))
    {
      cfThrowMacro(fileName << ": /model/pcaBasis columns are not orthonormal (max |UᵀU − I| = " << error << ")");
    }
  }

  // Segments: ours, or a single one for files from other tools.
  auto representer = ShapeRepresenter::New();
  if (r.Exists("/cranioface/numberOfSegments"))
  {
    const int    ns = static_cast<int>(r.Count("/cranioface/numberOfSegments", 1000));
    Eigen::Index offset = 0;
    if (ns <= 0)
    {
      r.Fail("/cranioface/numberOfSegments", "no segment");
    }
    for (int s = 0; s < ns; ++s)
    {
      const std::string g = "/cranioface/segment_" + std::to_string(s);
      const std::string name = r.String(g + "/name");
      // Counts of points are bounded by the representer's (a template has at most 2^31 points).
      const auto         limit = static_cast<double>(std::numeric_limits<std::int32_t>::max());
      const Eigen::Index off = static_cast<Eigen::Index>(r.Count(g + "/pointOffset", limit));
      const Eigen::Index np = static_cast<Eigen::Index>(r.Count(g + "/numberOfPoints", limit));
      const Eigen::Index ntp = static_cast<Eigen::Index>(r.Count(g + "/templateNumberOfPoints", limit));
      if (off != offset || np <= 0 || off + np > N)
      {
        r.Fail(g, "segment table inconsistent with the representer's " + std::to_string(N) + " points");
      }
      offset += np;
      const auto segCells = r.Int64s(g + "/cells", dims);
      if (dims.size() != 2 || (dims[0] > 0 && dims[1] != 3))
      {
        r.Fail(g + "/cells", "an F×3 array was expected");
      }
      TriangleMesh::TriangleArrayType tri =
        Eigen::Map<const RowMajorIndexMatrix>(segCells.data(), static_cast<Eigen::Index>(dims[0]), 3);
      if (tri.size() > 0 && (tri.minCoeff() < 0 || tri.maxCoeff() >= np))
      {
        r.Fail(g + "/cells", "a triangle refers to a point outside the segment");
      }
      const auto tplCells = r.Int64s(g + "/templateCells", dims);
      if (dims.size() != 2 || (dims[0] > 0 && dims[1] != 3))
      {
        r.Fail(g + "/templateCells", "an F×3 array was expected");
      }
      TriangleMesh::TriangleArrayType templateTri =
        Eigen::Map<const RowMajorIndexMatrix>(tplCells.data(), static_cast<Eigen::Index>(dims[0]), 3);
      if (templateTri.size() > 0 && (templateTri.minCoeff() < 0 || templateTri.maxCoeff() >= ntp))
      {
        r.Fail(g + "/templateCells", "a triangle refers to a point outside the template");
      }
      ShapeRepresenter::LineArrayType lines;
      if (r.Exists(g + "/lines"))
      {
        const auto linesRaw = r.Int64s(g + "/lines", dims);
        if (dims.size() != 2 || dims[1] != 2)
        {
          r.Fail(g + "/lines", "an L×2 array was expected");
        }
        lines = Eigen::Map<const RowMajorIndexMatrix>(linesRaw.data(), static_cast<Eigen::Index>(dims[0]), 2);
        if (lines.size() > 0 && (lines.minCoeff() < 0 || lines.maxCoeff() >= np))
        {
          r.Fail(g + "/lines", "a line refers to a point outside the segment");
        }
      }
      const auto                idsRaw = r.Int64s(g + "/templatePointIds", dims);
      std::vector<std::int64_t> ids(idsRaw.begin(), idsRaw.end());
      auto                      mesh = TriangleMesh::New();
      mesh->SetPoints(points.middleRows(off, np));
      mesh->SetTriangles(tri);
      const std::string pd = g + "/pointData";
      if (r.Exists(pd))
      {
        Handle     group(H5Gopen2(file.get(), pd.c_str(), H5P_DEFAULT), H5Gclose);
        H5G_info_t info;
        H5Gget_info(group.get(), &info);
        for (hsize_t k = 0; k < info.nlinks; ++k)
        {
          char linkName[1024] = { 0 };
          H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, linkName, sizeof(linkName), H5P_DEFAULT);
          const std::string path = pd + "/" + linkName;
          const auto        values = r.Doubles(path, dims);
          if (dims.size() != 2 || static_cast<Eigen::Index>(dims[0]) != np)
          {
            r.Fail(path, "one row per segment point was expected");
          }
          TriangleMesh::DataArrayType a =
            Eigen::Map<const RowMajorMatrix>(values.data(), np, static_cast<Eigen::Index>(dims[1]));
          mesh->SetPointData(linkName, a, r.StringAttribute(path, "integral") == "true");
        }
      }
      if (ids.empty() && np != ntp)
      {
        r.Fail(g, "point count differs from the template's without template point ids");
      }
      representer->AddSegmentSubset(name, mesh, ids, ntp, templateTri, std::move(lines));
    }
    if (offset != N)
    {
      r.Fail("/cranioface", "segments cover " + std::to_string(offset) + " of " + std::to_string(N) + " points");
    }
  }
  else
  {
    auto mesh = TriangleMesh::New();
    mesh->SetPoints(points);
    if (cells.cols() == 2)
    {
      representer->AddLineSegment("shape", mesh, cells);
    }
    else
    {
      mesh->SetTriangles(cells);
      representer->AddSegmentSubset("shape", mesh, {}, N, mesh->GetTriangles());
    }
  }

  auto model = ShapeModel::New();
  model->SetParameters(representer, std::move(mean), std::move(basis), std::move(variance), noise);

  const std::string        builder = r.Exists(StatismoBuilderGroup) ? StatismoBuilderGroup : FirstLayoutBuilderGroup;
  std::vector<std::string> subjectNames;
  if (r.Exists("/modelinfo/scores"))
  {
    const auto scoresRaw = r.Doubles("/modelinfo/scores", dims);
    if (dims.size() != 2 || static_cast<Eigen::Index>(dims[0]) != m)
    {
      r.Fail("/modelinfo/scores", "an m×n array with m = " + std::to_string(m) + " was expected");
    }
    const Eigen::Index n = static_cast<Eigen::Index>(dims[1]);
    if (r.Exists("/cranioface/subjectNames"))
    {
      subjectNames = SplitLines(r.String("/cranioface/subjectNames"), static_cast<size_t>(n));
      if (static_cast<Eigen::Index>(subjectNames.size()) != n)
      {
        r.Fail("/cranioface/subjectNames", "one name per score column was expected");
      }
    }
    else
    {
      // statismo's record of the samples, one URI per score column.
      for (Eigen::Index i = 0; i < n && r.Exists(builder + "/dataInfo/URI_" + std::to_string(i)); ++i)
      {
        subjectNames.push_back(r.String(builder + "/dataInfo/URI_" + std::to_string(i)));
      }
      if (static_cast<Eigen::Index>(subjectNames.size()) != n)
      {
        subjectNames.clear();
      }
    }
    if (n > 0) // m×0: a model without scores
    {
      model->SetScores(Eigen::Map<const RowMajorMatrix>(scoresRaw.data(), m, n), subjectNames);
    }
  }
  if (r.Exists("/cranioface/landmarkPointIds"))
  {
    const auto ids = r.Int64s("/cranioface/landmarkPointIds", dims);
    const auto names = SplitLines(r.String("/cranioface/landmarkNames"), ids.size());
    const auto segs = SplitLines(r.String("/cranioface/landmarkSegments"), ids.size());
    if (names.size() != ids.size() || segs.size() != ids.size())
    {
      r.Fail("/cranioface/landmarkNames", "one name and segment per landmark was expected");
    }
    LandmarkList landmarks(ids.size());
    for (size_t i = 0; i < ids.size(); ++i)
    {
      landmarks[i].Label = names[i];
      landmarks[i].Segment = segs[i];
      landmarks[i].Vertex = ids[i];
    }
    try
    {
      model->SetLandmarks(landmarks);
    }
    catch (const itk::ExceptionObject & e)
    {
      cfThrowMacro(fileName << ": " << QuoteInputBytes(e.GetDescription(), MaximumQuotedPath)); // names from the file
    }
  }
  if (extraGroups)
  {
    extraGroups(r, *model);
  }
  std::string                        builderName, buildTime;
  std::map<std::string, std::string> parameters;
  if (r.Exists("/modelinfo/build-time"))
  {
    buildTime = r.String("/modelinfo/build-time");
  }
  if (r.Exists(builder + "/builderName"))
  {
    builderName = r.String(builder + "/builderName");
  }
  if (r.Exists(builder + "/parameters"))
  {
    Handle     group(H5Gopen2(file.get(), (builder + "/parameters").c_str(), H5P_DEFAULT), H5Gclose);
    H5G_info_t info;
    H5Gget_info(group.get(), &info);
    for (hsize_t k = 0; k < info.nlinks; ++k)
    {
      char linkName[1024] = { 0 };
      H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, linkName, sizeof(linkName), H5P_DEFAULT);
      try
      {
        parameters[linkName] = r.String(builder + "/parameters/" + linkName);
      }
      catch (const itk::ExceptionObject &)
      {
        // statismo stores some parameters as numbers; keep what we can read as text.
      }
    }
  }
  model->SetBuilderInfo(builderName, parameters, buildTime);
  return model;
}
} // namespace cf
