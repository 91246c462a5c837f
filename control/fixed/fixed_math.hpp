#pragma once
// Elementary functions of Fixed<F>, integer-only and constexpr.
//
// No float or double anywhere: on a Cortex-M3 (no FPU) every operation below
// is 32x32->64 multiplies (UMULL), 64-bit shifts and adds, plus one 64/64
// division in tanh. Error bounds are in LSB = 2^-F and hold for every F in
// [1, 30]; they are measured against <cmath> in tests/control/test_fixed_math.cpp.
//
//   abs(x)  exact; abs(lowest()) saturates to max().
//   sqrt(x) correctly rounded: |err| <= 0.5 LSB. sqrt(x <= 0) = 0.
//   exp(x)  |err| <= 0.5 LSB + 2^-34 * exp(x) * 2^F LSB (<= 0.625 LSB over
//           the whole range, since exp(x) * 2^F < 2^31); saturates to max()
//           on overflow, 0 on underflow (exp(x) < 0.5 LSB).
//   tanh(x) |err| <= 0.5 LSB + 2^(F-31) LSB (< 0.51 LSB for Q16, < 1 LSB for
//           F <= 30); odd: tanh(-x) == -tanh(x) exactly; |tanh(x)| <= 1.
#include <cstdint>

#include "control/fixed/fixed.hpp"

