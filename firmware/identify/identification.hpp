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
//   search_positive   the same upwards -> q_max. A motor that stalls here
//                     within stall_velocity stall_time of q_min never broke
//                     away (its stiction is above kt search_pwm_max): that
//                     is no_breakaway, not a workspace of zero width.
//   (guided instead)  start(motor, m, guided = true) replaces the two
//   guided_negative   searches for fingers whose stops must not be hit by
//   guided_positive   the drive: motor j is left free (duty 0, the other
//                     two held) while a person pushes it to its lower end,
//                     then to its upper end (the tool says which, from the
//                     phase); the extreme position reached is the limit.
//                     An end counts when the motor has rested (|v| <
//                     stall_velocity, within stall_velocity stall_time of
//                     the extreme) for guided_rest_time, the extreme more
//                     than margin from where the phase began (a person who
//                     has not moved it yet marks nothing); guided_timeout
//                     per end, else end_not_reached. Everything after it is
//                     the same, and keeps margin / 2 off the limits found.
//   (compute)         usable workspace [lo, hi] = [q_min + margin, q_max - margin];
//                     v100 = min((hi - lo) / window_time, velocity_cap, limits.velocity_max).
//                     The levels fit the workspace: if that puts the lowest
//                     level (25 %) below stall_velocity (a level the config
//                     itself calls a stall), v100 rises to the fastest level
//                     whose N samples (decimation 1) fit into log_spread of
//                     its free travel, v_fit = s W / (N ts + s (t_a + t_s))
//                     (W = hi - lo, s = log_spread). workspace_too_small only
//                     if even then v_fit / 4 < stall_velocity, i.e. the stops
//                     are closer than
//                       2 margin + 4 stall_velocity (N ts / s + t_a + t_s)
//                     (0.170 rad = 9.8 deg with the defaults), or W <= 0.
//   8 runs            levels 25/50/75/100 % of v100; run r = 2 level + d,
//                     d = 0: negative (starts at hi), d = 1: positive (starts at lo)
//     reposition      ramp to the run's start at search_velocity, hold settle_time
//                     (a negative run ends near lo, where the positive one
//                     starts, and the other way round: the moves are short)
//     accelerate      velocity ramp 0 -> level in accel_time
//     steady          settle_time at the level
//     log             N = samples_per_run samples (velocity, duty of j), one
//                     every d_r cycles: the same N for every run, d_r the
//                     largest integer >= log_decimation that keeps the log
//                     within log_spread of the run's free travel
//     decelerate      ramp back to 0 in accel_time
//   inertia segment   (run 8, if inertia_samples M > 0) from hi (where run 7
//                     ended) downwards: accelerate + steady at -vm, then
//     inertia         a triangular velocity wave -vm +- A (A =
//                     inertia_amplitude vm, slope 4 A f) logged every cycle,
//                     M samples; decelerate. vm is lowered so the segment
//                     fits into the workspace.
//   done              all motors held; the application goes to idle
//
// Every run also records the temperature of motor j (observe_temperatures)
// at its first and its last logged sample.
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
// that reaches the far end of the workspace before its N samples are in, a
// guided end not reached within guided_timeout.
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
  inertia,          // the inertia segment's velocity wave (after failed: the values above keep their codes)
  guided_negative,  // guided workspace: a person moves the free motor to its lower end
  guided_positive,  // ... and to its upper end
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
    case IdPhase::inertia:
      return "inertia";
    case IdPhase::guided_negative:
      return "guided_negative";
    case IdPhase::guided_positive:
      return "guided_positive";
  }
  return "?";
}

enum class IdError : std::uint8_t {
  none = 0,
  limit_not_found,      // no stall (or the run's start not reached) within search_timeout
  workspace_too_small,  // the smallest useful levels do not fit (see plan(): the bound)
  run_overran,          // a run reached the far end before its N samples
  aborted,              // abort() (mode change, fault)
  end_not_reached,      // guided: the motor was not brought to an end (and held) within guided_timeout
  no_breakaway,         // the search could not move the motor off its lower end: stiction above kt search_pwm_max
};

inline constexpr IdError kIdErrorLast = IdError::no_breakaway;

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
    case IdError::end_not_reached:
      return "end_not_reached";
    case IdError::no_breakaway:
      return "no_breakaway";
  }
  return "?";
}

