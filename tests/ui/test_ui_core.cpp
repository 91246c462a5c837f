// The dashboard's gate (Host, Origin, token), its messages (commands in,
// telemetry out) and its bus session on the simulated hand in simulated
// time: a jog arrives, a jog outside the ranges is refused with nothing
// sent, a page that goes away leaves its finger held then idle, a refused
// parameter value changes nothing, stop idles every finger; the slow
// values (temperatures, CAN counters) arrive at one SDO read per period;
// identification of one motor reports its phases and its fits, refuses
// other commands meanwhile, and stop aborts it.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "firmware/canopen/pdo_layout.hpp"
#include "host_tools/bus/sim_hand_bus.hpp"
#include "host_tools/canopen/joint_motion.hpp"
#include "host_tools/ui/hand_session.hpp"
#include "host_tools/ui/ui_messages.hpp"
#include "host_tools/ui/ui_security.hpp"

namespace {

using phalanx::ui::Command;
using phalanx::ui::RequestGate;

TEST(UiGate, HostMustNameThisServer) {
  const RequestGate g("127.0.0.1", 8787, "abc");
  EXPECT_EQ(g.check_host("127.0.0.1:8787"), "");
  EXPECT_EQ(g.check_host("localhost:8787"), "");
  EXPECT_EQ(g.check_host("LOCALHOST:8787"), "");
  EXPECT_EQ(g.check_host("[::1]:8787"), "");
  EXPECT_NE(g.check_host("evil.example:8787"), "");  // DNS rebinding
  EXPECT_NE(g.check_host("127.0.0.1:8788"), "");
  EXPECT_NE(g.check_host("127.0.0.1"), "");
  EXPECT_NE(g.check_host(""), "");
}

TEST(UiGate, ListenAddressIsAcceptedOnlyWhenGiven) {
  EXPECT_NE(RequestGate("127.0.0.1", 80, "t").check_host("192.168.1.5:80"), "");
  EXPECT_EQ(RequestGate("192.168.1.5", 80, "t").check_host("192.168.1.5:80"), "");
  EXPECT_EQ(RequestGate("192.168.1.5", 80, "t").check_origin("http://192.168.1.5:80"), "");
  EXPECT_NE(RequestGate("0.0.0.0", 80, "t").check_host("0.0.0.0:80"), "");
}

TEST(UiGate, OriginMustBeThisServersPage) {
  const RequestGate g("127.0.0.1", 8787, "abc");
  EXPECT_EQ(g.check_origin(""), "");  // not a browser page
  EXPECT_EQ(g.check_origin("http://127.0.0.1:8787"), "");
  EXPECT_EQ(g.check_origin("http://localhost:8787"), "");
  EXPECT_NE(g.check_origin("http://evil.example"), "");
  EXPECT_NE(g.check_origin("http://127.0.0.1:9999"), "");
  EXPECT_NE(g.check_origin("https://127.0.0.1:8787"), "");
  EXPECT_NE(g.check_origin("null"), "");
}

TEST(UiGate, Token) {
  const std::string a = phalanx::ui::make_token();
  const std::string b = phalanx::ui::make_token();
  EXPECT_EQ(a.size(), 32U);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
  const RequestGate g("127.0.0.1", 1, a);
  EXPECT_TRUE(g.authorised(a));
  EXPECT_FALSE(g.authorised(b));
  EXPECT_FALSE(g.authorised(""));
  EXPECT_FALSE(g.authorised(a.substr(0, 31)));
  EXPECT_FALSE(g.authorised(a + "0"));
  EXPECT_FALSE(phalanx::ui::token_equal("", ""));  // an empty token never authorises
}

TEST(UiGate, QueryValue) {
  EXPECT_EQ(phalanx::ui::query_value("token=abc", "token"), "abc");
  EXPECT_EQ(phalanx::ui::query_value("a=1&token=xyz&b=2", "token"), "xyz");
  EXPECT_EQ(phalanx::ui::query_value("mytoken=1", "token"), "");
  EXPECT_EQ(phalanx::ui::query_value("", "token"), "");
}

// The simulated hand in simulated time, its session's loop on a thread.
struct Rig {
  // `before_loop` runs on the bus before the session's loop owns it.
  explicit Rig(const std::function<void(phalanx::host::HostBus&)>& before_loop = {})
      : bus(phalanx::board::sim_hand::SimHandOptions{}, false), session(bus, bus.hand().options().hand, params()) {
    session.prepare_and_start();
    if (before_loop) before_loop(bus);
    loop = std::thread([this] { session.run(stop); });
  }
  ~Rig() {
    stop.store(true);
    loop.join();
  }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;
  static phalanx::ui::UiParams params() { return {}; }
  phalanx::ui::CommandResult run(const std::string& json, std::uint64_t owner = 1) {
    const phalanx::ui::ParsedCommand pc = phalanx::ui::parse_command(json, session, owner);
    if (!pc.command) return {false, pc.error, {}};
    return session.submit(*pc.command).get();
  }
  nlohmann::json finger(const std::string& name) {
    const nlohmann::json ov = nlohmann::json::parse(session.overview());
    for (const auto& f : ov["fingers"]) {
      if (f["name"] == name) return f;
    }
    return {};
  }
  // Waits (wall clock, the simulation runs much faster) until `pred` holds.
  template <class P>
  bool eventually(P pred) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < end) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }
  phalanx::host::SimHandBus bus;
  phalanx::ui::HandSession session;
  std::atomic<bool> stop{false};
  std::thread loop;
};

