#include "host_tools/canlog/decode.hpp"

#include <array>
#include <bit>
#include <cstdio>
#include <cstring>
#include <span>

#include "firmware/app/commands.hpp"
#include "firmware/canopen/cia301.hpp"
#include "firmware/canopen/object_table.hpp"
#include "firmware/canopen/pdo_layout.hpp"
#include "firmware/identify/identification.hpp"
#include "host_tools/canopen/node_identity.hpp"

namespace phalanx::host {
namespace {

namespace co = canopen;
namespace pdo = canopen::pdo;
using Phase = detail::SdoTrack::Phase;

constexpr auto kFaultCount = static_cast<unsigned>(firmware::FaultReason::identification_failed) + 1U;

std::string hex(std::uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

std::string bytes_text(const std::uint8_t* p, std::size_t n) {
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    char buf[4];
    std::snprintf(buf, sizeof buf, i == 0 ? "%02X" : " %02X", p[i]);
    s += buf;
  }
  return s.empty() ? "(none)" : s;
}

std::string fixed(float v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, static_cast<double>(v));
  return buf;
}

std::uint16_t u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | p[1] << 8U); }
std::uint32_t u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8U |
         static_cast<std::uint32_t>(p[2]) << 16U | static_cast<std::uint32_t>(p[3]) << 24U;
}

std::string node_name(const DecodeContext& ctx, int node) {
  const auto it = ctx.node_names.find(node);
  return it != ctx.node_names.end() ? it->second : "node " + std::to_string(node);
}

std::string mode_name(std::uint8_t m) {
  if (m < firmware::kModeCount) return std::string(firmware::to_string(static_cast<firmware::Mode>(m)));
  return "mode?" + std::to_string(m);
}

std::string fault_name(std::uint8_t f) {
  if (f < kFaultCount) return std::string(firmware::to_string(static_cast<firmware::FaultReason>(f)));
  return "fault?" + std::to_string(f);
}

std::string status_text(std::uint8_t s) {
  std::string t = hex(s, 2) + " [";
  std::string bits;
  auto add = [&](std::string_view w) {
    if (!bits.empty()) bits += ' ';
    bits += w;
  };
  if ((s & pdo::kStatusOutputsEnabled) != 0) add("outputs_enabled");
  if ((s & pdo::kStatusFaultLatched) != 0) add("fault_latched");
  if ((s & pdo::kStatusReferenceAccepted) != 0) add("reference_accepted");
  if ((s & 0x08U) != 0) add("bit3");
  add("id_phase=" + std::to_string(s >> pdo::kStatusIdPhaseShift));
  return t + bits + "]";
}

std::string angle_text(float rad) { return fixed(rad, 4) + " rad (" + fixed(rad * 57.29577951F, 2) + " deg)"; }

std::string object_text(const std::uint8_t* d) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%04X/%02X", u16(d + 1), d[3]);
  return buf;
}

/// Expedited data: hex, plus the little-endian integer (and, for 4 bytes,
/// the REAL32 and a 4-letter signature such as "save").
std::string value_text(const std::uint8_t* p, std::size_t n) {
  std::string s = bytes_text(p, n);
  if (n == 1 || n == 2 || n == 4) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8U * i);
    s += " (" + std::to_string(v);
    if (n == 4) {
      s += ", f32 " + [&] {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", static_cast<double>(std::bit_cast<float>(v)));
        return std::string(buf);
      }();
      bool letters = true;
      for (std::size_t i = 0; i < 4; ++i) letters = letters && p[i] >= 'a' && p[i] <= 'z';
      if (letters) s += ", \"" + std::string(reinterpret_cast<const char*>(p), 4) + "\"";
    }
    s += ")";
  }
  return s;
}

std::string abort_text(const drivers::CanFrame& f) {
  if (f.len < 8) return "abort (short frame: " + bytes_text(f.data.data(), f.len) + ")";
  const std::uint32_t code = u32(f.data.data() + 4);
  return "abort " + object_text(f.data.data()) + " " + hex(code, 8) + " " +
         std::string(co::to_string(static_cast<co::SdoAbort>(code)));
}

