#include "cfCraniofacialTemplates.h"

#include <Eigen/Geometry>
#include "itkThinPlateSplineKernelTransform.h"

#include "cfLandmarkIO.h"
#include "cfMacro.h"
#include "cfMeshMeasures.h"
#include "cfParallelFor.h"
#include "cfMeshIO.h"
#include "cfStringUtilities.h"
#include "cfTemporaryOutputPath.h"

#include "cfJSONProblem.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <set>

namespace cf
{
namespace
{
/** Read's interpretation of template.json (nlohmann throws on a value of the wrong type: Read names the file). */
void
ReadDescription(CraniofacialTemplates & t, const nlohmann::json & description, const std::string & descriptionPath);
} // namespace

void
CraniofacialTemplates::RequireNumberOfPoints(CraniofacialPart part, TriangleMesh::IndexType count,
                                             const std::string & what) const
{
  const TriangleMesh * mesh = this->GetMesh(part);
  const auto           have = mesh ? static_cast<TriangleMesh::IndexType>(mesh->GetNumberOfPoints()) : 0;
  if (have != count)
  {
    cfThrowMacro(Folder << ": the " << CraniofacialPartName(part) << " template has " << have << " vertices, " << what
                        << " " << count << " (not the same templates)");
  }
}

CraniofacialTemplates
CraniofacialTemplates::Read(const std::string & folder)
{
  CraniofacialTemplates t;
  t.Folder = folder;
  const std::string descriptionPath = folder + "/template.json";
  std::ifstream     in(descriptionPath);
  if (!in)
  {
    cfThrowMacro(descriptionPath << ": cannot open (a templates folder is written by HeadPhantom --templates)");
  }
  nlohmann::json description;
  try
  {
    in >> description;
  }
  catch (const nlohmann::json::exception & e)
  {
    cfThrowMacro(descriptionPath << ": " << JSONProblem(e));
  }
  if (!description.is_object())
  {
    cfThrowMacro(descriptionPath << ": not a JSON object");
  }
  try
  {
    ReadDescription(t, description, descriptionPath);
  }
  catch (const nlohmann::json::exception & e)
  {
    cfThrowMacro(descriptionPath << ": " << JSONProblem(e));
  }
  return t;
}

namespace
{
void
ReadDescription(CraniofacialTemplates & t, const nlohmann::json & description, const std::string & descriptionPath)
{
  const std::string & folder = t.Folder;
  if (!description.contains("meshes") || !description["meshes"].is_object())
  {
    cfThrowMacro(descriptionPath << ": no \"meshes\" object");
  }
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    const std::string name = CraniofacialPartName(static_cast<CraniofacialPart>(p));
    if (!description["meshes"].contains(name) || !description["meshes"][name].is_string())
    {
      cfThrowMacro(descriptionPath << ": no \"" << name << "\" mesh");
    }
    const std::string meshPath = folder + "/" + description["meshes"][name].get<std::string>();
    t.Meshes[p] = ReadMesh(meshPath);
    if (t.Meshes[p]->GetNumberOfPoints() == 0)
    {
      cfThrowMacro(meshPath << ": empty mesh");
    }
  }
  // Which mesh each landmark is on comes from template.json; the positions from the Slicer file (they agree,
  // the file is what users edit).
  std::map<std::string, unsigned int> partOfLabel;
  if (description.contains("landmarks"))
  {
    if (!description["landmarks"].is_array())
    {
      cfThrowMacro(descriptionPath << ": \"landmarks\" is not an array");
    }
    for (const auto & l : description["landmarks"])
    {
      if (!l.is_object())
      {
        cfThrowMacro(descriptionPath << ": a landmark is not an object with \"name\" and \"mesh\"");
      }
      const std::string mesh = l.value("mesh", "");
      const std::string label = l.value("name", "");
      for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
      {
        if (mesh == CraniofacialPartName(static_cast<CraniofacialPart>(p)))
        {
          partOfLabel[label] = p;
        }
      }
      if (partOfLabel.count(label) == 0)
      {
        cfThrowMacro(descriptionPath << ": landmark \"" << label << "\" is on mesh \"" << mesh
                                     << "\", not cranium, mandible or face");
      }
      if (l.contains("description") && l["description"].is_string())
      {
        t.LandmarkDescriptions[label] = l["description"].get<std::string>();
      }
    }
  }
  if (description.contains("regionArray") && description["regionArray"].is_string())
  {
    t.RegionArrayName = description["regionArray"].get<std::string>();
  }
  if (description.contains("regions") && description["regions"].is_array())
  {
    for (const auto & r : description["regions"])
    {
      if (r.is_object() && r.contains("label") && r["label"].is_number_integer())
      {
        const auto label = r["label"].get<std::int64_t>();
        if (label < 0 || label > std::numeric_limits<int>::max() || r["label"].is_number_unsigned() != (label >= 0))
        {
          cfThrowMacro(descriptionPath << ": region label " << label << " is not a label (0 to 2^31 - 1)");
        }
        t.Regions.emplace_back(static_cast<int>(label), r.value("name", ""));
      }
    }
  }
  const std::string landmarksPath = folder + "/landmarks.mrk.json";
  if (!partOfLabel.empty())
  {
    const LandmarkSet set = ReadLandmarks(landmarksPath);
    for (const auto & l : set)
    {
      const auto it = partOfLabel.find(l.Label);
      if (it != partOfLabel.end())
      {
        t.Landmarks[it->second].push_back(Landmark{ l.Label, l.Position });
      }
    }
  }
}
} // namespace

