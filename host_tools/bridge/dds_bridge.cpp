// `phalanx bridge`: the loop (see dds_bridge.hpp).
#include "host_tools/bridge/dds_bridge.hpp"

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>

#include "host_tools/bridge/bridge_error.hpp"
#include "host_tools/bridge/command_gate.hpp"
#include "host_tools/bridge/ros_types.hpp"
#include "host_tools/bridge/stream_safety.hpp"
#include "host_tools/bridge/topics.hpp"
#include "host_tools/bridge/trajectory_player.hpp"

namespace phalanx::bridge {

namespace pdo = canopen::pdo;

namespace {

constexpr std::uint32_t kTakeBatch = 16;      // samples per dds_take
constexpr std::size_t kLatencyCap = 200'000;  // samples kept for --stats (reserved up front)
constexpr double kRefusalStatusGap = 0.01;    // s, least gap of refusal-driven status samples
constexpr double kIdleDrain = 0.005;          // s, bus time given to the idle commands at exit
constexpr std::uint8_t kLevelOk = 0;          // diagnostic_msgs/DiagnosticStatus
constexpr std::uint8_t kLevelWarn = 1;
constexpr std::uint8_t kLevelError = 2;

double seconds(host::Micros t) { return static_cast<double>(t.count()) * 1e-6; }

std::string fixed1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08" PRIX32, v);
  return b;
}

}  // namespace

