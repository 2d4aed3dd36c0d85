#ifndef cfFacePredictionTestData_h
#define cfFacePredictionTestData_h

// What the Prediction tests measure on the ShapeModel tests' synthetic cohorts (cfShapeModelTestData.h).

#include "cfFaceFromSkullReconstructor.h"
#include "cfShapeSampleSet.h"

namespace cf
{
namespace test
{
/** Mean face vertex error (mm) of r's predictions (Predict, the model's frame) for the subjects of `test`. */
double
MeanFaceError(FaceFromSkullReconstructor * r, const ShapeSampleSet & test);
} // namespace test
} // namespace cf

#endif
