#ifndef cfNotAHeadImages_h
#define cfNotAHeadImages_h
// Images that are not a head CT, for the tests of what the pipeline says about them: a chest CT (bone and skin, no
// skull) and a head CT's intensities remapped as a T1 MR image shows the tissues.
#include "itkImage.h"

namespace cf
{
namespace test
{
using CTImageType = itk::Image<short, 3>;

/** A chest CT at 2 mm (HU): an elliptic body 320 × 220 mm, two lungs, a vertebra and a ring of ribs, 160 mm long. */
CTImageType::Pointer
MakeChestCT();

/** The head CT `ct` (HU) as a T1 MR image shows it, in arbitrary units: air dark (20), fat bright (900), soft tissue
 * and brain grey (500), cortical bone dark (80), marrow bright (650). */
CTImageType::Pointer
HeadCTAsMR(const CTImageType * ct);
} // namespace test
} // namespace cf

#endif
