#pragma once
// The object dictionary's fixed objects (everything but the parameter range
// 0x2000.., which parameter_objects.hpp generates): index, name, object
// code, and per sub-index name, type, access, PDO mapping and where its
// default comes from. One table for the finger's dictionary (types and
// access of info()) and the EDS writer (host_tools/canopen/eds_writer.*),
// so that the two cannot disagree. Values live in the dictionary.
#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware/app/finger_params.hpp"
#include "firmware/canopen/cia301.hpp"
#include "firmware/canopen/node_config.hpp"
#include "firmware/canopen/object_access.hpp"
#include "firmware/canopen/pdo_engine.hpp"
#include "firmware/canopen/pdo_layout.hpp"
#include "firmware/params/parameter_image.hpp"

namespace phalanx::canopen {

/// CiA 306 object codes.
enum class ObjectCode : std::uint8_t { var = 0x7, array = 0x8, record = 0x9 };

/// Where the default (EDS DefaultValue, and the value after reset) comes from.
enum class DefaultKind : std::uint8_t {
  none,       // no default (domain, write-only command, live value)
  value,      // SubDesc::value
  node_id,    // SubDesc::value + node id
  heartbeat,  // CanopenNodeConfig::heartbeat_ms
  vendor,     // CanopenNodeConfig identity ...
  product,
  revision,
  serial,
  device_name,
  hardware_version,
  software_version,
  pdo,  // from pdo_layout.hpp (COB-ID, type, inhibit, event timer, mapping)
};

struct SubDesc {
  std::uint8_t sub;
  std::string_view name;
  DataType type;
  Access access;
  bool pdo_mappable = false;
  DefaultKind kind = DefaultKind::none;
  std::uint32_t value = 0;
};

struct ObjectDesc {
  std::uint16_t index;
  std::string_view name;
  ObjectCode code;
  std::span<const SubDesc> subs;
  [[nodiscard]] constexpr const SubDesc* find(std::uint8_t sub) const {
    for (const SubDesc& s : subs) {
      if (s.sub == sub) return &s;
    }
    return nullptr;
  }
};

// Indices of the parameter-set and application objects.
inline constexpr std::uint16_t kParamSetIndex = 0x2100;
inline constexpr std::uint16_t kParamImageIndex = 0x2101;
inline constexpr std::uint16_t kStagingImageIndex = 0x2102;
inline constexpr std::uint16_t kIdLogIndex = 0x2103;
inline constexpr std::uint16_t kIdProgressIndex = 0x2104;

namespace id_progress_sub {
inline constexpr std::uint8_t kPhase = 1;
inline constexpr std::uint8_t kRun = 2;
inline constexpr std::uint8_t kSamples = 3;
inline constexpr std::uint8_t kError = 4;
inline constexpr std::uint8_t kMotor = 5;
inline constexpr std::uint8_t kHighest = kMotor;
}  // namespace id_progress_sub

namespace param_set_sub {
inline constexpr std::uint8_t kCommit = 1;
inline constexpr std::uint8_t kLastResult = 2;
inline constexpr std::uint8_t kLastResultText = 3;
inline constexpr std::uint8_t kCommittedCrc = 4;
inline constexpr std::uint8_t kPending = 5;
inline constexpr std::uint8_t kStagingCrc = 6;
inline constexpr std::uint8_t kSchemaVersion = 7;
inline constexpr std::uint8_t kDiscard = 8;
inline constexpr std::uint8_t kStoredCrc = 9;
inline constexpr std::uint8_t kAppliedCount = 10;
inline constexpr std::uint8_t kHighest = 10;
}  // namespace param_set_sub

/// Longest text of 0x2100 sub 3.
inline constexpr std::size_t kResultTextCapacity = 96;

namespace object_table_detail {
using enum DataType;
using A = Access;
using K = DefaultKind;

inline constexpr std::array kDeviceType{SubDesc{0, "Device type", unsigned32, A::ro, false, K::value, 0}};
inline constexpr std::array kErrorRegister{SubDesc{0, "Error register", unsigned8, A::ro, false, K::value, 0}};
inline constexpr std::array kCobIdSync{SubDesc{0, "COB-ID SYNC", unsigned32, A::rw, false, K::value, kCobSync}};
inline constexpr std::array kDeviceName{
    SubDesc{0, "Manufacturer device name", visible_string, A::constant, false, K::device_name}};
inline constexpr std::array kHardwareVersion{
    SubDesc{0, "Manufacturer hardware version", visible_string, A::constant, false, K::hardware_version}};
inline constexpr std::array kSoftwareVersion{
    SubDesc{0, "Manufacturer software version", visible_string, A::constant, false, K::software_version}};
inline constexpr std::array kStore{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, 1},
    SubDesc{1, "Save all parameters", unsigned32, A::rw, false, K::value, 1},
};
inline constexpr std::array kRestore{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, 1},
    SubDesc{1, "Restore all default parameters", unsigned32, A::rw, false, K::value, 1},
};
inline constexpr std::array kCobIdEmcy{SubDesc{0, "COB-ID EMCY", unsigned32, A::rw, false, K::node_id, kCobEmcyBase}};
inline constexpr std::array kHeartbeat{SubDesc{0, "Producer heartbeat time", unsigned16, A::rw, false, K::heartbeat}};
inline constexpr std::array kIdentity{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, 4},
    SubDesc{1, "Vendor-ID", unsigned32, A::ro, false, K::vendor},
    SubDesc{2, "Product code", unsigned32, A::ro, false, K::product},
    SubDesc{3, "Revision number", unsigned32, A::ro, false, K::revision},
    SubDesc{4, "Serial number", unsigned32, A::ro, false, K::serial},
};
inline constexpr std::array kSdoServer{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, 2},
    SubDesc{1, "COB-ID client to server", unsigned32, A::ro, false, K::node_id, kCobSdoRxBase},
    SubDesc{2, "COB-ID server to client", unsigned32, A::ro, false, K::node_id, kCobSdoTxBase},
};
inline constexpr std::array kRpdoComm{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, 2},
    SubDesc{1, "COB-ID used by RPDO", unsigned32, A::rw, false, K::pdo},
    SubDesc{2, "Transmission type", unsigned8, A::rw, false, K::pdo},
};
inline constexpr std::array kTpdoComm{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, 5},
    SubDesc{1, "COB-ID used by TPDO", unsigned32, A::rw, false, K::pdo},
    SubDesc{2, "Transmission type", unsigned8, A::rw, false, K::pdo},
    SubDesc{3, "Inhibit time", unsigned16, A::rw, false, K::pdo},
    SubDesc{5, "Event timer", unsigned16, A::rw, false, K::pdo},
};
inline constexpr std::array kMapping{
    SubDesc{0, "Number of mapped objects", unsigned8, A::ro, false, K::pdo},
    SubDesc{1, "Mapping entry 1", unsigned32, A::ro, false, K::pdo},
    SubDesc{2, "Mapping entry 2", unsigned32, A::ro, false, K::pdo},
    SubDesc{3, "Mapping entry 3", unsigned32, A::ro, false, K::pdo},
    SubDesc{4, "Mapping entry 4", unsigned32, A::ro, false, K::pdo},
    SubDesc{5, "Mapping entry 5", unsigned32, A::ro, false, K::pdo},
    SubDesc{6, "Mapping entry 6", unsigned32, A::ro, false, K::pdo},
    SubDesc{7, "Mapping entry 7", unsigned32, A::ro, false, K::pdo},
    SubDesc{8, "Mapping entry 8", unsigned32, A::ro, false, K::pdo},
    SubDesc{9, "Mapping entry 9", unsigned32, A::ro, false, K::pdo},
    SubDesc{10, "Mapping entry 10", unsigned32, A::ro, false, K::pdo},
    SubDesc{11, "Mapping entry 11", unsigned32, A::ro, false, K::pdo},
};
[[nodiscard]] constexpr std::span<const SubDesc> mapping_subs(pdo::Direction d, std::uint8_t n) {
  const std::size_t i = d == pdo::Direction::transmit ? n - 1U : pdo::kTpdoCount + n - 1U;
  return {kMapping.data(), pdo::kPdos[i].signals.size() + 1U};
}

