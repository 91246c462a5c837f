#pragma once
// The board-agnostic finger application: fixed-rate loop, modes, commands,
// safety, parameters, identification. A board instantiates
// FingerApp<Scalar, Io> with its Io (firmware/app/io.hpp) and calls
//
//   on_sample()   from the top-priority loop interrupt: reads the sensors
//                 into a three-slot buffer, nothing else (ISR context);
//   on_control()  from a lower-priority interrupt after each sample (PendSV
//                 on the finger board; directly after on_sample() on the
//                 host): the cycle below;
//   submit(), parameters(), read_telemetry()  from thread mode / the CAN
//                 handler (one context: the command side).
//
// One control cycle (on_control):
//   1. the newest sample (if none was ever taken: nothing, outputs stay off);
//   2. the parameter set, acquired at the cycle boundary (a set committed
//      meanwhile is taken here as a whole, never half); a new set is applied
//      (controller, safety, identification configured) before anything uses it;
//   3. the commands in the mailbox, each re-checked against the state of
//      this cycle and executed in order (mode changes, reference, heartbeat,
//      clear fault);
//   4. the safety checks (safety.hpp) -> fault (latched, with a reason);
//   5. the mode's step: boot / idle / fault: the safe state (outputs off);
//      run: the reference between stream samples (reference_stream.hpp),
//      rate-limited to limits.velocity_max (reference_rate_limiter.hpp: a
//      step command is approached along a ramp, see "Reference shaping"
//      below), then controller.step(reference, sample) -> duties; identify:
//      identification step -> duties;
//   6. the telemetry snapshot.
// Bounded, allocation-free; the only non-constant-time part is step 2 when a
// new set arrives (FingerController::configure copies the controller: about
// its size in stack).
//
// Reference shaping (issue 9, large moves): a set_reference that is a
// single command (not a stream sample, or the first of one) would reach the
// controller as a step, and a step kicks the FRS observers by K w2 2 d theta
// (reference_rate_limiter.hpp): in Q16 steps above about 14 deg clip. So
// every run reference passes a slew-rate limiter at limits.velocity_max, the
// speed the joint may have anyway (a command asking for more is refused and
// the safety monitor trips at velocity_tolerance x it): a step becomes a
// ramp at velocity_max with that velocity as feed-forward; a stream (already
// never faster: reference_stream.hpp) and a trajectory within the limit pass
// through unchanged. The limiter starts where run starts (the held pose).
// It is outside FingerController::step (the controller's M4 budget), and the
// safety monitor still checks the measured velocity: shaping the reference
// does not replace supervising the joint (a push or a fault can still drive
// it too fast; tests/firmware/test_app_safety.cpp).
// The margin: the finger lags the ramp's start and catches up a little
// faster than the ramp (measured on the default thumb, host simulation: 18 %
// over velocity_max at 1 rad/s, 13 % at 2 rad/s; at 6.3 rad/s the drive
// cannot reach it). At 0.5 rad/s, where stiction dominates, it is 26 %, more
// than the default velocity_tolerance (1.25): such a low velocity_max needs a
// larger tolerance (an acceleration limit in the shaper would remove the
// overshoot; not done).
//
// Commands: submit() checks the command against the mode the loop last
// published and the last committed parameter set, and queues it if it
// passes (the return value is that check). At the cycle boundary the loop
// checks it again against the state of that cycle (a fault may have
// happened in between); a command refused there is counted in
// Status::late_refusals with its reason in Status::last_late_refusal.
// The transition table and all reason codes: commands.hpp.
#include <atomic>
#include <cstdint>

#include "control/finger/finger_controller.hpp"
#include "control/kinematics/finger_kinematics.hpp"
#include "control/trajectory/reference_rate_limiter.hpp"
#include "firmware/app/commands.hpp"
#include "firmware/app/finger_params.hpp"
#include "firmware/app/io.hpp"
#include "firmware/app/reference_stream.hpp"
#include "firmware/app/safety.hpp"
#include "firmware/app/sample_buffer.hpp"
#include "firmware/app/spsc_queue.hpp"
#include "firmware/identify/identification.hpp"
#include "firmware/params/active_parameters.hpp"

