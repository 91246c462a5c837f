// The dashboard's side of the CAN bus (see hand_session.hpp).
#include "host_tools/ui/hand_session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "control/kinematics/finger_kinematics.hpp"
#include "drivers/can/frame_timing.hpp"
#include "firmware/app/commands.hpp"
#include "firmware/canopen/object_table.hpp"
#include "firmware/canopen/parameter_objects.hpp"
#include "firmware/identify/identification.hpp"
#include "host_tools/bus/sim_hand_bus.hpp"
#include "host_tools/canlog/candump_log.hpp"
#include "host_tools/canopen/nmt_master.hpp"
#include "host_tools/canopen/param_transfer.hpp"
#include "host_tools/canopen/param_write.hpp"
#include "host_tools/canopen/sdo_client.hpp"
#include "host_tools/identify/friction_fit.hpp"
#include "host_tools/identify/id_log.hpp"
#include "host_tools/identify/id_session.hpp"
#include "host_tools/params/param_diff.hpp"
#include "host_tools/params/param_q16_check.hpp"
#include "host_tools/params/param_set_file.hpp"

namespace phalanx::ui {

namespace pdo = canopen::pdo;
namespace idf = host::identify;
using Objects = canopen::ParameterObjects<firmware::FirmwareParams>;

namespace {

constexpr std::uint32_t kCobHeartbeat = 0x700;
constexpr std::uint32_t kCobNodeMask = 0x7F;
constexpr std::uint8_t kNmtStateMask = 0x7F;
constexpr double kPeakOfBlend = 0.75;  // JointMotion: peak velocity |D| / (0.75 T)
constexpr double kMsPerS = 1e3;
constexpr double kUsPerS = 1e6;
constexpr double kNsPerS = 1e9;
constexpr int kCurvePoints = 120;         // grid of each fitted model's torque-velocity curve (per direction)
constexpr std::size_t kMaxPoints = 4000;  // measured points served at most (every k-th beyond)

/// Thrown from the servicing bus when the page's stop aborts an identification.
struct IdentifyAborted {};

double wall_s() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08X", static_cast<unsigned>(v));
  return b;
}

std::string nmt_text(std::uint8_t s) {
  switch (s) {
    case 0x00:
      return "boot-up";
    case 0x04:
      return "stopped";
    case 0x05:
      return "operational";
    case 0x7F:
      return "pre-operational";
    default:
      return "state " + std::to_string(s);
  }
}

Joints joints_of(const std::array<float, 3>& m) { return bridge::joints_of_motors(m); }

/// A float limit as the double that prints like it (0.01, not 0.00999999977).
double shortest(float v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.7g", static_cast<double>(v));
  return std::strtod(b, nullptr);
}

}  // namespace

const char* to_string(Drive d) {
  switch (d) {
    case Drive::idle:
      return "idle";
    case Drive::run:
      return "run";
    case Drive::jog:
      return "jog";
    case Drive::hold:
      return "hold";
  }
  return "?";
}

// Every frame in and out: history (candump export), bus load, and while a
// blocking SDO transfer waits, the TPDOs and keepalives (see the header).
class HandSession::ServicingBus final : public host::HostBus {
 public:
  ServicingBus(HandSession& s, host::HostBus& inner) : s_(s), inner_(inner) {}
  void send(const drivers::CanFrame& f) override {
    inner_.send(f);
    s_.record(f, true);
  }
  std::optional<drivers::CanFrame> receive(host::Micros timeout) override {
    const host::Micros end = inner_.now() + timeout;
    const host::Micros slice(static_cast<std::int64_t>(static_cast<double>(s_.p_.loop_period) * kUsPerS));
    for (;;) {
      s_.service();
      const host::Micros now = inner_.now();
      if (now >= end) return std::nullopt;
      auto f = inner_.receive(std::min(end - now, slice));
      if (f) {
        s_.record(*f, false);
        s_.on_frame(*f);
        return f;
      }
    }
  }
  [[nodiscard]] host::Micros now() const override { return inner_.now(); }
  void wait(host::Micros d) override {
    const host::Micros end = inner_.now() + d;
    while (inner_.now() < end) (void)receive(end - inner_.now());
  }
  [[nodiscard]] std::string name() const override { return inner_.name(); }
  [[nodiscard]] bool fd() const override { return inner_.fd(); }

 private:
  HandSession& s_;
  host::HostBus& inner_;
};

HandSession::HandSession(host::HostBus& bus, const board::sim_hand::HandDescription& hand, const UiParams& p)
    : raw_bus_(bus),
      bus_(std::make_unique<ServicingBus>(*this, bus)),
      link_(*bus_, hand),
      hand_(hand),
      p_(p),
      drive_(hand.fingers.size()) {
  t0_ = raw_bus_.now();
  publish_hand_model();  // names and nodes; the ranges once prepare_and_start() has read them
}

HandSession::~HandSession() = default;

double HandSession::now_s() const { return static_cast<double>((raw_bus_.now() - t0_).count()) / kUsPerS; }

void HandSession::record(const drivers::CanFrame& f, bool sent) {
  const drivers::BusTiming timing{hand_.bus.nominal_bitrate, hand_.bus.data_bitrate, hand_.bus.fd};
  load_bits_ += drivers::frame_time_ns(drivers::frame_bits_worst(f), timing);
  ++(sent ? frames_tx_ : frames_rx_);
  const double w = wall_s();
  const std::lock_guard lock(history_mutex_);
  history_.push_back({w, f, sent});
  while (!history_.empty() && history_.front().wall_s < w - static_cast<double>(p_.history)) history_.pop_front();
}

