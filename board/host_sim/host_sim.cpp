#include "board/host_sim/host_sim.hpp"

#include <cstdio>
#include <thread>

namespace phalanx::board::host_sim {

firmware::SlotLayout host_sim_slot_layout(const HostSimOptions& o) {
  const std::size_t per_slot = o.flash_pages / 2;
  return firmware::SlotLayout{0, per_slot, per_slot};
}

template <typename Scalar>
BasicHostSim<Scalar>::BasicHostSim(const HostSimOptions& options)
    : options_(options),
      plant_(sim::make_plant(options.plant)),
      flash_(options.flash_page_size, options.flash_pages, options.flash_seed),
      store_(flash_, host_sim_slot_layout(options), firmware::kFirmwareParamsSchema) {
  plant_.reset(options_.start_theta);
  construct_app();
}

template <typename Scalar>
void BasicHostSim<Scalar>::construct_app() {
  app_.reset();
  io_.emplace(plant_, FirmwareParams{}.loop.period_us());
  app_ = std::make_unique<App>(*io_);
}

template <typename Scalar>
firmware::BootReport BasicHostSim<Scalar>::boot() {
  FirmwareParams p{};
  const firmware::BootReport report = store_.boot(p);
  io_->set_loop_period_us(p.loop.period_us());  // the board starts its timer with the stored rate
  app_->parameters().publish(p);
  wall_start_ = std::chrono::steady_clock::now();
  cycle();
  return report;
}

template <typename Scalar>
firmware::BootReport BasicHostSim<Scalar>::power_cycle() {
  flash_.reboot();
  plant_.reset(options_.start_theta);
  keepalive_count_ = 0;
  construct_app();
  return boot();
}

template <typename Scalar>
void BasicHostSim<Scalar>::cycle() {
  if (keepalive_ != 0U && keepalive_count_++ % keepalive_ == 0U) (void)app_->submit(Command::heartbeat());
  app_->on_sample();
  app_->on_control();
  io_->advance();
  if (sink_) sink_(app_->telemetry());
  if (options_.realtime) {
    std::this_thread::sleep_until(wall_start_ + std::chrono::microseconds(io_->time_us()));
  }
}

template <typename Scalar>
void BasicHostSim<Scalar>::run(std::uint64_t n) {
  for (std::uint64_t i = 0; i < n; ++i) cycle();
}

template <typename Scalar>
std::uint64_t BasicHostSim<Scalar>::run_until(const std::function<bool()>& pred, std::uint64_t max_cycles) {
  std::uint64_t i = 0;
  while (i < max_cycles && !pred()) {
    cycle();
    ++i;
  }
  return i;
}

template <typename Scalar>
firmware::ParamResult BasicHostSim<Scalar>::commit(const FirmwareParams& p) {
  app_->parameters().staging() = p;
  const firmware::ParamResult r = app_->parameters().commit();
  if (!r.ok()) app_->parameters().discard_staging();
  return r;
}

template <typename Scalar>
firmware::StoreResult BasicHostSim<Scalar>::store(const FirmwareParams& p) {
  firmware::StoreResult s = store_.store(p);
  if (s.ok()) (void)commit(p);
  return s;
}

namespace {
template <typename Scalar>
void put3(std::string& out, const char* key, const control::Vec3<Scalar>& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, " %s=%.5f,%.5f,%.5f", key, static_cast<double>(v(0)), static_cast<double>(v(1)),
                static_cast<double>(v(2)));
  out += buf;
}
}  // namespace

template <typename Scalar>
std::string format_telemetry(const firmware::Telemetry<Scalar>& t) {
  char head[160];
  std::snprintf(head, sizeof head, "t=%.4f mode=%.*s fault=%.*s id=%s out=%d", static_cast<double>(t.time_us) * 1.0e-6,
                static_cast<int>(to_string(t.mode).size()), to_string(t.mode).data(),
                static_cast<int>(to_string(t.fault).size()), to_string(t.fault).data(), to_string(t.id_phase),
                t.outputs_enabled ? 1 : 0);
  std::string out = head;
  put3(out, "q", t.m.q);
  put3(out, "qdot", t.m.qdot);
  put3(out, "tau", t.m.tau_joint);
  put3(out, "temp", t.temperature);
  put3(out, "ref", t.theta_ref);
  put3(out, "duty", t.duty);
  return out;
}

template class BasicHostSim<float>;
template class BasicHostSim<fixed::Q16>;
template std::string format_telemetry<float>(const firmware::Telemetry<float>&);
template std::string format_telemetry<fixed::Q16>(const firmware::Telemetry<fixed::Q16>&);

}  // namespace phalanx::board::host_sim
