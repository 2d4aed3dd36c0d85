#ifndef cfCoordinateSystem_h
#define cfCoordinateSystem_h

#include <ostream>

namespace cf
{
/** The two patient coordinate systems found in files. CranioFace works in LPS (ITK's and DICOM's convention);
 * 3D Slicer works in RAS internally and marks its files with the system they are stored in. Converting
 * between the two negates x and y, which is a rotation by 180° about z: triangle orientation and handedness
 * are kept. \ingroup CranioFaceIO */
enum class CoordinateSystem
{
  LPS,
  RAS
};

/** The largest coordinate magnitude (mm) the mesh and landmark readers accept: 1 km. No scanner or 3D Slicer
 * frame puts a head there; larger values are damaged numbers, which would overflow the squared distances of
 * registration and measurement to infinity. \ingroup CranioFaceIO */
constexpr double MaximumCoordinateMagnitude = 1.0e6;

inline const char *
CoordinateSystemToString(CoordinateSystem system)
{
  return system == CoordinateSystem::RAS ? "RAS" : "LPS";
}

inline std::ostream &
operator<<(std::ostream & os, CoordinateSystem system)
{
  return os << CoordinateSystemToString(system);
}
} // namespace cf

#endif
