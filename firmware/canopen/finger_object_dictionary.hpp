#pragma once
// The finger's object dictionary (docs/canopen.md, "Object dictionary"):
// the communication objects, the parameter set (one entry per parameter,
// the set as an image, commit / store / restore), the identification log
// and the application objects, over a FingerApp and its ParameterStore.
//
// Context: everything here runs in the command context (the CAN handler),
// the one writer of the parameter hand-over; the loop is reached only
// through submit(), the hand-over and the telemetry snapshot.
//
// Uploads take a snapshot at begin_upload() into one buffer (one transfer at
// a time), so a segmented or block upload hands out one consistent value.
// The identification log is the exception: only its 84-byte header is
// copied, the samples are read from the log itself segment by segment. The
// log changes only while an identification runs, and that is refused at
// begin_upload() and ends the upload (device_state) when one starts during
// it, so the value stays consistent without a 4 KiB copy of the samples (on
// target the buffer is the size of a parameter image instead).
//
// 0x2100 sub 2 "last result" codes: a ParamError (0 ok, 1 bad_magic, 2
// wrong_schema, 3 bad_length, 4 bad_crc, 5 out_of_range, 6 invalid) for
// commit, image write, discard and the check of store / restore; a store
// that failed in the flash gives 0x80 | StoreError (0x81 not_booted, 0x82
// bad_layout, 0x84 flash_error, 0x85 verify_failed). Sub 3 is its text:
// "controller.limits.dist_min: above its maximum", "store: flash_error", "ok".
//
// 0x2103 identification log layout (little-endian), version 2:
//   0  u16  layout version (2)          2  u8  motor (0..2)
//   3  u8   runs R (9: 8 friction runs, then the inertia segment)
//   4  u8   IdPhase at the snapshot     5  u8  IdError
//   6  u16  samples per run N           8  u16 samples used (S)
//  10  u16  flags: bit 0 guided wsp.   12  f32 control period (s)
//  16  f32  q_min (rad)                20  f32 q_max (rad)
//  24  f32  v100 (rad/s)               28  f32 velocity LSB (rad/s)
//  32  f32  duty LSB
//  36  R x 20 bytes, run r:  u16 first sample, u16 samples,
//                            f32 commanded velocity (rad/s; the inertia
//                            segment: its mean), f32 s between its samples,
//                            f32 motor temperature at its first and at its
//                            last logged sample (degC)
//  36 + 20 R   S x { i16 velocity, i16 duty } (raw, times the LSBs above)
// Refused with device_state (0x08000022) while an identification runs.
//
// 0x2104 identification progress (read at a low rate while it runs; the
// phase is also in every TPDO1 status byte): sub 1 phase (IdPhase), 2 run
// (0..7, 8 the inertia segment), 3 samples logged (u16), 4 the sequence's
// error (IdError, also "aborted"), 5 motor.
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cstdint>
#include <span>
#include <string_view>
#include <type_traits>
#include <utility>

#include "drivers/can/can_interface.hpp"
#include "firmware/app/commands.hpp"
#include "firmware/app/finger_params.hpp"
#include "firmware/canopen/cia301.hpp"
#include "firmware/canopen/emcy_producer.hpp"
#include "firmware/canopen/nmt_slave.hpp"
#include "firmware/canopen/node_config.hpp"
#include "firmware/canopen/object_access.hpp"
#include "firmware/canopen/object_table.hpp"
#include "firmware/canopen/parameter_objects.hpp"
#include "firmware/canopen/pdo_engine.hpp"
#include "firmware/canopen/pdo_layout.hpp"
#include "firmware/identify/identification.hpp"
#include "firmware/params/parameter_image.hpp"
#include "firmware/params/parameter_store.hpp"

namespace phalanx::canopen {

inline constexpr std::size_t kIdLogRunEntrySize = 20;
inline constexpr std::size_t kIdLogRunTable = 36;
inline constexpr std::size_t kIdLogHeaderSize = kIdLogRunTable + kIdLogRunEntrySize * firmware::kIdLogRuns;
inline constexpr std::uint16_t kIdLogLayoutVersion = 2;
inline constexpr std::uint32_t kIdLogFlagGuided = 0x1;  // header offset 10: the workspace was found by a person
inline constexpr std::size_t kIdLogObjectSize = kIdLogHeaderSize + 4U * firmware::kIdLogCapacity;

/// The communication objects of 0x1000-0x1FFF that have state.
struct CommunicationObjects {
  explicit CommunicationObjects(const CanopenNodeConfig& c)
      : heartbeat(c.node_id, c.heartbeat_ms), emcy(c.node_id), pdo(c.node_id, c.fd_bus) {}

