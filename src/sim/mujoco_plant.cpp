#include "nhtrack/sim/mujoco_plant.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "nhtrack/core/error.hpp"

namespace nhtrack {
namespace {

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// stateless, so any thread may hit it; mujoco expects it not to return
[[noreturn]] void throw_mujoco_error(const char* msg) {
  throw std::runtime_error(std::string("MuJoCo error: ") + (msg ? msg : ""));
}

void install_error_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (mju_user_error == nullptr) mju_user_error = throw_mujoco_error;
  });
}

// serializes mj_loadXML (its parser/compiler keeps some process-wide state)
std::mutex& load_mutex() {
  static std::mutex m;
  return m;
}

// mujoco's messages span lines; keep ours on one line
std::string one_line(const char* text) {
  std::string out;
  bool pending_space = false;
  for (const char* c = text; *c != '\0'; ++c) {
    if (*c == '\n' || *c == '\r' || *c == '\t' || *c == ' ') {
      pending_space = !out.empty();
      continue;
    }
    if (pending_space) out.push_back(' ');
    pending_space = false;
    out.push_back(*c);
  }
  return out.empty() ? std::string("(no message)") : out;
}

std::string names_of(const mjModel* m, mjtObj type, int count) {
  std::string out;
  int listed = 0;
  for (int i = 0; i < count; ++i) {
    const char* n = mj_id2name(m, type, i);
    if (n == nullptr || *n == '\0') continue;
    if (listed++ > 0) out.append(", ");
    out.append(n);
  }
  if (listed == 0 || listed > 20) return {};
  return "; available: " + out;
}

int find_id(const mjModel* m, mjtObj type, int count, const std::string& name, const char* field,
            const char* kind, const std::string& path) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0)
    throw InvalidInput(
        field, name,
        "no " + std::string(kind) + " named '" + name + "' in " + path + names_of(m, type, count));
  return id;
}

bool in_subtree(const mjModel* m, int body, int root) {
  for (int b = body; b > 0; b = m->body_parentid[b])
    if (b == root) return true;
  return root == 0;
}

Eigen::Map<const RowMat3> mat3(const mjtNum* p) { return Eigen::Map<const RowMat3>(p); }
Eigen::Map<const Vec3> vec3(const mjtNum* p) { return Eigen::Map<const Vec3>(p); }

// zyx euler angles of a (w, x, y, z) quaternion
double yaw_of(const mjtNum* q) {
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}
double roll_of(const mjtNum* q) {
  return std::atan2(2.0 * (q[0] * q[1] + q[2] * q[3]), 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]));
}
double pitch_of(const mjtNum* q) {
  return std::asin(std::clamp(2.0 * (q[0] * q[2] - q[3] * q[1]), -1.0, 1.0));
}

struct WheelInfo {
  double i_axis = 0.0;  // about the hinge axis, incl. armature [kg m^2]
  double radius = 0.0;  // [m]
  Vec3 centre;          // geom centre in the chassis frame [m]
  Vec3 axis;            // hinge axis in the chassis frame (unit)
  double limit = 0.0;   // joint torque limit [N m]
  double ctrl_per_torque = 1.0;
  int dof = -1;
};