TEST(UiMessages, RefusedWithAReason) {
  Rig rig;
  auto err = [&](const std::string& j) { return phalanx::ui::parse_command(j, rig.session, 1).error; };
  EXPECT_NE(err("{oops").find("malformed message (not JSON)"), std::string::npos);
  EXPECT_NE(err("[1,2]").find("no \"cmd\""), std::string::npos);
  EXPECT_NE(err(R"({"cmd":"fly"})").find("unknown command 'fly'"), std::string::npos);
  EXPECT_NE(err(R"({"cmd":"run"})").find("no \"finger\""), std::string::npos);
  EXPECT_NE(err(R"({"cmd":"run","finger":"toe"})").find("no finger 'toe'"), std::string::npos);
  EXPECT_NE(err(R"({"cmd":"jog","finger":"index","target_deg":[1,2]})").find("[dist, abd, flex]"), std::string::npos);
  EXPECT_NE(err(R"({"cmd":"jog","finger":"index","target_deg":[1,"x",3]})").find("target_deg[1]"), std::string::npos);
  EXPECT_NE(err(R"({"cmd":"params_commit","finger":"index","edits":[1]})").find("\"edits\""), std::string::npos);
  EXPECT_NE(err(R"({"cmd":"params_commit","finger":"index","edits":{},"store":"yes"})").find("\"store\""),
            std::string::npos);
  const auto ok = phalanx::ui::parse_command(R"({"cmd":"params","finger":"ring"})", rig.session, 1);
  ASSERT_TRUE(ok.command);
  EXPECT_FALSE(ok.write);  // a read: no token needed
  EXPECT_EQ(ok.command->finger, 3U);
  EXPECT_TRUE(phalanx::ui::parse_command(R"({"cmd":"stop"})", rig.session, 1).write);
  EXPECT_TRUE(
      phalanx::ui::parse_command(R"({"cmd":"params_commit","finger":"ring","edits":{}})", rig.session, 1).write);
}

TEST(UiMessages, TelemetryBatch) {
  phalanx::ui::Sample s;
  s.finger = 2;
  s.t_s = 1.5;
  s.rx_wall_ms = 1000.25;
  s.q = {phalanx::host::rad(10.0), 0.0, phalanx::host::rad(-5.0)};
  s.ref = {std::nan(""), std::nan(""), std::nan("")};
  s.mode = 1;
  const nlohmann::json j = nlohmann::json::parse(phalanx::ui::telemetry_message({s}));
  ASSERT_EQ(j["t"], "tel");
  ASSERT_EQ(j["s"].size(), 1U);
  const auto& row = j["s"][0];
  ASSERT_EQ(row.size(), 17U);
  EXPECT_EQ(row[0], 2);
  EXPECT_DOUBLE_EQ(row[1].get<double>(), 1.5);
  EXPECT_NEAR(row[3].get<double>(), 10.0, 1e-3);
  EXPECT_NEAR(row[5].get<double>(), -5.0, 1e-3);
  EXPECT_TRUE(row[6].is_null());  // no reference: not driven
  EXPECT_EQ(row[16], 1);
}

