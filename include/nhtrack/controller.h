/* The C API of nhtrack::Controller (include/nhtrack/controller.hpp): the controller a robot's
 * loop calls once per period, over an opaque handle, for C programs and other languages' FFIs.
 *
 * A controller is created from a scenario (a YAML file, or YAML text): its controllers,
 * limits, actuator resolution, control rate and initial estimates; control.rate_hz must be
 * > 0. Each update takes the measurement at its time t_s [s] (strictly increasing) and gives
 * the wheel torques [N m]. Every function returns an nhtrack_status; on an error the message
 * ("FILE:LINE:COL: FIELD: VALUE: rule", as the nhtrack command prints it) is in the caller's
 * buffer (create) or in nhtrack_controller_last_error (the others). No function throws or
 * aborts; update allocates nothing.
 *
 *   nhtrack_controller* c = NULL;
 *   char msg[512];
 *   if (nhtrack_controller_create_from_file("robot.yaml", &c, msg, sizeof msg) != NHTRACK_OK) {
 *     fprintf(stderr, "%s\n", msg); return 2;
 *   }
 *   for (;;) {                                  every period
 *     nhtrack_measurement m = {t_s, x_m, y_m, theta_rad, v_m_per_s, w_rad_per_s};
 *     nhtrack_command u;
 *     if (nhtrack_controller_update(c, &m, &u) != NHTRACK_OK) stop_motors();
 *     else write_torques(u.right_n_m, u.left_n_m);
 *   }
 *   nhtrack_controller_destroy(c);
 */
#ifndef NHTRACK_CONTROLLER_H
#define NHTRACK_CONTROLLER_H

#include <stddef.h>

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

#ifdef __cplusplus
}
#endif

#endif /* NHTRACK_CONTROLLER_H */