struct DdsBridge::Impl {
  Impl(host::HostBus& b, const BridgeOptions& opt, std::vector<JointLimits> limits)
      : bus(b),
        o(opt),
        names(topic_names(opt.hand_name)),
        gate(std::move(limits), static_cast<double>(opt.params.max_command_age)),
        safety(opt.params),
        teleop_cfg(opt.params.teleop_shaping()) {}
  ~Impl() {
    if (participant > 0) dds_delete(participant);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  host::HostBus& bus;
  BridgeOptions o;
  TopicNames names;
  CommandGate gate;
  StreamSafety safety;
  TrajectoryPlayer player;
  std::vector<UrdfJoint> urdf;  // --urdf: its joints and limits (empty: none given)

  dds_entity_t participant = 0;
  dds_entity_t w_states = 0;
  dds_entity_t w_status = 0;
  dds_entity_t r_commands = 0;
  dds_entity_t r_trajectory = 0;
  dds_entity_t r_teleop = 0;

  std::vector<double> refs;     // hand order, rad: what the fingers were last sent
  std::vector<double> scratch;  // hand order, the command being checked
  glove::TeleopShapingConfig teleop_cfg;
  std::vector<double> teleop_filtered;  // hand order, the teleop low-pass state
  bool teleop_started = false;          // a teleop sample was shaped since the stream (re)started
  std::int64_t teleop_last_ns = 0;      // its source timestamp
  double next_keepalive = 0.0;
  double next_status = 0.0;
  double next_poll = 0.0;
  double next_traj = 0.0;
  double last_status = -1.0;
  bool status_pending = false;
  std::array<std::uint32_t, 3> writers{};  // matched writers: joint_commands, teleop_references, joint_trajectory
  std::string last_event;                  // hold / idle / takeover, for the status

  // One JointState per finger, over storage that lives as long as the bridge.
  struct StateMsg {
    std::array<std::string, 3> name_text;
    std::array<char*, 3> names{};
    std::array<double, 3> position{};
    std::array<double, 3> velocity{};
    std::array<double, 3> effort{};
    std::string frame_id;
    ros::JointState msg{};
  };
  std::vector<StateMsg> states;
};

DdsBridge::DdsBridge(host::HostBus& bus, const board::sim_hand::HandDescription& hand, const BridgeOptions& o)
    : map_(hand), link_(bus, hand) {
  if (const control::Validation v = o.params.validate(); !v.ok()) {
    throw BridgeError("bridge parameter " + std::string(v.field) + ": " + std::string(v.reason));
  }
  std::vector<UrdfJoint> urdf;
  if (!o.urdf.empty()) {
    urdf = urdf_joints(o.urdf);
    std::vector<std::string> names;
    names.reserve(urdf.size());
    for (const UrdfJoint& j : urdf) names.push_back(j.name);
    check_against_urdf(map_, names, o.urdf);
  }
  // The limits are the fingers' own (prepare()); until then nothing is accepted.
  impl_ = std::make_unique<Impl>(bus, o, std::vector<JointLimits>(map_.size(), JointLimits{0.0, -1.0}));
  Impl& m = *impl_;
  m.urdf = std::move(urdf);
  m.participant = dds_create_participant(static_cast<dds_domainid_t>(o.domain), nullptr, nullptr);
  if (m.participant < 0) {
    throw BridgeError("DDS domain " + std::to_string(o.domain) + " cannot be joined: " + dds_strretcode(m.participant) +
                      " (ids 0..232 on the default port mapping; check CYCLONEDDS_URI); nothing sent");
  }
  auto topic = [&](const dds_topic_descriptor_t* d, const std::string& name) {
    const dds_entity_t t = dds_create_topic(m.participant, d, name.c_str(), nullptr, nullptr);
    if (t < 0) throw BridgeError("DDS topic " + name + ": " + dds_strretcode(t));
    return t;
  };
  auto check = [](dds_entity_t e, const std::string& what) {
    if (e < 0) throw BridgeError("DDS " + what + ": " + dds_strretcode(e));
    return e;
  };
  const Qos sensor = sensor_data_qos();
  const Qos reliable = default_qos();
  const Qos commands = command_reader_qos();
  m.w_states =
      check(dds_create_writer(m.participant, topic(ros::kJointStateDesc, m.names.joint_states), sensor.get(), nullptr),
            "writer " + m.names.joint_states);
  m.w_status =
      check(dds_create_writer(m.participant, topic(ros::kDiagnosticArrayDesc, m.names.status), reliable.get(), nullptr),
            "writer " + m.names.status);
  m.r_commands = check(dds_create_reader(m.participant, topic(ros::kFloat64MultiArrayDesc, m.names.joint_commands),
                                         commands.get(), nullptr),
                       "reader " + m.names.joint_commands);
  m.r_trajectory = check(dds_create_reader(m.participant, topic(ros::kJointTrajectoryDesc, m.names.joint_trajectory),
                                           commands.get(), nullptr),
                         "reader " + m.names.joint_trajectory);
  m.r_teleop = check(dds_create_reader(m.participant, topic(ros::kFloat64MultiArrayDesc, m.names.teleop_references),
                                       commands.get(), nullptr),
                     "reader " + m.names.teleop_references);

  m.refs.assign(map_.size(), 0.0);
  m.scratch.assign(map_.size(), 0.0);
  m.teleop_filtered.assign(map_.size(), 0.0);
  m.states.resize(hand.fingers.size());
  for (std::size_t f = 0; f < hand.fingers.size(); ++f) {
    Impl::StateMsg& s = m.states[f];
    for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
      s.name_text[j] = map_.names()[f * kJointsPerFinger + j];
      s.names[j] = s.name_text[j].data();
    }
    // The finger's base frame in the hand named --name: the hand is in every
    // sample, so a subscriber can tell hands apart on one domain.
    s.frame_id = o.hand_name + "/" + hand.fingers[f].name;
    s.msg.header.frame_id = s.frame_id.data();
    ros::lend(s.msg.name, std::span<char*>(s.names));
    ros::lend(s.msg.position, std::span<double>(s.position));
    ros::lend(s.msg.velocity, std::span<double>(s.velocity));
    ros::lend(s.msg.effort, std::span<double>(s.effort));
  }
  stats_.command_to_rpdo_us.reserve(kLatencyCap);
}

DdsBridge::~DdsBridge() = default;

void DdsBridge::prepare() {
  link_.prepare();
  std::vector<JointLimits> limits(map_.size());
  for (std::size_t j = 0; j < map_.size(); ++j) {
    const JointSlot& s = map_.slot(j);
    const host::JointRanges& r = link_.fingers()[s.finger].ranges;
    limits[j] = {r.lo[s.axis], r.hi[s.axis]};
  }
  Impl& m = *impl_;
  // The URDF's limits too (--urdf), as local teleoperation intersects them.
  narrow_to_urdf(limits, map_, m.urdf, m.o.urdf);
  m.gate = CommandGate(std::move(limits), static_cast<double>(m.o.params.max_command_age));
  link_.start();
}

const std::vector<double>& DdsBridge::references() const { return impl_->refs; }
bool DdsBridge::idle() const { return impl_->safety.state() == StreamState::idle; }