/// The shortest distance between the stops (rad) for which the sequence
/// still has a useful set of levels: plan()'s v_fit / 4 = stall_velocity,
/// plus the margins. Below it plan() refuses with workspace_too_small. The
/// cycle-rounding of accel_time and settle_time is ignored (a bound, not the
/// exact threshold). 0 when log_spread is 0 (then the window rule alone decides).
[[nodiscard]] constexpr float identification_min_span(const IdentificationConfig& c, float period_s) {
  if (!(c.log_spread > 0.0F)) return 0.0F;
  return 2.0F * c.margin + c.stall_velocity / kIdLowestLevel *
                               (c.samples_per_run * period_s / c.log_spread + c.accel_time + c.settle_time);
}

/// One logged sample: velocity and duty of the selected motor, quantised.
struct IdSample {
  std::int16_t velocity;  // kVelocityLsb rad/s
  std::int16_t duty;      // kDutyLsb
};

inline constexpr float kIdVelocityLsb = 1.0F / 1024.0F;  // rad/s (range +-32 rad/s)
inline constexpr float kIdDutyLsb = 1.0F / 32767.0F;     // normalised duty

/// What the log holds about one run: where its samples are, the velocity
/// it commanded, the time between its logged samples, the temperature of
/// the motor at its first and its last logged sample.
struct IdRunInfo {
  std::uint16_t begin = 0;
  std::uint16_t size = 0;
  float velocity = 0.0F;           // rad/s, commanded (the mean velocity for the inertia segment)
  float sample_period = 0.0F;      // s between logged samples
  float temperature_start = 0.0F;  // degC
  float temperature_end = 0.0F;    // degC
};

/// The fixed RAM log and what the host side needs to interpret it.
template <std::size_t Capacity = kIdLogCapacity>
class IdentificationLog {
 public:
  static constexpr std::size_t kCapacity = Capacity;

