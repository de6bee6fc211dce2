// `wsmoe bench [--json] [--repeat N]`: the engine's speed on fixed seeds and sizes (docs/performance.md).
//
// Every figure is the median of `repeat` timed runs of the same work (wall clock); the set-up (data,
// starting model) is built once, outside the timing. The JSON keys are the ones docs/performance.md lists.
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/isa.hpp"
#include "core/batch.hpp"
#include "core/em.hpp"
#include "core/em_init.hpp"
#include "core/online.hpp"
#include "core/rng.hpp"
#include "core/trust_region.hpp"
#include "experiment/presets.hpp"
#include "experiment/reproduce.hpp"
#include "experiment/suite.hpp"
#include "experiment/runner.hpp"
#include "experiment/tasks.hpp"
#include "experiment/version.hpp"

#ifdef WSMOE_HAVE_OPENMP
#include <omp.h>
#endif

namespace wsmoe::cli {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

struct BenchArgs {
  bool json = false;
  int repeat = 5;
  std::string only = "all";
};

/// Wall-clock and process CPU seconds (all threads) of one timed run.
struct Timing {
  double wall = 0.0;
  double cpu = 0.0;
};

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

class Stopwatch {
 public:
  Stopwatch() : wall_(Clock::now()), cpu_(cpu_seconds()) {}
  [[nodiscard]] Timing elapsed() const {
    return {std::chrono::duration<double>(Clock::now() - wall_).count(), cpu_seconds() - cpu_};
  }

 private:
  Clock::time_point wall_;
  double cpu_;
};

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/// The medians over `repeat` calls of `run`, which returns the Timing of the part it times.
template <class Run>
Timing median_timing(int repeat, Run&& run) {
  std::vector<double> wall, cpu;
  for (int r = 0; r < repeat; ++r) {
    const Timing t = run();
    wall.push_back(t.wall);
    cpu.push_back(t.cpu);
  }
  return {median(wall), median(cpu)};
}

/// `n` points of the built-in task `name` (experiment/tasks.hpp) from `seed`.
Data task_points(const char* name, Eigen::Index n, std::uint64_t seed) { return builtin_task(name).generate(n, seed); }

/// A 7-joint arm's size: n points x ~ U(−1, 1)²¹ (the q, q̇, q̈ of 7 joints) and 7 outputs
/// y_m = sin(π x_m) + x_{7+m} x_{14+m} + N(0, 0.1²), m = 0 … 6: the speed at D = 21, M = 7 (no arm's physics).
Data arm7_sized_points(Eigen::Index n, std::uint64_t seed) {
  constexpr int kJoints = 7;
  Rng rng(seed);
  Data data{Matrix(n, 3 * kJoints), Matrix(n, kJoints)};
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int j = 0; j < 3 * kJoints; ++j) data.inputs(i, j) = rng.uniform(-1.0, 1.0);
    for (int m = 0; m < kJoints; ++m)
      data.targets(i, m) = std::sin(std::numbers::pi * data.inputs(i, m)) +
                           data.inputs(i, kJoints + m) * data.inputs(i, 2 * kJoints + m) + 0.1 * rng.normal();
  }
  return data;
}

// ---- online learning ------------------------------------------------------------------------------

struct OnlineCase {
  std::string key;
  std::string title;
  Data stream;
  OnlineOptions options;
};

std::vector<OnlineCase> online_cases() {
  std::vector<OnlineCase> cases;
  const OnlineOptions sine;  // the thesis' sine settings (the defaults of docs/config.md, threshold 1e-60): ≈ 20 experts
  cases.push_back({"sine", "sine, D = 1, thesis settings", task_points("sine", 400000, 11), sine});
  OnlineOptions cross;  // threshold chosen for about 60 experts with the default gate variance 0.001
  cross.splitting_threshold = 1e-9;
  cross.expert_variance = 0.01;
  cases.push_back({"cross", "2-D cross, D = 2", task_points("cross", 400000, 12), cross});
  OnlineOptions d8;  // 64 experts from the first 64 samples, then no split (the split test never fires)
  d8.init_experts = 64;
  d8.splitting_threshold = 1e-300;
  d8.gate_variance = 0.05;
  d8.expert_variance = 0.01;
  cases.push_back({"d8_k64", "D = 8, 64 experts", task_points("d8", 100000, 13), d8});
  OnlineOptions d21 = d8;  // the same set-up at a 7-joint arm's size: 100 experts from the first 100 samples
  d21.init_experts = 100;
  cases.push_back({"d21_k100", "D = 21, M = 7, 100 experts", arm7_sized_points(50000, 14), d21});
  return cases;
}

struct OnlineFigure {
  double samples_per_s = 0.0;
  double cpu_samples_per_s = 0.0;  ///< per CPU second
  int experts = 0;
};

