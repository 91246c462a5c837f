#pragma once
// The finger as a CANopen node: NMT slave, heartbeat, boot-up, EMCY, SYNC,
// PDOs and the SDO server over the finger's object dictionary. A board
// composes it with its FingerApp, ParameterStore and CanInterface:
//
//   CanopenFinger<App, Store> node(config, app, store, boot_report);
//   CanInterfaceSink sink(can);
//   node.start(now_us, sink);               // boot-up, pre-operational
//   loop: service(node, can, now_us);       // frames in, then poll()
//         if (node.reset_node_requested()) -> the board resets (power cycle)
//
// Everything runs in the command context (thread mode / the CAN handler);
// the loop is reached through the application's submit(), its parameter
// hand-over and its telemetry snapshot. poll() wants calling at least every
// millisecond (the finest TPDO event timer on CAN FD).
//
// Per NMT state (docs/canopen.md): stopped serves NMT and heartbeat only;
// pre-operational adds SDO, SYNC (counted only in operational) and EMCY;
// operational adds the PDOs. Leaving operational while the finger drives
// (run, identify) commands it to idle. Heap-free; the SDO buffer holds one
// parameter image, the largest object a client can write.
#include <algorithm>
#include <cstdint>
#include <span>

#include "drivers/can/can_frame.hpp"
#include "drivers/can/can_interface.hpp"
#include "firmware/app/commands.hpp"
#include "firmware/app/finger_params.hpp"
#include "firmware/canopen/cia301.hpp"
#include "firmware/canopen/emcy_producer.hpp"
#include "firmware/canopen/finger_object_dictionary.hpp"
#include "firmware/canopen/nmt_slave.hpp"
#include "firmware/canopen/node_config.hpp"
#include "firmware/canopen/object_access.hpp"
#include "firmware/canopen/pdo_engine.hpp"
#include "firmware/canopen/sdo_server.hpp"
#include "firmware/params/parameter_image.hpp"
#include "firmware/params/parameter_store.hpp"

namespace phalanx::canopen {

/// FrameSink over a CanInterface: a frame the controller cannot queue now
/// (tx_full, bus_off, ...) is reported as not sent, and the protocol objects
/// retry it.
class CanInterfaceSink final : public FrameSink {
 public:
  explicit CanInterfaceSink(drivers::CanInterface& can) : can_(can) {}
  [[nodiscard]] bool send(const drivers::CanFrame& frame) override {
    return can_.send(frame) == drivers::CanStatus::ok;
  }

 private:
  drivers::CanInterface& can_;
};

template <class App, class Store>
class CanopenFinger {
 public:
  using Dictionary = FingerObjectDictionary<App, Store>;
  static constexpr std::size_t kSdoBufferSize = firmware::image_size_v<firmware::FirmwareParams>;
  using Sdo = SdoServer<kSdoBufferSize>;

  CanopenFinger(const CanopenNodeConfig& config, App& app, Store& store, const firmware::BootReport& boot)
      : config_(config),
        app_(app),
        nmt_(config.node_id),
        comm_(config_),
        dictionary_(config_, app, store, comm_, boot),
        sdo_(SdoServerConfig{config.node_id, config.sdo_timeout_us, sdo::kMaxBlockSize}, dictionary_) {}
  CanopenFinger(const CanopenFinger&) = delete;
  CanopenFinger& operator=(const CanopenFinger&) = delete;

  /// After power-on / reset: communication objects at their defaults,
  /// boot-up message, pre-operational.
  void start(std::uint32_t now_us, FrameSink& sink) {
    nmt_.reset();
    reset_communication(now_us, sink);
  }

  void on_frame(const drivers::CanFrame& f, std::uint32_t now_us, FrameSink& sink) {
    dictionary_.set_time(now_us);
    if (f.extended || !drivers::valid_frame(f)) return;
    if (f.id == kCobNmt) {
      on_nmt(f, now_us, sink);
      return;
    }
    if (nmt_.state() == NmtState::stopped || reset_node_requested_) return;
    if (f.id == (comm_.sync_cob_id & 0x7FFU) && !f.rtr && f.len <= 1U) {
      if (nmt_.pdo_allowed()) on_sync(now_us, sink);
      return;
    }
    if (f.id == kCobSdoRxBase + config_.node_id) {
      sdo_.on_frame(f, now_us, sink);
      return;
    }
    if (!nmt_.pdo_allowed()) return;
    const RpdoReception r = comm_.pdo.on_frame(f);
    if (r.length_error) {
      comm_.emcy.pdo_length_error();
      comm_.emcy.poll(sink);
    } else if (r.number != 0U && r.apply_now) {
      apply_rpdo(r.number);
    }
  }

