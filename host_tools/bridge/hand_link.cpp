// The bridge's side of the CAN bus (see hand_link.hpp).
#include "host_tools/bridge/hand_link.hpp"

#include "control/kinematics/finger_kinematics.hpp"
#include "firmware/canopen/object_table.hpp"
#include "host_tools/bridge/bridge_error.hpp"
#include "host_tools/canopen/nmt_master.hpp"
#include "host_tools/canopen/sdo_client.hpp"

namespace phalanx::bridge {

namespace pdo = canopen::pdo;

namespace {

constexpr std::uint32_t kCobEmcyBase = 0x80;
constexpr std::uint32_t kCobNodeMask = 0x7F;
constexpr std::uint8_t kRpdo1Length = 6;
constexpr std::uint8_t kRpdo2Length = 1;

/// RPDO1 raw value of an angle, one LSB inwards when rounding would leave [lo, hi].
std::int16_t inward(double angle, double lo, double hi) {
  std::int16_t raw = pdo::to_raw(static_cast<float>(angle), pdo::kAngleLsb);
  if (pdo::from_raw(raw, pdo::kAngleLsb) > static_cast<float>(hi)) raw = static_cast<std::int16_t>(raw - 1);
  if (pdo::from_raw(raw, pdo::kAngleLsb) < static_cast<float>(lo)) raw = static_cast<std::int16_t>(raw + 1);
  return raw;
}

}  // namespace

std::array<double, 3> joints_of_motors(const std::array<float, 3>& q) {
  const control::Vec3<float> t = control::motor_to_joint(control::Vec3<float>(q[0], q[1], q[2]));
  return {static_cast<double>(t(0)), static_cast<double>(t(1)), static_cast<double>(t(2))};
}

HandLink::HandLink(host::HostBus& bus, const board::sim_hand::HandDescription& hand) : bus_(bus) {
  for (std::size_t i = 0; i < hand.fingers.size(); ++i) {
    FingerLink f;
    f.name = hand.fingers[i].name;
    f.node = hand.fingers[i].node;
    fingers_.push_back(f);
    finger_of_node_[f.node & kCobNodeMask] = static_cast<std::int16_t>(i + 1);
  }
}

void HandLink::prepare() {
  for (FingerLink& f : fingers_) {
    const std::string who = "node " + std::to_string(f.node) + " (" + f.name + ")";
    try {
      const host::FingerState s = host::read_finger_state(bus_, f.node);
      f.ranges = s.ranges;
      f.heartbeat_timeout_s = s.heartbeat_timeout_s;
      f.telemetry.mode = static_cast<std::uint8_t>(s.mode);
      f.telemetry.fault = static_cast<std::uint8_t>(s.fault);
      host::SdoClient sdo(bus_, f.node);
      f.param_crc = sdo.read_u32(canopen::kParamSetIndex, canopen::param_set_sub::kCommittedCrc);
    } catch (const std::exception& e) {  // NotAFinger, SdoError (absent), a set that does not parse
      throw BridgeError(who + ": " + e.what() + "; nothing sent");
    }
  }
}

void HandLink::start() {
  host::NmtMaster nmt(bus_);
  for (const FingerLink& f : fingers_) nmt.start(f.node);
}

std::optional<std::size_t> HandLink::handle(const drivers::CanFrame& f) {
  ++counters_.frames_rx;
  if (tap_) tap_(f, false);
  if (f.extended || f.rtr) return std::nullopt;
  const std::int16_t slot = finger_of_node_[f.id & kCobNodeMask];
  if (slot == 0) return std::nullopt;
  const auto i = static_cast<std::size_t>(slot - 1);
  FingerLink& finger = fingers_[i];
  const std::uint32_t base = f.id & ~kCobNodeMask;
  const std::span<const std::uint8_t> data(f.data.data(), f.len);
  if (base == kCobEmcyBase) {
    ++finger.emcy_frames;
    if (f.len >= 2) finger.last_emcy_code = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8U));
    return std::nullopt;
  }
  for (std::uint8_t n = 1; n <= pdo::kTpdoCount; ++n) {
    const pdo::PdoSpec* spec = pdo::find(pdo::Direction::transmit, n);
    if (spec == nullptr || spec->cob_base != base) continue;
    if (!pdo::unpack(*spec, data, finger.telemetry)) return std::nullopt;
    ++finger.tpdo_frames;
    return (n == 1 || n == 4) ? std::optional<std::size_t>(i) : std::nullopt;
  }
  return std::nullopt;
}