std::string segment_text(const detail::SdoTrack& t, const drivers::CanFrame& f, bool is_last) {
  const std::uint8_t seq = f.data[0] & 0x7FU;
  std::string s = "block segment " + std::to_string(seq) + (is_last ? " (last)" : "") + " of 0x";
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04X/%02X", t.index, t.sub);
  return s + buf + ": " + bytes_text(f.data.data() + 1, f.len > 0 ? f.len - 1U : 0U);
}

void remember(detail::SdoTrack& t, const drivers::CanFrame& f) {
  t.index = u16(f.data.data() + 1);
  t.sub = f.data[3];
}

// The initiate that carries the data's start (a download request, an upload
// response): expedited with its value, or segmented with the size.
std::string initiate_with_data_text(const char* what, detail::SdoTrack& t, const drivers::CanFrame& f,
                                    Phase segmented) {
  const std::uint8_t* d = f.data.data();
  const std::uint8_t b0 = d[0];
  remember(t, f);
  const bool e = (b0 & 0x02U) != 0;
  const bool s = (b0 & 0x01U) != 0;
  if (e) {
    t.phase = Phase::idle;
    const std::size_t n = s ? 4U - ((b0 >> 2U) & 3U) : 4U;
    return std::string(what) + " " + object_text(d) + " expedited " + std::to_string(n) + " byte" +
           (n == 1 ? "" : "s") + ": " + value_text(d + 4, n);
  }
  t.phase = segmented;
  return std::string(what) + " " + object_text(d) + " segmented" +
         (s ? ", " + std::to_string(u32(d + 4)) + " bytes" : ", size not indicated");
}

// A segment of a segmented transfer that carries data (download request,
// upload response): toggle, last, and its bytes.
std::string data_segment_text(const char* what, detail::SdoTrack& t, const drivers::CanFrame& f) {
  const std::uint8_t b0 = f.data[0];
  const bool last = (b0 & 0x01U) != 0;
  const std::size_t n = 7U - ((b0 >> 1U) & 7U);
  if (last) t.phase = Phase::idle;
  return std::string(what) + " toggle " + std::to_string((b0 >> 4U) & 1U) + (last ? " (last)" : "") + ", " +
         std::to_string(n) +
         " bytes: " + bytes_text(f.data.data() + 1, std::min<std::size_t>(n, f.len > 0 ? f.len - 1U : 0U));
}

std::string sdo_request(const drivers::CanFrame& f, detail::SdoTrack& t) {
  const std::uint8_t* d = f.data.data();
  const std::uint8_t b0 = d[0];
  if (b0 == 0x80) {
    t.phase = Phase::idle;
    return abort_text(f);
  }
  if (t.phase == Phase::block_download) {
    const bool last = (b0 & 0x80U) != 0;
    std::string s = segment_text(t, f, last);
    if (last) t.last_segment = true;
    if (last || (b0 & 0x7FU) >= t.block_size) t.phase = Phase::block_download_ack;
    return s;
  }
  const auto need = [&](std::uint8_t n) { return f.len >= n; };
  switch (b0 >> 5U) {
    case co::sdo::kCcsInitiateDownload:
      if (!need(8)) break;
      return initiate_with_data_text("initiate download", t, f, Phase::download_segmented);
    case co::sdo::kCcsDownloadSegment:
      return data_segment_text("download segment", t, f);
    case co::sdo::kCcsInitiateUpload:
      if (!need(4)) break;
      remember(t, f);
      t.phase = Phase::idle;
      return "initiate upload " + object_text(d);
    case co::sdo::kCcsUploadSegment:
      return "upload segment request toggle " + std::to_string((b0 >> 4U) & 1U);
    case co::sdo::kCcsBlockUpload:
      switch (b0 & 0x03U) {
        case 0:
          if (!need(6)) break;
          remember(t, f);
          t.block_size = d[4];
          t.last_segment = false;
          t.phase = Phase::idle;  // the server answers block or segmented
          return "initiate block upload " + object_text(d) + " blksize " + std::to_string(d[4]) + " pst " +
                 std::to_string(d[5]) + ((b0 & 0x04U) != 0 ? " crc" : " no crc");
        case 3:
          t.phase = Phase::block_upload;
          return "block upload start";
        case 2: {
          if (!need(3)) break;
          t.block_size = d[2];
          t.phase = t.last_segment ? Phase::block_upload_end : Phase::block_upload;
          return "block upload ack seq " + std::to_string(d[1]) + ", next blksize " + std::to_string(d[2]);
        }
        case 1:
          t.phase = Phase::idle;
          return "block upload end (confirmed)";
        default:
          break;
      }
      break;
    case co::sdo::kCcsBlockDownload:
      if ((b0 & 0x01U) == 0) {
        if (!need(8)) break;
        remember(t, f);
        t.last_segment = false;
        return "initiate block download " + object_text(d) +
               ((b0 & 0x02U) != 0 ? ", " + std::to_string(u32(d + 4)) + " bytes" : ", size not indicated") +
               ((b0 & 0x04U) != 0 ? " crc" : " no crc");
      }
      if (!need(3)) break;
      t.phase = Phase::idle;
      return "block download end, " + std::to_string((b0 >> 2U) & 7U) + " unused bytes in the last segment, CRC " +
             hex(u16(d + 1), 4);
    default:
      break;
  }
  return "unknown or short request: " + bytes_text(d, f.len);
}

