// Fixed-size Eigen matrices of Fixed<F>: operations compile, agree with double
// Eigen within the rounding bound, never allocate.
#define EIGEN_RUNTIME_NO_MALLOC 1
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>  // .cross()
#include <Eigen/LU>        // .inverse()
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ostream>

#include "control/fixed/eigen_support.hpp"
#include "control/scalar/math.hpp"

// Test-only printing (control/ has no iostream): lets gtest and Eigen's
// operator<< show values on failure.
namespace phalanx::fixed {
template <int F>
std::ostream& operator<<(std::ostream& os, Fixed<F> x) {
  return os << x.to_double() << " (raw " << x.raw() << ")";
}
}  // namespace phalanx::fixed

namespace {

using phalanx::fixed::Fixed;
using phalanx::fixed::Q16;

using M2 = Eigen::Matrix<Q16, 2, 2>;
using M3 = Eigen::Matrix<Q16, 3, 3>;
using V2 = Eigen::Matrix<Q16, 2, 1>;
using V3 = Eigen::Matrix<Q16, 3, 1>;
using M3d = Eigen::Matrix<double, 3, 3>;

static_assert(sizeof(V3) == 3 * sizeof(Q16), "fixed-size storage is inline");
static_assert(sizeof(M2) == 4 * sizeof(Q16));
static_assert(Eigen::NumTraits<Q16>::IsComplex == 0 && Eigen::NumTraits<Q16>::IsInteger == 0);
static_assert(Eigen::NumTraits<Q16>::IsSigned == 1 && Eigen::NumTraits<Q16>::RequireInitialization == 0);
static_assert(Eigen::NumTraits<Q16>::epsilon() == Q16::epsilon());
static_assert(Eigen::NumTraits<Q16>::highest() == Q16::max());
static_assert(Eigen::NumTraits<Q16>::lowest() == Q16::lowest());
static_assert(Eigen::NumTraits<Fixed<24>>::epsilon().raw() == 1);

/// Guard: any heap allocation inside this scope aborts (Eigen's runtime check).
struct NoMalloc {
  NoMalloc() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMalloc() { Eigen::internal::set_is_malloc_allowed(true); }
  NoMalloc(const NoMalloc&) = delete;
  NoMalloc& operator=(const NoMalloc&) = delete;
};

struct Rng {
  std::uint64_t s = 0x853c49e6748fea9bULL;
  std::uint64_t next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
  /// Uniform in (-range, range), already a Q16 value.
  Q16 value(int range) {
    const auto span = static_cast<std::uint64_t>(2 * range) << 16;
    return Q16::from_raw(
        static_cast<std::int32_t>(static_cast<std::int64_t>(next() % span) - (std::int64_t{range} << 16)));
  }
};

template <int R, int C>
Eigen::Matrix<double, R, C> to_double(const Eigen::Matrix<Q16, R, C>& m) {
  return m.template cast<double>();
}

constexpr double kLsb = 1.0 / 65536;

TEST(FixedEigen, ConstructionZeroIdentity) {
  NoMalloc guard;
  M2 a;
  a << Q16(1), Q16(2), Q16(3), Q16(4);
  EXPECT_EQ(a(0, 1), Q16(2));
  EXPECT_EQ(a(1, 0), Q16(3));
  const M2 z = M2::Zero();
  const M3 i = M3::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(i(r, c), Q16(r == c ? 1 : 0));
  EXPECT_EQ(z, M2::Constant(Q16(0)));
  EXPECT_TRUE(z.isZero());
  const V3 v(Q16(1), Q16(-2), Q16(0.5));
  EXPECT_EQ(v.y(), Q16(-2));
  EXPECT_EQ(V3::Ones().sum(), Q16(3));
  const Eigen::Matrix<Q16, 2, 2> from_double = (Eigen::Matrix2d() << 0.5, -1.25, 3, 1e9).finished().cast<Q16>();
  EXPECT_EQ(from_double(0, 1), Q16(-1.25));
  EXPECT_EQ(from_double(1, 1), Q16::max());  // conversions saturate element-wise too
}

TEST(FixedEigen, ElementwiseAndReductions) {
  NoMalloc guard;
  const V3 a(Q16(1.5), Q16(-2), Q16(0.25));
  const V3 b(Q16(-0.5), Q16(4), Q16(2));
  EXPECT_EQ(a + b, V3(Q16(1), Q16(2), Q16(2.25)));
  EXPECT_EQ(a - b, V3(Q16(2), Q16(-6), Q16(-1.75)));
  EXPECT_EQ(-a, V3(Q16(-1.5), Q16(2), Q16(-0.25)));
  EXPECT_EQ(Q16(2) * a, V3(Q16(3), Q16(-4), Q16(0.5)));
  EXPECT_EQ(a * Q16(2), Q16(2) * a);
  EXPECT_EQ(a / Q16(2), V3(Q16(0.75), Q16(-1), Q16(0.125)));
  EXPECT_EQ(a.cwiseAbs(), V3(Q16(1.5), Q16(2), Q16(0.25)));
  EXPECT_EQ(a.cwiseAbs().maxCoeff(), Q16(2));
  EXPECT_EQ(a.maxCoeff(), Q16(1.5));
  EXPECT_EQ(a.minCoeff(), Q16(-2));
  EXPECT_EQ(a.cwiseProduct(b), V3(Q16(-0.75), Q16(-8), Q16(0.5)));
  EXPECT_EQ(a.dot(b), Q16(-0.75 - 8 + 0.5));
  EXPECT_EQ(a.squaredNorm(), Q16(2.25 + 4 + 0.0625));
  EXPECT_EQ(V2(Q16(3), Q16(4)).norm(), Q16(5));  // sqrt via ADL
  EXPECT_EQ(a.sum(), Q16(-0.25));
  EXPECT_EQ(a.cwiseMax(b), V3(Q16(1.5), Q16(4), Q16(2)));
  EXPECT_EQ(a.cwiseMin(b), V3(Q16(-0.5), Q16(-2), Q16(0.25)));
  EXPECT_TRUE(a.allFinite());
  EXPECT_FALSE(a.hasNaN());
  EXPECT_TRUE(a.isApprox(a));
  V3 c = a;
  c += b;
  c -= b;
  EXPECT_EQ(c, a);
  c *= Q16(-1);
  EXPECT_EQ(c, -a);
  EXPECT_EQ(a.cross(b), V3(Q16(-2 * 2 - 0.25 * 4), Q16(0.25 * -0.5 - 1.5 * 2), Q16(1.5 * 4 - (-2) * -0.5)));
}

TEST(FixedEigen, ScalarOpsSaturate) {
  NoMalloc guard;
  const V3 big = V3::Constant(Q16(30000));
  EXPECT_EQ(big + big, V3::Constant(Q16::max()));
  EXPECT_EQ(-big - big, V3::Constant(Q16::lowest()));
  EXPECT_EQ(big.squaredNorm(), Q16::max());
  EXPECT_EQ((Q16(2) * big).maxCoeff(), Q16::max());
  EXPECT_EQ(big.cwiseAbs().maxCoeff(), Q16(30000));
}

// Each entry of A*B is a sum of n products, each rounded by <= 0.5 LSB; the
// sums are exact as long as nothing saturates: |err| <= n/2 LSB.
template <int N>
double product_sweep(int trials, int range) {
  using MQ = Eigen::Matrix<Q16, N, N>;
  using VQ = Eigen::Matrix<Q16, N, 1>;
  Rng rng;
  double worst = 0;
  for (int t = 0; t < trials; ++t) {
    MQ a, b;
    VQ v;
    for (int i = 0; i < N; ++i) {
      v(i) = rng.value(range);
      for (int j = 0; j < N; ++j) {
        a(i, j) = rng.value(range);
        b(i, j) = rng.value(range);
      }
    }
    MQ ab;
    VQ av;
    {
      NoMalloc guard;
      ab = a * b;
      av = a * v;
    }
    const auto abd = (to_double(a) * to_double(b)).eval();
    const auto avd = (to_double(a) * to_double(v)).eval();
    const double e1 = (to_double(ab) - abd).cwiseAbs().maxCoeff() / kLsb;
    const double e2 = (to_double(av) - avd).cwiseAbs().maxCoeff() / kLsb;
    EXPECT_LE(e1, 0.5 * N + 1e-9) << "trial " << t;
    EXPECT_LE(e2, 0.5 * N + 1e-9) << "trial " << t;
    worst = std::fmax(worst, std::fmax(e1, e2));
  }
  return worst;
}
TEST(FixedEigen, Products2x2AgainstDouble) {
  const double w = product_sweep<2>(20000, 100);  // |entries| < 100: |sums| < 2e4 fit
  std::printf("2x2 products: max |err| = %.6f LSB (bound 1.0)\n", w);
}
TEST(FixedEigen, Products3x3AgainstDouble) {
  const double w = product_sweep<3>(20000, 100);  // |sums| < 3e4 fit
  std::printf("3x3 products: max |err| = %.6f LSB (bound 1.5)\n", w);
  const double w_small = product_sweep<3>(20000, 2);
  std::printf("3x3 products, |x| < 2: max |err| = %.6f LSB\n", w_small);
}

TEST(FixedEigen, ProductSaturates) {
  NoMalloc guard;
  const M2 a = M2::Constant(Q16(200));
  const M2 p = a * a;  // 2 * 40000: every partial product already clips
  EXPECT_EQ(p, M2::Constant(Q16::max()));
  M2 m;
  m << Q16(200), Q16(-200), Q16(1), Q16(1);
  const V2 v(Q16(200), Q16(200));
  // clip(40000) + clip(-40000) = max + lowest = -1 LSB, not 0: each product
  // saturates before the sum (documented in eigen_support.hpp).
  EXPECT_EQ((m * v)(0), Q16::max() + Q16::lowest());
  EXPECT_EQ((m * v)(0), -Q16::epsilon());
  EXPECT_EQ((m * v)(1), Q16(400));
}

TEST(FixedEigen, TransposeAndMixedProducts) {
  NoMalloc guard;
  M3 a;
  a << Q16(1), Q16(2), Q16(3), Q16(-1), Q16(0.5), Q16(0), Q16(2), Q16(-2), Q16(1);
  const V3 x(Q16(1), Q16(-1), Q16(2));
  EXPECT_EQ(a * x, V3(Q16(5), Q16(-1.5), Q16(6)));
  EXPECT_EQ(x.transpose() * a, (a.transpose() * x).transpose());
  EXPECT_EQ((a * M3::Identity()), a);
  EXPECT_EQ((M3::Identity() * a), a);
  EXPECT_EQ((a.transpose()).transpose(), a);
  EXPECT_EQ((x * x.transpose()).trace(), x.squaredNorm());
  const Eigen::Matrix<Q16, 2, 3> top = a.topRows<2>();
  EXPECT_EQ((top * x), V2(Q16(5), Q16(-1.5)));
}

TEST(FixedEigen, Inverse2x2Exact) {
  NoMalloc guard;
  M2 t;
  t << Q16(1), Q16(-1), Q16(1), Q16(1);
  EXPECT_EQ(t.determinant(), Q16(2));
  const M2 ti = t.inverse();
  M2 expect;
  expect << Q16(0.5), Q16(0.5), Q16(-0.5), Q16(0.5);
  EXPECT_EQ(ti, expect);
  EXPECT_EQ(t * ti, M2::Identity());
  EXPECT_EQ(ti * t, M2::Identity());
}

TEST(FixedEigen, Inverse2x2General) {
  Rng rng;
  int checked = 0;
  double worst_ratio = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    M2 a;
    for (int i = 0; i < 4; ++i) a(i) = rng.value(4);
    const double det = to_double(a).determinant();
    if (std::fabs(det) < 0.5) continue;  // ill-conditioned in Q16: skip
    M2 ai;
    {
      NoMalloc guard;
      ai = a.inverse();
    }
    // Eigen: invdet = 1 / (a00 a11 - a10 a01), then each entry a_ij * invdet.
    // det: two rounded products, <= 1 LSB; 1/det: that error scaled by
    // 1/det^2, plus < 1 LSB truncation; each entry: |a_ij| times the invdet
    // error, plus 0.5 LSB rounding. Bound: amax (1/det^2 + 1) + 0.5 LSB.
    const double amax = to_double(a).cwiseAbs().maxCoeff();
    const double bound = amax * (1.01 / (det * det) + 1.0) + 0.5;
    const double err = (to_double(ai) - to_double(a).inverse()).cwiseAbs().maxCoeff() / kLsb;
    EXPECT_LE(err, bound) << "det " << det;
    worst_ratio = std::fmax(worst_ratio, err / bound);
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  std::printf("2x2 inverse: max err / bound = %.3f over %d matrices\n", worst_ratio, checked);
}

TEST(FixedEigen, OtherFormats) {
  using M2q24 = Eigen::Matrix<Fixed<24>, 2, 2>;
  using V2q8 = Eigen::Matrix<Fixed<8>, 2, 1>;
  NoMalloc guard;
  M2q24 r;
  r << Fixed<24>(0.6), Fixed<24>(-0.8), Fixed<24>(0.8), Fixed<24>(0.6);  // a rotation
  const M2q24 rrt = r * r.transpose();
  EXPECT_LE((rrt.cast<double>() - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(), 4 * std::ldexp(1.0, -24));
  M2q24 t;
  t << Fixed<24>(1), Fixed<24>(-1), Fixed<24>(1), Fixed<24>(1);
  EXPECT_EQ(t * t.inverse(), M2q24::Identity());
  const V2q8 v(Fixed<8>(1000), Fixed<8>(-2000.5));
  EXPECT_EQ(v.cwiseAbs().maxCoeff(), Fixed<8>(2000.5));
  EXPECT_EQ(v.dot(v), Fixed<8>(1000.0 * 1000 + 2000.5 * 2000.5));
  EXPECT_EQ((Fixed<8>(2) * v)(1), Fixed<8>(-4001));
}

TEST(FixedEigen, AdlHelpersAndOverloadsCoexist) {
  // Unqualified calls that see phalanx::math (ordinary lookup) and
  // phalanx::fixed (ADL) must not be ambiguous.
  using namespace phalanx::math;
  const Q16 x(-2.25);
  EXPECT_EQ(abs(x), Q16(2.25));
  EXPECT_EQ(sqrt(Q16(2.25)), Q16(1.5));
  EXPECT_EQ(Eigen::numext::abs(x), Q16(2.25));
  EXPECT_EQ(Eigen::numext::sqrt(Q16(2.25)), Q16(1.5));
  EXPECT_EQ(Eigen::numext::abs2(x), Q16(5.0625));
  EXPECT_EQ(Eigen::numext::real(x), x);
  EXPECT_EQ(Eigen::numext::imag(x), Q16(0));
  EXPECT_EQ(Eigen::numext::conj(x), x);
  EXPECT_TRUE((Eigen::numext::isfinite)(x));
  EXPECT_FALSE((Eigen::numext::isnan)(x));
  EXPECT_EQ(phalanx::fixed::exp(Q16(0)), Q16(1));
  EXPECT_EQ(phalanx::fixed::tanh(Q16(0)), Q16(0));
}

}  // namespace
