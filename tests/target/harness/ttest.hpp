#pragma once
// ttest: a minimal Unity-style test harness for the target (no heap, no
// exceptions, no printf).
//
//   TEST(fixed_mul_rounds) {
//     ASSERT_EQ(q.raw(), 98304);
//     ASSERT_NEAR(y, 1.5F, 1e-6);
//   }
//
// TEST(name) defines a function and registers it, from a static
// constructor, in a fixed-capacity static table (kMaxTests); the runner
// (ttest_main.cpp) runs them in registration order and prints one line per
// test and the summary `N passed, N failed`; the exit status is the number
// of failures. An ASSERT that fails records file:line and a message and
// returns from the test function (so ASSERTs belong in the TEST body itself,
// not in helpers it calls).
#include <cstdint>
#include <type_traits>

#include "board/qemu_common/target_io.hpp"

namespace phalanx::ttest {

using TestFn = void (*)();
inline constexpr int kMaxTests = 128;

struct Registrar {
  Registrar(const char* name, TestFn fn);
};

/// Marks the running test failed and returns its message line to fill.
target::Line& failure(const char* file, int line);

template <typename T>
void put(target::Line& m, const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    m.text(v ? "true" : "false");
  } else if constexpr (std::is_enum_v<T>) {
    m.dec(static_cast<std::int64_t>(v));
  } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
    m.dec(static_cast<std::int64_t>(v));
  } else if constexpr (std::is_integral_v<T>) {
    m.udec(static_cast<std::uint64_t>(v));
  } else if constexpr (std::is_floating_point_v<T>) {
    m.real(static_cast<double>(v), 6);
  } else if constexpr (std::is_pointer_v<T>) {
    m.hex(static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(v)));
  } else if constexpr (requires {
                         v.raw();
                         static_cast<double>(v);
                       }) {  // Q-format
    m.real(static_cast<double>(v), 6).text(" (raw ").dec(static_cast<std::int64_t>(v.raw())).ch(')');
  } else {
    m.text("<value>");
  }
}

inline double abs_diff(double a, double b) { return a > b ? a - b : b - a; }

}  // namespace phalanx::ttest

#define TTEST_CAT2(a, b) a##b
#define TTEST_CAT(a, b) TTEST_CAT2(a, b)

#define TEST(name)                                                                    \
  static void ttest_fn_##name();                                                      \
  static const ::phalanx::ttest::Registrar ttest_reg_##name{#name, &ttest_fn_##name}; \
  static void ttest_fn_##name()

#define ASSERT_TRUE(cond)                                                           \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      ::phalanx::ttest::failure(__FILE__, __LINE__).text("ASSERT_TRUE(" #cond ")"); \
      return;                                                                       \
    }                                                                               \
  } while (0)

#define ASSERT_FALSE(cond)                                                           \
  do {                                                                               \
    if (cond) {                                                                      \
      ::phalanx::ttest::failure(__FILE__, __LINE__).text("ASSERT_FALSE(" #cond ")"); \
      return;                                                                        \
    }                                                                                \
  } while (0)

#define ASSERT_EQ(a, b)                                              \
  do {                                                               \
    const auto& ttest_a = (a);                                       \
    const auto& ttest_b = (b);                                       \
    if (!(ttest_a == ttest_b)) {                                     \
      auto& ttest_m = ::phalanx::ttest::failure(__FILE__, __LINE__); \
      ttest_m.text("ASSERT_EQ(" #a ", " #b "): ");                   \
      ::phalanx::ttest::put(ttest_m, ttest_a);                       \
      ttest_m.text(" != ");                                          \
      ::phalanx::ttest::put(ttest_m, ttest_b);                       \
      return;                                                        \
    }                                                                \
  } while (0)

/// |a - b| <= tol, compared in double (a NaN never passes).
#define ASSERT_NEAR(a, b, tol)                                                     \
  do {                                                                             \
    const double ttest_a = static_cast<double>(a);                                 \
    const double ttest_b = static_cast<double>(b);                                 \
    const double ttest_t = static_cast<double>(tol);                               \
    if (!(::phalanx::ttest::abs_diff(ttest_a, ttest_b) <= ttest_t)) {              \
      auto& ttest_m = ::phalanx::ttest::failure(__FILE__, __LINE__);               \
      ttest_m.text("ASSERT_NEAR(" #a ", " #b "): ").real(ttest_a, 6).text(" vs "); \
      ttest_m.real(ttest_b, 6).text(", tolerance ").real(ttest_t, 6);              \
      return;                                                                      \
    }                                                                              \
  } while (0)