std::string sdo_response(const drivers::CanFrame& f, detail::SdoTrack& t) {
  const std::uint8_t* d = f.data.data();
  const std::uint8_t b0 = d[0];
  if (b0 == 0x80) {
    t.phase = Phase::idle;
    return abort_text(f);
  }
  if (t.phase == Phase::block_upload) {
    const bool last = (b0 & 0x80U) != 0;
    std::string s = segment_text(t, f, last);
    if (last) t.last_segment = true;
    if (last || (b0 & 0x7FU) >= t.block_size) t.phase = Phase::idle;  // the client's ack follows
    return s;
  }
  const auto need = [&](std::uint8_t n) { return f.len >= n; };
  switch (b0 >> 5U) {
    case co::sdo::kScsInitiateDownload:
      if (!need(4)) break;
      return "initiate download response " + object_text(d);
    case co::sdo::kScsDownloadSegment:
      return "download segment response toggle " + std::to_string((b0 >> 4U) & 1U);
    case co::sdo::kScsInitiateUpload:
      if (!need(8)) break;
      return initiate_with_data_text("initiate upload response", t, f, Phase::upload_segmented);
    case co::sdo::kScsUploadSegment:
      return data_segment_text("upload segment", t, f);
    case co::sdo::kScsBlockDownload:
      switch (b0 & 0x03U) {
        case 0:
          if (!need(5)) break;
          t.block_size = d[4];
          t.last_segment = false;
          t.phase = Phase::block_download;
          return "initiate block download response " + object_text(d) + " blksize " + std::to_string(d[4]) +
                 ((b0 & 0x04U) != 0 ? " crc" : " no crc");
        case 2:
          if (!need(3)) break;
          t.block_size = d[2];
          t.phase = t.last_segment ? Phase::block_download_end : Phase::block_download;
          return "block download ack seq " + std::to_string(d[1]) + ", next blksize " + std::to_string(d[2]);
        case 1:
          t.phase = Phase::idle;
          return "block download end response";
        default:
          break;
      }
      break;
    case co::sdo::kScsBlockUpload:
      if ((b0 & 0x01U) == 0) {
        if (!need(8)) break;
        remember(t, f);
        t.phase = Phase::block_upload_init;
        return "initiate block upload response " + object_text(d) +
               ((b0 & 0x02U) != 0 ? ", " + std::to_string(u32(d + 4)) + " bytes" : ", size not indicated") +
               ((b0 & 0x04U) != 0 ? " crc" : " no crc");
      }
      if (!need(3)) break;
      t.phase = Phase::idle;
      return "block upload end, " + std::to_string((b0 >> 2U) & 7U) + " unused bytes in the last segment, CRC " +
             hex(u16(d + 1), 4);
    default:
      break;
  }
  return "unknown or short response: " + bytes_text(d, f.len);
}

std::string emcy_code_text(std::uint16_t code) {
  namespace e = co::emcy;
  if (code == e::kErrorReset) return "error reset";
  if ((code & 0xFF00U) == e::kDeviceSpecific) return "device specific";
  switch (code) {
    case e::kGeneric:
      return "generic error";
    case e::kDeviceTemperature:
      return "device temperature";
    case e::kDeviceHardware:
      return "device hardware";
    case e::kInternalSoftware:
      return "internal software";
    case e::kDataSet:
      return "data set";
    case e::kCanOverrun:
      return "CAN overrun";
    case e::kCanErrorPassive:
      return "CAN error passive";
    case e::kHeartbeatError:
      return "heartbeat / life guard error";
    case e::kRecoveredFromBusOff:
      return "recovered from bus-off";
    case e::kPdoLength:
      return "PDO not processed (length)";
    default:
      return "error code";
  }
}

