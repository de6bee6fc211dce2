#include "cli/progress.hpp"

#include <cstdio>
#include <unistd.h>

namespace wsmoe {

ProgressLine::ProgressLine(std::string label, int trials, int days)
    : label_(std::move(label)), trials_(trials), days_(days), enabled_(isatty(STDERR_FILENO) == 1) {}

ProgressLine::~ProgressLine() {
  if (enabled_) std::fprintf(stderr, "\r\033[K");
}

void ProgressLine::on_phase(int trial, int day, Phase phase) { draw(trial, day, phase_name(phase)); }

void ProgressLine::on_day_done(int trial, int day, const Model&) {
  ++days_done_;
  draw(trial, day, "night done");
}

void ProgressLine::on_trial_finished(const TrialResult& result) {
  ++trials_done_;
  draw(result.trial, days_, "finished");
}

void ProgressLine::draw(int trial, int day, const char* phase) {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  const double fraction = static_cast<double>(days_done_) / static_cast<double>(trials_ * days_);
  std::fprintf(stderr, "\r\033[K%s %3.0f%%  trials %d/%d  (trial %d: day %d, %s)", label_.c_str(), 100.0 * fraction,
               trials_done_.load(), trials_, trial, day, phase);
  std::fflush(stderr);
}

}  // namespace wsmoe
