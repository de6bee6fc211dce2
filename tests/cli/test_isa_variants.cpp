// The portable build's choice of variant executable (cli/isa.hpp): the rule on its own, then start-up of a
// copy of the built binary beside stand-in variants (scripts that print which level ran). The stand-ins
// only start where the binary's level is below the CPU's (the portable build of the sanitizer stage, not
// a native build).
#include <doctest/doctest.h>
#include <sys/stat.h>

#include "cli/isa.hpp"
#include "cli_harness.hpp"

using namespace wsmoe::cli;
using wsmoe_test::Outcome;
using wsmoe_test::TempDir;

namespace {

const std::filesystem::path kDir = "/opt/wsmoe/bin";

std::optional<std::filesystem::path> chosen(IsaLevel compiled, std::optional<IsaLevel> cpu,
                                            const std::optional<std::string>& requested,
                                            const std::vector<IsaLevel>& variants) {
  const VariantChoice choice = choose_variant(compiled, cpu, requested, variants, kDir);
  REQUIRE(choice.error.empty());
  return choice.executable;
}

std::filesystem::path variant(IsaLevel level) { return kDir / variant_file_name(level); }

/// Runs `<environment> <binary> --version` with stdout and stderr captured.
Outcome run(const std::string& environment, const std::filesystem::path& binary, const TempDir& dir) {
  const std::string command = "env " + environment + " " + binary.string() + " --version >" + (dir / "out") +
                              " 2>" + (dir / "err") + " </dev/null";
  const int raw = std::system(command.c_str());
  return Outcome{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, wsmoe_test::slurp(dir / "out"),
                 wsmoe_test::slurp(dir / "err")};
}

void write_executable(const std::filesystem::path& path, const std::string& text, mode_t mode = 0755) {
  wsmoe_test::write_text(path, text);
  REQUIRE(::chmod(path.c_str(), mode) == 0);
}

}  // namespace

TEST_CASE("levels have one name each, in order") {
  for (IsaLevel level : {IsaLevel::x86_64, IsaLevel::v2, IsaLevel::v3, IsaLevel::v4})
    CHECK(parse_level(level_name(level)) == level);
  CHECK(level_name(IsaLevel::v3) == "x86-64-v3");
  CHECK(level_description(IsaLevel::v4) == "x86-64-v4 (AVX-512)");
  CHECK(variant_file_name(IsaLevel::v4) == "wsmoe-x86-64-v4");
  CHECK_FALSE(parse_level("avx2"));
  CHECK_FALSE(parse_level("X86-64-V3"));
  CHECK(IsaLevel::v2 < IsaLevel::v3);
}

TEST_CASE("this CPU runs at least the level the tests were compiled for") {
  const std::optional<IsaLevel> cpu = cpu_level();
  REQUIRE(cpu);
  CHECK(*cpu >= compiled_level());
}

TEST_CASE("start-up takes the widest variant the CPU runs") {
  const std::vector<IsaLevel> both{IsaLevel::v3, IsaLevel::v4};
  CHECK(chosen(IsaLevel::v2, IsaLevel::v4, std::nullopt, both) == variant(IsaLevel::v4));
  CHECK(chosen(IsaLevel::v2, IsaLevel::v3, std::nullopt, both) == variant(IsaLevel::v3));
  CHECK_FALSE(chosen(IsaLevel::v2, IsaLevel::v2, std::nullopt, both));
  // A CPU whose flags cannot be read gets this executable's level, the only one known to run.
  CHECK_FALSE(chosen(IsaLevel::v2, std::nullopt, std::nullopt, both));
  // Only the variants present count; none at or below this executable's level is ever taken.
  CHECK(chosen(IsaLevel::v2, IsaLevel::v4, std::nullopt, {IsaLevel::v3}) == variant(IsaLevel::v3));
  CHECK_FALSE(chosen(IsaLevel::v2, IsaLevel::v3, std::nullopt, {IsaLevel::v4}));
  CHECK_FALSE(chosen(IsaLevel::v2, IsaLevel::v4, std::nullopt, {}));
  CHECK_FALSE(chosen(IsaLevel::v4, IsaLevel::v4, std::nullopt, both));
}