std::string register_text(std::uint8_t r) {
  namespace er = co::error_register;
  std::string bits;
  auto add = [&](std::uint8_t bit, std::string_view w) {
    if ((r & bit) == 0) return;
    if (!bits.empty()) bits += ", ";
    bits += w;
  };
  add(er::kGeneric, "generic");
  add(er::kCurrent, "current");
  add(er::kVoltage, "voltage");
  add(er::kTemperature, "temperature");
  add(er::kCommunication, "communication");
  add(er::kProfile, "profile");
  add(0x40, "bit6");
  add(er::kManufacturer, "manufacturer");
  return hex(r, 2) + (bits.empty() ? "" : " (" + bits + ")");
}

std::string emcy_text(const drivers::CanFrame& f) {
  if (f.len < 3) return "EMCY (short: " + bytes_text(f.data.data(), f.len) + ")";
  const std::uint8_t* d = f.data.data();
  const std::uint16_t code = u16(d);
  std::string s = "EMCY " + hex(code, 4) + " " + emcy_code_text(code) + ", register " + register_text(d[2]);
  if (f.len >= 4 && code != co::emcy::kErrorReset) {
    s += ", fault " + fault_name(d[3]);
    if (f.len >= 5 && d[3] == static_cast<std::uint8_t>(firmware::FaultReason::identification_failed)) {
      s += " (" +
           std::string(d[4] <= static_cast<std::uint8_t>(firmware::kIdErrorLast)
                           ? firmware::to_string(static_cast<firmware::IdError>(d[4]))
                           : "?") +
           ")";
    }
  }
  return s;
}

// The EMCY of a node that is not a finger: CiA 301 code and register, and
// the five manufacturer bytes as they are.
std::string plain_emcy_text(const drivers::CanFrame& f) {
  if (f.len < 3) return "EMCY (short: " + bytes_text(f.data.data(), f.len) + ")";
  const std::uint8_t* d = f.data.data();
  const std::uint16_t code = u16(d);
  std::string s = "EMCY " + hex(code, 4) + " " + emcy_code_text(code) + ", register " + register_text(d[2]);
  if (f.len > 3) s += ", manufacturer " + bytes_text(d + 3, f.len - 3U);
  return s;
}

// A PDO of a node that is not a finger: its name in the predefined
// connection set and its bytes.
std::string plain_pdo_text(std::string_view name, const drivers::CanFrame& f) {
  return std::string(name) + " " + std::to_string(f.len) + " byte" + (f.len == 1 ? "" : "s") + ": " +
         bytes_text(f.data.data(), f.len);
}

// An expedited upload response of an identity object is evidence of who the node is.
void note_identity(const drivers::CanFrame& f, detail::Evidence& e) {
  const std::uint8_t b0 = f.data[0];
  constexpr std::uint8_t kScsMask = 0xE0;
  constexpr std::uint8_t kExpedited = 0x02;
  if (f.len != 8U || (b0 & kScsMask) != co::sdo::kScsInitiateUpload << 5U || (b0 & kExpedited) == 0U) return;
  const std::size_t n = (b0 & 0x01U) != 0U ? 4U - ((b0 >> 2U) & 3U) : 4U;
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint32_t>(f.data[4 + i]) << (8U * i);
  const std::uint16_t index = u16(f.data.data() + 1);
  const std::uint8_t sub = f.data[3];
  if (index == 0x1018 && sub == 1) e.vendor = v;
  if (index == 0x1018 && sub == 2) e.product = v;
  if (index == co::kParamSetIndex && sub == co::param_set_sub::kSchemaVersion) e.schema = static_cast<std::uint16_t>(v);
}