namespace
{
TriangleMesh::IndexType
ClosestVertex(const TriangleMesh & mesh, const std::array<double, 3> & x)
{
  const Eigen::RowVector3d q(x[0], x[1], x[2]);
  Eigen::Index             best = -1;
  (mesh.GetPoints().rowwise() - q).rowwise().squaredNorm().minCoeff(&best);
  return best;
}
} // namespace

void
CraniofacialTemplates::Write(const std::string & folder, const std::string & meshExtension,
                             const std::string & source) const
{
  static const std::set<std::string> extensions{ ".vtk", ".vtp", ".stl", ".ply", ".obj" };
  if (extensions.count(meshExtension) == 0)
  {
    cfThrowMacro("mesh extension '" << meshExtension << "': not one of .vtk, .vtp, .stl, .ply, .obj");
  }
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    if (Meshes[p].IsNull() || Meshes[p]->GetNumberOfPoints() == 0)
    {
      cfThrowMacro(folder << ": no " << CraniofacialPartName(static_cast<CraniofacialPart>(p)) << " template to write");
    }
  }
  TemporaryOutputPath tmp(folder);
  std::filesystem::create_directories(tmp.GetPath());
  const std::filesystem::path dir(tmp.GetPath());

  nlohmann::json j;
  j["format"] = "CranioFace templates";
  j["formatVersion"] = 1;
  j["coordinateSystem"] = "LPS";
  j["units"] = "mm";
  if (!source.empty())
  {
    j["source"] = source;
  }
  LandmarkSet    set;
  nlohmann::json landmarks = nlohmann::json::array();
  set.Name = "TemplateLandmarks";
  for (unsigned int p = 0; p < NumberOfCraniofacialParts; ++p)
  {
    const std::string name = CraniofacialPartName(static_cast<CraniofacialPart>(p));
    const std::string file = name + "_template" + meshExtension;
    WriteMesh(Meshes[p], (dir / file).string());
    j["meshes"][name] = file;
    j["numberOfVertices"][name] = Meshes[p]->GetNumberOfPoints();
    for (const auto & l : Landmarks[p])
    {
      const auto        d = LandmarkDescriptions.find(l.Label);
      const std::string text = d == LandmarkDescriptions.end() ? std::string() : d->second;
      set.Add(l.Label, l.Position, text);
      landmarks.push_back({ { "name", l.Label },
                            { "description", text },
                            { "mesh", name },
                            { "templateVertex", ClosestVertex(*Meshes[p], l.Position) },
                            { "position", { l.Position[0], l.Position[1], l.Position[2] } } });
    }
  }
  WriteLandmarks(set, (dir / "landmarks.mrk.json").string(), CoordinateSystem::LPS);
  j["regionArray"] = RegionArrayName;
  j["regions"] = nlohmann::json::array();
  for (const auto & r : Regions)
  {
    j["regions"].push_back({ { "label", r.first }, { "name", r.second } });
  }
  j["landmarks"] = landmarks;
  const std::string descriptionPath = (dir / "template.json").string();
  std::ofstream     out(descriptionPath);
  out << j.dump(2) << '\n';
  out.close();
  if (!out)
  {
    cfThrowMacro(folder << "/template.json: cannot write");
  }
  tmp.Commit();
}
bool
GetFittedTemplateSimilarity(const FittedTemplate & fit, TriangleMesh::IndexType first, TriangleMesh::IndexType count,
                            Eigen::Matrix3d & matrix, Eigen::Vector3d & offset)
{
  const TriangleMesh * templ = fit.Template;
  const TriangleMesh * fitted = fit.Fitted;
  if (!templ || !fitted || templ->GetNumberOfPoints() != fitted->GetNumberOfPoints())
  {
    return false;
  }
  const auto                           n = static_cast<TriangleMesh::IndexType>(templ->GetNumberOfPoints());
  const auto                           end = count < 0 ? n : std::min(n, first + count);
  const bool                           hasValid = fitted->HasPointData("Valid");
  std::vector<TriangleMesh::IndexType> ids;
  for (auto i = std::max<TriangleMesh::IndexType>(0, first); i < end; ++i)
  {
    if (!hasValid || fitted->GetPointData("Valid")(i, 0) > 0.5)
    {
      ids.push_back(i);
    }
  }
  if (ids.size() < 3)
  {
    return false;
  }
  Eigen::Matrix3Xd from(3, ids.size()), to(3, ids.size());
  for (size_t k = 0; k < ids.size(); ++k)
  {
    from.col(static_cast<Eigen::Index>(k)) = templ->GetPoints().row(ids[k]).transpose();
    to.col(static_cast<Eigen::Index>(k)) = fitted->GetPoints().row(ids[k]).transpose();
  }
  const Eigen::Matrix4d T = Eigen::umeyama(from, to, true);
  matrix = T.topLeftCorner<3, 3>();
  offset = T.topRightCorner<3, 1>();
  return true;
}

