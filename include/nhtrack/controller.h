/* The C API of nhtrack::Controller (include/nhtrack/controller.hpp) and of the robot-side
 * estimators nhtrack::Odometry and nhtrack::PoseFilter (include/nhtrack/control/odometry.hpp,
 * pose_filter.hpp): the objects a robot's loop calls once per period, over opaque handles, for
 * C programs and other languages' FFIs.
 *
 * A controller is created from a scenario (a YAML file, or YAML text): its controllers,
 * limits, actuator resolution, control rate and initial estimates; control.rate_hz must be
 * > 0. Each update takes the measurement at its time t_s [s] (strictly increasing) and gives
 * the wheel torques [N m]. Every function returns an nhtrack_status; on an error the message
 * ("FILE:LINE:COL: FIELD: VALUE: rule", as the nhtrack command prints it) is in the caller's
 * buffer (create) or in the handle's last_error (the others). No function throws or aborts;
 * the per-period calls (the updates, predict, correct) allocate nothing.
 *
 * The odometry turns each wheel's raw counter reading n [counts] (a counter of counter_bits
 * bits that wraps modulo 2^b) into the pose and the velocities over the period (odometry.hpp):
 *   dn = (n_k - n_{k-1}) mod 2^b in [-2^(b-1), 2^(b-1)),  dphi = 2 pi dn / counts_per_rev [rad],
 *   ds = (r_R dphi_R + r_L dphi_L) / 2 [m],  dth = (r_R dphi_R - r_L dphi_L) / (2 R) [rad],
 * the pose moved along the exact arc, v = ds / dt [m/s], w = dth / dt [rad/s], dt = t_s minus
 * the last reading's t_s. Positive counts turn a wheel forward.
 *
 *   nhtrack_controller* c = NULL;
 *   nhtrack_odometry* odo = NULL;
 *   char msg[512];
 *   if (nhtrack_controller_create_from_file("robot.yaml", &c, msg, sizeof msg) != NHTRACK_OK ||
 *       nhtrack_odometry_create(0.1, 0.1, 0.25, 4096, 32, &odo, msg, sizeof msg) != NHTRACK_OK) {
 *     fprintf(stderr, "%s\n", msg); return 2;
 *   }
 *   nhtrack_odometry_reset(odo, now_s(), x0_m, y0_m, theta0_rad, read_counter_right(),
 *                          read_counter_left());
 *   for (;;) {                                  every period
 *     const double t_s = now_s();
 *     nhtrack_odometry_step s;
 *     nhtrack_command u;
 *     if (nhtrack_odometry_update(odo, t_s, read_counter_right(), read_counter_left(), &s) !=
 *         NHTRACK_OK) { stop_motors(); continue; }
 *     nhtrack_measurement m = {t_s, s.x_m, s.y_m, s.theta_rad, s.v_m_per_s, s.w_rad_per_s};
 *     if (nhtrack_controller_update(c, &m, &u) != NHTRACK_OK) stop_motors();
 *     else write_torques(u.right_n_m, u.left_n_m);
 *   }
 *   nhtrack_odometry_destroy(odo);
 *   nhtrack_controller_destroy(c);
 *
 * With localisation fixes, a pose filter predicts with each step's (dphi_right_rad,
 * dphi_left_rad) and corrects with a fix taken steps_ago periods ago; the measurement's pose is
 * then the filter's (nhtrack_pose_filter_get).
 */
#ifndef NHTRACK_CONTROLLER_H
#define NHTRACK_CONTROLLER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct nhtrack_controller nhtrack_controller;

typedef enum {
  NHTRACK_OK = 0,
  NHTRACK_INVALID_INPUT = 1,       /* a bad scenario, state or argument (the message names it) */
  NHTRACK_INVALID_MEASUREMENT = 2, /* not finite, or t_s not after the last update's; the
                                      command is zero torque and the state is unchanged */
  NHTRACK_INTERNAL_ERROR = 3       /* anything else (out of memory); the message says what */
} nhtrack_status;

