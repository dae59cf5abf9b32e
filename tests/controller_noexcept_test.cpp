// nhtrack's controller built without exceptions and RTTI (-fno-exceptions -fno-rtti, as for a
// microcontroller; issue 30): a valid controller tracks; each parameter check gives the same
// message the library with exceptions throws (tests/test_controller.cpp checks those), in an
// ErrorCapture, and a rejected controller commands zero torque; a rejected state is not set.
#include <cmath>
#include <cstdio>
#include <cstring>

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
  if (fails) return 1;
  std::printf("no-exception controller: all checks passed\n");
  return 0;
}
