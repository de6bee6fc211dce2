/// wsmoe._engine: the engine for the Python package (python/wsmoe, docs/python.md).
///
/// One class, Learner: one trial of `wsmoe run` held open between calls. It parses its config with the
/// schema `wsmoe run` uses (experiment/config_json.hpp), starts the way a run's trial starts (start_trial:
/// the first day's statistics and "auto" values) and learns with the same WakeSleepLearner, so that fit()
/// on arrays gives what `wsmoe run` gives on the same points. The Python layer (wsmoe/estimator.py) checks
/// the arrays, refuses the keys that describe data rather than learning and gives the scikit-learn face.
///
/// Arrays arrive as Eigen::Ref<const Matrix>: a column-major (Fortran-ordered) float64 array is read in
/// place, any other is converted once by pybind11. Every method releases the GIL while the engine
/// computes and holds the learner's mutex, so one Learner serves several Python threads one call at a time.
/// Errors: a FieldError (a config key, a model file's field) raises wsmoe._engine.FieldError (a ValueError
/// with `.field`); a model or figure that stops being finite, NumericalFault (a RuntimeError), after the
/// model from before the failed step (a wake, a night, a day of fit) is restored; Ctrl-C stops a call between
/// epochs and EM iterations, restoring it likewise.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "core/learner.hpp"
#include "experiment/config_json.hpp"
#include "experiment/dataset.hpp"
#include "experiment/model_json.hpp"
#include "experiment/runner.hpp"
#include "experiment/version.hpp"

namespace py = pybind11;

namespace wsmoe::python {
namespace {

using Array = Eigen::Ref<const Matrix>;

/// A call's observer: asks the learner to stop when Python has a signal to handle (Ctrl-C), keeping the
/// exception the signal's handler raised to rethrow once the call has unwound.
class SignalObserver final : public Observer {
 public:
  [[nodiscard]] bool stop_requested() const override {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() == 0) return false;
    pending_ = std::make_unique<py::error_already_set>();  // fetches and clears Python's error indicator
    return true;
  }
  /// Rethrows the signal handler's exception (KeyboardInterrupt) after a Cancelled.
  [[noreturn]] void rethrow() {
    std::unique_ptr<py::error_already_set> error = std::move(pending_);
    if (error) throw std::move(*error);
    throw std::runtime_error("cancelled");
  }

 private:
  mutable std::unique_ptr<py::error_already_set> pending_;
};

struct NumericalFaultError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Held for a call into a Learner: the GIL released, then the learner's mutex locked, in that order, so
/// that a call waiting for the mutex never holds the GIL the call inside needs to poll for signals.
class Exclusive {
 public:
  explicit Exclusive(std::mutex& mutex) : lock_(mutex) {}

 private:
  py::gil_scoped_release release_;
  std::lock_guard<std::mutex> lock_;
};

Data as_data(const Array& inputs, const Array& targets) { return Data{Matrix(inputs), Matrix(targets)}; }

/// Arrays as a trial's data, for the checks `wsmoe run` makes of its data; `day_labels` are the rows' days.
TrialData arrays_data(Data train, std::vector<double> day_labels = {}) {
  TrialData data;
  data.name = "X";
  data.train = std::move(train);
  if (!day_labels.empty()) data.day_column = "day";
  data.train_days = std::move(day_labels);
  return data;
}

class Learner {
 public:
  /// `config`: a `wsmoe run` config document (JSON text) without its data keys.
  explicit Learner(const std::string& config) : config_(parse_config(parse(config, "config"), ConfigSource::cli)) {}

  /// A learner that continues from `model_json` (a model.json document), as a run's init_model does.
  static std::unique_ptr<Learner> continuing(const std::string& config, const std::string& model_json) {
    auto learner = std::make_unique<Learner>(config);
    learner->init_ = model_from_json(parse(model_json, "model"), learner->config_.online.p_init,
                                     learner->config_.online.rls_centre);
    return learner;
  }

