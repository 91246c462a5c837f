#pragma once
// The fixed PDO layout of a finger: which signals travel in which PDO, at
// which byte offset, with which scaling. One table, used by the finger (to
// pack telemetry and unpack references), by the host (to decode them), by
// the DBC writer and the EDS writer, and by the bus budget. The choice of
// layout and default rates comes from the bus budget (docs/canopen.md).
//
// Scaling (all little-endian two's complement int16, saturated on packing):
//   angle      1 LSB = 1e-4 rad      (+-3.2767 rad)
//   velocity   1 LSB = 1e-3 rad/s    (+-32.767 rad/s)
//   torque     1 LSB = 1e-3 N m      (+-32.767 N m)
//
// PDO contents (bytes):
//   TPDO1 0x180+n  8  q1 q2 q3 (angle), mode (u8), status (u8)
//   TPDO2 0x280+n  7  qd1 qd2 qd3 (velocity), fault (u8)
//   TPDO3 0x380+n  6  tau_dist tau_abd tau_flex (torque)
//   TPDO4 0x480+n 20  CAN FD: q1..3, qd1..3, tau1..3, mode, status
//   RPDO1 0x200+n  6  theta_ref dist abd flex (angle)
//   RPDO2 0x300+n  1  command (u8, see kCommand*)
// status bits: 0 outputs enabled, 1 fault latched, 2 a reference was
// accepted since the previous TPDO1, 4..7 identification phase.
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware/canopen/cia301.hpp"