std::string DdsBridge::state_text() const {
  const Impl& m = *impl_;
  std::string s = to_string(m.safety.state());
  if (m.gate.owner()) s += ", " + CommandGate::label(*m.gate.owner());
  return s;
}

void DdsBridge::step() {
  Impl& m = *impl_;
  const BridgeParams& p = m.o.params;
  ++stats_.loops;
  double t = seconds(m.bus.now());

  auto send_refs = [&] {
    for (std::size_t f = 0; f < link_.fingers().size(); ++f) {
      std::array<double, 3> theta{};
      for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
        theta[kAxisOfSuffix[j]] = m.refs[f * kJointsPerFinger + j];
      }
      link_.send_reference(f, theta);
    }
    m.next_keepalive = t + static_cast<double>(p.keepalive_period);
  };
  auto measured_refs = [&] {
    for (std::size_t j = 0; j < map_.size(); ++j) {
      const JointSlot& s = map_.slot(j);
      const auto theta = joints_of_motors(link_.fingers()[s.finger].telemetry.q);
      m.refs[j] = std::clamp(theta[s.axis], m.gate.limits()[j].lo, m.gate.limits()[j].hi);
    }
  };
  auto act = [&](SafetyAction a) {
    switch (a) {
      case SafetyAction::none:
        break;
      case SafetyAction::start_run:
        measured_refs();
        m.teleop_started = false;
        for (std::size_t f = 0; f < link_.fingers().size(); ++f) link_.send_command(f, pdo::kCommandRun);
        break;
      case SafetyAction::enter_hold:
        ++stats_.holds;
        m.last_event = "hold: the command stream paused, reference frozen";
        m.status_pending = true;
        break;
      case SafetyAction::enter_idle:
        ++stats_.idles;
        for (std::size_t f = 0; f < link_.fingers().size(); ++f) link_.send_command(f, pdo::kCommandIdle);
        m.gate.release();
        m.player.stop();
        m.teleop_started = false;
        m.last_event = "idle after " + std::to_string(static_cast<int>(p.hold_time * 1e3F)) + " ms of hold";
        m.status_pending = true;
        break;
    }
  };
  auto refuse = [&](std::string why) {
    ++stats_.commands_refused;
    stats_.last_refusal = std::move(why);
    m.status_pending = true;
  };
  auto on_frame = [this](const drivers::CanFrame& f) { handle_frame(f); };

  // Teleop references (the glove station's mapped angles, already clamped
  // into the ranges by the gate, in m.scratch) shaped as local teleoperation
  // shapes them (glove::shape_joint: clamp, low-pass, rate limit), over the
  // interval between the station's source timestamps; the rate limit is
  // also at most each finger's own velocity_max. The state is m.refs (what
  // the fingers were last sent) and m.teleop_filtered.
  auto shape_teleop = [&](std::int64_t source_ns) {
    const bool forward = m.teleop_started && source_ns >= m.teleop_last_ns;
    const auto dt_us = forward ? static_cast<std::uint64_t>((source_ns - m.teleop_last_ns) / 1000) : 0U;
    const glove::ShapingStep step = glove::shaping_step(m.teleop_cfg, forward, dt_us);
    const double dt = step.reach / static_cast<double>(m.teleop_cfg.velocity_max);
    for (std::size_t j = 0; j < map_.size(); ++j) {
      glove::ShapingStep sj = step;
      sj.reach = std::min(step.reach, link_.fingers()[map_.slot(j).finger].ranges.velocity_max * dt);
      const glove::JointBounds b{m.gate.limits()[j].lo, m.gate.limits()[j].hi};
      (void)glove::shape_joint(m.scratch[j], b, sj, m.teleop_started, m.teleop_filtered[j], m.refs[j]);
    }
    m.teleop_started = true;
    m.teleop_last_ns = source_ns;
  };
  // Commands: Float64MultiArray streams (refused out of range), teleop
  // references (clamped, then shaped as above).
  auto take_arrays = [&](dds_entity_t reader, bool teleop) {
    for (;;) {
      void* buf[kTakeBatch] = {};
      dds_sample_info_t info[kTakeBatch];
      const dds_return_t n = dds_take(reader, buf, info, kTakeBatch, kTakeBatch);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!info[i].valid_data) continue;
        const auto* a = static_cast<const ros::Float64MultiArray*>(buf[i]);
        const char* label = a->layout.dim._length > 0 ? a->layout.dim._buffer[0].label : nullptr;
        CommandIn in;
        in.values = std::span<const double>(a->data._buffer, a->data._length);
        in.station_label = label != nullptr ? std::string_view(label) : std::string_view();
        in.writer = info[i].publication_handle;
        in.source_ns = info[i].source_timestamp;
        in.now_ns = dds_time();
        const GateResult r = m.gate.check(in, teleop, m.scratch);
        if (!r.ok()) {
          refuse((teleop ? "teleop_references " : "joint_commands ") + m.gate.describe(r, in, map_.names()));
          continue;
        }
        if (r.took_over) {
          m.last_event = "taken over by " + CommandGate::label(*m.gate.owner());
          m.status_pending = true;
        }
        ++stats_.commands_accepted;
        m.player.stop();
        if (teleop) {
          act(m.safety.on_teleop(t));
          shape_teleop(in.source_ns);
        } else {
          act(m.safety.on_command(t, t));
          m.teleop_started = false;  // a teleop stream after this one starts afresh from these references
          std::copy(m.scratch.begin(), m.scratch.end(), m.refs.begin());
        }
        send_refs();
        if (stats_.command_to_rpdo_us.size() < kLatencyCap) {
          stats_.command_to_rpdo_us.push_back(static_cast<double>(dds_time() - in.source_ns) * 1e-3);
        }
      }
      dds_return_loan(reader, buf, n);
    }
  };
  take_arrays(m.r_commands, false);
  take_arrays(m.r_teleop, true);

  for (;;) {
    void* buf[1] = {};
    dds_sample_info_t info[1];
    const dds_return_t n = dds_take(m.r_trajectory, buf, info, 1, 1);
    if (n <= 0) break;
    if (info[0].valid_data) {
      const auto* tr = static_cast<const ros::JointTrajectory*>(buf[0]);
      CommandIn in;
      in.station_label = tr->header.frame_id != nullptr ? std::string_view(tr->header.frame_id) : std::string_view();
      in.writer = info[0].publication_handle;
      in.source_ns = info[0].source_timestamp;
      in.now_ns = dds_time();
      const GateResult r = m.gate.admit(in);
      if (!r.ok()) {
        refuse("joint_trajectory " + m.gate.describe(r, in, map_.names()));
      } else {
        std::vector<std::string_view> joint_names;
        for (std::uint32_t k = 0; k < tr->joint_names._length; ++k) {
          const char* nm = tr->joint_names._buffer[k];
          joint_names.emplace_back(nm != nullptr ? nm : "");
        }
        std::vector<TrajectoryPointIn> points;
        for (std::uint32_t k = 0; k < tr->points._length; ++k) {
          const ros::JointTrajectoryPoint& pt = tr->points._buffer[k];
          points.push_back(
              {std::span<const double>(pt.positions._buffer, pt.positions._length),
               static_cast<double>(pt.time_from_start.sec) + static_cast<double>(pt.time_from_start.nanosec) * 1e-9});
        }
        if (m.safety.state() == StreamState::idle) measured_refs();
        std::string why = m.player.load(map_, m.gate.limits(), joint_names, points, m.refs, t);
        if (!why.empty()) {
          refuse("joint_trajectory " + why);
        } else {
          if (m.gate.own(in)) m.last_event = "taken over by " + CommandGate::label(*m.gate.owner());
          ++stats_.trajectories;
          act(m.safety.on_command(t, m.player.end_time()));
          m.next_traj = t;
        }
      }
    }
    dds_return_loan(m.r_trajectory, buf, n);
  }

  // A station's writer matched or gone: the status says so at once (a
  // station waits for its writer to be counted there before it streams:
  // DDS gives a volatile reader nothing written before it matched).
  for (std::size_t k = 0; k < m.writers.size(); ++k) {
    dds_subscription_matched_status_t ms{};
    const dds_entity_t rd = k == 0 ? m.r_commands : (k == 1 ? m.r_teleop : m.r_trajectory);
    if (dds_get_subscription_matched_status(rd, &ms) >= 0 && ms.current_count != m.writers[k]) {
      m.writers[k] = ms.current_count;
      m.status_pending = true;
    }
  }
  // A command writer that is gone (its participant left or lost) is a
  // stopped stream at once, without waiting for the deadline.
  dds_liveliness_changed_status_t lc{};
  dds_liveliness_changed_status_t lt{};
  if (dds_get_liveliness_changed_status(m.r_commands, &lc) >= 0 &&
      dds_get_liveliness_changed_status(m.r_teleop, &lt) >= 0 && lc.alive_count + lt.alive_count == 0 &&
      !m.player.playing(t)) {
    act(m.safety.on_deadline_missed(t));
  }
  act(m.safety.tick(t));

  if (m.safety.state() != StreamState::idle) {
    if (m.player.playing(t) && t >= m.next_traj) {
      m.player.sample(t, m.refs);
      send_refs();
      m.next_traj = t + static_cast<double>(p.trajectory_period);
    } else if (t >= m.next_keepalive) {
      send_refs();
    }
  }

  if (t >= m.next_status || (m.status_pending && t - m.last_status >= kRefusalStatusGap)) {
    publish_status(t);
  }
  if (t >= m.next_poll) {
    link_.poll_slow(on_frame);
    m.next_poll = t + static_cast<double>(p.slow_poll_period);
  }

  // The bus until the next thing to do (at most loop_period).
  double wake = t + static_cast<double>(p.loop_period);
  if (m.safety.state() != StreamState::idle) wake = std::min(wake, m.next_keepalive);
  for (;;) {
    t = seconds(m.bus.now());
    if (t >= wake) break;
    const std::optional<drivers::CanFrame> f =
        m.bus.receive(host::Micros(static_cast<std::int64_t>(std::ceil((wake - t) * 1e6))));
    if (!f) break;
    on_frame(*f);
  }
}

