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
//
// Conversion rules (all saturating, none is undefined behaviour):
//   floating -> Fixed : round to nearest (ties away from zero), correct for every
//                       float/double input; NaN -> 0, +inf -> max(), -inf -> lowest().
//   integer  -> Fixed : exact when in range, else max()/lowest().
//   Fixed -> floating : raw / 2^F, one rounding (exact for double).
// Division by zero: x/0 = max() for x > 0, lowest() for x < 0, 0 for x == 0.
// Error bounds (vs. exact arithmetic on the represented values, before
// saturation): + - exact; * <= 0.5 LSB; / < 1 LSB; from_ratio, mul_add <= 0.5 LSB.
#include <cstdint>
#include <limits>
#include <type_traits>

namespace phalanx::fixed {

template <int FracBits>
class Fixed {
  static_assert(FracBits >= 1 && FracBits <= 30, "Fixed<F>: F must leave a sign bit and one integer bit");
  static_assert(sizeof(std::int64_t) == 2 * sizeof(std::int32_t),
                "Fixed<F>: the intermediate must hold a full product");
  static_assert((std::int64_t{-3} >> 1) == -2, "Fixed<F>: needs an arithmetic right shift (C++20 guarantees it)");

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
  requires(std::is_integral_v<I> && !std::is_same_v<I, bool>) constexpr explicit Fixed(I value)
      : raw_(from_integer(value)) {}
  /// Q16(flag) is almost always a slip; say what you mean: flag ? Q16(1) : Q16(0).
  explicit Fixed(bool) = delete;