// m, d at qpos0 after mj_forward
WheelInfo inspect_wheel(const mjModel* m, const mjData* d, int chassis, int act, const char* field,
                        const std::string& act_name) {
  auto fail = [&](const std::string& rule) { throw InvalidInput(field, act_name, rule); };
  if (m->actuator_dyntype[act] != mjDYN_NONE || m->actuator_gaintype[act] != mjGAIN_FIXED ||
      m->actuator_biastype[act] != mjBIAS_NONE)
    fail("must be a plain torque actuator (<motor>: no dynamics, fixed gain, no bias)");
  if (m->actuator_trntype[act] != mjTRN_JOINT) fail("must drive a joint (transmission type joint)");
  const int j = m->actuator_trnid[2 * act];
  if (j < 0 || m->jnt_type[j] != mjJNT_HINGE) fail("must drive a hinge joint (the wheel axle)");
  const int b = m->jnt_bodyid[j];
  const char* body_name = mj_id2name(m, mjOBJ_BODY, b);
  std::string body = body_name ? body_name : "";
  if (body.empty()) body.append("#").append(std::to_string(b));
  if (b == chassis || !in_subtree(m, b, chassis))
    fail("its joint must move a wheel body inside the chassis subtree (body '" + body + "')");

  WheelInfo w;
  const double gain = m->actuator_gainprm[mjNGAIN * act];
  const double gear = m->actuator_gear[6 * act];
  if (gain * gear == 0.0 || !std::isfinite(gain * gear)) fail("needs a nonzero gear and gain");
  w.ctrl_per_torque = 1.0 / (gear * gain);
  double lim = std::numeric_limits<double>::infinity();
  if (m->actuator_ctrllimited[act])
    lim = std::min(lim, std::abs(gain) * std::min(std::abs(m->actuator_ctrlrange[2 * act]),
                                                  std::abs(m->actuator_ctrlrange[2 * act + 1])));
  if (m->actuator_forcelimited[act])
    lim = std::min(lim, std::min(std::abs(m->actuator_forcerange[2 * act]),
                                 std::abs(m->actuator_forcerange[2 * act + 1])));
  w.limit = std::abs(gear) * lim;

  const Eigen::Map<const RowMat3> rc = mat3(d->xmat + 9 * chassis);
  const Eigen::Map<const Vec3> p0 = vec3(d->xpos + 3 * chassis);
  const Vec3 axis_world = (mat3(d->xmat + 9 * b) * vec3(m->jnt_axis + 3 * j)).normalized();
  w.axis = rc.transpose() * axis_world;
  if (std::abs(w.axis.y()) < 0.9)
    fail("its hinge axis must be (close to) the y axis of the chassis body; body '" + body +
         "' turns about (" + format_number(w.axis.x()) + ", " + format_number(w.axis.y()) + ", " +
         format_number(w.axis.z()) + ") in the chassis frame");

  const Eigen::Map<const RowMat3> ri = mat3(d->ximat + 9 * b);
  const Eigen::Map<const Vec3> inertia = vec3(m->body_inertia + 3 * b);
  for (int k = 0; k < 3; ++k) {
    const double c = ri.col(k).dot(axis_world);
    w.i_axis += inertia(k) * c * c;
  }
  w.i_axis += m->dof_armature[m->jnt_dofadr[j]];
  w.dof = m->jnt_dofadr[j];

  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != b) continue;
    if (m->geom_type[g] != mjGEOM_CYLINDER && m->geom_type[g] != mjGEOM_SPHERE) continue;
    if (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0) continue;  // visual only
    w.radius = m->geom_size[3 * g];
    w.centre = rc.transpose() * (vec3(d->geom_xpos + 3 * g) - p0);
    break;
  }
  if (!(w.radius > 0.0))
    fail("its wheel body '" + body +
         "' has no cylinder or sphere collision geom to take the wheel radius from");
  return w;
}

}  // namespace

