#pragma once
// Saturating signed Q-format fixed-point number.
//
// Fixed<F> stores a 32-bit two's-complement raw value r and represents r / 2^F.
// Every operation saturates to [lowest(), max()] instead of wrapping: a
// controller that overflows must clip like an amplifier, not flip its sign.
// Products and quotients use a 64-bit intermediate; products round to
// nearest (ties away from zero), quotients truncate toward zero.
//
// Conversions are explicit in both directions (no silent float in a fixed
// build); raw access only through raw()/from_raw(). Everything is constexpr.
#include <cstdint>
#include <limits>
#include <type_traits>

namespace phalanx::fixed {

template <int FracBits>
class Fixed {
  static_assert(FracBits >= 1 && FracBits <= 30, "Fixed<F>: F must leave a sign bit and one integer bit");

 public:
  using raw_type = std::int32_t;
  using wide_type = std::int64_t;
  static constexpr int frac_bits = FracBits;
  static constexpr raw_type one_raw = raw_type{1} << FracBits;

  constexpr Fixed() = default;

  template <typename F>
    requires std::is_floating_point_v<F>
  constexpr explicit Fixed(F value) : raw_(from_floating(value)) {}

  template <typename I>
    requires std::is_integral_v<I>
  constexpr explicit Fixed(I value) : raw_(from_integer(value)) {}

  [[nodiscard]] static constexpr Fixed from_raw(raw_type raw) {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  [[nodiscard]] constexpr raw_type raw() const { return raw_; }

  template <typename F>
    requires std::is_floating_point_v<F>
  constexpr explicit operator F() const {
    return static_cast<F>(raw_) / static_cast<F>(one_raw);
  }
  [[nodiscard]] constexpr double to_double() const { return static_cast<double>(*this); }
  [[nodiscard]] constexpr float to_float() const { return static_cast<float>(*this); }

  [[nodiscard]] static constexpr Fixed max() { return from_raw(std::numeric_limits<raw_type>::max()); }
  [[nodiscard]] static constexpr Fixed lowest() { return from_raw(std::numeric_limits<raw_type>::min()); }
  /// The resolution: one raw step, 2^-F.
  [[nodiscard]] static constexpr Fixed epsilon() { return from_raw(1); }

  // --- arithmetic (all saturating) -------------------------------------
  [[nodiscard]] friend constexpr Fixed operator+(Fixed a, Fixed b) {
    return from_raw(saturate(wide_type{a.raw_} + wide_type{b.raw_}));
  }
  [[nodiscard]] friend constexpr Fixed operator-(Fixed a, Fixed b) {
    return from_raw(saturate(wide_type{a.raw_} - wide_type{b.raw_}));
  }
  [[nodiscard]] friend constexpr Fixed operator-(Fixed a) { return from_raw(saturate(-wide_type{a.raw_})); }
  [[nodiscard]] friend constexpr Fixed operator+(Fixed a) { return a; }
  [[nodiscard]] friend constexpr Fixed operator*(Fixed a, Fixed b) {
    const wide_type p = wide_type{a.raw_} * wide_type{b.raw_};
    // Round to nearest, ties away from zero: symmetric for +x and -x.
    constexpr wide_type half = wide_type{1} << (FracBits - 1);
    const wide_type r = p >= 0 ? (p + half) >> FracBits : -((-p + half) >> FracBits);
    return from_raw(saturate(r));
  }
  [[nodiscard]] friend constexpr Fixed operator/(Fixed a, Fixed b) {
    if (b.raw_ == 0) {
      // Division by zero saturates towards the sign of the dividend (0/0 = 0):
      // defined behaviour that a reviewer can see, never a trap on target.
      return a.raw_ > 0 ? max() : (a.raw_ < 0 ? lowest() : Fixed{});
    }
    const wide_type n = wide_type{a.raw_} * wide_type{one_raw};
    return from_raw(saturate(n / wide_type{b.raw_}));
  }
  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) = default;
  friend constexpr auto operator<=>(Fixed a, Fixed b) = default;

 private:
  static constexpr raw_type saturate(wide_type v) {
    constexpr wide_type hi = std::numeric_limits<raw_type>::max();
    constexpr wide_type lo = std::numeric_limits<raw_type>::min();
    return static_cast<raw_type>(v > hi ? hi : (v < lo ? lo : v));
  }
  template <typename F>
  static constexpr raw_type from_floating(F value) {
    if (!(value == value)) return 0;  // NaN maps to zero, not to an arbitrary raw value
    const F scaled = value * static_cast<F>(one_raw);
    constexpr F hi = static_cast<F>(std::numeric_limits<raw_type>::max());
    constexpr F lo = static_cast<F>(std::numeric_limits<raw_type>::min());
    if (scaled >= hi) return std::numeric_limits<raw_type>::max();
    if (scaled <= lo) return std::numeric_limits<raw_type>::min();
    const F rounded = scaled >= F(0) ? scaled + F(0.5) : scaled - F(0.5);
    return saturate(static_cast<wide_type>(rounded));
  }
  template <typename I>
  static constexpr raw_type from_integer(I value) {
    constexpr wide_type limit = wide_type{std::numeric_limits<raw_type>::max() >> FracBits};
    if constexpr (std::is_signed_v<I>) {
      if (static_cast<wide_type>(value) < -limit - 1) return std::numeric_limits<raw_type>::min();
      if (static_cast<wide_type>(value) > limit) return std::numeric_limits<raw_type>::max();
    } else {
      if (value > static_cast<std::make_unsigned_t<wide_type>>(limit)) return std::numeric_limits<raw_type>::max();
    }
    return static_cast<raw_type>(static_cast<wide_type>(value) * wide_type{one_raw});
  }

  raw_type raw_ = 0;
};

/// The project's fixed-point scalar for control/: Q15.16 (range +-32768,
/// resolution 1.5e-5). Positions in rad resolve to 0.0009 deg; accelerations
/// of a few thousand rad/s^2 still fit.
using Q16 = Fixed<16>;

}  // namespace phalanx::fixed
