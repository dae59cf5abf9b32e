/* The C API (include/nhtrack/controller.h), from C: a controller made from YAML text drives a
 * robot simulated here (the reduced model (6) with the wheel map (22), RK4 at 1 ms, a 14 kg
 * robot the controller does not know) around the circle at 100 Hz, measuring with the odometry
 * from 4096-count encoders (32-bit counters that wrap during the run), and converges; bad input
 * and bad measurements give their status and message; the state text round-trips. The odometry
 * and the pose filter against closed forms (r = 0.1 m, R = 0.25 m, 4096 counts per revolution):
 * equal counts are a straight line of r dphi, opposite ones a turn of r dphi / R, the right
 * wheel ahead turns to +theta, counters wrap, a fix halves the error when its variance is the
 * prediction's; their bad parameters' messages.
 * usage: c_api_test SCENARIO_FILE   (a built-in, to create from a file too) */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <string.h>

#include "nhtrack/controller.h"

static int fails = 0;
#define CHECK(cond, ...)                            \
  do {                                              \
    if (!(cond)) {                                  \
      fprintf(stderr, "FAIL line %d: ", __LINE__);  \
      fprintf(stderr, __VA_ARGS__);                 \
      fprintf(stderr, "\n");                        \
      ++fails;                                      \
    }                                               \
  } while (0)

static const char* kScenario =
    "name: c_circle\n"
    "duration_s: 60\n"
    "reference: {type: circle, center_x_m: 0, center_y_m: 0, radius_m: 5, speed_m_per_s: 1}\n"
    "initial_state: {x_m: 0.3, y_m: -5.2, theta_rad: 0.1, v_m_per_s: 0, w_rad_per_s: 0}\n"
    "robot: {mass_kg: 10, yaw_inertia_kg_m2: 5, wheel_radius_m: 0.1, half_track_m: 0.25}\n"
    "torque_controller: {theta_hat0: [10, 5]}\n"
    "control: {rate_hz: 100}\n"
    "actuator_limits: {wheel_torque_n_m: 20}\n";

#define NS 7
static const double kPi = 3.14159265358979323846;

/* the robot: x = (x, y, theta, v, w, phi_R, phi_L), wheel torques held; the wheel angles [rad]
   from (22): phi_R' = (v + R w) / r, phi_L' = (v - R w) / r */
static void rate(const double* s, double tr, double tl, double* ds) {
  const double m = 14.0, inertia = 4.0, r = 0.1, R = 0.25;
  const double f = (tr + tl) / r, tq = R * (tr - tl) / r;
  ds[0] = s[3] * cos(s[2]);
  ds[1] = s[3] * sin(s[2]);
  ds[2] = s[4];
  ds[3] = f / m;
  ds[4] = tq / inertia;
  ds[5] = (s[3] + R * s[4]) / r;
  ds[6] = (s[3] - R * s[4]) / r;
}

