#ifndef cfShapeModelModesFiles_h
#define cfShapeModelModesFiles_h

#include "cfCSVTable.h"
#include "cfShapeModelModes.h"
#include "cfSkullFaceModes.h"

#include <string>
#include <vector>

namespace cf
{
/** \file
 * The files a look inside a shape model is written as (ExploreShapeModel): shapes as meshes, the explained variance as
 * a table and a plot, and the folder of the mean and both sides of several modes.
 * \ingroup CranioFacePrediction */

/** Columns mode, variance, standard_deviation, explained_fraction, cumulative_fraction: one row per mode. */
CSVTable
ModeVarianceTable(const std::vector<ModeVariance> & rows);

/** A scree plot (SVG): each mode's explained fraction as bars, the cumulative fraction as a line. */
void
WriteModeVariancePlot(const std::vector<ModeVariance> & rows, const std::string & title, const std::string & path);

/** Writes a mesh of the model (ShapeModelModes::MakeMesh); a line-mesh model's shapes (statismo's contour models) get
 * the model's lines as cells. */
void
WriteModelShape(const ShapeModelModes & modes, const TriangleMesh * mesh, const std::string & path);

/** The skull at mean + k·σ of skull mode `mode` (one mesh of its bone segments) and the face predicted for it; an
 * empty path is not written. */
void
WriteSkullModeShapes(const ShapeModelModes & modes, SkullFaceModes & skull, unsigned mode, double k,
                     const std::string & skullPath, const std::string & facePath);

/** Into an existing folder: mean<extension>, mode_NN_{minus,plus}Ksd of each of `batch` (k = the modes'
 * GetStandardDeviations()), variance.csv and variance.svg (titled "<modelName>: explained variance"); with `skull`
 * also skullmode_NN_{minus,plus}Ksd_{skull,face} of the batch modes the skull has, and skull_variance.csv. */
void
WriteModesFolder(const ShapeModelModes & modes, SkullFaceModes * skull, const std::vector<unsigned> & batch,
                 const std::string & folder, const std::string & extension, const std::string & modelName);
} // namespace cf

#endif