std::optional<std::size_t> DdsBridge::decode_frame(const drivers::CanFrame& f) {
  Impl& m = *impl_;
  const std::optional<std::size_t> i = link_.handle(f);
  if (!i) return i;
  Impl::StateMsg& s = m.states[*i];
  const pdo::TelemetryValues& tel = link_.fingers()[*i].telemetry;
  const auto theta = joints_of_motors(tel.q);
  const auto theta_d = joints_of_motors(tel.qd);  // the map is linear: velocities map alike
  for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
    const std::size_t a = kAxisOfSuffix[j];
    s.position[j] = theta[a];
    s.velocity[j] = theta_d[a];
    s.effort[j] = static_cast<double>(tel.tau[a]);
  }
  // The stamp is when the TPDO reached the host (the wall clock, as ROS 2 stamps).
  s.msg.header.stamp = ros::to_time(dds_time());
  return i;
}

void DdsBridge::handle_frame(const drivers::CanFrame& f) {
  const std::optional<std::size_t> i = decode_frame(f);
  if (i && dds_write(impl_->w_states, &impl_->states[*i].msg) >= 0) ++stats_.joint_states;
}

void DdsBridge::run(const std::atomic<bool>& stop, double duration_s) {
  Impl& m = *impl_;
  const double t_end = seconds(m.bus.now()) + duration_s;
  while (!stop.load() && (duration_s <= 0.0 || seconds(m.bus.now()) < t_end)) step();
  if (m.safety.state() != StreamState::idle) {
    for (std::size_t f = 0; f < link_.fingers().size(); ++f) link_.send_command(f, pdo::kCommandIdle);
    m.safety.force_idle();
    ++stats_.idles;
    const double until = seconds(m.bus.now()) + kIdleDrain;
    while (seconds(m.bus.now()) < until) {
      if (const auto f = m.bus.receive(host::Micros(static_cast<std::int64_t>(kIdleDrain * 1e6)))) {
        (void)link_.handle(*f);
      }
    }
  }
}

}  // namespace phalanx::bridge

