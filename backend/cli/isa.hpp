#pragma once
/// Instruction-set levels, and the portable build's choice among its variant executables.
///
/// The portable build (-DWSMOE_NATIVE=OFF) is the whole program compiled for the x86-64 psABI level
/// x86-64-v2, plus the same program compiled for x86-64-v3 (AVX2, FMA) and x86-64-v4 (AVX-512), installed
/// beside it as `wsmoe-x86-64-v3` and `wsmoe-x86-64-v4`. At start-up `wsmoe` replaces itself (execv) with
/// the widest variant this CPU runs. A variant is a complete build of one level, so a run's results are
/// bitwise those of any build of that level and, as in every build, identical for any thread count. Whole
/// programs rather than per-kernel dispatch keep Eigen's own kernels, its alignment and every inlined
/// template of one build consistent with the level chosen.
///
/// `WSMOE_ISA=<level>` caps the level: `WSMOE_ISA=x86-64-v2` gives the same numbers on every x86-64-v2
/// machine, at the cost of speed (docs/performance.md says which figures move between levels).
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace wsmoe::cli {

/// The x86-64 psABI micro-architecture levels, in increasing order.
enum class IsaLevel { x86_64, v2, v3, v4 };

/// "x86-64", "x86-64-v2", "x86-64-v3", "x86-64-v4": the names -march and WSMOE_ISA take.
std::string_view level_name(IsaLevel level);
/// The name and what it adds, e.g. "x86-64-v4 (AVX-512)".
std::string level_description(IsaLevel level);
/// The level named `name` (as level_name gives it), if any.
std::optional<IsaLevel> parse_level(std::string_view name);

/// The level this executable was compiled for, from the compiler's macros.
IsaLevel compiled_level();
/// The highest level this CPU and its kernel offer, from /proc/cpuinfo's flags (Linux lists AVX-512 only
/// where the kernel saves its registers), or none where they cannot be read.
std::optional<IsaLevel> cpu_level();

/// The value of the first line of /proc/cpuinfo that starts with `key`, or "" (not Linux, no such line).
std::string cpuinfo(const char* key);

/// The executable name of a variant: "wsmoe-x86-64-v4".
std::string variant_file_name(IsaLevel level);

/// What start-up does: run this executable, run a variant, or refuse the environment.
struct VariantChoice {
  /// The variant to exec, or none to go on in this executable.
  std::optional<std::filesystem::path> executable;
  /// Why not, when this executable cannot run as asked (exit status 2); empty otherwise.
  std::string error;
};

/// The widest variant in `variants` (levels present beside this executable) above `compiled`, at most the
/// CPU's level and the cap `requested` (WSMOE_ISA's value, if set). `requested` that names no level, or
/// one below `compiled` (this executable cannot go lower), is an error naming WSMOE_ISA. A cap above the
/// CPU's level is no error: the CPU's level is used.
VariantChoice choose_variant(IsaLevel compiled, std::optional<IsaLevel> cpu,
                             const std::optional<std::string>& requested, const std::vector<IsaLevel>& variants,
                             const std::filesystem::path& directory);

/// The levels above this executable's whose variants lie in `directory` (executable files), lowest first;
/// none in a variant itself (a variant run by its own name stays that level).
std::vector<IsaLevel> installed_variants(const std::filesystem::path& directory);

/// Start-up: execs the variant choose_variant picks for this process (its environment's WSMOE_ISA, the
/// variants beside /proc/self/exe) with the same arguments and environment. Returns 0 to go on in this
/// executable, 2 after printing to stderr why the environment cannot be honoured. A variant that fails to
/// start is reported on stderr and this executable goes on.
int exec_widest_variant(char** argv);

}  // namespace wsmoe::cli