  void clear() {
    size_ = 0;
    runs_.fill(IdRunInfo{});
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
  /// samples [r N, r N + run_size(r)); the inertia segment (r = 8) follows at 8 N.
  [[nodiscard]] std::size_t run_begin(std::size_t r) const { return runs_[r].begin; }
  [[nodiscard]] std::size_t run_size(std::size_t r) const { return runs_[r].size; }
  /// Commanded (signed) velocity of run r, rad/s.
  [[nodiscard]] float run_velocity(std::size_t r) const { return runs_[r].velocity; }
  [[nodiscard]] const IdRunInfo& run(std::size_t r) const { return runs_[r]; }
  [[nodiscard]] std::uint8_t motor() const { return motor_; }
  [[nodiscard]] float q_min() const { return q_min_; }  // rad, the stops found
  [[nodiscard]] float q_max() const { return q_max_; }
  [[nodiscard]] float v100() const { return v100_; }                    // rad/s, the 100 % level
  [[nodiscard]] float sample_period() const { return sample_period_; }  // s, the control period
  [[nodiscard]] std::size_t samples_per_run() const { return samples_per_run_; }

  // --- write access (the state machine) ------------------------------------
  void begin(std::uint8_t motor, std::size_t n, float period) {
    clear();
    motor_ = motor;
    samples_per_run_ = n;
    sample_period_ = period;
    for (std::size_t r = 0; r < kIdLogRuns; ++r) runs_[r].begin = static_cast<std::uint16_t>(r * n);
  }
  void set_limits(float q_min, float q_max, float v100) {
    q_min_ = q_min;
    q_max_ = q_max;
    v100_ = v100;
  }
  void set_run(std::size_t r, float v, float sample_period) {
    runs_[r].velocity = v;
    runs_[r].sample_period = sample_period;
  }
  /// Appends a sample to run r, at most `limit` per run.
  bool push(std::size_t r, std::size_t limit, float velocity, float duty, float temperature) {
    IdRunInfo& run = runs_[r];
    const std::size_t at = std::size_t{run.begin} + run.size;
    if (at >= Capacity || run.size >= limit) return false;
    samples_[at] = IdSample{quantise(velocity, kIdVelocityLsb), quantise(duty, kIdDutyLsb)};
    if (run.size == 0U) run.temperature_start = temperature;
    run.temperature_end = temperature;
    ++run.size;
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
  std::array<IdRunInfo, kIdLogRuns> runs_{};
  std::uint8_t motor_ = 0;
  float q_min_ = 0.0F, q_max_ = 0.0F, v100_ = 0.0F, sample_period_ = 0.0F;
  std::size_t samples_per_run_ = 0;
};

template <typename T, std::size_t Capacity = kIdLogCapacity>
class Identification {
 public:
  using Vec3 = control::Vec3<T>;
  using Log = IdentificationLog<Capacity>;
  static_assert(Capacity >= kIdLogRuns, "the log must hold at least one sample per run");

  /// Not real-time. On failure nothing changes.
  control::Validation configure(const IdentificationConfig& c, const control::ActuatorConfig& act,
                                const control::JointLimitsConfig& lim, float period_s) {
    if (const auto v = c.validate(); !v.ok()) return v;
    if (static_cast<std::size_t>(c.samples_per_run) * kIdRuns + static_cast<std::size_t>(c.inertia_samples) >
        Capacity) {
      return control::Validation::fail("samples_per_run", "8 runs of N samples and the inertia segment exceed the log");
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
    p.guided_cycles = cycles(c.guided_timeout, period_s);
    p.rest_cycles = cycles(c.guided_rest_time, period_s);
    p.rest_band = T(c.stall_velocity * c.stall_time);
    // max(margin, kt search_pwm_max / velocity_kp): the static error of the stiffest motor the search can move.
    p.arrive_band = T(c.velocity_kp > 0.0F ? math::max(c.margin, act.kt * c.search_pwm_max / c.velocity_kp) : c.margin);
    p.stall_cycles = cycles(c.stall_time, period_s);
    p.accel_cycles = cycles(c.accel_time, period_s);
    p.settle_cycles = cycles(c.settle_time, period_s);
    p.n = static_cast<std::uint32_t>(c.samples_per_run);
    p.decimation = static_cast<std::uint32_t>(c.log_decimation);
    p.period_s = period_s;
    p.log_spread = c.log_spread;
    p.v_cap_f = math::min(c.velocity_cap, lim.velocity_max);
    p.accel_time = static_cast<float>(p.accel_cycles) * period_s;
    p.settle_time = static_cast<float>(p.settle_cycles) * period_s;
    p.m = static_cast<std::uint32_t>(c.inertia_samples);
    p.inertia_v = c.inertia_velocity;
    p.inertia_amp = c.inertia_amplitude;
    p.inertia_f = c.inertia_frequency;
    p_ = p;
    return control::Validation::pass();
  }

  /// Starts the sequence for motor (0..2) from the present state; `guided`:
  /// a person brings the motor to its ends (no stall search).
  void start(std::uint8_t motor, const control::FingerMeasurement<T>& m, bool guided = false) {
    motor_ = motor;
    guided_ = guided;
    hold_ = m.q;
    q_ramp_ = m.q(motor_);
    v_ref_ = T(0);
    error_ = IdError::none;
    log_.begin(motor, p_.n, p_.period_s);
    enter(IdPhase::settle);
  }

  void abort() {
    if (active()) fail(IdError::aborted);
  }

  /// The motor temperatures of this cycle (degC), recorded with the log.
  void observe_temperatures(const Vec3& t) { temperature_ = static_cast<float>(t(motor_)); }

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
          enter(guided_ ? IdPhase::guided_negative : IdPhase::search_negative);
          extreme_ = phase_start_ = q;
        }
        break;
      case IdPhase::guided_negative:
      case IdPhase::guided_positive: {
        // The motor is free (duty 0 below); its ramp follows it, so the
        // velocity PD starts from where the person left it.
        const bool negative = phase_ == IdPhase::guided_negative;
        q_ramp_ = q;
        v_ref_ = T(0);
        if (negative ? q < extreme_ : extreme_ < q) extreme_ = q;
        const bool moved = p_.margin < math::abs(extreme_ - phase_start_);
        const bool resting = math::abs(v) < p_.stall_v && math::abs(q - extreme_) <= p_.rest_band;
        stalled_ = moved && resting ? stalled_ + 1U : 0U;
        if (stalled_ >= p_.rest_cycles) {
          if (negative) {
            q_min_ = extreme_;
            enter(IdPhase::guided_positive);
            extreme_ = phase_start_ = q;
          } else {
            q_max_ = extreme_;
            if (!plan()) return hold_all(m);
            begin_run(0, q);
          }
        } else if (t_ >= p_.guided_cycles) {
          fail(IdError::end_not_reached);
          return hold_all(m);
        }
        break;
      }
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
          } else if (!(p_.rest_band < q - q_min_)) {
            fail(IdError::no_breakaway);  // it never left q_min: not a stop, stiction
            return hold_all(m);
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
          // arrive_band of it (a motor leaving a stop lags its ramp; stiction
          // leaves a static error of up to tau_s / velocity_kp, and the
          // search moves motors with tau_s up to kt search_pwm_max).
          const bool there = math::abs(q - target) <= p_.arrive_band;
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
        if (t_ >= p_.settle_cycles) {
          if (run_ == kIdInertiaRun) {
            wave_up_ = true;
            enter(IdPhase::inertia);
          } else {
            enter(IdPhase::log);
          }
        }
        if (!inside_run(q)) return overran(m);
        break;
      case IdPhase::log:
        if (!inside_run(q)) return overran(m);
        break;
      case IdPhase::inertia:
        // Triangular wave around the mean: constant acceleration +-4 A f.
        v_ref_ = wave_up_ ? v_ref_ + wave_step_ : v_ref_ - wave_step_;
        if (!(v_ref_ < level_v_ + wave_amp_)) wave_up_ = false;
        if (!(level_v_ - wave_amp_ < v_ref_)) wave_up_ = true;
        if (!inside_run(q)) return overran(m);
        break;
      case IdPhase::decelerate:
        v_ref_ = v_ref_ - decel_step_;
        if (t_ >= p_.accel_cycles) {
          v_ref_ = T(0);
          if (run_ + 1U < kIdRuns || (run_ + 1U == kIdInertiaRun && p_.m > 0U)) {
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
    if (phase_ == IdPhase::guided_negative || phase_ == IdPhase::guided_positive) {
      duty(motor_) = T(0);  // free: the person moves it
      return duty;
    }
    duty(motor_) = velocity_pd(
        q, v, phase_ == IdPhase::search_negative || phase_ == IdPhase::search_positive ? p_.search_duty : p_.duty_max);
    if (phase_ == IdPhase::log || phase_ == IdPhase::inertia) {
      const bool inertia = phase_ == IdPhase::inertia;
      const std::uint32_t limit = inertia ? p_.m : p_.n;
      if (decim_ == 0U) {
        (void)log_.push(run_, limit, static_cast<float>(v), static_cast<float>(duty(motor_)), temperature_);
        if (log_.run_size(run_) >= limit) {
          decel_step_ = v_ref_ * T(1.0F / static_cast<float>(p_.accel_cycles));
          enter(IdPhase::decelerate);
        }
      }
      const std::uint32_t d = inertia ? 1U : decimation_[run_];
      decim_ = decim_ + 1U >= d ? 0U : decim_ + 1U;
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
  [[nodiscard]] bool guided() const { return guided_; }
  [[nodiscard]] std::uint32_t run() const { return run_; }
  [[nodiscard]] const Log& log() const { return log_; }
  /// The velocity the selected motor is asked for this cycle (rad/s).
  [[nodiscard]] T velocity_reference() const { return v_ref_; }

 private:
  struct Params {
    T ts{}, search_v{}, search_duty{}, stall_v{}, margin{}, inv_window{}, v_cap{}, duty_max{};
    T kp{}, kd{}, max_err{}, hold_kp{}, hold_kd{}, inv_kt{}, rest_band{}, arrive_band{};
    std::uint32_t guided_cycles = 1, rest_cycles = 1;
    std::uint32_t search_cycles = 1, stall_cycles = 1, accel_cycles = 1, settle_cycles = 0;
    std::uint32_t n = 1, decimation = 1, m = 0;
    float period_s = 1.0e-3F;
    // Planning (once per sequence, in float).
    float log_spread = 0.0F, v_cap_f = 0.0F, accel_time = 0.0F, settle_time = 0.0F;
    float inertia_v = 0.0F, inertia_amp = 0.0F, inertia_f = 1.0F;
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

  /// Workspace, levels, log spacing and the inertia segment from the limits
  /// found. False (and failed) if the workspace is empty or even the
  /// fastest levels that fit it put the lowest one below stall_velocity.
  bool plan() {
    lo_ = q_min_ + p_.margin;
    hi_ = q_max_ - p_.margin;
    if (!(lo_ < hi_)) {
      fail(IdError::workspace_too_small);
      return false;
    }
    const float room = static_cast<float>(hi_ - lo_);
    const float stall_v = static_cast<float>(p_.stall_v);
    float v100 = math::min(room * static_cast<float>(p_.inv_window), p_.v_cap_f);
    if (v100 * kIdLowestLevel < stall_v && p_.log_spread > 0.0F) {
      // A short workspace: the fastest 100 % level whose N samples at
      // decimation 1 span log_spread of the travel left after its ramps and
      // settling: v N ts = s (W - v (t_a + t_s)).
      const float v_fit = p_.log_spread * room /
                          (static_cast<float>(p_.n) * p_.period_s + p_.log_spread * (p_.accel_time + p_.settle_time));
      v100 = math::min(v_fit, p_.v_cap_f);
    }
    if (v100 * kIdLowestLevel < stall_v) {
      fail(IdError::workspace_too_small);  // even the smallest useful set of levels does not fit
      return false;
    }
    v100_ = T(v100);
    log_.set_limits(static_cast<float>(q_min_), static_cast<float>(q_max_), static_cast<float>(v100_));
    for (std::uint32_t r = 0; r < kIdRuns; ++r) {
      const float speed = math::abs(static_cast<float>(level_velocity(r)));
      // Travel left for the log: the room less the ramps (v t_a / 2 each)
      // and the settling at the level.
      const float free = room - speed * (p_.accel_time + p_.settle_time);
      const float one = speed * p_.period_s * static_cast<float>(p_.n);  // log travel at decimation 1
      std::uint32_t d = p_.decimation;
      if (p_.log_spread > 0.0F && one > 0.0F) {
        const auto fit = static_cast<std::uint32_t>(p_.log_spread * free / one);
        d = fit > d ? fit : d;
      }
      if (!(one * static_cast<float>(d) < free)) {
        fail(IdError::workspace_too_small);  // this level cannot be held for N samples
        return false;
      }
      decimation_[r] = d;
      log_.set_run(r, static_cast<float>(level_velocity(r)), p_.period_s * static_cast<float>(d));
    }
    if (p_.m > 0U) {
      // Mean velocity: the segment (ramps at up to (1 + A) vm, settling, M
      // samples, the wave's extra travel A / (8 f)) fits into the room.
      const float amp = p_.inertia_amp;
      const float t_needed = (1.0F + amp) * 2.0F * p_.accel_time + p_.settle_time +
                             p_.period_s * static_cast<float>(p_.m) + amp / (8.0F * p_.inertia_f);
      float vm = math::min(p_.inertia_v, room / t_needed);
      vm = math::min(vm, p_.v_cap_f / (1.0F + amp));
      inertia_v_ = T(vm);
      wave_amp_ = T(amp * vm);
      wave_step_ = T(4.0F * amp * vm * p_.inertia_f * p_.period_s);
      log_.set_run(kIdInertiaRun, -vm, p_.period_s);
    }
    return true;
  }

  [[nodiscard]] T level_velocity(std::uint32_t r) const {
    if (r == kIdInertiaRun) return -inertia_v_;
    // Runs come in pairs (negative, positive) per level: r / 2 is the level.
    const T fraction = T(kIdLowestLevel * static_cast<float>(r / 2U + 1U));  // NOLINT(bugprone-integer-division)
    const T v = v100_ * fraction;
    return (r % 2U) == 0U ? -v : v;
  }
  // Even runs (the inertia segment, run 8, too) move down from hi, odd runs up from lo.
  [[nodiscard]] T start_of(std::uint32_t r) const { return negative_run(r) ? hi_ : lo_; }
  [[nodiscard]] static bool negative_run(std::uint32_t r) { return (r % 2U) == 0U; }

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
    return negative_run(run_) ? q_min_ + half <= q : q <= q_max_ - half;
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
  std::array<std::uint32_t, kIdRuns> decimation_{};
  Vec3 hold_ = Vec3::Zero();
  T q_ramp_{}, v_ref_{}, level_v_{}, accel_step_{}, decel_step_{};
  T q_min_{}, q_max_{}, lo_{}, hi_{}, v100_{};
  T inertia_v_{}, wave_amp_{}, wave_step_{};
  T extreme_{}, phase_start_{};  // guided: the extreme reached in this phase, where the phase began
  bool wave_up_ = true;
  bool guided_ = false;
  float temperature_ = 0.0F;
  Log log_{};
};

}  // namespace phalanx::firmware
