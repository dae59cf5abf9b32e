// MuJoCo plant: a differential-drive robot simulated by MuJoCo 2.2.2 from an MJCF file, behind
// the same planar interface as the reduced model (model/robot.hpp). Notes on the model and the
// API facts used here are in docs/mujoco_notes.md; the shipped model is models/diffdrive.xml.
//
// Frames and signs
//   The chassis body has a free joint. Its frame origin is the axle midpoint, x forward, y left,
//   z up. pose() = (x, y) of that origin in the world and theta, the yaw of the body x axis about
//   world z, unwrapped continuously (no 2 pi jumps). velocity() = (v, w): v [m/s] the body-frame
//   x component of the origin's velocity, w [rad/s] the world-z component of the chassis angular
//   velocity (> 0 counter-clockwise).
//
// Inputs of step()
//   tau = (tau_r, tau_l) [N m] is the torque on each wheel joint. It is written to d->ctrl as
//   tau / (gear * gain), which is tau itself for the usual motor with gear 1; MuJoCo clamps ctrl
//   to ctrlrange and the actuator force to forcerange on its own (d->ctrl is not changed).
//   tau_bar_d = (F [N], T [N m]) is a generalized disturbance on the chassis: F along the
//   heading h = body x axis projected to the ground plane and normalized, T about world z. Both
//   go into xfrc_applied of the chassis (world frame, applied at the body's centre of mass).
//
// Reduced-model parameters (effective_params(), computed once at load, at qpos0)
//   With rolling wheels, phidot_r,l = (v +- R w)/r relative to the chassis, the kinetic energy
//   gives (CoM on the axle)
//     M_eff v' = (tau_r + tau_l)/r,      M_eff = m + sum_wheels I_axis / r^2,
//     I_eff w' = R (tau_r - tau_l)/r,    I_eff = I_z + sum_wheels I_axis R^2 / r^2,
//   m = total mass of the chassis subtree, I_z = its yaw inertia about the chassis origin (each
//   body's rotated inertia plus m_b times its squared horizontal CoM offset), I_axis = a driven
//   wheel's inertia about its hinge axis plus the joint's armature. r is size[0] of the cylinder
//   (or sphere) collision geom of each driven wheel body (the two must agree), R half the
//   distance between the two wheel centres (the geom centres).
//
// Errors and threads
//   Load problems throw InvalidInput (fields "plant.model", "plant.chassis_body",
//   "plant.right_actuator", "plant.left_actuator"). The first construction installs, once per
//   process (std::call_once), an mju_user_error handler that throws std::runtime_error instead of
//   MuJoCo's default, which prints, waits for Enter and exits. The handler is stateless (it only
//   throws the message), so it is safe from any thread. It is installed only if mju_user_error
//   is still unset; an application's own handler is left alone, and nothing is restored on
//   destruction. The MJCF compiler reports its errors through MuJoCo's thread-local handler and
//   the error buffer of mj_loadXML, which is what the InvalidInput carries. Loading is
//   serialized by a process-wide mutex; after that, each plant owns its mjModel and mjData, so
//   separate plants can be stepped from separate threads. mju_user_warning is not touched.
//   If mj_step raises a MuJoCo error, step() throws std::runtime_error and the plant refuses to
//   step (std::logic_error) until reset().
#pragma once

#include <string>

#include "nhtrack/core/types.hpp"
#include "nhtrack/model/robot.hpp"

struct mjModel_;
struct mjData_;

