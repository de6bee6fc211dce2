#pragma once
/// The wake-sleep learner (§4.1, Algorithms 2–3; §5.1) and the three methods of §5.
///
/// A day: online learning on the day's samples (`epochs` passes, order shuffled
/// per epoch or sorted along the split column). A night: up to
/// `sleep.max_cycles` cycles of prune → optimise → validate on that day's data
/// only, stopping when a cycle removes no expert or is rejected (a rejected
/// cycle restores the model from before it exactly). Then every expert ages
/// by one day and ζ is cleared. With validation.data = holdout (and a night
/// that validates), a fraction of each day's points, drawn from the learner's
/// Rng, is withheld from both the day and the night: validation alone sees it.
///
/// The four phases are replaceable parts (§5.1): implement WakePhase,
/// PruningPhase, OptimizationPhase or ValidationPhase and hand it to the
/// learner. Progress (the rows of curves.csv) and model snapshots go to an
/// Observer. The learner keeps no data of earlier days unless `archiving` is on.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>

#include "core/model.hpp"
#include "core/online.hpp"
#include "core/options.hpp"
#include "core/rng.hpp"
#include "core/validation.hpp"

namespace wsmoe {

enum class Phase { wake, prune, optimize, validate };
inline constexpr EnumName<Phase> kPhaseNames[] = {
    {Phase::wake, "wake"}, {Phase::prune, "prune"}, {Phase::optimize, "optimize"}, {Phase::validate, "validate"}};
constexpr std::span<const EnumName<Phase>> enum_names(Phase) { return kPhaseNames; }

/// One row of curves.csv, without the per-trial step counter.
struct CurvePoint {
  int day = 1;          ///< from 1
  Phase phase = Phase::wake;
  int iteration = 1;    ///< wake: epoch; prune/validate: cycle; optimize: EM iteration (all from 1)
  int model_size = 0;
  double ll = 0.0;      ///< test log likelihood Σ log p(y|x)
  double rmse = 0.0;    ///< test RMSE
  int accepted = -1;    ///< validate rows: 1 or 0; −1 on other rows
  std::optional<ValidationCheck> validation;  ///< validate rows: what the rule compared, and why
};

/// A model at a cycle of a night, for snapshots.
struct Snapshot {
  int day = 1;
  int cycle = 1;
  bool after = false;        ///< false: after pruning, before EM; true: after EM, before validation
  const Model* model = nullptr;
  const Vector* epsilon = nullptr;  ///< ε_k per expert (empty when unbounded)
  int accepted = -1;         ///< the cycle's verdict (on `after` snapshots; −1 if not validated)
};

/// Receives progress. Every method has a default that does nothing.
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_phase(int /*day*/, Phase /*phase*/) {}
  virtual void on_curve(const CurvePoint& /*point*/, const Model& /*model*/) {}
  /// Called only when wants_snapshots() is true (they cost a model copy).
  virtual void on_snapshot(const Snapshot& /*snapshot*/) {}
  [[nodiscard]] virtual bool wants_snapshots() const { return false; }
  /// After each day (and its night), with the model as the next day starts.
  virtual void on_day_end(int /*day*/, const Model& /*model*/) {}
  /// Polled between epochs and EM iterations; true stops the run with Cancelled.
  [[nodiscard]] virtual bool stop_requested() const { return false; }
};

/// Thrown when an Observer asks the run to stop.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};

/// Computes the figures a curve point reports for a model.
using Evaluator = std::function<Evaluation(const Model&)>;

// ---- the replaceable phases -------------------------------------------------

/// Online learning by day.
class WakePhase {
 public:
  virtual ~WakePhase() = default;
  /// Learns the samples order[0], order[1], … (rows of `day`) one after another: one epoch. The
  /// first `forced` of them create an expert whatever the split test says (the first init_experts
  /// samples of a fresh model). Returns how many experts were created.
  virtual int learn(Model& model, const Data& day, std::span<const int> order, Rng& rng, int forced) = 0;
};

/// NREM 1–2.
class PruningPhase {
 public:
  virtual ~PruningPhase() = default;
  /// Prunes `model` given today's data and normalised ζ (restricted to the survivors on return).
  virtual int prune(Model& model, Vector& zeta, const Data& today) = 0;
};

/// NREM 3.
class OptimizationPhase {
 public:
  virtual ~OptimizationPhase() = default;
  /// ε_k for the coming optimisation from normalised ζ (empty when unbounded).
  [[nodiscard]] virtual Vector bounds(const Model& model, const Vector& zeta) const = 0;
  /// Optimises on today's data; calls after_iteration(i) after EM iteration i (from 1).
  virtual void optimise(Model& model, const Data& today, const Vector& epsilon,
                        const std::function<void(int)>& after_iteration) = 0;
};

/// REM.
class ValidationPhase {
 public:
  virtual ~ValidationPhase() = default;
  /// The verdict on a cycle whose figures on the `n_points` validation points went from `before` to `after`.
  [[nodiscard]] virtual ValidationVerdict accept(const Evaluation& before, const Evaluation& after,
                                                 Eigen::Index n_points) const = 0;
};

