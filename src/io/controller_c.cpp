// The C API of nhtrack::Controller, Odometry and PoseFilter (include/nhtrack/controller.h): a
// handle around each C++ object; every exception stops here and becomes a status and a message.
#include "nhtrack/controller.h"

#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>

#include "nhtrack/control/odometry.hpp"
#include "nhtrack/control/pose_filter.hpp"
#include "nhtrack/controller.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"

struct nhtrack_controller {
  explicit nhtrack_controller(const nhtrack::Scenario& sc) : c(sc) {}
  nhtrack::Controller c;
  nhtrack::ControllerOutput out;  // caller-independent output storage (update allocates nothing)
  std::string error;
};

struct nhtrack_odometry {
  nhtrack::Odometry odo;
  double t_last_s = 0.0;  // the last accepted reading's time
  std::string error;
};

struct nhtrack_pose_filter {
  nhtrack::PoseFilter filter;
  std::string error;
};

namespace {

void copy_message(const std::string& s, char* msg, std::size_t size) {
  if (!msg || size == 0) return;
  const std::size_t n = std::min(s.size(), size - 1);
  std::memcpy(msg, s.data(), n);
  msg[n] = '\0';
}

// *out = make() (a new handle); InvalidInput and the rest become a status and msg
template <class H, class F>
nhtrack_status create(F&& make, H** out, char* msg, std::size_t size) {
  if (out) *out = nullptr;
  copy_message("", msg, size);
  if (!out) {
    copy_message("out: (null): must point to a handle", msg, size);
    return NHTRACK_INVALID_INPUT;
  }
  try {
    *out = make();
    return NHTRACK_OK;
  } catch (const nhtrack::InvalidInput& e) {
    copy_message(e.what(), msg, size);
    return NHTRACK_INVALID_INPUT;
  } catch (const std::bad_alloc&) {
    copy_message("out of memory", msg, size);
  } catch (const std::exception& e) {
    copy_message(std::string("internal error: ") + e.what(), msg, size);
  } catch (...) {
    copy_message("internal error: unknown exception", msg, size);
  }
  return NHTRACK_INTERNAL_ERROR;
}

template <class H>
nhtrack_status bad_argument(const H* c, const char* what,
                            nhtrack_status status = NHTRACK_INVALID_INPUT) {
  try {
    if (c) const_cast<H*>(c)->error = what;
  } catch (...) {  // out of memory for the message: the status still says it
  }
  return status;
}

// f() with every exception stopped here: InvalidInput -> its status, anything else internal
template <class H, class F>
nhtrack_status guarded(H* c, F&& f) {
  try {
    return f();
  } catch (const nhtrack::InvalidInput& e) {
    try {
      c->error = e.what();
    } catch (...) {
    }
    return NHTRACK_INVALID_INPUT;
  } catch (const std::exception& e) {
    try {
      c->error = std::string("internal error: ") + e.what();
    } catch (...) {
    }
  } catch (...) {
  }
  return NHTRACK_INTERNAL_ERROR;
}

// ---- the odometry's helpers ----

bool is_finite(double x) { return std::isfinite(x); }

// the step's fields; out->... from the C++ step
void copy_step(const nhtrack::OdometryStep& s, nhtrack_odometry_step* out) {
  out->dcounts_right = s.dcounts_right;
  out->dcounts_left = s.dcounts_left;
  out->dphi_right_rad = s.dphi_right_rad;
  out->dphi_left_rad = s.dphi_left_rad;
  out->ds_m = s.ds_m;
  out->dtheta_rad = s.dtheta_rad;
  out->x_m = s.pose.x;
  out->y_m = s.pose.y;
  out->theta_rad = s.pose.theta;
  out->v_m_per_s = s.velocity.v;
  out->w_rad_per_s = s.velocity.w;
}

// a reading's time: finite and after the last one's (the message only on the failure path)
bool time_ok(nhtrack_odometry* o, double t_s) {
  if (is_finite(t_s) && t_s > o->t_last_s) return true;
  guarded(o, [&] {
    o->error = "t_s: " + nhtrack::format_number(t_s) + ": must be finite and after the last reading's " +
               nhtrack::format_number(o->t_last_s) + " s (nothing changed)";
    return NHTRACK_INVALID_MEASUREMENT;
  });
  return false;
}

// one period of o through `step` (update or update_angles): status, the step, the time
template <class F>
nhtrack_status odometry_period(nhtrack_odometry* o, double t_s, nhtrack_odometry_step* out,
                               F&& step) {
  if (!o) return NHTRACK_INVALID_INPUT;
  if (!out) return bad_argument(o, "step: (null): must point to a struct");
  if (!time_ok(o, t_s)) return NHTRACK_INVALID_MEASUREMENT;
  nhtrack::OdometryStep s;
  if (step(t_s - o->t_last_s, s) != nhtrack::Status::kOk)
    return bad_argument(o, "odometry.counts_per_rev: 0: the encoders give angles (nhtrack_odometry_update_angles)",
                        NHTRACK_INVALID_MEASUREMENT);
  o->t_last_s = t_s;
  copy_step(s, out);
  if (!o->error.empty()) o->error.clear();
  return NHTRACK_OK;
}

}  // namespace

