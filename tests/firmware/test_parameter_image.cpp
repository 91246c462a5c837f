#include "firmware/params/parameter_image.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>

#include "params_test_config.hpp"

namespace {
using namespace phalanx::firmware;
using phalanx::test::numbered_config;
using phalanx::test::Shape;
using phalanx::test::TestConfig;

constexpr std::uint16_t kSchema = 7;

// 5 floats (kp, kd, gain, window.lo, window.hi) + bool + enum.
static_assert(payload_size_v<TestConfig> == 5 * 4 + 1 + 1);
static_assert(image_size_v<TestConfig> == kImageHeaderSize + 22);

ImageBuffer<TestConfig> image_of(const TestConfig& c, std::uint32_t seq = 1, std::uint16_t schema = kSchema) {
  ImageBuffer<TestConfig> buf{};
  serialize(c, schema, seq, std::span<std::uint8_t, image_size_v<TestConfig>>(buf));
  return buf;
}

// Re-seals a modified payload (payload CRC, then header CRC) so that only
// the value checks can catch it.
void reseal(ImageBuffer<TestConfig>& buf) {
  ImageHeader h{};
  ASSERT_TRUE(decode_header(buf.data(), h).ok());
  h.payload_crc = crc32(buf.data() + kImageHeaderSize, payload_size_v<TestConfig>);
  encode_header(h, buf.data());
}

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8U |
         static_cast<std::uint32_t>(p[2]) << 16U | static_cast<std::uint32_t>(p[3]) << 24U;
}

TEST(ParameterImage, RoundTrip) {
  const TestConfig in = numbered_config(5);
  const auto buf = image_of(in, 42);
  TestConfig out{};
  ImageHeader h{};
  const ParamResult r = deserialize(std::span<const std::uint8_t>(buf), kSchema, out, &h);
  ASSERT_TRUE(r.ok()) << to_string(r.error) << " " << r.field;
  EXPECT_EQ(out, in);
  EXPECT_EQ(h.sequence, 42U);
  EXPECT_EQ(h.schema_version, kSchema);
  EXPECT_EQ(h.payload_length, payload_size_v<TestConfig>);
}

TEST(ParameterImage, LayoutIsLittleEndianInVisitOrder) {
  TestConfig c{};
  c.kp = 1.5F;
  c.kd = 0.25F;
  c.gain = -2.0F;
  c.enabled = true;
  c.shape = Shape::hard;
  c.window.lo = -0.5F;
  c.window.hi = 0.75F;
  const auto buf = image_of(c, 0x01020304U);
  EXPECT_EQ(le32(&buf[0]), kImageMagic);
  EXPECT_EQ(buf[0], 'P');
  EXPECT_EQ(buf[4], kSchema);
  EXPECT_EQ(buf[5], 0);
  EXPECT_EQ(buf[6], kImageFormat);
  EXPECT_EQ(le32(&buf[8]), 22U);
  EXPECT_EQ(le32(&buf[12]), 0x01020304U);
  const std::uint8_t* p = &buf[kImageHeaderSize];
  EXPECT_EQ(le32(p + 0), std::bit_cast<std::uint32_t>(1.5F));
  EXPECT_EQ(le32(p + 4), std::bit_cast<std::uint32_t>(0.25F));
  EXPECT_EQ(le32(p + 8), std::bit_cast<std::uint32_t>(-2.0F));
  EXPECT_EQ(p[12], 1);  // enabled
  EXPECT_EQ(p[13], 2);  // shape = hard
  EXPECT_EQ(le32(p + 14), std::bit_cast<std::uint32_t>(-0.5F));
  EXPECT_EQ(le32(p + 18), std::bit_cast<std::uint32_t>(0.75F));
  EXPECT_EQ(le32(&buf[16]), crc32(p, 22));
  EXPECT_EQ(le32(&buf[20]), crc32(buf.data(), 20));
}

// Every refusal leaves the output untouched.
class Refusal : public ::testing::Test {
 protected:
  void expect_refused(const ImageBuffer<TestConfig>& buf, ParamError want, std::string_view field,
                      std::size_t len = image_size_v<TestConfig>) {
    TestConfig out = sentinel_;
    const ParamResult r = deserialize(std::span<const std::uint8_t>(buf.data(), len), kSchema, out);
    EXPECT_EQ(r.error, want) << "got " << to_string(r.error) << " field " << r.field;
    EXPECT_EQ(r.field, field);
    EXPECT_FALSE(r.detail.empty());
    EXPECT_EQ(out, sentinel_) << "output changed on refusal";
  }
  TestConfig sentinel_ = numbered_config(3);
  TestConfig good_ = numbered_config(9);
};

TEST_F(Refusal, BadMagic) {
  auto buf = image_of(good_);
  buf[0] ^= 0x01U;
  expect_refused(buf, ParamError::bad_magic, "magic");
  auto erased = buf;
  erased.fill(0xFF);
  expect_refused(erased, ParamError::bad_magic, "magic");
}

