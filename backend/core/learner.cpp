#include "core/learner.hpp"

#include <algorithm>
#include <numeric>
#include <optional>

#include "core/em.hpp"
#include "core/em_init.hpp"
#include "core/evidence.hpp"
#include "core/pruning.hpp"
#include "core/replay.hpp"
#include "core/rls.hpp"
#include "core/trust_region.hpp"
#include "core/validation.hpp"

namespace wsmoe {

namespace {

constexpr double kMinExpertWeight = 1e-8;  // N_k below this: the expert keeps its parameters (em.hpp)

class OnlineWake final : public WakePhase {
 public:
  explicit OnlineWake(const OnlineOptions& options) : learner_(options) {}
  int learn(Model& model, const Data& day, std::span<const int> order, Rng& rng, int forced) override {
    return learner_.learn_pass(model, day, order, rng, forced);
  }

 private:
  OnlineLearner learner_;
};

class RulePruning final : public PruningPhase {
 public:
  explicit RulePruning(const PruningOptions& options) : options_(options) {}
  int prune(Model& model, Vector& zeta, const Data& today) override { return wsmoe::prune(model, zeta, today, options_); }

 private:
  PruningOptions options_;
};

class TrustRegionEm final : public OptimizationPhase {
 public:
  TrustRegionEm(const OptimizationOptions& options, double new_gate_variance)
      : options_(options), min_gate_eigenvalue_(options.covariance_floor * new_gate_variance) {}

  [[nodiscard]] Vector bounds(const Model& model, const Vector& zeta) const override {
    if (!options_.bounds) return {};
    return trust_region_bounds(model, zeta, options_.max_bound, options_.time_consolidation);
  }

  void optimise(Model& model, const Data& today, const Vector& epsilon,
                const std::function<void(int)>& after_iteration) override {
    if (options_.bounds) {
      const TrustRegion region{model, epsilon, options_.expert_kl,  // the reference: the model as it began
                               options_.evidence == Evidence::remembered, options_.bound_priors};
      bool settled = false;  // after an iteration that changed nothing, every further one is the same no-op
      for (int i = 1; i <= options_.iterations; ++i) {
        if (!settled) {
          bool changed = true;
          bounded_em_iteration(model, today, region, kMinExpertWeight, &changed);
          settled = !changed;
        }
        after_iteration(i);
      }
    } else {
      MStepOptions m_options{options_.learn_expert_variance, kMinExpertWeight};
      m_options.keep_underdetermined = options_.keep_underdetermined;
      m_options.keep_undetermined_directions = options_.keep_undetermined_directions;
      m_options.min_gate_eigenvalue = min_gate_eigenvalue_;
      m_options.remembered_evidence = options_.evidence == Evidence::remembered;
      for (int i = 1; i <= options_.iterations; ++i) {
        em_iteration(model, today, m_options);
        after_iteration(i);
      }
    }
  }

 private:
  OptimizationOptions options_;
  double min_gate_eigenvalue_;
};

class RuleValidation final : public ValidationPhase {
 public:
  explicit RuleValidation(const ValidationOptions& options) : options_(options) {}
  [[nodiscard]] ValidationVerdict accept(const Evaluation& before, const Evaluation& after,
                                         Eigen::Index n_points) const override {
    return judge_cycle(before, after, n_points, options_);
  }

 private:
  ValidationOptions options_;
};

Data append(const Data& a, const Data& b) {
  if (a.size() == 0) return b;
  Data out;
  out.inputs.resize(a.size() + b.size(), a.input_dim());
  out.inputs << a.inputs, b.inputs;
  out.targets.resize(a.size() + b.size(), a.output_dim());
  out.targets << a.targets, b.targets;
  return out;
}

/// A day's points: those learned and those withheld for validation, each part in the day's order.
struct HoldoutSplit {
  Data learned;
  Data held_out;
};

/// Withholds holdout_count(n, fraction) of `day`'s points, drawn from `rng` (no draw when none is withheld).
HoldoutSplit split_holdout(const Data& day, double fraction, Rng& rng) {
  const Eigen::Index n = day.size();
  const Eigen::Index count = holdout_count(n, fraction);
  if (count == 0) return {day, Data{}};
  std::vector<bool> withheld(static_cast<std::size_t>(n), false);
  const std::vector<int> order = rng.permutation(static_cast<int>(n));
  for (Eigen::Index i = 0; i < count; ++i) withheld[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])] = true;
  std::vector<Eigen::Index> learned, held_out;
  for (Eigen::Index i = 0; i < n; ++i) (withheld[static_cast<std::size_t>(i)] ? held_out : learned).push_back(i);
  const auto rows = [&day](const std::vector<Eigen::Index>& index) {
    return Data{day.inputs(index, Eigen::all), day.targets(index, Eigen::all)};
  };
  return {rows(learned), rows(held_out)};
}

}  // namespace

