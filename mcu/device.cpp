// The controller board's loop (mcu/device.hpp).
#include "device.hpp"

#include <cstring>
#include <new>

#include "nhtrack/control/wire.hpp"
#include "nhtrack/controller.hpp"

// a refused parameter is an ErrorCapture's message here, as on the board
static_assert(!NHTRACK_HAS_EXCEPTIONS, "the device loop is built with -fno-exceptions (mcu/build.sh)");

namespace nhtrack::device {

namespace {

void send(const Port& port, std::uint8_t type, const std::uint8_t* payload, std::size_t n) {
  static std::uint8_t frame[wire::kMaxPayload + wire::kFrameOverhead];
  const std::size_t len = wire::encode_frame(type, payload, n, frame);
  port.write(port.ctx, frame, len);
}

// 'A': status (0 accepted, 1 refused, 2 a frame broken), calibration ticks and
// instructions, then the message (when refused)
void ack(const Port& port, std::uint8_t status, const char* message) {
  static std::uint8_t payload[512];
  payload[0] = status;
  std::memcpy(payload + 1, &port.calibration_ticks, 4);
  std::memcpy(payload + 5, &port.calibration_instructions, 4);
  std::size_t n = message ? std::strlen(message) : 0;
  if (n > sizeof payload - 9) n = sizeof payload - 9;
  if (n) std::memcpy(payload + 9, message, n);
  send(port, wire::kAck, payload, 9 + n);
}

// the controller lives here, built in place from each 'P' frame (no heap)
alignas(Controller) unsigned char storage[sizeof(Controller)];
Controller* controller = nullptr;
wire::RobotSide robot_side;  // odometry and filter: the counts of each 'M' frame -> measurement
double params[wire::kMaxParamValues];

}  // namespace

int run(const Port& port) {
  static wire::FrameDecoder decoder;
  std::uint32_t baseline = 0;
  for (;;) {
    const int b = port.read_byte(port.ctx);
    if (b < 0) return 1;
    const auto r = decoder.feed(static_cast<std::uint8_t>(b));
    if (r == wire::FrameDecoder::kBadCrc || r == wire::FrameDecoder::kTooLong) {
      ack(port, 2, r == wire::FrameDecoder::kBadCrc ? "frame: bad CRC" : "frame: too long");
      continue;
    }
    if (r != wire::FrameDecoder::kFrame) continue;
    const std::uint8_t* in = decoder.payload();
    const std::size_t n = decoder.size();
    switch (decoder.type()) {
      case wire::kParams: {
        if (controller) controller->~Controller();
        controller = nullptr;
        const int count = static_cast<int>(n / 8);
        if (n % 8 != 0 || count > wire::kMaxParamValues) {
          ack(port, 1, "params: not a whole number of binary64 values, or too many");
          break;
        }
        std::memcpy(params, in, n);
        wire::ParamsSpec spec;
        const char* why = nullptr;
        if (!wire::decode_params(params, count, spec, why)) {
          ack(port, 1, why);
          break;
        }
        // the parameter checks: InvalidInput's message, in an ErrorCapture without exceptions
        ErrorCapture check;
        controller = new (storage) Controller(wire::make_controller_params(spec), wire::initial_state_of(spec));
        if (!check.failed() && controller->valid()) robot_side.set_up(spec.robot_side);
        if (check.failed() || !controller->valid()) {
          ack(port, 1, check.failed() ? check.message().c_str() : "params: the controller is not valid");
          controller->~Controller();
          controller = nullptr;
          break;
        }
        baseline = port.allocated ? port.allocated(port.ctx) : 0;
        ack(port, 0, nullptr);
        break;
      }
      case wire::kMeasurement: {
        wire::MeasurementFrame f;
        wire::CommandFrame c;
        ControllerMeasurement m;
        const bool decoded = controller && wire::decode_measurement(in, n, f);
        // the robot side's ticks: the odometry and the filter alone (not the frame's decoding)
        const std::uint32_t t0 = port.ticks ? port.ticks(port.ctx) : 0;
        const bool measured = decoded && robot_side.measure(f, m) == Status::kOk;
        const std::uint32_t t1 = port.ticks ? port.ticks(port.ctx) : 0;
        if (!measured) {
          c.status = static_cast<std::uint8_t>(Status::kInvalidMeasurement);
        } else {
          static ControllerOutput out;
          const Status s = controller->update(m, f.ref, out);
          const std::uint32_t t2 = port.ticks ? port.ticks(port.ctx) : 0;
          c = wire::command_of(s, out);
          c.update_ticks = (t2 - t1) & port.ticks_mask;
          c.estimator_ticks = (t1 - t0) & port.ticks_mask;
        }
        c.allocated_bytes = (port.allocated ? port.allocated(port.ctx) : 0) - baseline;
        c.stack_bytes = port.stack_used ? port.stack_used(port.ctx) : 0;
        std::uint8_t payload[wire::kCommandBytes];
        wire::encode_command(c, payload);
        send(port, wire::kCommand, payload, sizeof payload);
        break;
      }
      case wire::kEnd:
        return 0;
      default:
        ack(port, 2, "frame: unknown type");
        break;
    }
  }
}

}  // namespace nhtrack::device
