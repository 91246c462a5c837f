// The other station of the bridge scenarios (tests/bridge/*.sh): a command
// publisher and a subscriber of the project's own, and the checks of the
// bridge's bus log. It speaks only DDS (and reads candump files): what a
// ROS 2 node on another machine would see.
//
//   bridge_peer command --hand H [--domain N] [--rate HZ] [--duration S]
//                       [--station NAME] [--ramp] [--joints N] [--no-handshake]
//                       [--max-blocking S]
//       Float64MultiArray on rt/H/joint_commands: every flex and pip joint
//       A (1 - cos(2 pi 0.5 t)) (abd 0), from rest at 0; --ramp: a ramp of
//       2e-4 rad per sample instead (the loss test checks its order). Starts
//       once the bridge's status counts its writer (wait_for_bridge_count;
//       --no-handshake: as soon as its own writer matched).
//   bridge_peer listen --hands H1,H2,... [--domain N] --duration S --out FILE
//       joint states and status of every hand: counts, samples of another
//       hand on a hand's topic (crosstalk), TPDO-to-subscriber latency
//       (receive time - header.stamp, both the wall clock), refusals seen.
//   bridge_peer bad-input --hand H [--domain N] --out FILE
//       publishes each malformed command and records the refusal the
//       status topic gives for it.
//   bridge_peer check-stop --log FILE --nodes 1,2,.. --bound-hold S --bound-idle S
//       after the last RPDO1 that changed: the references frozen, RPDO2 idle
//       to every node within bound-idle, no RPDO1 after it, TPDO1 idle.
//   bridge_peer check-order --log FILE --node N
//       the ramp's RPDO1 flex values never go back; prints how many there were.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "firmware/canopen/pdo_layout.hpp"
#include "host_tools/bridge/ros_types.hpp"
#include "host_tools/bridge/topics.hpp"
#include "host_tools/canlog/candump_log.hpp"

namespace {

using phalanx::bridge::Qos;
namespace ros = phalanx::bridge::ros;

struct Args {
  std::map<std::string, std::string> kv;
  bool flag(const std::string& k) const { return kv.count(k) != 0; }
  std::string get(const std::string& k, const std::string& d = "") const {
    const auto it = kv.find(k);
    return it == kv.end() ? d : it->second;
  }
  double num(const std::string& k, double d) const { return flag(k) ? std::stod(get(k)) : d; }
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 2; i < argc; ++i) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0) continue;
    k = k.substr(2);
    if (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) {
      a.kv[k] = argv[++i];
    } else {
      a.kv[k] = "1";
    }
  }
  return a;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

dds_entity_t participant(const Args& a) {
  const dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(a.num("domain", 0)), nullptr, nullptr);
  if (p < 0) {
    std::fprintf(stderr, "bridge_peer: participant: %s\n", dds_strretcode(p));
    std::exit(1);
  }
  return p;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

/// Waits until `writer` matches a reader (the bridge), at most `s` seconds.
bool wait_matched(dds_entity_t writer, double s) {
  for (int i = 0; i < static_cast<int>(s * 1000); ++i) {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer, &st) >= 0 && st.current_count > 0) return true;
    dds_sleepfor(DDS_MSECS(1));
  }
  return false;
}

