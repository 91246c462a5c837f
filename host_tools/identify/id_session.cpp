#include "host_tools/identify/id_session.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>

#include "firmware/app/commands.hpp"
#include "firmware/app/finger_params.hpp"
#include "firmware/canopen/cia301.hpp"
#include "firmware/canopen/object_table.hpp"
#include "firmware/canopen/pdo_layout.hpp"
#include "firmware/identify/identification.hpp"
#include "host_tools/canopen/nmt_master.hpp"

namespace phalanx::host::identify {
namespace {

namespace pdo = canopen::pdo;
using firmware::Mode;

// CiA 301 expedited SDO upload: request initiate-upload (ccs 2), response
// scs 2 with e = 1, s = 1 (0x43 | (4 - n) << 2); an abort is 0x80.
constexpr std::uint8_t kSdoUploadRequest = 0x40;
constexpr std::uint8_t kSdoUploadExpeditedMask = 0xE3;
constexpr std::uint8_t kSdoUploadExpedited = 0x43;

drivers::CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  drivers::CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t k = 0;
  for (const std::uint8_t b : bytes) f.data[k++] = b;
  return f;
}

/// What the frames of one node tell while the sequence runs.
struct Observed {
  std::optional<Mode> mode;
  std::uint8_t phase = 0;
  std::uint8_t fault = 0;
  std::uint8_t id_error = 0;
  std::uint8_t run = 0;
  std::uint16_t samples = 0;
  bool emcy = false;

  void feed(const drivers::CanFrame& f, std::uint8_t node) {
    if (f.id == canopen::kCobTpdo1Base + node && f.len >= 8) {
      status(f.data[6], f.data[7]);
    } else if (f.id == canopen::kCobTpdo4Base + node && f.len >= 20) {
      status(f.data[18], f.data[19]);
    } else if (f.id == canopen::kCobTpdo2Base + node && f.len >= 7) {
      fault = f.data[6];
    } else if (f.id == canopen::kCobEmcyBase + node && f.len >= 5 && f.data[3] != 0U) {
      fault = f.data[3];
      id_error = f.data[4];
      emcy = true;
    } else if (f.id == canopen::kCobSdoTxBase + node && f.len == 8 &&
               (f.data[0] & kSdoUploadExpeditedMask) == kSdoUploadExpedited &&
               f.data[1] == (canopen::kIdProgressIndex & 0xFFU) && f.data[2] == (canopen::kIdProgressIndex >> 8U)) {
      namespace ip = canopen::id_progress_sub;
      switch (f.data[3]) {
        case ip::kRun:
          run = f.data[4];
          break;
        case ip::kSamples:
          samples = static_cast<std::uint16_t>(f.data[4] | (f.data[5] << 8U));
          break;
        case ip::kError:
          id_error = f.data[4];
          break;
        default:
          break;
      }
    }
  }
  void status(std::uint8_t m, std::uint8_t s) {
    if (m < firmware::kModeCount) mode = static_cast<Mode>(m);
    phase = static_cast<std::uint8_t>(s >> pdo::kStatusIdPhaseShift);
  }
};

std::string fault_text(const Observed& ob) {
  std::string t =
      "the finger faulted: " + std::string(firmware::to_string(static_cast<firmware::FaultReason>(ob.fault)));
  if (ob.fault == static_cast<std::uint8_t>(firmware::FaultReason::identification_failed)) {
    t += " (" + error_name(ob.id_error) + ")";
    const firmware::FirmwareParams defaults{};
    const firmware::IdentificationConfig& c = defaults.identify;
    if (ob.id_error == static_cast<std::uint8_t>(firmware::IdError::workspace_too_small)) {
      char why[200];
      std::snprintf(why, sizeof why,
                    ": the stops found are closer than the smallest useful set of velocity levels needs, "
                    "2 margin + 4 stall_velocity (N ts / log_spread + accel_time + settle_time) = %.3f rad with "
                    "the default parameters",
                    static_cast<double>(firmware::identification_min_span(c, defaults.controller.sample_period)));
      t += why;
    } else if (ob.id_error == static_cast<std::uint8_t>(firmware::IdError::no_breakaway)) {
      char why[200];
      std::snprintf(why, sizeof why,
                    ": the search could not move the motor off its lower end; its stiction is above kt "
                    "search_pwm_max (%.2f N m with the default parameters)",
                    static_cast<double>(defaults.controller.actuator.kt * c.search_pwm_max));
      t += why;
    }
  }
  return t;
}

}  // namespace