std::unique_ptr<WakePhase> make_wake_phase(const OnlineOptions& o) { return std::make_unique<OnlineWake>(o); }
std::unique_ptr<PruningPhase> make_pruning_phase(const PruningOptions& o) { return std::make_unique<RulePruning>(o); }
std::unique_ptr<OptimizationPhase> make_optimization_phase(const OptimizationOptions& o, double new_gate_variance) {
  return std::make_unique<TrustRegionEm>(o, new_gate_variance);
}
std::unique_ptr<ValidationPhase> make_validation_phase(const ValidationOptions& o) {
  return std::make_unique<RuleValidation>(o);
}

WakeSleepLearner::WakeSleepLearner(LearnerOptions options, int input_dim, int output_dim, std::uint64_t seed,
                                   const Data* evaluation, Observer* observer)
    : options_(options),
      model_(input_dim, output_dim),
      rng_(seed),
      replay_rng_(seed ^ kReplaySeedStream),
      observer_(observer),
      wake_(make_wake_phase(options.online)),
      pruning_(make_pruning_phase(options.pruning)),
      optimization_(make_optimization_phase(options.optimization, options.online.gate_variance)),
      validation_(make_validation_phase(options.validation)) {
  model_.set_rls_centre(options_.online.rls_centre);  // so a night without a day before it knows them too
  set_evaluation(evaluation);
}

void WakeSleepLearner::start_from(Model model) {
  if (model.input_dim() != model_.input_dim() || model.output_dim() != model_.output_dim())
    throw std::invalid_argument("init_model: its input/output dimensions do not match the data");
  model_ = std::move(model);
  express_rls_in(model_, options_.online.rls_centre);  // its rls_p, saved in its own run's coordinates, in ours
}

void WakeSleepLearner::check_stop() const {
  if (observer_ != nullptr && observer_->stop_requested()) throw Cancelled();
}

void WakeSleepLearner::report(int day, Phase phase, int iteration, int accepted,
                              std::optional<ValidationCheck> validation) {
  if (observer_ == nullptr) return;
  CurvePoint point{day, phase, iteration, model_.size(), 0.0, 0.0, accepted, std::move(validation)};
  if (evaluator_ && !model_.empty()) {
    const Evaluation e = evaluator_(model_);
    point.ll = e.log_likelihood;
    point.rmse = e.rmse;
  }
  observer_->on_curve(point, model_);
}

void WakeSleepLearner::learn_day(const Data& day) {
  wake(day);
  sleep();
}

void WakeSleepLearner::wake(const Data& points) {
  if (points.input_dim() != model_.input_dim() || points.output_dim() != model_.output_dim())
    throw std::invalid_argument("day data dimensions do not match the model");
  const int day_number = model_.day() + 1;
  HoldoutSplit parts =
      holds_out() ? split_holdout(points, options_.validation.holdout_fraction, rng_) : HoldoutSplit{points, Data{}};
  if (options_.wake_enabled) learn_online(parts.learned, day_number);
  // Never earlier days' data unless archiving; the holdout is kept apart.
  if (options_.archiving || day_open_) {
    held_ = append(held_, parts.learned);
    held_out_ = append(held_out_, parts.held_out);
  } else {
    held_ = std::move(parts.learned);
    held_out_ = std::move(parts.held_out);
  }
  day_open_ = true;
}

void WakeSleepLearner::sleep() {
  if (!day_open_) throw std::logic_error("no day to end: wake on the day's points first");
  const int day_number = model_.day() + 1;
  if (options_.sleep_enabled) night(held_, day_number);
  for (auto& e : model_.experts()) {
    e.age += 1.0;
    e.swa = 0.0;
  }
  model_.set_day(day_number);
  day_open_ = false;
  if (observer_ != nullptr) observer_->on_day_end(day_number, model_);
}

void WakeSleepLearner::set_evaluation(const Data* evaluation) {
  evaluation_ = evaluation;
  evaluator_ = evaluation != nullptr && evaluation->size() > 0
                   ? Evaluator([evaluation](const Model& m) { return evaluate(m, *evaluation); })
                   : Evaluator();
}

void WakeSleepLearner::learn_online(const Data& day, int day_number) {
  if (observer_ != nullptr) observer_->on_phase(day_number, Phase::wake);
  const auto n = static_cast<int>(day.size());
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  if (options_.order == Order::sorted) {
    const auto& column = day.inputs.col(options_.split_column);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return column(a) < column(b); });
  }
  for (int epoch = 1; epoch <= options_.epochs; ++epoch) {
    check_stop();
    if (options_.order == Order::shuffled) order = rng_.permutation(n);
    int forced = 0;  // the first init_experts samples a fresh model sees each create an expert
    if (model_.day() == 0) {
      forced = static_cast<int>(std::clamp<long>(options_.online.init_experts - fresh_samples_, 0, n));
      fresh_samples_ += n;
    }
    wake_->learn(model_, day, order, rng_, forced);
    report(day_number, Phase::wake, epoch);
  }
}