  void wake(const Array& inputs, const Array& targets) {
    const Exclusive exclusive(mutex_);
    const Data points = as_data(inputs, targets);
    WakeSleepLearner& learner = day_learner(points);
    const Data units = start_->to_model_units(points);
    guarded([&] { learner.wake(units); });
  }

  void sleep(const std::optional<Array>& val_inputs, const std::optional<Array>& val_targets) {
    const Exclusive exclusive(mutex_);
    if (!learner_) throw std::logic_error("no day to end: call wake(X, Y) with the day's points first");
    set_validation(val_inputs, val_targets);
    guarded([&] { learner_->sleep(); });
  }

  /// fit(): the run's day split of the training points, learned day by day from the start (a fresh model,
  /// or the one this learner continues from), as one trial of `wsmoe run` with seed `seed` learns them.
  void fit(const Array& inputs, const Array& targets, std::optional<int> days, const std::string& split,
           const std::vector<double>& day_labels, const std::optional<Array>& val_inputs,
           const std::optional<Array>& val_targets) {
    const Exclusive exclusive(mutex_);
    const TrialData data = arrays_data(as_data(inputs, targets), day_labels);
    RunConfig config = config_;
    config.split = parse_enum<SplitMode>(split, "split");
    config.days = days ? days : (config.split == SplitMode::column ? std::nullopt : config_.days);
    config = with_data_days(config, data);
    check_data_fits(config, data, init_ ? &init_->model : nullptr);  // bad input leaves the model as it was
    const std::uint64_t seed = config.seed;
    const bool em = config.method == MethodKind::em;
    const DaySplit split_days = em ? DaySplit{} : split_trial_days(config, data.train, seed, data.train_days);
    learner_.reset();
    start_.reset();
    em_model_.reset();
    if (em) {
      start_ = start_trial(config, seed, data.train, init_ ? &*init_ : nullptr);
      guarded([&] { em_model_ = fit_em(start_->to_model_units(data.train), em_options(start_->learned),
                                       start_->learner_seed, Evaluator(), &observer_); });
      return;
    }
    start(config, split_days.days.front());
    set_validation(val_inputs, val_targets);
    for (const Data& day : split_days.days)
      guarded([&] { learner_->learn_day(start_->to_model_units(day)); });
  }

  [[nodiscard]] Matrix predict(const Array& inputs) {
    const Exclusive exclusive(mutex_);
    Matrix predictions = predict_original(model(), statistics(), inputs);
    if (const auto row = first_non_finite_row(predictions))
      throw FieldError("X[" + std::to_string(*row) + "]",
                       "X[" + std::to_string(*row) + "]: the prediction is not finite (an input too far outside "
                                                     "the model's data)");
    return predictions;
  }

  /// The fastest of `repeats` back-to-back predictions of `inputs` inside the engine, in seconds: what
  /// predict costs without the binding, for bench/python_predict.py.
  [[nodiscard]] double engine_predict_seconds(const Array& inputs, int repeats) {
    const Exclusive exclusive(mutex_);
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r < repeats; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const Matrix predictions = predict_original(model(), statistics(), inputs);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      if (predictions.size() == 0) break;  // keeps the result alive
    }
    return best;
  }

  /// The gating g_k(x_n) (2.6) of every row: N×K, rows summing to 1.
  [[nodiscard]] Matrix gates(const Array& inputs) {
    const Exclusive exclusive(mutex_);
    const Standardizer* s = statistics();
    Matrix terms = model().log_gate_terms(s != nullptr ? s->inputs(inputs) : Matrix(inputs));
    for (Eigen::Index n = 0; n < terms.rows(); ++n) {
      const double top = terms.row(n).maxCoeff();
      terms.row(n) = (terms.row(n).array() - top).exp();
      terms.row(n) /= terms.row(n).sum();
    }
    return terms;
  }

  /// (Σ_n log p(y_n | x_n), RMSE) in the data's units.
  [[nodiscard]] std::pair<double, double> score(const Array& inputs, const Array& targets) {
    const Exclusive exclusive(mutex_);
    const Evaluation e = evaluate_original(model(), statistics(), as_data(inputs, targets));
    return {e.log_likelihood, e.rmse};
  }