/* what the controller reads at one sample */
typedef struct {
  double t_s;          /* sample time [s] */
  double x_m, y_m;     /* measured position [m] */
  double theta_rad;    /* measured heading [rad], continuous (not wrapped) */
  double v_m_per_s;    /* measured forward speed [m/s] */
  double w_rad_per_s;  /* measured turn rate [rad/s], counter-clockwise positive */
} nhtrack_measurement;

/* what it commands, and what it believes */
typedef struct {
  double right_n_m, left_n_m; /* wheel torques [N m], after the limit and quantisation */
  int saturated;              /* 1 when a wheel torque was clamped at the limit */
  double x_e_m, y_e_m;        /* tracking error (9) of the measured pose [m] */
  double theta_e_rad;         /* [rad], continuous */
} nhtrack_command;

/* the estimates: (M [kg], I [kg m^2], and two friction entries when modelled, else 0), and the
   internal-model state (q entries, the rest 0) */
typedef struct {
  double theta_hat[4];
  double tau_m_hat[4];
} nhtrack_estimates;

/* Creation: *out receives the handle (NULL on an error); msg (msg_size bytes, may be NULL)
   receives the message on an error, cut to fit and always terminated. */
nhtrack_status nhtrack_controller_create_from_file(const char* path, nhtrack_controller** out,
                                                   char* msg, size_t msg_size);
/* source names the text in messages (e.g. "robot.yaml"); relative file paths in it (samples)
   are relative to source's directory */
nhtrack_status nhtrack_controller_create_from_yaml(const char* yaml, const char* source,
                                                   nhtrack_controller** out, char* msg,
                                                   size_t msg_size);
void nhtrack_controller_destroy(nhtrack_controller* c); /* NULL is allowed */

/* one control period at m->t_s (the scenario's reference sampled there) */
nhtrack_status nhtrack_controller_update(nhtrack_controller* c, const nhtrack_measurement* m,
                                         nhtrack_command* out);

nhtrack_status nhtrack_controller_get_estimates(const nhtrack_controller* c, nhtrack_estimates* out);
/* a robot starting from its last run's estimates; the next update is a first one */
nhtrack_status nhtrack_controller_set_estimates(nhtrack_controller* c, const nhtrack_estimates* e);

/* The whole state (estimates, filters, last sample) in its small text form
   (nhtrack::format_controller_state): writes at most size bytes with the terminator and
   returns the length the text needs (without the terminator), as snprintf does. */
size_t nhtrack_controller_state_text(const nhtrack_controller* c, char* buf, size_t size);
nhtrack_status nhtrack_controller_set_state_text(nhtrack_controller* c, const char* text);

/* the message of the last failed call on c ("" after a success) */
const char* nhtrack_controller_last_error(const nhtrack_controller* c);

/* ---- odometry from wheel encoder counts (nhtrack::Odometry) ---- */

typedef struct nhtrack_odometry nhtrack_odometry;

/* what one period gave */
typedef struct {
  int64_t dcounts_right, dcounts_left;   /* dn [counts] (0 from update_angles) */
  double dphi_right_rad, dphi_left_rad;  /* wheel angle increments [rad] */
  double ds_m, dtheta_rad;               /* the arc: length [m], turn [rad] */
  double x_m, y_m, theta_rad;            /* the pose after the period; theta continuous */
  double v_m_per_s, w_rad_per_s;         /* (ds, dth) / dt */
} nhtrack_odometry_step;

/* Wheel radii and half track [m] finite and > 0; counts_per_rev (per wheel revolution, after
   any gearbox) >= 0 (0: the encoders give angles, nhtrack_odometry_update_angles only);
   counter_bits 2 to 64. Messages "odometry.FIELD: VALUE: rule". The odometry starts at the pose
   (0, 0, 0) with both counters at 0 at t_s = 0 (nhtrack_odometry_reset sets them). */
nhtrack_status nhtrack_odometry_create(double wheel_radius_right_m, double wheel_radius_left_m,
                                       double half_track_m, int64_t counts_per_rev,
                                       int counter_bits, nhtrack_odometry** out, char* msg,
                                       size_t msg_size);