namespace phalanx::firmware {

inline constexpr std::size_t kMailboxCapacity = 8;

/// What the loop reports every cycle (the seam for telemetry: the CAN
/// server packs it into TPDOs, the host simulation prints it).
template <typename Scalar>
struct Telemetry {
  std::uint32_t cycle = 0;    // control steps since start
  std::uint32_t time_us = 0;  // Io::now_us() at the step
  Mode mode = Mode::boot;
  FaultReason fault = FaultReason::none;
  IdPhase id_phase = IdPhase::inactive;
  bool outputs_enabled = false;
  control::FingerMeasurement<Scalar> m;
  control::Vec3<Scalar> temperature = control::Vec3<Scalar>::Zero();
  control::Vec3<Scalar> theta_ref = control::Vec3<Scalar>::Zero();  // run: joint reference
  control::Vec3<Scalar> duty = control::Vec3<Scalar>::Zero();       // written this cycle (0 when off)
  IdError id_error = IdError::none;  // with fault == identification_failed: why (CAN EMCY byte 4)
  std::uint32_t params_applied = 0;  // Status::params_applied (CAN 0x2100 sub 10)
  // Identification progress (CAN 0x2104): the run (0..7, 8 = inertia
  // segment), the samples logged so far, the sequence's own error (also
  // "aborted" after an abort into idle, which raises no fault).
  std::uint8_t id_motor = 0;
  std::uint8_t id_run = 0;
  std::uint16_t id_samples = 0;
  IdError id_result = IdError::none;
};

/// Loop-side bookkeeping (read it from the control context, or take a
/// Telemetry snapshot from elsewhere).
struct Status {
  std::uint32_t cycles = 0;
  std::uint32_t samples_missed = 0;  // sampling ran more than once between two control steps
  std::uint32_t stale_samples = 0;   // control step without a new sample
  std::uint32_t params_applied = 0;  // parameter sets applied (the boot set included)
  std::uint32_t commands_executed = 0;
  std::uint32_t late_refusals = 0;
  CommandError last_late_refusal = CommandError::ok;
  FaultReason fault = FaultReason::none;
  std::uint32_t fault_cycle = 0;     // cycle in which the fault was raised
  IdError id_error = IdError::none;  // why identification failed (with identification_failed)
};

template <typename Scalar, class Io>
requires FingerIo<Io, Scalar>
class FingerApp {
 public:
  using Vec3 = control::Vec3<Scalar>;
  using Params = FirmwareParams;
  using IdentificationT = Identification<Scalar, kIdLogCapacity>;

  explicit FingerApp(Io& io, const FirmwareParams& initial = FirmwareParams{}) : io_(io), handover_(initial) {}
  FingerApp(const FingerApp&) = delete;
  FingerApp& operator=(const FingerApp&) = delete;

  // ---- loop side -------------------------------------------------------------

  /// Top-priority interrupt: sample the sensors, nothing else.
  void on_sample() { samples_.write(io_.sample()); }

  /// Lower priority: one control cycle (see the top of this file).
  void on_control() {
    std::uint32_t count = 0;
    if (!samples_.read(sample_, count)) {
      safe_state();
      return;
    }
    if (count == last_sample_count_) ++status_.stale_samples;
    if (count - last_sample_count_ > 1U && status_.cycles > 0U)
      status_.samples_missed += count - last_sample_count_ - 1U;
    last_sample_count_ = count;
    ++status_.cycles;

    // 2. parameters at the cycle boundary
    const FirmwareParams& p = handover_.acquire_at_cycle_boundary();
    if (handover_.changed_at_last_acquire() || !configured_) apply(p);

    // 3. commands
    if (mode_ != Mode::boot) {
      Command c;
      while (mailbox_.pop(c)) execute(c);
    }

    // 4. safety
    if (mode_ == Mode::boot) {
      enter(Mode::idle);
    } else if (mode_ != Mode::fault) {
      const bool driving = mode_ == Mode::run || mode_ == Mode::identify;
      const FaultReason r = safety_.check(sample_, last_duty_, driving);
      if (r != FaultReason::none) raise(r);
    }

    // 5. the mode's step
    Vec3 duty = Vec3::Zero();
    bool drive = false;
    switch (mode_) {
      case Mode::run: {
        // Between the references of a stream (reference_stream.hpp), then no
        // faster than limits.velocity_max (see "Reference shaping").
        reference_ = limiter_.update(stream_.step());
        const control::FingerCommand<Scalar> cmd = controller_.step(reference_, sample_.m);
        duty = cmd.pwm;
        drive = true;
        break;
      }
      case Mode::identify:
        identification_.observe_temperatures(sample_.temperature);
        duty = identification_.step(sample_.m);
        if (identification_.finished()) {
          enter(Mode::idle);
        } else if (identification_.failed()) {
          status_.id_error = identification_.error();
          raise(FaultReason::identification_failed);
        } else {
          drive = true;
        }
        break;
      case Mode::boot:
      case Mode::idle:
      case Mode::fault:
        break;
    }
    if (drive) {
      io_.write_pwm(duty);
      last_duty_ = duty;
    } else {
      safe_state();
      duty = Vec3::Zero();
    }
    outputs_enabled_ = drive;

    // 6. telemetry
    publish_telemetry(duty);
  }

