/* The C API (include/nhtrack/controller.h), from C: a controller made from YAML text drives a
 * robot simulated here (the reduced model (6) with the wheel map (22), RK4 at 1 ms, a 14 kg
 * robot the controller does not know) around the circle at 100 Hz and converges; bad input and
 * bad measurements give their status and message; the state text round-trips.
 * usage: c_api_test SCENARIO_FILE   (a built-in, to create from a file too) */
#include <math.h>
#include <stdio.h>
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

/* the robot: x = (x, y, theta, v, w), wheel torques held */
static void rate(const double* s, double tr, double tl, double* ds) {
  const double m = 14.0, inertia = 4.0, r = 0.1, R = 0.25;
  const double f = (tr + tl) / r, tq = R * (tr - tl) / r;
  ds[0] = s[3] * cos(s[2]);
  ds[1] = s[3] * sin(s[2]);
  ds[2] = s[4];
  ds[3] = f / m;
  ds[4] = tq / inertia;
}

static void step(double* s, double tr, double tl, double h) {
  double k1[5], k2[5], k3[5], k4[5], t[5];
  int i;
  rate(s, tr, tl, k1);
  for (i = 0; i < 5; ++i) t[i] = s[i] + 0.5 * h * k1[i];
  rate(t, tr, tl, k2);
  for (i = 0; i < 5; ++i) t[i] = s[i] + 0.5 * h * k2[i];
  rate(t, tr, tl, k3);
  for (i = 0; i < 5; ++i) t[i] = s[i] + h * k3[i];
  rate(t, tr, tl, k4);
  for (i = 0; i < 5; ++i) s[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

int main(int argc, char** argv) {
  char msg[512];
  nhtrack_controller* c = NULL;
  nhtrack_status st;
  nhtrack_command u;
  nhtrack_estimates e;
  double s[5] = {0.3, -5.2, 0.1, 0.0, 0.0};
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

  /* the loop */
  st = nhtrack_controller_create_from_yaml(kScenario, "c_circle.yaml", &c, msg, sizeof msg);
  CHECK(st == NHTRACK_OK && c != NULL, "create: %d %s", (int)st, msg);
  if (!c) return 1;
  for (k = 0; k <= 6000; ++k) {
    const nhtrack_measurement m = {k * 0.01, s[0], s[1], s[2], s[3], s[4]};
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
  CHECK(nhtrack_controller_get_estimates(c, &e) == NHTRACK_OK, "estimates");
  printf("estimates: M_hat = %.4g kg, I_hat = %.4g kg m^2 (the robot: 14, 4)\n", e.theta_hat[0], e.theta_hat[1]);
  CHECK(e.theta_hat[2] == 0.0 && e.theta_hat[3] == 0.0 && e.tau_m_hat[3] == 0.0, "entries beyond p, q");

  /* a bad measurement: its own status, zero torque, the state unchanged */
  {
    const nhtrack_measurement late = {60.0, s[0], s[1], s[2], s[3], s[4]};
    const nhtrack_measurement nan_m = {60.5, NAN, s[1], s[2], s[3], s[4]};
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
