#include "experiment/outputs.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "experiment/config_json.hpp"
#include "experiment/csv_writer.hpp"
#include "experiment/curve_fields.hpp"
#include "experiment/model_json.hpp"
#include "experiment/version.hpp"

namespace wsmoe {
std::string summary_csv(const std::vector<Summary>& rows) {
  CsvWriter csv(summary_columns());
  for (const Summary& s : rows) csv.cells(summary_cells(s)).end_row();
  return csv.text();
}

std::string trials_csv(const RunResult& run) {
  CsvWriter csv(trial_columns());
  for (const TrialResult& t : run.trials) csv.cells(trial_cells(t)).end_row();
  return csv.text();
}

std::string curves_csv(const RunResult& run) {
  std::vector<std::string> header{"trial", "step", "day", "phase", "iteration", "model_size", "ll", "rmse", "accepted"};
  header.insert(header.end(), validation_columns().begin(), validation_columns().end());
  CsvWriter csv(header);
  for (const TrialResult& t : run.trials)
    for (const CurveRow& row : t.curves) {
      const CurvePoint& p = row.point;
      csv.cell(row.trial).cell(row.step).cell(p.day).cell(to_string(p.phase)).cell(p.iteration).cell(p.model_size);
      csv.cell(p.ll).cell(p.rmse).cell(p.accepted < 0 ? std::string() : std::to_string(p.accepted));
      csv.cells(validation_cells(p)).end_row();
    }
  return csv.text();
}

std::string retention_csv(const RunResult& run) {
  CsvWriter csv({"trial", "after_day", "region_day", "rmse"});
  for (const TrialResult& t : run.trials)
    for (const RetentionRow& r : t.retention) csv.cell(r.trial).cell(r.after_day).cell(r.region_day).cell(r.rmse).end_row();
  return csv.text();
}

std::string output_errors_csv(const RunResult& run) {
  CsvWriter csv({"trial", "output", "rmse", "nmse"});
  for (const TrialResult& t : run.trials)
    for (Eigen::Index m = 0; m < t.test.output_dim(); ++m) {
      const double mse = (t.predictions.col(m) - t.test.targets.col(m)).squaredNorm() / static_cast<double>(t.test.size());
      const double nmse = t.continual.output_nmse(m);
      csv.cell(t.trial).cell(run.output_names.at(static_cast<std::size_t>(m))).cell(std::sqrt(mse));
      csv.cell(std::isfinite(nmse) ? format_number(nmse) : std::string()).end_row();
    }
  return csv.text();
}

std::string predictions_csv(const RunResult& run) {
  std::vector<std::string> header = run.input_names;
  header.insert(header.end(), run.output_names.begin(), run.output_names.end());
  for (const auto& name : run.output_names) header.push_back("pred_" + name);
  CsvWriter csv(header);
  if (run.trials.empty()) return csv.text();
  const TrialResult& best = run.trials[static_cast<std::size_t>(run.best_trial)];
  for (Eigen::Index n = 0; n < best.test.size(); ++n) {
    for (Eigen::Index d = 0; d < best.test.input_dim(); ++d) csv.cell(best.test.inputs(n, d));
    for (Eigen::Index m = 0; m < best.test.output_dim(); ++m) csv.cell(best.test.targets(n, m));
    for (Eigen::Index m = 0; m < best.predictions.cols(); ++m) csv.cell(best.predictions(n, m));
    csv.end_row();
  }
  return csv.text();
}

nlohmann::json best_model_json(const RunResult& run) {
  const TrialResult& best = run.trials.at(static_cast<std::size_t>(run.best_trial));
  return model_to_json(best.model, best.standardizer, best.online);
}

nlohmann::json config_file_json(const RunConfig& config) {
  return {{"config", config_to_json(config)}, {"version", version()}, {"commit", git_commit()}};
}

nlohmann::json snapshot_json(const SnapshotRecord& snapshot, const TrialResult& trial) {
  nlohmann::json doc = model_to_json(snapshot.model, trial.standardizer, trial.online);
  for (int k = 0; k < snapshot.model.size(); ++k)
    doc["experts"][static_cast<std::size_t>(k)]["epsilon"] =
        snapshot.epsilon.size() > k ? nlohmann::json(snapshot.epsilon(k)) : nlohmann::json(nullptr);
  doc["trial"] = snapshot.trial;
  doc["cycle"] = snapshot.cycle;
  doc["accepted"] = snapshot.accepted < 0 ? nlohmann::json(nullptr) : nlohmann::json(snapshot.accepted == 1);
  return doc;
}

std::string snapshot_file_name(const SnapshotRecord& s) {
  return "trial-" + std::to_string(s.trial) + "-day-" + std::to_string(s.day) + "-cycle-" + std::to_string(s.cycle) +
         (s.after ? "-after.json" : "-before.json");
}

const std::vector<std::string>& run_file_names() {
  static const std::vector<std::string> names{"config.json",   "summary.csv",     "trials.csv", "curves.csv",
                                              "retention.csv", "predictions.csv", "model.json", "output_errors.csv"};
  return names;
}

std::string run_file(const RunResult& run, const std::string& name) {
  // A name or path given with --set may not be UTF-8; config.json shows such bytes as U+FFFD.
  if (name == "config.json")
    return config_file_json(run.config).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  if (name == "summary.csv") return summary_csv({run.summary});
  if (name == "trials.csv") return trials_csv(run);
  if (name == "curves.csv") return curves_csv(run);
  if (name == "retention.csv") return retention_csv(run);
  if (name == "predictions.csv") return predictions_csv(run);
  if (name == "model.json") return best_model_json(run).dump(2) + "\n";
  if (name == "output_errors.csv") return output_errors_csv(run);
  throw std::out_of_range("no run file named '" + name + "'");
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  const std::string temporary = path + ".tmp";
  const auto failed = [&](const std::string& what) {
    return std::runtime_error("cannot write " + temporary + ": " + what + ": " + std::strerror(errno));
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw failed("open");
  for (std::size_t done = 0; done < contents.size();) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::runtime_error error = failed("write");
      ::close(fd);
      throw error;
    }
    done += static_cast<std::size_t>(n);
  }
  // On disk before the rename makes it visible: a power cut leaves the old file or the new one.
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw failed("fsync");
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) throw std::runtime_error("cannot rename " + temporary + " to " + path + ": " + error.message());
  const std::string folder = std::filesystem::path(path).parent_path().string();
  if (const int dir = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dir >= 0) {
    ::fsync(dir);  // the rename itself; best effort
    ::close(dir);
  }
}

OutputFiles run_output_files(const RunResult& run) {
  OutputFiles files;
  for (const auto& name : run_file_names()) files.emplace_back(name, run_file(run, name));
  for (const auto& t : run.trials)
    for (const auto& s : t.snapshots)
      files.emplace_back("snapshots/" + snapshot_file_name(s), snapshot_json(s, t).dump(2) + "\n");
  return files;
}

void write_output_files(const std::string& directory, const OutputFiles& files) {
  namespace fs = std::filesystem;
  fs::create_directories(directory);
  for (const auto& [name, contents] : files) {
    const fs::path path = fs::path(directory) / name;
    fs::create_directories(path.parent_path());
    write_file_atomically(path.string(), contents);
  }
}

void write_run_outputs(const std::string& directory, const RunResult& run) {
  write_output_files(directory, run_output_files(run));
}

}  // namespace wsmoe
