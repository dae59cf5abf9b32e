// The host of the processor-in-the-loop test: it runs the plant and the sensing models of a
// scenario (SampledPlant), and the controller runs on a device (the emulated Cortex-M in QEMU,
// or the float controller natively), one framed message per period over the device's serial
// line (nhtrack/control/wire.hpp), in lockstep. The device measures as a robot does: each
// period the host sends the raw readings of the wheel encoders' 32-bit counters (the sensing
// layer's encoder model, Sensors::count, from a start near the top of the range so that both
// counters wrap within the first metres) and the localisation fix that arrived, if any; the
// device's odometry (and pose filter, for sensing.pose fused) turns them into the measurement
// (wire::RobotSide). The scenario's sensing must be what the device can reproduce: pose
// odometry or fused, velocity from the encoders, counts_per_rev > 0, no noise, no velocity
// filter (then the double controller's measurement, Sensors' in double, is the same math).
//
//   nhtrack_pil_host --scenario NAME_OR_FILE [--set KEY=VALUE]... --device CMD [--twin CMD]
//                    [--json FILE] [--param-value INDEX=VALUE] [--robot-param-value INDEX=VALUE]
//
// CMD is a shell command whose standard input and output are the device's line. Alongside, in
// this process:
//  - the double Controller on the same measurements (open loop: the torque the double
//    controller would command at each sample, compared with the device's);
//  - a second plant closed around the double Controller (the closed-loop difference of the
//    device's run from the double one);
//  - the twin device (optional) gets the same frames: the host's float controller against the
//    board's, compared bit for bit.
// It prints one JSON object (and writes it to --json): the tracking error of the device's run,
// the differences, and the device's timer ticks per update with the board's calibration.
// --param-value replaces one of the encoded parameter values before they are sent (a test of
// the device's own checks: it must refuse what the host would, with the same message).
// --robot-param-value does the same for the robot side's values, the frame's last
// wire::kRobotSideValues (INDEX counted from the first of them, in RobotSideSpec's order: 0
// counts_per_rev, 1 counter_bits, 2 wheel_radius_right_m, 3 wheel_radius_left_m, 4
// half_track_m, 5-7 initial_pose, 8-9 initial_velocity, 10 fused, 11 quantisation_sd_rad, 12
// wheel_increment_relative_sd, 13 history, 14 fix_position_sd_m, 15 fix_heading_sd_rad).
// Exit 0 when the run ended; 1 when the device failed, broke a frame or answered late; 2 on bad
// input (the scenario, or parameters the device refused, with its message).
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nhtrack/control/wire.hpp"
#include "nhtrack/controller.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/sim/plant.hpp"

using namespace nhtrack;