/// One pass over the stream in its (random) order, from an empty model, on one thread.
OnlineFigure measure_online(const OnlineCase& c, int repeat) {
  OnlineFigure figure;
  const Timing t = median_timing(repeat, [&] {
    Model model(static_cast<int>(c.stream.input_dim()), static_cast<int>(c.stream.output_dim()));
    OnlineLearner learner(c.options);
    Rng rng(7);
    std::vector<int> order(static_cast<std::size_t>(c.stream.size()));
    std::iota(order.begin(), order.end(), 0);  // the streams are drawn in random order already
    const Stopwatch watch;
    learner.learn_pass(model, c.stream, order, rng, c.options.init_experts);
    const Timing elapsed = watch.elapsed();
    figure.experts = model.size();
    return elapsed;
  });
  figure.samples_per_s = static_cast<double>(c.stream.size()) / t.wall;
  figure.cpu_samples_per_s = static_cast<double>(c.stream.size()) / t.cpu;
  return figure;
}

// ---- one EM iteration -----------------------------------------------------------------------------

struct EmCase {
  std::string key;
  Data (*points)(Eigen::Index n, std::uint64_t seed);  ///< the points it fits
  Eigen::Index n;
  int k;
};

Data d8_points(Eigen::Index n, std::uint64_t seed) { return task_points("d8", n, seed); }

/// The dense arithmetic of one E- plus M-step (docs/performance.md), a multiply-add counted as two flops:
/// per point and expert, the whitening L⁻¹(x − μ) and its squared norm D(D+1) + 2D, the prediction and
/// residual 2(D+1)M + 2M, the weighted gram of z = [x − c; 1] and its cross terms with y
/// 2((D+1)(D+2)/2 + (D+1)M + M).
double em_flops(const Data& data, int k) {
  const auto d = static_cast<double>(data.input_dim());
  const auto m = static_cast<double>(data.output_dim());
  const double per_pair = d * (d + 1) + 2 * d + 2 * (d + 1) * m + 2 * m + 2 * ((d + 1) * (d + 2) / 2 + (d + 1) * m + m);
  return per_pair * static_cast<double>(data.size()) * k;
}

struct EmFigure {
  Timing plain;
  Timing bounded;
  double gflops = 0.0;
  double peak_rss_mb = 0.0;
  double data_mb = 0.0;
  Eigen::Index inputs = 0;   ///< D of the task
  Eigen::Index outputs = 0;  ///< M
};

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

/// The starting model: K random training points as gate means, the first step from the gating, one EM step.
Model em_start(const Data& data, int k) {
  EmOptions options;
  options.experts = k;
  options.init = EmInit::random;
  Rng rng(5);
  Model model = initial_em_model(data, options, rng);
  m_step(model, streamed_statistics(model, data, Weights::gating), MStepOptions{});
  em_iteration(model, data, MStepOptions{});
  return model;
}

EmFigure measure_em(const EmCase& c, int repeat) {
  const Data data = c.points(c.n, 21);
  const Model start = em_start(data, c.k);
  EmFigure figure;
  figure.inputs = data.input_dim();
  figure.outputs = data.output_dim();
  figure.data_mb = static_cast<double>(data.inputs.size() + data.targets.size()) * 8.0 / (1024.0 * 1024.0);
  figure.plain = median_timing(repeat, [&] {
    Model model = start;
    const Stopwatch watch;
    em_iteration(model, data, MStepOptions{});
    return watch.elapsed();
  });
  // Bounded: every expert's bound ε_k = 1/K (max_bound 1, uniform ζ, age 1), the reference the start.
  const TrustRegion region{start, Vector::Constant(c.k, 1.0 / c.k)};
  figure.bounded = median_timing(repeat, [&] {
    Model model = start;
    const Stopwatch watch;
    bounded_em_iteration(model, data, region, 1e-8);
    return watch.elapsed();
  });
  figure.gflops = em_flops(data, c.k) / figure.plain.wall / 1e9;
  figure.peak_rss_mb = peak_rss_mb();
  return figure;
}

// ---- the machine's arithmetic rate ----------------------------------------------------------------

/// GFLOP/s of Eigen's matrix product C = A B of two n × n matrices (2n³ flops) on the threads EM uses
/// (Eigen runs its product on OpenMP's threads): the yardstick EM's rate is read against.
double dgemm_gflops(int repeat) {
  constexpr Eigen::Index kSize = 2000;
  Rng rng(3);
  Matrix a(kSize, kSize), b(kSize, kSize), c(kSize, kSize);
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    a.data()[i] = rng.uniform(-1.0, 1.0);
    b.data()[i] = rng.uniform(-1.0, 1.0);
  }
  c.noalias() = a * b;  // warm: the threads started, the pages touched
  const Timing t = median_timing(repeat, [&] {
    const Stopwatch watch;
    c.noalias() = a * b;
    return watch.elapsed();
  });
  return 2.0 * std::pow(static_cast<double>(kSize), 3) / t.wall / 1e9;
}

