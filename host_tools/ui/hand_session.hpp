#pragma once
// The dashboard's side of the CAN bus: one thread (run()) owns the bus and
// everything sent on it; the web server's threads only queue commands
// (submit(), answered through a future) and read snapshots (samples,
// overview, frame history), under one mutex each.
//
// Reused pieces: bridge::HandLink (identity, committed set and CRC before
// anything is written, NMT start, TPDO decode, RPDO1/RPDO2), JointMotion
// (the jog: a move to the target within the joint ranges, refused before
// anything is sent when outside them), ParamLink / write_set (the same
// write-verify-store path as `phalanx params write`), the parameter-set
// file's JSON loader (the same checks as a file) and the Q16 check.
//
// Every bus access goes through a servicing wrapper: while a long SDO
// transfer (a parameter write) waits for its answers, TPDOs are still
// decoded into the telemetry and running fingers still get their RPDO1
// keepalive, so a write on one finger never trips another's command timeout.
//
// Per finger, the drive: idle (nothing streamed) -> run (static reference,
// keepalive) -> jog (a JointMotion playing) -> run at its end; a page that
// put a finger into run or jog owns it: when that page's WebSocket closes
// the finger is held (run, frozen reference) for hold_time, then idle.
//
// Slow values (no PDO carries them): one SDO read per slow_poll_period
// across all fingers, in turn: HandLink::poll_slow's nine (committed CRC,
// the three motor temperatures 0x2200/13..15, the CAN controller counters
// 0x2204/1..5), then the stored CRC (0x2100/9): a finger's set every ten
// periods, the hand's every 50 (2.5 s at 50 ms).
//
// Identification (a page's {"cmd":"identify"}): host::identify::run_motor,
// the session `phalanx identify` runs, on the bus thread through the
// servicing bus (the other fingers' keepalives and the telemetry go on);
// its progress (phase, run, samples) goes into the overview's "identify";
// the log is fitted by host::identify::fit_motor (thesis, Connette, the
// inertia) and the torque-velocity points with each model's curve are
// served by identify_result(). While it runs every command but stop is
// refused at once; stop aborts it (idle command to the finger).
#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "board/sim_hand/hand_description.hpp"
#include "firmware/app/finger_params.hpp"
#include "host_tools/bridge/hand_link.hpp"
#include "host_tools/bus/host_bus.hpp"
#include "host_tools/canopen/joint_motion.hpp"
#include "host_tools/ui/ui_params.hpp"

namespace phalanx::ui {

using Joints = host::Joints;

/// One joint-state TPDO (TPDO1; TPDO4 on CAN FD) of one finger, with the
/// reference in force when it arrived and the latest velocity and torque.
struct Sample {
  std::uint8_t finger = 0;  // index in the hand
  double t_s = 0.0;         // bus clock since the session started
  double rx_wall_ms = 0.0;  // wall clock (ms since the epoch) when the host received it
  Joints q{};               // rad, joint angles (dist, abd, flex)
  Joints ref{};             // rad, the reference last sent (NaN when none: idle)
  Joints qd{};              // rad/s
  Joints tau{};             // N m
  double cross = 0.0;       // rad, base-joint cross-axis error of the jog in force (0 without one)
  std::uint8_t mode = 0;
  std::uint8_t fault = 0;
};

/// A command from a page or an HTTP client. Angles in rad.
struct Command {
  enum class Kind : std::uint8_t {
    run,
    idle,
    clear_fault,
    jog,
    stop,
    params_table,
    params_diff,
    params_commit,
    identify
  };
  Kind kind = Kind::stop;
  std::size_t finger = 0;
  std::uint8_t motor = 0;   // identify: 0..2 (motor 1..3)
  Joints target{};          // jog
  nlohmann::json edits;     // params: {"controller.pd.kp": "8", ...}
  bool store = false;       // params_commit
  std::uint64_t owner = 0;  // the WebSocket that sent it (0: HTTP, owns nothing)
};

struct CommandResult {
  bool ok = false;
  std::string error;    // why not, for a person (empty when ok)
  nlohmann::json data;  // what the command returns (params table, diff, ...)
};

enum class Drive : std::uint8_t { idle, run, jog, hold };
[[nodiscard]] const char* to_string(Drive d);

class HandSession {
 public:
  HandSession(host::HostBus& bus, const board::sim_hand::HandDescription& hand, const UiParams& p);
  ~HandSession();
  HandSession(const HandSession&) = delete;
  HandSession& operator=(const HandSession&) = delete;

  /// Reads only (identity, committed sets, CRCs); throws with the node that fails. Then NMT start.
  void prepare_and_start();
  /// The bus loop until `stop`; every finger it drove is idled at the end.
  void run(const std::atomic<bool>& stop);