  // ---- command side ----------------------------------------------------------

  /// Checks a command and queues it for the next cycle boundary. On a refusal
  /// nothing is queued and nothing changes.
  CommandResult submit(const Command& c) {
    const Mode m = static_cast<Mode>(published_mode_.load(std::memory_order_acquire));
    const CommandError e = check(c, m, handover_.last_committed().controller.limits);
    if (e != CommandError::ok) return {e};
    if (!mailbox_.push(c)) return {CommandError::mailbox_full};
    return {};
  }

  /// The parameter hand-over: staging(), commit(), publish() from the
  /// command side; the loop takes a committed set at its next cycle boundary.
  [[nodiscard]] ParameterHandover<FirmwareParams>& parameters() { return handover_; }

  /// A consistent telemetry snapshot (any context but the loop's own
  /// interrupts). False if the loop was writing it; try again.
  bool read_telemetry(Telemetry<Scalar>& out) const {
    const std::uint32_t s1 = telemetry_seq_.load(std::memory_order_acquire);
    if ((s1 & 1U) != 0U) return false;
    out = telemetry_;
    std::atomic_thread_fence(std::memory_order_acquire);
    return telemetry_seq_.load(std::memory_order_relaxed) == s1;
  }

  /// The mode the loop last published (any context).
  [[nodiscard]] Mode mode() const { return static_cast<Mode>(published_mode_.load(std::memory_order_acquire)); }

  // ---- loop-context accessors (tests, the host simulation) --------------------
  [[nodiscard]] const Status& status() const { return status_; }
  [[nodiscard]] FaultReason fault() const { return status_.fault; }
  [[nodiscard]] const Telemetry<Scalar>& telemetry() const { return telemetry_; }
  [[nodiscard]] const IdentificationT& identification() const { return identification_; }
  [[nodiscard]] const typename IdentificationT::Log& identification_log() const { return identification_.log(); }
  [[nodiscard]] const SafetyMonitor<Scalar>& safety() const { return safety_; }
  [[nodiscard]] const FirmwareParams& active_parameters() const { return handover_.active(); }
  [[nodiscard]] bool outputs_enabled() const { return outputs_enabled_; }
  [[nodiscard]] const control::FingerReference<Scalar>& reference() const { return reference_; }
  [[nodiscard]] const control::FingerController<Scalar>& controller() const { return controller_; }
  [[nodiscard]] std::uint32_t period_us() const { return period_us_; }

