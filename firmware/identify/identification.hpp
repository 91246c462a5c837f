#pragma once
// The identification data collection of SPEC §2.2 (thesis §2.2.2, Appendix
// A), run by the finger firmware as a state machine, one motor at a time.
//
// For the selected motor j (the other two held by position PD at where they
// were when the sequence started):
//
//   settle            hold all three motors for settle_time
//   search_negative   drive j at -search_velocity (velocity-level PD, duty
//                     limited to search_pwm_max) until it stalls against its
//                     stop: |v| < stall_velocity for stall_time after having
//                     moved for stall_time -> q_min. (Replaces the thesis's
//                     person pushing the motor; re-found on every run, so
//                     sensor drift does not matter.)
//   search_positive   the same upwards -> q_max
//   (compute)         usable workspace [lo, hi] = [q_min + margin, q_max - margin];
//                     v100 = min((hi - lo) / window_time, velocity_cap, limits.velocity_max)
//   8 runs            levels 25/50/75/100 % of v100; run r = 2 level + d,
//                     d = 0: negative (starts at hi), d = 1: positive (starts at lo)
//     reposition      ramp to the run's start at search_velocity, hold settle_time
//     accelerate      velocity ramp 0 -> level in accel_time
//     steady          settle_time at the level
//     log             N = samples_per_run samples (velocity, duty of j), one
//                     every log_decimation cycles: the same N for every run
//     decelerate      ramp back to 0 in accel_time
//   done              all motors held; the application goes to idle
//
// The velocity-level PD of motor j:
//   q_ramp += v_ref ts, clamped to q +- max_ramp_error
//   tau = velocity_kp (q_ramp - q) + velocity_kd (v_ref - v),  duty = tau / kt
// i.e. a PD on the velocity error whose "P" part acts on its integral: the
// velocity follows v_ref without a steady-state error despite friction, and
// a stall pushes with at most velocity_kp max_ramp_error.
//
// Failures (phase failed, error() says why): a limit not found (or a run's
// start not reached) within search_timeout, an empty usable workspace, a run
// that reaches the far end of the workspace before its N samples are in.
//
// The log is a fixed RAM buffer of Capacity samples (int16 velocity and
// duty); its host side (the fit, the transfer over CAN) reads it through
// log(). Everything here is bounded per step and allocation-free.
#include <array>
#include <cstddef>
#include <cstdint>

#include "control/finger/finger_controller_config.hpp"
#include "control/finger/finger_types.hpp"
#include "control/scalar/math.hpp"
#include "firmware/identify/identification_config.hpp"

namespace phalanx::firmware {

enum class IdPhase : std::uint8_t {
  inactive = 0,
  settle,
  search_negative,
  search_positive,
  reposition,
  accelerate,
  steady,
  log,
  decelerate,
  done,
  failed,
};

[[nodiscard]] constexpr const char* to_string(IdPhase p) {
  switch (p) {
    case IdPhase::inactive:
      return "inactive";
    case IdPhase::settle:
      return "settle";
    case IdPhase::search_negative:
      return "search_negative";
    case IdPhase::search_positive:
      return "search_positive";
    case IdPhase::reposition:
      return "reposition";
    case IdPhase::accelerate:
      return "accelerate";
    case IdPhase::steady:
      return "steady";
    case IdPhase::log:
      return "log";
    case IdPhase::decelerate:
      return "decelerate";
    case IdPhase::done:
      return "done";
    case IdPhase::failed:
      return "failed";
  }
  return "?";
}

enum class IdError : std::uint8_t {
  none = 0,
  limit_not_found,      // no stall (or the run's start not reached) within search_timeout
  workspace_too_small,  // q_max - q_min <= 2 margin
  run_overran,          // a run reached the far end before its N samples
  aborted,              // abort() (mode change, fault)
};

[[nodiscard]] constexpr const char* to_string(IdError e) {
  switch (e) {
    case IdError::none:
      return "none";
    case IdError::limit_not_found:
      return "limit_not_found";
    case IdError::workspace_too_small:
      return "workspace_too_small";
    case IdError::run_overran:
      return "run_overran";
    case IdError::aborted:
      return "aborted";
  }
  return "?";
}

/// One logged sample: velocity and duty of the selected motor, quantised.
struct IdSample {
  std::int16_t velocity;  // kVelocityLsb rad/s
  std::int16_t duty;      // kDutyLsb
};

inline constexpr float kIdVelocityLsb = 1.0F / 1024.0F;  // rad/s (range +-32 rad/s)
inline constexpr float kIdDutyLsb = 1.0F / 32767.0F;     // normalised duty

/// The fixed RAM log and what the host side needs to interpret it.
template <std::size_t Capacity = kIdLogCapacity>
class IdentificationLog {
 public:
  static constexpr std::size_t kCapacity = Capacity;