MujocoPlant::MujocoPlant(const std::string& xml_path, const MujocoNames& names) {
  install_error_handler();
  {
    std::lock_guard<std::mutex> lock(load_mutex());
    char err[1000] = "";
    model_ = mj_loadXML(xml_path.c_str(), nullptr, err, sizeof err);
    if (model_ == nullptr)
      throw InvalidInput("plant.model", xml_path,
                         "MuJoCo could not load the model: " + one_line(err));
  }
  try {
    mjModel* m = model_;
    data_ = mj_makeData(m);
    if (data_ == nullptr)
      throw InvalidInput("plant.model", xml_path, "MuJoCo could not allocate the model data");
    mjData* d = data_;

    chassis_ = find_id(m, mjOBJ_BODY, m->nbody, names.chassis_body, "plant.chassis_body", "body",
                       xml_path);
    const int jf = m->body_jntadr[chassis_];
    if (m->body_jntnum[chassis_] < 1 || jf < 0 || m->jnt_type[jf] != mjJNT_FREE)
      throw InvalidInput("plant.chassis_body", names.chassis_body,
                         "body '" + names.chassis_body + "' in " + xml_path +
                             " has no free joint; the chassis needs a <freejoint/> as its first "
                             "joint so the plant can place it and read its planar pose");
    qpos_adr_ = m->jnt_qposadr[jf];
    qvel_adr_ = m->jnt_dofadr[jf];

    act_[0] = find_id(m, mjOBJ_ACTUATOR, m->nu, names.right_actuator, "plant.right_actuator",
                      "actuator", xml_path);
    act_[1] = find_id(m, mjOBJ_ACTUATOR, m->nu, names.left_actuator, "plant.left_actuator",
                      "actuator", xml_path);
    if (act_[0] == act_[1])
      throw InvalidInput("plant.left_actuator", names.left_actuator,
                         "must name a different actuator than plant.right_actuator");

    mj_forward(m, d);  // qpos0
    const WheelInfo right =
        inspect_wheel(m, d, chassis_, act_[0], "plant.right_actuator", names.right_actuator);
    const WheelInfo left =
        inspect_wheel(m, d, chassis_, act_[1], "plant.left_actuator", names.left_actuator);
    if (right.dof == left.dof)
      throw InvalidInput("plant.left_actuator", names.left_actuator,
                         "drives the same joint as plant.right_actuator");
    if (std::abs(right.radius - left.radius) > 1e-9 * right.radius)
      throw InvalidInput("plant.left_actuator", names.left_actuator,
                         "its wheel radius " + format_number(left.radius) +
                             " differs from the right wheel's " + format_number(right.radius) +
                             "; the reduced model needs one radius");

    // yaw inertia about the chassis origin, in the chassis frame
    const Eigen::Map<const RowMat3> rc = mat3(d->xmat + 9 * chassis_);
    const Eigen::Map<const Vec3> p0 = vec3(d->xpos + 3 * chassis_);
    const Vec3 zc = rc.col(2);
    double i_z = 0.0;
    for (int b = 1; b < m->nbody; ++b) {
      if (!in_subtree(m, b, chassis_)) continue;
      const Eigen::Map<const RowMat3> ri = mat3(d->ximat + 9 * b);
      for (int k = 0; k < 3; ++k) {
        const double c = ri.col(k).dot(zc);
        i_z += m->body_inertia[3 * b + k] * c * c;
      }
      const Vec3 off = rc.transpose() * (vec3(d->xipos + 3 * b) - p0);
      i_z += m->body_mass[b] * (off.x() * off.x() + off.y() * off.y());
    }

    const double r = right.radius;
    const double half_track = 0.5 * (left.centre - right.centre).norm();
    const double i_axis = right.i_axis + left.i_axis;
    params_.total_mass_kg = m->body_subtreemass[chassis_];
    params_.mass_kg = params_.total_mass_kg + i_axis / (r * r);
    params_.yaw_inertia_kg_m2 = i_z + i_axis * half_track * half_track / (r * r);
    params_.wheel_radius_m = r;
    params_.half_track_m = half_track;
    params_.torque_limit_n_m = {right.limit, left.limit};

    const WheelInfo* wheels[2] = {&right, &left};
    for (int i = 0; i < 2; ++i) {
      const WheelInfo& w = *wheels[i];
      wheel_dof_[i] = w.dof;
      ctrl_per_torque_[i] = w.ctrl_per_torque;
      // rolling: v - w c_y - r a_y phidot = 0 at the contact point below the centre
      roll_rate_[i] = 1.0 / (r * w.axis.y());
      yaw_rate_[i] = -w.centre.y() / (r * w.axis.y());
    }

    const mjtNum* q = d->qpos + qpos_adr_ + 3;
    last_yaw_ = yaw_of(q);
    theta_ = last_yaw_;
    max_tilt_rad_ = std::max(std::abs(roll_of(q)), std::abs(pitch_of(q)));
  } catch (const InvalidInput&) {
    release();
    throw;
  } catch (const std::exception& e) {
    release();
    throw InvalidInput("plant.model", xml_path, std::string("MuJoCo failed: ") + e.what());
  }
}

