#pragma once
/// The wsmoe version and the git commit it was built from (recorded in config.json).
#include <string>

namespace wsmoe {

std::string version();
/// The commit hash at configure time, or "unknown" outside a git checkout.
std::string git_commit();
/// "native" (-march=native) or "portable" (x86-64-v2), and the compiler flags.
std::string build_kind();
std::string build_flags();
/// The compiler and its version, e.g. "GNU 12.2.0".
std::string compiler();

}  // namespace wsmoe
