#include "server/api_json.hpp"

#include <cmath>

namespace wsmoe::server {
namespace {

using nlohmann::json;

json number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

json text_or_null(const std::string& text) { return text.empty() ? json(nullptr) : json(text); }

json trial_to_json(const TrialResult& t) {
  return {{"trial", t.trial},
          {"seed", t.seed},
          {"model_size", t.model_size},
          {"ll", number(t.evaluation.log_likelihood)},
          {"rmse", number(t.evaluation.rmse)},
          {"mse", number(t.evaluation.mse)},
          {"seconds", t.seconds}};
}

}  // namespace

json curve_to_json(const CurveRecord& point) {
  const CurvePoint& p = point.row.point;
  return {{"seq", point.seq},
          {"trial", point.row.trial},
          {"step", point.row.step},
          {"day", p.day},
          {"phase", phase_name(p.phase)},
          {"iteration", p.iteration},
          {"model_size", p.model_size},
          {"ll", number(p.ll)},
          {"rmse", number(p.rmse)},
          {"accepted", p.accepted < 0 ? json(nullptr) : json(p.accepted)}};
}

json progress_to_json(const Progress& progress) {
  json trials = json::array();
  for (const TrialProgress& t : progress.trials)
    trials.push_back({{"trial", t.trial}, {"day", t.day}, {"phase", t.phase}});
  return {{"fraction", progress.fraction}, {"trials", std::move(trials)}};
}

json summary_to_json(const Summary& s) {
  return {{"dataset", s.dataset},
          {"method", s.method},
          {"days", s.days},
          {"bounds", s.bounds},
          {"splitting_threshold", s.splitting_threshold},
          {"trials", s.trials},
          {"model_size_avg", number(s.model_size_avg)},
          {"ll_best", number(s.ll_best)},
          {"ll_avg", number(s.ll_avg)},
          {"ll_std", number(s.ll_std)},
          {"rmse_best", number(s.rmse_best)},
          {"rmse_avg", number(s.rmse_avg)},
          {"rmse_std", number(s.rmse_std)},
          {"mse_best", number(s.mse_best)},
          {"mse_avg", number(s.mse_avg)},
          {"mse_std", number(s.mse_std)},
          {"seconds", s.seconds}};
}

json results_to_json(const RunResult& run) {
  json trials = json::array();
  for (const TrialResult& t : run.trials) trials.push_back(trial_to_json(t));
  return {{"summary", summary_to_json(run.summary)}, {"best_trial", run.best_trial}, {"trials", std::move(trials)}};
}

json status_to_json(std::int64_t id, RunStatus status, const std::string& error) {
  return {{"id", id}, {"status", to_string(status)}, {"error", text_or_null(error)}};
}

json run_to_json(const RunRecord& run, const Progress& progress) {
  json out = {{"id", run.id},
              {"status", to_string(run.status)},
              {"config", run.config},
              {"created", run.created},
              {"started", text_or_null(run.started)},
              {"finished", text_or_null(run.finished)},
              {"progress", progress_to_json(progress)},
              {"error", text_or_null(run.error)},
              {"retry_of", run.retry_of ? json(*run.retry_of) : json(nullptr)}};
  if (run.status == RunStatus::finished && run.results.is_object())
    for (const auto& [key, value] : run.results.items()) out[key] = value;
  return out;
}

json dataset_to_json(const DatasetRecord& dataset) {
  return {{"name", dataset.name},       {"builtin", false},           {"outputs", dataset.outputs},
          {"rows", dataset.rows},       {"columns", dataset.columns}, {"bytes", dataset.bytes},
          {"created", dataset.created}};
}

}  // namespace wsmoe::server