std::unique_ptr<WakePhase> make_wake_phase(const OnlineOptions& options);
std::unique_ptr<PruningPhase> make_pruning_phase(const PruningOptions& options);
/// `new_gate_variance`: the online learner's Σ = v·I for a new expert, the unit of covariance_floor.
std::unique_ptr<OptimizationPhase> make_optimization_phase(const OptimizationOptions& options,
                                                           double new_gate_variance);
std::unique_ptr<ValidationPhase> make_validation_phase(const ValidationOptions& options);

// ---- the learner --------------------------------------------------------------

struct LearnerOptions {
  OnlineOptions online;
  PruningOptions pruning;
  OptimizationOptions optimization;
  SleepOptions sleep;
  ValidationOptions validation;
  bool wake_enabled = true;   ///< online learning by day
  bool sleep_enabled = true;  ///< the night (false for method `online`)
  int epochs = 1;
  Order order = Order::shuffled;
  int split_column = 0;
  bool archiving = false;     ///< keep every day's data and sleep on all of it
};

class WakeSleepLearner {
 public:
  /// `evaluation` (the test set) is used for the curves and, with validation.data = test,
  /// for validation; it must outlive the learner. `observer` may be null. `seed` seeds the
  /// learner's Rng: the day's order, new experts' draws and the holdout.
  WakeSleepLearner(LearnerOptions options, int input_dim, int output_dim, std::uint64_t seed,
                   const Data* evaluation = nullptr, Observer* observer = nullptr);

  /// Starts from a saved model: its days, ages and slow wave state carry on.
  void start_from(Model model);

  void set_wake_phase(std::unique_ptr<WakePhase> phase) { wake_ = std::move(phase); }
  void set_pruning_phase(std::unique_ptr<PruningPhase> phase) { pruning_ = std::move(phase); }
  void set_optimization_phase(std::unique_ptr<OptimizationPhase> phase) { optimization_ = std::move(phase); }
  void set_validation_phase(std::unique_ptr<ValidationPhase> phase) { validation_ = std::move(phase); }
  /// Replaces how the curves' LL and RMSE are computed (default: evaluate() on `evaluation`),
  /// e.g. to report them in the original units of standardised data.
  void set_evaluator(Evaluator evaluator) { evaluator_ = std::move(evaluator); }

  /// A whole day: wake on `day`, then (if enabled) the night, then ageing: wake(day) and then sleep().
  void learn_day(const Data& day);
  /// The day's online learning on `points` (none when online learning is off), keeping them for its
  /// night: the first call after a night (or at the start) opens a day; later calls add to it.
  void wake(const Data& points);
  /// Ends the open day: its night on the points the day kept (when sleep is enabled), then every expert
  /// ages by one day and ζ is cleared. Throws std::logic_error when no day is open.
  void sleep();
  /// Replaces the test set of the constructor (the curves' figures, unless set_evaluator replaces them
  /// after this call, and the points validation.data = test validates on); it must outlive its use.
  void set_evaluation(const Data* evaluation);

  [[nodiscard]] const Model& model() const { return model_; }
  [[nodiscard]] const LearnerOptions& options() const { return options_; }
  /// How many samples the learner holds now (today's, or all days' with archiving), without the holdout.
  [[nodiscard]] Eigen::Index held_samples() const { return held_.size(); }
  /// How many samples it withholds for validation (today's, or all days' with archiving).
  [[nodiscard]] Eigen::Index held_out_samples() const { return held_out_.size(); }

 private:
  /// Whether each day's points are split into a part learned and a holdout only validation sees.
  [[nodiscard]] bool holds_out() const;
  /// The points the night validates on, given the points it learns from.
  [[nodiscard]] const Data& validation_data(const Data& learned) const;
  void learn_online(const Data& day, int day_number);
  void night(const Data& data, int day_number);
  void report(int day, Phase phase, int iteration, int accepted = -1,
              std::optional<ValidationCheck> validation = std::nullopt);
  void check_stop() const;

  LearnerOptions options_;
  Model model_;
  Rng rng_;         ///< the days' orders and holdouts
  Rng replay_rng_;  ///< the nights' pseudo-points (replay.hpp kReplaySeedStream)
  const Data* evaluation_ = nullptr;
  Observer* observer_;
  Evaluator evaluator_;
  Data held_;
  Data held_out_;  // validation.data = holdout: the points withheld from learning
  long fresh_samples_ = 0;  // samples seen while the model had no completed day
  bool day_open_ = false;   // wake() has begun a day that sleep() has not ended
  std::unique_ptr<WakePhase> wake_;
  std::unique_ptr<PruningPhase> pruning_;
  std::unique_ptr<OptimizationPhase> optimization_;
  std::unique_ptr<ValidationPhase> validation_;
};

/// Method `em` (§5, Table 6.3): `iterations` plain EM steps on all data from
/// initial_em_model; reports an `optimize` row after each iteration (day 1),
/// with the figures of `evaluator` (none when it is empty).
Model fit_em(const Data& train, const EmOptions& options, std::uint64_t seed, const Evaluator& evaluator,
             Observer* observer);

}  // namespace wsmoe