namespace phalanx::canopen::pdo {

inline constexpr float kAngleLsb = 1.0e-4F;     // rad
inline constexpr float kVelocityLsb = 1.0e-3F;  // rad/s
inline constexpr float kTorqueLsb = 1.0e-3F;    // N m
inline constexpr float kTemperatureLsb = 0.1F;  // degC (0x2200 sub 13..15, SDO only)

// Application objects (docs/canopen.md, "Application objects").
inline constexpr std::uint16_t kTelemetryIndex = 0x2200;
inline constexpr std::uint16_t kReferenceIndex = 0x2201;
inline constexpr std::uint16_t kCommandIndex = 0x2202;
inline constexpr std::uint16_t kCommandResultIndex = 0x2203;
inline constexpr std::uint16_t kCanCountersIndex = 0x2204;  // the node's CAN controller counters (SDO only)

// Sub-indices of 0x2200.
inline constexpr std::uint8_t kSubQ1 = 1;
inline constexpr std::uint8_t kSubQd1 = 4;
inline constexpr std::uint8_t kSubTau1 = 7;
inline constexpr std::uint8_t kSubMode = 10;
inline constexpr std::uint8_t kSubStatus = 11;
inline constexpr std::uint8_t kSubFault = 12;
inline constexpr std::uint8_t kSubTemperature1 = 13;  // 13..15: motor temperatures (on no PDO)
inline constexpr std::uint8_t kTelemetryHighestSub = 15;

// Sub-indices of 0x2204 (drivers::CanErrorCounters as the node last read them).
inline constexpr std::uint8_t kSubTec = 1;
inline constexpr std::uint8_t kSubRec = 2;
inline constexpr std::uint8_t kSubBusOffEvents = 3;
inline constexpr std::uint8_t kSubRxOverruns = 4;
inline constexpr std::uint8_t kSubTxErrors = 5;
inline constexpr std::uint8_t kCanCountersHighestSub = 5;

// Command byte (RPDO2 / 0x2202).
inline constexpr std::uint8_t kCommandHeartbeat = 0x00;
inline constexpr std::uint8_t kCommandIdle = 0x01;
inline constexpr std::uint8_t kCommandRun = 0x02;
inline constexpr std::uint8_t kCommandIdentify = 0x03;        // | motor << 4 (motor 0..2)
inline constexpr std::uint8_t kCommandIdentifyGuided = 0x40;  // | kCommandIdentify: a person finds the workspace
inline constexpr std::uint8_t kCommandClearFault = 0x80;

// Status bits (TPDO1 / 0x2200 sub 11).
inline constexpr std::uint8_t kStatusOutputsEnabled = 0x01;
inline constexpr std::uint8_t kStatusFaultLatched = 0x02;
inline constexpr std::uint8_t kStatusReferenceAccepted = 0x04;
inline constexpr unsigned kStatusIdPhaseShift = 4;

/// One signal of a PDO: where it sits and how to read it.
enum class SignalKind : std::uint8_t { angle, velocity, torque, u8 };

struct Signal {
  std::string_view name;  // DBC signal name
  std::uint16_t index;    // object mapped
  std::uint8_t sub;
  SignalKind kind;
  std::uint8_t offset;  // byte offset in the PDO
  [[nodiscard]] constexpr std::uint8_t bytes() const { return kind == SignalKind::u8 ? 1 : 2; }
  [[nodiscard]] constexpr float scale() const {
    switch (kind) {
      case SignalKind::angle:
        return kAngleLsb;
      case SignalKind::velocity:
        return kVelocityLsb;
      case SignalKind::torque:
        return kTorqueLsb;
      case SignalKind::u8:
        return 1.0F;
    }
    return 1.0F;
  }
  [[nodiscard]] constexpr std::string_view unit() const {
    switch (kind) {
      case SignalKind::angle:
        return "rad";
      case SignalKind::velocity:
        return "rad/s";
      case SignalKind::torque:
        return "N m";
      case SignalKind::u8:
        return "";
    }
    return "";
  }
  /// CiA 301 mapping entry: index << 16 | sub << 8 | length in bits.
  [[nodiscard]] constexpr std::uint32_t mapping() const {
    return static_cast<std::uint32_t>(index) << 16U | static_cast<std::uint32_t>(sub) << 8U |
           static_cast<std::uint32_t>(bytes() * 8U);
  }
};

enum class Direction : std::uint8_t { transmit, receive };  // seen from the finger

/// One PDO: its default COB-ID base (+ node id), its signals and defaults.
struct PdoSpec {
  std::string_view name;  // "TPDO1"
  Direction direction;
  std::uint8_t number;             // 1..4
  std::uint32_t cob_base;          // + node id
  bool fd;                         // needs a CAN FD frame (> 8 bytes)
  std::uint8_t length;             // bytes
  std::uint8_t transmission_type;  // default (0x1800/0x1400 sub 2)
  std::uint16_t event_timer_ms;    // default (TPDO, type 254/255)
  bool enabled_by_default;         // COB-ID valid (bit 31 clear) on a classic bus
  std::span<const Signal> signals;
};

inline constexpr std::array kTpdo1Signals{
    Signal{"q1", kTelemetryIndex, kSubQ1 + 0, SignalKind::angle, 0},
    Signal{"q2", kTelemetryIndex, kSubQ1 + 1, SignalKind::angle, 2},
    Signal{"q3", kTelemetryIndex, kSubQ1 + 2, SignalKind::angle, 4},
    Signal{"mode", kTelemetryIndex, kSubMode, SignalKind::u8, 6},
    Signal{"status", kTelemetryIndex, kSubStatus, SignalKind::u8, 7},
};
inline constexpr std::array kTpdo2Signals{
    Signal{"qd1", kTelemetryIndex, kSubQd1 + 0, SignalKind::velocity, 0},
    Signal{"qd2", kTelemetryIndex, kSubQd1 + 1, SignalKind::velocity, 2},
    Signal{"qd3", kTelemetryIndex, kSubQd1 + 2, SignalKind::velocity, 4},
    Signal{"fault", kTelemetryIndex, kSubFault, SignalKind::u8, 6},
};
inline constexpr std::array kTpdo3Signals{
    Signal{"tau_dist", kTelemetryIndex, kSubTau1 + 0, SignalKind::torque, 0},
    Signal{"tau_abd", kTelemetryIndex, kSubTau1 + 1, SignalKind::torque, 2},
    Signal{"tau_flex", kTelemetryIndex, kSubTau1 + 2, SignalKind::torque, 4},
};
inline constexpr std::array kTpdo4Signals{
    Signal{"q1", kTelemetryIndex, kSubQ1 + 0, SignalKind::angle, 0},
    Signal{"q2", kTelemetryIndex, kSubQ1 + 1, SignalKind::angle, 2},
    Signal{"q3", kTelemetryIndex, kSubQ1 + 2, SignalKind::angle, 4},
    Signal{"qd1", kTelemetryIndex, kSubQd1 + 0, SignalKind::velocity, 6},
    Signal{"qd2", kTelemetryIndex, kSubQd1 + 1, SignalKind::velocity, 8},
    Signal{"qd3", kTelemetryIndex, kSubQd1 + 2, SignalKind::velocity, 10},
    Signal{"tau_dist", kTelemetryIndex, kSubTau1 + 0, SignalKind::torque, 12},
    Signal{"tau_abd", kTelemetryIndex, kSubTau1 + 1, SignalKind::torque, 14},
    Signal{"tau_flex", kTelemetryIndex, kSubTau1 + 2, SignalKind::torque, 16},
    Signal{"mode", kTelemetryIndex, kSubMode, SignalKind::u8, 18},
    Signal{"status", kTelemetryIndex, kSubStatus, SignalKind::u8, 19},
};
inline constexpr std::array kRpdo1Signals{
    Signal{"ref_dist", kReferenceIndex, 1, SignalKind::angle, 0},
    Signal{"ref_abd", kReferenceIndex, 2, SignalKind::angle, 2},
    Signal{"ref_flex", kReferenceIndex, 3, SignalKind::angle, 4},
};
inline constexpr std::array kRpdo2Signals{
    Signal{"command", kCommandIndex, 0, SignalKind::u8, 0},
};

inline constexpr std::uint8_t kTransmissionEvent = 254;  // manufacturer-specific event (event timer)
inline constexpr std::uint8_t kTransmissionAsync = 255;  // device-profile event

inline constexpr std::array kPdos{
    PdoSpec{"TPDO1", Direction::transmit, 1, kCobTpdo1Base, false, 8, kTransmissionEvent, 10, true, kTpdo1Signals},
    PdoSpec{"TPDO2", Direction::transmit, 2, kCobTpdo2Base, false, 7, kTransmissionEvent, 40, true, kTpdo2Signals},
    PdoSpec{"TPDO3", Direction::transmit, 3, kCobTpdo3Base, false, 6, kTransmissionEvent, 40, true, kTpdo3Signals},
    PdoSpec{"TPDO4", Direction::transmit, 4, kCobTpdo4Base, true, 20, kTransmissionEvent, 1, false, kTpdo4Signals},
    PdoSpec{"RPDO1", Direction::receive, 1, kCobRpdo1Base, false, 6, kTransmissionAsync, 0, true, kRpdo1Signals},
    PdoSpec{"RPDO2", Direction::receive, 2, kCobRpdo2Base, false, 1, kTransmissionAsync, 0, true, kRpdo2Signals},
};
inline constexpr std::size_t kTpdoCount = 4;
inline constexpr std::size_t kRpdoCount = 2;

/// The spec of TPDO k / RPDO k (1-based), or nullptr.
[[nodiscard]] constexpr const PdoSpec* find(Direction d, std::uint8_t number) {
  for (const PdoSpec& p : kPdos) {
    if (p.direction == d && p.number == number) return &p;
  }
  return nullptr;
}

// ---- scaling ---------------------------------------------------------------

/// Physical value -> int16 raw (rounded to nearest, saturated; NaN -> 0).
[[nodiscard]] inline std::int16_t to_raw(float value, float lsb) {
  const float x = value / lsb;
  if (!(x == x)) return 0;
  if (x >= 32767.0F) return 32767;
  if (x <= -32768.0F) return -32768;
  return static_cast<std::int16_t>(std::lround(x));
}
[[nodiscard]] constexpr float from_raw(std::int16_t raw, float lsb) { return static_cast<float>(raw) * lsb; }

constexpr void put_i16(std::uint8_t* p, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  p[0] = static_cast<std::uint8_t>(u & 0xFFU);
  p[1] = static_cast<std::uint8_t>(u >> 8U);
}
[[nodiscard]] constexpr std::int16_t get_i16(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(p[0] | (p[1] << 8U)));
}