TEST_F(Refusal, UnknownFormat) {
  auto buf = image_of(good_);
  buf[6] = 9;
  expect_refused(buf, ParamError::bad_magic, "format");
}

TEST_F(Refusal, HeaderCrc) {
  auto buf = image_of(good_);
  buf[12] ^= 0x80U;  // sequence bit
  expect_refused(buf, ParamError::bad_crc, "header");
}

TEST_F(Refusal, WrongSchema) {
  expect_refused(image_of(good_, 1, kSchema + 1), ParamError::wrong_schema, "schema_version");
}

TEST_F(Refusal, BadLength) {
  // Header claims a longer payload (resealed so that only the length is wrong).
  auto buf = image_of(good_);
  ImageHeader h{};
  ASSERT_TRUE(decode_header(buf.data(), h).ok());
  h.payload_length += 4;
  encode_header(h, buf.data());
  expect_refused(buf, ParamError::bad_length, "payload_length");
  // Truncated buffer.
  expect_refused(image_of(good_), ParamError::bad_length, "payload_length", image_size_v<TestConfig> - 1);
  expect_refused(image_of(good_), ParamError::bad_length, "header", kImageHeaderSize - 1);
}

TEST_F(Refusal, BadPayloadCrcEveryBit) {
  const auto good = image_of(good_);
  for (std::size_t byte = kImageHeaderSize; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto buf = good;
      buf[byte] = static_cast<std::uint8_t>(buf[byte] ^ (1U << bit));
      expect_refused(buf, ParamError::bad_crc, "payload");
    }
  }
}

TEST_F(Refusal, OutOfRangeFloat) {
  TestConfig c = good_;
  c.kp = 2.0e3F;  // max 1e3
  auto buf = image_of(c);
  expect_refused(buf, ParamError::out_of_range, "kp");
  TestConfig out = sentinel_;
  const ParamResult r = deserialize(std::span<const std::uint8_t>(buf), kSchema, out);
  EXPECT_EQ(r.detail, "above its maximum");
  EXPECT_EQ(r.group, "");
}

TEST_F(Refusal, OutOfRangeInNestedGroup) {
  TestConfig c = good_;
  c.window.lo = -4.0F;  // min -3
  auto buf = image_of(c);
  expect_refused(buf, ParamError::out_of_range, "lo");
  TestConfig out{};
  EXPECT_EQ(deserialize(std::span<const std::uint8_t>(buf), kSchema, out).group, "window");
}

TEST_F(Refusal, NanAndInfinity) {
  TestConfig c = good_;
  c.gain = std::numeric_limits<float>::quiet_NaN();
  expect_refused(image_of(c), ParamError::out_of_range, "gain");
  c.gain = std::numeric_limits<float>::infinity();
  expect_refused(image_of(c), ParamError::out_of_range, "gain");
}

TEST_F(Refusal, BoolNotZeroOrOne) {
  auto buf = image_of(good_);
  buf[kImageHeaderSize + 12] = 2;
  reseal(buf);
  expect_refused(buf, ParamError::out_of_range, "enabled");
}

TEST_F(Refusal, EnumNotAChoice) {
  auto buf = image_of(good_);
  buf[kImageHeaderSize + 13] = 3;
  reseal(buf);
  expect_refused(buf, ParamError::out_of_range, "shape");
}

TEST_F(Refusal, CrossFieldInvalid) {
  TestConfig c = good_;
  c.kd = c.kp + 1.0F;  // each in range, kd > kp
  expect_refused(image_of(c), ParamError::invalid, "kd");
  TestConfig w = good_;
  w.window.lo = 1.0F;
  w.window.hi = 0.5F;
  expect_refused(image_of(w), ParamError::invalid, "hi");
}

TEST(CheckConfig, InMemory) {
  TestConfig c{};
  EXPECT_TRUE(check_config(c).ok());
  c.kd = -1.0F;
  EXPECT_EQ(check_config(c).error, ParamError::out_of_range);
  c = TestConfig{};
  c.shape = static_cast<Shape>(5);
  EXPECT_EQ(check_config(c).error, ParamError::out_of_range);
  EXPECT_EQ(check_config(c).field, "shape");
  c = TestConfig{};
  c.kd = 8.0F;  // > kp 7.2
  EXPECT_EQ(check_config(c).error, ParamError::invalid);
}

// A Config whose visit_params is not constexpr is not serialisable (the
// static_assert in payload_size_v names the fix).
struct NotConstexprConfig {
  float x = 0.0F;
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(phalanx::control::ParamMeta{"x", "", 0.0F, 1.0F, ""}, self.x);
  }
  [[nodiscard]] phalanx::control::Validation validate() const { return {}; }
};
static_assert(!SerialisableConfig<NotConstexprConfig>);
static_assert(SerialisableConfig<TestConfig>);

}  // namespace
