#include "cli/isa.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

namespace wsmoe::cli {
namespace {

struct LevelRow {
  IsaLevel level;
  std::string_view name;
  std::string_view adds;
  /// The /proc/cpuinfo flags that, with the lower levels', make the level (the psABI's defining features
  /// the kernels and Eigen use).
  std::array<std::string_view, 4> cpu_flags;
};

// Each level once: its name, what it adds and the flags that tell it.
constexpr std::array<LevelRow, 4> kLevels{{
    {IsaLevel::x86_64, "x86-64", "SSE2", {}},
    {IsaLevel::v2, "x86-64-v2", "SSE4.2", {"sse4_2", "popcnt"}},
    {IsaLevel::v3, "x86-64-v3", "AVX2, FMA", {"avx2", "fma", "bmi2"}},
    {IsaLevel::v4, "x86-64-v4", "AVX-512", {"avx512f", "avx512bw", "avx512dq", "avx512vl"}},
}};

const LevelRow& row(IsaLevel level) { return kLevels[static_cast<std::size_t>(level)]; }

std::string level_list() {
  std::string names;
  for (const LevelRow& r : kLevels) names += (names.empty() ? "" : ", ") + std::string(r.name);
  return names;
}

}  // namespace

std::string cpuinfo(const char* key) {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0 && line.find(':') != std::string::npos) return line.substr(line.find(':') + 1);
  return "";
}

std::string_view level_name(IsaLevel level) { return row(level).name; }

std::string level_description(IsaLevel level) {
  return std::string(row(level).name) + " (" + std::string(row(level).adds) + ")";
}

std::optional<IsaLevel> parse_level(std::string_view name) {
  for (const LevelRow& r : kLevels)
    if (r.name == name) return r.level;
  return std::nullopt;
}

IsaLevel compiled_level() {
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
  return IsaLevel::v4;
#elif defined(__AVX2__) && defined(__FMA__)
  return IsaLevel::v3;
#elif defined(__SSE4_2__) && defined(__POPCNT__)
  return IsaLevel::v2;
#else
  return IsaLevel::x86_64;
#endif
}

std::optional<IsaLevel> cpu_level() {
  std::vector<std::string> flags;
  std::istringstream words(cpuinfo("flags"));
  for (std::string word; words >> word;) flags.push_back(word);
  if (flags.empty()) return std::nullopt;
  IsaLevel offered = IsaLevel::x86_64;
  for (const LevelRow& r : kLevels) {
    const bool has_all = std::all_of(r.cpu_flags.begin(), r.cpu_flags.end(), [&](std::string_view f) {
      return f.empty() || std::find(flags.begin(), flags.end(), f) != flags.end();
    });
    if (!has_all) break;
    offered = r.level;
  }
  return offered;
}

std::string variant_file_name(IsaLevel level) { return "wsmoe-" + std::string(level_name(level)); }

VariantChoice choose_variant(IsaLevel compiled, std::optional<IsaLevel> cpu,
                             const std::optional<std::string>& requested, const std::vector<IsaLevel>& variants,
                             const std::filesystem::path& directory) {
  IsaLevel cap = cpu.value_or(compiled);
  if (requested) {
    const std::optional<IsaLevel> asked = parse_level(*requested);
    if (!asked)
      return {std::nullopt, "WSMOE_ISA: '" + *requested + "' is not an instruction-set level; use one of " +
                                level_list() + " (or unset it for the widest this CPU runs)"};
    if (*asked < compiled)
      return {std::nullopt, "WSMOE_ISA: this executable is compiled for " + level_description(compiled) +
                                " and cannot run at " + *requested +
                                "; the portable build's `wsmoe` (-DWSMOE_NATIVE=OFF) runs any level"};
    cap = std::min(cap, *asked);
  }
  std::optional<std::filesystem::path> chosen;
  for (IsaLevel level : variants)
    if (level > compiled && level <= cap) chosen = directory / variant_file_name(level);
  return {chosen, ""};
}

std::vector<IsaLevel> installed_variants([[maybe_unused]] const std::filesystem::path& directory) {
  std::vector<IsaLevel> found;
#ifndef WSMOE_ISA_VARIANT
  for (const LevelRow& r : kLevels)
    if (r.level > compiled_level() && ::access((directory / variant_file_name(r.level)).c_str(), X_OK) == 0)
      found.push_back(r.level);
#endif
  return found;
}

int exec_widest_variant(char** argv) {
  const char* requested = std::getenv("WSMOE_ISA");
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  const std::vector<IsaLevel> variants = error ? std::vector<IsaLevel>{} : installed_variants(self.parent_path());
  const VariantChoice choice =
      choose_variant(compiled_level(), cpu_level(), requested ? std::optional<std::string>(requested) : std::nullopt,
                     variants, self.parent_path());
  if (!choice.error.empty()) {
    std::cerr << "error: " << choice.error << "\n";
    return 2;
  }
  if (!choice.executable) return 0;
  ::execv(choice.executable->c_str(), argv);
  // Only reached when the variant could not start: this executable still runs everything, more slowly.
  std::cerr << "warning: could not start " << choice.executable->string() << " (" << std::strerror(errno)
            << "); running the " << level_name(compiled_level()) << " build\n";
  return 0;
}

}  // namespace wsmoe::cli
