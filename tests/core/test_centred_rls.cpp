// Centred RLS by day (online.rls_centre, rls.hpp): the step on z = [x − μ_j; 1] is the x̃ step in other
// coordinates, P follows the gate's mean exactly, learned predictions do not depend on where the inputs
// lie, and a slope along a direction the expert's data do not vary in keeps its prior.
#include <doctest/doctest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "core/learner.hpp"
#include "core/online.hpp"
#include "core/rls.hpp"
#include "core/rng.hpp"
#include "experiment/config_json.hpp"

using namespace wsmoe;

namespace {

/// S = [[I, 0], [cᵀ, 1]]: β_z = S β and P_z = S P Sᵀ for z = [x − c; 1] (rls.hpp).
Matrix centring(const Vector& c) {
  const Eigen::Index d = c.size();
  Matrix s = Matrix::Identity(d + 1, d + 1);
  s.row(d).head(d) = c.transpose();
  return s;
}

/// P_z at centre c in x̃ coordinates: S⁻¹ P_z S⁻ᵀ.
Matrix uncentred(const Matrix& p_z, const Vector& c) {
  const Matrix inverse = centring(-c);  // S⁻¹ = [[I, 0], [−cᵀ, 1]]
  return inverse * p_z * inverse.transpose();
}

double relative_error(const Matrix& a, const Matrix& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

Matrix random_spd(Rng& rng, Eigen::Index n) {
  Matrix a(n, n);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = rng.normal();
  return a * a.transpose() + Matrix::Identity(n, n);
}

/// y = sin(3 x₁) + x₂² + noise on [0, 1]², inputs moved by `shift`.
Data task(int n, std::uint64_t seed, double shift) {
  Rng rng(seed);
  Data data{Matrix(n, 2), Matrix(n, 1)};
  for (int i = 0; i < n; ++i) {
    const double a = rng.uniform(0.0, 1.0), b = rng.uniform(0.0, 1.0);
    data.inputs.row(i) << a + shift, b + shift;
    data.targets(i, 0) = std::sin(3.0 * a) + b * b + 0.05 * rng.normal();
  }
  return data;
}

LearnerOptions learner_options(RlsCentre centre) {
  LearnerOptions options;
  options.online.rls_centre = centre;
  options.online.gate_variance = 0.05;
  options.online.splitting_threshold = 0.5;  // the gates' peak density is 1/(2π·0.05) ≈ 3.2
  options.online.expert_variance = 0.01;
  options.online.gate_adaptation = GateAdaptation::mean;  // the day moves μ_j too
  return options;
}

/// The predictions on `test` after `days` days of `train` (equal parts) for `options`.
Matrix learned_predictions(const LearnerOptions& options, const Data& train, const Data& test, int days) {
  WakeSleepLearner learner(options, 2, 1, 7, &test);
  const Eigen::Index per_day = train.size() / days;
  for (int day = 0; day < days; ++day)
    learner.learn_day(Data{train.inputs.middleRows(day * per_day, per_day), train.targets.middleRows(day * per_day, per_day)});
  return learner.model().predict_rows(test.inputs);
}

/// Keeps the model as the day left it (before the night).
struct AfterWake final : Observer {
  Model model;
  void on_curve(const CurvePoint& point, const Model& m) override {
    if (point.phase == Phase::wake) model = m;
  }
};

}  // namespace

TEST_CASE("the centred step is the x̃ step on S⁻¹ P_z S⁻ᵀ (relative 1e-10), and recentring is exact (1e-12)") {
  Rng rng(3);
  const int d = 3, m = 2;
  Vector c(d), x(d + 1), y(m), shift(d);
  for (int i = 0; i < d; ++i) c(i) = 3.0 * rng.normal(), shift(i) = rng.normal();
  for (int i = 0; i < d; ++i) x(i) = c(i) + rng.normal();
  x(d) = 1.0;
  for (int i = 0; i < m; ++i) y(i) = rng.normal();
  Matrix beta(d + 1, m);
  for (Eigen::Index i = 0; i < beta.size(); ++i) beta.data()[i] = rng.normal();

  Matrix p_z = random_spd(rng, d + 1);
  Matrix p = uncentred(p_z, c);
  Matrix beta_z = beta;
  centred_rls_update(beta_z, p_z, x, c, y, 0.7, 0.9);
  rls_update(beta, p, x, y, 0.7, 0.9);
  CHECK(relative_error(beta_z, beta) < 1e-10);
  CHECK(relative_error(uncentred(p_z, c), p) < 1e-10);

  // Moving the centre by `shift` keeps the same P in x̃ coordinates, and P_z stays symmetric.
  const Matrix before = uncentred(p_z, c);
  recentre_rls(p_z, shift);
  CHECK(relative_error(uncentred(p_z, c + shift), before) < 1e-12);
  CHECK(p_z == p_z.transpose());
}

TEST_CASE("with gate, learned predictions do not depend on where the inputs lie (inputs + 1000, 1e-8); with origin they do") {
  const Data train = task(600, 11, 0.0), test = task(200, 12, 0.0);
  const Data train_far = task(600, 11, 1000.0), test_far = task(200, 12, 1000.0);
  struct Variant {
    const char* name;
    int days;
    bool bounds;
  };
  for (const Variant v : {Variant{"online only", 1, true}, Variant{"2 days, bounded night", 2, true},
                          Variant{"2 days, plain EM at night", 2, false}}) {
    CAPTURE(v.name);
    LearnerOptions gate = learner_options(RlsCentre::gate);
    gate.sleep_enabled = v.days > 1;
    gate.optimization.bounds = v.bounds;
    const Matrix near = learned_predictions(gate, train, test, v.days);
    const Matrix far = learned_predictions(gate, train_far, test_far, v.days);
    CHECK(near.allFinite());
    CHECK((near - test.targets).norm() / std::sqrt(200.0) < 0.3);  // it learned the task
    CHECK((near - far).cwiseAbs().maxCoeff() < 1e-8);

    LearnerOptions origin = gate;
    origin.online.rls_centre = RlsCentre::origin;
    const Matrix origin_near = learned_predictions(origin, train, test, v.days);
    const Matrix origin_far = learned_predictions(origin, train_far, test_far, v.days);
    CHECK((origin_near - origin_far).cwiseAbs().maxCoeff() > 1e-2);
  }
}

TEST_CASE("with gate, a slope along a direction the expert's data never vary in keeps its prior exactly") {
  // x₂ = 300 on every sample: only x₁ varies. New experts start from β = [0; 0; y] (own_point).
  Rng rng(5);
  Data day{Matrix(300, 2), Matrix(300, 1)};
  for (int i = 0; i < 300; ++i) {
    const double a = rng.uniform(0.0, 1.0);
    day.inputs.row(i) << a, 300.0;
    day.targets(i, 0) = std::sin(3.0 * a) + 0.05 * rng.normal();
  }
  std::vector<int> order(300);
  std::iota(order.begin(), order.end(), 0);
  for (const GateAdaptation adaptation : {GateAdaptation::fixed, GateAdaptation::mean}) {
    CAPTURE(std::string(to_string(adaptation)));
    OnlineOptions options = learner_options(RlsCentre::gate).online;
    options.gate_variance = 0.01;  // narrower gates along x₁: several experts
    options.gate_adaptation = adaptation;
    Model model(2, 1);
    Rng learn_rng(1);
    OnlineLearner(options).learn_pass(model, day, order, learn_rng, 1);
    REQUIRE(model.size() > 2);
    for (const Expert& e : model.experts()) CHECK(e.beta(1, 0) == 0.0);

    options.rls_centre = RlsCentre::origin;  // x̃'s 300 along x₂ lets that slope take intercept corrections
    Model origin(2, 1);
    Rng origin_rng(1);
    OnlineLearner(options).learn_pass(origin, day, order, origin_rng, 1);
    double largest = 0.0;
    for (const Expert& e : origin.experts()) largest = std::max(largest, std::abs(e.beta(1, 0)));
    CHECK(largest > 1e-4);
  }
}

TEST_CASE("the night re-expresses a centred P for the gates' new means (the same P in x̃, 1e-9); origin's P it leaves alone") {
  const Data train = task(400, 21, 50.0), test = task(100, 22, 50.0);
  for (const bool bounds : {true, false}) {
    CAPTURE(bounds);
    for (const RlsCentre centre : {RlsCentre::gate, RlsCentre::origin}) {
      CAPTURE(std::string(to_string(centre)));
      LearnerOptions options = learner_options(centre);
      options.optimization.bounds = bounds;
      options.pruning.enabled = false;  // the same experts before and after the night
      options.validation.enabled = false;
      AfterWake wake;
      WakeSleepLearner learner(options, 2, 1, 3, &test, &wake);
      learner.learn_day(train);
      const Model& before = wake.model;
      const Model& after = learner.model();
      REQUIRE(after.size() == before.size());
      CHECK(after.rls_centre() == centre);
      double moved = 0.0;
      for (int j = 0; j < after.size(); ++j) {
        CAPTURE(j);
        const Expert& a = before.expert(j);
        const Expert& b = after.expert(j);
        moved = std::max(moved, (b.gate.mean() - a.gate.mean()).norm());
        if (centre == RlsCentre::origin) {
          CHECK(b.rls_p == a.rls_p);
        } else {
          CHECK(relative_error(uncentred(b.rls_p, b.gate.mean()), uncentred(a.rls_p, a.gate.mean())) < 1e-9);
        }
      }
      CHECK(moved > 1e-3);  // the night did move the gates
    }
  }
}

TEST_CASE("a model re-expressed in the other centring continues its RLS as before (1e-10), and back is the identity (1e-12)") {
  Rng rng(5);
  const int d = 3, m = 2;
  Model model(d, m);
  for (int k = 0; k < 3; ++k) {
    Expert e;
    Vector mean(d);
    for (int i = 0; i < d; ++i) mean(i) = 50.0 * rng.normal();  // far from the origin, where the two differ most
    e.gate = Gaussian(mean, Matrix::Identity(d, d));
    e.beta = Matrix(d + 1, m);
    for (Eigen::Index i = 0; i < e.beta.size(); ++i) e.beta.data()[i] = rng.normal();
    e.rls_p = random_spd(rng, d + 1);
    model.add_expert(std::move(e));
  }
  model.normalise_priors();
  Model centred = model;
  express_rls_in(centred, RlsCentre::gate);
  CHECK(centred.rls_centre() == RlsCentre::gate);
  Vector x(d + 1), y(m);
  for (std::size_t k = 0; k < model.experts().size(); ++k) {
    CAPTURE(k);
    Expert origin_expert = model.experts()[k], gate_expert = centred.experts()[k];
    const Vector mean = origin_expert.gate.mean();
    CHECK(relative_error(uncentred(gate_expert.rls_p, mean), origin_expert.rls_p) < 1e-10);
    for (int i = 0; i < d; ++i) x(i) = mean(i) + rng.normal();
    x(d) = 1.0;
    for (int i = 0; i < m; ++i) y(i) = rng.normal();
    rls_update(origin_expert.beta, origin_expert.rls_p, x, y, 0.8, 0.95);
    centred_rls_update(gate_expert.beta, gate_expert.rls_p, x, mean, y, 0.8, 0.95);
    CHECK(relative_error(gate_expert.beta, origin_expert.beta) < 1e-10);
  }
  Model back = centred;
  express_rls_in(back, RlsCentre::origin);
  CHECK(back.rls_centre() == RlsCentre::origin);
  for (std::size_t k = 0; k < model.experts().size(); ++k)
    CHECK(relative_error(back.experts()[k].rls_p, model.experts()[k].rls_p) < 1e-12);
  // Already in the coordinates asked for: nothing moves.
  Model same = centred;
  express_rls_in(same, RlsCentre::gate);
  for (std::size_t k = 0; k < model.experts().size(); ++k) CHECK(same.experts()[k].rls_p == centred.experts()[k].rls_p);
  // A learner that continues a model saved with the other value re-expresses it so.
  WakeSleepLearner learner(learner_options(RlsCentre::gate), d, m, 1);
  learner.start_from(model);
  CHECK(learner.model().rls_centre() == RlsCentre::gate);
  for (std::size_t k = 0; k < model.experts().size(); ++k)
    CHECK(learner.model().experts()[k].rls_p == centred.experts()[k].rls_p);
}

TEST_CASE("origin is the thesis' value and the default; the thesis profile keeps it") {
  CHECK(OnlineOptions{}.rls_centre == RlsCentre::origin);
  CHECK(profile_defaults(Profile::thesis).online.rls_centre == RlsCentre::origin);
  CHECK(Model{}.rls_centre() == RlsCentre::origin);
}
