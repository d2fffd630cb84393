// The only file that sees the version and commit macros, so a new commit recompiles one file.
#include "core/report.h"

namespace fabkit {

std::string fabkit_version() { return FABKIT_VERSION; }
std::string fabkit_git_commit() { return FABKIT_GIT_COMMIT; }

}  // namespace fabkit