  /// Reset communication: every value back to its default.
  void reset(const CanopenNodeConfig& c, std::uint32_t now_us) {
    heartbeat.set_period(c.heartbeat_ms, now_us);
    emcy.reset_communication();
    emcy.clear_queue();
    pdo.reset_communication();
    sync_cob_id = kCobSync;
  }

  HeartbeatProducer heartbeat;
  EmcyProducer emcy;
  PdoEngine pdo;
  std::uint32_t sync_cob_id = kCobSync;
  // The CAN controller's counters as the node last read them (CanopenFinger::
  // on_can_status): 0x2204 reads them. Not reset by reset communication.
  drivers::CanErrorCounters can_counters{};
  bool have_can_counters = false;
};

/// The command byte of 0x2202 / RPDO2 as an application command.
/// False for a byte that is no command.
[[nodiscard]] constexpr bool decode_command(std::uint8_t b, firmware::Command& out) {
  using firmware::Command;
  using firmware::Mode;
  switch (b) {
    case pdo::kCommandHeartbeat:
      out = Command::heartbeat();
      return true;
    case pdo::kCommandIdle:
      out = Command::set_mode(Mode::idle);
      return true;
    case pdo::kCommandRun:
      out = Command::set_mode(Mode::run);
      return true;
    case pdo::kCommandClearFault:
      out = Command::clear_fault();
      return true;
    default:
      break;
  }
  if ((b & 0x8FU) == pdo::kCommandIdentify) {  // bits 4-5 the motor, bit 6 guided
    out = Command::set_mode(Mode::identify, static_cast<std::uint8_t>((b >> 4U) & 0x3U),
                            (b & pdo::kCommandIdentifyGuided) != 0U);
    return true;
  }
  return false;
}

template <class App, class Store>
class FingerObjectDictionary final : public ObjectAccess {
 public:
  using Params = firmware::FirmwareParams;
  using Objects = FingerParameterObjects;
  using TelemetryT = std::remove_cvref_t<decltype(std::declval<const App&>().telemetry())>;
  static constexpr std::size_t kImageSize = firmware::image_size_v<Params>;
  static constexpr std::size_t kSnapshotSize = std::max(
      {kImageSize, kIdLogHeaderSize, kResultTextCapacity, CanopenNodeConfig::kMaxStringLength, std::size_t{8}});

  FingerObjectDictionary(const CanopenNodeConfig& config, App& app, Store& store, CommunicationObjects& comm,
                         const firmware::BootReport& boot)
      : config_(config), app_(app), store_(store), comm_(comm) {
    // The board published the booted set; editing starts from it.
    app_.parameters().discard_staging();
    committed_crc_ = payload_crc(app_.parameters().last_committed());
    stored_crc_ = boot.source == firmware::BootSource::defaults ? 0U : committed_crc_;
    set_text("ok");
  }

  // ---- the node's hooks ------------------------------------------------------

  /// The node's clock for writes that restart timers (0x1017, PDO timers).
  void set_time(std::uint32_t now_us) { now_us_ = now_us; }

  /// Takes a telemetry snapshot of the application (false if the loop was
  /// writing it; the previous one stays).
  bool refresh_telemetry() {
    TelemetryT t{};
    for (int attempt = 0; attempt < 3; ++attempt) {
      if (app_.read_telemetry(t)) {
        telemetry_ = t;
        have_telemetry_ = true;
        return true;
      }
    }
    return false;
  }
  [[nodiscard]] const TelemetryT& telemetry() const { return telemetry_; }
  [[nodiscard]] bool have_telemetry() const { return have_telemetry_; }

