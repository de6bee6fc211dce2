// wsmoe sweep: a base config plus a grid or a random search (experiment/sweep.hpp), run in one
// process or, under mpirun, across its ranks (sweep_mpi.cpp); writes sweep.csv and cell-NNNN/.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <tuple>

#include "cli/commands.hpp"
#include "cli/input.hpp"
#include "cli/sweep_job.hpp"
#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "experiment/summary_fields.hpp"
#include "experiment/sweep.hpp"

namespace wsmoe::cli {
namespace {

struct SweepArgs {
  std::string config_path;
  std::string grid_path;
  std::string random_path;
  std::string out_dir;
  std::string rank = RankMetric{}.name;
  std::optional<int> threads;
  int top = 10;
};

/// The number of processes of the mpirun launch this process belongs to (Open MPI's or a PMI
/// environment), 0 outside mpirun.
int mpi_launch_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* value = std::getenv(name)) return std::max(1, std::atoi(value));
  return 0;
}

/// Pads `text` to `width` (left-aligned, or right-aligned for numbers).
std::string pad(const std::string& text, std::size_t width, bool right) {
  const std::string fill(width > text.size() ? width - text.size() : 0, ' ');
  return right ? fill + text : text + fill;
}

class CliSweep final : public SweepJob {
 public:
  explicit CliSweep(const SweepArgs& args) : args_(args) {}

  int prepare(std::string& error) override {
    std::ostringstream err;
    const int status = guarded([this] { load(); return 0; }, err);
    error = err.str();
    return status;
  }

  [[nodiscard]] int cell_count() const override { return static_cast<int>(cells_.size()); }

  CellReport compute(int index) override {
    const auto i = static_cast<std::size_t>(index);
    RunOptions options;
    if (models_[i]) options.init_model = *models_[i];
    CellOutcome outcome = run_sweep_cell(cells_[i], options);
    CellReport report{std::move(outcome.row), {}};
    if (outcome.run) report.files = run_output_files(*outcome.run);
    return report;
  }

  void accept(const CellReport& report) override {
    namespace fs = std::filesystem;
    rows_.push_back(report.row);
    if (!args_.out_dir.empty()) {
      // The cell's files first, then the row: sweep.csv lists only cells whose files are complete.
      if (!report.files.empty()) write_output_files((fs::path(args_.out_dir) / cell_directory(report.row.cell)).string(),
                                                    report.files);
      fs::create_directories(args_.out_dir);
      write_file_atomically((fs::path(args_.out_dir) / "sweep.csv").string(), sweep_csv(spec_, cells_, rows_));
    }
    const SweepRow& row = report.row;
    std::cerr << "[" << rows_.size() << "/" << cells_.size() << "] " << cell_directory(row.cell) << " "
              << to_string(row.status);
    if (row.summary) std::cerr << ": " << spec_.rank.name << " " << format_number(metric_value(*row.summary, spec_.rank));
    else std::cerr << ": " << row.message;
    std::cerr << "\n";
  }

  [[nodiscard]] std::string progress() const override {
    std::string text = std::to_string(rows_.size()) + " of " + std::to_string(cells_.size()) + " cells done";
    if (!args_.out_dir.empty())
      text += "; they are in " + (std::filesystem::path(args_.out_dir) / "sweep.csv").string() + " and their folders";
    return text;
  }

  int finish() override {
    const std::vector<SweepRow> ranked = rank_rows(rows_, spec_.rank);
    const std::size_t failed = rows_.size() - ranked.size();
    std::cout << "sweep: " << rows_.size() << " cell(s), " << ranked.size() << " finished, " << failed
              << " failed; best by " << spec_.rank.name << " (" << (spec_.rank.descending ? "higher" : "lower")
              << " is better)\n";
    print_table(ranked);
    for (const SweepRow& row : rows_)
      if (row.status == CellStatus::failed) std::cout << "  " << cell_directory(row.cell) << " failed: " << row.message << "\n";
    if (!args_.out_dir.empty()) std::cout << "  files in " << args_.out_dir << "\n";
    return 0;
  }

 private:
  /// Reads the base config and the spec, expands the cells and loads their init models.
  void load() {
    nlohmann::json base = args_.config_path.empty() ? nlohmann::json::object() : read_json_file(args_.config_path);
    if (!base.is_object()) throw InputError(args_.config_path + ": the config must be an object");
    if (args_.threads) base["threads"] = *args_.threads;
    const bool grid = !args_.grid_path.empty();
    if (grid == !args_.random_path.empty()) throw InputError("sweep needs exactly one of --grid FILE and --random FILE");
    const std::string& spec_path = grid ? args_.grid_path : args_.random_path;
    const nlohmann::ordered_json spec_json = read_ordered_json_file(spec_path);
    try {
      const RankMetric rank = parse_rank_metric(args_.rank, "--rank");
      spec_ = parse_sweep_spec(base, grid ? SweepKind::grid : SweepKind::random, spec_json, ConfigSource::cli, rank);
      cells_ = expand_sweep(spec_);
    } catch (const SweepError& e) {
      const std::string& field = e.field();
      if (field == "--rank") throw InputError(e.what());
      if (field == "config" || field.starts_with("config.")) {
        const std::string key = field == "config" ? "" : field.substr(7);
        const std::string file = args_.config_path.empty() ? "" : args_.config_path + ": ";
        throw InputError(file + "config" + (key.empty() ? "" : " key '" + key + "'") + ": " + e.what());
      }
      throw InputError(spec_path + ": " + (field.empty() ? "" : "field '" + field + "': ") + e.what());
    }
    // Each distinct init model is read once, before anything runs.
    std::map<std::tuple<std::string, double, RlsCentre>, std::shared_ptr<const SavedModel>> loaded;
    for (const SweepCell& cell : cells_) {
      std::shared_ptr<const SavedModel> model;
      if (cell.config.init_model) {
        const OnlineOptions& online = cell.config.online;
        auto& slot = loaded[{cell.config.init_model->path, online.p_init, online.rls_centre}];
        if (!slot)
          slot = std::make_shared<const SavedModel>(
              read_model_file(cell.config.init_model->path, online.p_init, online.rls_centre));
        model = slot;
      }
      models_.push_back(std::move(model));
    }
    if (!args_.out_dir.empty()) check_out_folder(args_.out_dir);
  }