static void step(double* s, double tr, double tl, double h) {
  double k1[NS], k2[NS], k3[NS], k4[NS], t[NS];
  int i;
  rate(s, tr, tl, k1);
  for (i = 0; i < NS; ++i) t[i] = s[i] + 0.5 * h * k1[i];
  rate(t, tr, tl, k2);
  for (i = 0; i < NS; ++i) t[i] = s[i] + 0.5 * h * k2[i];
  rate(t, tr, tl, k3);
  for (i = 0; i < NS; ++i) t[i] = s[i] + h * k3[i];
  rate(t, tr, tl, k4);
  for (i = 0; i < NS; ++i) s[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

/* a 32-bit counter's reading of a wheel angle: floor(phi / q) counts, q = 2 pi / 4096, from
   `start` (mod 2^32) */
static uint32_t counter(double phi, uint32_t start) {
  return start + (uint32_t)(int64_t)floor(phi / (2.0 * kPi / 4096.0));
}

static int near(double a, double b, double tol) { return fabs(a - b) <= tol; }

/* the odometry and the pose filter against closed forms, and their messages */
static void check_odometry(void) {
  const double r = 0.1, R = 0.25, h = 0.01;
  char msg[512];
  nhtrack_odometry *o = NULL, *o16 = NULL;
  nhtrack_pose_filter* f = NULL;
  nhtrack_odometry_step s;
  nhtrack_pose_estimate e;
  nhtrack_status st;
  double ds, pxx, sp;

  st = nhtrack_odometry_create(r, r, R, 4096, 32, &o, msg, sizeof msg);
  CHECK(st == NHTRACK_OK && o != NULL, "odometry_create: %d %s", (int)st, msg);
  if (!o) return;
  /* equal counts: 1024 counts = pi/2 rad on both wheels, a straight line of r pi/2 at 0.5 rad */
  CHECK(nhtrack_odometry_reset(o, 0.0, 1.0, 2.0, 0.5, 100, 200) == NHTRACK_OK, "reset");
  st = nhtrack_odometry_update(o, h, 100 + 1024, 200 + 1024, &s);
  CHECK(st == NHTRACK_OK, "update: %s", nhtrack_odometry_last_error(o));
  CHECK(s.dcounts_right == 1024 && s.dcounts_left == 1024, "dn %lld %lld", (long long)s.dcounts_right,
        (long long)s.dcounts_left);
  CHECK(near(s.dphi_right_rad, kPi / 2, 1e-15) && near(s.ds_m, r * kPi / 2, 1e-15) && s.dtheta_rad == 0.0,
        "straight: dphi %.17g ds %.17g dth %.17g", s.dphi_right_rad, s.ds_m, s.dtheta_rad);
  CHECK(near(s.x_m, 1.0 + r * kPi / 2 * cos(0.5), 1e-14) && near(s.y_m, 2.0 + r * kPi / 2 * sin(0.5), 1e-14) &&
            s.theta_rad == 0.5,
        "straight: pose (%.17g, %.17g, %.17g)", s.x_m, s.y_m, s.theta_rad);
  CHECK(near(s.v_m_per_s, r * kPi / 2 / h, 1e-12) && s.w_rad_per_s == 0.0, "straight: v %.17g w %.17g",
        s.v_m_per_s, s.w_rad_per_s);
  /* opposite counts: +-512 counts = +-pi/4 rad, a turn in place of r (pi/2) / (2 R) = pi/10 */
  st = nhtrack_odometry_update(o, 2 * h, 100 + 1024 + 512, 200 + 1024 - 512, &s);
  CHECK(st == NHTRACK_OK && s.ds_m == 0.0 && near(s.dtheta_rad, kPi / 10, 1e-15) &&
            near(s.theta_rad, 0.5 + kPi / 10, 1e-15) && near(s.w_rad_per_s, kPi / 10 / h, 1e-12) &&
            near(s.x_m, 1.0 + r * kPi / 2 * cos(0.5), 1e-14),
        "turn: ds %.17g dth %.17g theta %.17g w %.17g", s.ds_m, s.dtheta_rad, s.theta_rad, s.w_rad_per_s);
  /* the sign: the right wheel ahead (64 counts = pi/32) turns counter-clockwise, r (pi/32) / (2 R) */
  st = nhtrack_odometry_update(o, 3 * h, 100 + 1024 + 512 + 64, 200 + 1024 - 512, &s);
  CHECK(st == NHTRACK_OK && near(s.dtheta_rad, r * (kPi / 32) / (2 * R), 1e-15) && s.dtheta_rad > 0.0,
        "right ahead: dth %.17g", s.dtheta_rad);
  /* a mirrored left encoder counts down going forward: read as is, straight motion would be a
     turn of r (pi/2) / R; negated before the call, it is the straight line again */
  CHECK(nhtrack_odometry_reset(o, 0.0, 0.0, 0.0, 0.0, 0, 0) == NHTRACK_OK, "reset");
  nhtrack_odometry_update(o, h, 1024, -1024, &s);
  CHECK(near(s.dtheta_rad, r * kPi / 2 / R, 1e-15) && s.ds_m == 0.0, "mirrored as is: dth %.17g", s.dtheta_rad);
  CHECK(nhtrack_odometry_reset(o, 0.0, 0.0, 0.0, 0.0, 0, 0) == NHTRACK_OK, "reset");
  nhtrack_odometry_update(o, h, 1024, -(-1024), &s);
  CHECK(s.dtheta_rad == 0.0 && near(s.ds_m, r * kPi / 2, 1e-15), "mirrored negated: ds %.17g", s.ds_m);

  /* counter wrap: 32 bits from 0xFFFFFFF0 to 0x10 is +32 counts; from INT32_MAX to INT32_MIN +1 */
  CHECK(nhtrack_odometry_reset(o, 0.0, 0.0, 0.0, 0.0, 0xFFFFFFF0LL, 2147483647LL) == NHTRACK_OK, "reset");
  st = nhtrack_odometry_update(o, h, 0x10, -2147483647LL - 1, &s);
  CHECK(st == NHTRACK_OK && s.dcounts_right == 32 && s.dcounts_left == 1, "32-bit wrap: %lld %lld",
        (long long)s.dcounts_right, (long long)s.dcounts_left);
  CHECK(near(s.ds_m, 0.5 * r * (32 + 1) * 2 * kPi / 4096, 1e-15), "32-bit wrap: ds %.17g", s.ds_m);
  /* a 16-bit timer: 65530 -> 6 is +12, 10 -> 65534 is -12 (a turn to -theta) */
  st = nhtrack_odometry_create(r, r, R, 4096, 16, &o16, msg, sizeof msg);
  CHECK(st == NHTRACK_OK && o16, "16-bit: %s", msg);
  if (o16) {
    nhtrack_odometry_reset(o16, 0.0, 0.0, 0.0, 0.0, 65530, 10);
    st = nhtrack_odometry_update(o16, h, 6, 65534, &s);
    CHECK(st == NHTRACK_OK && s.dcounts_right == 12 && s.dcounts_left == -12 &&
              near(s.dtheta_rad, r * 2 * (12 * 2 * kPi / 4096) / (2 * R), 1e-15),
          "16-bit wrap: %lld %lld dth %.17g", (long long)s.dcounts_right, (long long)s.dcounts_left, s.dtheta_rad);
    nhtrack_odometry_destroy(o16);
  }

  /* a reading not after the last: its status and message, nothing changed */
  st = nhtrack_odometry_update(o, h, 500, 500, &s);
  CHECK(st == NHTRACK_INVALID_MEASUREMENT, "repeated t: %d", (int)st);
  CHECK(strcmp(nhtrack_odometry_last_error(o),
               "t_s: 0.01: must be finite and after the last reading's 0.01 s (nothing changed)") == 0,
        "message: %s", nhtrack_odometry_last_error(o));
  st = nhtrack_odometry_update(o, 2 * h, 0x10, -2147483647LL - 1, &s);
  CHECK(st == NHTRACK_OK && s.dcounts_right == 0 && s.dcounts_left == 0 && nhtrack_odometry_last_error(o)[0] == 0,
        "after a refused reading: %lld", (long long)s.dcounts_right);
  nhtrack_odometry_destroy(o);

  /* bad parameters: no handle, the C++ check's message */
  o = (nhtrack_odometry*)&s; /* overwritten with NULL */
  st = nhtrack_odometry_create(r, r, R, 4096, 70, &o, msg, sizeof msg);
  CHECK(st == NHTRACK_INVALID_INPUT && o == NULL, "counter_bits 70: %d", (int)st);
  CHECK(strcmp(msg, "odometry.counter_bits: 70: must be between 2 and 64 (the hardware counter's width)") == 0,
        "message: %s", msg);
  st = nhtrack_odometry_create(-0.1, r, R, 4096, 32, &o, msg, sizeof msg);
  CHECK(st == NHTRACK_INVALID_INPUT && strcmp(msg, "odometry.wheel_radius_right_m: -0.1: must be finite and > 0") == 0,
        "message: %s", msg);
  st = nhtrack_odometry_create(r, r, NAN, 4096, 32, &o, msg, sizeof msg);
  CHECK(st == NHTRACK_INVALID_INPUT && strcmp(msg, "odometry.half_track_m: nan: must be finite and > 0") == 0,
        "message: %s", msg);
  st = nhtrack_odometry_create(r, r, R, -1, 32, &o, msg, sizeof msg);
  CHECK(st == NHTRACK_INVALID_INPUT &&
            strcmp(msg, "odometry.counts_per_rev: -1: must be >= 0 (0 = the encoders give angles: update_angles)") == 0,
        "message: %s", msg);

  /* the filter on one straight step of dphi = pi/2 on both wheels, quantisation sd s = 0.01 rad:
     U = diag(r^2 s^2 / 2, r^2 s^2 / (2 R^2)), so P_xx = r^2 s^2 / 2 with no x-y or x-theta term;
     a fix 2 mm ahead with sd_x^2 = P_xx has the gain 1/2 on x: x = ds + 1 mm, P_xx / 2 */
  st = nhtrack_pose_filter_create(r, r, R, 0.01, 0.0, 0.0, 0.0, 0.0, 3, &f, msg, sizeof msg);
  CHECK(st == NHTRACK_OK && f, "pose_filter_create: %s", msg);
  if (!f) return;
  ds = r * kPi / 2;
  pxx = r * r * 0.01 * 0.01 / 2;
  CHECK(nhtrack_pose_filter_predict(f, kPi / 2, kPi / 2) == NHTRACK_OK, "predict");
  nhtrack_pose_filter_get(f, &e);
  CHECK(near(e.x_m, ds, 1e-15) && e.y_m == 0.0 && e.theta_rad == 0.0, "predicted (%.17g, %g, %g)", e.x_m, e.y_m,
        e.theta_rad);
  CHECK(near(e.covariance[0], pxx, 1e-20) && e.covariance[1] == 0.0 && e.covariance[2] == 0.0 &&
            near(e.covariance[8], r * r * 0.01 * 0.01 / (2 * R * R), 1e-18) &&
            near(e.covariance[4], (ds / 2) * (ds / 2) * e.covariance[8], 1e-20),
        "P: %g %g %g %g", e.covariance[0], e.covariance[1], e.covariance[4], e.covariance[8]);
  sp = sqrt(pxx);
  st = nhtrack_pose_filter_correct(f, 0, ds + 0.002, 0.0, 0.0, sp, 0.01);
  CHECK(st == NHTRACK_OK, "correct: %s", nhtrack_pose_filter_last_error(f));
  nhtrack_pose_filter_get(f, &e);
  CHECK(near(e.x_m, ds + 0.001, 1e-15) && near(e.y_m, 0.0, 1e-18) && near(e.theta_rad, 0.0, 1e-18) &&
            near(e.covariance[0], pxx / 2, 1e-20),
        "corrected: x %.17g P_xx %g", e.x_m, e.covariance[0]);
  /* a fix older than the estimates kept (two since the reset), a zero deviation, bad increments */
  st = nhtrack_pose_filter_correct(f, 5, 0.0, 0.0, 0.0, 0.01, 0.01);
  CHECK(st == NHTRACK_INVALID_MEASUREMENT &&
            strcmp(nhtrack_pose_filter_last_error(f),
                   "fix: steps_ago = 5: older than the estimates kept (history 3; nothing changed)") == 0,
        "old fix: %d %s", (int)st, nhtrack_pose_filter_last_error(f));
  st = nhtrack_pose_filter_correct(f, 0, 0.0, 0.0, 0.0, 0.0, 0.01);
  CHECK(st == NHTRACK_INVALID_INPUT &&
            strcmp(nhtrack_pose_filter_last_error(f),
                   "fix: sd = [0, 0.01]: position_sd_m and heading_sd_rad must be finite and > 0 (give exact "
                   "fixes a floor)") == 0,
        "zero sd: %d %s", (int)st, nhtrack_pose_filter_last_error(f));
  CHECK(nhtrack_pose_filter_predict(f, NAN, 0.0) == NHTRACK_INVALID_MEASUREMENT, "NaN increment");
  nhtrack_pose_filter_get(f, &e);
  CHECK(near(e.x_m, ds + 0.001, 1e-15), "a refused call changed the filter: %.17g", e.x_m);
  st = nhtrack_pose_filter_reset(f, 0.0, 0.0, 0.0, 70);
  CHECK(st == NHTRACK_INVALID_INPUT &&
            strcmp(nhtrack_pose_filter_last_error(f),
                   "pose_filter.history: 70: must be between 1 and 64 (the filter's ring; the fix latency in "
                   "periods, plus 2)") == 0,
        "history 70: %d %s", (int)st, nhtrack_pose_filter_last_error(f));
  nhtrack_pose_filter_destroy(f);
  f = NULL;
  st = nhtrack_pose_filter_create(r, r, R, -1.0, 0.0, 0.0, 0.0, 0.0, 3, &f, msg, sizeof msg);
  CHECK(st == NHTRACK_INVALID_INPUT && f == NULL &&
            strcmp(msg, "pose_filter.quantisation_sd_rad: -1: must be finite and >= 0") == 0,
        "message: %s", msg);
  nhtrack_pose_filter_destroy(NULL);
  nhtrack_odometry_destroy(NULL);
}

int main(int argc, char** argv) {
  char msg[512];
  nhtrack_controller* c = NULL;
  nhtrack_status st;
  nhtrack_command u;
  nhtrack_estimates e;
  double s[NS] = {0.3, -5.2, 0.1, 0.0, 0.0, 0.0, 0.0};
  /* the counters start near the top of their range: both wrap within the first second */
  const uint32_t start_right = 0xFFFFFFFFu - 300u, start_left = 0xFFFFFFFFu - 200u;
  nhtrack_odometry* odo = NULL;
  nhtrack_odometry_step os;
  double max_odo_pos = 0.0, max_odo_theta = 0.0;
  int k, j;
  char text[2048];
  size_t n;

  /* bad input: a status and the command's message, no handle */
  st = nhtrack_controller_create_from_yaml("name: x\nduration_s: 1\n", "bad.yaml", &c, msg, sizeof msg);
  CHECK(st == NHTRACK_INVALID_INPUT && c == NULL, "bad YAML: status %d", (int)st);
  CHECK(strcmp(msg, "bad.yaml:1:1: reference: (missing): is required") == 0, "message: %s", msg);
  st = nhtrack_controller_create_from_yaml(
      "name: x\nduration_s: 1\nreference: {type: line}\n"
      "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n",
      "cont.yaml", &c, msg, sizeof msg);
  CHECK(st == NHTRACK_INVALID_INPUT, "continuous: status %d", (int)st);
  CHECK(strstr(msg, "control.rate_hz: 0: a Controller runs a sampled-data loop") != NULL, "message: %s", msg);
  st = nhtrack_controller_create_from_file("/nonexistent.yaml", &c, msg, 16);
  CHECK(st == NHTRACK_INVALID_INPUT && strlen(msg) == 15, "a cut message: %d '%s'", (int)st, msg);
  if (argc > 1) {
    st = nhtrack_controller_create_from_file(argv[1], &c, msg, sizeof msg);
    CHECK(st == NHTRACK_INVALID_INPUT && strstr(msg, "control.rate_hz") != NULL,
          "a continuous built-in: %d %s", (int)st, msg);
  }

  check_odometry();

  /* the loop (the header's): counts -> odometry -> update -> torques */
  st = nhtrack_controller_create_from_yaml(kScenario, "c_circle.yaml", &c, msg, sizeof msg);
  CHECK(st == NHTRACK_OK && c != NULL, "create: %d %s", (int)st, msg);
  st = nhtrack_odometry_create(0.1, 0.1, 0.25, 4096, 32, &odo, msg, sizeof msg);
  CHECK(st == NHTRACK_OK && odo != NULL, "odometry: %d %s", (int)st, msg);
  if (!c || !odo) return 1;
  nhtrack_odometry_reset(odo, 0.0, s[0], s[1], s[2], counter(s[5], start_right), counter(s[6], start_left));
  for (k = 0; k <= 6000; ++k) {
    nhtrack_measurement m = {k * 0.01, s[0], s[1], s[2], 0.0, 0.0}; /* at rest at t = 0 */
    if (k > 0) {
      st = nhtrack_odometry_update(odo, m.t_s, counter(s[5], start_right), counter(s[6], start_left), &os);
      if (st != NHTRACK_OK) {
        CHECK(0, "odometry at k = %d: %s", k, nhtrack_odometry_last_error(odo));
        break;
      }
      m.x_m = os.x_m, m.y_m = os.y_m, m.theta_rad = os.theta_rad;
      m.v_m_per_s = os.v_m_per_s, m.w_rad_per_s = os.w_rad_per_s;
      if (hypot(os.x_m - s[0], os.y_m - s[1]) > max_odo_pos) max_odo_pos = hypot(os.x_m - s[0], os.y_m - s[1]);
      if (fabs(os.theta_rad - s[2]) > max_odo_theta) max_odo_theta = fabs(os.theta_rad - s[2]);
    }
    st = nhtrack_controller_update(c, &m, &u);
    if (st != NHTRACK_OK) {
      CHECK(0, "update at k = %d: %s", k, nhtrack_controller_last_error(c));
      break;
    }
    CHECK(fabs(u.right_n_m) <= 20.0 && fabs(u.left_n_m) <= 20.0, "limit at k = %d", k);
    for (j = 0; j < 10; ++j) step(s, u.right_n_m, u.left_n_m, 1e-3);
  }
  printf("after 60 s at 100 Hz: believed error (%.3g m, %.3g m, %.3g rad)\n", u.x_e_m, u.y_e_m, u.theta_e_rad);
  CHECK(hypot(u.x_e_m, u.y_e_m) < 0.01 && fabs(u.theta_e_rad) < 0.01, "did not converge");
  /* the odometry against the truth at each reading: theta = theta0 + r (n_R - n_L) q / (2 R)
     telescopes, n q = phi - eps with eps in [0, q): |error| < r q / (2 R) = 0.31 mrad; the
     position integrates that error over 60 m in steps of 1 cm (a random walk of about 0.3 mm) */
  printf("odometry against the truth over the run: max %.3g m, %.3g rad\n", max_odo_pos, max_odo_theta);
  CHECK(max_odo_theta < 0.1 * (2.0 * kPi / 4096.0) / (2.0 * 0.25) + 1e-12, "odometry heading: %.17g", max_odo_theta);
  CHECK(max_odo_pos < 2e-3, "odometry position: %g m", max_odo_pos);
  nhtrack_odometry_destroy(odo);
  CHECK(nhtrack_controller_get_estimates(c, &e) == NHTRACK_OK, "estimates");
  printf("estimates: M_hat = %.4g kg, I_hat = %.4g kg m^2 (the robot: 14, 4)\n", e.theta_hat[0], e.theta_hat[1]);
  CHECK(e.theta_hat[2] == 0.0 && e.theta_hat[3] == 0.0 && e.tau_m_hat[3] == 0.0, "entries beyond p, q");

  /* a bad measurement: its own status, zero torque, the state unchanged */
  {
    const nhtrack_measurement late = {60.0, os.x_m, os.y_m, os.theta_rad, os.v_m_per_s, os.w_rad_per_s};
    const nhtrack_measurement nan_m = {60.5, NAN, os.y_m, os.theta_rad, os.v_m_per_s, os.w_rad_per_s};
    nhtrack_estimates e2;
    st = nhtrack_controller_update(c, &late, &u);
    CHECK(st == NHTRACK_INVALID_MEASUREMENT && u.right_n_m == 0.0 && u.left_n_m == 0.0, "repeated t: %d", (int)st);
    CHECK(strcmp(nhtrack_controller_last_error(c),
                 "measurement: t_s = 60: must be finite, with t_s after the last update's 60 s (the "
                 "command is zero torque; the state is unchanged)") == 0,
          "message: %s", nhtrack_controller_last_error(c));
    st = nhtrack_controller_update(c, &nan_m, &u);
    CHECK(st == NHTRACK_INVALID_MEASUREMENT, "NaN: %d", (int)st);
    nhtrack_controller_get_estimates(c, &e2);
    CHECK(memcmp(&e, &e2, sizeof e) == 0, "a bad measurement changed the estimates");
  }

  /* the state text: the length it needs, then the same state back */
  n = nhtrack_controller_state_text(c, NULL, 0);
  CHECK(n > 100 && n < sizeof text, "state text length %zu", n);
  CHECK(nhtrack_controller_state_text(c, text, sizeof text) == n && strlen(text) == n, "state text");
  {
    nhtrack_controller* d = NULL;
    nhtrack_estimates ed;
    char back[2048];
    nhtrack_controller_create_from_yaml(kScenario, "c_circle.yaml", &d, msg, sizeof msg);
    CHECK(d && nhtrack_controller_set_state_text(d, text) == NHTRACK_OK, "set_state_text");
    nhtrack_controller_get_estimates(d, &ed);
    CHECK(memcmp(&e, &ed, sizeof e) == 0, "the state text lost bits");
    nhtrack_controller_state_text(d, back, sizeof back);
    CHECK(strcmp(text, back) == 0, "state text differs after the round trip");
    CHECK(nhtrack_controller_set_state_text(d, "theta_hat: [1, 2]\n") == NHTRACK_INVALID_INPUT, "bad state");
    CHECK(strcmp(nhtrack_controller_last_error(d),
                 "state:1:12: state.theta_hat: [1, 2]: must be a list of 4 finite numbers") == 0,
          "message: %s", nhtrack_controller_last_error(d));
    e.theta_hat[3] = 1.0;
    CHECK(nhtrack_controller_set_estimates(d, &e) == NHTRACK_INVALID_INPUT, "an entry beyond p");
    CHECK(strcmp(nhtrack_controller_last_error(d), "state.theta_hat[3]: 1: must be 0: the controller has 2 parameters") == 0,
          "message: %s", nhtrack_controller_last_error(d));
    nhtrack_controller_destroy(d);
  }
  nhtrack_controller_destroy(c);
  nhtrack_controller_destroy(NULL);
  CHECK(nhtrack_controller_update(NULL, NULL, NULL) == NHTRACK_INVALID_INPUT, "NULL handle");
  if (fails) {
    printf("%d failure(s)\n", fails);
    return 1;
  }
  printf("C API: all checks passed\n");
  return 0;
}