std::string nmt_text(const drivers::CanFrame& f, const DecodeContext& ctx) {
  if (f.len != 2) return "NMT (wrong length: " + bytes_text(f.data.data(), f.len) + ")";
  std::string cmd;
  switch (static_cast<co::NmtCommand>(f.data[0])) {
    case co::NmtCommand::start:
      cmd = "start";
      break;
    case co::NmtCommand::stop:
      cmd = "stop";
      break;
    case co::NmtCommand::enter_pre_operational:
      cmd = "enter pre-operational";
      break;
    case co::NmtCommand::reset_node:
      cmd = "reset node";
      break;
    case co::NmtCommand::reset_communication:
      cmd = "reset communication";
      break;
    default:
      cmd = "unknown command " + hex(f.data[0], 2);
  }
  return "NMT " + cmd + " -> " + (f.data[1] == 0 ? std::string("all nodes") : node_name(ctx, f.data[1]));
}

std::string heartbeat_text(const drivers::CanFrame& f) {
  if (f.len != 1) return "heartbeat (wrong length: " + bytes_text(f.data.data(), f.len) + ")";
  const std::uint8_t s = f.data[0] & 0x7FU;  // bit 7: toggle of node guarding
  switch (s) {
    case 0x00:
      return "boot-up";
    case 0x04:
    case 0x05:
    case 0x7F:
      return "heartbeat " + std::string(co::to_string(static_cast<co::NmtState>(s)));
    default:
      return "heartbeat unknown state " + hex(f.data[0], 2);
  }
}

std::string command_text(std::uint8_t c) {
  switch (c) {
    case pdo::kCommandHeartbeat:
      return "heartbeat";
    case pdo::kCommandIdle:
      return "idle";
    case pdo::kCommandRun:
      return "run";
    case pdo::kCommandClearFault:
      return "clear_fault";
    default:
      break;
  }
  if ((c & 0x0FU) == pdo::kCommandIdentify && (c >> 4U) <= 2U) {
    return "identify motor " + std::to_string(c >> 4U) + " (q" + std::to_string((c >> 4U) + 1U) + ")";
  }
  return "unknown " + hex(c, 2);
}

std::string pdo_text(const pdo::PdoSpec& spec, const drivers::CanFrame& f) {
  std::string s(spec.name);
  if (f.len < spec.length) {
    return s + " (short: " + std::to_string(f.len) + " of " + std::to_string(spec.length) +
           " bytes): " + bytes_text(f.data.data(), f.len);
  }
  for (const pdo::Signal& sig : spec.signals) {
    const std::uint8_t* p = f.data.data() + sig.offset;
    s += ' ';
    s += sig.name;
    s += '=';
    switch (sig.kind) {
      case pdo::SignalKind::angle:
        s += angle_text(pdo::from_raw(pdo::get_i16(p), pdo::kAngleLsb));
        break;
      case pdo::SignalKind::velocity:
        s += fixed(pdo::from_raw(pdo::get_i16(p), pdo::kVelocityLsb), 3) + " rad/s";
        break;
      case pdo::SignalKind::torque:
        s += fixed(pdo::from_raw(pdo::get_i16(p), pdo::kTorqueLsb), 3) + " N m";
        break;
      case pdo::SignalKind::u8:
        if (sig.index == pdo::kCommandIndex) {
          s += command_text(*p);
        } else if (sig.sub == pdo::kSubMode) {
          s += mode_name(*p);
        } else if (sig.sub == pdo::kSubStatus) {
          s += status_text(*p);
        } else if (sig.sub == pdo::kSubFault) {
          s += fault_name(*p);
        } else {
          s += std::to_string(*p);
        }
        break;
    }
  }
  return s;
}

std::string raw_text(const drivers::CanFrame& f) {
  std::string s = "raw";
  if (f.extended) s += " extended";
  if (f.fd) s += f.brs ? " FD+BRS" : " FD";
  if (f.rtr) return s + " remote request, DLC " + std::to_string(f.len);
  return s + " " + std::to_string(f.len) + " byte" + (f.len == 1 ? "" : "s") + ": " + bytes_text(f.data.data(), f.len);
}

std::string id_text(const drivers::CanFrame& f) {
  char buf[16];
  std::snprintf(buf, sizeof buf, f.extended ? "0x%08X" : "0x%03X", f.id);
  return buf;
}

}  // namespace

DecodeContext default_decode_context() {
  DecodeContext ctx;
  ctx.node_names = {{1, "thumb"}, {2, "index"}, {3, "middle"}, {4, "ring"}, {5, "little"}};
  ctx.fingers = {1, 2, 3, 4, 5};
  return ctx;
}

