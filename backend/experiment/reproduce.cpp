#include "experiment/reproduce.hpp"

#include <cstdio>
#include <map>
#include <sstream>

#include "experiment/config_json.hpp"

namespace wsmoe {
namespace {

std::string printf_string(const char* format, auto... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, format, args...);
  return buffer;
}

class RowIndex {
 public:
  explicit RowIndex(const std::vector<ReproducedRow>& rows) {
    for (const auto& r : rows) by_name_[r.preset.name] = &r.summary;
  }
  /// The summaries of every named preset, or an empty vector when one is missing.
  [[nodiscard]] std::vector<const Summary*> all(const std::vector<std::string>& names) const {
    std::vector<const Summary*> out;
    for (const auto& n : names) {
      auto it = by_name_.find(n);
      if (it == by_name_.end()) return {};
      out.push_back(it->second);
    }
    return out;
  }

 private:
  std::map<std::string, const Summary*> by_name_;
};

ClaimVerdict verdict(int number, std::string statement, bool held, std::string figures) {
  return {number, std::move(statement), true, held, std::move(figures)};
}

ClaimVerdict not_run(int number, std::string statement, const std::string& tables) {
  return {number, std::move(statement), false, false, "needs table " + tables};
}

}  // namespace

RunConfig preset_config(const Preset& preset, int trials, int threads) {
  nlohmann::json document = preset.config;
  document["trials"] = trials;
  document["threads"] = threads;
  return parse_config(document, ConfigSource::cli);
}

std::vector<RunJob> preset_jobs(const std::vector<Preset>& presets, int trials, int threads) {
  std::vector<RunJob> jobs;
  for (const Preset& preset : presets) jobs.push_back({preset_config(preset, trials, threads), {}});
  return jobs;
}

int trial_days(const std::vector<RunJob>& jobs) {
  int total = 0;
  for (const RunJob& job : jobs) total += job.config.trials * effective_days(job.config);
  return total;
}

std::vector<ClaimVerdict> evaluate_claims(const std::vector<ReproducedRow>& rows) {
  const RowIndex index(rows);
  std::vector<ClaimVerdict> claims;

  const std::string s1 = "a higher splitting threshold gives more experts (online 1 epoch: size 1e-50 >= 1e-60 >= 1e-100)";
  if (auto r = index.all({"table-6.1-1e-50", "table-6.1-1e-60", "table-6.1-1e-100"}); !r.empty())
    claims.push_back(verdict(1, s1, r[0]->model_size_avg >= r[1]->model_size_avg && r[1]->model_size_avg >= r[2]->model_size_avg,
                             printf_string("sizes %.1f / %.1f / %.1f", r[0]->model_size_avg, r[1]->model_size_avg,
                                           r[2]->model_size_avg)));
  else claims.push_back(not_run(1, s1, "6.1"));

  const std::string s2 = "more epochs give better, less spread results (10-epoch avg RMSE and RMSE std below 1-epoch's at each threshold)";
  if (auto r = index.all({"table-6.1-1e-50", "table-6.1-1e-60", "table-6.1-1e-100", "table-6.2-1e-50",
                          "table-6.2-1e-60", "table-6.2-1e-100"});
      !r.empty()) {
    bool held = true;
    std::string figures;
    const char* names[] = {"1e-50", "1e-60", "1e-100"};
    for (int i = 0; i < 3; ++i) {
      const Summary& one = *r[static_cast<std::size_t>(i)];
      const Summary& ten = *r[static_cast<std::size_t>(i + 3)];
      held = held && ten.rmse_avg < one.rmse_avg && ten.rmse_std < one.rmse_std;
      figures += printf_string("%s%s: avg %.4f -> %.4f, std %.4f -> %.4f", i ? "; " : "", names[i], one.rmse_avg,
                               ten.rmse_avg, one.rmse_std, ten.rmse_std);
    }
    claims.push_back(verdict(2, s2, held, figures));
  } else {
    claims.push_back(not_run(2, s2, "6.1 and 6.2"));
  }

  const std::string s3 = "EM's best beats online's best, but plain EM depends on its initialisation (best EM RMSE below best online 10-epoch RMSE; EM's largest avg/best RMSE ratio above online 10-epoch's)";
  if (auto r = index.all({"table-6.3-em-20", "table-6.3-em-25", "table-6.3-em-30", "table-6.2-1e-50",
                          "table-6.2-1e-60", "table-6.2-1e-100"});
      !r.empty()) {
    double em_best = 1e300, online_best = 1e300, em_ratio = 0.0, online_ratio = 0.0;
    for (int i = 0; i < 3; ++i) {
      const Summary& em = *r[static_cast<std::size_t>(i)];
      const Summary& on = *r[static_cast<std::size_t>(i + 3)];
      em_best = std::min(em_best, em.rmse_best);
      online_best = std::min(online_best, on.rmse_best);
      em_ratio = std::max(em_ratio, em.rmse_avg / em.rmse_best);
      online_ratio = std::max(online_ratio, on.rmse_avg / on.rmse_best);
    }
    claims.push_back(verdict(3, s3, em_best < online_best && em_ratio > online_ratio,
                             printf_string("best RMSE EM %.4f vs online %.4f; avg/best ratio EM %.3f vs online %.3f",
                                           em_best, online_best, em_ratio, online_ratio)));
  } else {
    claims.push_back(not_run(3, s3, "6.2 and 6.3"));
  }

  const std::string s4 = "over several days the framework keeps earlier days' knowledge and plain EM does not (bounded 4-day avg RMSE <= 1.5x bounded 1-day; 4-day bounds-off avg RMSE above 4-day bounded)";
  if (auto r = index.all({"table-6.4-1day", "table-6.4-4days", "table-6.4-4days-bounds-off"}); !r.empty())
    claims.push_back(verdict(4, s4, r[1]->rmse_avg <= 1.5 * r[0]->rmse_avg && r[2]->rmse_avg > r[1]->rmse_avg,
                             printf_string("avg RMSE 1 day %.4f, 4 days %.4f (ratio %.2f), 4 days bounds off %.4f",
                                           r[0]->rmse_avg, r[1]->rmse_avg, r[1]->rmse_avg / r[0]->rmse_avg,
                                           r[2]->rmse_avg)));
  else claims.push_back(not_run(4, s4, "6.4"));

  const std::string s5 = "more days give a smaller model (bounded wake-sleep: mean size at 10 days below 1 day)";
  if (auto r = index.all({"table-6.4-1day", "table-6.4-10days"}); !r.empty())
    claims.push_back(verdict(5, s5, r[1]->model_size_avg < r[0]->model_size_avg,
                             printf_string("size 1 day %.1f, 10 days %.1f", r[0]->model_size_avg, r[1]->model_size_avg)));
  else claims.push_back(not_run(5, s5, "6.4"));

  const std::string s6 = "on Nelson, wake-sleep is more consistent across trials than online learning (RMSE std below online's)";
  if (auto r = index.all({"table-6.5-online", "table-6.5-wake-sleep"}); !r.empty())
    claims.push_back(verdict(6, s6, r[1]->rmse_std < r[0]->rmse_std,
                             printf_string("RMSE std wake-sleep %.4g vs online %.4g", r[1]->rmse_std, r[0]->rmse_std)));
  else claims.push_back(not_run(6, s6, "6.5"));

  const std::string s7 = "this version's algorithm keeps claim 5 and sleeping beats staying awake (default profile: mean size at 10 days below 1 day; 10-day wake-sleep avg RMSE at most online-only's and 1.1x its 1-day one)";
  if (auto r = index.all({"table-6.4-1day-default", "table-6.4-10days-default", "table-6.4-online-10days-default"});
      !r.empty())
    claims.push_back(verdict(7, s7,
                             r[1]->model_size_avg < r[0]->model_size_avg && r[1]->rmse_avg <= r[2]->rmse_avg &&
                                 r[1]->rmse_avg <= 1.1 * r[0]->rmse_avg,
                             printf_string("size 1 day %.1f, 10 days %.1f; avg RMSE 10 days %.4f, online-only %.4f, "
                                           "1 day %.4f",
                                           r[0]->model_size_avg, r[1]->model_size_avg, r[1]->rmse_avg, r[2]->rmse_avg,
                                           r[0]->rmse_avg)));
  else claims.push_back(not_run(7, s7, "6.4"));
  return claims;
}