  /// model.json of the model now (with the statistics and online values it learned with).
  [[nodiscard]] std::string model_json() {
    const Exclusive exclusive(mutex_);
    return model_to_json(model(), standardizer(), online()).dump();
  }

  /// The experts' parameters, in the units the model learns in (z-scores under `standardize`).
  [[nodiscard]] py::dict experts() {
    Model copy;
    {
      const Exclusive exclusive(mutex_);
      copy = model();
    }
    const Eigen::Index k = copy.size(), d = copy.input_dim(), m = copy.output_dim();
    py::array_t<double> alpha(k), variance(k), age(k), means({k, d}), covariances({k, d, d}),
        betas({k, d + 1, m});
    auto a = alpha.mutable_unchecked<1>(), v = variance.mutable_unchecked<1>(), t = age.mutable_unchecked<1>();
    auto mu = means.mutable_unchecked<2>();
    auto sigma = covariances.mutable_unchecked<3>();
    auto beta = betas.mutable_unchecked<3>();
    for (Eigen::Index j = 0; j < k; ++j) {
      const Expert& e = copy.expert(static_cast<int>(j));
      a(j) = e.alpha, v(j) = e.variance, t(j) = e.age;
      for (Eigen::Index r = 0; r < d; ++r) {
        mu(j, r) = e.gate.mean()(r);
        for (Eigen::Index c = 0; c < d; ++c) sigma(j, r, c) = e.gate.covariance()(r, c);
      }
      for (Eigen::Index r = 0; r <= d; ++r)
        for (Eigen::Index c = 0; c < m; ++c) beta(j, r, c) = e.beta(r, c);
    }
    py::dict out;
    out["alpha"] = alpha, out["mean"] = means, out["covariance"] = covariances, out["beta"] = betas;
    out["variance"] = variance, out["age"] = age;
    return out;
  }

  [[nodiscard]] std::string config_json() const { return config_to_json(config_).dump(); }
  [[nodiscard]] bool fitted() {
    const Exclusive exclusive(mutex_);
    return current() != nullptr;
  }
  [[nodiscard]] int day() {
    const Exclusive exclusive(mutex_);
    return current() != nullptr ? current()->day() : 0;
  }
  [[nodiscard]] int size() {
    const Exclusive exclusive(mutex_);
    return current() != nullptr ? current()->size() : 0;
  }
  [[nodiscard]] std::pair<int, int> dims() {
    const Exclusive exclusive(mutex_);
    return current() != nullptr ? std::pair{current()->input_dim(), current()->output_dim()} : std::pair{0, 0};
  }
  /// The standardizer's statistics as {name: vector}, or None without one.
  [[nodiscard]] std::optional<std::map<std::string, Vector>> standardizer_statistics() {
    const Exclusive exclusive(mutex_);
    const std::optional<Standardizer> s = standardizer();
    if (!s) return std::nullopt;
    return std::map<std::string, Vector>{{"input_mean", s->input_mean},
                                         {"input_std", s->input_std},
                                         {"output_mean", s->output_mean},
                                         {"output_std", s->output_std}};
  }

 private:
  static nlohmann::json parse(const std::string& text, const std::string& what) {
    try {
      return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw FieldError("", what + ": not valid JSON: " + e.what());
    }
  }

  template <NamedEnum Enum>
  static Enum parse_enum(const std::string& name, const std::string& field) {
    if (const auto value = enum_from_name<Enum>(name)) return *value;
    throw FieldError(field, field + " must be one of " + enum_names_joined<Enum>() + ", not '" + name + "'");
  }