inline constexpr std::array kParamSet{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, param_set_sub::kHighest},
    SubDesc{1, "commit", unsigned8, A::wo},
    SubDesc{2, "last result", unsigned8, A::ro},
    SubDesc{3, "last result text", visible_string, A::ro},
    SubDesc{4, "committed CRC", unsigned32, A::ro},
    SubDesc{5, "pending", unsigned8, A::ro},
    SubDesc{6, "staging CRC", unsigned32, A::ro},
    SubDesc{7, "schema version", unsigned16, A::ro, false, K::value, firmware::kFirmwareParamsSchema},
    SubDesc{8, "discard staging", unsigned8, A::wo},
    SubDesc{9, "stored CRC", unsigned32, A::ro},
    SubDesc{10, "applied count", unsigned32, A::ro},
};
inline constexpr std::array kParamImage{SubDesc{0, "parameter image", domain, A::rw}};
inline constexpr std::array kStagingImage{SubDesc{0, "staging image", domain, A::ro}};
inline constexpr std::array kIdLog{SubDesc{0, "identification log", domain, A::ro}};
inline constexpr std::array kIdProgress{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, id_progress_sub::kHighest},
    SubDesc{1, "phase", unsigned8, A::ro},
    SubDesc{2, "run", unsigned8, A::ro},
    SubDesc{3, "samples logged", unsigned16, A::ro},
    SubDesc{4, "error", unsigned8, A::ro},
    SubDesc{5, "motor", unsigned8, A::ro},
};

