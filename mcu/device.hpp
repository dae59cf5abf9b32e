// The controller board's side of the processor-in-the-loop exchange (the frames of
// nhtrack/control/wire.hpp): read frames, build the Controller and the robot side (odometry,
// pose filter: wire::RobotSide) from the 'P' frame, answer each 'M' frame (encoder counts and
// a fix -> the measurement -> Controller::update) with a 'C' frame, stop at 'E'. The same source runs on the emulated
// Cortex-M (mcu/mps2/) and natively on the host (mcu/main_native.cpp), so that the host's
// float controller and the board's are the same code.
#pragma once

#include <cstddef>
#include <cstdint>

namespace nhtrack::device {

// What the board provides. read_byte blocks and returns 0..255, or -1 when the link is closed.
// ticks: a timer that counts up (any rate; 0 if none). allocated: bytes allocated since start.
struct Port {
  void* ctx = nullptr;
  int (*read_byte)(void* ctx) = nullptr;
  void (*write)(void* ctx, const std::uint8_t* data, std::size_t n) = nullptr;
  std::uint32_t (*ticks)(void* ctx) = nullptr;
  std::uint32_t ticks_mask = 0xFFFFFFFFu;  // the timer's width (SysTick: 24 bits)
  std::uint32_t (*allocated)(void* ctx) = nullptr;
  // the deepest the stack has been since reset [bytes] (nullptr: not measured)
  std::uint32_t (*stack_used)(void* ctx) = nullptr;
  // the board's timer ticks and instructions of a calibration loop (0, 0 if not measured),
  // sent with the 'A' frame so that the host converts ticks into instructions
  std::uint32_t calibration_ticks = 0, calibration_instructions = 0;
};

// Runs until an 'E' frame (returns 0) or the link closes or breaks (returns 1).
int run(const Port& port);

}  // namespace nhtrack::device
