#include "cfFacePredictionCalibrationHDF5IO.h"

#include "cfMacro.h"
#include "cfShapeModelHDF5IO.h"

namespace cf
{
namespace
{
const std::string Group = "/cranioface/prediction";
} // namespace

void
FacePredictionCalibrationHDF5IO::Write(const ShapeModel *                               model,
                                       const std::optional<FacePredictionCalibration> & calibration,
                                       const std::string &                              fileName)
{
  if (!calibration)
  {
    ShapeModelHDF5IO::Write(model, fileName);
    return;
  }
  if (model != nullptr && model->GetRepresenter() != nullptr) // else ShapeModelHDF5IO::Write says there is no model
  {
    calibration->Validate(*model);
  }
  const FacePredictionCalibration & c = *calibration;
  ShapeModelHDF5IO::Write(model, fileName, [&c](ShapeModelHDF5IO::GroupWriter & w) {
    const std::string g = Group + "/";
    w.Group(Group);
    w.String(g + "targetSegment", c.TargetSegment);
    w.Lines(g + "knownSegments", c.KnownSegments);
    w.Int(g + "numberOfModes", static_cast<int>(c.NumberOfModes));
    w.Double(g + "noiseVariance", c.NoiseVariance);
    w.Double(g + "uncertaintyScale", c.UncertaintyScale);
    w.Int(g + "numberOfFolds", static_cast<int>(c.NumberOfFolds));
    w.Double(g + "meanError", c.MeanError);
    w.Double(g + "leastSquaresMeanError", c.LeastSquaresMeanError);
    w.Double(g + "fractionWithin2Sd", c.FractionWithin2Sd);
    w.Int(g + "skullWarpControlPoints", static_cast<int>(c.SkullWarp.Enabled ? c.SkullWarp.ControlPoints : 0u));
    w.Double(g + "skullWarpSmoothing", c.SkullWarp.Smoothing);
  });
}

ShapeModel::Pointer
FacePredictionCalibrationHDF5IO::Read(const std::string &                        fileName,
                                      std::optional<FacePredictionCalibration> & calibration)
{
  auto model = ReadAnyModel(fileName, calibration);
  model->GetRepresenter()->RequireTriangleCells(fileName);
  return model;
}

ShapeModel::Pointer
FacePredictionCalibrationHDF5IO::ReadAnyModel(const std::string &                        fileName,
                                              std::optional<FacePredictionCalibration> & calibration)
{
  std::optional<FacePredictionCalibration> read;
  auto model = ShapeModelHDF5IO::Read(fileName, [&read](const ShapeModelHDF5IO::GroupReader & r, const ShapeModel & m) {
    if (!r.Exists(Group))
    {
      return;
    }
    const std::string         g = Group + "/";
    FacePredictionCalibration c;
    c.TargetSegment = r.String(g + "targetSegment");
    c.KnownSegments = r.Lines(g + "knownSegments");
    c.NumberOfModes = static_cast<ShapeModel::IndexType>(r.Count(g + "numberOfModes", 1e9));
    c.NoiseVariance = r.Scalar(g + "noiseVariance");
    c.UncertaintyScale = r.Scalar(g + "uncertaintyScale");
    c.NumberOfFolds = static_cast<unsigned>(r.Count(g + "numberOfFolds", 1e9));
    c.MeanError = r.Scalar(g + "meanError");
    c.LeastSquaresMeanError = r.Scalar(g + "leastSquaresMeanError");
    c.FractionWithin2Sd = r.Scalar(g + "fractionWithin2Sd");
    if (r.Exists(g + "skullWarpControlPoints")) // absent in files written before the skull warp
    {
      c.SkullWarp.ControlPoints = static_cast<unsigned>(r.Count(g + "skullWarpControlPoints", 1e9));
      c.SkullWarp.Enabled = c.SkullWarp.ControlPoints > 0;
      c.SkullWarp.Smoothing = r.Scalar(g + "skullWarpSmoothing");
    }
    try
    {
      c.Validate(m);
    }
    catch (const itk::ExceptionObject & e)
    {
      cfThrowMacro(r.GetFileName() << ": " << Group << ": " << e.GetDescription());
    }
    read = c;
  });
  calibration = read;
  return model;
}
} // namespace cf
