// phalanx glove teleop --replay RECORDING|synthetic[:SECONDS] | --port DEVICE|sim --calibration FILE|nominal (issue 11)
//
// Drives the five fingers of the hand with a glove stream
// (host_tools/glove/teleop_session.hpp): each glove sample is mapped
// (the calibration's HandMap), clamped into the joint ranges, filtered,
// rate-limited and sent as one RPDO1 per finger; the fingers interpolate
// between samples themselves (firmware/app/reference_stream.hpp).
//
// Before anything is written or commanded (reads only): the recording and
// the calibration are read and checked, every finger's identity, committed
// limits, present pose and mode. Refusals are exit 2 with nothing sent.
// While running it prints, every --status seconds, the glove-to-bus
// latency and each finger's tracking error (RMS over its joints, deg). It
// stops every finger in idle when the recording ends, the glove stalls
// (--stall-timeout), a finger faults, or on Ctrl-C (exit 130).
//
// On --bus sim the simulated hand runs paced to the wall clock (the glove's
// own pace; the latency is then a wall-clock figure); --fast runs it in
// simulated time instead (same tracking figures, no wall-clock latency).
// `--replay synthetic[:SECONDS]` replays teleop_synthetic.hpp's motion
// (default 10 s) through the calibration's map; `--save-replay FILE` writes
// the replayed samples as a recording. --json FILE writes the result.
// Joint ranges: the hand's URDF (--urdf, default the shipped one) and each
// finger's committed limits, both.
// A live glove (--port DEVICE, or sim: the simulated glove on a pty serving
// the synthetic motion through the calibration's map) is read by the
// GloveReader on a thread of its own (live_source.hpp); an unplugged or
// vanished glove stops the hand at once, a stalled one after --stall-timeout.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "host_tools/bridge/bridge_error.hpp"
#include "host_tools/bridge/teleop_station.hpp"
#include "host_tools/canopen/node_identity.hpp"
#include "host_tools/canopen/sdo_client.hpp"
#include "host_tools/glove/live_source.hpp"
#include "host_tools/glove/sim_glove.hpp"
#include "host_tools/glove/teleop_session.hpp"
#include "host_tools/glove/teleop_synthetic.hpp"
#include "host_tools/hand/hand_model.hpp"
// The calibration file is glove calibrate's (issue 11, CALIB); a build
// without it takes --calibration nominal only.
#if __has_include("host_tools/glove/calibration_file.hpp")
#include "host_tools/glove/calibration_file.hpp"
#define PHALANX_TELEOP_CALIBRATION_FILE 1
#endif
#include "host_tools/phalanx/can_commands.hpp"
#include "host_tools/phalanx/can_context.hpp"