int command(const Args& a) {
  const dds_entity_t p = participant(a);
  const auto names = phalanx::bridge::topic_names(a.get("hand", "hand"));
  const dds_entity_t t =
      dds_create_topic(p, ros::kFloat64MultiArrayDesc, names.joint_commands.c_str(), nullptr, nullptr);
  const Qos q = phalanx::bridge::command_writer_qos(0.05);
  if (a.flag("max-blocking")) {  // the loss test's control: rclcpp's 100 ms
    dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE,
                         static_cast<dds_duration_t>(a.num("max-blocking", 1.0) * 1e9));
  }
  const dds_entity_t w = dds_create_writer(p, t, q.get(), nullptr);
  if (!wait_matched(w, 10.0)) {
    std::fprintf(stderr, "bridge_peer command: no bridge on %s\n", names.joint_commands.c_str());
    return 1;
  }
  // The bridge's reader must have matched this writer too, or the first
  // samples are not delivered (--no-handshake: the loss test's control).
  if (!a.flag("no-handshake") && !phalanx::bridge::wait_for_bridge_count(p, names, "joint_commands_writers", 1, 10.0)) {
    std::fprintf(stderr, "bridge_peer command: the bridge's status never counted a writer on %s\n",
                 names.joint_commands.c_str());
    return 1;
  }
  const auto joints = static_cast<std::size_t>(a.num("joints", 15));
  const double rate = a.num("rate", 1000.0);
  const double duration = a.num("duration", 1e9);
  const double amplitude = a.num("amplitude", 0.2);
  const bool ramp = a.flag("ramp");
  std::string label = "station/" + a.get("station", "peer");
  ros::MultiArrayDimension dim{label.data(), static_cast<std::uint32_t>(joints), static_cast<std::uint32_t>(joints)};
  std::vector<double> data(joints, 0.0);
  ros::Float64MultiArray m{};
  ros::lend(m.layout.dim, std::span<ros::MultiArrayDimension>(&dim, 1));
  ros::lend(m.data, std::span<double>(data));
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate));
  const auto t0 = std::chrono::steady_clock::now();
  std::printf("bridge_peer command: publishing at %.0f Hz\n", rate);
  std::fflush(stdout);
  std::int64_t written = 0;
  std::int64_t failed = 0;  // dds_write refused (a reliable writer's history full past max_blocking_time)
  std::string last_error;
  for (std::int64_t k = 0;; ++k) {
    const double ts = static_cast<double>(k) / rate;
    if (ts > duration) break;
    for (std::size_t j = 0; j < joints; ++j) {
      if (j % 3 == 0) continue;  // abd stays 0
      data[j] = ramp ? std::min(2e-4 * static_cast<double>(k), 1.2)
                     : amplitude * (1.0 - std::cos(2.0 * std::numbers::pi * 0.5 * ts));
    }
    const dds_return_t rc = dds_write(w, &m);
    if (rc == DDS_RETCODE_OK) {
      ++written;
    } else {
      ++failed;
      last_error = dds_strretcode(rc);
    }
    std::this_thread::sleep_until(t0 + period * (k + 1));
  }
  std::printf("bridge_peer command: {\"written\": %lld, \"write_failures\": %lld, \"last_error\": \"%s\"}\n",
              static_cast<long long>(written), static_cast<long long>(failed), last_error.c_str());
  // Reliable: let the last samples be acknowledged before leaving.
  dds_wait_for_acks(w, DDS_SECS(2));
  dds_delete(p);
  return 0;
}

struct HandSeen {
  std::uint64_t states = 0;
  std::uint64_t foreign = 0;  // frame_id of another hand
  std::uint64_t status = 0;
  std::vector<double> latency_us;
  std::set<std::string> refusals;
};

/// Reads the bridge's status samples: the value of key "last_refusal".
void take_status(dds_entity_t r, HandSeen& h) {
  for (;;) {
    void* buf[4] = {};
    dds_sample_info_t info[4];
    const dds_return_t n = dds_take(r, buf, info, 4, 4);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      ++h.status;
      const auto* d = static_cast<const ros::DiagnosticArray*>(buf[i]);
      for (std::uint32_t s = 0; s < d->status._length; ++s) {
        const ros::DiagnosticStatus& st = d->status._buffer[s];
        for (std::uint32_t k = 0; k < st.values._length; ++k) {
          if (std::strcmp(st.values._buffer[k].key, "last_refusal") == 0 && st.values._buffer[k].value[0] != 0) {
            h.refusals.insert(st.values._buffer[k].value);
          }
        }
      }
    }
    dds_return_loan(r, buf, n);
  }
}