void
GetFittedPartSimilarity(const MeshToMeshRegistrationFilter & fit, TriangleMesh::IndexType first,
                        TriangleMesh::IndexType count, Eigen::Matrix3d & matrix, Eigen::Vector3d & offset)
{
  fit.GetFittedSimilarity(matrix, offset);
  // itk::MeshSource has no const GetOutput(); reading it changes nothing.
  const TriangleMesh * fitted = const_cast<MeshToMeshRegistrationFilter &>(fit).GetOutput();
  if (fitted != nullptr && fitted->HasPointData("Valid"))
  {
    GetFittedTemplateSimilarity({ fit.GetInput(), fitted }, first, count, matrix, offset);
  }
}

void
StartFromCraniumPose(const MeshToMeshRegistrationFilter & cranium, MeshToMeshRegistrationFilter & part,
                     TriangleMesh::IndexType first, TriangleMesh::IndexType count)
{
  if (part.GetStart() != RegistrationStart::PoseSearch)
  {
    part.RemoveInitialPose();
    return;
  }
  Eigen::Matrix3d matrix;
  Eigen::Vector3d offset;
  GetFittedPartSimilarity(cranium, first, count, matrix, offset);
  part.SetInitialPose(matrix, offset);
}

CarriedTemplate
CarryWithFits(const std::vector<FittedTemplate> & fits, const TriangleMesh & templateMesh,
              const LandmarkList & landmarks, unsigned controlPoints)
{
  // The fits' valid vertices, template and fitted positions.
  std::vector<Eigen::Vector3d> from, to;
  for (const auto & fit : fits)
  {
    if (!fit.Template || !fit.Fitted || fit.Template->GetNumberOfPoints() != fit.Fitted->GetNumberOfPoints())
    {
      continue;
    }
    const bool hasValid = fit.Fitted->HasPointData("Valid");
    for (Eigen::Index i = 0; i < fit.Template->GetNumberOfPoints(); ++i)
    {
      if (!hasValid || fit.Fitted->GetPointData("Valid")(i, 0) > 0.5)
      {
        from.emplace_back(fit.Template->GetPoints().row(i).transpose());
        to.emplace_back(fit.Fitted->GetPoints().row(i).transpose());
      }
    }
  }
  if (from.size() < 10)
  {
    cfThrowMacro("carrying a template with the fits: " << from.size()
                                                       << " valid fitted vertices, at least 10 are needed");
  }
  const auto       n = static_cast<Eigen::Index>(from.size());
  Eigen::Matrix3Xd X(3, n), Y(3, n);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    X.col(i) = from[static_cast<size_t>(i)];
    Y.col(i) = to[static_cast<size_t>(i)];
  }
  CarriedTemplate carried;
  if (!GetFittedTemplateSimilarity(fits.front(), 0, -1, carried.Matrix, carried.Offset))
  {
    cfThrowMacro("carrying a template with the fits: fewer than 3 valid vertices in the first fit, which places the "
                 "template");
  }
  const Eigen::Matrix3d back = carried.Matrix.inverse();

  std::vector<TriangleMesh::IndexType> all(from.size());
  std::iota(all.begin(), all.end(), 0);
  using SplineType = itk::ThinPlateSplineKernelTransform<double, 3>;
  auto     sourcePoints = SplineType::PointSetType::New();
  auto     targetPoints = SplineType::PointSetType::New();
  unsigned id = 0;
  for (const auto i : FarthestPointSamples(TriangleMesh::PointArrayType(X.transpose()), all, controlPoints))
  {
    SplineType::InputPointType a, b;
    for (unsigned c = 0; c < 3; ++c)
    {
      a[c] = X(c, i);
      b[c] = Y(c, i);
    }
    sourcePoints->SetPoint(id, a);
    targetPoints->SetPoint(id, b);
    ++id;
  }
  auto spline = SplineType::New();
  spline->SetSourceLandmarks(sourcePoints);
  spline->SetTargetLandmarks(targetPoints);
  spline->ComputeWMatrix();
  // x ↦ S⁻¹·spline(x): carried onto the subject, back into the template's frame.
  const auto carry = [&](const double * x, double * y) {
    SplineType::InputPointType p;
    for (unsigned c = 0; c < 3; ++c)
    {
      p[c] = x[c];
    }
    const auto                  q = spline->TransformPoint(p);
    Eigen::Map<Eigen::Vector3d> out(y);
    out = back * (Eigen::Vector3d(q[0], q[1], q[2]) - carried.Offset);
  };
  carried.Mesh = TriangleMesh::New();
  carried.Mesh->DeepCopy(&templateMesh);
  TriangleMesh::PointArrayType points(templateMesh.GetNumberOfPoints(), 3);
  ParallelFor(
    points.rows(), [&](Eigen::Index i) { carry(templateMesh.GetPoints().row(i).data(), points.row(i).data()); }, 256);
  carried.Mesh->SetPoints(std::move(points));
  carried.Landmarks = landmarks;
  for (auto & l : carried.Landmarks)
  {
    const auto position = l.Position;
    carry(position.data(), l.Position.data());
  }
  return carried;
}