namespace phalanx::cli {

namespace {

constexpr int kExitInterrupted = 130;
constexpr double kDefaultSyntheticSeconds = 10.0;
constexpr std::string_view kSyntheticPrefix = "synthetic";
constexpr std::array<const char*, glove::kFingers> kHandOrder{"thumb", "index", "middle", "ring", "little"};

std::atomic<bool> g_interrupted{false};
extern "C" void on_teleop_sigint(int /*signal*/) { g_interrupted.store(true); }

struct TeleopArgs {
  CanOptions can;
  std::string replay;
  std::string port;
  std::string calibration;
  std::string save_replay;
  std::string json_out;
  std::string urdf;  // empty: the shipped URDF
  glove::TeleopShapingConfig shaping;
  double warmup_s = 0.5;
  double status_s = 1.0;
  bool fast = false;
  // --dds: the glove station on another machine (issue 12)
  bool dds = false;
  std::uint32_t domain = 0;
  std::string hand_name = "hand";
  std::string station = "glove";
};

/// The joint ranges of the hand's URDF (the session intersects them with
/// each finger's committed limits).
glove::HandRanges ranges_of(const hand::HandModel& model) {
  glove::HandRanges r{};
  for (std::size_t f = 0; f < glove::kFingers; ++f) {
    for (std::size_t j = 0; j < glove::kJointsPerFinger; ++j) {
      r[f][j] = {model.finger(f).range[j].lower, model.finger(f).range[j].upper};
    }
  }
  return r;
}

/// The calibration's map ("nominal": nominal_map over the ranges); a file
/// made for another glove than the recording's is refused.
glove::HandMap load_map(const std::string& path, const glove::HandRanges& ranges, const std::string& glove_serial) {
  if (path == "nominal") return glove::nominal_map(ranges);
#if defined(PHALANX_TELEOP_CALIBRATION_FILE)
  glove::CalibrationFile f;
  try {
    f = glove::read_calibration(path);
  } catch (const std::exception& e) {
    throw BadInput("--calibration " + path + ": " + e.what());
  }
  if (!glove_serial.empty() && f.glove_serial != glove_serial) {
    throw BadInput("--calibration " + path + ": made for glove '" + f.glove_serial + "', the recording is of glove '" +
                   glove_serial + "'");
  }
  return f.map;
#else
  (void)glove_serial;
  throw BadInput("--calibration " + path + ": this build reads no calibration files; use --calibration nominal");
#endif
}

glove::Recording load_replay(const TeleopArgs& a, const glove::HandMap& map, const glove::HandRanges& ranges) {
  if (a.replay.rfind(kSyntheticPrefix, 0) == 0) {
    glove::SyntheticMotion m;
    m.duration_s = kDefaultSyntheticSeconds;
    const std::string rest = a.replay.substr(kSyntheticPrefix.size());
    if (!rest.empty()) {
      std::size_t used = 0;
      double s = 0.0;
      try {
        s = std::stod(rest.substr(1), &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (rest[0] != ':' || used + 1 != rest.size() || !(s > 0.0 && s <= 3600.0)) {
        throw BadInput("--replay " + a.replay + ": synthetic or synthetic:SECONDS (0 < SECONDS <= 3600)");
      }
      m.duration_s = s;
    }
    return glove::synthetic_recording(map, ranges, m);
  }
  glove::RecordingRead r = glove::read_recording_file(a.replay);
  if (!r.ok()) {
    std::string why;
    for (const auto& e : r.errors) why += "\n  " + e.to_string();
    throw BadInput("--replay: the recording is refused:" + why);
  }
  return std::move(r.recording);
}

std::string rms_line(const glove::TeleopResult& r) {
  std::string s;
  for (std::size_t f = 0; f < r.tracking.size(); ++f) {
    const host::Joints rms = r.tracking[f].rms();
    const double all = std::sqrt((rms[0] * rms[0] + rms[1] * rms[1] + rms[2] * rms[2]) / 3.0);
    char b[48];
    std::snprintf(b, sizeof b, " %s %.2f", r.fingers[f].name.c_str(), host::deg(all));
    s += b;
  }
  return s;
}

nlohmann::json to_json(const glove::TeleopResult& r) {
  nlohmann::json j;
  j["samples"] = r.samples;
  j["heartbeats"] = r.heartbeats;
  j["duration_s"] = r.duration_s;
  j["stop_reason"] = r.stop_reason;
  j["stop_after_last_sample_s"] = r.stop_after_last_sample_s;
  j["idle_at_end"] = r.idle_at_end;
  j["failure"] = r.failure;
  j["latency_us"] = {{"mean", r.latency.mean()},
                     {"p50", r.latency.percentile(50.0)},
                     {"p99", r.latency.percentile(99.0)},
                     {"max", r.latency.max()},
                     {"wire", r.wire_us}};
  j["clamped_samples"] = r.clamps.samples_clamped;
  j["clamps"] = r.clamps.describe();
  nlohmann::json fingers = nlohmann::json::array();
  for (std::size_t f = 0; f < r.tracking.size(); ++f) {
    nlohmann::json fj;
    fj["name"] = r.fingers[f].name;
    fj["node"] = r.fingers[f].node;
    fj["samples"] = r.tracking[f].samples();
    for (std::size_t k = 0; k < 3; ++k) {
      fj["rms_deg"][host::kJointNames[k]] = host::deg(r.tracking[f].rms()[k]);
      fj["max_deg"][host::kJointNames[k]] = host::deg(r.tracking[f].max_abs()[k]);
    }
    fingers.push_back(fj);
  }
  j["fingers"] = fingers;
  return j;
}

/// --dds: no bus. The mapped angles of every glove sample go to the bridge
/// of hand --name on --domain (host_tools/bridge/teleop_station.hpp), which
/// shapes them and applies the timeouts as local teleoperation does.
int run_dds_station(const TeleopArgs& a, const glove::HandMap& map, glove::GloveSource& source) {
  if (a.fast) throw BadInput("--fast: a DDS station keeps the wall clock's pace");
  if (!a.can.bus.empty() && a.can.bus != "sim") throw BadInput("--dds: the station writes to no bus (drop --bus)");
  board::sim_hand::HandDescription hand;
  try {
    hand = a.can.hand_file.empty() ? board::sim_hand::default_hand()
                                   : board::sim_hand::load_hand_description(a.can.hand_file);
  } catch (const std::exception& e) {
    throw BadInput("--hand " + a.can.hand_file + ": " + e.what());
  }
  bridge::TeleopStationOptions o;
  o.hand_name = a.hand_name;
  o.domain = a.domain;
  o.station = a.station;
  std::unique_ptr<bridge::TeleopStation> station;
  try {
    station = std::make_unique<bridge::TeleopStation>(hand, o);
  } catch (const bridge::BridgeError& e) {
    throw BadInput(std::string("glove teleop --dds: ") + e.what());
  }
  if (!station->wait_for_bridge()) {
    std::fprintf(stderr, "phalanx: glove teleop --dds: no bridge reads %s on DDS domain %u after %.0f s\n",
                 station->topic().c_str(), a.domain, o.match_timeout_s);
    return kExitFailure;
  }
  std::printf("teleoperating hand '%s' over DDS domain %u (%s, station %s), real time\n", a.hand_name.c_str(), a.domain,
              station->topic().c_str(), a.station.c_str());
  std::fflush(stdout);
  g_interrupted.store(false);
  void (*previous)(int) = std::signal(SIGINT, on_teleop_sigint);
  const bridge::TeleopStationResult r = station->run(source, map, g_interrupted);
  std::signal(SIGINT, previous);
  std::printf("stopped: %s; %llu samples published in %.1f s (the bridge idles the hand after its stall timeout)\n",
              r.stop_reason.c_str(), static_cast<unsigned long long>(r.samples), r.duration_s);
  if (!a.json_out.empty()) {
    nlohmann::json j;
    j["samples"] = r.samples;
    j["duration_s"] = r.duration_s;
    j["stop_reason"] = r.stop_reason;
    std::ofstream(a.json_out) << j.dump(2) << "\n";
  }
  return g_interrupted.load() ? kExitInterrupted : kExitOk;
}

int run_teleop(TeleopArgs a) {
  // What the command line and the files alone decide, before the bus is opened.
  if (!a.port.empty() && !a.replay.empty()) throw BadInput("glove teleop: give --replay or --port, not both");
  if (a.replay.empty() && a.port.empty()) {
    throw BadInput("glove teleop: give --replay RECORDING (or synthetic[:SECONDS]) or --port DEVICE|sim");
  }
  if (!a.port.empty() && a.fast) throw BadInput("--fast: a live glove keeps the wall clock's pace");
  if (const control::Validation v = a.shaping.validate(); !v.ok()) {
    throw BadInput("glove teleop: " + std::string(v.field) + ": " + std::string(v.reason));
  }
  glove::HandRanges ranges{};
  try {
    ranges = ranges_of(hand::HandModel::load(a.urdf, hand::default_finger_names()));
  } catch (const std::exception& e) {
    throw BadInput("glove teleop: the hand's URDF is refused: " + std::string(e.what()));
  }
  // A replayed file names its glove, which the calibration must be for; the
  // synthetic motion is made through the calibration's own map (its counts
  // are what this calibration's glove would read for that motion). A live
  // glove tells no serial (?V is its firmware's version): not checked.
  const bool synthetic = a.replay.rfind(kSyntheticPrefix, 0) == 0;
  glove::HandMap map{};
  glove::Recording recording;
  if (synthetic || !a.port.empty()) {
    map = load_map(a.calibration, ranges, std::string());
    if (synthetic) recording = load_replay(a, map, ranges);
  } else {
    recording = load_replay(a, glove::HandMap{}, ranges);
    map = load_map(a.calibration, ranges, recording.header.serial);
  }
  if (!a.save_replay.empty()) {
    if (!a.port.empty()) throw BadInput("--save-replay: a live glove is recorded with glove record");
    std::ofstream out(a.save_replay);
    glove::RecordingWriter w(out, recording.header);
    for (const auto& s : recording.samples) w.write(s.sample, s.label ? &*s.label : nullptr);
    if (!out) throw BadInput("--save-replay " + a.save_replay + ": cannot write");
  }
  std::optional<glove::ReplaySource> replay;
  // A live glove: `--port sim` serves the synthetic motion through the
  // calibration's map on a pseudo-terminal (looped), else the device.
  std::unique_ptr<glove::SimGlove> sim;
  std::optional<glove::GloveReader> reader;
  std::optional<glove::LiveSource> live;
  if (a.port.empty()) {
    try {
      replay.emplace(recording);
    } catch (const std::invalid_argument& e) {
      throw BadInput(std::string("--replay: ") + e.what());
    }
  } else {
    glove::ReaderConfig rc;
    rc.path = a.port;
    if (a.port == "sim") {
      glove::SyntheticMotion m;
      m.duration_s = kDefaultSyntheticSeconds;
      sim = std::make_unique<glove::SimGlove>(glove::SimGloveConfig{},
                                              glove::recording_signal(glove::synthetic_recording(map, ranges, m)));
      if (std::string e = sim->start(); !e.empty()) throw std::runtime_error("the simulated glove: " + e);
      rc.path = sim->device();
    }
    reader.emplace(rc);
    if (std::string e = reader->connect(); !e.empty()) {
      std::fprintf(stderr, "phalanx: glove teleop: --port %s: %s\n", a.port.c_str(), e.c_str());
      return kExitFailure;
    }
  }

  if (a.dds) {
    if (reader) live.emplace(*reader);
    const int rc = live ? run_dds_station(a, map, *live) : run_dds_station(a, map, *replay);
    if (live) live->stop();
    if (reader) reader->close();
    return rc;
  }
  a.can.realtime = !a.fast;
  CanSession s(a.can);
  std::vector<glove::TeleopFinger> fingers;
  for (const char* name : kHandOrder) {
    const auto* e = s.hand().by_name(name);
    if (e == nullptr) throw BadInput(std::string("glove teleop: the hand has no finger named ") + name);
    fingers.push_back({e->name, e->node});
  }
  glove::TeleopOptions o;
  o.shaping = a.shaping;
  o.warmup = static_cast<float>(a.warmup_s);
  o.timing = {s.hand().bus.nominal_bitrate, s.hand().bus.data_bitrate, s.hand().bus.fd};
  o.stop = &g_interrupted;
  o.status_period_s = a.status_s;
  o.on_status = [](const glove::TeleopResult& r) {
    std::printf("t %6.1f s  samples %6zu  latency p50 %.3f ms max %.3f ms  RMS deg:%s\n", r.duration_s, r.samples,
                r.latency.percentile(50.0) * 1e-3, r.latency.max() * 1e-3, rms_line(r).c_str());
    std::fflush(stdout);
  };
  std::optional<glove::TeleopSession> session;
  try {
    session.emplace(s.bus(), fingers, map, ranges, o);  // reads only
  } catch (const host::NotAFinger& e) {
    throw BadInput(std::string("glove teleop: ") + e.what() + "; nothing sent");
  } catch (const glove::TeleopRefused& e) {
    throw BadInput(std::string("glove teleop: ") + e.what() + "; nothing sent");
  } catch (const host::SdoError& e) {
    std::fprintf(stderr, "phalanx: glove teleop: %s\n", e.what());
    return kExitFailure;
  }
  if (a.port.empty()) {
    std::printf("teleoperating %zu fingers from %s (%zu samples, %s), %s\n", fingers.size(), a.replay.c_str(),
                recording.samples.size(), a.calibration.c_str(), a.fast ? "simulated time" : "real time");
  } else {
    std::printf("teleoperating %zu fingers from the glove on %s (%u sensors, %s), real time\n", fingers.size(),
                a.port.c_str(), static_cast<unsigned>(reader->info().sensors_enabled), a.calibration.c_str());
  }
  std::fflush(stdout);

  g_interrupted.store(false);
  void (*previous)(int) = std::signal(SIGINT, on_teleop_sigint);
  glove::BusReferenceSink sink(s.bus(), glove::nodes_of(fingers), session->ranges());
  if (reader) live.emplace(*reader);
  const glove::TeleopResult r = live ? session->run(*live, sink) : session->run(*replay, sink);
  if (live) live->stop();
  if (reader) reader->close();
  std::signal(SIGINT, previous);

  std::printf("stopped: %s; %s after %.1f ms\n", r.stop_reason.c_str(),
              r.idle_at_end ? "every finger idle" : "NOT every finger confirmed idle",
              r.stop_after_last_sample_s * 1e3);
  std::printf(
      "%zu samples, latency glove sample -> RPDO1 on the bus (incl. %.0f us on the wire): mean %.3f ms, "
      "p50 %.3f, p99 %.3f, max %.3f ms%s\n",
      r.samples, r.wire_us, r.latency.mean() * 1e-3, r.latency.percentile(50.0) * 1e-3,
      r.latency.percentile(99.0) * 1e-3, r.latency.max() * 1e-3, a.fast ? " (simulated time: not wall)" : "");
  std::printf("%-8s %8s %8s %8s %8s %8s %8s   (tracking error, deg; %zu..%zu telemetry samples)\n", "finger",
              "rms dist", "abd", "flex", "max dist", "abd", "flex",
              r.tracking.empty() ? 0U : r.tracking.front().samples(),
              r.tracking.empty() ? 0U : r.tracking.back().samples());
  for (std::size_t f = 0; f < r.tracking.size(); ++f) {
    const host::Joints rms = r.tracking[f].rms();
    const host::Joints mx = r.tracking[f].max_abs();
    std::printf("%-8s %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f\n", r.fingers[f].name.c_str(), host::deg(rms[0]),
                host::deg(rms[1]), host::deg(rms[2]), host::deg(mx[0]), host::deg(mx[1]), host::deg(mx[2]));
  }
  if (r.clamps.samples_clamped > 0) {
    std::printf("clamped into the joint ranges (%u samples): %s\n", r.clamps.samples_clamped,
                r.clamps.describe().c_str());
  }
  if (!a.json_out.empty()) {
    std::ofstream out(a.json_out);
    out << to_json(r).dump(2) << "\n";
  }
  if (!r.failure.empty()) {
    std::fprintf(stderr, "phalanx: glove teleop: %s\n", r.failure.c_str());
    return kExitFailure;
  }
  if (!r.idle_at_end) return kExitFailure;
  return g_interrupted.load() ? kExitInterrupted : kExitOk;
}

}  // namespace

void register_glove_teleop(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out) {
  auto a = std::make_shared<TeleopArgs>();
  CLI::App* cmd = glove_command(app)->add_subcommand(
      "teleop", "drive the five fingers with a glove stream; latency and tracking error live");
  add_can_options(*cmd, a->can, false);
  cmd->add_option("--replay", a->replay, "a glove recording (JSON lines) or synthetic[:SECONDS]");
  cmd->add_option("--port", a->port, "a live glove's serial port, or sim (the simulated glove on a pty)");
  cmd->add_option("--calibration", a->calibration, "the calibration file, or nominal")->required();
  cmd->add_option("--filter-hz", a->shaping.filter_hz, "low-pass cut-off of the references, Hz (0: off)")
      ->capture_default_str();
  cmd->add_option("--velocity-max", a->shaping.velocity_max, "largest reference speed per joint, rad/s")
      ->capture_default_str();
  cmd->add_option("--stall-timeout", a->shaping.stall_timeout, "no glove sample this long stops the hand, s")
      ->capture_default_str();
  cmd->add_option("--warmup", a->warmup_s, "seconds before the tracking error counts (the approach)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--status", a->status_s, "seconds between live status lines")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 60.0));
  cmd->add_flag("--fast", a->fast, "--bus sim: simulated time instead of the wall clock's pace");
  cmd->add_option("--save-replay", a->save_replay, "write the replayed samples as a recording");
  cmd->add_option("--json", a->json_out, "write the result as JSON");
  cmd->add_option("--urdf", a->urdf, "the hand's URDF (default: the shipped board/sim_hand/hand.urdf)");
  cmd->add_flag("--dds", a->dds,
                "publish the mapped references to the bridge of --name on --domain instead of a bus "
                "(the bridge shapes them: phalanx bridge --list-params, teleop_*)");
  cmd->add_option("--domain", a->domain, "--dds: DDS domain id")->capture_default_str();
  cmd->add_option("--name", a->hand_name, "--dds: the hand's name (topics rt/<name>/...)")->capture_default_str();
  cmd->add_option("--station", a->station, "--dds: this station's name (the bridge's owner)")->capture_default_str();
  out.emplace_back(cmd, [a] { return run_teleop(*a); });
}

}  // namespace phalanx::cli