namespace {

struct DeviceError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A device: a child process (sh -c CMD) with its standard input and output as the line.
class Device {
 public:
  Device(const std::string& name, const std::string& cmd) : name_(name) {
    int in[2], out[2];
    if (pipe(in) != 0 || pipe(out) != 0) throw DeviceError(name + ": pipe failed");
    pid_ = fork();
    if (pid_ < 0) throw DeviceError(name + ": fork failed");
    if (pid_ == 0) {
      setpgid(0, 0);  // its own process group: killed whole (sh and the emulator) if it hangs
      dup2(in[0], 0);
      dup2(out[1], 1);
      close(in[0]), close(in[1]), close(out[0]), close(out[1]);
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(in[0]);
    close(out[1]);
    to_ = in[1];
    from_ = out[0];
  }
  // a device still running (an error ended the run) is told to stop ('E'), and killed if it
  // has not within 5 s: an emulated board does not notice its line closing
  ~Device() {
    if (pid_ > 0 && to_ >= 0) {
      std::uint8_t end[wire::kFrameOverhead];
      const std::size_t len = wire::encode_frame(wire::kEnd, nullptr, 0, end);
      [[maybe_unused]] const ssize_t w = write(to_, end, len);
    }
    if (to_ >= 0) close(to_);
    if (from_ >= 0) close(from_);
    if (pid_ > 0) {
      int st = 0;
      for (int i = 0; i < 50 && waitpid(pid_, &st, WNOHANG) == 0; ++i) usleep(100000);
      if (waitpid(pid_, &st, WNOHANG) == 0) {
        kill(-pid_, SIGKILL);
        waitpid(pid_, &st, 0);
      }
    }
  }
  // the device's exit status after 'E' (waits for it)
  int finish() {
    close(to_);
    to_ = -1;
    int st = 0;
    waitpid(pid_, &st, 0);
    pid_ = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }

  void send(std::uint8_t type, const std::uint8_t* payload, std::size_t n) {
    std::vector<std::uint8_t> frame(n + wire::kFrameOverhead);
    const std::size_t len = wire::encode_frame(type, payload, n, frame.data());
    for (std::size_t done = 0; done < len;) {
      const ssize_t w = write(to_, frame.data() + done, len - done);
      if (w <= 0) throw DeviceError(name_ + ": the line closed (write)");
      done += static_cast<std::size_t>(w);
    }
  }
  // the next frame; DeviceError after timeout_s without one, or on a broken frame
  const wire::FrameDecoder& receive(double t_s, int timeout_ms = 20000) {
    for (;;) {
      while (at_ < have_) {
        const auto r = dec_.feed(buf_[at_++]);
        if (r == wire::FrameDecoder::kFrame) return dec_;
        if (r != wire::FrameDecoder::kNeedMore)
          throw DeviceError(name_ + ": a broken frame (CRC or length) at t = " + format_number(t_s) + " s");
      }
      pollfd p{from_, POLLIN, 0};
      const int ready = poll(&p, 1, timeout_ms);
      if (ready == 0)
        throw DeviceError(name_ + ": no answer within " + std::to_string(timeout_ms / 1000) + " s at t = " +
                          format_number(t_s) + " s");
      const ssize_t r = read(from_, buf_, sizeof buf_);
      if (r <= 0) throw DeviceError(name_ + ": the line closed at t = " + format_number(t_s) + " s");
      have_ = static_cast<std::size_t>(r);
      at_ = 0;
    }
  }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  wire::FrameDecoder dec_;
  std::uint8_t buf_[4096];
  std::size_t have_ = 0, at_ = 0;
};

struct Ack {
  int status = 0;
  std::uint32_t calibration_ticks = 0, calibration_instructions = 0;
  std::string message;
};

Ack read_ack(Device& d) {
  const wire::FrameDecoder& f = d.receive(0.0, 60000);
  if (f.type() != wire::kAck || f.size() < 9) throw DeviceError(d.name() + ": expected an 'A' frame");
  Ack a;
  a.status = f.payload()[0];
  std::memcpy(&a.calibration_ticks, f.payload() + 1, 4);
  std::memcpy(&a.calibration_instructions, f.payload() + 5, 4);
  a.message.assign(reinterpret_cast<const char*>(f.payload()) + 9, f.size() - 9);
  return a;
}

wire::CommandFrame read_command(Device& d, double t) {
  const wire::FrameDecoder& f = d.receive(t);
  wire::CommandFrame c;
  if (f.type() != wire::kCommand || !wire::decode_command(f.payload(), f.size(), c)) {
    std::string msg;
    if (f.type() == wire::kAck && f.size() > 9)
      msg = ": " + std::string(reinterpret_cast<const char*>(f.payload()) + 9, f.size() - 9);
    throw DeviceError(d.name() + ": expected a 'C' frame at t = " + format_number(t) + " s" + msg);
  }
  return c;
}

// counters start here (mod 2^32): 2000 counts before they wrap to 0
constexpr std::uint32_t kCounterStart = 0xFFFFFFFFu - 1999u;

// The robot side the device runs, from the scenario's sensing; InvalidInput when the device
// cannot reproduce that sensing.
wire::RobotSideSpec robot_side_of(const Scenario& sc, const SampledPlant& plant) {
  const SensingSpec& s = sc.sensing;
  if (s.pose != PoseSource::kOdometry && s.pose != PoseSource::kFused)
    throw InvalidInput("sensing.pose", to_string(s.pose),
                       "must be odometry or fused: the device measures with its odometry from the counts");
  if (s.velocity != VelocitySource::kEncoders)
    throw InvalidInput("sensing.velocity", to_string(s.velocity), "must be encoders (the device's odometry)");
  if (s.encoders.counts_per_rev <= 0)
    throw InvalidInput("sensing.encoders.counts_per_rev", std::to_string(s.encoders.counts_per_rev),
                       "must be > 0: the device reads counts");
  if (s.noise.any() || s.encoders.velocity_filter_time_constant_s != 0.0)
    throw InvalidInput("sensing.noise", "(set)",
                       "the device's odometry has no measurement noise or velocity filter: leave them out");
  wire::RobotSideSpec side;
  const double r = sc.robot.wheel_radius_m;
  side.counts_per_rev = s.encoders.counts_per_rev;
  side.counter_bits = 32;
  side.wheel_radius_right_m = r * (1.0 + s.odometry.wheel_radius_error + s.odometry.right_wheel_radius_error);
  side.wheel_radius_left_m = r * (1.0 + s.odometry.wheel_radius_error + s.odometry.left_wheel_radius_error);
  side.half_track_m = sc.robot.half_track_m * (1.0 + s.odometry.half_track_error);
  side.initial_pose = plant.true_pose();
  side.initial_velocity = plant.measurement().x2;
  side.fused = s.pose == PoseSource::kFused;
  // Sensors' filter: one increment's quantisation error, and a ring of the latency + 3
  side.quantisation_sd_rad = 2.0 * kPi / static_cast<double>(s.encoders.counts_per_rev) / std::sqrt(6.0);
  side.wheel_increment_relative_sd = s.fused.wheel_increment_relative_sd;
  side.history = static_cast<int>(std::ceil(s.localization.latency_s * sc.control.rate_hz + 1e-9)) + 3;
  side.fix_position_sd_m = s.localization.position_sd_m;
  side.fix_heading_sd_rad = s.localization.heading_sd_rad;
  return side;
}

// this period's 'M' frame: the counters and the fix that arrived (DeviceError for two)
wire::MeasurementFrame frame_of(const SampledPlant& plant, bool fused, const ReferenceSample& ref) {
  wire::MeasurementFrame f;
  f.t_s = plant.time_s();
  f.counts_right = kCounterStart + static_cast<std::uint32_t>(plant.encoder_count_right());
  f.counts_left = kCounterStart + static_cast<std::uint32_t>(plant.encoder_count_left());
  const Sensors& s = plant.sensors();
  if (fused && s.arrivals() > 1)
    throw DeviceError("host: " + std::to_string(s.arrivals()) + " fixes arrived at t = " +
                      format_number(f.t_s) + " s: the 'M' frame carries one");
  if (fused && s.arrivals() == 1) {
    if (s.arrival(0).steps_ago > 255) throw DeviceError("host: a fix more than 255 periods late");
    f.has_fix = true;
    f.fix_steps_ago = static_cast<std::uint8_t>(s.arrival(0).steps_ago);
    f.fix = s.arrival(0).z;
  }
  f.ref = ref;
  return f;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

double position_error(const Pose& q, const ReferenceSample& r) { return std::hypot(q.x - r.x, q.y - r.y); }

int usage(const char* why) {
  std::fprintf(stderr, "nhtrack_pil_host: %s\nusage: nhtrack_pil_host --scenario NAME_OR_FILE [--set KEY=VALUE]... "
               "--device CMD [--twin CMD] [--json FILE] [--param-value INDEX=VALUE] "
               "[--robot-param-value INDEX=VALUE]\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  signal(SIGPIPE, SIG_IGN);  // a device that died is a DeviceError (write fails), not a silent end
  std::string scenario, device_cmd, twin_cmd, json_path;
  std::vector<Override> sets;
  std::vector<std::pair<int, double>> param_values, robot_values;  // (index, value) to replace
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (i + 1 >= argc) return usage(("option " + a + " needs a value").c_str());
      const std::string v = argv[++i];
      if (a == "--scenario") scenario = v;
      else if (a == "--set") sets.push_back(parse_override(v));
      else if (a == "--device") device_cmd = v;
      else if (a == "--twin") twin_cmd = v;
      else if (a == "--json") json_path = v;
      else if (a == "--param-value" || a == "--robot-param-value") {
        // INDEX=VALUE, 0 <= INDEX < the values it counts among
        const bool robot = a == "--robot-param-value";
        const int limit = robot ? wire::kRobotSideValues : wire::kMaxParamValues;
        const auto eq = v.find('=');
        std::size_t used = 0, value_used = 0;
        int index = -1;
        double value = 0.0;
        try {
          index = std::stoi(v.substr(0, eq), &used);
          value = std::stod(v.substr(eq + 1), &value_used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (eq == std::string::npos || used != eq || value_used != v.size() - eq - 1 || index < 0 ||
            index >= limit)
          return usage((a + ": " + v + ": must be INDEX=VALUE with 0 <= INDEX < " + std::to_string(limit) +
                        (robot ? " (the robot side's values)" : "")).c_str());
        (robot ? robot_values : param_values).emplace_back(index, value);
      }
      else return usage(("unknown option " + a).c_str());
    }
    if (scenario.empty() || device_cmd.empty()) return usage("--scenario and --device are required");
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "nhtrack_pil_host: %s\n", e.what());
    return 2;
  }

  try {
    const Scenario sc = load_scenario(scenario, sets);
    SampledPlant plant(sc), plant_b(sc);
    Controller ctl(sc, plant.torque_limit_n_m()), ctl_b(sc, plant_b.torque_limit_n_m());
    const wire::RobotSideSpec side = robot_side_of(sc, plant);

    // the parameters, to the device (and the twin)
    std::vector<double> values(wire::kMaxParamValues);
    const int n = wire::encode_params(ctl.params(), ctl.state(), values.data(), side);
    if (n < 0) throw DeviceError("params: more than kMaxParamValues values");
    for (const auto& [index, value] : param_values) {
      if (index >= n) return usage(("--param-value: index " + std::to_string(index) + ": beyond the " +
                                    std::to_string(n) + " values").c_str());
      values[static_cast<std::size_t>(index)] = value;
    }
    for (const auto& [index, value] : robot_values)  // (the index was checked: < kRobotSideValues)
      values[static_cast<std::size_t>(n - wire::kRobotSideValues + index)] = value;
    Device dev("device", device_cmd);
    std::unique_ptr<Device> twin;
    if (!twin_cmd.empty()) twin = std::make_unique<Device>("twin", twin_cmd);
    const auto* pbytes = reinterpret_cast<const std::uint8_t*>(values.data());
    dev.send(wire::kParams, pbytes, static_cast<std::size_t>(n) * 8);
    const Ack ack = read_ack(dev);
    if (twin) twin->send(wire::kParams, pbytes, static_cast<std::size_t>(n) * 8);
    const Ack twin_ack = twin ? read_ack(*twin) : Ack{};
    if (ack.status != 0 || twin_ack.status != 0) {
      std::fprintf(stderr, "nhtrack_pil_host: the device refused the parameters: %s\n",
                   (ack.status != 0 ? ack.message : twin_ack.message).c_str());
      return 2;
    }

    ControllerOutput out, out_b;
    std::string err;
    long steps = 0, twin_identical = 0;
    double max_tau_vs_double = 0.0, max_tau_vs_twin = 0.0, max_pose_vs_double = 0.0;
    double max_heading_vs_double = 0.0, sum_sq_err = 0.0, final_err = 0.0, max_err_last = 0.0;
    double max_theta_hat_rel_vs_double = 0.0;
    // after the first minute (or half the run): the settled error of each loop
    const double warm_s = std::min(60.0, 0.5 * sc.duration_s);
    double max_err_settled = 0.0, max_err_settled_b = 0.0, final_err_b = 0.0;
    std::uint64_t ticks_sum = 0, est_ticks_sum = 0;
    std::uint32_t ticks_max = 0, est_ticks_max = 0, alloc_max = 0, stack_max = 0;
    long fixes_sent = 0;
    int device_status_bad = 0;
    const double t_end = sc.duration_s;
    std::uint8_t payload[wire::kMeasurementBytes];
    while (true) {
      const Measurement& m = plant.measurement();
      const double t = plant.time_s();
      // the double controller on the sensors' measurement (the same counts and fixes, in
      // double): its reference sample is streamed
      if (ctl.update({t, m.pose, m.x2}, out) != Status::kOk)
        throw DeviceError("host: the double controller refused the measurement at t = " + format_number(t) + " s");
      const wire::MeasurementFrame f = frame_of(plant, side.fused, out.ref);
      if (f.has_fix) ++fixes_sent;
      wire::encode_measurement(f, payload);
      dev.send(wire::kMeasurement, payload, sizeof payload);
      if (twin) twin->send(wire::kMeasurement, payload, sizeof payload);
      const wire::CommandFrame c = read_command(dev, t);
      if (c.status != 0) ++device_status_bad;
      if (twin) {
        const wire::CommandFrame tc = read_command(*twin, t);
        if (same_bits(c.right_n_m, tc.right_n_m) && same_bits(c.left_n_m, tc.left_n_m)) ++twin_identical;
        max_tau_vs_twin = std::max({max_tau_vs_twin, std::abs(double(c.right_n_m) - tc.right_n_m),
                                    std::abs(double(c.left_n_m) - tc.left_n_m)});
      }
      ++steps;
      ticks_sum += c.update_ticks;
      ticks_max = std::max(ticks_max, c.update_ticks);
      est_ticks_sum += c.estimator_ticks;
      est_ticks_max = std::max(est_ticks_max, c.estimator_ticks);
      alloc_max = std::max(alloc_max, c.allocated_bytes);
      stack_max = std::max(stack_max, c.stack_bytes);
      max_tau_vs_double = std::max({max_tau_vs_double, std::abs(c.right_n_m - out.wheels.right_n_m),
                                    std::abs(c.left_n_m - out.wheels.left_n_m)});
      for (int i = 0; i < 2; ++i)
        max_theta_hat_rel_vs_double =
            std::max(max_theta_hat_rel_vs_double,
                     std::abs(c.theta_hat[i] - out.theta_hat(i)) / std::max(1e-9, std::abs(out.theta_hat(i))));
      // the true tracking error of the device's run
      const double e = position_error(plant.true_pose(), out.ref);
      sum_sq_err += e * e;
      final_err = e;
      if (t >= t_end - 10.0) max_err_last = std::max(max_err_last, e);
      if (t >= warm_s) max_err_settled = std::max(max_err_settled, e);
      // the closed loop of the double controller, for the difference of the two runs
      const Measurement& mb = plant_b.measurement();
      if (ctl_b.update({plant_b.time_s(), mb.pose, mb.x2}, out_b) != Status::kOk)
        throw DeviceError("host: the double controller (closed loop) refused a measurement at t = " + format_number(t) + " s");
      const Pose qa = plant.true_pose(), qb = plant_b.true_pose();
      final_err_b = position_error(qb, out_b.ref);
      if (plant_b.time_s() >= warm_s) max_err_settled_b = std::max(max_err_settled_b, final_err_b);
      max_pose_vs_double = std::max(max_pose_vs_double, std::hypot(qa.x - qb.x, qa.y - qb.y));
      max_heading_vs_double = std::max(max_heading_vs_double, std::abs(qa.theta - qb.theta));
      if (plant.step_index() == plant.steps_total()) break;
      if (plant.step({c.right_n_m, c.left_n_m}, err) != Status::kOk)
        throw DeviceError("plant: " + err);
      if (plant_b.step(out_b.wheels, err) != Status::kOk) throw DeviceError("plant (double loop): " + err);
    }
    dev.send(wire::kEnd, nullptr, 0);
    if (twin) twin->send(wire::kEnd, nullptr, 0);
    const int dev_exit = dev.finish();
    const int twin_exit = twin ? twin->finish() : 0;

    nlohmann::json j;
    j["scenario"] = scenario;
    j["steps"] = steps;
    j["duration_s"] = t_end;
    j["device_exit_status"] = dev_exit;
    j["device_refused_measurements"] = device_status_bad;
    j["final_position_error_m"] = final_err;
    j["max_position_error_last_10_s_m"] = max_err_last;
    j["rms_position_error_m"] = std::sqrt(sum_sq_err / static_cast<double>(steps));
    j["settled_after_s"] = warm_s;
    j["max_position_error_settled_m"] = max_err_settled;
    j["double_closed_loop"] = {{"final_position_error_m", final_err_b},
                               {"max_position_error_settled_m", max_err_settled_b}};
    j["max_torque_difference_vs_double_n_m"] = max_tau_vs_double;
    j["max_relative_estimate_difference_vs_double"] = max_theta_hat_rel_vs_double;
    j["max_position_difference_vs_double_closed_loop_m"] = max_pose_vs_double;
    j["max_heading_difference_vs_double_closed_loop_rad"] = max_heading_vs_double;
    j["allocated_bytes_after_setup_max"] = alloc_max;
    j["stack_bytes_max"] = stack_max;  // the board's high-water mark since reset (0: not measured)
    j["update_ticks_mean"] = static_cast<double>(ticks_sum) / static_cast<double>(steps);
    j["update_ticks_max"] = ticks_max;
    j["estimator_ticks_mean"] = static_cast<double>(est_ticks_sum) / static_cast<double>(steps);
    j["estimator_ticks_max"] = est_ticks_max;
    j["fused"] = side.fused;
    j["fixes_sent"] = fixes_sent;
    j["calibration_ticks"] = ack.calibration_ticks;
    j["calibration_instructions"] = ack.calibration_instructions;
    if (ack.calibration_ticks > 0) {
      const double ipt = static_cast<double>(ack.calibration_instructions) / ack.calibration_ticks;
      j["instructions_per_tick"] = ipt;
      j["instructions_per_update_mean"] = ipt * static_cast<double>(ticks_sum) / static_cast<double>(steps);
      j["instructions_per_update_max"] = ipt * ticks_max;
      j["instructions_per_estimator_mean"] = ipt * static_cast<double>(est_ticks_sum) / static_cast<double>(steps);
      j["instructions_per_estimator_max"] = ipt * est_ticks_max;
    }
    const Vec4 th = ctl.state().theta_hat;
    j["theta_hat_final_double"] = {th(0), th(1)};
    if (twin) {
      j["twin_exit_status"] = twin_exit;
      j["twin_steps_bit_identical"] = twin_identical;
      j["twin_max_torque_difference_n_m"] = max_tau_vs_twin;
    }
    const std::string text = j.dump(1);
    std::printf("%s\n", text.c_str());
    if (!json_path.empty()) std::ofstream(json_path) << text << "\n";
    return dev_exit == 0 && twin_exit == 0 && device_status_bad == 0 ? 0 : 1;
  } catch (const InvalidInput& e) {
    std::fprintf(stderr, "nhtrack_pil_host: %s\n", e.what());
    return 2;
  } catch (const DeviceError& e) {
    std::fprintf(stderr, "nhtrack_pil_host: %s\n", e.what());
    return 1;
  }
}
