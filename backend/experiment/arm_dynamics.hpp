#pragma once
/// The planar arms of the built-in tasks arm2 and arm3 (tasks.hpp): an n-link arm's inverse dynamics,
/// its motion primitives, and the rows a task draws from them.
///
/// The arm moves in a vertical plane: joint 1 at the origin, every joint revolute about the plane's
/// normal, q_i the angle of link i relative to link i−1 (link 1 relative to the horizontal +x axis),
/// so link i points along φ_i = q_1 + … + q_i; gravity g pulls along −y. Its inverse dynamics is
///   τ = M(q) q̈ + C(q, q̇) q̇ + g(q),
/// computed by the recursive Newton–Euler algorithm (a forward pass of the links' accelerations, a
/// backward pass of the forces and moments between them), which is this equation without forming M or C.
///
/// A motion primitive moves each joint j sinusoidally around a posture:
///   q_j = q0_j + A_j sin θ_j,  q̇_j = A_j ω_j cos θ_j,  q̈_j = −A_j ω_j² sin θ_j,  θ_j = ω_j t + φ_j.
/// A row is one state of it, its joints' phases θ_j drawn independently and uniformly on [0, 2π) (the
/// states of many repetitions with random phase offsets).
#include <cstdint>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace wsmoe {

/// One rigid link: its joint is at its start, the next joint at distance `length` along it.
struct ArmLink {
  double mass = 0.0;     ///< kg
  double length = 0.0;   ///< m
  double com = 0.0;      ///< distance of its centre of mass from its joint, along the link, m
  double inertia = 0.0;  ///< moment of inertia about its centre of mass (about the plane's normal), kg m²
};

struct PlanarArm {
  std::vector<ArmLink> links;
  double gravity = 9.81;  ///< m/s², along −y

  [[nodiscard]] Eigen::Index joints() const { return static_cast<Eigen::Index>(links.size()); }
};

/// The joint torques τ (N m) that give the arm the accelerations `qdd` at the state (q, qd): rad, rad/s, rad/s².
Vector inverse_dynamics(const PlanarArm& arm, const Eigen::Ref<const Vector>& q, const Eigen::Ref<const Vector>& qd,
                        const Eigen::Ref<const Vector>& qdd);

/// One motion primitive, per joint: posture q0 (rad), amplitude A (rad), angular frequency ω (rad/s).
struct MotionPrimitive {
  Vector posture;
  Vector amplitude;
  Vector frequency;
};

/// A task of an arm: its primitives are its days. Inputs q1..qn, qd1..qdn, qdd1..qddn, then the
/// primitive's number 1..P (the day column); outputs tau1..taun.
struct ArmTask {
  PlanarArm arm;
  std::vector<MotionPrimitive> primitives;
  double noise_std = 0.0;          ///< of the Gaussian noise added to each training torque, N m
  int test_rows_per_primitive = 0;
};

/// The name of the input column holding a row's primitive (1..P), the arm tasks' day column.
inline constexpr char kPrimitiveColumn[] = "primitive";

/// 2 links (arm2) and 3 links (arm3), 5 primitives each; their constants are in datasets/README.md.
const ArmTask& two_link_arm_task();
const ArmTask& three_link_arm_task();

/// "q1".."qn", "qd1".., "qdd1".., then kPrimitiveColumn.
std::vector<std::string> arm_input_names(const ArmTask& task);
/// "tau1".."taun".
std::vector<std::string> arm_output_names(const ArmTask& task);

/// `n` rows drawn from Rng(seed), row r from primitive (r mod P) + 1, so every primitive has n/P rows
/// (the first n mod P one more) and a row does not depend on n: per row its joints' phases, then its
/// torques' noise.
Data arm_task_points(const ArmTask& task, Eigen::Index n, std::uint64_t seed);
/// The noise-free test set, the same for every trial: test_rows_per_primitive rows of each primitive
/// from a fixed seed, primitive 1's first.
Data arm_task_test_set(const ArmTask& task);

}  // namespace wsmoe
