/// The mapping of a RunConfig onto the options of the core (LearnerOptions for wake-sleep and online, EmOptions for em).
#include "experiment/config.hpp"

#include "core/learner.hpp"

namespace wsmoe {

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