bool WakeSleepLearner::holds_out() const {
  return options_.validation.data == ValidationData::holdout && options_.validation.enabled && options_.sleep_enabled;
}

const Data& WakeSleepLearner::validation_data(const Data& learned) const {
  switch (options_.validation.data) {
    case ValidationData::test:
      if (evaluation_ != nullptr && evaluation_->size() > 0) return *evaluation_;
      break;
    case ValidationData::holdout:
      if (held_out_.size() > 0) return held_out_;  // none when every day so far had one point
      break;
    case ValidationData::day: break;
  }
  return learned;
}

void WakeSleepLearner::night(const Data& data, int day_number) {
  if (model_.empty()) throw std::invalid_argument("the night has no model to work on (online learning is off?)");
  // Earlier regions, replayed from the model as the night begins, join today's validation points.
  const Data& validation_points = validation_data(data);
  const Data replayed = options_.validation.enabled
                            ? replay_points(model_, data, validation_points.size(), options_.validation.replay, replay_rng_)
                            : Data{};
  const Data with_replay = replayed.size() > 0 ? append(validation_points, replayed) : Data{};
  const Data& validation = replayed.size() > 0 ? with_replay : validation_points;
  const bool snapshots = observer_ != nullptr && observer_->wants_snapshots();
  std::optional<Evaluation> kept;  // an accepted cycle's figures: the next cycle's "before"
  for (int cycle = 1; cycle <= options_.sleep.max_cycles; ++cycle) {
    check_stop();
    const Model before_cycle = model_;
    const int size_before = model_.size();
    Vector zeta = normalise_activity(cycle == 1 ? slow_wave_activity(model_) : responsibility_mass(model_, data));

    if (options_.pruning.enabled) {
      if (observer_ != nullptr) observer_->on_phase(day_number, Phase::prune);
      pruning_->prune(model_, zeta, data);
      report(day_number, Phase::prune, cycle);
    }

    Vector epsilon;
    Model after_optimisation;
    if (options_.optimization.enabled) {
      if (observer_ != nullptr) observer_->on_phase(day_number, Phase::optimize);
      epsilon = optimization_->bounds(
          model_, options_.optimization.bound_share == BoundShare::evidence
                      ? evidence_share(model_, responsibility_mass(model_, data))
                      : zeta);
      if (snapshots) observer_->on_snapshot({day_number, cycle, false, &model_, &epsilon, -1});
      optimization_->optimise(model_, data, epsilon, [&](int iteration) {
        check_stop();
        report(day_number, Phase::optimize, iteration);
      });
      if (snapshots) after_optimisation = model_;
    }

    int accepted = -1;
    if (options_.validation.enabled) {
      if (observer_ != nullptr) observer_->on_phase(day_number, Phase::validate);
      const Evaluation before = kept ? *kept : evaluate(before_cycle, validation);
      const Evaluation after = evaluate(model_, validation);
      const ValidationVerdict verdict = validation_->accept(before, after, validation.size());
      accepted = verdict.accepted() ? 1 : 0;
      if (accepted == 0) model_ = before_cycle;  // exact rollback
      kept = after;
      report(day_number, Phase::validate, cycle, accepted,
             ValidationCheck{validation.size(), before.log_likelihood, after.log_likelihood, before.rmse, after.rmse,
                             verdict.reason});
    }
    if (snapshots && options_.optimization.enabled)
      observer_->on_snapshot({day_number, cycle, true, &after_optimisation, &epsilon, accepted});

    if (accepted == 0 || model_.size() == size_before) break;
  }
  // With archiving the night already sleeps on every day's points, which is that evidence exactly.
  if (options_.optimization.evidence == Evidence::remembered && !options_.archiving)
    remember_evidence(model_, data, options_.optimization.evidence_decay);
}

Model fit_em(const Data& train, const EmOptions& options, std::uint64_t seed, const Evaluator& evaluator,
             Observer* observer) {
  Rng rng(seed);
  Model model = initial_em_model(train, options, rng);
  const MStepOptions m_options{options.learn_expert_variance, kMinExpertWeight};
  if (observer != nullptr) observer->on_phase(1, Phase::optimize);
  for (int i = 1; i <= options.iterations; ++i) {
    if (observer != nullptr && observer->stop_requested()) throw Cancelled();
    if (i == 1 && options.first_step == EmFirstStep::gating)
      m_step(model, streamed_statistics(model, train, Weights::gating), m_options);
    else
      em_iteration(model, train, m_options);
    if (observer != nullptr) {
      CurvePoint point{1, Phase::optimize, i, model.size(), 0.0, 0.0, -1, std::nullopt};
      if (evaluator) {
        const Evaluation e = evaluator(model);
        point.ll = e.log_likelihood;
        point.rmse = e.rmse;
      }
      observer->on_curve(point, model);
    }
  }
  for (auto& e : model.experts()) {  // one day learned, like a wake-sleep model after its first night
    e.age += 1.0;
    e.swa = 0.0;
  }
  model.set_day(1);
  return model;
}

}  // namespace wsmoe