TEST_CASE("WSMOE_ISA caps the level") {
  const std::vector<IsaLevel> both{IsaLevel::v3, IsaLevel::v4};
  CHECK(chosen(IsaLevel::v2, IsaLevel::v4, "x86-64-v3", both) == variant(IsaLevel::v3));
  CHECK_FALSE(chosen(IsaLevel::v2, IsaLevel::v4, "x86-64-v2", both));
  // A cap above the CPU's level is the CPU's level: the cap is a ceiling, not a demand.
  CHECK(chosen(IsaLevel::v2, IsaLevel::v3, "x86-64-v4", both) == variant(IsaLevel::v3));
  CHECK(chosen(IsaLevel::v4, IsaLevel::v4, "x86-64-v4", {}) == std::nullopt);
}

TEST_CASE("a WSMOE_ISA that cannot be honoured is an error naming it") {
  const VariantChoice unknown = choose_variant(IsaLevel::v2, IsaLevel::v4, "avx2", {IsaLevel::v3}, kDir);
  CHECK_FALSE(unknown.executable);
  CHECK(unknown.error.find("WSMOE_ISA") != std::string::npos);
  CHECK(unknown.error.find("'avx2'") != std::string::npos);
  CHECK(unknown.error.find("x86-64-v3") != std::string::npos);  // the levels it takes are listed
  const VariantChoice below = choose_variant(IsaLevel::v4, IsaLevel::v4, "x86-64-v2", {}, kDir);
  CHECK_FALSE(below.executable);
  CHECK(below.error.find("WSMOE_ISA") != std::string::npos);
  CHECK(below.error.find("x86-64-v4") != std::string::npos);
}

TEST_CASE("the binary starts the variant chosen, with its arguments, and refuses a bad WSMOE_ISA") {
  const TempDir dir("isa-variants");
  const std::filesystem::path binary = dir.path() / "wsmoe";
  std::filesystem::copy_file(WSMOE_BINARY, binary);
  const IsaLevel compiled = compiled_level();
  const IsaLevel cpu = cpu_level().value_or(compiled);
  // What the binary prints when it runs itself (no variants lie beside the built one in a test build).
  const std::string own = run("-u WSMOE_ISA", WSMOE_BINARY, dir).out;
  REQUIRE_FALSE(own.empty());

  const Outcome bogus = run("WSMOE_ISA=avx2", binary, dir);
  CHECK(bogus.status == 2);
  CHECK(bogus.err.find("WSMOE_ISA") != std::string::npos);
  CHECK(bogus.out.empty());
  CHECK(run("WSMOE_ISA=" + std::string(level_name(compiled)), binary, dir).status == 0);
  if (compiled > IsaLevel::x86_64) {
    const Outcome below = run("WSMOE_ISA=x86-64", binary, dir);
    CHECK(below.status == 2);
    CHECK(below.err.find("cannot run at x86-64") != std::string::npos);
  }

  // Stand-ins for every level above the binary's, each printing its level and the arguments it got.
  std::vector<IsaLevel> above;
  for (IsaLevel level : {IsaLevel::v2, IsaLevel::v3, IsaLevel::v4})
    if (level > compiled) {
      above.push_back(level);
      write_executable(dir.path() / variant_file_name(level),
                       "#!/bin/sh\necho \"" + std::string(level_name(level)) + " ran with: $*\"\n");
    }
  const Outcome started = run("-u WSMOE_ISA", binary, dir);
  CHECK(started.status == 0);
  if (above.empty() || cpu == compiled) {
    CHECK(started.out == own);  // nothing wider than itself runs here
    return;
  }
  CHECK(started.out == std::string(level_name(cpu)) + " ran with: --version\n");
  // Capped at the binary's own level, it runs itself.
  CHECK(run("WSMOE_ISA=" + std::string(level_name(compiled)), binary, dir).out == own);

  // A variant file that is not executable is not a variant; one that cannot start leaves this binary running.
  const std::filesystem::path widest = dir.path() / variant_file_name(cpu);
  REQUIRE(::chmod(widest.c_str(), 0644) == 0);
  const Outcome skipped = run("-u WSMOE_ISA", binary, dir);
  if (above.front() < cpu) CHECK(skipped.out.find(" ran with: --version") != std::string::npos);
  CHECK(skipped.out.find(std::string(level_name(cpu)) + " ran") == std::string::npos);
  write_executable(widest, "not a program\n");
  const Outcome broken = run("-u WSMOE_ISA", binary, dir);
  CHECK(broken.status == 0);
  CHECK(broken.out == own);
  CHECK(broken.err.find("could not start") != std::string::npos);
}