namespace nhtrack {

struct MujocoNames {
  std::string chassis_body = "chassis";
  std::string right_actuator = "right_motor";
  std::string left_actuator = "left_motor";
};

// Reduced-model parameters computed from the loaded model (see the header comment).
struct MujocoEffectiveParams {
  double mass_kg = 0.0;            // M_eff = total mass + sum over driven wheels I_axis / r^2
  double yaw_inertia_kg_m2 = 0.0;  // I_eff about the chassis origin, incl. I_axis R^2 / r^2
  double total_mass_kg = 0.0;      // plain total mass of the chassis subtree
  double wheel_radius_m = 0.0;     // r, from the wheel collision geoms
  double half_track_m = 0.0;       // R, half the distance between the wheel centres
  // Largest symmetric joint torque [N m] each actuator can apply: |gear| times the smaller of
  // |gain| min(|ctrlrange|) (if ctrllimited) and min(|forcerange|) (if forcelimited); +inf if
  // neither is limited.
  WheelTorques torque_limit_n_m;
};

// Owns an mjModel and its mjData. Movable, not copyable; a moved-from plant may only be
// destroyed or assigned to.
class MujocoPlant {
 public:
  // Loads an MJCF file; the state is the model's qpos0 (after mj_forward), time 0.
  // Throws InvalidInput:
  //   field "plant.model", value = path, rule "MuJoCo could not load the model: <MuJoCo's text>"
  //     (also for wheel geometry this plant cannot use);
  //   field "plant.chassis_body" / "plant.right_actuator" / "plant.left_actuator", value = the
  //     name, rule "no body named '<name>' in <path>" (resp. "no actuator named ..."), followed by
  //     "; available: a, b, ..." when the model has at most 20 named objects of that kind;
  //   field "plant.chassis_body" when the body has no free joint; field "plant.*_actuator" (value
  //     = the actuator name) when an actuator is not a plain torque actuator, does not drive a
  //     hinge joint of a body in the chassis subtree with its axis within ~25 deg of the body y
  //     axis, its wheel body has no cylinder or sphere collision geom, the two wheel radii
  //     differ, or both names give the same actuator.
  explicit MujocoPlant(const std::string& xml_path, const MujocoNames& names = {});
  ~MujocoPlant();
  MujocoPlant(MujocoPlant&& other) noexcept;
  MujocoPlant& operator=(MujocoPlant&& other) noexcept;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  // Sets the state: chassis origin at (x, y) with heading theta [rad] (any real; pose().theta
  // returns it exactly), at the model's initial height (qpos0 z) and level; body-frame forward
  // speed v [m/s] and yaw rate w [rad/s]; wheel joint rates consistent with rolling,
  // phidot = (v - w c_y) / (r a_y) for a wheel centred at c with hinge axis a (chassis frame),
  // i.e. (v +- R w)/r for the shipped model; all other positions at qpos0, all other velocities,
  // controls and applied forces zero; time 0; then mj_forward.
  void reset(double x_m, double y_m, double theta_rad, double v_m_per_s, double w_rad_per_s);

  double timestep_s() const;  // m->opt.timestep
  void set_timestep_s(double dt);  // overrides m->opt.timestep (> 0)
  double time_s() const;      // d->time

  // One mj_step with the wheel torques tau and the disturbance tau_bar_d = (F [N], T [N m])
  // (see the header comment), then updates the unwrapped heading and the tilt maximum.
  void step(const WheelTorques& tau, const Vec2& tau_bar_d);

  // Hinge angles [rad] of the driven wheels (right, left), signed so that forward rolling is
  // positive (qpos of the hinge times the sign of its axis' chassis y component), as an
  // encoder on the wheel reads them: slip shows up here.
  Vec2 wheel_angles() const;
  // Adds wheel-joint friction with MuJoCo's own mechanisms: frictionloss += coulomb_n_m
  // (dry friction with stiction, a soft constraint) and damping += viscous_n_m_s on each
  // driven wheel's dof. Throws InvalidInput for negative or non-finite values.
  void add_wheel_friction(double coulomb_n_m, double viscous_n_m_s);

  Pose pose() const;          // from qpos; theta continuous
  Velocity velocity() const;  // from qvel: (body-frame forward speed, world-z yaw rate)
  MujocoEffectiveParams effective_params() const { return params_; }

  // Diagnostics: max(|roll|, |pitch|) [rad] of the chassis seen since reset() (or load), and the
  // current height [m] of the chassis origin.
  double max_tilt_rad() const { return max_tilt_rad_; }
  double height_m() const;
  // True when MuJoCo flagged a bad (NaN, Inf or huge) qpos, qvel or qacc since reset(). MuJoCo
  // then resets its state to qpos0 by itself, so the trajectory is no longer meaningful.
  bool diverged() const;

 private:
  void release() noexcept;
  void update_attitude() noexcept;

  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  int chassis_ = -1;       // body id
  int qpos_adr_ = -1;      // free joint qpos address (x y z qw qx qy qz)
  int qvel_adr_ = -1;      // free joint dof address (world lin, local ang)
  int act_[2] = {-1, -1};  // actuator ids (right, left)
  int wheel_dof_[2] = {-1, -1};
  double ctrl_per_torque_[2] = {1.0, 1.0};  // 1 / (gear * gain)
  double roll_rate_[2] = {0.0, 0.0};        // phidot = roll_rate_ v + yaw_rate_ w
  double yaw_rate_[2] = {0.0, 0.0};
  MujocoEffectiveParams params_{};
  double theta_ = 0.0;     // unwrapped heading
  double last_yaw_ = 0.0;  // yaw in (-pi, pi] at the last update
  double max_tilt_rad_ = 0.0;
  bool broken_ = false;  // a MuJoCo error interrupted mj_step
};

}  // namespace nhtrack
