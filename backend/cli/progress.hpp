#pragma once
/// A one-line progress display on a terminal (stderr), fed by the runner.
#include <atomic>
#include <mutex>
#include <string>

#include "experiment/runner.hpp"

namespace wsmoe {

class ProgressLine final : public RunListener {
 public:
  /// Shows nothing unless stderr is a terminal.
  ProgressLine(std::string label, int trials, int days);
  ~ProgressLine() override;
  void on_phase(int trial, int day, Phase phase) override;
  void on_day_done(int trial, int day, const Model& model) override;
  void on_trial_finished(const TrialResult& result) override;

 private:
  void draw(int trial, int day, const char* phase);
  std::string label_;
  int trials_;
  int days_;
  bool enabled_;
  std::atomic<int> days_done_{0};
  std::atomic<int> trials_done_{0};
  std::mutex mutex_;
};

}  // namespace wsmoe
