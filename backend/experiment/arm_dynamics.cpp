#include "experiment/arm_dynamics.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include "core/rng.hpp"

namespace wsmoe {
namespace {

using Vector2 = Eigen::Vector2d;

/// The z component of the planar cross product a × b.
double cross(const Vector2& a, const Vector2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// The seed of the arm tasks' test sets (any fixed value; the trials draw from seed, seed + 1, …).
constexpr std::uint64_t kTestSetSeed = 0xa3a5'7e57'5e7dULL;
constexpr double kTorqueNoiseStd = 0.05;  // N m
constexpr int kTestRowsPerPrimitive = 200;

/// Fills row `row` of `data` with a state of primitive `p` (0-based) drawn from `rng` (its joints'
/// phases in joint order), the primitive's number p + 1, and the noise-free torques of that state.
void draw_state(const ArmTask& task, std::size_t p, Rng& rng, Data& data, Eigen::Index row) {
  const MotionPrimitive& primitive = task.primitives[p];
  const Eigen::Index n = task.arm.joints();
  Vector q(n), qd(n), qdd(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double phase = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const double a = primitive.amplitude(j), w = primitive.frequency(j);
    q(j) = primitive.posture(j) + a * std::sin(phase);
    qd(j) = a * w * std::cos(phase);
    qdd(j) = -a * w * w * std::sin(phase);
  }
  data.inputs.row(row) << q.transpose(), qd.transpose(), qdd.transpose(), static_cast<double>(p + 1);
  data.targets.row(row) = inverse_dynamics(task.arm, q, qd, qdd).transpose();
}

Data empty_rows(const ArmTask& task, Eigen::Index rows) {
  const Eigen::Index n = task.arm.joints();
  return {Matrix(rows, 3 * n + 1), Matrix(rows, n)};
}

/// The 5 primitives of arm3, per joint; arm2's are their first two joints. Joint 1's postures are
/// 0.6 rad apart with amplitude 0.25 rad, so the primitives' ranges of q1 do not overlap: days cut
/// along q1 are the primitives.
struct PrimitiveRow {
  std::array<double, 3> posture, amplitude, frequency;
};
constexpr std::array<PrimitiveRow, 5> kPrimitives{{
    {{-0.8, 1.4, -0.6}, {0.25, 0.4, 0.5}, {2.0, 3.0, 4.0}},
    {{-0.2, 0.6, 0.9}, {0.25, 0.5, 0.4}, {2.5, 2.0, 3.0}},
    {{0.4, -0.3, 0.3}, {0.25, 0.4, 0.6}, {3.0, 4.0, 2.0}},
    {{1.0, 0.9, -1.1}, {0.25, 0.3, 0.5}, {1.5, 3.5, 2.5}},
    {{1.6, -1.0, 0.5}, {0.25, 0.45, 0.4}, {2.0, 2.5, 3.5}},
}};

/// kPrimitives for the first `joints` joints.
std::vector<MotionPrimitive> primitives_of(Eigen::Index joints) {
  std::vector<MotionPrimitive> primitives;
  const auto head = [joints](const std::array<double, 3>& values) {
    return Vector(Eigen::Map<const Vector>(values.data(), 3).head(joints));
  };
  for (const PrimitiveRow& row : kPrimitives)
    primitives.push_back({head(row.posture), head(row.amplitude), head(row.frequency)});
  return primitives;
}

}  // namespace

Vector inverse_dynamics(const PlanarArm& arm, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& qd,
                        const Eigen::Ref<const Vector>& qdd) {
  const std::size_t n = arm.links.size();
  // Forward pass: each link's direction, angular acceleration and the linear acceleration of its centre
  // of mass. Gravity enters as an upward acceleration g of the base.
  std::vector<Vector2> direction(n), com_acceleration(n);
  std::vector<double> angular_acceleration(n);
  Vector2 joint_acceleration(0.0, arm.gravity);
  double angle = 0.0, omega = 0.0, alpha = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto joint = static_cast<Eigen::Index>(i);
    angle += q(joint);
    omega += qd(joint);
    alpha += qdd(joint);
    const Vector2 along(std::cos(angle), std::sin(angle));
    const Vector2 normal(-along.y(), along.x());
    const Vector2 per_metre = alpha * normal - omega * omega * along;  // a point's acceleration per metre from the joint
    direction[i] = along;
    angular_acceleration[i] = alpha;
    com_acceleration[i] = joint_acceleration + arm.links[i].com * per_metre;
    joint_acceleration += arm.links[i].length * per_metre;
  }
  // Backward pass: the force f and moment τ link i−1 exerts on link i at joint i, from those link i
  // exerts on link i+1: f_i = f_{i+1} + m_i a_ci, τ_i = τ_{i+1} + I_i α_i + (c_i e_i) × m_i a_ci + (l_i e_i) × f_{i+1}.
  Vector tau(static_cast<Eigen::Index>(n));
  Vector2 force = Vector2::Zero();
  double moment = 0.0;
  for (std::size_t i = n; i-- > 0;) {
    const ArmLink& link = arm.links[i];
    const Vector2 inertial_force = link.mass * com_acceleration[i];
    moment += link.inertia * angular_acceleration[i] + cross(link.com * direction[i], inertial_force) +
              cross(link.length * direction[i], force);
    force += inertial_force;
    tau(static_cast<Eigen::Index>(i)) = moment;
  }
  return tau;
}

const ArmTask& two_link_arm_task() {
  static const ArmTask task{
      .arm = {.links = {{.mass = 2.0, .length = 0.4, .com = 0.18, .inertia = 0.03},
                        {.mass = 1.0, .length = 0.3, .com = 0.12, .inertia = 0.01}}},
      .primitives = primitives_of(2),
      .noise_std = kTorqueNoiseStd,
      .test_rows_per_primitive = kTestRowsPerPrimitive};
  return task;
}

const ArmTask& three_link_arm_task() {
  static const ArmTask task{
      .arm = {.links = {{.mass = 2.0, .length = 0.4, .com = 0.18, .inertia = 0.03},
                        {.mass = 1.2, .length = 0.3, .com = 0.13, .inertia = 0.012},
                        {.mass = 0.6, .length = 0.2, .com = 0.08, .inertia = 0.003}}},
      .primitives = primitives_of(3),
      .noise_std = kTorqueNoiseStd,
      .test_rows_per_primitive = kTestRowsPerPrimitive};
  return task;
}

std::vector<std::string> arm_input_names(const ArmTask& task) {
  std::vector<std::string> names;
  for (const char* quantity : {"q", "qd", "qdd"})
    for (Eigen::Index j = 1; j <= task.arm.joints(); ++j) names.push_back(quantity + std::to_string(j));
  names.emplace_back(kPrimitiveColumn);
  return names;
}

std::vector<std::string> arm_output_names(const ArmTask& task) {
  std::vector<std::string> names;
  for (Eigen::Index j = 1; j <= task.arm.joints(); ++j) names.push_back("tau" + std::to_string(j));
  return names;
}

Data arm_task_points(const ArmTask& task, Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Data data = empty_rows(task, n);
  for (Eigen::Index r = 0; r < n; ++r) {
    draw_state(task, static_cast<std::size_t>(r) % task.primitives.size(), rng, data, r);
    for (Eigen::Index j = 0; j < data.output_dim(); ++j) data.targets(r, j) += task.noise_std * rng.normal();
  }
  return data;
}

Data arm_task_test_set(const ArmTask& task) {
  Rng rng(kTestSetSeed);
  const Eigen::Index per_primitive = task.test_rows_per_primitive;
  Data data = empty_rows(task, per_primitive * static_cast<Eigen::Index>(task.primitives.size()));
  for (std::size_t p = 0; p < task.primitives.size(); ++p)
    for (Eigen::Index r = 0; r < per_primitive; ++r)
      draw_state(task, p, rng, data, static_cast<Eigen::Index>(p) * per_primitive + r);
  return data;
}

}  // namespace wsmoe