inline constexpr std::array kTelemetry{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, pdo::kTelemetryHighestSub},
    SubDesc{1, "motor position q1", integer16, A::ro, true},
    SubDesc{2, "motor position q2", integer16, A::ro, true},
    SubDesc{3, "motor position q3", integer16, A::ro, true},
    SubDesc{4, "motor velocity q1", integer16, A::ro, true},
    SubDesc{5, "motor velocity q2", integer16, A::ro, true},
    SubDesc{6, "motor velocity q3", integer16, A::ro, true},
    SubDesc{7, "joint torque dist", integer16, A::ro, true},
    SubDesc{8, "joint torque abd", integer16, A::ro, true},
    SubDesc{9, "joint torque flex", integer16, A::ro, true},
    SubDesc{10, "mode", unsigned8, A::ro, true},
    SubDesc{11, "status", unsigned8, A::ro, true},
    SubDesc{12, "fault reason", unsigned8, A::ro, true},
    SubDesc{13, "motor temperature 1", integer16, A::ro},
    SubDesc{14, "motor temperature 2", integer16, A::ro},
    SubDesc{15, "motor temperature 3", integer16, A::ro},
};
inline constexpr std::array kReference{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, 3},
    SubDesc{1, "joint reference dist", integer16, A::rw, true, K::value, 0},
    SubDesc{2, "joint reference abd", integer16, A::rw, true, K::value, 0},
    SubDesc{3, "joint reference flex", integer16, A::rw, true, K::value, 0},
};
inline constexpr std::array kCommand{SubDesc{0, "command", unsigned8, A::rw, true, K::value, 0}};
inline constexpr std::array kCommandResult{SubDesc{0, "last command result", unsigned8, A::ro, false, K::value, 0}};
inline constexpr std::array kCanCounters{
    SubDesc{0, "Highest sub-index supported", unsigned8, A::ro, false, K::value, pdo::kCanCountersHighestSub},
    SubDesc{pdo::kSubTec, "transmit error counter", unsigned8, A::ro},
    SubDesc{pdo::kSubRec, "receive error counter", unsigned8, A::ro},
    SubDesc{pdo::kSubBusOffEvents, "bus-off events", unsigned32, A::ro},
    SubDesc{pdo::kSubRxOverruns, "receive overruns", unsigned32, A::ro},
    SubDesc{pdo::kSubTxErrors, "transmit errors", unsigned32, A::ro},
};
}  // namespace object_table_detail