  [[nodiscard]] static constexpr Fixed from_raw(raw_type raw) {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  [[nodiscard]] constexpr raw_type raw() const { return raw_; }

  template <typename F>
  requires std::is_floating_point_v<F>
  constexpr explicit operator F() const { return static_cast<F>(raw_) / static_cast<F>(one_raw); }
  [[nodiscard]] constexpr double to_double() const { return static_cast<double>(*this); }
  [[nodiscard]] constexpr float to_float() const { return static_cast<float>(*this); }

  [[nodiscard]] static constexpr Fixed max() { return from_raw(std::numeric_limits<raw_type>::max()); }
  [[nodiscard]] static constexpr Fixed lowest() { return from_raw(std::numeric_limits<raw_type>::min()); }
  /// The resolution: one raw step, 2^-F.
  [[nodiscard]] static constexpr Fixed epsilon() { return from_raw(1); }

  // --- arithmetic (all saturating) -------------------------------------
  // + and - in 32 bits with the overflow flag (adds/subs + one conditional
  // select on ARM) instead of a 64-bit sum and two 64-bit compares: the same
  // saturated result, a third of the instructions on a Cortex-M3.
  [[nodiscard]] friend constexpr Fixed operator+(Fixed a, Fixed b) {
    raw_type r = 0;
    if (__builtin_add_overflow(a.raw_, b.raw_, &r)) return a.raw_ < 0 ? lowest() : max();
    return from_raw(r);
  }
  [[nodiscard]] friend constexpr Fixed operator-(Fixed a, Fixed b) {
    raw_type r = 0;
    if (__builtin_sub_overflow(a.raw_, b.raw_, &r)) return a.raw_ < 0 ? lowest() : max();
    return from_raw(r);
  }
  [[nodiscard]] friend constexpr Fixed operator-(Fixed a) { return from_raw(saturate(-wide_type{a.raw_})); }
  [[nodiscard]] friend constexpr Fixed operator+(Fixed a) { return a; }
  [[nodiscard]] friend constexpr Fixed operator*(Fixed a, Fixed b) {
    // Round to nearest, ties away from zero: symmetric for +x and -x.
    return from_raw(round_shift_saturate(wide_mul(a.raw_, b.raw_)));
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
  /// a * b + c with one rounding (to nearest, ties away from zero) and one
  /// saturation: the building block of dot products and filters. <= 0.5 LSB.
  [[nodiscard]] friend constexpr Fixed mul_add(Fixed a, Fixed b, Fixed c) {
    const wide_type p = wide_mul(a.raw_, b.raw_) + wide_type{c.raw_} * wide_type{one_raw};
    return from_raw(round_shift_saturate(p));
  }
  /// num / den rounded to nearest (ties away from zero), saturating; den == 0
  /// follows the division-by-zero rule. For constants: Q16::from_ratio(1, 3).
  [[nodiscard]] static constexpr Fixed from_ratio(std::int32_t num, std::int32_t den) {
    if (den == 0) return num > 0 ? max() : (num < 0 ? lowest() : Fixed{});
    using U = std::uint64_t;
    const U n = num < 0 ? U{0} - static_cast<U>(wide_type{num}) : static_cast<U>(num);
    const U d = den < 0 ? U{0} - static_cast<U>(wide_type{den}) : static_cast<U>(den);
    const U q = ((n << (FracBits + 1)) + d) / (2 * d);  // |num| * 2^(F+1) <= 2^62: no overflow
    const wide_type m = static_cast<wide_type>(q);
    return from_raw(saturate((num < 0) != (den < 0) ? -m : m));
  }
  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) = default;
  friend constexpr auto operator<=>(Fixed a, Fixed b) =
      default;  // NOLINT(modernize-use-nullptr): clang-tidy 14 false positive on defaulted <=>

 private:
  static constexpr raw_type saturate(wide_type v) {
    constexpr wide_type hi = std::numeric_limits<raw_type>::max();
    constexpr wide_type lo = std::numeric_limits<raw_type>::min();
    return static_cast<raw_type>(v > hi ? hi : (v < lo ? lo : v));
  }
  /// p / 2^F rounded to nearest, ties away from zero, then saturated to 32
  /// bits; |p| <= 2^62 + 2^61. Branch-free rounding: for p < 0,
  /// -((-p + half) >> F) == (p + half - 1) >> F (the floor of
  /// (p + half - 1) / 2^F is the ceiling of (p - half) / 2^F), and p >> 63 is
  /// -1 exactly for p < 0 (arithmetic shift, C++20).
  /// Saturation on the two 32-bit halves: the result
  /// q >> F fits in 32 bits iff the high word's bits from F-1 up are all
  /// copies of its sign, i.e. (hi >> (F-1)) == (hi >> 31); then it is
  /// (lo >> F) | (hi << (32-F)). No 64-bit shift or compare (which cost a
  /// Cortex-M3 a dozen instructions per product).
  static constexpr raw_type round_shift_saturate(wide_type p) {
    constexpr wide_type half = wide_type{1} << (FracBits - 1);
    const wide_type q = p + half + (p >> 63);
    const auto hi = static_cast<std::int32_t>(q >> 32);
    const auto lo = static_cast<std::uint32_t>(static_cast<std::uint64_t>(q));
    if ((hi >> (FracBits - 1)) != (hi >> 31)) {
      return hi < 0 ? std::numeric_limits<raw_type>::min() : std::numeric_limits<raw_type>::max();
    }
    return static_cast<raw_type>((lo >> FracBits) | (static_cast<std::uint32_t>(hi) << (32 - FracBits)));
  }
  /// The full 64-bit product of two raw values. GCC for ARMv7-M does not
  /// always see the sign extensions through the overflow checks of + and -
  /// and then builds the product from umull + two mla; at run time on
  /// Thumb-2 this is one smull (the same value), in constant evaluation
  /// plain C++.
  static constexpr wide_type wide_mul(raw_type a, raw_type b) {
#if defined(__arm__) && defined(__thumb2__)
    if (!std::is_constant_evaluated()) {
      std::uint32_t lo = 0;
      std::int32_t hi = 0;
      asm("smull %0, %1, %2, %3" : "=&r"(lo), "=&r"(hi) : "r"(a), "r"(b));
      return static_cast<wide_type>((static_cast<std::uint64_t>(static_cast<std::uint32_t>(hi)) << 32) | lo);
    }
#endif
    return wide_type{a} * wide_type{b};
  }
  template <typename F>
  static constexpr raw_type from_floating(F value) {
    if (__builtin_isnan(value)) return 0;              // NaN maps to zero, not to an arbitrary raw value
    const F scaled = value * static_cast<F>(one_raw);  // exact: a power of two (or +-inf)
    // 2^31 and -2^31 are exact in every floating type, INT32_MAX is not in float.
    constexpr F hi = F(2147483648.0);
    constexpr F lo = -hi;
    if (scaled >= hi) return std::numeric_limits<raw_type>::max();
    if (scaled <= lo) return std::numeric_limits<raw_type>::min();
    // Round without adding 0.5 in floating point: scaled + 0.5 is itself
    // rounded (in float, 2^23 + 1 + 0.5 becomes 2^23 + 2). Truncate, then
    // look at the exact remainder (scaled - trunc(scaled) is exact in binary FP).
    const wide_type t = static_cast<wide_type>(scaled);  // toward zero, |t| <= 2^31
    const F rest = scaled - static_cast<F>(t);
    const wide_type r = rest >= F(0.5) ? t + 1 : (rest <= F(-0.5) ? t - 1 : t);
    return saturate(r);
  }
  template <typename I>
  static constexpr raw_type from_integer(I value) {
    constexpr wide_type limit = wide_type{std::numeric_limits<raw_type>::max() >> FracBits};
    if constexpr (std::is_signed_v<I>) {
      if (static_cast<wide_type>(value) < -limit - 1) return std::numeric_limits<raw_type>::min();
      if (static_cast<wide_type>(value) > limit) return std::numeric_limits<raw_type>::max();
    } else {
      if (static_cast<std::uint64_t>(value) > static_cast<std::uint64_t>(limit))
        return std::numeric_limits<raw_type>::max();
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