namespace phalanx::bridge {

// The status topic: one DiagnosticStatus for the bridge (state, owner,
// refusals, the bus) and one per finger (mode, fault, parameter-set CRC,
// frames, motor temperatures and the finger's CAN controller counters). Built fresh each time (not the hot path:
// status_period, or a refusal at most every 10 ms).
void DdsBridge::publish_status(double t) {
  Impl& m = *impl_;
  m.last_status = t;
  m.next_status = t + static_cast<double>(m.o.params.status_period);
  m.status_pending = false;

  struct Entry {
    std::uint8_t level = kLevelOk;
    std::string name, message, hardware_id;
    std::vector<std::pair<std::string, std::string>> values;
  };
  std::vector<Entry> entries;
  const BusCounters& bc = link_.counters();
  Entry b;
  b.name = m.o.hand_name + "/bridge";
  b.hardware_id = m.bus.name();
  b.message = state_text();
  b.level = m.safety.state() == StreamState::hold ? kLevelWarn : kLevelOk;
  b.values = {{"state", to_string(m.safety.state())},
              {"owner", m.gate.owner() ? CommandGate::label(*m.gate.owner()) : "none"},
              {"commands_accepted", std::to_string(stats_.commands_accepted)},
              {"commands_refused", std::to_string(stats_.commands_refused)},
              {"last_refusal", stats_.last_refusal},
              {"last_event", m.last_event},
              {"joint_commands_writers", std::to_string(m.writers[0])},
              {"teleop_references_writers", std::to_string(m.writers[1])},
              {"joint_trajectory_writers", std::to_string(m.writers[2])},
              {"bus", m.bus.name()},
              {"bus_state", bc.send_errors == 0 ? "ok" : "send errors: " + bc.last_error},
              {"bus_frames_rx", std::to_string(bc.frames_rx)},
              {"bus_frames_tx", std::to_string(bc.frames_tx)},
              {"bus_send_errors", std::to_string(bc.send_errors)}};
  if (!stats_.last_refusal.empty() && m.status_pending) b.level = kLevelError;
  entries.push_back(std::move(b));
  for (const FingerLink& f : link_.fingers()) {
    Entry e;
    e.name = m.o.hand_name + "/" + f.name;
    e.hardware_id = "node " + std::to_string(f.node);
    const auto mode = static_cast<firmware::Mode>(f.telemetry.mode);
    const auto fault = static_cast<firmware::FaultReason>(f.telemetry.fault);
    e.message = std::string(firmware::to_string(mode));
    if (mode == firmware::Mode::fault) {
      e.level = kLevelError;
      e.message += ": " + std::string(firmware::to_string(fault));
    }
    e.values = {{"mode", std::string(firmware::to_string(mode))},
                {"fault", std::string(firmware::to_string(fault))},
                {"param_crc", hex32(f.param_crc)},
                {"tpdo_frames", std::to_string(f.tpdo_frames)},
                {"emcy_frames", std::to_string(f.emcy_frames)},
                {"last_emcy_code", hex32(f.last_emcy_code)},
                {"slow_read", f.poll_error.empty() ? "ok" : f.poll_error},
                {"slow_reads", std::to_string(f.slow_reads)}};
    // By SDO at slow_poll_period per value (hand_link.hpp): "-" until read once.
    for (std::size_t k = 0; k < f.temperature_c.size(); ++k) {
      e.values.emplace_back("temperature_motor" + std::to_string(k + 1) + "_degC",
                            f.have_temperature ? fixed1(f.temperature_c[k]) : std::string("-"));
    }
    auto counter = [&](const char* key, std::uint32_t v) {
      e.values.emplace_back(key, f.have_can ? std::to_string(v) : std::string("-"));
    };
    counter("can_tec", f.can.tec);
    counter("can_rec", f.can.rec);
    counter("can_bus_off_events", f.can.bus_off_events);
    counter("can_rx_overruns", f.can.rx_overruns);
    counter("can_tx_errors", f.can.tx_errors);
    entries.push_back(std::move(e));
  }
  std::vector<std::vector<ros::KeyValue>> kvs(entries.size());
  std::vector<ros::DiagnosticStatus> status(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    Entry& e = entries[i];
    for (auto& [k, v] : e.values) kvs[i].push_back(ros::KeyValue{k.data(), v.data()});
    ros::DiagnosticStatus& s = status[i];
    s.level = e.level;
    s.name = e.name.data();
    s.message = e.message.data();
    s.hardware_id = e.hardware_id.data();
    ros::lend(s.values, std::span<ros::KeyValue>(kvs[i]));
  }
  ros::DiagnosticArray a{};
  a.header.stamp = ros::to_time(dds_time());
  std::string frame = m.o.hand_name;
  a.header.frame_id = frame.data();
  ros::lend(a.status, std::span<ros::DiagnosticStatus>(status));
  (void)dds_write(m.w_status, &a);
}

}  // namespace phalanx::bridge