int listen(const Args& a) {
  const dds_entity_t p = participant(a);
  const std::vector<std::string> hands = split(a.get("hands", "hand"));
  std::vector<dds_entity_t> rs;
  std::vector<dds_entity_t> rstat;
  const Qos sensor = phalanx::bridge::sensor_data_qos();
  const Qos reliable = phalanx::bridge::default_qos();
  for (const std::string& h : hands) {
    const auto names = phalanx::bridge::topic_names(h);
    rs.push_back(
        dds_create_reader(p, dds_create_topic(p, ros::kJointStateDesc, names.joint_states.c_str(), nullptr, nullptr),
                          sensor.get(), nullptr));
    rstat.push_back(
        dds_create_reader(p, dds_create_topic(p, ros::kDiagnosticArrayDesc, names.status.c_str(), nullptr, nullptr),
                          reliable.get(), nullptr));
  }
  std::vector<HandSeen> seen(hands.size());
  for (HandSeen& h : seen) h.latency_us.reserve(200000);
  const dds_entity_t ws = dds_create_waitset(p);
  for (const dds_entity_t r : rs) dds_waitset_attach(ws, dds_create_readcondition(r, DDS_ANY_STATE), 0);
  const double duration = a.num("duration", 5.0);
  const dds_time_t end = dds_time() + static_cast<dds_duration_t>(duration * 1e9);
  std::printf("bridge_peer listen: %zu hands for %.1f s\n", hands.size(), duration);
  std::fflush(stdout);
  while (dds_time() < end) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(10));
    for (std::size_t h = 0; h < hands.size(); ++h) {
      for (;;) {
        void* buf[16] = {};
        dds_sample_info_t info[16];
        const dds_return_t n = dds_take(rs[h], buf, info, 16, 16);
        if (n <= 0) break;
        const dds_time_t now = dds_time();
        for (dds_return_t i = 0; i < n; ++i) {
          if (!info[i].valid_data) continue;
          const auto* js = static_cast<const ros::JointState*>(buf[i]);
          ++seen[h].states;
          const std::string frame = js->header.frame_id;
          if (frame.rfind(hands[h] + "/", 0) != 0) ++seen[h].foreign;
          seen[h].latency_us.push_back(static_cast<double>(now - ros::to_ns(js->header.stamp)) * 1e-3);
        }
        dds_return_loan(rs[h], buf, n);
      }
      take_status(rstat[h], seen[h]);
    }
  }
  nlohmann::json j;
  std::vector<double> pooled;
  for (const HandSeen& h : seen) pooled.insert(pooled.end(), h.latency_us.begin(), h.latency_us.end());
  j["all_hands_tpdo_to_state_us"] = {
      {"samples", pooled.size()}, {"median", percentile(pooled, 0.5)}, {"p99", percentile(pooled, 0.99)}};
  for (std::size_t h = 0; h < hands.size(); ++h) {
    j[hands[h]] = {{"states", seen[h].states},
                   {"foreign", seen[h].foreign},
                   {"status", seen[h].status},
                   {"refusals", seen[h].refusals},
                   {"tpdo_to_state_us",
                    {{"samples", seen[h].latency_us.size()},
                     {"median", percentile(seen[h].latency_us, 0.5)},
                     {"p99", percentile(seen[h].latency_us, 0.99)}}}};
  }
  std::ofstream(a.get("out", "/dev/stdout")) << j.dump(2) << "\n";
  dds_delete(p);
  return 0;
}