/// The telemetry of one finger in physical units: what the finger packs and
/// the host unpacks (host: decoded from whichever TPDOs arrived).
struct TelemetryValues {
  std::array<float, 3> q{};    // rad, motor positions (output side)
  std::array<float, 3> qd{};   // rad/s
  std::array<float, 3> tau{};  // N m, joint torques (dist, abd, flex)
  std::uint8_t mode = 0;       // firmware::Mode
  std::uint8_t status = 0;     // kStatus* bits
  std::uint8_t fault = 0;      // firmware::FaultReason
};

/// Packs the signals of `spec` from `t` into `out` (spec.length bytes).
inline void pack(const PdoSpec& spec, const TelemetryValues& t, std::span<std::uint8_t> out) {
  for (const Signal& s : spec.signals) {
    std::uint8_t* p = out.data() + s.offset;
    const unsigned i = static_cast<unsigned>(s.sub - 1U) % 3U;
    switch (s.kind) {
      case SignalKind::angle:
        put_i16(p, to_raw(t.q[i], kAngleLsb));
        break;
      case SignalKind::velocity:
        put_i16(p, to_raw(t.qd[i], kVelocityLsb));
        break;
      case SignalKind::torque:
        put_i16(p, to_raw(t.tau[i], kTorqueLsb));
        break;
      case SignalKind::u8:
        *p = s.sub == kSubMode ? t.mode : (s.sub == kSubStatus ? t.status : t.fault);
        break;
    }
  }
}

