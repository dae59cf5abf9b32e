// One's own control loop around the library's plant (the Python nhtrack.Plant).
//
// SampledPlant is the plant side of the sampled-data loop (simulate() with control.rate_hz > 0)
// cut out of it: the same plant (ideal model or MuJoCo), the same actuator path (torque
// quantisation, control.latency_s, motor lag, wheel friction) and the same Sensors, driven by
// a controller written elsewhere. With period h = 1 / control.rate_hz and samples
// t_k = min(k h, duration_s), k = 0 .. n, n = ceil(duration_s / h):
//   at construction  the sensors read the initial state (k = 0);
//   step(u)          u = the wheel torques [N m] commanded from the measurement at t_k: clamped
//                    to [-L, L] (L = min(actuator_limits.wheel_torque_n_m, the MuJoCo model's
//                    ctrlrange)), quantised, delayed, lagged, applied over [t_k, t_{k+1}] with
//                    the plant's own friction and the scenario's disturbance; then the sensors
//                    read the state at t_{k+1} (k += 1).
// A loop that computes u at every t_k as the library does (velocity law, (18)-(20) on the
// measurement, saturate_wheels at L, the estimates advanced over h) is simulate()'s loop.
// (On the ideal plant without actuator keys or encoders, the plant integrates (6) with tau_bar
// = (22)^{-1} u, which can differ from the controller's own tau_bar in the last bit.)
//
// summarize_own_loop() and write_run_dir() make a run directory (trace.csv, summary.json) of
// such a loop's trace for `nhtrack replay`, `compare` and `animate`: the summary is the
// library's (SummaryAccumulator, judge_outcome), with every trace row taken as a control
// sample and an output-grid point.
#pragma once

#include <memory>
#include <string>

#include "nhtrack/sensing/sensing.hpp"
#include "nhtrack/sim/simulator.hpp"

namespace nhtrack {

class SampledPlant {
 public:
  // Validates sc; InvalidInput("control.rate_hz") when it is continuous (rate 0).
  explicit SampledPlant(const Scenario& sc);
  ~SampledPlant();
  SampledPlant(const SampledPlant&) = delete;
  SampledPlant& operator=(const SampledPlant&) = delete;

  // Applies u over one period. InvalidInput (field `wheels.right_n_m`/`left_n_m`) for a
  // non-finite torque, (`step`) past the scenario's end. kOk, or the plant's failure status with
  // its message in err (then the plant is left where it failed).
  Status step(const WheelTorques& u, std::string& err);

  const Measurement& measurement() const { return meas_; }  // what the controller reads at t_k
  double time_s() const { return t_; }                        // t_k [s]
  long step_index() const { return k_; }                      // k
  long steps_total() const { return n_; }                     // n (the last sample's k)
  double period_s() const { return period_; }                 // h [s]
  // the truth (never what a controller may read): pose, velocity, wheel hinge angles [rad]
  Pose true_pose() const;
  Velocity true_velocity() const;
  WheelAngles true_wheel_angles() const;
  // whether the wheel angles are integrated (sensing reads encoders, or actuator keys on the
  // ideal plant, or MuJoCo); else true_wheel_angles() is not meaningful
  bool has_wheel_angles() const;
  // the wheel angles the encoders read: floor(phi / q) q (exact when counts_per_rev = 0)
  WheelAngles encoder_angles() const;
  // the encoders' counts, floor(phi / q) (sensing.encoders.counts_per_rev > 0: Sensors::count)
  std::int64_t encoder_count_right() const;
  std::int64_t encoder_count_left() const;
  // the sensors (the fixes that arrived at t_k: Sensors::arrivals)
  const Sensors& sensors() const;
  // the torques of the last step after clamping and quantisation (before latency and lag)
  const WheelTorques& commanded() const { return cmd_; }
  double torque_limit_n_m() const { return limit_; }
  double max_tilt_rad() const;
  PlantInfo info() const;  // as summary.json's plant (torque_limit, geometry filled in)
  const Scenario& scenario() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Measurement meas_;
  WheelTorques cmd_;
  double t_ = 0.0, period_ = 0.0, limit_ = 0.0;
  long k_ = 0, n_ = 0;
};

// The summary of an own loop's trace (rows in time order, t increasing; `believed`: the rows'
// believed poses are what the controller read). plant: as SampledPlant::info(), or with only
// type and geometry for a plant of one's own. rate_hz: the loop's control rate (0 = unknown).
// Status kDiverged at the first non-finite value, named in the message.
Summary summarize_own_loop(const Scenario& sc, const Trace& rows, int num_params, bool believed,
                           const PlantInfo& plant, double rate_hz);

// Writes dir/trace.csv and dir/summary.json together (AtomicFileSet: nothing written on error).
void write_run_dir(const std::string& dir, const Summary& s, const Trace& rows, bool believed);

}  // namespace nhtrack