TEST(UiSession, JogArrivesAndOutOfRangeIsRefusedWithNothingSent) {
  Rig rig;
  const auto refused = rig.run(R"({"cmd":"jog","finger":"index","target_deg":[10,0,170]})");
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.error.find("flex 170.00 deg is outside"), std::string::npos) << refused.error;
  EXPECT_EQ(rig.finger("index")["drive"], "idle");
  const auto r = rig.run(R"({"cmd":"jog","finger":"index","target_deg":[20,5,50]})");
  ASSERT_TRUE(r.ok) << r.error;
  // Arrival, from the telemetry stream.
  bool arrived = false;
  ASSERT_TRUE(rig.eventually([&] {
    for (const auto& s : rig.session.take_samples()) {
      if (s.finger == 1 && std::abs(phalanx::host::deg(s.q[2]) - 50.0) < 0.5 &&
          std::abs(phalanx::host::deg(s.q[1]) - 5.0) < 0.5 && std::abs(phalanx::host::deg(s.ref[2]) - 50.0) < 1e-6) {
        arrived = true;
      }
    }
    return arrived;
  }));
  EXPECT_TRUE(rig.eventually([&] { return rig.finger("index")["mode"] == "run"; }));  // the overview's next refresh
}

TEST(UiSession, PageGoneHoldsThenIdles) {
  Rig rig;
  ASSERT_TRUE(rig.run(R"({"cmd":"jog","finger":"ring","target_deg":[20,0,30]})", 42).ok);
  ASSERT_TRUE(rig.eventually([&] { return rig.finger("ring")["drive"] == "run"; }));  // the jog ended
  rig.session.owner_gone(41);                                                         // another page: nothing happens
  rig.session.owner_gone(42);
  ASSERT_TRUE(rig.eventually([&] { return rig.finger("ring")["drive"] == "hold"; }));
  EXPECT_EQ(rig.finger("ring")["mode"], "run");  // held: still running, frozen reference
  ASSERT_TRUE(
      rig.eventually([&] { return rig.finger("ring")["drive"] == "idle" && rig.finger("ring")["mode"] == "idle"; }));
}

TEST(UiSession, RefusedParameterChangesNothingAndStopIdlesAll) {
  Rig rig;
  const auto before = rig.run(R"({"cmd":"params","finger":"thumb"})");
  ASSERT_TRUE(before.ok);
  const auto bad =
      rig.run(R"({"cmd":"params_commit","finger":"thumb","edits":{"controller.limits.torque_max":"500"}})");
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("controller.limits.torque_max: 500 N m is above its maximum"), std::string::npos)
      << bad.error;
  const auto nan = rig.run(R"({"cmd":"params_diff","finger":"thumb","edits":{"controller.limits.torque_max":"x"}})");
  EXPECT_NE(nan.error.find("is not a number"), std::string::npos);
  const auto after = rig.run(R"({"cmd":"params","finger":"thumb"})");
  EXPECT_EQ(after.data["crc"], before.data["crc"]);
  const auto diff = rig.run(R"({"cmd":"params_diff","finger":"thumb","edits":{"controller.limits.torque_max":"2"}})");
  ASSERT_TRUE(diff.ok) << diff.error;
  ASSERT_EQ(diff.data["changes"].size(), 1U);
  EXPECT_EQ(diff.data["changes"][0]["from"], "2.5");
  EXPECT_EQ(diff.data["changes"][0]["to"], "2");
  const auto ok = rig.run(R"({"cmd":"params_commit","finger":"thumb","edits":{"controller.limits.torque_max":"2"}})");
  ASSERT_TRUE(ok.ok) << ok.error;
  EXPECT_NE(ok.data["crc"], before.data["crc"]);

  ASSERT_TRUE(rig.run(R"({"cmd":"jog","finger":"middle","target_deg":[30,0,30]})").ok);
  ASSERT_TRUE(rig.run(R"({"cmd":"run","finger":"little"})").ok);
  const auto stop = rig.run(R"({"cmd":"stop"})");
  ASSERT_TRUE(stop.ok) << stop.error;
  for (const char* f : {"thumb", "index", "middle", "ring", "little"}) {
    ASSERT_TRUE(rig.eventually([&] { return rig.finger(f)["mode"] == "idle"; })) << f;
    EXPECT_EQ(rig.finger(f)["drive"], "idle") << f;
  }
}