MotorRun run_motor(HostBus& bus, std::uint8_t node, std::uint8_t motor, const SessionOptions& o) {
  MotorRun out;
  SdoClient sdo(bus, node, o.sdo);
  // 1. idle? (a read: repeated when its request or answer was lost on the bus)
  for (int attempt = 0;; ++attempt) {
    try {
      const std::uint8_t mode = sdo.read_u8(pdo::kTelemetryIndex, pdo::kSubMode);
      if (mode != static_cast<std::uint8_t>(Mode::idle)) {
        const std::uint8_t fault = sdo.read_u8(pdo::kTelemetryIndex, pdo::kSubFault);
        out.error = "the finger is in mode " +
                    std::string(mode < firmware::kModeCount ? firmware::to_string(static_cast<Mode>(mode)) : "?") +
                    (fault != 0U ? " (fault " +
                                       std::string(firmware::to_string(static_cast<firmware::FaultReason>(fault))) + ")"
                                 : std::string()) +
                    ", not idle: nothing was started";
        return out;
      }
      break;
    } catch (const SdoError& e) {
      if (attempt < o.read_retries) continue;
      out.error = std::string("cannot read the finger's mode: ") + e.what();
      return out;
    }
  }
  NmtMaster nmt(bus);
  nmt.start(node);

  // 2./3. start, heartbeats, progress
  const auto command = static_cast<std::uint8_t>(unsigned{pdo::kCommandIdentify} | (unsigned{motor} << 4U) |
                                                 (o.guided ? unsigned{pdo::kCommandIdentifyGuided} : 0U));
  const drivers::CanFrame start_frame = frame(canopen::kCobRpdo2Base + node, {command});
  const drivers::CanFrame heartbeat = frame(canopen::kCobRpdo2Base + node, {pdo::kCommandHeartbeat});
  const Micros t0 = bus.now();
  Observed ob;
  bool started = false;
  Micros next_heartbeat = t0, next_progress = t0 + o.progress_period, next_command = t0;
  std::uint8_t progress_sub = canopen::id_progress_sub::kRun;
  IdProgress last{0xFF, 0xFF, 0xFFFF, {}};
  bool finished = false;
  while (!finished) {
    const Micros now = bus.now();
    if (now - t0 > o.timeout) {
      bus.send(frame(canopen::kCobRpdo2Base + node, {pdo::kCommandIdle}));  // abort: the safe state
      ++out.frames_sent;
      out.error = "timeout after " + duration_text(o.timeout) + ": the host aborted the sequence";
      break;
    }
    if (!started && now >= next_command) {
      // NMT start again too: if it was lost the finger is still
      // pre-operational and takes no RPDO (both are idempotent).
      if (now > t0) {
        nmt.start(node);
        ++out.frames_sent;
      }
      bus.send(start_frame);
      ++out.frames_sent;
      next_command = now + o.command_repeat;
      next_heartbeat = now + o.heartbeat_period;
    }
    // Heartbeats from the command on (harmless while the finger is still
    // idle): the finger counts its timeout from the cycle it took the command.
    if (now >= next_heartbeat) {
      bus.send(heartbeat);
      ++out.frames_sent;
      next_heartbeat = next_heartbeat + o.heartbeat_period;
      if (next_heartbeat <= now) next_heartbeat = now + o.heartbeat_period;
    }
    if (started && now >= next_progress) {
      bus.send(frame(canopen::kCobSdoRxBase + node, {kSdoUploadRequest, canopen::kIdProgressIndex & 0xFFU,
                                                     canopen::kIdProgressIndex >> 8U, progress_sub, 0, 0, 0, 0}));
      ++out.frames_sent;
      progress_sub = progress_sub == canopen::id_progress_sub::kRun ? canopen::id_progress_sub::kSamples
                                                                    : canopen::id_progress_sub::kRun;
      next_progress = now + o.progress_period;
    }
    const Micros due = started ? std::min(next_heartbeat, next_progress) : std::min(next_heartbeat, next_command);
    while (bus.now() < due) {
      const std::optional<drivers::CanFrame> f = bus.receive(due - bus.now());
      if (!f) break;
      ob.feed(*f, node);
    }
    if (!ob.mode) continue;
    if (!started) {
      if (*ob.mode == Mode::identify) started = true;
      if (*ob.mode == Mode::fault) {
        out.error = fault_text(ob);
        break;
      }
      continue;
    }
    if (o.on_progress && (ob.phase != last.phase || ob.run != last.run || ob.samples != last.samples)) {
      last = IdProgress{ob.phase, ob.run, ob.samples, bus.now() - t0};
      o.on_progress(last);
    }
    if (*ob.mode == Mode::idle) {
      finished = true;
    } else if (*ob.mode == Mode::fault) {
      out.error = fault_text(ob);
      break;
    }
  }
  out.duration = bus.now() - t0;

  // 5. the log (also after a failure: it says how far the sequence came)
  if (out.error.empty()) {
    for (int attempt = 0; attempt <= o.upload_retries; ++attempt) {
      ++out.upload_attempts;
      try {
        const std::vector<std::uint8_t> bytes = sdo.block_upload(canopen::kIdLogIndex, 0);
        out.log = parse_id_log(bytes);
        out.ok = true;
        break;
      } catch (const SdoError& e) {
        out.error = std::string("log upload: ") + e.what();
      } catch (const IdLogError& e) {
        out.error = std::string("log: ") + e.what();
        // A log that parses badly after a CRC-checked transfer is the
        // finger's: another upload gives the same.
        break;
      }
    }
    if (out.ok) out.error.clear();
  }
  nmt.enter_pre_operational(node);
  return out;
}

}  // namespace phalanx::host::identify
