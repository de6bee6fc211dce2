/// /api/datasets: the built-ins (experiment/tasks.hpp) and uploaded CSVs.
#include <algorithm>
#include <regex>

#include "experiment/tasks.hpp"
#include "server/api_json.hpp"
#include "server/http_util.hpp"
#include "server/route_groups.hpp"

namespace wsmoe::server {
namespace {

using nlohmann::json;

bool is_builtin(const std::string& name) { return find_builtin_dataset(name) != nullptr; }

/// [A-Za-z0-9_.-]{1,64}, not only dots (they would read as path segments).
void check_name(const std::string& name) {
  static const std::regex pattern("[A-Za-z0-9_.-]{1,64}");
  if (!std::regex_match(name, pattern) || name.find_first_not_of('.') == std::string::npos)
    throw ApiError(400, "name must be 1 to 64 letters, digits, '_', '.' or '-' (got '" + name.substr(0, 80) + "')",
                   "name");
}

/// The spec that loads a built-in with its own number of outputs.
DatasetSpec builtin_spec(const BuiltinTask& task) {
  DatasetSpec spec;
  spec.name = task.name;
  spec.outputs = default_output_count(task.name);
  return spec;
}

/// A built-in's description: its entry in the task table and its data from seed 1.
json describe_builtin(const BuiltinTask& task) {
  const DatasetSpec spec = builtin_spec(task);
  json description = {{"name", task.name},
                      {"builtin", true},
                      {"title", task.title},
                      {"description", task.description},
                      {"outputs", spec.outputs},
                      {"test_set", task.test_set != nullptr},  // its own test set, else its training points
                      {"day_column", task.day_column.empty() ? json(nullptr) : json(task.day_column)}};
  try {
    const TrialData data = load_trial_data(spec, 1, {});
    std::vector<std::string> columns = data.input_names;  // as the task's generator gives them: the day column last
    if (!data.day_column.empty()) columns.push_back(data.day_column);
    columns.insert(columns.end(), data.output_names.begin(), data.output_names.end());
    description["outputs"] = data.output_names.size();
    description["rows"] = data.train.size();
    description["test_rows"] = data.test.size();
    description["columns"] = columns;
  } catch (const std::exception& e) {
    description["error"] = e.what();  // e.g. the datasets folder is missing
  }
  return description;
}

json builtin_to_json(ServerContext& context, const BuiltinTask& task) {
  return context.builtin_descriptions.get(task.name, [&task] { return describe_builtin(task); });
}

/// {inputs: [[…]], targets: [[…]]}, at most `limit` rows, and each row's day when `days` gives them.
json points_to_json(const Data& data, const std::vector<double>& days, std::int64_t limit) {
  const Eigen::Index rows = std::min<Eigen::Index>(data.size(), limit);
  json inputs = json::array(), targets = json::array();
  for (Eigen::Index n = 0; n < rows; ++n) {
    json x = json::array(), y = json::array();
    for (Eigen::Index d = 0; d < data.input_dim(); ++d) x.push_back(data.inputs(n, d));
    for (Eigen::Index m = 0; m < data.output_dim(); ++m) y.push_back(data.targets(n, m));
    inputs.push_back(std::move(x));
    targets.push_back(std::move(y));
  }
  json points = {{"inputs", std::move(inputs)}, {"targets", std::move(targets)}, {"rows", data.size()},
                 {"truncated", rows < data.size()}};
  if (!days.empty()) points["days"] = std::vector<double>(days.begin(), days.begin() + rows);
  return points;
}

void list_datasets(ServerContext& context, httplib::Response& res) {
  json list = json::array();
  for (const BuiltinTask* task : builtin_datasets()) list.push_back(builtin_to_json(context, *task));
  for (const DatasetRecord& dataset : context.store.datasets()) list.push_back(dataset_to_json(dataset));
  send_json(res, 200, list);
}

void upload_dataset(ServerContext& context, const httplib::Request& req, httplib::Response& res) {
  if (!req.has_param("name")) throw ApiError(400, "the query parameter name is required", "name");
  const std::string name = req.get_param_value("name");
  check_name(name);
  if (is_builtin(name)) throw ApiError(409, "'" + name + "' is a built-in dataset", "name");
  const auto outputs = query_integer(req, "outputs", 1, 1, static_cast<std::int64_t>(context.options.csv.max_columns));
  if (req.body.size() > context.options.max_upload_bytes)
    throw ApiError(413, "the upload is over the limit of " + std::to_string(context.options.max_upload_bytes) + " bytes",
                   "body");

  const std::string source = "upload '" + name + "'";
  DatasetRecord dataset;
  dataset.name = name;
  dataset.outputs = static_cast<int>(outputs);
  const bool has_day_column = req.has_param("day_column");
  if (has_day_column) dataset.day_column = req.get_param_value("day_column");
  CsvLimits limits = context.options.csv;
  limits.max_bytes = context.options.max_upload_bytes;
  Table table = [&] {
    try {
      return parse_csv(req.body, source, limits, "body");
    } catch (const CsvError& e) {
      throw as_day_column_error(e, dataset.day_column, "day_column");
    }
  }();
  dataset.rows = table.values.rows();
  dataset.columns = table.columns;
  if (has_day_column) (void)take_day_column(table, dataset.day_column, dataset.outputs, source, "day_column");
  (void)table_to_data(table, dataset.outputs, source);  // a CsvError on field "outputs"
  dataset.csv = req.body;
  if (!context.store.add_dataset(dataset)) throw ApiError(409, "a dataset named '" + name + "' exists", "name");
  auto stored = context.store.dataset(name, false);
  res.set_header("Location", "/api/datasets/" + name);
  send_json(res, 201, dataset_to_json(stored ? *stored : dataset));
}

void get_dataset(ServerContext& context, const httplib::Request& req, httplib::Response& res, const std::string& name) {
  DatasetSpec spec;
  spec.name = name;
  json description;
  if (const BuiltinTask* task = find_builtin_dataset(name)) {
    spec = builtin_spec(*task);
    description = builtin_to_json(context, *task);
  } else {
    const auto stored = context.store.dataset(name, false);
    if (!stored) throw ApiError(404, "no dataset '" + name + "'");
    spec.outputs = stored->outputs;
    spec.day_column = stored->day_column;
    description = dataset_to_json(*stored);
  }
  const auto seed = query_integer(req, "seed", 1, 0, std::numeric_limits<std::int64_t>::max());
  const TrialData data = load_trial_data(spec, static_cast<std::uint64_t>(seed), context.lookup);
  description["seed"] = seed;
  description["input_names"] = data.input_names;
  description["output_names"] = data.output_names;
  description["day_column"] = data.day_column.empty() ? json(nullptr) : json(data.day_column);
  description["days"] = distinct_days(data.train_days);
  description["train"] = points_to_json(data.train, data.train_days, context.options.max_points);
  description["test"] = points_to_json(data.test, data.test_days, context.options.max_points);
  send_json(res, 200, description);
}

void delete_dataset(ServerContext& context, httplib::Response& res, const std::string& name) {
  if (is_builtin(name)) throw ApiError(409, "'" + name + "' is a built-in dataset and cannot be deleted", "name");
  if (!context.store.dataset(name, false)) throw ApiError(404, "no dataset '" + name + "'");
  if (context.executor.uses_dataset(name))
    throw ApiError(409, "dataset '" + name + "' is used by a queued or running run", "name");
  context.store.delete_dataset(name);
  res.status = 204;
}

}  // namespace

json BuiltinDescriptions::get(const std::string& name, const std::function<json()>& describe) {
  const std::lock_guard lock(mutex_);
  if (const auto found = descriptions_.find(name); found != descriptions_.end()) return found->second;
  return descriptions_.emplace(name, describe()).first->second;
}

void add_dataset_routes(Router& router, ServerContext& context) {
  router.add("GET", "/api/datasets", [&context](const httplib::Request&, httplib::Response& res, const Router::Captures&) {
    list_datasets(context, res);
  });
  router.add("POST", "/api/datasets",
             [&context](const httplib::Request& req, httplib::Response& res, const Router::Captures&) {
               upload_dataset(context, req, res);
             });
  const std::string item = "/api/datasets/([^/]+)";
  router.add("GET", item, [&context](const httplib::Request& req, httplib::Response& res, const Router::Captures& c) {
    get_dataset(context, req, res, c[0]);
  });
  router.add("DELETE", item, [&context](const httplib::Request&, httplib::Response& res, const Router::Captures& c) {
    delete_dataset(context, res, c[0]);
  });
}

}  // namespace wsmoe::server