int bad_input(const Args& a) {
  const dds_entity_t p = participant(a);
  const std::string hand = a.get("hand", "hand");
  const auto names = phalanx::bridge::topic_names(hand);
  const Qos reliable = phalanx::bridge::default_qos();
  const dds_entity_t wc = dds_create_writer(
      p, dds_create_topic(p, ros::kFloat64MultiArrayDesc, names.joint_commands.c_str(), nullptr, nullptr),
      reliable.get(), nullptr);
  const dds_entity_t wt = dds_create_writer(
      p, dds_create_topic(p, ros::kJointTrajectoryDesc, names.joint_trajectory.c_str(), nullptr, nullptr),
      reliable.get(), nullptr);
  const dds_entity_t rstat =
      dds_create_reader(p, dds_create_topic(p, ros::kDiagnosticArrayDesc, names.status.c_str(), nullptr, nullptr),
                        reliable.get(), nullptr);
  if (!wait_matched(wc, 10.0) || !wait_matched(wt, 10.0)) return 1;
  const auto joints = static_cast<std::size_t>(a.num("joints", 15));
  nlohmann::json results = nlohmann::json::object();
  auto expect = [&](const std::string& what, const std::string& needle) {
    HandSeen h;
    const dds_time_t end = dds_time() + DDS_SECS(3);
    while (dds_time() < end) {
      take_status(rstat, h);
      for (const std::string& r : h.refusals) {
        if (r.find(needle) != std::string::npos) {
          results[what] = r;
          return;
        }
      }
      dds_sleepfor(DDS_MSECS(5));
    }
    results[what] = nullptr;
  };
  auto send_array = [&](std::vector<double> v, std::string label) {
    ros::MultiArrayDimension dim{label.data(), static_cast<std::uint32_t>(v.size()), 1};
    ros::Float64MultiArray m{};
    ros::lend(m.layout.dim, std::span<ros::MultiArrayDimension>(&dim, 1));
    ros::lend(m.data, std::span<double>(v));
    dds_write(wc, &m);
  };
  send_array(std::vector<double>(joints - 1, 0.1), "station/bad");
  expect("wrong_length", std::to_string(joints - 1) + " values");
  std::vector<double> v(joints, 0.1);
  v[4] = std::nan("");
  send_array(v, "station/bad");
  expect("nan", "not a finite number");
  v[4] = 3.0;
  send_array(v, "station/bad");
  expect("out_of_range", "outside its range");
  {
    char frame[] = "station/bad";
    char n0[] = "thumb_dip";
    char* jn[] = {n0};
    double pos[] = {0.1};
    ros::JointTrajectoryPoint pt{};
    ros::lend(pt.positions, std::span<double>(pos));
    pt.time_from_start = {1, 0};
    ros::JointTrajectory tr{};
    tr.header.frame_id = frame;
    ros::lend(tr.joint_names, std::span<char*>(jn));
    ros::lend(tr.points, std::span<ros::JointTrajectoryPoint>(&pt, 1));
    dds_write(wt, &tr);
    expect("unknown_joint", "unknown joint 'thumb_dip'");
  }
  // Stale: a source timestamp 5 s in the past.
  {
    std::string label = "station/bad";
    std::vector<double> ok(joints, 0.0);
    ros::MultiArrayDimension dim{label.data(), static_cast<std::uint32_t>(joints), 1};
    ros::Float64MultiArray m{};
    ros::lend(m.layout.dim, std::span<ros::MultiArrayDimension>(&dim, 1));
    ros::lend(m.data, std::span<double>(ok));
    dds_write_ts(wc, &m, dds_time() - DDS_SECS(5));
    expect("stale", "stale");
  }
  std::ofstream(a.get("out", "/dev/stdout")) << results.dump(2) << "\n";
  dds_delete(p);
  for (auto it = results.begin(); it != results.end(); ++it) {
    if (it->is_null()) {
      std::fprintf(stderr, "bridge_peer bad-input: no refusal seen for %s\n", it.key().c_str());
      return 1;
    }
  }
  return 0;
}

std::vector<phalanx::host::LogEntry> read_log(const std::string& file) {
  const phalanx::host::CandumpRead r = phalanx::host::read_candump_file(file);
  if (!r.ok()) {
    std::fprintf(stderr, "bridge_peer: %s\n", r.errors.front().to_string().c_str());
    std::exit(1);
  }
  return r.entries;
}