void HandSession::set_log(std::function<void(const std::string&, const std::string&)> log) {
  const std::lock_guard lock(log_mutex_);
  log_ = std::move(log);
}

void HandSession::log(const std::string& level, const std::string& text) {
  const std::lock_guard lock(log_mutex_);
  if (log_) {
    log_(level, text);
  } else {
    std::fprintf(stderr, "phalanx ui: %s: %s\n", level.c_str(), text.c_str());
  }
}

std::optional<std::size_t> HandSession::finger_index(const std::string& name) const {
  for (std::size_t i = 0; i < hand_.fingers.size(); ++i) {
    if (hand_.fingers[i].name == name) return i;
  }
  return std::nullopt;
}

void HandSession::prepare_and_start() {
  try {
    link_.prepare();
  } catch (const std::exception& e) {
    throw std::runtime_error(e.what());
  }
  for (std::size_t i = 0; i < drive_.size(); ++i) {
    host::ParamLink pl(*bus_, link_.fingers()[i].node);
    drive_[i].committed = pl.read_committed();
    drive_[i].committed_valid = true;
    drive_[i].stored_crc = pl.state().stored_crc;
  }
  link_.start();
  publish_hand_model();
  publish_overview();
}

void HandSession::on_frame(const drivers::CanFrame& f) {
  if (!f.extended && !f.rtr && (f.id & ~kCobNodeMask) == kCobHeartbeat && f.len >= 1U) {
    for (std::size_t i = 0; i < drive_.size(); ++i) {
      if (link_.fingers()[i].node == (f.id & kCobNodeMask)) {
        drive_[i].nmt = nmt_text(static_cast<std::uint8_t>(f.data[0] & kNmtStateMask));
      }
    }
    return;
  }
  const std::optional<std::size_t> i = link_.handle(f);
  if (!i) return;
  const bridge::FingerLink& fl = link_.fingers()[*i];
  const FingerDrive& d = drive_[*i];
  Sample s;
  s.finger = static_cast<std::uint8_t>(*i);
  s.t_s = now_s();
  s.rx_wall_ms = wall_s() * kMsPerS;
  s.q = joints_of(fl.telemetry.q);
  s.qd = joints_of(fl.telemetry.qd);  // the map is linear: velocities map alike
  for (std::size_t a = 0; a < 3; ++a) s.tau[a] = static_cast<double>(fl.telemetry.tau[a]);
  if (d.ref_valid && d.drive != Drive::idle) {
    s.ref = d.ref;
  } else {
    s.ref.fill(std::nan(""));
  }
  if (d.move_dir[0] != 0.0 || d.move_dir[1] != 0.0) {
    // c = u turned +90 deg in the (abd, flex) plane (board/sim/tracking_metrics.hpp).
    const double da = s.q[1] - d.move_start[1];
    const double df = s.q[2] - d.move_start[2];
    s.cross = -d.move_dir[1] * da + d.move_dir[0] * df;
  }
  s.mode = fl.telemetry.mode;
  s.fault = fl.telemetry.fault;
  ++samples_total_;
  const std::lock_guard lock(sample_mutex_);
  samples_.push_back(s);
}

std::vector<Sample> HandSession::take_samples() {
  std::vector<Sample> out;
  const std::lock_guard lock(sample_mutex_);
  out.swap(samples_);
  return out;
}

std::future<CommandResult> HandSession::submit(Command c) {
  if (identifying_.load()) {
    if (c.kind == Command::Kind::stop) {
      identify_abort_.store(true);  // the servicing bus aborts the sequence; then stop_all() runs
    } else {
      std::promise<CommandResult> refused;
      refused.set_value(
          CommandResult{false, "identification is running: wait for it to finish or press STOP (nothing done)", {}});
      return refused.get_future();
    }
  }
  auto p = std::make_unique<Pending>();
  p->command = std::move(c);
  std::future<CommandResult> f = p->result.get_future();
  const std::lock_guard lock(queue_mutex_);
  queue_.push_back(std::move(p));
  return f;
}

void HandSession::owner_gone(std::uint64_t owner) {
  if (owner == 0) return;
  const std::lock_guard lock(queue_mutex_);
  gone_.push_back(owner);
}

nlohmann::json HandSession::identify_result() const {
  const std::lock_guard lock(overview_mutex_);
  return identify_result_;
}

void HandSession::set_identify_state(nlohmann::json state) {
  const std::lock_guard lock(overview_mutex_);
  identify_state_ = std::move(state);
}

std::string HandSession::overview() const {
  const std::lock_guard lock(overview_mutex_);
  return overview_;
}

nlohmann::json HandSession::hand_model() const {
  const std::lock_guard lock(overview_mutex_);
  return hand_model_;
}

// Built on the bus thread (the ranges change with a committed set), read by the server's.
void HandSession::publish_hand_model() {
  nlohmann::json j;
  j["name"] = hand_.name;
  j["bus"] = raw_bus_.name();
  j["joints"] = {"dist", "abd", "flex"};
  j["fingers"] = nlohmann::json::array();
  for (const bridge::FingerLink& f : link_.fingers()) {
    nlohmann::json r;
    r["name"] = f.name;
    r["node"] = f.node;
    r["lo_deg"] = {host::deg(f.ranges.lo[0]), host::deg(f.ranges.lo[1]), host::deg(f.ranges.lo[2])};
    r["hi_deg"] = {host::deg(f.ranges.hi[0]), host::deg(f.ranges.hi[1]), host::deg(f.ranges.hi[2])};
    r["velocity_max_deg_s"] = host::deg(f.ranges.velocity_max);
    j["fingers"].push_back(r);
  }
  const std::lock_guard lock(overview_mutex_);
  hand_model_ = std::move(j);
}