/// Unpacks the signals of a TPDO `spec` from `in` into `t` (the others stay).
/// False if `in` is shorter than the PDO.
inline bool unpack(const PdoSpec& spec, std::span<const std::uint8_t> in, TelemetryValues& t) {
  if (in.size() < spec.length) return false;
  for (const Signal& s : spec.signals) {
    const std::uint8_t* p = in.data() + s.offset;
    const unsigned i = static_cast<unsigned>(s.sub - 1U) % 3U;
    switch (s.kind) {
      case SignalKind::angle:
        t.q[i] = from_raw(get_i16(p), kAngleLsb);
        break;
      case SignalKind::velocity:
        t.qd[i] = from_raw(get_i16(p), kVelocityLsb);
        break;
      case SignalKind::torque:
        t.tau[i] = from_raw(get_i16(p), kTorqueLsb);
        break;
      case SignalKind::u8:
        (s.sub == kSubMode ? t.mode : (s.sub == kSubStatus ? t.status : t.fault)) = *p;
        break;
    }
  }
  return true;
}

/// RPDO1: joint reference (dist, abd, flex) in rad.
inline void pack_reference(const std::array<float, 3>& theta, std::span<std::uint8_t, 6> out) {
  for (std::size_t i = 0; i < 3; ++i) put_i16(out.data() + 2 * i, to_raw(theta[i], kAngleLsb));
}
[[nodiscard]] inline std::array<float, 3> unpack_reference(std::span<const std::uint8_t, 6> in) {
  std::array<float, 3> theta{};
  for (std::size_t i = 0; i < 3; ++i) theta[i] = from_raw(get_i16(in.data() + 2 * i), kAngleLsb);
  return theta;
}

}  // namespace phalanx::canopen::pdo
