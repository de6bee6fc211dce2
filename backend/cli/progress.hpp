#pragma once
/// A one-line progress display on a terminal (stderr), fed by the runner.
#include <atomic>
#include <mutex>
#include <string>

#include "experiment/runner.hpp"

namespace wsmoe {

class ProgressLine final : public RunListener {
 public:
  /// For `trials` trials that learn `trial_days` days between them (Σ over the trials); shows
  /// nothing unless stderr is a terminal. One line may follow several runs at once.
  ProgressLine(std::string label, int trials, int trial_days);
  ~ProgressLine() override;
  void on_phase(int trial, int day, Phase phase) override;
  void on_day_done(int trial, int day, const Model& model) override;
  void on_trial_finished(const TrialResult& result) override;

 private:
  void draw(const std::string& detail);
  std::string label_;
  int trials_;
  int trial_days_;
  bool enabled_;
  std::atomic<int> days_done_{0};
  std::atomic<int> trials_done_{0};
  std::mutex mutex_;
};

}  // namespace wsmoe