MujocoPlant::~MujocoPlant() { release(); }

MujocoPlant::MujocoPlant(MujocoPlant&& other) noexcept { *this = std::move(other); }

MujocoPlant& MujocoPlant::operator=(MujocoPlant&& other) noexcept {
  if (this == &other) return *this;
  release();
  model_ = std::exchange(other.model_, nullptr);
  data_ = std::exchange(other.data_, nullptr);
  chassis_ = other.chassis_;
  qpos_adr_ = other.qpos_adr_;
  qvel_adr_ = other.qvel_adr_;
  for (int i = 0; i < 2; ++i) {
    act_[i] = other.act_[i];
    wheel_dof_[i] = other.wheel_dof_[i];
    ctrl_per_torque_[i] = other.ctrl_per_torque_[i];
    roll_rate_[i] = other.roll_rate_[i];
    yaw_rate_[i] = other.yaw_rate_[i];
  }
  params_ = other.params_;
  theta_ = other.theta_;
  last_yaw_ = other.last_yaw_;
  max_tilt_rad_ = other.max_tilt_rad_;
  broken_ = other.broken_;
  return *this;
}

void MujocoPlant::release() noexcept {
  // data before model
  if (data_ != nullptr) mj_deleteData(data_);
  if (model_ != nullptr) mj_deleteModel(model_);
  data_ = nullptr;
  model_ = nullptr;
}

void MujocoPlant::reset(double x_m, double y_m, double theta_rad, double v_m_per_s,
                        double w_rad_per_s) {
  const double in[5] = {x_m, y_m, theta_rad, v_m_per_s, w_rad_per_s};
  const char* fields[5] = {"plant.reset.x", "plant.reset.y", "plant.reset.theta", "plant.reset.v",
                           "plant.reset.w"};
  for (int i = 0; i < 5; ++i)
    if (!std::isfinite(in[i]))
      throw InvalidInput(fields[i], format_number(in[i]), "must be finite");

  const mjModel* m = model_;
  mjData* d = data_;
  mj_resetData(m, d);  // qpos0, zero qvel/ctrl/xfrc_applied, time 0, clears warnings
  mjtNum* q = d->qpos + qpos_adr_;
  q[0] = x_m;
  q[1] = y_m;
  q[2] = m->qpos0[qpos_adr_ + 2];
  q[3] = std::cos(0.5 * theta_rad);
  q[4] = 0.0;
  q[5] = 0.0;
  q[6] = std::sin(0.5 * theta_rad);
  mjtNum* u = d->qvel + qvel_adr_;
  u[0] = v_m_per_s * std::cos(theta_rad);  // world frame
  u[1] = v_m_per_s * std::sin(theta_rad);
  u[2] = 0.0;
  u[3] = 0.0;  // body frame; level, so body z = world z
  u[4] = 0.0;
  u[5] = w_rad_per_s;
  for (int i = 0; i < 2; ++i)
    d->qvel[wheel_dof_[i]] = roll_rate_[i] * v_m_per_s + yaw_rate_[i] * w_rad_per_s;
  mj_forward(m, d);

  theta_ = theta_rad;
  last_yaw_ = yaw_of(q + 3);
  max_tilt_rad_ = 0.0;
  broken_ = false;
}

double MujocoPlant::timestep_s() const { return model_->opt.timestep; }
void MujocoPlant::set_timestep_s(double dt) {
  if (!(std::isfinite(dt) && dt > 0.0))
    throw InvalidInput("plant.timestep_s", format_number(dt), "must be finite and > 0");
  model_->opt.timestep = dt;
}
double MujocoPlant::time_s() const { return data_->time; }

Vec2 MujocoPlant::wheel_angles() const {
  Vec2 out;
  for (int i = 0; i < 2; ++i) {
    const int jnt = model_->dof_jntid[wheel_dof_[i]];
    const double q = data_->qpos[model_->jnt_qposadr[jnt]];
    out(i) = roll_rate_[i] >= 0.0 ? q : -q;
  }
  return out;
}