std::string format_tables(const std::vector<ReproducedRow>& rows) {
  std::ostringstream out;
  std::string current;
  for (const auto& row : rows) {
    if (row.preset.table != current) {
      current = row.preset.table;
      out << "\nTable " << current
          << "   (ours: 'rmse' = root mean squared error, 'mse' = its square, 'll' = test sum of log p(y|x); "
             "thesis: its printed columns)\n";
      out << printf_string("%-42s %6s %10s %10s %9s %9s %9s %9s | %6s %10s %10s %9s %9s\n", "configuration", "size",
                           "ll_avg", "ll_best", "rmse_avg", "rmse_best", "rmse_std", "mse_avg", "size*", "ll_avg*",
                           "ll_best*", "rmse_avg*", "rmse_bst*");
    }
    const Summary& s = row.summary;
    out << printf_string("%-42s %6.1f %10.4g %10.4g %9.4g %9.4g %9.4g %9.4g", row.preset.title.c_str(),
                         s.model_size_avg, s.ll_avg, s.ll_best, s.rmse_avg, s.rmse_best, s.rmse_std, s.mse_avg);
    if (row.preset.published) {
      const PublishedFigures& p = *row.preset.published;
      out << (p.size > 0 ? printf_string(" | %6.1f", p.size) : std::string(" | ") + std::string(6, ' '));
      out << printf_string(" %10.4g %10.4g %9.4g %9.4g", p.ll_avg, p.ll_best, p.rmse_avg, p.rmse_best);
    } else {
      out << (row.preset.improved ? " |  (improved algorithm; not in the thesis)" : " |  (our baseline; not in the thesis)");
    }
    out << "\n";
  }
  out << "(* = the thesis' published value)\n";
  return out.str();
}

std::string format_claims(const std::vector<ClaimVerdict>& claims) {
  std::ostringstream out;
  out << "\nClaims (docs/design.md §7)\n";
  for (const auto& c : claims) {
    const char* mark = !c.evaluated ? "not run " : (c.held ? "held    " : "NOT held");
    out << "  " << c.number << ". [" << mark << "] " << c.statement << "\n       " << c.figures << "\n";
  }
  return out.str();
}

}  // namespace wsmoe
