/// Names of the config's enum values and the mapping of a RunConfig onto the
/// options of the core (LearnerOptions for wake-sleep and online, EmOptions for em).
#include "experiment/config.hpp"

#include "core/learner.hpp"

namespace wsmoe {

const char* to_string(MethodKind value) {
  switch (value) {
    case MethodKind::wake_sleep: return "wake_sleep";
    case MethodKind::online: return "online";
    case MethodKind::em: return "em";
  }
  return "?";
}

const char* to_string(SplitMode value) {
  switch (value) {
    case SplitMode::contiguous: return "contiguous";
    case SplitMode::random: return "random";
  }
  return "?";
}

const char* to_string(Order value) {
  switch (value) {
    case Order::shuffled: return "shuffled";
    case Order::sorted: return "sorted";
  }
  return "?";
}

const char* to_string(SplitTest value) {
  switch (value) {
    case SplitTest::density: return "density";
    case SplitTest::mahalanobis: return "mahalanobis";
  }
  return "?";
}

const char* to_string(GateAdaptation value) {
  switch (value) {
    case GateAdaptation::fixed: return "fixed";
    case GateAdaptation::mean: return "mean";
    case GateAdaptation::full: return "full";
  }
  return "?";
}

const char* to_string(NewExpert value) {
  switch (value) {
    case NewExpert::own_point: return "own_point";
    case NewExpert::nearest: return "nearest";
    case NewExpert::random: return "random";
  }
  return "?";
}

const char* to_string(Forgetting value) {
  switch (value) {
    case Forgetting::weighted: return "weighted";
    case Forgetting::literal: return "literal";
  }
  return "?";
}

const char* to_string(PruneRule value) {
  switch (value) {
    case PruneRule::protected_: return "protected";
    case PruneRule::swa: return "swa";
  }
  return "?";
}

const char* to_string(ValidationRule value) {
  switch (value) {
    case ValidationRule::relative: return "relative";
    case ValidationRule::per_point: return "per_point";
  }
  return "?";
}

const char* to_string(ValidationData value) {
  switch (value) {
    case ValidationData::test: return "test";
    case ValidationData::day: return "day";
  }
  return "?";
}

const char* to_string(EmInit value) {
  switch (value) {
    case EmInit::even: return "even";
    case EmInit::kmeanspp: return "kmeans++";
    case EmInit::random: return "random";
  }
  return "?";
}

const char* to_string(SplitCovariance value) {
  switch (value) {
    case SplitCovariance::initial: return "initial";
    case SplitCovariance::gate: return "gate";
  }
  return "?";
}

const char* to_string(EmFirstStep value) {
  switch (value) {
    case EmFirstStep::gating: return "gating";
    case EmFirstStep::joint: return "joint";
  }
  return "?";
}

const char* to_string(GateVarianceRule value) {
  switch (value) {
    case GateVarianceRule::auto_: return "auto";
    case GateVarianceRule::per_input: return "per_input";
  }
  return "?";
}

LearnerOptions learner_options(const RunConfig& config) {
  LearnerOptions options;
  options.online = config.online;
  // A new expert's random β (new_expert = random) uses the range the config keeps under "em".
  options.online.expert_init_range = config.em.expert_init_range;
  options.pruning = config.pruning;
  options.optimization = config.optimization;
  options.sleep = config.sleep;
  options.validation = config.validation;
  options.wake_enabled = config.online_enabled;
  options.sleep_enabled = config.method == MethodKind::wake_sleep;
  options.epochs = config.epochs;
  options.order = config.order;
  options.split_column = config.split_column;
  options.archiving = config.archiving;
  return options;
}

EmOptions em_options(const RunConfig& config) {
  EmOptions options = config.em;
  // σ² has one key for every method (online.expert_variance); learning it is an optimisation switch.
  options.expert_variance = config.online.expert_variance;
  options.learn_expert_variance = config.optimization.learn_expert_variance;
  return options;
}

}  // namespace wsmoe
