#ifndef cfHeadPhantomCLIOptions_h
#define cfHeadPhantomCLIOptions_h

#include "cfCLIModule.h"
#include "cfHeadPhantomCohortWriter.h"

namespace cf
{
namespace cli
{
/** HeadPhantom's groups "Scanner" and "Scanning conditions" (with --clinical): one flag per field of
 * HeadPhantomCohortWriter::AcquisitionSettings, its default the struct's. */
void
AddHeadPhantomAcquisitionOptions(ModuleDescription & m);
/** The acquisition the command line asks for, in one SetAcquisition(): --clinical's preset (the writer's) or the
 * defaults, with every flag given on the command line over it. */
void
ApplyHeadPhantomAcquisitionOptions(const Context & ctx, HeadPhantomCohortWriter & writer);
} // namespace cli
} // namespace cf

#endif