void MujocoPlant::add_wheel_friction(double coulomb_n_m, double viscous_n_m_s) {
  if (!(std::isfinite(coulomb_n_m) && coulomb_n_m >= 0.0))
    throw InvalidInput("actuator.coulomb_friction_n_m", format_number(coulomb_n_m),
                       "must be finite and >= 0");
  if (!(std::isfinite(viscous_n_m_s) && viscous_n_m_s >= 0.0))
    throw InvalidInput("actuator.viscous_friction_n_m_s", format_number(viscous_n_m_s),
                       "must be finite and >= 0");
  for (int i = 0; i < 2; ++i) {
    model_->dof_frictionloss[wheel_dof_[i]] += coulomb_n_m;
    model_->dof_damping[wheel_dof_[i]] += viscous_n_m_s;
  }
}

void MujocoPlant::step(const WheelTorques& tau, const Vec2& tau_bar_d) {
  if (broken_)
    throw std::logic_error(
        "MujocoPlant::step: an earlier MuJoCo error left the state invalid; "
        "call reset() first");
  const mjModel* m = model_;
  mjData* d = data_;
  d->ctrl[act_[0]] = tau.right_n_m * ctrl_per_torque_[0];
  d->ctrl[act_[1]] = tau.left_n_m * ctrl_per_torque_[1];

  // heading = body x axis on the ground plane, from qpos (x* fields are one step stale)
  const mjtNum* q = d->qpos + qpos_adr_ + 3;
  double hx = 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]);
  double hy = 2.0 * (q[1] * q[2] + q[0] * q[3]);
  const double hn = std::hypot(hx, hy);
  if (hn > 0.0) {
    hx /= hn;
    hy /= hn;
  } else {
    hx = 1.0;
    hy = 0.0;
  }
  mjtNum* f = d->xfrc_applied + 6 * chassis_;  // world frame force, torque at the com
  f[0] = tau_bar_d(0) * hx;
  f[1] = tau_bar_d(0) * hy;
  f[2] = 0.0;
  f[3] = 0.0;
  f[4] = 0.0;
  f[5] = tau_bar_d(1);

  try {
    mj_step(m, d);
  } catch (const std::exception& e) {
    broken_ = true;
    throw std::runtime_error(std::string("MujocoPlant::step at t = ") + format_number(d->time) +
                             ": " + e.what());
  }
  update_attitude();
}

void MujocoPlant::update_attitude() noexcept {
  const mjtNum* q = data_->qpos + qpos_adr_ + 3;
  const double yaw = yaw_of(q);
  theta_ += wrap_angle(yaw - last_yaw_);
  last_yaw_ = yaw;
  max_tilt_rad_ = std::max({max_tilt_rad_, std::abs(roll_of(q)), std::abs(pitch_of(q))});
}

Pose MujocoPlant::pose() const {
  const mjtNum* q = data_->qpos + qpos_adr_;
  return {q[0], q[1], theta_};
}

Velocity MujocoPlant::velocity() const {
  const mjtNum* u = data_->qvel + qvel_adr_;
  mjtNum r[9];
  mju_quat2Mat(r, data_->qpos + qpos_adr_ + 3);              // body -> world, row-major
  const double v = r[0] * u[0] + r[3] * u[1] + r[6] * u[2];  // body x . world velocity
  const double w = r[6] * u[3] + r[7] * u[4] + r[8] * u[5];  // world z of the local rate
  return {v, w};
}

double MujocoPlant::height_m() const { return data_->qpos[qpos_adr_ + 2]; }

bool MujocoPlant::diverged() const {
  return data_->warning[mjWARN_BADQPOS].number > 0 || data_->warning[mjWARN_BADQVEL].number > 0 ||
         data_->warning[mjWARN_BADQACC].number > 0 || data_->warning[mjWARN_BADCTRL].number > 0;
}

}  // namespace nhtrack