std::string HandSession::candump(double from_wall_ms, double to_wall_ms) const {
  std::ostringstream out;
  host::CandumpWriter w(out, raw_bus_.name() == "sim" ? "sim" : raw_bus_.name().substr(raw_bus_.name().find(':') + 1));
  const std::lock_guard lock(history_mutex_);
  for (const Logged& l : history_) {
    const double ms = l.wall_s * kMsPerS;
    if (ms >= from_wall_ms && ms <= to_wall_ms) w.write(l.frame, l.wall_s);
  }
  return out.str();
}

// ---- the loop ---------------------------------------------------------------

void HandSession::send_ref(std::size_t i, double t) {
  FingerDrive& d = drive_[i];
  link_.send_reference(i, d.ref);
  d.next_send = t + static_cast<double>(d.drive == Drive::jog ? p_.reference_period : p_.keepalive_period);
}

void HandSession::service() {
  if (in_service_) return;
  if (identifying_.load() && identify_abort_.load()) throw IdentifyAborted{};
  in_service_ = true;
  const double t = now_s();
  if (identifying_.load() && t >= next_overview_) {
    publish_overview();  // the run() loop waits for the identification meanwhile
    next_overview_ = t + static_cast<double>(p_.overview_period);
  }
  for (std::size_t i = 0; i < drive_.size(); ++i) {
    FingerDrive& d = drive_[i];
    if (d.drive == Drive::idle) continue;
    const auto mode = static_cast<firmware::Mode>(link_.fingers()[i].telemetry.mode);
    if (mode == firmware::Mode::fault) {
      d.drive = Drive::idle;
      d.motion.reset();
      log("error",
          link_.fingers()[i].name + ": fault (" +
              std::string(firmware::to_string(static_cast<firmware::FaultReason>(link_.fingers()[i].telemetry.fault))) +
              "): no longer driven");
      continue;
    }
    if (d.drive == Drive::hold && t - d.hold_start >= static_cast<double>(p_.hold_time)) {
      link_.send_command(i, pdo::kCommandIdle);
      d.drive = Drive::idle;
      d.owner = 0;
      log("info", link_.fingers()[i].name + ": idle after " + std::to_string(static_cast<int>(p_.hold_time * 1e3F)) +
                      " ms of hold");
      continue;
    }
    if (d.drive == Drive::jog && d.motion) {
      const double tm = t - d.motion_t0;
      d.ref = d.motion->at(tm);
      if (tm >= d.motion->duration()) {
        d.drive = Drive::run;
        d.motion.reset();
      }
    }
    if (t >= d.next_send) send_ref(i, t);
  }
  in_service_ = false;
}

void HandSession::publish_overview() {
  const double t = now_s();
  if (t > load_window_start_) {
    bus_load_ = static_cast<double>(load_bits_) / kNsPerS / (t - load_window_start_);
  }
  load_bits_ = 0;
  load_window_start_ = t;
  nlohmann::json j;
  j["t"] = "ov";
  j["time_s"] = t;
  nlohmann::json fingers = nlohmann::json::array();
  for (std::size_t i = 0; i < drive_.size(); ++i) {
    const bridge::FingerLink& f = link_.fingers()[i];
    const FingerDrive& d = drive_[i];
    nlohmann::json r;
    r["name"] = f.name;
    r["node"] = f.node;
    r["nmt"] = d.nmt;
    r["mode"] = std::string(firmware::to_string(static_cast<firmware::Mode>(f.telemetry.mode)));
    r["fault"] = std::string(firmware::to_string(static_cast<firmware::FaultReason>(f.telemetry.fault)));
    r["status"] = f.telemetry.status;
    r["crc"] = hex32(f.param_crc);
    r["stored_crc"] = hex32(d.stored_crc);
    r["tpdos"] = f.tpdo_frames;
    r["emcy"] = f.emcy_frames;
    r["last_emcy"] = f.emcy_frames > 0 ? hex32(f.last_emcy_code).substr(6) : "-";
    r["drive"] = to_string(d.drive);
    r["owned"] = d.owner != 0;
    // By SDO, one value per slow_poll_period (null until all were read once).
    if (f.have_temperature) {
      r["temperature"] = {f.temperature_c[0], f.temperature_c[1], f.temperature_c[2]};
    } else {
      r["temperature"] = nullptr;
    }
    if (f.have_can) {
      r["can"] = {{"tec", f.can.tec},
                  {"rec", f.can.rec},
                  {"bus_off", f.can.bus_off_events},
                  {"rx_overruns", f.can.rx_overruns},
                  {"tx_errors", f.can.tx_errors}};
    } else {
      r["can"] = nullptr;
    }
    r["slow_reads"] = f.slow_reads;
    r["poll_error"] = f.poll_error;
    fingers.push_back(r);
  }
  j["fingers"] = fingers;
  {
    const std::lock_guard lock(overview_mutex_);
    j["identify"] = identify_state_;
  }
  const bridge::BusCounters& c = link_.counters();
  j["bus"] = {{"name", raw_bus_.name()},   {"load", bus_load_},       {"error", bus_error_},
              {"frames_rx", frames_rx_},   {"frames_tx", frames_tx_}, {"send_errors", c.send_errors},
              {"last_error", c.last_error}};
  const std::lock_guard lock(overview_mutex_);
  overview_ = j.dump();
}