bool
CanCarry(const std::vector<FittedTemplate> & fits)
{
  for (const auto & fit : fits)
  {
    if (!fit.Template || !fit.Fitted || fit.Fitted->GetNumberOfPoints() == 0 ||
        fit.Template->GetNumberOfPoints() != fit.Fitted->GetNumberOfPoints())
    {
      return false;
    }
    const Eigen::Index n = fit.Fitted->GetNumberOfPoints();
    const bool         hasValid = fit.Fitted->HasPointData("Valid"), hasDistance = fit.Fitted->HasPointData("Distance");
    Eigen::Index       valid = 0;
    double             distance = 0.0;
    for (Eigen::Index i = 0; i < n; ++i)
    {
      if (!hasValid || fit.Fitted->GetPointData("Valid")(i, 0) > 0.5)
      {
        ++valid;
        distance += hasDistance ? std::abs(fit.Fitted->GetPointData("Distance")(i, 0)) : 0.0;
      }
    }
    if (static_cast<double>(valid) < CarryMinimumValidFraction * static_cast<double>(n) ||
        distance > CarryMaximumMeanDistance * static_cast<double>(valid))
    {
      return false;
    }
  }
  return !fits.empty();
}

void
StartFromCarriedTemplate(const CarriedTemplate & carried, MeshToMeshRegistrationFilter & fit)
{
  const TriangleMesh * moving = fit.GetInput();
  if (moving == nullptr || moving->GetNumberOfPoints() != carried.Mesh->GetNumberOfPoints() ||
      moving->GetPoints() != carried.Mesh->GetPoints())
  {
    fit.SetMovingMesh(carried.Mesh);
  }
  if (!SameLabelsAndPositions(carried.Landmarks, fit.GetMovingLandmarks()))
  {
    fit.SetMovingLandmarks(carried.Landmarks);
  }
  fit.SetInitialPose(carried.Matrix, carried.Offset);
}
} // namespace cf