  void clear() {
    size_ = 0;
    run_size_.fill(0);
    run_velocity_.fill(0.0F);
    motor_ = 0;
    q_min_ = q_max_ = v100_ = 0.0F;
    sample_period_ = 0.0F;
    samples_per_run_ = 0;
  }

  // --- read access (host side: fit, transfer) ------------------------------
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] static constexpr std::size_t capacity() { return Capacity; }
  [[nodiscard]] const IdSample& raw(std::size_t i) const { return samples_[i]; }
  [[nodiscard]] float velocity(std::size_t i) const {
    return static_cast<float>(samples_[i].velocity) * kIdVelocityLsb;
  }
  [[nodiscard]] float duty(std::size_t i) const { return static_cast<float>(samples_[i].duty) * kIdDutyLsb; }
  /// Run r (0..7) = 2 level + direction (0 negative, 1 positive) occupies
  /// samples [r N, r N + run_size(r)).
  [[nodiscard]] std::size_t run_begin(std::size_t r) const { return r * samples_per_run_; }
  [[nodiscard]] std::size_t run_size(std::size_t r) const { return run_size_[r]; }
  /// Commanded (signed) velocity of run r, rad/s.
  [[nodiscard]] float run_velocity(std::size_t r) const { return run_velocity_[r]; }
  [[nodiscard]] std::uint8_t motor() const { return motor_; }
  [[nodiscard]] float q_min() const { return q_min_; }  // rad, the stops found
  [[nodiscard]] float q_max() const { return q_max_; }
  [[nodiscard]] float v100() const { return v100_; }                    // rad/s, the 100 % level
  [[nodiscard]] float sample_period() const { return sample_period_; }  // s between logged samples
  [[nodiscard]] std::size_t samples_per_run() const { return samples_per_run_; }

  // --- write access (the state machine) ------------------------------------
  void begin(std::uint8_t motor, std::size_t n, float sample_period) {
    clear();
    motor_ = motor;
    samples_per_run_ = n;
    sample_period_ = sample_period;
  }
  void set_limits(float q_min, float q_max, float v100) {
    q_min_ = q_min;
    q_max_ = q_max;
    v100_ = v100;
  }
  void set_run_velocity(std::size_t r, float v) { run_velocity_[r] = v; }
  bool push(std::size_t r, float velocity, float duty) {
    const std::size_t at = r * samples_per_run_ + run_size_[r];
    if (at >= Capacity || run_size_[r] >= samples_per_run_) return false;
    samples_[at] = IdSample{quantise(velocity, kIdVelocityLsb), quantise(duty, kIdDutyLsb)};
    ++run_size_[r];
    if (at + 1U > size_) size_ = at + 1U;
    return true;
  }

 private:
  static std::int16_t quantise(float x, float lsb) {
    float s = x / lsb;
    s = s > 32767.0F ? 32767.0F : (s < -32767.0F ? -32767.0F : s);
    return static_cast<std::int16_t>(s < 0.0F ? s - 0.5F : s + 0.5F);
  }