  /// The latest snapshot in PDO units, with the status byte.
  [[nodiscard]] pdo::TelemetryValues telemetry_values() const {
    pdo::TelemetryValues v{};
    for (int i = 0; i < 3; ++i) {
      const auto k = static_cast<std::size_t>(i);
      v.q[k] = static_cast<float>(telemetry_.m.q(i));
      v.qd[k] = static_cast<float>(telemetry_.m.qdot(i));
      v.tau[k] = static_cast<float>(telemetry_.m.tau_joint(i));
    }
    v.mode = static_cast<std::uint8_t>(telemetry_.mode);
    v.fault = static_cast<std::uint8_t>(telemetry_.fault);
    std::uint8_t status = 0;
    if (telemetry_.outputs_enabled) status |= pdo::kStatusOutputsEnabled;
    if (telemetry_.mode == firmware::Mode::fault) status |= pdo::kStatusFaultLatched;
    if (reference_accepted_) status |= pdo::kStatusReferenceAccepted;
    status = static_cast<std::uint8_t>(
        status | ((static_cast<unsigned>(telemetry_.id_phase) & 0x0FU) << pdo::kStatusIdPhaseShift));
    v.status = status;
    return v;
  }
  /// TPDO1 went out: status bit 2 starts again.
  void clear_reference_accepted() { reference_accepted_ = false; }

  /// Submits a command (SDO or PDO); its result goes into 0x2203.
  firmware::CommandError submit(const firmware::Command& c) {
    const firmware::CommandError e = app_.submit(c).error;
    last_command_result_ = e;
    if (e == firmware::CommandError::ok && c.kind == firmware::CommandKind::set_reference) reference_accepted_ = true;
    // An identification rewrites the log that an upload may be reading.
    if (e == firmware::CommandError::ok && c.kind == firmware::CommandKind::set_mode &&
        c.mode == firmware::Mode::identify)
      log_overwritten_ = true;
    return e;
  }
  /// RPDO1: a joint reference in 0x2201 units, submitted as one set_reference.
  firmware::CommandError submit_reference(std::span<const std::uint8_t, 6> raw) {
    const std::array<float, 3> theta = pdo::unpack_reference(raw);
    const firmware::CommandError e = submit(firmware::Command::reference(theta[0], theta[1], theta[2]));
    if (e == firmware::CommandError::ok) {
      for (std::size_t i = 0; i < 3; ++i) reference_raw_[i] = pdo::get_i16(raw.data() + 2 * i);
    }
    return e;
  }
  /// RPDO2 / 0x2202: a command byte. unknown_command for a byte that is none.
  firmware::CommandError submit_command_byte(std::uint8_t b) {
    firmware::Command c{};
    if (!decode_command(b, c)) {
      last_command_result_ = firmware::CommandError::unknown_command;
      return last_command_result_;
    }
    command_byte_ = b;
    return submit(c);
  }
  [[nodiscard]] firmware::CommandError last_command_result() const { return last_command_result_; }

  // 0x2100 state (tests, the node)
  [[nodiscard]] std::uint8_t last_result() const { return last_result_; }
  [[nodiscard]] std::string_view last_result_text() const { return {text_.data(), text_size_}; }
  [[nodiscard]] std::uint32_t committed_crc() const { return committed_crc_; }
  [[nodiscard]] std::uint32_t stored_crc() const { return stored_crc_; }
  [[nodiscard]] std::uint32_t staging_crc() { return payload_crc(app_.parameters().staging()); }

  // ---- ObjectAccess ------------------------------------------------------------

  [[nodiscard]] ObjectInfo info(std::uint16_t index, std::uint8_t sub) const override {
    ObjectInfo i{};
    if (index >= kParameterIndexFirst && index <= kParameterIndexLast) {
      const ParamGroup* g = Objects::find_group(index);
      if (g == nullptr) return {SdoAbort::no_object};
      if (sub == 0) return {SdoAbort::none, DataType::unsigned8, Access::ro, 1};
      const ParamEntry* e = Objects::find(index, sub);
      if (e == nullptr) return {SdoAbort::no_sub_index};
      return {SdoAbort::none, e->data_type(), Access::rw, e->size()};
    }
    const ObjectDesc* o = find_fixed_object(index);
    if (o == nullptr) return {SdoAbort::no_object};
    const SubDesc* s = o->find(sub);
    if (s == nullptr) return {SdoAbort::no_sub_index};
    i.type = s->type;
    i.access = s->access;
    i.size = size_of(s->type);
    if (s->type == DataType::visible_string) {
      i.size = index == kParamSetIndex ? static_cast<std::uint32_t>(kResultTextCapacity)
                                       : static_cast<std::uint32_t>(default_string(*s, config_).size());
    } else if (s->type == DataType::domain) {
      i.size =
          index == kIdLogIndex ? static_cast<std::uint32_t>(kIdLogObjectSize) : static_cast<std::uint32_t>(kImageSize);
    }
    return i;
  }