namespace {
// The log has shown that the node is not a finger (one identity answer differs).
bool shown_foreign(const DecodeContext& ctx, int node) {
  const auto it = ctx.seen->by_node.find(node);
  if (it == ctx.seen->by_node.end()) return false;
  const detail::Evidence& e = it->second;
  return (e.vendor && *e.vendor != kFingerVendorId) || (e.product && *e.product != kFingerProductCode) ||
         (e.schema && *e.schema != kSupportedSchema);
}
}  // namespace

bool decoded_as_finger(const DecodeContext& ctx, int node) {
  if (shown_foreign(ctx, node)) return false;
  if (const auto it = ctx.seen->by_node.find(node); it != ctx.seen->by_node.end()) {
    if (it->second.vendor && it->second.product) return true;
  }
  return ctx.fingers.count(node) != 0U;
}

std::string decode_frame(const drivers::CanFrame& f, const DecodeContext& ctx) {
  const std::string id = id_text(f) + " ";
  if (f.extended) return id + raw_text(f);
  const auto node = static_cast<int>(f.id & 0x7FU);
  const std::uint32_t function = f.id & 0x780U;
  if (f.rtr) {
    return id + (node != 0 ? node_name(ctx, node) + " " : "") + "remote request, DLC " + std::to_string(f.len);
  }
  if (f.id == co::kCobNmt) return id + nmt_text(f, ctx);
  if (f.id == co::kCobSync) {
    return id + "SYNC" + (f.len == 1 ? " counter " + std::to_string(f.data[0]) : std::string{}) +
           (f.len > 1 ? " (unexpected length " + std::to_string(f.len) + ")" : std::string{});
  }
  if (node == 0) return id + raw_text(f);
  const bool finger = decoded_as_finger(ctx, node);
  // A hand's name for a node the log shows to be another device would mislead.
  const std::string who = (shown_foreign(ctx, node) ? "node " + std::to_string(node) : node_name(ctx, node)) + " ";
  if (function == co::kCobEmcyBase) return id + who + (finger ? emcy_text(f) : plain_emcy_text(f));
  if (function == co::kCobHeartbeatBase) return id + who + heartbeat_text(f);
  if (function == co::kCobSdoRxBase || function == co::kCobSdoTxBase) {
    if (f.len == 0) return id + who + "SDO (empty frame)";
    detail::SdoTrack& t = ctx.sdo->by_node[node];
    if (function == co::kCobSdoRxBase) return id + who + "SDO request: " + sdo_request(f, t);
    note_identity(f, ctx.seen->by_node[node]);
    return id + who + "SDO response: " + sdo_response(f, t);
  }
  for (const pdo::PdoSpec& spec : pdo::kPdos) {
    if (f.id == spec.cob_base + static_cast<std::uint32_t>(node))
      return id + who + (finger ? pdo_text(spec, f) : plain_pdo_text(spec.name, f));
  }
  if (!finger) {
    // The predefined connection set's other PDOs (a finger has no TPDO/RPDO 3-4 but TPDO3/4 above).
    static constexpr std::array<std::pair<std::uint32_t, const char*>, 8> kPdoNames{{{co::kCobTpdo1Base, "TPDO1"},
                                                                                     {co::kCobRpdo1Base, "RPDO1"},
                                                                                     {co::kCobTpdo2Base, "TPDO2"},
                                                                                     {co::kCobRpdo2Base, "RPDO2"},
                                                                                     {co::kCobTpdo3Base, "TPDO3"},
                                                                                     {co::kCobRpdo3Base, "RPDO3"},
                                                                                     {co::kCobTpdo4Base, "TPDO4"},
                                                                                     {co::kCobRpdo4Base, "RPDO4"}}};
    for (const auto& [base, name] : kPdoNames) {
      if (function == base) return id + who + plain_pdo_text(name, f);
    }
  }
  return id + raw_text(f);
}

std::string decode_entry(const LogEntry& e, const DecodeContext& ctx) {
  char stamp[32];
  std::snprintf(stamp, sizeof stamp, "%17.6f ", e.time_s);
  std::string s = stamp + e.iface + "  ";
  if (e.error_frame)
    return s + "error frame, class " + hex(e.frame.id, 8) + ": " + bytes_text(e.frame.data.data(), e.frame.len);
  return s + decode_frame(e.frame, ctx);
}

}  // namespace phalanx::host
