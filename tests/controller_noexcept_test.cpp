// nhtrack's controller built without exceptions and RTTI (-fno-exceptions -fno-rtti, as for a
// microcontroller; issue 30): a valid controller tracks; each parameter check gives the same
// message the library with exceptions throws (tests/test_controller.cpp checks those), in an
// ErrorCapture, and a rejected controller commands zero torque; a rejected state is not set.
// The same for the robot's odometry and fused filter (test_odometry.cpp checks the messages
// with exceptions): a rejected odometry is !valid() and refuses every update, a rejected
// reset or geometry leaves the filter as it was.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "nhtrack/control/odometry.hpp"
#include "nhtrack/control/pose_filter.hpp"
#include "nhtrack/controller.hpp"

static_assert(!NHTRACK_HAS_EXCEPTIONS, "this test is built with -fno-exceptions");
#if defined(__GXX_RTTI)
#error "this test is built with -fno-rtti"
#endif

using namespace nhtrack;

static int fails = 0;
static void expect(bool ok, const char* what) {
  if (!ok) {
    std::printf("FAIL: %s\n", what);
    ++fails;
  }
}
static void expect_message(const ErrorCapture& c, const char* want) {
  if (!c.failed() || c.message() != want) {
    std::printf("FAIL: message '%s' (failed: %d), want '%s'\n", c.message().c_str(), c.failed(), want);
    ++fails;
  }
}

static ControllerParams params(const AdaptiveTorqueParams& tp, double rate_hz,
                               const PaperControllerParams& vp = {4.0, 4.0, 1.0 / 3.0, 0.5, 0.0}) {
  return ControllerParams{PaperVelocityController(vp), AdaptiveTorqueController(tp), RobotParams{}, 20.0,
                          true, 0.0, EstimatorUpdate::kExactHold, rate_hz, 0.0};
}

int main() {
  AdaptiveTorqueParams good;
  good.theta_hat0 = Vec4(10.0, 5.0, 0.0, 0.0);
  ControllerState s0;
  s0.theta_hat = good.theta_hat0;
  {
    ErrorCapture check;
    Controller ctl(params(good, 100.0), s0);
    expect(!check.failed() && ctl.valid(), "a valid controller is accepted");
    // the paper's robot (10 kg, 5 kg m^2) on the circle, Euler at 1 ms between samples
    double x[5] = {0.2, -5.2, 0.05, 0.0, 0.0};
    ControllerOutput out;
    for (int k = 0; k <= 4000; ++k) {
      const double t = 0.01 * k;
      ReferenceSample r;
      r.x = 5.0 * std::sin(0.2 * t);
      r.y = -5.0 * std::cos(0.2 * t);
      r.theta = 0.2 * t;
      r.v = 1.0;
      r.w = 0.2;
      expect(ctl.update({t, {x[0], x[1], x[2]}, {x[3], x[4]}}, r, out) == Status::kOk, "update");
      const double f = (out.wheels.right_n_m + out.wheels.left_n_m) / 0.1;
      const double tq = 0.25 * (out.wheels.right_n_m - out.wheels.left_n_m) / 0.1;
      for (int j = 0; j < 10; ++j) {
        x[0] += 1e-3 * x[3] * std::cos(x[2]);
        x[1] += 1e-3 * x[3] * std::sin(x[2]);
        x[2] += 1e-3 * x[4];
        x[3] += 1e-3 * f / 10.0;
        x[4] += 1e-3 * tq / 5.0;
      }
    }
    std::printf("no-exception build, 40 s at 100 Hz: error (%.3g m, %.3g m, %.3g rad)\n",
                out.believed_error.x_e, out.believed_error.y_e, out.believed_error.theta_e);
    expect(std::hypot(out.believed_error.x_e, out.believed_error.y_e) < 0.02, "tracks the circle");
    // a rejected state: false, the message, the state as it was
    ErrorCapture c;
    ControllerState bad = ctl.state();
    bad.theta_hat(3) = 1.0;
    const Vec4 before = ctl.state().theta_hat;
    expect(!ctl.set_state(bad), "set_state refuses an entry beyond p");
    expect_message(c, "state.theta_hat[3]: 1: must be 0: the controller has 2 parameters");
    expect(ctl.state().theta_hat == before, "the state is left as it was");
  }
  {
    ErrorCapture check;
    AdaptiveTorqueParams tp = good;
    tp.kp(0, 0) = -1.0;
    Controller ctl(params(tp, 100.0), s0);
    expect_message(check, "torque_controller.kp: [[-1, 0], [0, 8]]: must be positive definite (smallest eigenvalue -1)");
    expect(!ctl.valid(), "a controller with a bad K_p is not valid");
    ControllerOutput out;
    out.wheels = {1.0, 1.0};
    expect(ctl.update({0.0, {0, 0, 0}, {0, 0}}, ReferenceSample{}, out) == Status::kInvalidMeasurement &&
               out.wheels.right_n_m == 0.0 && out.wheels.left_n_m == 0.0,
           "an invalid controller commands zero torque");
  }
  {
    ErrorCapture check;
    Controller ctl(params(good, -5.0), s0);
    expect_message(check, "control.rate_hz: -5: must be finite and > 0");
    expect(!ctl.valid(), "a negative rate is not valid");
  }
  {
    ErrorCapture check;
    Controller ctl(params(good, 100.0, {4.0, 4.0, 0.8, 0.5, 0.0}), s0);
    expect_message(check, "velocity_controller.epsilon: 0.8: epsilon * (1 + gamma) = 1.2000000000000002 must be < 8/9 so that alpha stays > 0");
  }
  {
    ErrorCapture check;
    OdometryParams op;
    op.counter_bits = 70;
    Odometry odo(op);
    expect_message(check, "odometry.counter_bits: 70: must be between 2 and 64 (the hardware counter's width)");
    expect(!odo.valid(), "an odometry with a bad counter width is not valid");
    OdometryStep st;
    expect(odo.update(10, 10, 0.01, st) == Status::kInvalidMeasurement, "an invalid odometry refuses counts");
  }
  {
    ErrorCapture check;
    Odometry odo;  // the defaults: 4096 counts per revolution, 32 bits
    expect(!check.failed() && odo.valid(), "the default odometry is valid");
    OdometryParams op;
    op.half_track_m = -0.25;
    expect(!odo.set_params(op), "set_params refuses a negative half track");
    expect_message(check, "odometry.half_track_m: -0.25: must be finite and > 0");
    OdometryStep st;
    odo.reset({}, 2147483000, 2147483000);
    expect(odo.update(-2147483000 + 0, -2147483000 + 0, 0.01, st) == Status::kOk &&
               st.dcounts_right == 1296 && st.velocity.v > 0.0,
           "the odometry keeps its parameters and counts through the 32-bit wrap");
  }
  {
    ErrorCapture check;
    PoseFilter f;
    expect(f.reset({}, 10), "a history of 10 is accepted");
    expect(!f.reset({}, 65), "reset refuses a history beyond the ring");
    expect_message(check, "pose_filter.history: 65: must be between 1 and 64 (the filter's ring; the fix latency in periods, plus 2)");
    expect(f.history() == 10, "the filter is left as it was");
  }
  {
    ErrorCapture check;
    PoseFilter f;
    expect(!f.set_geometry(0.1, 0.1, 0.25, -1.0, 0.01), "set_geometry refuses a negative deviation");
    expect_message(check, "pose_filter.quantisation_sd_rad: -1: must be finite and >= 0");
  }
  if (fails) return 1;
  std::printf("no-exception controller: all checks passed\n");
  return 0;
}