  void poll(std::uint32_t now_us, FrameSink& sink) {
    dictionary_.set_time(now_us);
    (void)dictionary_.refresh_telemetry();
    if (bootup_pending_) {
      if (!sink.send(boot_up_frame(config_.node_id))) return;
      bootup_pending_ = false;
    }
    comm_.heartbeat.poll(now_us, nmt_.state(), sink);
    if (nmt_.state() == NmtState::stopped || reset_node_requested_) return;
    const auto& t = dictionary_.telemetry();
    if (dictionary_.have_telemetry()) (void)comm_.emcy.update_fault(t.fault, t.id_error);
    comm_.emcy.poll(sink);
    sdo_.poll(now_us, sink);
    if (nmt_.pdo_allowed()) {
      const std::uint8_t sent = comm_.pdo.poll(now_us, dictionary_.telemetry_values(), sink);
      if ((sent & 0x01U) != 0U) dictionary_.clear_reference_accepted();
    }
  }

  /// The controller's error counters (service() passes them): a new bus-off
  /// or receive overrun since the last call is reported by EMCY.
  void on_can_status(const drivers::CanErrorCounters& c) {
    drivers::CanErrorCounters& last = comm_.can_counters;
    if (comm_.have_can_counters) {
      if (c.bus_off_events != last.bus_off_events) comm_.emcy.communication_event(emcy::kRecoveredFromBusOff);
      if (c.rx_overruns != last.rx_overruns) comm_.emcy.communication_event(emcy::kCanOverrun);
    }
    last = c;  // 0x2204 reads them
    comm_.have_can_counters = true;
  }

  /// Drains the interface's receive queue into the node, reports the error
  /// counters, then polls. Returns the frames handled.
  std::size_t service(drivers::CanInterface& can, std::uint32_t now_us) {
    CanInterfaceSink sink(can);
    drivers::CanFrame f{};
    std::size_t n = 0;
    while (can.receive(f)) {
      on_frame(f, now_us, sink);
      ++n;
    }
    on_can_status(can.error_counters());
    poll(now_us, sink);
    return n;
  }

  [[nodiscard]] NmtState state() const { return nmt_.state(); }
  /// NMT reset node was received: the board restarts the application (the
  /// node serves nothing but the heartbeat until then).
  [[nodiscard]] bool reset_node_requested() const { return reset_node_requested_; }

  [[nodiscard]] Dictionary& dictionary() { return dictionary_; }
  [[nodiscard]] const CommunicationObjects& communication() const { return comm_; }
  [[nodiscard]] const Sdo& sdo_server() const { return sdo_; }
  [[nodiscard]] const CanopenNodeConfig& config() const { return config_; }

 private:
  void on_nmt(const drivers::CanFrame& f, std::uint32_t now_us, FrameSink& sink) {
    const NmtState before = nmt_.state();
    const NmtEvent e = nmt_.on_frame(f);
    if (e == NmtEvent::none) return;
    if (before == NmtState::operational && nmt_.state() != NmtState::operational) stop_driving();
    switch (e) {
      case NmtEvent::state_changed:
        if (nmt_.state() == NmtState::operational) comm_.pdo.start(now_us);
        break;
      case NmtEvent::reset_communication:
        reset_communication(now_us, sink);
        break;
      case NmtEvent::reset_node:
        reset_node_requested_ = true;
        sdo_.reset();
        break;
      case NmtEvent::none:
        break;
    }
  }

  // Leaving operational is like losing the master: outputs off.
  void stop_driving() {
    const firmware::Mode m = app_.mode();
    if (m == firmware::Mode::run || m == firmware::Mode::identify)
      (void)dictionary_.submit(firmware::Command::set_mode(firmware::Mode::idle));
  }

  void reset_communication(std::uint32_t now_us, FrameSink& sink) {
    comm_.reset(config_, now_us);
    sdo_.reset();
    bootup_pending_ = !sink.send(boot_up_frame(config_.node_id));
  }

  void on_sync(std::uint32_t now_us, FrameSink& sink) {
    (void)dictionary_.refresh_telemetry();
    std::uint8_t sent = 0;
    const std::uint8_t apply = comm_.pdo.on_sync(now_us, dictionary_.telemetry_values(), sink, &sent);
    if ((sent & 0x01U) != 0U) dictionary_.clear_reference_accepted();
    for (std::uint8_t k = 0; k < pdo::kRpdoCount; ++k) {
      if ((apply & (1U << k)) != 0U) apply_rpdo(static_cast<std::uint8_t>(k + 1U));
    }
  }

  void apply_rpdo(std::uint8_t number) {
    const std::span<const std::uint8_t, 8> d = comm_.pdo.rpdo_data(number);
    if (number == 1U) {
      (void)dictionary_.submit_reference(d.template first<6>());
    } else if (number == 2U) {
      (void)dictionary_.submit_command_byte(d[0]);
    }
  }

  CanopenNodeConfig config_;
  App& app_;
  NmtSlave nmt_;
  CommunicationObjects comm_;
  Dictionary dictionary_;
  Sdo sdo_;
  bool bootup_pending_ = false;
  bool reset_node_requested_ = false;
};

/// The same as a free function: service(node, can, now_us).
template <class Node>
std::size_t service(Node& node, drivers::CanInterface& can, std::uint32_t now_us) {
  return node.service(can, now_us);
}

}  // namespace phalanx::canopen