extern "C" {

nhtrack_status nhtrack_controller_create_from_file(const char* path, nhtrack_controller** out,
                                                   char* msg, size_t msg_size) {
  if (!path) {
    copy_message("path: (null): must be a scenario file", msg, msg_size);
    if (out) *out = nullptr;
    return NHTRACK_INVALID_INPUT;
  }
  return create([&] { return new nhtrack_controller(nhtrack::load_scenario_file(path)); }, out, msg,
                msg_size);
}

nhtrack_status nhtrack_controller_create_from_yaml(const char* yaml, const char* source,
                                                   nhtrack_controller** out, char* msg,
                                                   size_t msg_size) {
  if (!yaml) {
    copy_message("yaml: (null): must be the text of a scenario", msg, msg_size);
    if (out) *out = nullptr;
    return NHTRACK_INVALID_INPUT;
  }
  const std::string src = source ? source : "(text)";
  return create([&] { return new nhtrack_controller(nhtrack::load_scenario_text(yaml, src, {})); },
                out, msg, msg_size);
}

void nhtrack_controller_destroy(nhtrack_controller* c) { delete c; }

nhtrack_status nhtrack_controller_update(nhtrack_controller* c, const nhtrack_measurement* m,
                                         nhtrack_command* out) {
  if (!c) return NHTRACK_INVALID_INPUT;
  if (!m || !out) return bad_argument(c, "measurement, command: (null): must point to structs");
  const nhtrack::Status st =
      c->c.update({m->t_s, {m->x_m, m->y_m, m->theta_rad}, {m->v_m_per_s, m->w_rad_per_s}}, c->out);
  out->right_n_m = c->out.wheels.right_n_m;
  out->left_n_m = c->out.wheels.left_n_m;
  out->saturated = c->out.saturated ? 1 : 0;
  if (st != nhtrack::Status::kOk) {
    out->x_e_m = out->y_e_m = out->theta_e_rad = 0.0;
    // the message is built only on the failure path (update itself allocates nothing)
    const nhtrack_status bad = guarded(c, [&] {
      c->error = "measurement: t_s = " + nhtrack::format_number(m->t_s) +
                 ": must be finite, with t_s after the last update's " +
                 nhtrack::format_number(c->c.state().t_last_s) +
                 " s (the command is zero torque; the state is unchanged)";
      return NHTRACK_INVALID_MEASUREMENT;
    });
    return bad == NHTRACK_INTERNAL_ERROR ? NHTRACK_INVALID_MEASUREMENT : bad;
  }
  out->x_e_m = c->out.believed_error.x_e;
  out->y_e_m = c->out.believed_error.y_e;
  out->theta_e_rad = c->out.believed_error.theta_e;
  if (!c->error.empty()) c->error.clear();
  return NHTRACK_OK;
}

nhtrack_status nhtrack_controller_get_estimates(const nhtrack_controller* c, nhtrack_estimates* out) {
  if (!c) return NHTRACK_INVALID_INPUT;
  if (!out) return bad_argument(c, "estimates: (null): must point to a struct");
  for (int i = 0; i < 4; ++i) {
    out->theta_hat[i] = c->c.state().theta_hat(i);
    out->tau_m_hat[i] = c->c.state().tau_m_hat(i);
  }
  return NHTRACK_OK;
}

nhtrack_status nhtrack_controller_set_estimates(nhtrack_controller* c, const nhtrack_estimates* e) {
  if (!c) return NHTRACK_INVALID_INPUT;
  if (!e) return bad_argument(c, "estimates: (null): must point to a struct");
  return guarded(c, [&] {
    nhtrack::ControllerState s;  // a new run: its next update is a first one
    for (int i = 0; i < 4; ++i) {
      s.theta_hat(i) = e->theta_hat[i];
      s.tau_m_hat(i) = e->tau_m_hat[i];
    }
    c->c.set_state(s);
    c->error.clear();
    return NHTRACK_OK;
  });
}

size_t nhtrack_controller_state_text(const nhtrack_controller* c, char* buf, size_t size) {
  if (!c) return 0;
  try {
    const std::string s = nhtrack::format_controller_state(c->c.state());
    copy_message(s, buf, size);
    return s.size();
  } catch (...) {
    copy_message("", buf, size);
    return 0;
  }
}

nhtrack_status nhtrack_controller_set_state_text(nhtrack_controller* c, const char* text) {
  if (!c) return NHTRACK_INVALID_INPUT;
  if (!text) return bad_argument(c, "text: (null): must be a state's text");
  return guarded(c, [&] {
    c->c.set_state(nhtrack::parse_controller_state(text, "state"));
    c->error.clear();
    return NHTRACK_OK;
  });
}

const char* nhtrack_controller_last_error(const nhtrack_controller* c) {
  return c ? c->error.c_str() : "controller: (null): no handle";
}

// ---- odometry ----

nhtrack_status nhtrack_odometry_create(double wheel_radius_right_m, double wheel_radius_left_m,
                                       double half_track_m, int64_t counts_per_rev,
                                       int counter_bits, nhtrack_odometry** out, char* msg,
                                       size_t msg_size) {
  const nhtrack::OdometryParams p{wheel_radius_right_m, wheel_radius_left_m, half_track_m,
                                  counts_per_rev, counter_bits};
  return create([&] { return new nhtrack_odometry{nhtrack::Odometry(p), 0.0, {}}; }, out, msg,
                msg_size);
}

void nhtrack_odometry_destroy(nhtrack_odometry* o) { delete o; }

nhtrack_status nhtrack_odometry_reset(nhtrack_odometry* o, double t_s, double x_m, double y_m,
                                      double theta_rad, int64_t right_count, int64_t left_count) {
  if (!o) return NHTRACK_INVALID_INPUT;
  if (!(is_finite(t_s) && is_finite(x_m) && is_finite(y_m) && is_finite(theta_rad)))
    return guarded(o, [&] {
      o->error = "reset: [" + nhtrack::format_number(t_s) + ", " + nhtrack::format_number(x_m) + ", " +
                 nhtrack::format_number(y_m) + ", " + nhtrack::format_number(theta_rad) +
                 "]: t_s and the pose must be finite";
      return NHTRACK_INVALID_INPUT;
    });
  o->odo.reset({x_m, y_m, theta_rad}, right_count, left_count);
  o->t_last_s = t_s;
  o->error.clear();
  return NHTRACK_OK;
}

nhtrack_status nhtrack_odometry_update(nhtrack_odometry* o, double t_s, int64_t right_count,
                                       int64_t left_count, nhtrack_odometry_step* out) {
  return odometry_period(o, t_s, out, [&](double dt, nhtrack::OdometryStep& s) {
    return o->odo.update(right_count, left_count, dt, s);
  });
}

nhtrack_status nhtrack_odometry_update_angles(nhtrack_odometry* o, double t_s,
                                              double dphi_right_rad, double dphi_left_rad,
                                              nhtrack_odometry_step* out) {
  if (o && !(is_finite(dphi_right_rad) && is_finite(dphi_left_rad)))
    return bad_argument(o, "dphi: (not finite): the wheel angle increments must be finite (nothing changed)",
                        NHTRACK_INVALID_MEASUREMENT);
  return odometry_period(o, t_s, out, [&](double dt, nhtrack::OdometryStep& s) {
    return o->odo.update_angles(dphi_right_rad, dphi_left_rad, dt, s);
  });
}

const char* nhtrack_odometry_last_error(const nhtrack_odometry* o) {
  return o ? o->error.c_str() : "odometry: (null): no handle";
}

// ---- the pose filter ----

nhtrack_status nhtrack_pose_filter_create(double wheel_radius_right_m, double wheel_radius_left_m,
                                          double half_track_m, double quantisation_sd_rad,
                                          double wheel_increment_relative_sd, double x_m,
                                          double y_m, double theta_rad, size_t history,
                                          nhtrack_pose_filter** out, char* msg, size_t msg_size) {
  return create(
      [&] {
        auto f = std::make_unique<nhtrack_pose_filter>();  // 64 entries: on the heap, not the stack
        f->filter.set_geometry(wheel_radius_right_m, wheel_radius_left_m, half_track_m,
                               quantisation_sd_rad, wheel_increment_relative_sd);
        f->filter.reset({x_m, y_m, theta_rad}, history);
        return f.release();
      },
      out, msg, msg_size);
}

void nhtrack_pose_filter_destroy(nhtrack_pose_filter* f) { delete f; }

nhtrack_status nhtrack_pose_filter_reset(nhtrack_pose_filter* f, double x_m, double y_m,
                                         double theta_rad, size_t history) {
  if (!f) return NHTRACK_INVALID_INPUT;
  return guarded(f, [&] {
    f->filter.reset({x_m, y_m, theta_rad}, history);
    f->error.clear();
    return NHTRACK_OK;
  });
}

nhtrack_status nhtrack_pose_filter_predict(nhtrack_pose_filter* f, double dphi_right_rad,
                                           double dphi_left_rad) {
  if (!f) return NHTRACK_INVALID_INPUT;
  if (!(is_finite(dphi_right_rad) && is_finite(dphi_left_rad)))
    return bad_argument(f, "dphi: (not finite): the wheel angle increments must be finite (nothing changed)",
                        NHTRACK_INVALID_MEASUREMENT);
  f->filter.predict(dphi_right_rad, dphi_left_rad);
  if (!f->error.empty()) f->error.clear();
  return NHTRACK_OK;
}

nhtrack_status nhtrack_pose_filter_correct(nhtrack_pose_filter* f, size_t steps_ago, double x_m,
                                           double y_m, double theta_rad, double position_sd_m,
                                           double heading_sd_rad) {
  if (!f) return NHTRACK_INVALID_INPUT;
  if (!(is_finite(position_sd_m) && position_sd_m > 0.0 && is_finite(heading_sd_rad) && heading_sd_rad > 0.0))
    return guarded(f, [&] {
      f->error = "fix: sd = [" + nhtrack::format_number(position_sd_m) + ", " +
                 nhtrack::format_number(heading_sd_rad) +
                 "]: position_sd_m and heading_sd_rad must be finite and > 0 (give exact fixes a floor)";
      return NHTRACK_INVALID_INPUT;
    });
  if (!(is_finite(x_m) && is_finite(y_m) && is_finite(theta_rad)))
    return bad_argument(f, "fix: (not finite): the fix's pose must be finite (nothing changed)",
                        NHTRACK_INVALID_MEASUREMENT);
  const double sp = position_sd_m * position_sd_m, sh = heading_sd_rad * heading_sd_rad;
  const nhtrack::Mat3 rm = nhtrack::Vec3(sp, sp, sh).asDiagonal();
  if (!f->filter.correct(steps_ago, {x_m, y_m, theta_rad}, rm))
    return guarded(f, [&] {
      f->error = "fix: steps_ago = " + std::to_string(steps_ago) +
                 ": older than the estimates kept (history " + std::to_string(f->filter.history()) +
                 "; nothing changed)";
      return NHTRACK_INVALID_MEASUREMENT;
    });
  if (!f->error.empty()) f->error.clear();
  return NHTRACK_OK;
}

nhtrack_status nhtrack_pose_filter_get(const nhtrack_pose_filter* f, nhtrack_pose_estimate* out) {
  if (!f) return NHTRACK_INVALID_INPUT;
  if (!out) return bad_argument(f, "estimate: (null): must point to a struct");
  const nhtrack::Pose q = f->filter.pose();
  out->x_m = q.x;
  out->y_m = q.y;
  out->theta_rad = q.theta;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out->covariance[3 * i + j] = f->filter.covariance()(i, j);
  return NHTRACK_OK;
}

const char* nhtrack_pose_filter_last_error(const nhtrack_pose_filter* f) {
  return f ? f->error.c_str() : "pose_filter: (null): no handle";
}

}  // extern "C"
