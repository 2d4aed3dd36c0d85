#ifndef cfCLITemporaryRegistry_h
#define cfCLITemporaryRegistry_h

#include <string>

// Private to CranioFaceCLI: the temporary outputs of the running CLI, kept in fixed storage so that a
// SIGINT/SIGTERM handler (Slicer's Cancel, Ctrl-C) can unlink them with async-signal-safe calls only.
namespace cf
{
namespace cli
{
/** On a signal `path` is unlinked (or removed with all it holds) and then `folder` (its hidden temporary
 * folder, may be empty) is removed with all it holds: a writer killed mid-write leaves its own files there. */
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
