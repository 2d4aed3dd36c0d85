#ifndef cfPhantomTemplates_h
#define cfPhantomTemplates_h

// The generic phantom templates (HeadPhantomCohortWriter::WriteTemplates) read back as CraniofacialTemplates, for
// tests and benchmarks that fit templates. In CranioFacePipelineTestSupport (it needs Phantom and Pipeline).
#include "cfCraniofacialTemplates.h"

namespace cf
{
namespace test
{
/** Made once per process, in a temporary folder that is removed again. */
const CraniofacialTemplates &
PhantomTemplates();
} // namespace test
} // namespace cf

#endif