// ---- reproduce --------------------------------------------------------------------------------------

/// The presets' trials (10 each) in one pool, as `wsmoe reproduce` and `wsmoe suite` run them, without printing.
Timing presets_timing(const std::vector<Preset>& presets, int threads) {
  const Stopwatch watch;
  run_experiments(preset_jobs(presets, 10, threads), threads);
  return watch.elapsed();
}

// ---- the build --------------------------------------------------------------------------------------

std::string cpu_name() {
  const std::string name = cpuinfo("model name");
  const auto first = name.find_first_not_of(" \t");
  return first == std::string::npos ? "unknown" : name.substr(first);
}

#ifdef WSMOE_HAVE_OPENMP
constexpr bool kOpenMp = true;
int available_threads() { return omp_get_max_threads(); }
#else
constexpr bool kOpenMp = false;
int available_threads() { return 1; }
#endif

/// The instruction sets the figures were measured with: what the kernels were compiled for (in the portable
/// build, the variant start-up chose), their vector width, and what the CPU offers (a figure from a build
/// below the CPU's level leaves speed unused).
json isa_json() {
  const std::optional<IsaLevel> cpu = cpu_level();
#if defined(__x86_64__)
  const std::string compiled = level_description(compiled_level());
#else
  const std::string compiled = "not x86-64";
#endif
  return {{"compiled", compiled},
          {"kernel_doubles_per_vector", kLanes},
          {"cpu", cpu ? level_description(*cpu) : "unknown"}};
}

json build_json() {
  return {{"kind", build_kind()},
          {"isa", isa_json()},
          {"flags", build_flags()},
          {"compiler", compiler()},
          {"openmp", kOpenMp},
          {"threads", available_threads()},
          {"eigen_simd", Eigen::SimdInstructionSetsInUse()},
          {"cpu", cpu_name()},
          {"commit", git_commit()}};
}

std::string fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

/// One part of the bench: its JSON keys and the lines of its text report.
struct Section {
  json keys = json::object();
  std::vector<std::string> lines;
};

Section online_section(int repeat) {
  Section s;
  s.lines.push_back("online learning, one thread, one pass from an empty model:");
  for (const OnlineCase& c : online_cases()) {
    const OnlineFigure f = measure_online(c, repeat);
    s.keys["online_samples_per_s"][c.key] = f.samples_per_s;
    s.keys["online_samples_per_cpu_s"][c.key] = f.cpu_samples_per_s;
    s.keys["online_experts"][c.key] = f.experts;
    s.lines.push_back("  " + c.title + ": " + fixed(f.samples_per_s / 1e6, 3) + " M samples/s (per CPU second " +
                      fixed(f.cpu_samples_per_s / 1e6, 3) + " M; " + std::to_string(c.stream.size()) + " samples, " +
                      std::to_string(f.experts) + " experts)");
  }
  return s;
}

Section em_section(int repeat) {
  Section s;
  const double dgemm = dgemm_gflops(repeat);
  s.keys["dgemm_gflops"] = dgemm;
  s.lines.push_back("one EM iteration (E- and M-step), " + std::to_string(available_threads()) +
                    " thread(s); Eigen's DGEMM (2000 x 2000) in the same process: " + fixed(dgemm, 1) + " GFLOP/s:");
  const EmCase cases[] = {{"N100000_D8_K32", d8_points, 100000, 32},
                          {"N1000000_D8_K64", d8_points, 1000000, 64},
                          {"N100000_D21_K64", arm7_sized_points, 100000, 64}};
  for (const EmCase& c : cases) {
    const EmFigure f = measure_em(c, repeat);
    s.keys["em_iter_s"][c.key] = f.plain.wall;
    s.keys["em_iter_cpu_s"][c.key] = f.plain.cpu;
    s.keys["em_bounded_iter_s"][c.key] = f.bounded.wall;
    s.keys["em_bounded_iter_cpu_s"][c.key] = f.bounded.cpu;
    s.keys["em_gflops"][c.key] = f.gflops;
    s.keys["em_dgemm_fraction"][c.key] = f.gflops / dgemm;
    s.lines.push_back("  N = " + std::to_string(c.n) + ", D = " + std::to_string(f.inputs) + ", M = " +
                      std::to_string(f.outputs) + ", K = " + std::to_string(c.k) + ": plain " + fixed(f.plain.wall, 3) +
                      " s (" + fixed(f.gflops, 1) + " GFLOP/s, " + fixed(100.0 * f.gflops / dgemm, 0) +
                      " % of DGEMM; CPU " + fixed(f.plain.cpu, 3) + " s), bounded " + fixed(f.bounded.wall, 3) +
                      " s (CPU " + fixed(f.bounded.cpu, 3) + " s)");
    if (c.n == 1000000) {
      s.keys["peak_rss_mb"][c.key] = f.peak_rss_mb;
      const double budget = 2.0 * f.data_mb + 8.0 * static_cast<double>(c.n) * c.k / (1024.0 * 1024.0);
      s.lines.push_back("  peak resident memory of the process after it: " + fixed(f.peak_rss_mb, 0) + " MiB (data " +
                        fixed(f.data_mb, 0) + " MiB; 2 x data + 8NK bytes = " + fixed(budget, 0) + " MiB)");
    }
  }
  return s;
}

