// The planar arms of arm2 and arm3: the Newton–Euler torques against the Euler–Lagrange equation of the
// arm's Lagrangian by finite differences, and the rows the tasks draw from their motion primitives.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/rng.hpp"
#include "experiment/arm_dynamics.hpp"
#include "experiment/tasks.hpp"

using namespace wsmoe;

namespace {

/// L = T − V of the arm from its links' centres of mass alone: link i's centre is at
/// p_i = Σ_{j<i} l_j u(φ_j) + c_i u(φ_i), u(φ) = (cos φ, sin φ), φ_i = q_1 + … + q_i, moving at
/// ṗ_i = Σ_{j<i} l_j φ̇_j u'(φ_j) + c_i φ̇_i u'(φ_i); T = Σ ½ m_i |ṗ_i|² + ½ I_i φ̇_i², V = Σ m_i g p_i,y.
double lagrangian(const PlanarArm& arm, const Vector& q, const Vector& qd) {
  double kinetic = 0.0, potential = 0.0;
  double angle = 0.0, rate = 0.0;
  Eigen::Vector2d joint = Eigen::Vector2d::Zero(), joint_velocity = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < arm.joints(); ++i) {
    const ArmLink& link = arm.links[static_cast<std::size_t>(i)];
    angle += q(i);
    rate += qd(i);
    const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
    const Eigen::Vector2d du(-std::sin(angle), std::cos(angle));
    const Eigen::Vector2d centre = joint + link.com * u;
    const Eigen::Vector2d centre_velocity = joint_velocity + link.com * rate * du;
    kinetic += 0.5 * link.mass * centre_velocity.squaredNorm() + 0.5 * link.inertia * rate * rate;
    potential += link.mass * arm.gravity * centre.y();
    joint += link.length * u;
    joint_velocity += link.length * rate * du;
  }
  return kinetic - potential;
}

/// τ_k = d/dt ∂L/∂q̇_k − ∂L/∂q_k by central differences. L is quadratic in q̇, so ∂L/∂q̇ is exact up to
/// rounding for any step; d/dt follows q(t) = q + q̇ t + q̈ t²/2, q̇(t) = q̇ + q̈ t. Truncation and rounding
/// errors are below 1e-7 N m for these arms.
constexpr double kVelocityStep = 1e-3, kAngleStep = 1e-5, kTimeStep = 1e-4;
Vector euler_lagrange_torques(const PlanarArm& arm, const Vector& q, const Vector& qd, const Vector& qdd) {
  const Eigen::Index n = arm.joints();
  const auto momentum = [&arm](const Vector& at_q, const Vector& at_qd, Eigen::Index k) {
    const Vector step = kVelocityStep * Vector::Unit(at_qd.size(), k);
    return (lagrangian(arm, at_q, at_qd + step) - lagrangian(arm, at_q, at_qd - step)) / (2 * kVelocityStep);
  };
  Vector tau(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto momentum_at = [&](double t) { return momentum(q + qd * t + 0.5 * qdd * t * t, qd + qdd * t, k); };
    const double momentum_rate = (momentum_at(kTimeStep) - momentum_at(-kTimeStep)) / (2 * kTimeStep);
    const Vector step = kAngleStep * Vector::Unit(n, k);
    const double force = (lagrangian(arm, q + step, qd) - lagrangian(arm, q - step, qd)) / (2 * kAngleStep);
    tau(k) = momentum_rate - force;
  }
  return tau;
}

/// Compares each torque to within tolerance · (1 + |τ|) N m: 1e-6 against the finite differences.
void check_torques(const Vector& actual, const Vector& expected, double tolerance = 1e-6) {
  REQUIRE(actual.size() == expected.size());
  for (Eigen::Index k = 0; k < actual.size(); ++k) {
    CAPTURE(k);
    CHECK(actual(k) == doctest::Approx(expected(k)).epsilon(tolerance));
  }
}

/// The state (q, q̇, q̈) of row `row` of an arm task's inputs, whose columns are q, q̇, q̈, primitive.
struct State {
  Vector q, qd, qdd;
};
State state_of(const Data& data, Eigen::Index row, Eigen::Index joints) {
  const auto x = data.inputs.row(row);
  return {x.segment(0, joints).transpose(), x.segment(joints, joints).transpose(),
          x.segment(2 * joints, joints).transpose()};
}

const std::vector<const ArmTask*>& arm_tasks() {
  static const std::vector<const ArmTask*> tasks{&two_link_arm_task(), &three_link_arm_task()};
  return tasks;
}

}  // namespace

