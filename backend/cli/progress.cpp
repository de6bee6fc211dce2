#include "cli/progress.hpp"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

namespace wsmoe {

ProgressLine::ProgressLine(std::string label, int trials, int trial_days)
    : label_(std::move(label)), trials_(trials), trial_days_(trial_days), enabled_(isatty(STDERR_FILENO) == 1) {}

ProgressLine::~ProgressLine() {
  if (enabled_) std::fprintf(stderr, "\r\033[K");
}

void ProgressLine::on_phase(int trial, int day, Phase phase) {
  draw("trial " + std::to_string(trial) + ": day " + std::to_string(day) + ", " + to_string(phase));
}

void ProgressLine::on_day_done(int trial, int day, const Model&) {
  ++days_done_;
  draw("trial " + std::to_string(trial) + ": day " + std::to_string(day) + ", night done");
}

void ProgressLine::on_trial_finished(const TrialResult& result) {
  ++trials_done_;
  draw("trial " + std::to_string(result.trial) + " finished");
}

void ProgressLine::draw(const std::string& detail) {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  const double fraction = static_cast<double>(days_done_) / static_cast<double>(std::max(1, trial_days_));
  std::fprintf(stderr, "\r\033[K%s %3.0f%%  trials %d/%d  (%s)", label_.c_str(), 100.0 * fraction,
               trials_done_.load(), trials_, detail.c_str());
  std::fflush(stderr);
}

}  // namespace wsmoe