// One SDO read per call: HandLink::poll_slow's next value (it goes through
// a finger's nine, then the next finger), and after the nine the finger's
// stored CRC (the dashboard's own tenth).
void HandSession::slow_poll() {
  if (drive_.empty()) return;
  const std::size_t i = poll_finger_;
  bridge::FingerLink& f = link_.fingers()[i];
  const std::string before = f.poll_error;
  if (poll_slot_ < bridge::kSlowValues) {
    // The frames read meanwhile went through the servicing bus's on_frame already.
    link_.poll_slow([](const drivers::CanFrame&) {});
    ++poll_slot_;
  } else {
    host::SdoClient sdo(*bus_, f.node);
    try {
      drive_[i].stored_crc = sdo.read_u32(canopen::kParamSetIndex, canopen::param_set_sub::kStoredCrc);
      ++f.slow_reads;
      f.poll_error.clear();
    } catch (const host::BusError&) {
      throw;
    } catch (const std::exception& e) {
      f.poll_error = e.what();
    }
    poll_slot_ = 0;
    poll_finger_ = (poll_finger_ + 1) % drive_.size();
  }
  if (f.poll_error != before) {
    if (f.poll_error.empty()) {
      log("info", f.name + ": answers again");
    } else {
      log("error", f.name + ": " + f.poll_error);
    }
  }
}