// A finger in fault (run commanded behind the dashboard's back, then no
// reference: the finger's own command timeout) shows its reason; run is
// refused with the finger's reason; clear fault brings it to idle.
TEST(UiSession, FaultShowsItsReasonAndClearFaultIdles) {
  namespace pdo = phalanx::canopen::pdo;
  Rig rig([](phalanx::host::HostBus& bus) {
    phalanx::drivers::CanFrame f;
    f.id = phalanx::canopen::kCobRpdo2Base + 2;  // the index finger
    f.len = 1;
    f.data[0] = pdo::kCommandRun;
    bus.send(f);
    bus.wait(phalanx::host::Micros(200'000));  // far beyond safety.heartbeat_timeout (20 ms)
  });
  ASSERT_TRUE(rig.eventually([&] { return rig.finger("index")["mode"] == "fault"; }));
  EXPECT_EQ(rig.finger("index")["fault"], "heartbeat_timeout");
  const auto run = rig.run(R"({"cmd":"run","finger":"index"})");
  EXPECT_FALSE(run.ok);
  EXPECT_NE(run.error.find("refused by the finger: fault_latched"), std::string::npos) << run.error;
  const auto clear = rig.run(R"({"cmd":"clear_fault","finger":"index"})");
  ASSERT_TRUE(clear.ok) << clear.error;
  ASSERT_TRUE(rig.eventually([&] { return rig.finger("index")["mode"] == "idle"; }));
  EXPECT_EQ(rig.finger("index")["fault"], "none");
  EXPECT_TRUE(rig.run(R"({"cmd":"jog","finger":"index","target_deg":[10,0,20]})").ok);  // it moves again
}

// Temperatures and CAN counters by SDO: every finger's, at one read per
// slow_poll_period across the hand (counted against the bus time).
TEST(UiSession, SlowValuesTemperaturesAndCanCountersAtOneReadPerPeriod) {
  Rig rig;
  ASSERT_TRUE(rig.eventually([&] {
    const nlohmann::json ov = nlohmann::json::parse(rig.session.overview());
    for (const auto& f : ov["fingers"]) {
      if (f["temperature"].is_null() || f["can"].is_null()) return false;
    }
    return ov["time_s"].get<double>() > 6.0;
  }));
  const nlohmann::json ov = nlohmann::json::parse(rig.session.overview());
  double reads = 0.0;
  for (const auto& f : ov["fingers"]) {
    ASSERT_EQ(f["temperature"].size(), 3U);
    for (const auto& t : f["temperature"]) {
      EXPECT_GT(t.get<double>(), 0.0) << f["name"];  // the simulated motors sit near ambient
      EXPECT_LT(t.get<double>(), 100.0) << f["name"];
    }
    EXPECT_EQ(f["can"]["tec"], 0) << f["name"];  // a healthy simulated bus
    EXPECT_EQ(f["can"]["bus_off"], 0) << f["name"];
    EXPECT_EQ(f["poll_error"], "") << f["name"];
    reads += f["slow_reads"].get<double>();
  }
  const double period = static_cast<double>(phalanx::ui::UiParams{}.slow_poll_period);
  const double expected = ov["time_s"].get<double>() / period;
  EXPECT_LE(reads, expected + 2.0) << "no storm: " << reads << " reads in " << ov["time_s"] << " s";
  EXPECT_GE(reads, 0.8 * expected - 2.0) << reads << " reads in " << ov["time_s"] << " s";
}

nlohmann::json identify_state(Rig& rig) { return nlohmann::json::parse(rig.session.overview())["identify"]; }

// One motor identified through the session, `phalanx identify`'s run_motor
// and fit_motor: progress per phase, other commands refused meanwhile,
// the fits and the torque-velocity points, the finger operational and idle after.
TEST(UiSession, IdentifyOneMotorShowsPhasesAndFits) {
  Rig rig;
  EXPECT_FALSE(rig.run(R"({"cmd":"identify","finger":"index","motor":4})").ok);
  // The thumb runs meanwhile: its keepalives must go on (else its own 20 ms timeout faults it).
  ASSERT_TRUE(rig.run(R"({"cmd":"run","finger":"thumb"})").ok);
  (void)rig.session.take_samples();
  const auto r = rig.run(R"({"cmd":"identify","finger":"index","motor":1})");
  ASSERT_TRUE(r.ok) << r.error;
  // Running, and its first steady phase is in the rows (the overview is a
  // snapshot every overview_period: a 0.1 s phase may fall between two).
  ASSERT_TRUE(rig.eventually([&] {
    const nlohmann::json st = identify_state(rig);
    if (!st.is_object() || st["state"] != "running") return false;
    for (const auto& p : st["phases"]) {
      if (p["phase"] == "steady") return true;
    }
    return false;
  }));
  const auto busy = rig.run(R"({"cmd":"jog","finger":"thumb","target_deg":[10,0,20]})");
  EXPECT_FALSE(busy.ok);
  EXPECT_NE(busy.error.find("identification is running"), std::string::npos) << busy.error;
  ASSERT_TRUE(rig.eventually([&] { return identify_state(rig)["state"] != "running"; }));
  const nlohmann::json st = identify_state(rig);
  ASSERT_EQ(st["state"], "done") << st.dump();
  std::size_t thumb_samples = 0;
  for (const auto& s : rig.session.take_samples()) thumb_samples += s.finger == 0 ? 1U : 0U;
  // TPDO1 at 100 Hz over the 13.5 s sequence: the telemetry went on too.
  EXPECT_GT(thumb_samples, 1000U);
  EXPECT_EQ(rig.finger("thumb")["mode"], "run") << rig.finger("thumb")["fault"];
  EXPECT_GE(st["phases"].size(), 10U) << st.dump();
  std::set<std::string> phases;
  for (const auto& p : st["phases"]) phases.insert(p["phase"].get<std::string>());
  for (const char* p : {"search_negative", "search_positive", "steady", "inertia"}) {
    EXPECT_EQ(phases.count(p), 1U) << p << " in " << st["phases"].dump();
  }
  const nlohmann::json res = rig.session.identify_result();
  ASSERT_TRUE(res.is_object());
  EXPECT_GT(res["points"]["v"].size(), 100U);
  EXPECT_EQ(res["points"]["v"].size(), res["points"]["tau"].size());
  std::set<std::string> routines;
  for (const auto& f : res["fits"]) {
    routines.insert(f["routine"].get<std::string>());
    if (f["routine"] != "inertia") {
      EXPECT_EQ(f["curve"].size(), res["grid"].size());
    }
  }
  for (const char* rt : {"thesis", "connette_i_free", "connette_i_fixed", "connette_c_fixed", "inertia"}) {
    EXPECT_EQ(routines.count(rt), 1U) << rt;
  }
  std::printf("identification of index motor 1: %.2f s of bus time, %zu points, %s\n", res["duration_s"].get<double>(),
              res["points"]["v"].size(), st["summary"].get<std::string>().c_str());
  ASSERT_TRUE(rig.eventually(
      [&] { return rig.finger("index")["nmt"] == "operational" && rig.finger("index")["mode"] == "idle"; }));
  EXPECT_TRUE(rig.run(R"({"cmd":"jog","finger":"index","target_deg":[10,0,20]})").ok);  // driven again
}

TEST(UiSession, StopAbortsIdentification) {
  Rig rig;
  ASSERT_TRUE(rig.run(R"({"cmd":"identify","finger":"ring","motor":2})").ok);
  ASSERT_TRUE(rig.eventually([&] { return rig.finger("ring")["mode"] == "identify"; }));
  ASSERT_TRUE(rig.run(R"({"cmd":"stop"})").ok);
  const nlohmann::json st = identify_state(rig);
  EXPECT_EQ(st["state"], "failed");
  EXPECT_NE(st["error"].get<std::string>().find("stopped from the page"), std::string::npos) << st.dump();
  ASSERT_TRUE(rig.eventually([&] { return rig.finger("ring")["mode"] == "idle"; }));
}

// A bus that goes away while the dashboard runs (no SocketCAN here: the
// simulated hand behind a bus that starts failing as an unplugged adapter
// does): the overview says so, the log says it once, commands fail with the
// reason and nothing is driven; when it is back the banner clears.
class FailingBus final : public phalanx::host::HostBus {
 public:
  explicit FailingBus(phalanx::host::HostBus& inner) : inner_(inner) {}
  void send(const phalanx::drivers::CanFrame& f) override {
    check();
    inner_.send(f);
  }
  std::optional<phalanx::drivers::CanFrame> receive(phalanx::host::Micros timeout) override {
    check();
    return inner_.receive(timeout);
  }
  [[nodiscard]] phalanx::host::Micros now() const override { return inner_.now(); }
  void wait(phalanx::host::Micros d) override {
    check();
    inner_.wait(d);
  }
  [[nodiscard]] std::string name() const override { return "socketcan:fake0"; }
  [[nodiscard]] bool fd() const override { return inner_.fd(); }
  std::atomic<bool> failing{false};

 private:
  void check() const {
    if (failing.load()) throw phalanx::host::BusError("socketcan:fake0: read: No such device (ENODEV)");
  }
  phalanx::host::HostBus& inner_;
};

TEST(UiSession, BusThatGoesAwayIsReportedOnceAndClears) {
  phalanx::host::SimHandBus sim(phalanx::board::sim_hand::SimHandOptions{}, false);
  FailingBus bus(sim);
  phalanx::ui::HandSession session(bus, sim.hand().options().hand, phalanx::ui::UiParams{});
  std::mutex m;
  std::vector<std::string> errors;
  std::vector<std::string> infos;
  session.set_log([&](const std::string& level, const std::string& text) {
    const std::lock_guard lock(m);
    (level == "error" ? errors : infos).push_back(text);
  });
  session.prepare_and_start();
  std::atomic<bool> stop{false};
  std::thread loop([&] { session.run(stop); });
  auto bus_error = [&] { return nlohmann::json::parse(session.overview())["bus"]["error"].get<std::string>(); };
  auto eventually = [](auto pred) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < end) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  };
  auto cmd = [&](const std::string& json) {
    const auto pc = phalanx::ui::parse_command(json, session, 1);
    return session.submit(*pc.command).get();
  };
  ASSERT_TRUE(cmd(R"({"cmd":"run","finger":"middle"})").ok);
  EXPECT_EQ(bus_error(), "");
  bus.failing.store(true);
  ASSERT_TRUE(eventually([&] { return !bus_error().empty(); }));
  EXPECT_NE(bus_error().find("No such device"), std::string::npos) << bus_error();
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // two overview periods of failing passes
  const auto r = cmd(R"({"cmd":"jog","finger":"middle","target_deg":[10,0,20]})");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("the bus failed"), std::string::npos) << r.error;
  {
    const std::lock_guard lock(m);
    std::size_t went = 0;
    for (const auto& e : errors) went += e.find("the bus went away") != std::string::npos ? 1U : 0U;
    EXPECT_EQ(went, 1U) << "said once, not every pass";
  }
  const nlohmann::json overview = nlohmann::json::parse(session.overview());  // alive for the loop
  for (const auto& f : overview["fingers"]) EXPECT_EQ(f["drive"], "idle");
  bus.failing.store(false);
  ASSERT_TRUE(eventually([&] { return bus_error().empty(); }));
  {
    const std::lock_guard lock(m);
    bool back = false;
    for (const auto& i : infos) back = back || i.find("the bus is back") != std::string::npos;
    EXPECT_TRUE(back);
  }
  // (The middle finger ran on through the outage without references: its own timeout faulted it.)
  EXPECT_TRUE(cmd(R"({"cmd":"jog","finger":"index","target_deg":[10,0,20]})").ok) << "it drives again";
  stop.store(true);
  loop.join();
}

}  // namespace