  [[nodiscard]] SdoAbort begin_upload(std::uint16_t index, std::uint8_t sub, std::uint32_t& size) override {
    snap_valid_ = false;
    log_overwritten_ = false;
    const ObjectInfo i = info(index, sub);
    if (i.status != SdoAbort::none) return i.status;
    if (!readable(i.access)) return SdoAbort::write_only;
    std::uint32_t n = 0;
    const SdoAbort a = snapshot(index, sub, i, n);
    if (a != SdoAbort::none) return a;
    snap_index_ = index;
    snap_sub_ = sub;
    snap_size_ = n;
    snap_valid_ = true;
    size = n;
    return SdoAbort::none;
  }

  [[nodiscard]] SdoAbort read(std::uint16_t index, std::uint8_t sub, std::uint32_t offset,
                              std::span<std::uint8_t> out) override {
    if (!snap_valid_ || index != snap_index_ || sub != snap_sub_) return SdoAbort::general_error;
    if (offset > snap_size_ || out.size() > snap_size_ - offset) return SdoAbort::length_too_high;
    if (index == kIdLogIndex) return read_log(offset, out);
    std::copy_n(snap_.begin() + offset, out.size(), out.begin());
    return SdoAbort::none;
  }

  [[nodiscard]] SdoAbort write(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data) override {
    const ObjectInfo i = info(index, sub);
    if (i.status != SdoAbort::none) return i.status;
    if (!writable(i.access)) return SdoAbort::read_only;
    if (i.type != DataType::domain && i.type != DataType::visible_string && data.size() != i.size)
      return SdoAbort::length_mismatch;
    if (index >= kParameterIndexFirst && index <= kParameterIndexLast) {
      const ParamEntry* e = Objects::find(index, sub);
      if (e == nullptr) return SdoAbort::no_sub_index;
      return Objects::write(app_.parameters().staging(), *e, data);
    }
    const std::uint32_t v = le(data);
    switch (index) {
      case 0x1005:
        if ((v & 0x6000'0000U) != 0U || (v & 0x1FFF'F800U) != 0U) return SdoAbort::invalid_value;
        comm_.sync_cob_id = v;
        return SdoAbort::none;
      case 0x1010:
        if (v != kSaveSignature) return SdoAbort::cannot_store;
        return store_committed();
      case 0x1011:
        if (v != kLoadSignature) return SdoAbort::cannot_store;
        return restore_defaults();
      case 0x1014:
        return comm_.emcy.set_cob_id(v);
      case 0x1017:
        comm_.heartbeat.set_period(static_cast<std::uint16_t>(v), now_us_);
        return SdoAbort::none;
      case kParamSetIndex:
        return write_param_set(sub, v);
      case kParamImageIndex:
        return write_image(data);
      case pdo::kReferenceIndex: {
        std::array<std::int16_t, 3> next = reference_raw_;
        next[sub - 1U] = static_cast<std::int16_t>(static_cast<std::uint16_t>(v));
        std::array<std::uint8_t, 6> raw{};
        for (std::size_t k = 0; k < 3; ++k) pdo::put_i16(raw.data() + 2 * k, next[k]);
        if (submit_reference(raw) != firmware::CommandError::ok) return SdoAbort::device_state;
        return SdoAbort::none;
      }
      case pdo::kCommandIndex: {
        const firmware::CommandError e = submit_command_byte(static_cast<std::uint8_t>(v));
        if (e == firmware::CommandError::unknown_command) return SdoAbort::invalid_value;
        return e == firmware::CommandError::ok ? SdoAbort::none : SdoAbort::device_state;
      }
      default:
        break;
    }
    if (pdo_spec_of_index(index) != nullptr) return comm_.pdo.write(index, sub, v, now_us_);
    return SdoAbort::unsupported_access;
  }

