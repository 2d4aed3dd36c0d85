#ifndef cfCLITemporaryRegistry_h
#define cfCLITemporaryRegistry_h

#include <string>

// Private to CranioFaceCLI: the temporary outputs of the running CLI, kept in fixed storage so that a
// SIGINT/SIGTERM handler (Slicer's Cancel, Ctrl-C) can unlink them with async-signal-safe calls only.
namespace cf
{
namespace cli
{
/** `path` is unlinked (or rmdir'ed) and then `folder` (its hidden temporary folder, may be empty) rmdir'ed. */
void
RegisterTemporary(const std::string & path, const std::string & folder = "");
void
ClearTemporaries();
/** Installs the SIGINT/SIGTERM/SIGHUP handlers; returns false when they were already installed. */
bool
InstallTemporaryCleanupHandlers();
void
RestoreSignalHandlers();
} // namespace cli
} // namespace cf

#endif