Section reproduce_section(int repeat) {
  Section s;
  json seconds = json::object(), cpu = json::object();
  for (const int threads : {1, 2}) {
    const Timing t = median_timing(repeat, [&] { return presets_timing(presets_for_table("all"), threads); });
    seconds["threads" + std::to_string(threads)] = t.wall;
    cpu["threads" + std::to_string(threads)] = t.cpu;
  }
  const double one = seconds["threads1"], two = seconds["threads2"];
  s.lines.push_back("reproduce --table all (10 trials each): 1 thread " + fixed(one, 2) + " s (CPU " +
                    fixed(cpu["threads1"].get<double>(), 2) + " s), 2 threads " + fixed(two, 2) + " s (CPU " +
                    fixed(cpu["threads2"].get<double>(), 2) + " s): " + fixed(one / two, 2) + "x");
  s.keys["reproduce_s"] = seconds;
  s.keys["reproduce_cpu_s"] = cpu;
  return s;
}

/// The whole suite once (it takes tens of seconds), on every thread.
Section suite_section(int /*repeat*/) {
  Section s;
  const Timing t = presets_timing(suite_presets(), 0);
  s.lines.push_back("suite (" + std::to_string(suite_presets().size()) + " runs, 10 trials each, one timing), " +
                    std::to_string(available_threads()) + " thread(s): " + fixed(t.wall, 2) + " s (CPU " +
                    fixed(t.cpu, 2) + " s)");
  s.keys["suite_s"] = t.wall;
  s.keys["suite_cpu_s"] = t.cpu;
  return s;
}

/// The sections, in the order they run; --only names one.
struct NamedSection {
  const char* name;
  Section (*measure)(int repeat);
};
constexpr NamedSection kSections[] = {
    {"online", online_section}, {"em", em_section}, {"reproduce", reproduce_section}, {"suite", suite_section}};

int bench_command(const BenchArgs& args) {
  json out = json::object();
  std::vector<std::string> lines;
  for (const NamedSection& section : kSections) {
    if (args.only != "all" && args.only != section.name) continue;
    if (!args.json) std::cerr << "  measuring " << section.name << "...\n";
    const Section s = section.measure(args.repeat);
    out.update(s.keys);
    lines.insert(lines.end(), s.lines.begin(), s.lines.end());
  }
  out["build"] = build_json();
  out["repeat"] = args.repeat;
  if (args.json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  const json& b = out["build"];
  std::cout << "wsmoe bench: medians of " << args.repeat << " runs, wall clock\n"
            << "build: " << b["kind"].get<std::string>() << " (" << b["flags"].get<std::string>() << "), "
            << b["compiler"].get<std::string>() << ", Eigen SIMD " << b["eigen_simd"].get<std::string>() << ", "
            << b["threads"].get<int>() << " OpenMP thread(s), " << b["cpu"].get<std::string>() << "\n"
            << "instruction sets: kernels compiled for " << b["isa"]["compiled"].get<std::string>() << " ("
            << b["isa"]["kernel_doubles_per_vector"].get<int>() << " doubles per vector); the CPU offers "
            << b["isa"]["cpu"].get<std::string>() << "\n";
  for (const auto& line : lines) std::cout << line << "\n";
  return 0;
}

}  // namespace

void register_bench_command(CLI::App& app, std::function<int()>& dispatch) {
  CLI::App* bench = app.add_subcommand("bench", "Measure the engine's speed on fixed tasks (docs/performance.md)");
  BenchArgs& args = command_args<BenchArgs>(*bench, dispatch, bench_command);
  bench->add_flag("--json", args.json, "print one JSON object (its keys: docs/performance.md)");
  bench->add_option("--repeat", args.repeat, "timed runs per figure (the median is reported)")
      ->default_val(5)->check(CLI::Range(1, 100));
  std::vector<std::string> choices;
  for (const NamedSection& section : kSections) choices.emplace_back(section.name);
  choices.emplace_back("all");
  std::string help;
  for (const std::string& choice : choices) help += (help.empty() ? "" : ", ") + choice;
  bench->add_option("--only", args.only, help)->default_val("all")->check(CLI::IsMember(choices));
}

}  // namespace wsmoe::cli