/// Every fixed object, ascending by index (the parameter range 0x2000..
/// goes between 0x1A03 and 0x2100).
inline constexpr auto kFixedObjects = [] {
  namespace d = object_table_detail;
  using pdo::Direction;
  using O = ObjectCode;
  return std::array{
      ObjectDesc{0x1000, "Device type", O::var, d::kDeviceType},
      ObjectDesc{0x1001, "Error register", O::var, d::kErrorRegister},
      ObjectDesc{0x1005, "COB-ID SYNC", O::var, d::kCobIdSync},
      ObjectDesc{0x1008, "Manufacturer device name", O::var, d::kDeviceName},
      ObjectDesc{0x1009, "Manufacturer hardware version", O::var, d::kHardwareVersion},
      ObjectDesc{0x100A, "Manufacturer software version", O::var, d::kSoftwareVersion},
      ObjectDesc{0x1010, "Store parameters", O::array, d::kStore},
      ObjectDesc{0x1011, "Restore default parameters", O::array, d::kRestore},
      ObjectDesc{0x1014, "COB-ID EMCY", O::var, d::kCobIdEmcy},
      ObjectDesc{0x1017, "Producer heartbeat time", O::var, d::kHeartbeat},
      ObjectDesc{0x1018, "Identity", O::record, d::kIdentity},
      ObjectDesc{0x1200, "SDO server parameter", O::record, d::kSdoServer},
      ObjectDesc{0x1400, "RPDO1 communication parameter", O::record, d::kRpdoComm},
      ObjectDesc{0x1401, "RPDO2 communication parameter", O::record, d::kRpdoComm},
      ObjectDesc{0x1600, "RPDO1 mapping parameter", O::record, d::mapping_subs(Direction::receive, 1)},
      ObjectDesc{0x1601, "RPDO2 mapping parameter", O::record, d::mapping_subs(Direction::receive, 2)},
      ObjectDesc{0x1800, "TPDO1 communication parameter", O::record, d::kTpdoComm},
      ObjectDesc{0x1801, "TPDO2 communication parameter", O::record, d::kTpdoComm},
      ObjectDesc{0x1802, "TPDO3 communication parameter", O::record, d::kTpdoComm},
      ObjectDesc{0x1803, "TPDO4 communication parameter", O::record, d::kTpdoComm},
      ObjectDesc{0x1A00, "TPDO1 mapping parameter", O::record, d::mapping_subs(Direction::transmit, 1)},
      ObjectDesc{0x1A01, "TPDO2 mapping parameter", O::record, d::mapping_subs(Direction::transmit, 2)},
      ObjectDesc{0x1A02, "TPDO3 mapping parameter", O::record, d::mapping_subs(Direction::transmit, 3)},
      ObjectDesc{0x1A03, "TPDO4 mapping parameter", O::record, d::mapping_subs(Direction::transmit, 4)},
      ObjectDesc{kParamSetIndex, "parameter set", O::record, d::kParamSet},
      ObjectDesc{kParamImageIndex, "parameter image", O::var, d::kParamImage},
      ObjectDesc{kStagingImageIndex, "staging image", O::var, d::kStagingImage},
      ObjectDesc{kIdLogIndex, "identification log", O::var, d::kIdLog},
      ObjectDesc{kIdProgressIndex, "identification progress", O::record, d::kIdProgress},
      ObjectDesc{pdo::kTelemetryIndex, "telemetry", O::array, d::kTelemetry},
      ObjectDesc{pdo::kReferenceIndex, "joint reference", O::array, d::kReference},
      ObjectDesc{pdo::kCommandIndex, "command", O::var, d::kCommand},
      ObjectDesc{pdo::kCommandResultIndex, "last command result", O::var, d::kCommandResult},
      ObjectDesc{pdo::kCanCountersIndex, "CAN controller counters", O::record, d::kCanCounters},
  };
}();

[[nodiscard]] constexpr const ObjectDesc* find_fixed_object(std::uint16_t index) {
  for (const ObjectDesc& o : kFixedObjects) {
    if (o.index == index) return &o;
  }
  return nullptr;
}

/// The default of a numeric entry for this node (DefaultKind::none: 0).
[[nodiscard]] constexpr std::uint32_t default_value(const ObjectDesc& o, const SubDesc& s, const CanopenNodeConfig& c) {
  switch (s.kind) {
    case DefaultKind::none:
    case DefaultKind::device_name:
    case DefaultKind::hardware_version:
    case DefaultKind::software_version:
      return 0;
    case DefaultKind::value:
      return s.value;
    case DefaultKind::node_id:
      return s.value + c.node_id;
    case DefaultKind::heartbeat:
      return c.heartbeat_ms;
    case DefaultKind::vendor:
      return c.vendor_id;
    case DefaultKind::product:
      return c.product_code;
    case DefaultKind::revision:
      return c.revision;
    case DefaultKind::serial:
      return c.serial;
    case DefaultKind::pdo: {
      const pdo::PdoSpec* spec = pdo_spec_of_index(o.index);
      if (spec == nullptr) return 0;
      const bool map = (o.index >= kRpdoMapIndex && o.index < kTpdoCommIndex) || o.index >= kTpdoMapIndex;
      if (map)
        return s.sub == 0 ? static_cast<std::uint32_t>(spec->signals.size()) : spec->signals[s.sub - 1U].mapping();
      switch (s.sub) {
        case 1:
          return pdo_default_cob_id(*spec, c.node_id, c.fd_bus);
        case 2:
          return spec->transmission_type;
        case 3:
          return 0;
        case 5:
          return spec->event_timer_ms;
        default:
          return 0;
      }
    }
  }
  return 0;
}

/// The default of a string entry (empty for the others).
[[nodiscard]] constexpr std::string_view default_string(const SubDesc& s, const CanopenNodeConfig& c) {
  switch (s.kind) {
    case DefaultKind::device_name:
      return c.device_name;
    case DefaultKind::hardware_version:
      return c.hardware_version;
    case DefaultKind::software_version:
      return c.software_version;
    default:
      return {};
  }
}

}  // namespace phalanx::canopen