  std::array<IdSample, Capacity> samples_{};
  std::size_t size_ = 0;
  std::array<std::uint16_t, kIdRuns> run_size_{};
  std::array<float, kIdRuns> run_velocity_{};
  std::uint8_t motor_ = 0;
  float q_min_ = 0.0F, q_max_ = 0.0F, v100_ = 0.0F, sample_period_ = 0.0F;
  std::size_t samples_per_run_ = 0;
};

template <typename T, std::size_t Capacity = kIdLogCapacity>
class Identification {
 public:
  using Vec3 = control::Vec3<T>;
  using Log = IdentificationLog<Capacity>;
  static_assert(Capacity >= kIdRuns, "the log must hold at least one sample per run");

  /// Not real-time. On failure nothing changes.
  control::Validation configure(const IdentificationConfig& c, const control::ActuatorConfig& act,
                                const control::JointLimitsConfig& lim, float period_s) {
    if (const auto v = c.validate(); !v.ok()) return v;
    if (static_cast<std::size_t>(c.samples_per_run) * kIdRuns > Capacity) {
      return control::Validation::fail("samples_per_run", "8 runs of N samples exceed the log capacity");
    }
    Params p;
    p.ts = T(period_s);
    p.search_v = T(c.search_velocity);
    p.search_duty = T(c.search_pwm_max);
    p.stall_v = T(c.stall_velocity);
    p.margin = T(c.margin);
    p.inv_window = T(1.0F / c.window_time);
    p.v_cap = T(math::min(c.velocity_cap, lim.velocity_max));
    p.duty_max = T(math::min(c.pwm_max, act.pwm_max));
    p.kp = T(c.velocity_kp);
    p.kd = T(c.velocity_kd);
    p.max_err = T(c.max_ramp_error);
    p.hold_kp = T(c.hold_kp);
    p.hold_kd = T(c.hold_kd);
    p.inv_kt = T(1.0F / act.kt);
    p.search_cycles = cycles(c.search_timeout, period_s);
    p.stall_cycles = cycles(c.stall_time, period_s);
    p.accel_cycles = cycles(c.accel_time, period_s);
    p.settle_cycles = cycles(c.settle_time, period_s);
    p.n = static_cast<std::uint32_t>(c.samples_per_run);
    p.decimation = static_cast<std::uint32_t>(c.log_decimation);
    p.period_s = period_s;
    p_ = p;
    return control::Validation::pass();
  }

  /// Starts the sequence for motor (0..2) from the present state.
  void start(std::uint8_t motor, const control::FingerMeasurement<T>& m) {
    motor_ = motor;
    hold_ = m.q;
    q_ramp_ = m.q(motor_);
    v_ref_ = T(0);
    error_ = IdError::none;
    log_.begin(motor, p_.n, p_.period_s * static_cast<float>(p_.decimation));
    enter(IdPhase::settle);
  }

  void abort() {
    if (active()) fail(IdError::aborted);
  }