TEST_CASE("inverse dynamics: at rest the torques hold the links' weight") {
  const PlanarArm& arm = two_link_arm_task().arm;
  const Vector zero = Vector::Zero(2);
  // Stretched out horizontally: τ1 = g (m1 c1 + m2 (l1 + c2)) = 9.81 (2 · 0.18 + 1 · 0.52), τ2 = g m2 c2.
  check_torques(inverse_dynamics(arm, zero, zero, zero), Eigen::Vector2d{9.81 * 0.88, 9.81 * 0.12}, 1e-12);
  // Hanging straight down, or link 1 straight up with link 2 folded back down along it: no lever arm.
  check_torques(inverse_dynamics(arm, Eigen::Vector2d{-std::numbers::pi / 2, 0.0}, zero, zero), zero, 1e-12);
  check_torques(inverse_dynamics(arm, Eigen::Vector2d{std::numbers::pi / 2, std::numbers::pi}, zero, zero), zero, 1e-12);
}

TEST_CASE("inverse dynamics: the Newton-Euler torques satisfy Euler-Lagrange for the arm's T - V") {
  Rng rng(41);
  for (const ArmTask* task : arm_tasks()) {
    const Eigen::Index n = task->arm.joints();
    CAPTURE(n);
    for (int point = 0; point < 8; ++point) {
      CAPTURE(point);
      Vector q(n), qd(n), qdd(n);
      for (Eigen::Index j = 0; j < n; ++j) {
        q(j) = rng.uniform(-std::numbers::pi, std::numbers::pi);
        qd(j) = rng.uniform(-3.0, 3.0);
        qdd(j) = rng.uniform(-10.0, 10.0);
      }
      check_torques(inverse_dynamics(task->arm, q, qd, qdd), euler_lagrange_torques(task->arm, q, qd, qdd));
    }
  }
}

