#ifndef cfLandmarkIO_h
#define cfLandmarkIO_h

#include "cfCoordinateSystem.h"
#include "cfLandmarkSet.h"

#include "itkMacro.h" // itk::ExceptionObject, thrown on errors

#include <string>

namespace cf
{
/** Reads 3D Slicer landmarks and returns them in LPS, whatever system the file uses.
 *
 * - `.mrk.json` (any `.json`): Slicer's markups format (schema v1.0.x); the first markup of type
 *   "Fiducial" (or the first markup with control points); `coordinateSystem` LPS or RAS, LPS when absent as
 *   the schema says; control points without a defined position (`positionStatus` other than "defined") are
 *   skipped.
 * - `.fcsv`: Slicer's legacy CSV; `# CoordinateSystem = LPS|RAS|0|1` (0 = RAS, 1 = LPS in old files;
 *   RAS when the line is absent, as in files from Slicer before 4.11); columns from the `# columns =` line
 *   when present, else Slicer's id,x,y,z,ow,ox,oy,oz,vis,sel,lock,label,desc,associatedNodeID; quoted fields
 *   allowed.
 *
 * Missing files, malformed JSON or CSV, non-numeric or non-finite coordinates throw itk::ExceptionObject with
 * a one-line message naming the file (and line for .fcsv). \ingroup CranioFaceIO */
LandmarkSet
ReadLandmarks(const std::string & path);

/** Writes landmarks (given in LPS) as `.mrk.json`/`.json` or `.fcsv`, in `system` (positions are converted
 * when RAS is asked for), in files 3D Slicer 5 opens. Temporary file then rename, like every CranioFace
 * writer. \ingroup CranioFaceIO */
void
WriteLandmarks(const LandmarkSet & landmarks, const std::string & path,
               CoordinateSystem system = CoordinateSystem::LPS);
} // namespace cf

#endif