namespace phalanx::math {

namespace fixed_detail {

using u32 = std::uint32_t;
using u64 = std::uint64_t;
using i64 = std::int64_t;

/// |raw| as unsigned: |INT32_MIN| = 2^31 is representable.
constexpr u32 magnitude(std::int32_t raw) { return raw < 0 ? u32{0} - static_cast<u32>(raw) : static_cast<u32>(raw); }

/// floor(sqrt(n)) with n - floor^2 in rem; bit-by-bit, no division.
struct IsqrtResult {
  u64 root;
  u64 rem;
};
constexpr IsqrtResult isqrt64(u64 n) {
  u64 rem = n;
  u64 root = 0;
  u64 bit = u64{1} << 62;
  while (bit > rem) bit >>= 2;
  while (bit != 0) {
    if (rem >= root + bit) {
      rem -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return {root, rem};
}

// log2(e) * 2^62, rounded.
inline constexpr u64 kLog2eQ62 = 0x5c551d94ae0bf85eULL;
// ln(2) * 2^32, rounded.
inline constexpr u64 kLn2Q32 = 2977044472ULL;
// 2^(i/16) * 2^62, rounded, i = 0..15.
inline constexpr u64 kExp2Q62[16] = {
    0x4000000000000000ULL, 0x42d561b3e6243d8aULL, 0x45cae0f1f545eb73ULL, 0x48e1e9b9d588e19bULL,
    0x4c1bf828c6dc54b8ULL, 0x4f7a993048d088d7ULL, 0x52ff6b54d8a89c75ULL, 0x56ac1f752150a563ULL,
    0x5a827999fcef3242ULL, 0x5e8451cfac061b5fULL, 0x62b39508aa836d6fULL, 0x6712460a8fc24072ULL,
    0x6ba27e656b4eb57aULL, 0x70666f76154a7089ULL, 0x75606373ee921c97ULL, 0x7a92be8a92436616ULL,
};

/// floor((a / 2^fb) * log2(e) * 2^36): Q36, error < 2^-36 (+ 2^-63 from the
/// constant). Requires a / 2^fb < 32 and 0 <= fb <= 30.
constexpr u64 log2e_q36(u32 a, int fb) {
  constexpr u64 lh = kLog2eQ62 >> 32;
  constexpr u64 ll = kLog2eQ62 & 0xffffffffULL;
  // P = a * kLog2eQ62 is 96 bits: P = hi * 2^32 + lo. We need P >> (fb + 26).
  const u64 lo = u64{a} * ll;
  const u64 h = u64{a} * lh + (lo >> 32);  // floor(P / 2^32), < 2^63
  const int s = fb - 6;                    // (fb + 26) - 32
  if (s >= 0) return h >> s;               // the low 32 bits of P cannot carry into the result
  // fb < 6: a < 2^11, h < 2^42, no overflow; add the bits of lo that survive.
  return (h << (-s)) + ((lo & 0xffffffffULL) >> (fb + 26));
}

/// a * b / 2^36 rounded, for a, b < 2^32 (all Q36 values below 1/16).
constexpr u32 mul_q36(u32 a, u32 b) { return static_cast<u32>((u64{a} * u64{b} + (u64{1} << 35)) >> 36); }

/// 2^y for y = z / 2^36: returns m in [2^62, 2^63] and n with 2^y = m * 2^(n-62).
/// Error of m * 2^-62 (in [1, 2]) < 2^-34.5: y truncation 2^-36 * ln 2, t
/// truncation 2^-36, Horner roundings ~0.6 * 2^-36, table 2^-63.
struct Exp2Parts {
  u64 mantissa;
  int exponent;
};
constexpr Exp2Parts exp2_q36(i64 z) {
  constexpr u64 frac_mask = (u64{1} << 36) - 1;
  const u64 f = static_cast<u64>(z) & frac_mask;       // y - floor(y), Q36
  const int n = static_cast<int>(z >> 36);             // floor(y): arithmetic shift
  const auto idx = static_cast<unsigned>(f >> 32);     // top 4 fraction bits
  const auto r = static_cast<u32>(f & 0xffffffffULL);  // rest < 1/16, Q36
  // t = r * ln2 < ln(2)/16 ~ 0.0433, Q36; 2^r = e^t.
  const auto t = static_cast<u32>((u64{r} * kLn2Q32) >> 32);
  // e^t - 1 by Horner on t(1 + t/2(1 + t/3(... (1 + t/6)))); every partial
  // value stays below 0.0453 so all of them fit a u32 in Q36. Truncating the
  // series after t^6 costs t^7/7! < 2^-44.
  u32 acc = t / 6;
  acc = (t + mul_q36(t, acc)) / 5;
  acc = (t + mul_q36(t, acc)) / 4;
  acc = (t + mul_q36(t, acc)) / 3;
  acc = (t + mul_q36(t, acc)) / 2;
  acc = t + mul_q36(t, acc);  // e^t - 1
  // m = T * (1 + acc) = T + T * acc / 2^36, with T = 2^(idx/16) in Q62.
  const u64 tab = kExp2Q62[idx];
  const u64 hi = (tab >> 32) * u64{acc};
  const u64 lo = (tab & 0xffffffffULL) * u64{acc};
  const u64 prod = hi + (lo >> 32);  // T * acc / 2^32
  const u64 m = tab + ((prod + 8) >> 4);
  return {m, n};
}

/// m * 2^(e - 62) rounded to nearest, m < 2^63 + 2^36; 0 when it is below 0.5.
constexpr u64 scale_round(u64 m, int e) {
  const int shift = 62 - e;   // callers guarantee e <= 30, so shift >= 32
  if (shift >= 64) return 0;  // m < 2^64 / 2: below one half
  return ((m >> (shift - 1)) + 1) >> 1;
}

}  // namespace fixed_detail

/// a * b + c with a single rounding (<= 0.5 LSB) and a single saturation;
/// the scalar-generic spelling of Fixed's mul_add (see control/scalar/math.hpp).
template <int F>
[[nodiscard]] constexpr fixed::Fixed<F> mul_add(fixed::Fixed<F> a, fixed::Fixed<F> b, fixed::Fixed<F> c) {
  return mul_add(a, b, c);  // the non-template hidden friend wins over this template
}

/// |x|, saturating: abs(lowest()) == max(). Exact.
template <int F>
[[nodiscard]] constexpr fixed::Fixed<F> abs(fixed::Fixed<F> x) {
  return x.raw() < 0 ? -x : x;
}

/// Square root, correctly rounded to nearest (|err| <= 0.5 LSB).
/// Outside the domain (x < 0) the result is 0: no NaN exists here.
template <int F>
[[nodiscard]] constexpr fixed::Fixed<F> sqrt(fixed::Fixed<F> x) {
  using fixed::Fixed;
  if (x.raw() <= 0) return Fixed<F>{};
  // sqrt(raw / 2^F) * 2^F = sqrt(raw * 2^F); raw * 2^F < 2^61.
  const auto r = fixed_detail::isqrt64(static_cast<std::uint64_t>(x.raw()) << F);
  // Round: n >= (root + 1/2)^2 = root^2 + root + 1/4  <=>  rem > root (integers).
  const std::uint64_t root = r.rem > r.root ? r.root + 1 : r.root;
  return Fixed<F>::from_raw(static_cast<std::int32_t>(root));  // <= sqrt(2^61) < 2^31
}

/// e^x. |err| <= 0.5 LSB + 2^-34 relative (<= 0.625 LSB everywhere).
/// Saturates to max() when e^x does not fit, returns 0 when e^x < 0.5 LSB.
/// Range reduction: e^x = 2^y, y = x log2(e) = n + i/16 + r, 2^y =
/// 2^n * table[i] * e^(r ln 2) with a degree-6 series for the last factor.
template <int F>
[[nodiscard]] constexpr fixed::Fixed<F> exp(fixed::Fixed<F> x) {
  using fixed::Fixed;
  namespace d = fixed_detail;
  constexpr d::i64 limit = d::i64{32} << F;  // e^32 > 2^31 >= max, e^-32 < 2^-31 <= LSB / 2
  const d::i64 raw = x.raw();
  if (raw >= limit) return Fixed<F>::max();
  if (raw <= -limit) return Fixed<F>{};
  const auto z = static_cast<d::i64>(d::log2e_q36(d::magnitude(x.raw()), F));  // < 2^42
  const d::Exp2Parts p = d::exp2_q36(raw < 0 ? -z : z);
  const int e = p.exponent + F;  // result raw = m * 2^(e - 62), m in [2^62, 2^63]
  if (e >= 31) return Fixed<F>::max();
  const d::u64 q = d::scale_round(p.mantissa, e);
  if (q > d::u64{0x7fffffff}) return Fixed<F>::max();
  return Fixed<F>::from_raw(static_cast<std::int32_t>(q));
}

/// Hyperbolic tangent: tanh(x) = (1 - e) / (1 + e), e = e^(-2|x|), sign restored
/// afterwards, so tanh(-x) == -tanh(x) exactly and |tanh(x)| <= 1.
/// |err| <= 0.5 LSB + 2^(F-31) LSB (e carried in Q(62-F), relative error < 2^-34).
template <int F>
[[nodiscard]] constexpr fixed::Fixed<F> tanh(fixed::Fixed<F> x) {
  using fixed::Fixed;
  namespace d = fixed_detail;
  constexpr Fixed<F> one = Fixed<F>::from_raw(Fixed<F>::one_raw);
  const d::u32 a = d::magnitude(x.raw());
  Fixed<F> t = one;  // 1 - tanh(16) < 2.6e-14 < 2^-31 <= LSB / 2
  if (d::u64{a} < (d::u64{16} << F)) {
    // -2|x| log2(e) in Q36: |x| read with one fractional bit less is 2|x| (< 32).
    const auto z = static_cast<d::i64>(d::log2e_q36(a, F - 1));
    const d::Exp2Parts p = d::exp2_q36(-z);  // exponent <= 0
    // e in Q(62-F): m * 2^(n - 62) * 2^(62 - F) = m * 2^(n - F), n - F <= -1.
    constexpr int k = 62 - F;
    const int sh = F - p.exponent;  // >= 1
    const d::u64 one_k = d::u64{1} << k;
    const d::u64 e_raw = sh >= 64 ? 0 : ((p.mantissa >> (sh - 1)) + 1) >> 1;
    const d::u64 e = e_raw > one_k ? one_k : e_raw;  // e <= 1 (guard only: m < 2^63 here)
    const d::u64 num = one_k - e;                    // (1 - e) 2^k, >= 0
    const d::u64 den = one_k + e;                    // (1 + e) 2^k, in [2^k, 2^(k+1)]
    // (num / den) * 2^F rounded: 2 num 2^F <= 2^63, so no overflow in u64.
    const d::u64 q = ((num << (F + 1)) + den) / (2 * den);  // <= 2^F
    t = Fixed<F>::from_raw(static_cast<std::int32_t>(q));
  }
  return x.raw() < 0 ? -t : t;
}

}  // namespace phalanx::math