TEST_CASE("inverse dynamics: arm2 is the textbook 2-link closed form of datasets/README.md") {
  const PlanarArm& arm = two_link_arm_task().arm;
  const ArmLink& one = arm.links[0];
  const ArmLink& two = arm.links[1];
  const double g = arm.gravity;
  Rng rng(43);
  for (int point = 0; point < 8; ++point) {
    CAPTURE(point);
    const Eigen::Vector2d q(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
    const Eigen::Vector2d qd(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
    const Eigen::Vector2d qdd(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0));
    const double c2 = std::cos(q(1)), h = two.mass * one.length * two.com * std::sin(q(1));
    const double m11 = one.inertia + two.inertia + one.mass * one.com * one.com +
                       two.mass * (one.length * one.length + two.com * two.com + 2 * one.length * two.com * c2);
    const double m12 = two.inertia + two.mass * (two.com * two.com + one.length * two.com * c2);
    const double m22 = two.inertia + two.mass * two.com * two.com;
    const double gravity2 = g * two.mass * two.com * std::cos(q(0) + q(1));
    const double gravity1 = g * (one.mass * one.com + two.mass * one.length) * std::cos(q(0)) + gravity2;
    const Eigen::Vector2d expected(m11 * qdd(0) + m12 * qdd(1) - h * (2 * qd(0) * qd(1) + qd(1) * qd(1)) + gravity1,
                                   m12 * qdd(0) + m22 * qdd(1) + h * qd(0) * qd(0) + gravity2);
    check_torques(inverse_dynamics(arm, q, qd, qdd), expected, 1e-12);
  }
}

TEST_CASE("arm tasks: columns q, qd, qdd, primitive and torques; the table's arm2 and arm3 are these tasks") {
  CHECK(arm_input_names(two_link_arm_task()) ==
        std::vector<std::string>{"q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "primitive"});
  CHECK(arm_output_names(two_link_arm_task()) == std::vector<std::string>{"tau1", "tau2"});
  CHECK(arm_input_names(three_link_arm_task()).size() == 10);
  CHECK(arm_output_names(three_link_arm_task()) == std::vector<std::string>{"tau1", "tau2", "tau3"});
  const struct {
    const char* name;
    const ArmTask* task;
  } entries[] = {{"arm2", &two_link_arm_task()}, {"arm3", &three_link_arm_task()}};
  for (const auto& entry : entries) {
    CAPTURE(entry.name);
    const BuiltinTask& builtin = builtin_task(entry.name);
    CHECK(builtin.dataset);
    CHECK(builtin.day_column == kPrimitiveColumn);
    CHECK(builtin.input_names == arm_input_names(*entry.task));
    CHECK(builtin.output_names == arm_output_names(*entry.task));
    CHECK(builtin.generate(20, 5).inputs == arm_task_points(*entry.task, 20, 5).inputs);
    CHECK(builtin.test_set().targets == arm_task_test_set(*entry.task).targets);
    CHECK(entry.task->primitives.size() == 5);
  }
  CHECK(builtin_task("arm2").train_rows == 2000);
  CHECK(builtin_task("arm3").train_rows == 2000);
}

TEST_CASE("arm tasks: training rows cycle through the primitives, lie on each primitive's sinusoids, "
          "and their torques are the dynamics plus noise of standard deviation 0.05") {
  for (const ArmTask* task : arm_tasks()) {
    const Eigen::Index n = task->arm.joints();
    CAPTURE(n);
    const Eigen::Index rows = 2000;
    const Data data = arm_task_points(*task, rows, 17);
    REQUIRE(data.input_dim() == 3 * n + 1);
    REQUIRE(data.output_dim() == n);
    CHECK(data.inputs == arm_task_points(*task, rows, 17).inputs);  // deterministic per seed
    CHECK(data.targets == arm_task_points(*task, rows, 17).targets);
    CHECK(data.targets != arm_task_points(*task, rows, 18).targets);

    std::vector<double> q1_low(5, 1e9), q1_high(5, -1e9);
    std::vector<double> noise;
    for (Eigen::Index r = 0; r < rows; ++r) {
      CAPTURE(r);
      const double primitive = data.inputs(r, 3 * n);
      REQUIRE(primitive == static_cast<double>(r % 5 + 1));
      const MotionPrimitive& motion = task->primitives[static_cast<std::size_t>(primitive) - 1];
      const State s = state_of(data, r, n);
      for (Eigen::Index j = 0; j < n; ++j) {
        // q − q0 = A sin θ, q̇ = A ω cos θ, q̈ = −A ω² sin θ.
        const double a = motion.amplitude(j), w = motion.frequency(j), offset = s.q(j) - motion.posture(j);
        CHECK(std::abs(offset) <= a + 1e-12);
        CHECK(std::pow(offset / a, 2) + std::pow(s.qd(j) / (a * w), 2) == doctest::Approx(1.0).epsilon(1e-12));
        CHECK(s.qdd(j) == doctest::Approx(-w * w * offset).epsilon(1e-12).scale(1e-9));
      }
      const auto p = static_cast<std::size_t>(primitive) - 1;
      q1_low[p] = std::min(q1_low[p], s.q(0));
      q1_high[p] = std::max(q1_high[p], s.q(0));
      const Vector residual = data.targets.row(r).transpose() - euler_lagrange_torques(task->arm, s.q, s.qd, s.qdd);
      noise.insert(noise.end(), residual.begin(), residual.end());
    }
    // Days cut along q1 are the primitives: their ranges of q1 are disjoint, in primitive order.
    for (std::size_t p = 0; p + 1 < 5; ++p) CHECK(q1_high[p] < q1_low[p + 1]);
    const Eigen::Map<const Vector> residuals(noise.data(), static_cast<Eigen::Index>(noise.size()));
    // n · 2000 draws: standard errors 0.0008 (mean) and 0.0006 (standard deviation) at most.
    CHECK(std::abs(residuals.mean()) < 0.004);
    CHECK(std::sqrt(residuals.squaredNorm() / static_cast<double>(residuals.size())) ==
          doctest::Approx(task->noise_std).epsilon(0.05));
  }
}

TEST_CASE("arm tasks: the test set is 200 noise-free states of each primitive, in primitive order, "
          "the same for every trial") {
  for (const ArmTask* task : arm_tasks()) {
    const Eigen::Index n = task->arm.joints();
    CAPTURE(n);
    const Data test = arm_task_test_set(*task);
    REQUIRE(test.size() == 1000);
    CHECK(test.inputs == arm_task_test_set(*task).inputs);
    for (Eigen::Index r = 0; r < test.size(); ++r) {
      CAPTURE(r);
      REQUIRE(test.inputs(r, 3 * n) == static_cast<double>(r / 200 + 1));
      const State s = state_of(test, r, n);
      const MotionPrimitive& motion = task->primitives[static_cast<std::size_t>(r / 200)];
      CHECK(((s.q - motion.posture).cwiseAbs() - motion.amplitude).maxCoeff() <= 1e-12);
      CHECK(test.targets.row(r).transpose() == inverse_dynamics(task->arm, s.q, s.qd, s.qdd));
      if (r % 97 == 0) check_torques(test.targets.row(r).transpose(), euler_lagrange_torques(task->arm, s.q, s.qd, s.qdd));
    }
  }
}