int check_stop(const Args& a) {
  namespace pdo = phalanx::canopen::pdo;
  const auto log = read_log(a.get("log"));
  const double bound_hold = a.num("bound-hold", 0.06);
  const double bound_idle = a.num("bound-idle", 0.3);
  int failures = 0;
  nlohmann::json out;
  for (const std::string& node_text : split(a.get("nodes", "1,2,3,4,5"))) {
    const auto node = static_cast<std::uint32_t>(std::stoul(node_text));
    // The last RPDO1 whose value changed: the stream's last command.
    double last_change = -1.0;
    std::string last_value;
    double idle_at = -1.0;
    double rpdo_after_idle = -1.0;
    double tpdo_idle_at = -1.0;
    std::size_t frozen = 0;
    for (const auto& e : log) {
      const std::string bytes(reinterpret_cast<const char*>(e.frame.data.data()), e.frame.len);
      if (e.direction == 'T' && e.frame.id == 0x200 + node) {
        if (idle_at >= 0.0) {
          rpdo_after_idle = e.time_s;
        } else if (bytes != last_value) {
          last_value = bytes;
          last_change = e.time_s;
          frozen = 0;
        } else {
          ++frozen;
        }
      }
      if (e.direction == 'T' && e.frame.id == 0x300 + node && e.frame.len == 1 &&
          e.frame.data[0] == pdo::kCommandIdle && last_change >= 0.0) {
        idle_at = e.time_s;
      }
      if (e.direction == 'R' && e.frame.id == 0x180 + node && idle_at >= 0.0 && tpdo_idle_at < 0.0 &&
          e.frame.len >= 7 && e.frame.data[6] == 1 /* Mode::idle */) {
        tpdo_idle_at = e.time_s;
      }
    }
    const double to_idle = idle_at - last_change;
    const bool ok = last_change >= 0.0 && idle_at >= 0.0 && rpdo_after_idle < 0.0 && to_idle <= bound_idle &&
                    tpdo_idle_at >= 0.0 && frozen > 0;
    out[node_text] = {{"last_command_s", last_change},
                      {"idle_command_after_s", to_idle},
                      {"frozen_references", frozen},
                      {"tpdo_idle_after_s", tpdo_idle_at - last_change},
                      {"rpdo1_after_idle", rpdo_after_idle >= 0.0},
                      {"ok", ok}};
    if (!ok) ++failures;
  }
  (void)bound_hold;
  std::printf("%s\n", out.dump(2).c_str());
  return failures == 0 ? 0 : 1;
}

int check_order(const Args& a) {
  const auto log = read_log(a.get("log"));
  const auto node = static_cast<std::uint32_t>(a.num("node", 1));
  std::int16_t previous = -32768;
  std::size_t values = 0;
  std::size_t backwards = 0;
  for (const auto& e : log) {
    if (e.direction != 'T' || e.frame.id != 0x200 + node || e.frame.len != 6) continue;
    const std::int16_t flex = phalanx::canopen::pdo::get_i16(e.frame.data.data() + 4);
    if (flex < previous) ++backwards;
    if (flex != previous) ++values;
    previous = std::max(previous, flex);
  }
  std::printf("{\"distinct_references\": %zu, \"backwards\": %zu}\n", values, backwards);
  return backwards == 0 && values > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bridge_peer command|listen|bad-input|check-stop|check-order ...\n");
    return 2;
  }
  const std::string cmd = argv[1];
  const Args a = parse(argc, argv);
  if (cmd == "command") return command(a);
  if (cmd == "listen") return listen(a);
  if (cmd == "bad-input") return bad_input(a);
  if (cmd == "check-stop") return check_stop(a);
  if (cmd == "check-order") return check_order(a);
  std::fprintf(stderr, "bridge_peer: unknown command %s\n", cmd.c_str());
  return 2;
}