  /// Refuses an --out folder that holds an earlier sweep's files: its cell folders and rows would mix
  /// with this sweep's (a cell that fails now would leave the earlier run's files in its folder).
  static void check_out_folder(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code error;
    if (!fs::exists(dir, error)) return;
    if (!fs::is_directory(dir, error)) throw InputError("--out " + dir + ": exists and is not a folder");
    for (const auto& entry : fs::directory_iterator(dir, error)) {
      const std::string name = entry.path().filename().string();
      if (name == "sweep.csv" || name.starts_with("cell-"))
        throw InputError("--out " + dir + ": already holds a sweep's files (" + name +
                         "), which this sweep's would mix with; choose a new or empty folder, or remove them");
    }
  }

  /// The best `args_.top` cells: rank, cell, each varied value, the metric and the main figures.
  void print_table(const std::vector<SweepRow>& ranked) const {
    std::vector<std::string> header{"rank", "cell"};
    for (const std::string& key : spec_.keys) header.push_back(key);
    for (const SummaryField* metric : metric_fields())
      if (metric->headline && spec_.rank.name != metric->name) header.emplace_back(metric->name);
    header.insert(header.begin() + 2 + static_cast<std::ptrdiff_t>(spec_.keys.size()), spec_.rank.name);
    std::vector<std::vector<std::string>> table{header};
    for (std::size_t r = 0; r < ranked.size() && r < static_cast<std::size_t>(args_.top); ++r) {
      const SweepRow& row = ranked[r];
      std::vector<std::string> line{std::to_string(r + 1), cell_directory(row.cell)};
      for (const auto& value : cells_[static_cast<std::size_t>(row.cell - 1)].values)
        line.push_back(sweep_value_text(value));
      for (std::size_t c = line.size(); c < header.size(); ++c) {
        char text[32];
        std::snprintf(text, sizeof text, "%.6g", metric_value(*row.summary, parse_rank_metric(header[c])));
        line.emplace_back(text);
      }
      table.push_back(std::move(line));
    }
    std::vector<std::size_t> widths(header.size(), 0);
    for (const auto& line : table)
      for (std::size_t c = 0; c < line.size(); ++c) widths[c] = std::max(widths[c], line[c].size());
    for (const auto& line : table) {
      std::string text = " ";
      for (std::size_t c = 0; c < line.size(); ++c) text += " " + pad(line[c], widths[c], c == 0 || c >= 2 + spec_.keys.size());
      std::cout << text << "\n";
    }
  }

  const SweepArgs& args_;
  SweepSpec spec_;
  std::vector<SweepCell> cells_;
  std::vector<std::shared_ptr<const SavedModel>> models_;  ///< per cell; null without init_model
  std::vector<SweepRow> rows_;                             ///< accepted so far, in completion order
};

/// Every cell in order in this process.
int run_serial(SweepJob& job) {
  std::string error;
  if (const int status = job.prepare(error); status != 0) {
    std::cerr << error;
    return status;
  }
  for (int i = 0; i < job.cell_count(); ++i) job.accept(job.compute(i));
  return job.finish();
}

int sweep_command(const SweepArgs& args) {
  return guarded([&] {
    CliSweep job(args);
    const int launch_size = mpi_launch_size();
#ifdef WSMOE_HAVE_MPI
    if (launch_size > 0) return run_sweep_mpi(job);
#else
    if (launch_size > 1)
      throw InputError("this wsmoe was built without MPI (WSMOE_MPI=OFF or MPI not found): under mpirun each of the " +
                       std::to_string(launch_size) + " processes would run the whole sweep");
#endif
    return run_serial(job);
  });
}

}  // namespace

void register_sweep_command(CLI::App& app, std::function<int()>& dispatch) {
  CLI::App* sweep = app.add_subcommand("sweep", "Run a grid or random search over config keys (also under mpirun)");
  SweepArgs& args = command_args<SweepArgs>(*sweep, dispatch, sweep_command);
  sweep->add_option("--config", args.config_path, "base config JSON file (every key optional)");
  sweep->add_option("--grid", args.grid_path, "grid spec: {\"key.path\": [values...], ...}");
  sweep->add_option("--random", args.random_path, "random spec: {\"samples\": S, \"ranges\": {...}}");
  sweep->add_option("--out", args.out_dir, "folder for sweep.csv and each cell's files (cell-0001/...)");
  sweep->add_option("--rank", args.rank, "metric to rank cells by (rmse_avg, ll_avg, ...)")->default_val(RankMetric{}.name);
  sweep->add_option("--threads", args.threads, "threads per cell (sets the config's threads; 0 = all cores)")
      ->check(schema_range("threads"));
  sweep->add_option("--top", args.top, "how many of the best cells to print")->default_val(10)->check(CLI::Range(1, 100000));
}

}  // namespace wsmoe::cli