  /// The learner of the open run, started on `first_day` when none is (wake's first call); method em has
  /// none: it learns all its points at once (fit).
  WakeSleepLearner& day_learner(const Data& first_day) {
    if (config_.method == MethodKind::em)
      throw FieldError("method", "method em fits all of its points at once: use fit(X, Y), or method wake_sleep");
    if (!learner_) {
      if (em_model_) throw std::logic_error("this model was fitted by method em, which learns no days after");
      check_data_fits(config_, arrays_data(first_day), init_ ? &init_->model : nullptr);
      start(config_, first_day);
    } else if (first_day.input_dim() != learner_->model().input_dim() ||
               first_day.output_dim() != learner_->model().output_dim()) {
      throw FieldError("X", "X and Y have " + std::to_string(first_day.input_dim()) + " and " +
                                std::to_string(first_day.output_dim()) + " column(s), the model " +
                                std::to_string(learner_->model().input_dim()) + " input(s) and " +
                                std::to_string(learner_->model().output_dim()) + " output(s)");
    }
    return *learner_;
  }

  void start(const RunConfig& config, const Data& first_day) {
    start_ = start_trial(config, config.seed, first_day, init_ ? &*init_ : nullptr);
    learner_ = std::make_unique<WakeSleepLearner>(learner_options(start_->learned),
                                                  static_cast<int>(first_day.input_dim()),
                                                  static_cast<int>(first_day.output_dim()), start_->learner_seed,
                                                  nullptr, &observer_);
    if (init_) learner_->start_from(init_->model);
  }

  /// The points the nights validate on when validation.data is `test` (none: the config does not ask).
  void set_validation(const std::optional<Array>& inputs, const std::optional<Array>& targets) {
    const LearnerOptions& o = learner_->options();
    const bool wanted = o.sleep_enabled && o.validation.enabled && o.validation.data == ValidationData::test;
    if (wanted && !inputs)
      throw FieldError("validation", "validation.data is 'test': pass validation=(X, Y), the points the nights "
                                     "validate on");
    if (!wanted && inputs)
      throw FieldError("validation", "validation=(X, Y) is used only with validation.data 'test' (the nights "
                                     "of this config validate on " +
                                         std::string(to_string(o.validation.data)) + ")");
    if (!wanted) return;
    validation_ = start_->to_model_units(as_data(*inputs, *targets));
    learner_->set_evaluation(&validation_);
    learner_->set_evaluator(Evaluator());  // validation only: no curves to compute figures for
  }

  /// Runs `step` on the learner; when it fails, or leaves a model that is not finite, the model from before
  /// it is restored and the error raised (NumericalFaultError for a model that blew up).
  template <class Step>
  void guarded(Step step) {
    const std::optional<Model> before = current() ? std::optional<Model>(*current()) : std::nullopt;
    auto restore = [&] {
      if (learner_ && before) learner_->start_from(*before);
    };
    try {
      step();
    } catch (const Cancelled&) {
      restore();
      observer_.rethrow();
    } catch (const FieldError&) {
      restore();
      throw;
    } catch (const std::invalid_argument&) {
      restore();
      throw;
    } catch (const std::logic_error&) {
      throw;
    } catch (const std::runtime_error& e) {  // the core's: a matrix that no longer factorises
      restore();
      throw NumericalFaultError(std::string(e.what()) + "; the model from before this call is kept");
    }
    if (const Model* now = current()) {
      if (const auto part = non_finite_part(*now)) {
        restore();
        throw NumericalFaultError("the model blew up: " + *part +
                                  " is not finite; the model from before this call is kept");
      }
    }
  }

  [[nodiscard]] const Model* current() const {
    if (learner_) return &learner_->model();
    if (em_model_) return &*em_model_;
    if (init_) return &init_->model;
    return nullptr;
  }
  [[nodiscard]] const Model& model() const {
    if (const Model* m = current()) return *m;
    throw std::logic_error("the model has learned nothing yet: call fit, learn_day or wake first");
  }
  [[nodiscard]] std::optional<Standardizer> standardizer() const {
    if (start_) return start_->standardizer;
    return init_ ? init_->standardizer : std::nullopt;
  }
  [[nodiscard]] const Standardizer* statistics() const {
    if (start_) return start_->statistics();
    return init_ && init_->standardizer ? &*init_->standardizer : nullptr;
  }
  [[nodiscard]] std::optional<OnlineOptions> online() const {
    if (start_) return start_->learned.online;
    return init_ ? init_->online : std::nullopt;
  }