  // ---- thread-safe -------------------------------------------------------
  /// Queues `c` for the bus thread.
  [[nodiscard]] std::future<CommandResult> submit(Command c);
  /// The samples since the last call.
  [[nodiscard]] std::vector<Sample> take_samples();
  /// The overview message (JSON text), refreshed every overview_period.
  [[nodiscard]] std::string overview() const;
  /// The hand for the page: fingers, nodes, joint ranges (JSON).
  [[nodiscard]] nlohmann::json hand_model() const;
  /// The WebSocket `owner` closed: its fingers are held, then idled.
  void owner_gone(std::uint64_t owner);
  /// The frames sent and received between two wall-clock times (ms), candump -l text.
  [[nodiscard]] std::string candump(double from_wall_ms, double to_wall_ms) const;
  /// Messages for the pages and the log ("info" / "error", text).
  void set_log(std::function<void(const std::string& level, const std::string& text)> log);
  /// The last identification's result (JSON: points, fits, curves), or null.
  [[nodiscard]] nlohmann::json identify_result() const;
  /// The finger index of a name, or nullopt.
  [[nodiscard]] std::optional<std::size_t> finger_index(const std::string& name) const;
  [[nodiscard]] std::size_t finger_count() const { return link_.fingers().size(); }
  /// Samples produced so far (the benchmark's count).
  [[nodiscard]] std::uint64_t samples_total() const { return samples_total_.load(); }
  /// The frame handler of the bus loop (public for the benchmark).
  void on_frame(const drivers::CanFrame& f);
  /// Every frame in or out: the history and the bus load (public for the benchmark).
  void record(const drivers::CanFrame& f, bool sent);

 private:
  struct FingerDrive {
    Drive drive = Drive::idle;
    Joints ref{};
    bool ref_valid = false;
    std::optional<host::JointMotion> motion;
    double motion_t0 = 0.0;
    Joints move_start{};
    std::array<double, 2> move_dir{};  // unit (abd, flex) of the jog; zero: none
    std::uint64_t owner = 0;
    double hold_start = 0.0;
    double next_send = 0.0;
    std::string nmt = "-";
    std::uint32_t stored_crc = 0;
    firmware::FirmwareParams committed{};
    bool committed_valid = false;
  };
  class ServicingBus;
  struct Pending {
    Command command;
    std::promise<CommandResult> result;
  };

  CommandResult execute(const Command& c);
  CommandResult set_mode(std::size_t i, std::uint8_t command, firmware::Mode expect, std::uint64_t owner);
  CommandResult jog(const Command& c);
  CommandResult stop_all();
  CommandResult params_table(std::size_t i);
  CommandResult params_candidate(const Command& c, bool commit);
  void service();  // keepalives, jogs, hold -> idle
  void send_ref(std::size_t i, double t);
  void publish_overview();
  void publish_hand_model();
  void slow_poll();
  CommandResult start_identify(const Command& c);
  void run_identify();
  void set_identify_state(nlohmann::json state);
  void log(const std::string& level, const std::string& text);
  [[nodiscard]] double now_s() const;
  [[nodiscard]] std::string reason_of_last_command(std::size_t i);

  host::HostBus& raw_bus_;
  std::unique_ptr<ServicingBus> bus_;
  bridge::HandLink link_;
  board::sim_hand::HandDescription hand_;
  UiParams p_;
  std::vector<FingerDrive> drive_;
  host::Micros t0_{0};
  double next_overview_ = 0.0;
  double next_poll_ = 0.0;
  std::size_t poll_finger_ = 0;
  std::size_t poll_slot_ = 0;  // 0..kSlowValues: HandLink's values, then the stored CRC
  double load_window_start_ = 0.0;
  std::uint64_t load_bits_ = 0;
  std::uint64_t frames_rx_ = 0;  // every frame, SDO transfers included
  std::uint64_t frames_tx_ = 0;
  double bus_load_ = 0.0;
  bool in_service_ = false;
  std::string bus_error_;  // the bus's last failure while it is gone ("" = fine)

  mutable std::mutex queue_mutex_;
  std::deque<std::unique_ptr<Pending>> queue_;
  std::vector<std::uint64_t> gone_;  // owners whose pages closed (taken by the bus thread)

  struct IdentifyJob {
    std::size_t finger = 0;
    std::uint8_t motor = 0;
  };
  std::optional<IdentifyJob> identify_job_;  // bus thread: started by execute(), run by run()
  std::atomic<bool> identifying_{false};
  std::atomic<bool> identify_abort_{false};
  nlohmann::json identify_state_;   // under overview_mutex_: the overview's "identify"
  nlohmann::json identify_result_;  // under overview_mutex_

  mutable std::mutex sample_mutex_;
  std::vector<Sample> samples_;
  std::atomic<std::uint64_t> samples_total_{0};

  mutable std::mutex overview_mutex_;
  std::string overview_ = "{}";
  nlohmann::json hand_model_;  // also under overview_mutex_

  struct Logged {
    double wall_s;
    drivers::CanFrame frame;
    bool sent;
  };
  mutable std::mutex history_mutex_;
  std::deque<Logged> history_;

  std::mutex log_mutex_;
  std::function<void(const std::string&, const std::string&)> log_;
};

}  // namespace phalanx::ui
