#pragma once
// Runs the identification sequence of one motor on a finger over CAN and
// uploads its log: the host side of firmware/identify.
//
//   1. the finger must be idle (0x2200 sub 10; the read repeated after a
//      lost frame); NMT start (its PDOs; again with every command repeat);
//   2. the identify command byte (0x03 | motor << 4, | 0x40 guided) on RPDO2, repeated
//      until TPDO1 shows the finger in identify (a lost frame costs one
//      repeat, never a blocked SDO wait while a heartbeat is due);
//   3. while it runs: the heartbeat command byte on RPDO2 every
//      heartbeat_period (the finger's safety.heartbeat_timeout is 20 ms; at
//      4 ms five heartbeats in a row must be lost before it trips); the
//      phase from every TPDO1 status byte; run and samples from 0x2104 by
//      one non-blocking expedited SDO upload every progress_period (one
//      request, one answer: no polling storm);
//   4. the finger leaves identify by itself: idle = done, fault = failed
//      (the reason from the EMCY / TPDO, the sequence's error from 0x2104);
//      a timeout makes the host abort it (idle command: the safe state);
//   5. block upload of 0x2103 (SDO retries on a lost frame), parsed;
//   6. NMT enter pre-operational: the finger is left as it boots.
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "host_tools/bus/host_bus.hpp"
#include "host_tools/canopen/sdo_client.hpp"
#include "host_tools/identify/id_log.hpp"

namespace phalanx::host::identify {

struct IdProgress {
  std::uint8_t phase = 0;  // firmware::IdPhase
  std::uint8_t run = 0;
  std::uint16_t samples = 0;
  Micros elapsed{0};  // bus time since the start
};

struct SessionOptions {
  Micros heartbeat_period{4'000};
  Micros progress_period{250'000};
  Micros command_repeat{50'000};  // the identify command again if the finger has not taken it
  Micros timeout{120'000'000};    // bus time for one motor's sequence
  int upload_retries = 3;         // block uploads of the log after a failed one
  int read_retries = 3;           // SDO reads (the finger's mode) after a lost request or answer
  bool guided = false;            // a person finds the workspace (guided_negative / guided_positive phases)
  SdoClientOptions sdo{};
  std::function<void(const IdProgress&)> on_progress;  // every change of phase, run or samples
};

struct MotorRun {
  bool ok = false;
  std::string error;  // why not (the finger's reason, or the host's)
  IdLog log;
  Micros duration{0};  // bus time of the sequence (command to end)
  std::uint64_t frames_sent = 0;
  int upload_attempts = 0;
};

/// One motor (0..2) of the finger at `node`. Throws BusError only when the
/// bus itself is gone; everything else is in MotorRun::error.
[[nodiscard]] MotorRun run_motor(HostBus& bus, std::uint8_t node, std::uint8_t motor, const SessionOptions& o);

}  // namespace phalanx::host::identify