 private:
  // The checks shared by submit() and the cycle boundary.
  static CommandError check(const Command& c, Mode m, const control::JointLimitsConfig& lim) {
    switch (c.kind) {
      case CommandKind::set_mode: {
        if (static_cast<std::uint8_t>(c.mode) >= kModeCount) return CommandError::unknown_mode;
        if (c.mode == Mode::boot || c.mode == Mode::fault) return CommandError::mode_not_commandable;
        if (m == Mode::boot) return CommandError::not_ready;
        if (m == Mode::fault) return CommandError::fault_latched;
        if (c.mode == Mode::identify && c.motor > 2U) return CommandError::bad_motor;
        if (!transition_allowed(m, c.mode)) return CommandError::transition_not_allowed;
        return CommandError::ok;
      }
      case CommandKind::set_reference: {
        if (m == Mode::fault) return CommandError::fault_latched;
        if (m != Mode::run) return CommandError::wrong_mode;
        const float lo[3] = {lim.dist_min, lim.abd_min, lim.flex_min};
        const float hi[3] = {lim.dist_max, lim.abd_max, lim.flex_max};
        for (int i = 0; i < 3; ++i) {
          if (!finite(c.theta[i]) || !finite(c.theta_dot[i])) return CommandError::reference_not_finite;
        }
        for (int i = 0; i < 3; ++i) {
          if (!(lo[i] <= c.theta[i] && c.theta[i] <= hi[i])) return CommandError::reference_out_of_range;
        }
        for (int i = 0; i < 3; ++i) {
          if (!(math::abs(c.theta_dot[i]) <= lim.velocity_max)) return CommandError::reference_velocity_out_of_range;
        }
        return CommandError::ok;
      }
      case CommandKind::heartbeat:
        return CommandError::ok;
      case CommandKind::clear_fault:
        return m == Mode::fault ? CommandError::ok : CommandError::not_faulted;
    }
    return CommandError::unknown_command;
  }

  static constexpr bool transition_allowed(Mode from, Mode to) {
    switch (from) {
      case Mode::idle:
        return to == Mode::idle || to == Mode::run || to == Mode::identify;
      case Mode::run:
        return to == Mode::idle || to == Mode::run;
      case Mode::identify:
        return to == Mode::idle;
      case Mode::boot:
      case Mode::fault:
        return false;
    }
    return false;
  }

  static bool finite(float x) { return x == x && x - x == 0.0F; }  // false for NaN and +-inf

  void execute(const Command& c) {
    const CommandError e = check(c, mode_, handover_.active().controller.limits);
    if (e != CommandError::ok) {
      ++status_.late_refusals;
      status_.last_late_refusal = e;
      return;
    }
    ++status_.commands_executed;
    safety_.heartbeat();
    switch (c.kind) {
      case CommandKind::set_mode:
        if (c.mode != mode_) {
          if (c.mode == Mode::identify) {
            motor_ = c.motor;
            guided_ = c.guided;
          }
          enter(c.mode);
        }
        break;
      case CommandKind::set_reference:
        stream_.on_reference(Vec3(Scalar(c.theta[0]), Scalar(c.theta[1]), Scalar(c.theta[2])),
                             Vec3(Scalar(c.theta_dot[0]), Scalar(c.theta_dot[1]), Scalar(c.theta_dot[2])),
                             status_.cycles);
        break;
      case CommandKind::heartbeat:
        break;
      case CommandKind::clear_fault:
        status_.fault = FaultReason::none;
        status_.id_error = IdError::none;
        enter(Mode::idle);
        break;
    }
  }

  void enter(Mode next) {
    if (mode_ == Mode::identify && next != Mode::identify) identification_.abort();
    switch (next) {
      case Mode::run: {
        controller_.reset(sample_.m);
        // Bumpless: hold where the finger is (inside the joint range).
        reference_ = control::FingerReference<Scalar>{};
        reference_.theta = limits_.clamp_reference(control::motor_to_joint(sample_.m.q));
        stream_.reset(reference_.theta);
        limiter_.reset(reference_.theta);
        break;
      }
      case Mode::identify:
        identification_.start(motor_, sample_.m, guided_);
        break;
      case Mode::boot:
      case Mode::idle:
      case Mode::fault:
        break;
    }
    safety_.reset();
    mode_ = next;
    published_mode_.store(static_cast<std::uint8_t>(next), std::memory_order_release);
  }

  void raise(FaultReason r) {
    status_.fault = r;
    status_.fault_cycle = status_.cycles;
    enter(Mode::fault);
  }

  void safe_state() {
    io_.disable_outputs();
    last_duty_ = Vec3::Zero();
    outputs_enabled_ = false;
  }