void HandLink::send(const drivers::CanFrame& f) {
  try {
    bus_.send(f);
    ++counters_.frames_tx;
    if (tap_) tap_(f, true);
  } catch (const host::BusError& e) {
    ++counters_.send_errors;
    counters_.last_error = e.what();
  }
}

void HandLink::send_reference(std::size_t finger, const std::array<double, 3>& theta) {
  const FingerLink& fl = fingers_[finger];
  drivers::CanFrame f;
  f.id = canopen::kCobRpdo1Base + fl.node;
  f.len = kRpdo1Length;
  for (std::size_t a = 0; a < 3; ++a) {
    pdo::put_i16(f.data.data() + 2 * a, inward(theta[a], fl.ranges.lo[a], fl.ranges.hi[a]));
  }
  send(f);
}

void HandLink::send_command(std::size_t finger, std::uint8_t command) {
  drivers::CanFrame f;
  f.id = canopen::kCobRpdo2Base + fingers_[finger].node;
  f.len = kRpdo2Length;
  f.data[0] = command;
  send(f);
}

void HandLink::poll_slow(const std::function<void(const drivers::CanFrame&)>& on_frame) {
  if (fingers_.empty()) return;
  FingerLink& f = fingers_[next_poll_];
  const std::size_t k = next_value_;
  next_value_ = (next_value_ + 1) % kSlowValues;
  if (next_value_ == 0) next_poll_ = (next_poll_ + 1) % fingers_.size();
  host::SdoClient sdo(bus_, f.node);
  sdo.set_listener(on_frame);
  constexpr std::size_t kFirstTemperature = 1;
  constexpr std::size_t kFirstCounter = kFirstTemperature + 3;
  try {
    if (k == 0) {
      f.param_crc = sdo.read_u32(canopen::kParamSetIndex, canopen::param_set_sub::kCommittedCrc);
    } else if (k < kFirstCounter) {
      const std::size_t m = k - kFirstTemperature;
      const std::int16_t raw = sdo.read_i16(pdo::kTelemetryIndex, static_cast<std::uint8_t>(pdo::kSubTemperature1 + m));
      f.temperature_c[m] = static_cast<double>(raw) * static_cast<double>(pdo::kTemperatureLsb);
      if (m == 2) f.have_temperature = true;
    } else {
      const auto sub = static_cast<std::uint8_t>(pdo::kSubTec + (k - kFirstCounter));
      switch (sub) {
        case pdo::kSubTec:
          f.can.tec = sdo.read_u8(pdo::kCanCountersIndex, sub);
          break;
        case pdo::kSubRec:
          f.can.rec = sdo.read_u8(pdo::kCanCountersIndex, sub);
          break;
        case pdo::kSubBusOffEvents:
          f.can.bus_off_events = sdo.read_u32(pdo::kCanCountersIndex, sub);
          break;
        case pdo::kSubRxOverruns:
          f.can.rx_overruns = sdo.read_u32(pdo::kCanCountersIndex, sub);
          break;
        default:
          f.can.tx_errors = sdo.read_u32(pdo::kCanCountersIndex, sub);
          f.have_can = true;
          break;
      }
    }
    ++f.slow_reads;
    f.poll_error.clear();
  } catch (const std::exception& e) {
    f.poll_error = e.what();
  }
}

}  // namespace phalanx::bridge