void HandSession::run(const std::atomic<bool>& stop) {
  while (!stop.load()) {
    std::vector<std::unique_ptr<Pending>> work;
    std::vector<std::uint64_t> gone;
    {
      const std::lock_guard lock(queue_mutex_);
      while (!queue_.empty()) {
        work.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
      gone.swap(gone_);
    }
    for (const std::uint64_t owner : gone) {
      for (std::size_t i = 0; i < drive_.size(); ++i) {
        FingerDrive& d = drive_[i];
        if (d.owner != owner || d.drive == Drive::idle || d.drive == Drive::hold) continue;
        d.drive = Drive::hold;  // frozen reference: the one in force now
        d.motion.reset();
        d.hold_start = now_s();
        log("info", link_.fingers()[i].name + ": its page went away: hold (frozen reference), idle in " +
                        std::to_string(static_cast<int>(p_.hold_time * 1e3F)) + " ms");
      }
    }
    for (auto& w : work) {
      CommandResult r;
      try {
        r = execute(w->command);
      } catch (const host::BusError& e) {
        r.error = std::string("the bus failed: ") + e.what();
      } catch (const std::exception& e) {
        r.error = e.what();
      }
      if (!r.ok) log("error", r.error);
      w->result.set_value(std::move(r));
    }
    if (identify_job_) {
      run_identify();  // blocks this loop; the servicing bus keeps the rest of the hand going
      continue;
    }
    const double t = now_s();
    try {
      if (t >= next_poll_) {
        slow_poll();
        next_poll_ = t + static_cast<double>(p_.slow_poll_period);
      }
      if (t >= next_overview_) {
        publish_overview();
        next_overview_ = t + static_cast<double>(p_.overview_period);
      }
      (void)bus_->receive(host::Micros(static_cast<std::int64_t>(static_cast<double>(p_.loop_period) * kUsPerS)));
      if (!bus_error_.empty()) {
        log("info", "the bus is back: " + raw_bus_.name());
        bus_error_.clear();
        publish_overview();
      }
    } catch (const host::BusError& e) {
      // Said once (and on the page's banner until it is back), not every pass.
      if (bus_error_ != e.what()) {
        log("error", "the bus went away: " + std::string(e.what()) +
                         "; no finger is driven now (a running finger's own command timeout stops it)");
      }
      bus_error_ = e.what();
      for (FingerDrive& d : drive_) {
        d.drive = Drive::idle;
        d.motion.reset();
        d.owner = 0;
      }
      publish_overview();
      try {
        raw_bus_.wait(host::Micros(static_cast<std::int64_t>(static_cast<double>(p_.overview_period) * kUsPerS)));
      } catch (const std::exception&) {
        // A bus that cannot even wait: the wall clock's pause, then try again.
        std::this_thread::sleep_for(std::chrono::duration<double>(static_cast<double>(p_.overview_period)));
      }
    }
  }
  // The end: every finger that was driven goes idle.
  for (std::size_t i = 0; i < drive_.size(); ++i) {
    if (drive_[i].drive == Drive::idle) continue;
    drive_[i].drive = Drive::idle;
    try {
      link_.send_command(i, pdo::kCommandIdle);
    } catch (const std::exception&) {
    }
  }
  try {
    raw_bus_.wait(host::Micros(static_cast<std::int64_t>(static_cast<double>(p_.loop_period) * kUsPerS * 5)));
  } catch (const std::exception&) {
  }
  std::vector<std::unique_ptr<Pending>> left;
  {
    const std::lock_guard lock(queue_mutex_);
    while (!queue_.empty()) {
      left.push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
  }
  for (auto& w : left) w->result.set_value(CommandResult{false, "the dashboard is shutting down", {}});
}

// ---- commands ---------------------------------------------------------------

std::string HandSession::reason_of_last_command(std::size_t i) {
  host::SdoClient sdo(*bus_, link_.fingers()[i].node);
  try {
    const std::uint8_t r = sdo.read_u8(pdo::kCommandResultIndex, 0);
    return std::string(firmware::to_string(static_cast<firmware::CommandError>(r)));
  } catch (const std::exception& e) {
    return std::string("(its reason could not be read: ") + e.what() + ")";
  }
}

CommandResult HandSession::set_mode(std::size_t i, std::uint8_t command, firmware::Mode expect, std::uint64_t owner) {
  const std::string& name = link_.fingers()[i].name;
  FingerDrive& d = drive_[i];
  if (expect == firmware::Mode::run && d.drive == Drive::idle) {
    d.ref = host::clamp_into(joints_of(link_.fingers()[i].telemetry.q), link_.fingers()[i].ranges);
  }
  link_.send_command(i, command);
  const double until = now_s() + static_cast<double>(p_.mode_confirm_timeout);
  // The finger confirms in its next TPDO1 (10 ms); references flow meanwhile.
  if (expect == firmware::Mode::run) {
    d.drive = Drive::run;
    d.ref_valid = true;
    d.owner = owner;
    d.move_dir = {0.0, 0.0};
    d.next_send = 0.0;
  } else {
    d.drive = Drive::idle;
    d.motion.reset();
    d.owner = 0;
  }
  while (now_s() < until) {
    (void)bus_->receive(host::Micros(static_cast<std::int64_t>(static_cast<double>(p_.loop_period) * kUsPerS)));
    if (static_cast<firmware::Mode>(link_.fingers()[i].telemetry.mode) == expect) {
      // A TPDO1 sent before the command was taken may still say the old mode;
      // one more period settles it.
      return CommandResult{true, "", {{"finger", name}, {"mode", std::string(firmware::to_string(expect))}}};
    }
  }
  d.drive = Drive::idle;
  d.owner = 0;
  const std::string why = reason_of_last_command(i);
  return CommandResult{
      false,
      name + ": " + std::string(firmware::to_string(expect)) + " refused by the finger: " + why + " (mode " +
          std::string(firmware::to_string(static_cast<firmware::Mode>(link_.fingers()[i].telemetry.mode))) + ")",
      {}};
}

CommandResult HandSession::jog(const Command& c) {
  const bridge::FingerLink& f = link_.fingers()[c.finger];
  FingerDrive& d = drive_[c.finger];
  const host::JointRanges& r = f.ranges;
  for (std::size_t a = 0; a < 3; ++a) {
    if (!std::isfinite(c.target[a]) || c.target[a] < r.lo[a] || c.target[a] > r.hi[a]) {
      char b[160];
      std::snprintf(b, sizeof b, "%s: jog refused, nothing sent: %s %.2f deg is outside [%.2f, %.2f] deg",
                    f.name.c_str(), host::kJointNames[a], host::deg(c.target[a]), host::deg(r.lo[a]),
                    host::deg(r.hi[a]));
      return CommandResult{false, b, {}};
    }
  }
  const Joints start = d.drive == Drive::idle ? host::clamp_into(joints_of(f.telemetry.q), r) : d.ref;
  double longest = 0.0;
  for (std::size_t a = 0; a < 3; ++a) longest = std::max(longest, std::abs(c.target[a] - start[a]));
  const double speed = static_cast<double>(p_.jog_speed_fraction) * r.velocity_max;
  const double duration = std::max(static_cast<double>(p_.jog_min_duration), longest / (kPeakOfBlend * speed));
  host::JointMotion motion = host::JointMotion::to_target(start, c.target, duration, r);  // throws MotionRefused
  if (d.drive == Drive::idle || d.drive == Drive::hold) {
    if (d.drive == Drive::idle) {
      CommandResult run = set_mode(c.finger, pdo::kCommandRun, firmware::Mode::run, c.owner);
      if (!run.ok) return run;
    }
    d.drive = Drive::run;
  }
  d.owner = c.owner != 0 ? c.owner : d.owner;
  d.motion = motion;
  d.motion_t0 = now_s();
  d.move_start = d.ref;
  const double du = c.target[1] - d.ref[1];
  const double df = c.target[2] - d.ref[2];
  const double n = std::hypot(du, df);
  d.move_dir = n > 0.0 ? std::array<double, 2>{du / n, df / n} : std::array<double, 2>{0.0, 0.0};
  d.drive = Drive::jog;
  return CommandResult{true,
                       "",
                       {{"finger", f.name},
                        {"duration_s", duration},
                        {"target_deg", {host::deg(c.target[0]), host::deg(c.target[1]), host::deg(c.target[2])}}}};
}

CommandResult HandSession::stop_all() {
  for (std::size_t i = 0; i < drive_.size(); ++i) {
    link_.send_command(i, pdo::kCommandIdle);
    drive_[i].drive = Drive::idle;
    drive_[i].motion.reset();
    drive_[i].owner = 0;
  }
  log("info", "stop: every finger commanded idle");
  const double until = now_s() + static_cast<double>(p_.mode_confirm_timeout);
  std::vector<std::string> not_idle;
  for (;;) {
    not_idle.clear();
    for (const bridge::FingerLink& f : link_.fingers()) {
      const auto m = static_cast<firmware::Mode>(f.telemetry.mode);
      if (m != firmware::Mode::idle && m != firmware::Mode::fault) not_idle.push_back(f.name);
    }
    if (not_idle.empty() || now_s() >= until) break;
    (void)bus_->receive(host::Micros(static_cast<std::int64_t>(static_cast<double>(p_.loop_period) * kUsPerS)));
  }
  if (!not_idle.empty()) {
    std::string names;
    for (const std::string& n : not_idle) names += (names.empty() ? "" : ", ") + n;
    return CommandResult{false, "stop: not confirmed idle yet: " + names, {}};
  }
  return CommandResult{true, "", {{"stopped", drive_.size()}}};
}

CommandResult HandSession::params_table(std::size_t i) {
  FingerDrive& d = drive_[i];
  if (!d.committed_valid) {
    host::ParamLink pl(*bus_, link_.fingers()[i].node);
    d.committed = pl.read_committed();
    d.committed_valid = true;
  }
  std::map<std::string, std::string> values;
  for (const host::ParamChange& c : host::flatten(d.committed)) values[c.key] = c.from;  // flatten: the value in `from`
  nlohmann::json rows = nlohmann::json::array();
  for (const canopen::ParamEntry& e : Objects::entries()) {
    nlohmann::json r;
    const std::string key(Objects::name(e));
    r["key"] = key;
    r["unit"] = std::string(e.meta.unit);
    r["value"] = values.count(key) != 0U ? values[key] : "";
    r["help"] = std::string(e.meta.help);
    if (e.type == canopen::ParamType::real32) {
      r["type"] = "real";
      r["min"] = shortest(e.meta.min);
      r["max"] = shortest(e.meta.max);
    } else if (e.type == canopen::ParamType::boolean) {
      r["type"] = "bool";
    } else {
      r["type"] = "choice";
      nlohmann::json ch = nlohmann::json::array();
      for (std::uint8_t k = 0; k < e.meta.choice_count; ++k) ch.push_back(std::string(e.meta.choices[k]));
      r["choices"] = ch;
    }
    rows.push_back(r);
  }
  return CommandResult{true,
                       "",
                       {{"finger", link_.fingers()[i].name},
                        {"crc", hex32(link_.fingers()[i].param_crc)},
                        {"stored_crc", hex32(d.stored_crc)},
                        {"rows", rows}}};
}

// The page's edits on the committed set, through the parameter-set file's
// JSON loader (every check a file gets) and the Q16 check; with `commit`,
// then write_set (write, verify, optionally store) as `params write` does.
CommandResult HandSession::params_candidate(const Command& c, bool commit) {
  const std::string& name = link_.fingers()[c.finger].name;
  FingerDrive& d = drive_[c.finger];
  if (!c.edits.is_object() || c.edits.empty()) return CommandResult{false, name + ": no edits", {}};
  if (!d.committed_valid) (void)params_table(c.finger);
  host::ParamSetFile file;
  file.finger = name;
  file.params = d.committed;
  file.description = "edited on the dashboard";
  nlohmann::json j = nlohmann::json::parse(host::write_param_set_json(file));
  for (const auto& [key, value] : c.edits.items()) {
    nlohmann::json* node = &j;
    std::size_t pos = 0;
    bool found = true;
    while (pos <= key.size()) {
      const std::size_t dot = std::min(key.find('.', pos), key.size());
      const std::string part = key.substr(pos, dot - pos);
      if (!node->is_object() || !node->contains(part) || part == "meta") {
        found = false;
        break;
      }
      node = &(*node)[part];
      pos = dot + 1;
    }
    if (!found || key.empty()) {
      return CommandResult{false, name + ": no parameter '" + key + "'; nothing changed", {{"key", key}}};
    }
    const std::string text = value.is_string() ? value.get<std::string>() : value.dump();
    if (node->is_object() && node->contains("value")) {
      try {
        std::size_t used = 0;
        const double v = std::stod(text, &used);
        if (used != text.size()) throw std::invalid_argument(text);
        (*node)["value"] = v;
      } catch (const std::exception&) {
        return CommandResult{
            false, name + ": " + key + ": '" + text + "' is not a number; nothing changed", {{"key", key}}};
      }
    } else if (node->is_boolean()) {
      if (text != "true" && text != "false") {
        return CommandResult{
            false, name + ": " + key + ": '" + text + "' is not true or false; nothing changed", {{"key", key}}};
      }
      *node = text == "true";
    } else {
      *node = text;  // a choice by name: the loader checks it
    }
  }
  const std::string text = j.dump(2);
  const host::ParamSetLoad load = host::load_param_set_json_string(text, "the page's edit");
  if (!load.ok()) {
    const host::ParamError& e = load.errors.front();
    return CommandResult{false, name + ": " + e.key + ": " + e.reason + "; nothing changed", {{"key", e.key}}};
  }
  if (const auto e = host::check_fixed_point(load.file)) {
    return CommandResult{false, name + ": " + e->key + ": " + e->reason + "; nothing changed", {{"key", e->key}}};
  }
  nlohmann::json changes = nlohmann::json::array();
  for (const host::ParamChange& ch : host::diff(d.committed, load.file.params)) {
    changes.push_back({{"key", ch.key}, {"unit", ch.unit}, {"from", ch.from}, {"to", ch.to}});
  }
  if (!commit) return CommandResult{true, "", {{"finger", name}, {"changes", changes}}};
  if (d.drive != Drive::idle) {
    return CommandResult{false,
                         name + ": is driven (" + std::string(to_string(d.drive)) +
                             "): stop it before a parameter write; nothing changed",
                         {}};
  }
  host::WriteOptions wo;
  wo.verify = true;
  wo.store = c.store;
  const host::WriteReport r = host::write_set(*bus_, link_.fingers()[c.finger].node, load.file.params, wo);
  log(r.ok ? "info" : "error", name + ": parameter write: " + r.summary());
  if (!r.ok) return CommandResult{false, name + ": " + r.summary(), {{"changes", changes}}};
  d.committed = load.file.params;
  link_.fingers()[c.finger].param_crc = r.committed_crc;
  link_.fingers()[c.finger].ranges = host::ranges_of(d.committed.controller.limits);
  publish_hand_model();  // new pages get the new ranges
  d.stored_crc = r.stored_crc;
  return CommandResult{true,
                       "",
                       {{"finger", name},
                        {"changes", changes},
                        {"summary", r.summary()},
                        {"crc", hex32(r.committed_crc)},
                        {"stored_crc", hex32(r.stored_crc)},
                        {"stored", c.store}}};
}

CommandResult HandSession::execute(const Command& c) {
  if (c.kind != Command::Kind::stop && c.finger >= drive_.size()) return CommandResult{false, "no such finger", {}};
  switch (c.kind) {
    case Command::Kind::run:
      return set_mode(c.finger, pdo::kCommandRun, firmware::Mode::run, c.owner);
    case Command::Kind::idle:
      return set_mode(c.finger, pdo::kCommandIdle, firmware::Mode::idle, 0);
    case Command::Kind::clear_fault:
      return set_mode(c.finger, pdo::kCommandClearFault, firmware::Mode::idle, 0);
    case Command::Kind::jog:
      return jog(c);
    case Command::Kind::stop:
      return stop_all();
    case Command::Kind::params_table:
      return params_table(c.finger);
    case Command::Kind::params_diff:
      return params_candidate(c, false);
    case Command::Kind::params_commit:
      return params_candidate(c, true);
    case Command::Kind::identify:
      return start_identify(c);
  }
  return CommandResult{false, "unknown command", {}};
}

// ---- identification --------------------------------------------------------

CommandResult HandSession::start_identify(const Command& c) {
  const std::string& name = link_.fingers()[c.finger].name;
  if (c.motor > 2) return CommandResult{false, name + ": identify: motor must be 1, 2 or 3; nothing started", {}};
  if (identify_job_) return CommandResult{false, name + ": an identification is already starting; nothing started", {}};
  const FingerDrive& d = drive_[c.finger];
  if (d.drive != Drive::idle) {
    return CommandResult{
        false,
        name + ": is driven (" + std::string(to_string(d.drive)) + "): idle it before identification; nothing started",
        {}};
  }
  identify_job_ = IdentifyJob{c.finger, c.motor};
  identify_abort_.store(false);
  identifying_.store(true);  // from here on submit() refuses all but stop
  set_identify_state({{"state", "running"},
                      {"finger", name},
                      {"motor", c.motor + 1},
                      {"phase", "starting"},
                      {"run", 0},
                      {"samples", 0},
                      {"elapsed_s", 0.0},
                      {"phases", nlohmann::json::array()}});
  log("info", name + ": identification of motor " + std::to_string(c.motor + 1) + " started");
  return CommandResult{true, "", {{"finger", name}, {"motor", c.motor + 1}}};
}

namespace {

/// Velocity lag of the logged velocity (FitOptions::velocity_lag) as
/// `phalanx identify` takes it: the simulated finger's sensor model, else 0.
double velocity_lag_of(host::HostBus& bus, std::uint8_t node, const idf::IdLog& log) {
  if (auto* sim = dynamic_cast<host::SimHandBus*>(&bus); sim != nullptr) {
    if (board::sim_hand::SimFinger* f = sim->hand().finger_by_node(node); f != nullptr) {
      return idf::first_order_velocity_lag(f->sim().plant().params().sensors.velocity_cutoff, log.period);
    }
  }
  return 0.0;
}

nlohmann::json result_json(const idf::IdLog& log, const idf::MotorFit& m, double kt) {
  nlohmann::json j;
  j["motor"] = m.motor;
  j["feasible"] = m.feasible();
  j["problems"] = m.problems;
  j["temperature_start"] = m.temperature_start;
  j["temperature_end"] = m.temperature_end;
  // The measured points of the eight friction runs: velocity, kt duty (tau_est, eq 2.11).
  std::size_t total = 0;
  for (std::size_t r = 0; r < log.runs.size() && r < firmware::kIdRuns; ++r) total += log.runs[r].size;
  const std::size_t step = std::max<std::size_t>(1, (total + kMaxPoints - 1) / kMaxPoints);
  nlohmann::json v = nlohmann::json::array();
  nlohmann::json tau = nlohmann::json::array();
  double vmax = 0.0;
  std::size_t k = 0;
  for (std::size_t r = 0; r < log.runs.size() && r < firmware::kIdRuns; ++r) {
    for (std::size_t s = 0; s < log.runs[r].size; ++s, ++k) {
      const double vel = log.velocity[log.runs[r].begin + s];
      vmax = std::max(vmax, std::abs(vel));
      if (k % step != 0) continue;
      v.push_back(vel);
      tau.push_back(kt * log.duty[log.runs[r].begin + s]);
    }
  }
  j["points"] = {{"v", v}, {"tau", tau}};
  // Each model's curve from its own Fit::friction (the fits are not redone here).
  nlohmann::json grid = nlohmann::json::array();
  const double top = vmax > 0.0 ? vmax * 1.05 : 1.0;
  for (int n = -kCurvePoints; n <= kCurvePoints; ++n) {
    if (n != 0) grid.push_back(top * static_cast<double>(n) / kCurvePoints);
  }
  j["grid"] = grid;
  nlohmann::json fits = nlohmann::json::array();
  for (const idf::Fit& f : m.fits) {
    nlohmann::json r{{"routine", f.routine},
                     {"b", f.b},
                     {"c", f.c},
                     {"I", f.I},
                     {"c_pos", f.c_pos},
                     {"c_neg", f.c_neg},
                     {"condition", f.condition},
                     {"condition_scaled", f.condition_scaled},
                     {"sse", f.sse},
                     {"rows", f.rows},
                     {"feasible", f.feasible},
                     {"reasons", f.reasons}};
    if (f.routine != "inertia") {
      nlohmann::json curve = nlohmann::json::array();
      for (const auto& g : grid) curve.push_back(f.friction(g.get<double>()));
      r["curve"] = curve;
    }
    fits.push_back(r);
  }
  j["fits"] = fits;
  return j;
}

}  // namespace

void HandSession::run_identify() {
  const IdentifyJob job = *identify_job_;
  identify_job_.reset();
  const bridge::FingerLink& f = link_.fingers()[job.finger];
  const std::string name = f.name;
  const std::uint8_t node = f.node;
  const double t0 = now_s();
  nlohmann::json phases = nlohmann::json::array();  // [{phase, run, from_s}], one per change of phase or run
  idf::SessionOptions so;
  so.timeout = host::Micros(static_cast<std::int64_t>(static_cast<double>(p_.identify_timeout) * kUsPerS));
  so.progress_period = host::Micros(static_cast<std::int64_t>(static_cast<double>(p_.identify_progress) * kUsPerS));
  std::uint8_t last_phase = 0xFF;
  std::uint8_t last_run = 0xFF;
  so.on_progress = [&](const idf::IdProgress& pr) {
    const double el = static_cast<double>(pr.elapsed.count()) / kUsPerS;
    if (pr.phase != last_phase || pr.run != last_run) {
      phases.push_back({{"phase", idf::phase_name(pr.phase)}, {"run", pr.run}, {"from_s", el}});
      last_phase = pr.phase;
      last_run = pr.run;
    }
    set_identify_state({{"state", "running"},
                        {"finger", name},
                        {"motor", job.motor + 1},
                        {"phase", idf::phase_name(pr.phase)},
                        {"run", pr.run},
                        {"samples", pr.samples},
                        {"elapsed_s", el},
                        {"phases", phases}});
  };
  idf::MotorRun run;
  bool aborted = false;
  std::string error;
  try {
    run = idf::run_motor(*bus_, node, job.motor, so);
    if (!run.ok) error = run.error;
  } catch (const IdentifyAborted&) {
    aborted = true;
    error = "stopped from the page: the finger was commanded idle";
  } catch (const std::exception& e) {
    error = std::string("the bus failed: ") + e.what();
  }
  identifying_.store(false);
  identify_abort_.store(false);
  try {
    if (aborted) link_.send_command(job.finger, pdo::kCommandIdle);
    // run_motor leaves the finger pre-operational (as it boots); the dashboard needs its PDOs.
    host::NmtMaster(*bus_).start(node);
  } catch (const std::exception& e) {
    error += std::string(error.empty() ? "" : "; ") + "NMT start after it: " + e.what();
  }
  const double elapsed = now_s() - t0;
  nlohmann::json state{{"finger", name},
                       {"motor", job.motor + 1},
                       {"elapsed_s", elapsed},
                       {"phases", phases},
                       {"run", last_run},
                       {"samples", 0},
                       {"phase", last_phase == 0xFF ? std::string("-") : idf::phase_name(last_phase)}};
  if (!error.empty() || !run.ok) {
    state["state"] = "failed";
    state["error"] = error.empty() ? std::string("the sequence did not finish") : error;
    log("error",
        name + ": identification of motor " + std::to_string(job.motor + 1) + ": " + state["error"].get<std::string>());
    set_identify_state(std::move(state));
    publish_overview();
    return;
  }
  const firmware::FirmwareParams& base = drive_[job.finger].committed;
  idf::FitOptions fo;
  fo.kt = static_cast<double>(base.controller.actuator.kt);
  fo.nominal_inertia = static_cast<double>(job.motor == 0   ? base.controller.frs_distal.nominal_inertia_1
                                           : job.motor == 1 ? base.controller.frs_base.nominal_inertia_2
                                                            : base.controller.frs_base.nominal_inertia_3);
  fo.velocity_lag = velocity_lag_of(raw_bus_, node, run.log);
  const idf::MotorFit fit = idf::fit_motor(run.log, fo);
  nlohmann::json result = result_json(run.log, fit, fo.kt);
  result["finger"] = name;
  result["duration_s"] = static_cast<double>(run.duration.count()) / kUsPerS;
  result["velocity_lag_s"] = fo.velocity_lag;
  result["kt"] = fo.kt;
  state["state"] = "done";
  state["samples"] = run.log.velocity.size();
  state["feasible"] = fit.feasible();
  const idf::Fit* thesis = fit.find("thesis");
  char b[200];
  std::snprintf(b, sizeof b, "%s motor %d: identified in %.1f s: thesis b %.4f N m s/rad, c %.4f N m (%s)",
                name.c_str(), job.motor + 1, result["duration_s"].get<double>(), thesis != nullptr ? thesis->b : 0.0,
                thesis != nullptr ? thesis->c : 0.0, fit.feasible() ? "feasible" : "NOT feasible");
  state["summary"] = b;
  {
    const std::lock_guard lock(overview_mutex_);
    identify_result_ = std::move(result);
    identify_state_ = std::move(state);
  }
  log("info", b);
  publish_overview();
}

}  // namespace phalanx::ui