  // Applies a parameter set; all or nothing (every part is configured into
  // a copy first).
  void apply(const FirmwareParams& p) {
    const float period = 1.0F / p.loop.rate_hz;
    control::FingerController<Scalar> ctrl;
    SafetyMonitor<Scalar> safety;
    control::JointLimits<Scalar> limits;
    control::ReferenceRateLimiter<Scalar> limiter;
    control::ReferenceRateLimiterConfig lc;
    lc.velocity_max = p.controller.limits.velocity_max;
    lc.sample_period = period;
    bool ok = ctrl.configure(p.controller).ok() &&
              safety.configure(p.safety, p.controller.limits, p.controller.actuator, period).ok() &&
              limits.configure(p.controller.limits).ok() && limiter.configure(lc).ok();
    if (ok) ok = identification_config_ok(p);
    if (!ok) {
      configured_ = true;
      raise(FaultReason::parameter_apply_failed);
      return;
    }
    controller_ = ctrl;
    safety_ = safety;
    limits_ = limits;
    limiter.reset(limiter_.position());  // a running ramp continues from where it is, at the new limit
    limiter_ = limiter;
    (void)identification_.configure(p.identify, p.controller.actuator, p.controller.limits, period);
    // A stream pauses at most the command timeout in run (reference_stream.hpp).
    stream_.configure(static_cast<std::uint32_t>(p.safety.heartbeat_timeout * p.loop.rate_hz + 0.5F), p.loop.rate_hz,
                      p.controller.limits.velocity_max);
    const std::uint32_t us = p.loop.period_us();
    if (us != period_us_) {
      period_us_ = us;
      io_.set_loop_period_us(us);
    }
    configured_ = true;
    ++status_.params_applied;
    // A running controller continues from the present state with the new
    // coefficients; an identification in progress is not restarted (its
    // new configuration applies from this cycle).
    if (mode_ == Mode::run) controller_.reset(sample_.m);
  }

  // The live Identification keeps its log across a parameter change, so it
  // is not configured into a copy (4 KiB); its configure() can only fail on
  // what this checks.
  static bool identification_config_ok(const FirmwareParams& p) {
    return p.identify.validate().ok() &&
           static_cast<std::size_t>(p.identify.samples_per_run) * kIdRuns <= kIdLogCapacity;
  }

  void publish_telemetry(const Vec3& duty) {
    const std::uint32_t s = telemetry_seq_.load(std::memory_order_relaxed);
    telemetry_seq_.store(s + 1U, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    telemetry_.cycle = status_.cycles;
    telemetry_.time_us = io_.now_us();
    telemetry_.mode = mode_;
    telemetry_.fault = status_.fault;
    telemetry_.id_phase = identification_.phase();
    telemetry_.outputs_enabled = outputs_enabled_;
    telemetry_.m = sample_.m;
    telemetry_.temperature = sample_.temperature;
    telemetry_.theta_ref = reference_.theta;
    telemetry_.duty = duty;
    telemetry_.id_error = status_.id_error;
    telemetry_.params_applied = status_.params_applied;
    telemetry_.id_motor = identification_.motor();
    telemetry_.id_run = static_cast<std::uint8_t>(identification_.run());
    telemetry_.id_samples = static_cast<std::uint16_t>(identification_.log().size());
    telemetry_.id_result = identification_.error();
    telemetry_seq_.store(s + 2U, std::memory_order_release);
  }

  Io& io_;
  ParameterHandover<FirmwareParams> handover_;
  SampleBuffer<RawSensors<Scalar>> samples_;
  SpscQueue<Command, kMailboxCapacity> mailbox_;
  std::atomic<std::uint8_t> published_mode_{static_cast<std::uint8_t>(Mode::boot)};
  std::atomic<std::uint32_t> telemetry_seq_{0};

  // loop context only
  Mode mode_ = Mode::boot;
  bool configured_ = false;
  bool outputs_enabled_ = false;
  std::uint8_t motor_ = 0;
  bool guided_ = false;  // the identification's workspace is found by a person
  std::uint32_t last_sample_count_ = 0;
  std::uint32_t period_us_ = 0;
  RawSensors<Scalar> sample_{};
  Vec3 last_duty_ = Vec3::Zero();
  control::FingerReference<Scalar> reference_{};
  ReferenceStream<Scalar> stream_;
  control::ReferenceRateLimiter<Scalar> limiter_;
  control::FingerController<Scalar> controller_;
  control::JointLimits<Scalar> limits_;
  SafetyMonitor<Scalar> safety_;
  IdentificationT identification_;
  Status status_{};
  Telemetry<Scalar> telemetry_{};
};

}  // namespace phalanx::firmware
