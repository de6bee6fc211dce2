#include "experiment/version.hpp"

namespace wsmoe {

std::string version() { return WSMOE_VERSION; }
std::string git_commit() { return WSMOE_GIT_COMMIT; }
std::string build_kind() { return WSMOE_BUILD_KIND; }
std::string build_flags() { return WSMOE_BUILD_FLAGS; }
std::string compiler() { return WSMOE_COMPILER; }

}  // namespace wsmoe