  RunConfig config_;
  std::optional<SavedModel> init_;  ///< the model this learner continues from (load)
  std::optional<TrialStart> start_;
  std::unique_ptr<WakeSleepLearner> learner_;
  std::optional<Model> em_model_;   ///< method em's fit
  Data validation_;                 ///< model units
  SignalObserver observer_;
  std::mutex mutex_;
};

/// A built-in task's data for one seed (tasks.hpp), as a trial of `wsmoe run` with `dataset: name` gets it.
py::dict builtin_dataset(const std::string& name, std::uint64_t seed) {
  DatasetSpec spec;
  spec.name = name;
  spec.outputs = default_output_count(name);
  TrialData data;
  {
    py::gil_scoped_release release;
    data = load_trial_data(spec, seed, {});
  }
  py::dict out;
  out["X"] = data.train.inputs, out["Y"] = data.train.targets;
  out["X_test"] = data.test.inputs, out["Y_test"] = data.test.targets;
  out["day"] = data.train_days, out["day_test"] = data.test_days;
  out["input_names"] = data.input_names, out["output_names"] = data.output_names;
  out["day_column"] = data.day_column, out["test_set"] = to_string(data.test_set);
  return out;
}

}  // namespace
}  // namespace wsmoe::python

PYBIND11_MODULE(_engine, m) {
  using wsmoe::python::Learner;
  m.def("dataset", &wsmoe::python::builtin_dataset, py::arg("name"), py::arg("seed") = 1);
  m.def("dataset_names", [] {
    std::vector<std::string> names;
    for (const wsmoe::BuiltinTask* task : wsmoe::builtin_datasets()) names.push_back(task->name);
    return names;
  });
  m.doc() = "The wsmoe engine (C++); use it through wsmoe.WakeSleepMoE.";
  m.attr("__version__") = wsmoe::version();

  static py::exception<wsmoe::python::NumericalFaultError> numerical_fault(m, "NumericalFault", PyExc_RuntimeError);
  // A new reference kept for the life of the process (a static py::object would be released after Python).
  static py::handle field_error(PyErr_NewException("wsmoe._engine.FieldError", PyExc_ValueError, nullptr));
  m.attr("FieldError") = field_error;
  m.attr("FieldError").attr("__doc__") = "Bad input naming its field: `.field` is a config key path, a model "
                                         "file's JSON path, or an argument (None: the document itself).";
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const wsmoe::FieldError& e) {
      py::object instance = py::reinterpret_borrow<py::object>(field_error)(e.what());
      instance.attr("field") = e.field().empty() ? py::object(py::none()) : py::object(py::str(e.field()));
      PyErr_SetObject(field_error.ptr(), instance.ptr());
    }
  });

  py::class_<Learner>(m, "Learner")
      .def(py::init<const std::string&>(), py::arg("config"))
      .def_static("continuing", &Learner::continuing, py::arg("config"), py::arg("model_json"))
      .def("wake", &Learner::wake, py::arg("X"), py::arg("Y"))
      .def("sleep", &Learner::sleep, py::arg("val_X") = py::none(), py::arg("val_Y") = py::none())
      .def("fit", &Learner::fit, py::arg("X"), py::arg("Y"), py::arg("days"), py::arg("split"), py::arg("day_labels"),
           py::arg("val_X") = py::none(), py::arg("val_Y") = py::none())
      .def("predict", &Learner::predict, py::arg("X"))
      .def("gates", &Learner::gates, py::arg("X"))
      .def("engine_predict_seconds", &Learner::engine_predict_seconds, py::arg("X"), py::arg("repeats"))
      .def("score", &Learner::score, py::arg("X"), py::arg("Y"))
      .def("model_json", &Learner::model_json)
      .def("experts", &Learner::experts)
      .def("config_json", &Learner::config_json)
      .def("standardizer", &Learner::standardizer_statistics)
      .def_property_readonly("fitted", &Learner::fitted)
      .def_property_readonly("day", &Learner::day)
      .def_property_readonly("size", &Learner::size)
      .def_property_readonly("dims", &Learner::dims);
}