  /// One control cycle: the duties for all three motors.
  [[nodiscard]] Vec3 step(const control::FingerMeasurement<T>& m) {
    const T q = m.q(motor_);
    const T v = m.qdot(motor_);
    ++t_;
    switch (phase_) {
      case IdPhase::settle:
        v_ref_ = T(0);
        if (t_ >= p_.settle_cycles) {
          q_ramp_ = q;
          enter(IdPhase::search_negative);
        }
        break;
      case IdPhase::search_negative:
      case IdPhase::search_positive: {
        const bool negative = phase_ == IdPhase::search_negative;
        v_ref_ = negative ? -p_.search_v : p_.search_v;
        stalled_ = (t_ > p_.stall_cycles && math::abs(v) < p_.stall_v) ? stalled_ + 1U : 0U;
        if (stalled_ >= p_.stall_cycles) {
          if (negative) {
            q_min_ = q;
            q_ramp_ = q;
            enter(IdPhase::search_positive);
          } else {
            q_max_ = q;
            if (!plan()) return hold_all(m);
            begin_run(0, q);
          }
        } else if (t_ >= p_.search_cycles) {
          fail(IdError::limit_not_found);
          return hold_all(m);
        }
        break;
      }
      case IdPhase::reposition: {
        const T target = start_of(run_);
        const T dist = target - q_ramp_;
        const T step_len = p_.search_v * p_.ts;
        if (math::abs(dist) <= step_len) {
          v_ref_ = T(0);
          q_ramp_ = target;
          // Settled at the start: settle_time with the motor itself within
          // a margin of it (a motor leaving a stop lags its ramp; stiction
          // leaves a static error of up to tau_s / velocity_kp).
          const bool there = math::abs(q - target) <= p_.margin;
          arrived_ = there ? arrived_ + 1U : 0U;
          if (arrived_ >= p_.settle_cycles) enter(IdPhase::accelerate);
        } else {
          v_ref_ = dist > T(0) ? p_.search_v : -p_.search_v;
        }
        if (t_ >= p_.search_cycles) {
          fail(IdError::limit_not_found);  // could not reach the run's start
          return hold_all(m);
        }
        break;
      }
      case IdPhase::accelerate:
        v_ref_ = v_ref_ + accel_step_;
        if (t_ >= p_.accel_cycles) {
          v_ref_ = level_v_;
          enter(IdPhase::steady);
        }
        if (!inside_run(q)) return overran(m);
        break;
      case IdPhase::steady:
        if (t_ >= p_.settle_cycles) enter(IdPhase::log);
        if (!inside_run(q)) return overran(m);
        break;
      case IdPhase::log:
        if (!inside_run(q)) return overran(m);
        break;
      case IdPhase::decelerate:
        v_ref_ = v_ref_ - accel_step_;
        if (t_ >= p_.accel_cycles) {
          v_ref_ = T(0);
          if (run_ + 1U < kIdRuns) {
            begin_run(run_ + 1U, q);
          } else {
            hold_(motor_) = q_ramp_;
            enter(IdPhase::done);
          }
        }
        break;
      case IdPhase::inactive:
      case IdPhase::done:
      case IdPhase::failed:
        return hold_all(m);
    }

    Vec3 duty = hold_all(m);
    duty(motor_) = velocity_pd(
        q, v, phase_ == IdPhase::search_negative || phase_ == IdPhase::search_positive ? p_.search_duty : p_.duty_max);
    if (phase_ == IdPhase::log) {
      if (decim_ == 0U) {
        (void)log_.push(run_, static_cast<float>(v), static_cast<float>(duty(motor_)));
        if (log_.run_size(run_) >= p_.n) enter(IdPhase::decelerate);
      }
      decim_ = decim_ + 1U >= p_.decimation ? 0U : decim_ + 1U;
    }
    return duty;
  }

  [[nodiscard]] IdPhase phase() const { return phase_; }
  [[nodiscard]] IdError error() const { return error_; }
  [[nodiscard]] bool active() const {
    return phase_ != IdPhase::inactive && phase_ != IdPhase::done && phase_ != IdPhase::failed;
  }
  [[nodiscard]] bool finished() const { return phase_ == IdPhase::done; }
  [[nodiscard]] bool failed() const { return phase_ == IdPhase::failed; }
  [[nodiscard]] std::uint8_t motor() const { return motor_; }
  [[nodiscard]] std::uint32_t run() const { return run_; }
  [[nodiscard]] const Log& log() const { return log_; }
  /// The velocity the selected motor is asked for this cycle (rad/s).
  [[nodiscard]] T velocity_reference() const { return v_ref_; }

 private:
  struct Params {
    T ts{}, search_v{}, search_duty{}, stall_v{}, margin{}, inv_window{}, v_cap{}, duty_max{};
    T kp{}, kd{}, max_err{}, hold_kp{}, hold_kd{}, inv_kt{};
    std::uint32_t search_cycles = 1, stall_cycles = 1, accel_cycles = 1, settle_cycles = 0;
    std::uint32_t n = 1, decimation = 1;
    float period_s = 1.0e-3F;
  };