 private:
  [[nodiscard]] static std::uint32_t le(std::span<const std::uint8_t> d) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < d.size() && k < 4; ++k) v |= static_cast<std::uint32_t>(d[k]) << (8U * k);
    return v;
  }
  void put(std::size_t at, std::uint32_t v, std::size_t bytes) {
    for (std::size_t k = 0; k < bytes; ++k) snap_[at + k] = static_cast<std::uint8_t>((v >> (8U * k)) & 0xFFU);
  }
  void put_f32(std::size_t at, float f) { put(at, std::bit_cast<std::uint32_t>(f), 4); }
  std::uint32_t put_string(std::string_view s) {
    const std::size_t n = std::min(s.size(), snap_.size());
    std::copy_n(s.begin(), n, snap_.begin());
    return static_cast<std::uint32_t>(n);
  }

  std::uint32_t payload_crc(const Params& p) {
    firmware::serialize(p, firmware::kFirmwareParamsSchema, 0,
                        std::span<std::uint8_t, kImageSize>(crc_image_.data(), kImageSize));
    return firmware::detail::get_u32(crc_image_.data() + 16);
  }

  // Fills snap_ with the value of (index, sub); n = its size.
  SdoAbort snapshot(std::uint16_t index, std::uint8_t sub, const ObjectInfo& i, std::uint32_t& n) {
    if (index >= kParameterIndexFirst && index <= kParameterIndexLast) {
      const ParamGroup* g = Objects::find_group(index);
      if (g == nullptr) return SdoAbort::no_object;
      if (sub == 0) {
        snap_[0] = g->count;
        n = 1;
        return SdoAbort::none;
      }
      const ParamEntry* e = Objects::find(index, sub);
      if (e == nullptr) return SdoAbort::no_sub_index;
      Objects::read(app_.parameters().staging(), *e, std::span<std::uint8_t, 4>(snap_.data(), 4));
      n = e->size();
      return SdoAbort::none;
    }
    const ObjectDesc* o = find_fixed_object(index);
    const SubDesc* s = o == nullptr ? nullptr : o->find(sub);
    if (s == nullptr) return SdoAbort::no_object;
    if (s->type == DataType::visible_string) {
      n = index == kParamSetIndex ? put_string(last_result_text()) : put_string(default_string(*s, config_));
      return SdoAbort::none;
    }
    if (s->type == DataType::domain) return snapshot_domain(index, n);
    std::uint32_t v = 0;
    const SdoAbort a = value_of(*o, *s, v);
    if (a != SdoAbort::none) return a;
    put(0, v, i.size);
    n = i.size;
    return SdoAbort::none;
  }

  SdoAbort snapshot_domain(std::uint16_t index, std::uint32_t& n) {
    auto& handover = app_.parameters();
    switch (index) {
      case kParamImageIndex:
        firmware::serialize(handover.last_committed(), firmware::kFirmwareParamsSchema, 0,
                            std::span<std::uint8_t, kImageSize>(snap_.data(), kImageSize));
        n = static_cast<std::uint32_t>(kImageSize);
        return SdoAbort::none;
      case kStagingImageIndex:
        firmware::serialize(handover.staging(), firmware::kFirmwareParamsSchema, 0,
                            std::span<std::uint8_t, kImageSize>(snap_.data(), kImageSize));
        n = static_cast<std::uint32_t>(kImageSize);
        return SdoAbort::none;
      case kIdLogIndex:
        return snapshot_log(n);
      default:
        return SdoAbort::no_object;
    }
  }

  SdoAbort snapshot_log(std::uint32_t& n) {
    if (app_.mode() == firmware::Mode::identify) return SdoAbort::device_state;
    const auto& log = app_.identification_log();
    const std::size_t size = log.size();
    put(0, kIdLogLayoutVersion, 2);
    put(2, log.motor(), 1);
    put(3, firmware::kIdLogRuns, 1);
    put(4, static_cast<std::uint32_t>(telemetry_.id_phase), 1);
    put(5, static_cast<std::uint32_t>(telemetry_.id_error), 1);
    put(6, static_cast<std::uint32_t>(log.samples_per_run()), 2);
    put(8, static_cast<std::uint32_t>(size), 2);
    put(10, app_.identification().guided() ? kIdLogFlagGuided : 0U, 2);
    put_f32(12, log.sample_period());
    put_f32(16, log.q_min());
    put_f32(20, log.q_max());
    put_f32(24, log.v100());
    put_f32(28, firmware::kIdVelocityLsb);
    put_f32(32, firmware::kIdDutyLsb);
    for (std::size_t r = 0; r < firmware::kIdLogRuns; ++r) {
      const firmware::IdRunInfo& run = log.run(r);
      const std::size_t at = kIdLogRunTable + kIdLogRunEntrySize * r;
      put(at, run.begin, 2);
      put(at + 2, run.size, 2);
      put_f32(at + 4, run.velocity);
      put_f32(at + 8, run.sample_period);
      put_f32(at + 12, run.temperature_start);
      put_f32(at + 16, run.temperature_end);
    }
    n = static_cast<std::uint32_t>(kIdLogHeaderSize + 4U * size);  // samples: read_log()
    return SdoAbort::none;
  }

  // Bytes [offset, offset + out.size()) of the log object: the header from
  // the snapshot, the samples { i16 velocity, i16 duty } from the log.
  SdoAbort read_log(std::uint32_t offset, std::span<std::uint8_t> out) {
    // An identification started since begin_upload() (here, or by someone
    // else and still running).
    if (log_overwritten_ || app_.mode() == firmware::Mode::identify) return SdoAbort::device_state;
    const auto& log = app_.identification_log();
    for (std::size_t k = 0; k < out.size(); ++k) {
      const std::size_t at = offset + k;
      if (at < kIdLogHeaderSize) {
        out[k] = snap_[at];
        continue;
      }
      const std::size_t rel = at - kIdLogHeaderSize;
      const firmware::IdSample& smp = log.raw(rel / 4U);
      const auto v = static_cast<std::uint16_t>((rel % 4U) < 2U ? smp.velocity : smp.duty);
      out[k] = static_cast<std::uint8_t>((rel % 2U) == 0U ? v & 0xFFU : v >> 8U);
    }
    return SdoAbort::none;
  }

  // Numeric values of the fixed objects.
  SdoAbort value_of(const ObjectDesc& o, const SubDesc& s, std::uint32_t& v) {
    const std::uint16_t index = o.index;
    const std::uint8_t sub = s.sub;
    switch (index) {
      case 0x1001:
        v = comm_.emcy.error_register();
        return SdoAbort::none;
      case 0x1005:
        v = comm_.sync_cob_id;
        return SdoAbort::none;
      case 0x1014:
        v = comm_.emcy.cob_id();
        return SdoAbort::none;
      case 0x1017:
        v = comm_.heartbeat.period_ms();
        return SdoAbort::none;
      case kParamSetIndex:
        return param_set_value(sub, v);
      case pdo::kTelemetryIndex:
        return telemetry_value(sub, v);
      case pdo::kReferenceIndex:
        v = sub == 0 ? 3U : static_cast<std::uint16_t>(reference_raw_[sub - 1U]);
        return SdoAbort::none;
      case pdo::kCommandIndex:
        v = command_byte_;
        return SdoAbort::none;
      case pdo::kCommandResultIndex:
        v = static_cast<std::uint8_t>(last_command_result_);
        return SdoAbort::none;
      case pdo::kCanCountersIndex:
        return can_counters_value(sub, v);
      case kIdProgressIndex:
        return id_progress_value(sub, v);
      default:
        break;
    }
    if (pdo_spec_of_index(index) != nullptr) return comm_.pdo.read(index, sub, v);
    v = default_value(o, s, config_);  // constants: device type, identity, SDO COB-IDs, 0x1010/0x1011
    return SdoAbort::none;
  }

  SdoAbort id_progress_value(std::uint8_t sub, std::uint32_t& v) {
    namespace ip = id_progress_sub;
    refresh_telemetry();
    switch (sub) {
      case 0:
        v = ip::kHighest;
        return SdoAbort::none;
      case ip::kPhase:
        v = static_cast<std::uint8_t>(telemetry_.id_phase);
        return SdoAbort::none;
      case ip::kRun:
        v = telemetry_.id_run;
        return SdoAbort::none;
      case ip::kSamples:
        v = telemetry_.id_samples;
        return SdoAbort::none;
      case ip::kError:
        v = static_cast<std::uint8_t>(telemetry_.id_result);
        return SdoAbort::none;
      case ip::kMotor:
        v = telemetry_.id_motor;
        return SdoAbort::none;
      default:
        return SdoAbort::no_sub_index;
    }
  }

  SdoAbort param_set_value(std::uint8_t sub, std::uint32_t& v) {
    namespace ps = param_set_sub;
    switch (sub) {
      case 0:
        v = ps::kHighest;
        return SdoAbort::none;
      case ps::kLastResult:
        v = last_result_;
        return SdoAbort::none;
      case ps::kCommittedCrc:
        v = committed_crc_;
        return SdoAbort::none;
      case ps::kPending:
        v = app_.parameters().pending() ? 1U : 0U;
        return SdoAbort::none;
      case ps::kStagingCrc:
        v = payload_crc(app_.parameters().staging());
        return SdoAbort::none;
      case ps::kSchemaVersion:
        v = firmware::kFirmwareParamsSchema;
        return SdoAbort::none;
      case ps::kStoredCrc:
        v = stored_crc_;
        return SdoAbort::none;
      case ps::kAppliedCount:
        refresh_telemetry();
        v = telemetry_.params_applied;
        return SdoAbort::none;
      default:
        return SdoAbort::write_only;
    }
  }

  SdoAbort can_counters_value(std::uint8_t sub, std::uint32_t& v) const {
    const drivers::CanErrorCounters& c = comm_.can_counters;
    switch (sub) {
      case 0:
        v = pdo::kCanCountersHighestSub;
        return SdoAbort::none;
      case pdo::kSubTec:
        v = c.tec;
        return SdoAbort::none;
      case pdo::kSubRec:
        v = c.rec;
        return SdoAbort::none;
      case pdo::kSubBusOffEvents:
        v = c.bus_off_events;
        return SdoAbort::none;
      case pdo::kSubRxOverruns:
        v = c.rx_overruns;
        return SdoAbort::none;
      case pdo::kSubTxErrors:
        v = c.tx_errors;
        return SdoAbort::none;
      default:
        return SdoAbort::no_sub_index;
    }
  }

  SdoAbort telemetry_value(std::uint8_t sub, std::uint32_t& v) {
    if (sub == 0) {
      v = pdo::kTelemetryHighestSub;
      return SdoAbort::none;
    }
    refresh_telemetry();
    const pdo::TelemetryValues t = telemetry_values();
    const auto i16 = [](float x, float lsb) {
      return static_cast<std::uint32_t>(static_cast<std::uint16_t>(pdo::to_raw(x, lsb)));
    };
    if (sub >= pdo::kSubQ1 && sub < pdo::kSubQ1 + 3) {
      v = i16(t.q[sub - pdo::kSubQ1], pdo::kAngleLsb);
    } else if (sub >= pdo::kSubQd1 && sub < pdo::kSubQd1 + 3) {
      v = i16(t.qd[sub - pdo::kSubQd1], pdo::kVelocityLsb);
    } else if (sub >= pdo::kSubTau1 && sub < pdo::kSubTau1 + 3) {
      v = i16(t.tau[sub - pdo::kSubTau1], pdo::kTorqueLsb);
    } else if (sub == pdo::kSubMode) {
      v = t.mode;
    } else if (sub == pdo::kSubStatus) {
      v = t.status;
    } else if (sub >= pdo::kSubTemperature1 && sub < pdo::kSubTemperature1 + 3) {
      // From the same snapshot (the loop's sensor sample): no state of its own.
      v = i16(static_cast<float>(telemetry_.temperature(sub - pdo::kSubTemperature1)), pdo::kTemperatureLsb);
    } else {
      v = t.fault;
    }
    return SdoAbort::none;
  }

  // ---- the parameter set ---------------------------------------------------------

  SdoAbort write_param_set(std::uint8_t sub, std::uint32_t v) {
    auto& handover = app_.parameters();
    if (sub == param_set_sub::kCommit) {
      if (v != 1U) return SdoAbort::invalid_value;
      const firmware::ParamResult r = handover.commit();
      set_result(r);
      if (!r.ok()) return SdoAbort::cannot_store;
      committed_crc_ = payload_crc(handover.last_committed());
      return SdoAbort::none;
    }
    if (sub == param_set_sub::kDiscard) {
      if (v != 1U) return SdoAbort::invalid_value;
      handover.discard_staging();
      set_result(firmware::ParamResult::pass());
      return SdoAbort::none;
    }
    return SdoAbort::read_only;
  }

  SdoAbort write_image(std::span<const std::uint8_t> data) {
    firmware::ParamResult r{};
    if (data.size() != kImageSize) {
      r = firmware::ParamResult::fail(firmware::ParamError::bad_length, "image", "not the size of an image");
    } else {
      r = firmware::deserialize(data, firmware::kFirmwareParamsSchema, app_.parameters().staging());
    }
    set_result(r);
    return r.ok() ? SdoAbort::none : SdoAbort::cannot_store;
  }

  SdoAbort store_committed() {
    const Params& p = app_.parameters().last_committed();
    const firmware::StoreResult s = store_.store(p);
    return finish_store(s, p);
  }

  SdoAbort restore_defaults() {
    auto& handover = app_.parameters();
    const Params defaults{};
    const firmware::ParamResult r = firmware::check_config(defaults);
    if (!r.ok()) {
      set_result(r);
      return SdoAbort::cannot_store;
    }
    handover.staging() = defaults;
    handover.publish(defaults);
    committed_crc_ = payload_crc(defaults);
    return finish_store(store_.store(defaults), defaults);
  }

  SdoAbort finish_store(const firmware::StoreResult& s, const Params& p) {
    using firmware::StoreError;
    if (s.ok()) {
      stored_crc_ = payload_crc(p);
      set_result(firmware::ParamResult::pass());
      return SdoAbort::none;
    }
    if (s.error == StoreError::invalid_config) {
      set_result(s.param);
      return SdoAbort::cannot_store;
    }
    last_result_ = static_cast<std::uint8_t>(0x80U | static_cast<std::uint8_t>(s.error));
    text_size_ = 0;
    append("store: ");
    append(firmware::to_string(s.error));
    return SdoAbort::hardware_error;
  }

  void set_result(const firmware::ParamResult& r) {
    last_result_ = static_cast<std::uint8_t>(r.error);
    if (r.ok()) {
      set_text("ok");
      return;
    }
    text_size_ = 0;
    // (name_or_empty: GCC 12's -Wnull-dereference sees a null path through
    // find_by_field's loop once a field name is unique.)
    const std::string_view full = Objects::name_or_empty(Objects::find_by_field(r.group, r.field));
    if (!full.empty()) {
      append(full);
    } else {
      if (!r.group.empty()) {
        append(r.group);
        append(".");
      }
      append(r.field);
    }
    append(": ");
    append(r.detail);
  }
  void set_text(std::string_view s) {
    text_size_ = 0;
    append(s);
  }
  void append(std::string_view s) {
    for (const char c : s) {
      if (text_size_ >= text_.size()) return;
      text_[text_size_++] = c;
    }
  }

  const CanopenNodeConfig& config_;
  App& app_;
  Store& store_;
  CommunicationObjects& comm_;
  std::uint32_t now_us_ = 0;

  TelemetryT telemetry_{};
  bool have_telemetry_ = false;
  bool reference_accepted_ = false;
  std::array<std::int16_t, 3> reference_raw_{};
  std::uint8_t command_byte_ = 0;
  firmware::CommandError last_command_result_ = firmware::CommandError::ok;

  std::uint8_t last_result_ = 0;
  std::array<char, kResultTextCapacity> text_{};
  std::size_t text_size_ = 0;
  std::uint32_t committed_crc_ = 0;
  std::uint32_t stored_crc_ = 0;

  std::array<std::uint8_t, kSnapshotSize> snap_{};
  std::uint32_t snap_size_ = 0;
  std::uint16_t snap_index_ = 0;
  std::uint8_t snap_sub_ = 0;
  bool snap_valid_ = false;
  bool log_overwritten_ = false;  // an identification was started since begin_upload()
  firmware::ImageBuffer<Params> crc_image_{};
};

}  // namespace phalanx::canopen
