#ifndef cfFacePredictionEvaluationSummary_h
#define cfFacePredictionEvaluationSummary_h

#include "cfShapeModelEvaluation.h"

#include <string>

namespace cf
{
/** \file
 * What a report of a face-prediction evaluation (EvaluateLeaveOneOutFacePrediction) adds to its tables: the baseline
 * a prediction must beat, the per-region errors as rows, and the within-2-sd fraction when there is one.
 * \ingroup CranioFacePrediction */

/** Mean distance (mm, over the valid points of `segment`) between each subject's points and the mean of the other
 * subjects' valid points there: the error of guessing a left-out subject as the mean of the others. 0 when no point
 * has another subject to compare with. */
double
LeaveOneOutMeanShapeError(const ShapeSampleSet & samples, const std::string & segment);

/** A summary's mean_error_<region> columns as rows (region, mean_error_mm) of its first row: a table 3D Slicer shows
 * and plots. */
CSVTable
PerRegionErrorTable(const CSVTable & summary);

/** The summary's within_2sd (fraction of the face within 2 predicted std), NaN when the method gives no std. */
double
Within2SdFraction(const CSVTable & summary);
} // namespace cf

#endif