  static std::uint32_t cycles(float seconds, float period_s) {
    const auto n = static_cast<std::uint32_t>(seconds / period_s + 0.5F);
    return n == 0U ? 1U : n;
  }

  void enter(IdPhase p) {
    phase_ = p;
    t_ = 0;
    stalled_ = 0;
    arrived_ = 0;
    decim_ = 0;
  }

  void fail(IdError e) {
    error_ = e;
    hold_(motor_) = q_ramp_;
    enter(IdPhase::failed);
  }

  /// Workspace and levels from the limits found. False (and failed) if empty.
  bool plan() {
    lo_ = q_min_ + p_.margin;
    hi_ = q_max_ - p_.margin;
    if (!(lo_ < hi_)) {
      fail(IdError::workspace_too_small);
      return false;
    }
    v100_ = math::min((hi_ - lo_) * p_.inv_window, p_.v_cap);
    log_.set_limits(static_cast<float>(q_min_), static_cast<float>(q_max_), static_cast<float>(v100_));
    for (std::uint32_t r = 0; r < kIdRuns; ++r) {
      log_.set_run_velocity(r, static_cast<float>(level_velocity(r)));
    }
    return true;
  }

  [[nodiscard]] T level_velocity(std::uint32_t r) const {
    // Runs come in pairs (negative, positive) per level: r / 2 is the level.
    const T fraction = T(0.25F * static_cast<float>(r / 2U + 1U));  // NOLINT(bugprone-integer-division)
    const T v = v100_ * fraction;
    return (r % 2U) == 0U ? -v : v;
  }
  [[nodiscard]] T start_of(std::uint32_t r) const { return (r % 2U) == 0U ? hi_ : lo_; }

  void begin_run(std::uint32_t r, T q) {
    run_ = r;
    level_v_ = level_velocity(r);
    // Ramp step per cycle; the last step lands on level_v_ exactly.
    accel_step_ = level_v_ * T(1.0F / static_cast<float>(p_.accel_cycles));
    q_ramp_ = q;
    enter(IdPhase::reposition);
  }

  /// The run has not reached the far end of the workspace (within half a
  /// margin of the stop it moves towards) while it has samples to take.
  [[nodiscard]] bool inside_run(T q) const {
    const T half = p_.margin * T(0.5F);
    return (run_ % 2U) == 0U ? q_min_ + half <= q : q <= q_max_ - half;
  }

  Vec3 overran(const control::FingerMeasurement<T>& m) {
    fail(IdError::run_overran);
    return hold_all(m);
  }

  T velocity_pd(T q, T v, T duty_limit) {
    q_ramp_ = q_ramp_ + v_ref_ * p_.ts;
    q_ramp_ = math::clamp(q_ramp_, q - p_.max_err, q + p_.max_err);
    const T tau = p_.kp * (q_ramp_ - q) + p_.kd * (v_ref_ - v);
    return math::clamp(tau * p_.inv_kt, -duty_limit, duty_limit);
  }

  Vec3 hold_all(const control::FingerMeasurement<T>& m) const {
    Vec3 duty;
    for (int j = 0; j < 3; ++j) {
      const T tau = p_.hold_kp * (hold_(j) - m.q(j)) - p_.hold_kd * m.qdot(j);
      duty(j) = math::clamp(tau * p_.inv_kt, -p_.duty_max, p_.duty_max);
    }
    return duty;
  }

  Params p_{};
  IdPhase phase_ = IdPhase::inactive;
  IdError error_ = IdError::none;
  std::uint8_t motor_ = 0;
  std::uint32_t t_ = 0, stalled_ = 0, arrived_ = 0, decim_ = 0, run_ = 0;
  Vec3 hold_ = Vec3::Zero();
  T q_ramp_{}, v_ref_{}, level_v_{}, accel_step_{};
  T q_min_{}, q_max_{}, lo_{}, hi_{}, v100_{};
  Log log_{};
};

}  // namespace phalanx::firmware