void nhtrack_odometry_destroy(nhtrack_odometry* o); /* NULL is allowed */
/* the pose (finite) at the readings (right_count, left_count) taken at t_s [s] */
nhtrack_status nhtrack_odometry_reset(nhtrack_odometry* o, double t_s, double x_m, double y_m,
                                      double theta_rad, int64_t right_count, int64_t left_count);
/* One period: the counters' readings at t_s (finite, after the last reading's). A reading may
   be signed or unsigned: only its value modulo 2^counter_bits counts. NHTRACK_INVALID_MEASUREMENT
   (nothing changed: the next reading integrates both periods) for a bad t_s, or with
   counts_per_rev = 0. */
nhtrack_status nhtrack_odometry_update(nhtrack_odometry* o, double t_s, int64_t right_count,
                                       int64_t left_count, nhtrack_odometry_step* out);
/* the same from wheel angle increments [rad] since the last reading */
nhtrack_status nhtrack_odometry_update_angles(nhtrack_odometry* o, double t_s,
                                              double dphi_right_rad, double dphi_left_rad,
                                              nhtrack_odometry_step* out);
const char* nhtrack_odometry_last_error(const nhtrack_odometry* o);

/* ---- the fused pose (nhtrack::PoseFilter: an extended Kalman filter, 64 past estimates) ---- */

typedef struct nhtrack_pose_filter nhtrack_pose_filter;

typedef struct {
  double x_m, y_m, theta_rad;
  double covariance[9]; /* P, row-major over (x, y, theta) [m^2, m^2 rad; ..., rad^2] */
} nhtrack_pose_estimate;

/* The assumed geometry (radii, half track [m], finite and > 0), the process noise
   (quantisation_sd_rad: one increment's quantisation error [rad], e.g. 2 pi / counts_per_rev /
   sqrt(6); wheel_increment_relative_sd: relative error of an increment; both finite and >= 0),
   the known initial pose (P = 0) and history: the estimates kept, 1 to 64 (the fix latency in
   periods, plus 2). Messages "pose_filter.FIELD: VALUE: rule". */
nhtrack_status nhtrack_pose_filter_create(double wheel_radius_right_m, double wheel_radius_left_m,
                                          double half_track_m, double quantisation_sd_rad,
                                          double wheel_increment_relative_sd, double x_m,
                                          double y_m, double theta_rad, size_t history,
                                          nhtrack_pose_filter** out, char* msg, size_t msg_size);
void nhtrack_pose_filter_destroy(nhtrack_pose_filter* f); /* NULL is allowed */
/* a new run from the pose (P = 0), keeping history estimates */
nhtrack_status nhtrack_pose_filter_reset(nhtrack_pose_filter* f, double x_m, double y_m,
                                         double theta_rad, size_t history);
/* one period's wheel angle increments [rad] (the odometry step's dphi_right_rad, dphi_left_rad);
   NHTRACK_INVALID_MEASUREMENT when not finite (nothing changed) */
nhtrack_status nhtrack_pose_filter_predict(nhtrack_pose_filter* f, double dphi_right_rad,
                                           double dphi_left_rad);
/* A fix (x, y, theta) taken steps_ago predictions ago (0 = now), with standard deviations
   position_sd_m on x and y and heading_sd_rad on theta (finite and > 0).
   NHTRACK_INVALID_MEASUREMENT (nothing changed) when the fix is not finite or older than the
   estimates kept; NHTRACK_INVALID_INPUT for a deviation that is not finite and > 0. */
nhtrack_status nhtrack_pose_filter_correct(nhtrack_pose_filter* f, size_t steps_ago, double x_m,
                                           double y_m, double theta_rad, double position_sd_m,
                                           double heading_sd_rad);
nhtrack_status nhtrack_pose_filter_get(const nhtrack_pose_filter* f, nhtrack_pose_estimate* out);
const char* nhtrack_pose_filter_last_error(const nhtrack_pose_filter* f);

#ifdef __cplusplus
}
#endif

#endif /* NHTRACK_CONTROLLER_H */
