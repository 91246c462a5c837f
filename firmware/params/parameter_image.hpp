#pragma once
// The serialised form of one parameter set, for flash (and anything else that
// wants a self-checking blob of a Config).
//
//   offset size  field
//   0      4     magic           0x50584850 ("PHXP" in memory order)
//   4      2     schema_version  the Config's schema, given by the caller
//   6      2     format          layout of this header, kImageFormat (1)
//   8      4     payload_length  bytes of payload that follow the header
//   12     4     sequence        store sequence number (serial arithmetic)
//   16     4     payload_crc     CRC-32 (IEEE) of the payload bytes
//   20     4     header_crc      CRC-32 of bytes 0..19
//   24     ...   payload         the fields in visit_params order:
//                                float -> float32 LE, bool -> u8 0/1,
//                                enum -> u8 (index into its choices)
// All integers little-endian, whatever the host.
//
// Checks on deserialise, in order: magic (and format), header CRC, schema
// version, payload length, payload CRC, each value against its ParamMeta
// (NaN, [min, max], bool 0/1, enum < choice_count), Config::validate().
// (The header CRC is checked before the schema so that a corrupt header is
// reported as bad_crc, not as a schema mismatch.) On any failure the output
// Config is left untouched.
//
// Requirements on a Config: default-constructible as a literal type and
// visit_params declared constexpr, so that the payload size is a
// compile-time constant (it sizes the buffers; there is no heap).
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <type_traits>

#include "control/params/param.hpp"
#include "firmware/params/crc32.hpp"

namespace phalanx::firmware {

using control::ParamMeta;
using control::Validation;

/// Why a parameter set (serialised or in memory) was refused.
enum class ParamError : std::uint8_t {
  ok = 0,
  bad_magic,     // not an image (or an image format this firmware does not read)
  wrong_schema,  // an image of another schema version
  bad_length,    // payload length differs from this Config's, or the buffer is short
  bad_crc,       // header or payload CRC mismatch (field says which)
  out_of_range,  // a value outside its ParamMeta range / not a choice / NaN
  invalid,       // Config::validate() refused it (cross-field)
};

[[nodiscard]] constexpr std::string_view to_string(ParamError e) {
  switch (e) {
    case ParamError::ok:
      return "ok";
    case ParamError::bad_magic:
      return "bad_magic";
    case ParamError::wrong_schema:
      return "wrong_schema";
    case ParamError::bad_length:
      return "bad_length";
    case ParamError::bad_crc:
      return "bad_crc";
    case ParamError::out_of_range:
      return "out_of_range";
    case ParamError::invalid:
      return "invalid";
  }
  return "?";
}

/// Outcome of a check: the code, the offending field (ParamMeta name, or
/// "magic"/"header"/"payload"/... for the header), the innermost group it
/// sits in ("" at top level) and a human-readable detail. Static strings only.
struct [[nodiscard]] ParamResult {
  ParamError error = ParamError::ok;
  std::string_view field;
  std::string_view group;
  std::string_view detail;

  [[nodiscard]] constexpr bool ok() const { return error == ParamError::ok; }
  [[nodiscard]] static constexpr ParamResult pass() { return {}; }
  [[nodiscard]] static constexpr ParamResult fail(ParamError e, std::string_view field, std::string_view detail,
                                                  std::string_view group = {}) {
    return {e, field, group, detail};
  }
};

inline constexpr std::uint32_t kImageMagic = 0x50584850U;
inline constexpr std::uint16_t kImageFormat = 1;
inline constexpr std::size_t kImageHeaderSize = 24;

struct ImageHeader {
  std::uint32_t magic = kImageMagic;
  std::uint16_t schema_version = 0;
  std::uint16_t format = kImageFormat;
  std::uint32_t payload_length = 0;
  std::uint32_t sequence = 0;
  std::uint32_t payload_crc = 0;
  std::uint32_t header_crc = 0;  // filled by encode_header
};

namespace detail {

constexpr void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFFU);
  p[1] = static_cast<std::uint8_t>(v >> 8U);
}
constexpr void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU);
}
[[nodiscard]] constexpr std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8U));
}
[[nodiscard]] constexpr std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8U) |
         (static_cast<std::uint32_t>(p[2]) << 16U) | (static_cast<std::uint32_t>(p[3]) << 24U);
}

// --- visitors ---------------------------------------------------------------

struct SizeCounter {
  std::size_t bytes = 0;
  constexpr void operator()(const ParamMeta&, const float&) { bytes += 4; }
  constexpr void operator()(const ParamMeta&, const bool&) { bytes += 1; }
  template <typename E>
  requires std::is_enum_v<E>
  constexpr void operator()(const ParamMeta&, const E&) { bytes += 1; }
  template <typename C>
  constexpr void group(std::string_view, const C& sub) {
    C::visit_params(sub, *this);
  }
};

template <typename Config>
[[nodiscard]] constexpr std::size_t compute_payload_size() {
  const Config cfg{};
  SizeCounter counter{};
  Config::visit_params(cfg, counter);
  return counter.bytes;
}

struct Writer {
  std::uint8_t* p;
  void operator()(const ParamMeta&, const float& v) {
    put_u32(p, std::bit_cast<std::uint32_t>(v));
    p += 4;
  }
  void operator()(const ParamMeta&, const bool& v) { *p++ = v ? 1U : 0U; }
  template <typename E>
  requires std::is_enum_v<E>
  void operator()(const ParamMeta&, const E& v) {
    *p++ = static_cast<std::uint8_t>(static_cast<std::underlying_type_t<E>>(v));
  }
  template <typename C>
  void group(std::string_view, const C& sub) {
    C::visit_params(sub, *this);
  }
};

// Decodes bytes into a Config. Refuses only what cannot be stored in the field
// type without undefined behaviour (bool not 0/1, enum not a choice); float
// ranges are checked afterwards by RangeCheck on the decoded Config.
struct Reader {
  const std::uint8_t* p;
  ParamResult result{};
  std::string_view group_name{};

  void operator()(const ParamMeta&, float& v) {
    v = std::bit_cast<float>(get_u32(p));
    p += 4;
  }
  void operator()(const ParamMeta& m, bool& v) {
    const std::uint8_t raw = *p++;
    if (raw > 1U) {
      if (result.ok()) result = ParamResult::fail(ParamError::out_of_range, m.name, "bool not 0 or 1", group_name);
      return;
    }
    v = raw != 0U;
  }
  template <typename E>
  requires std::is_enum_v<E>
  void operator()(const ParamMeta& m, E& v) {
    const std::uint8_t raw = *p++;
    if (raw >= m.choice_count) {
      if (result.ok())
        result = ParamResult::fail(ParamError::out_of_range, m.name, "not one of its choices", group_name);
      return;
    }
    v = static_cast<E>(static_cast<std::underlying_type_t<E>>(raw));
  }
  template <typename C>
  void group(std::string_view name, C& sub) {
    const std::string_view outer = group_name;
    group_name = name;
    C::visit_params(sub, *this);
    group_name = outer;
  }
};

// Ranges of every field (recursively), reporting field and group; the
// in-memory counterpart of what Reader refuses for bool and enum.
struct RangeCheck {
  ParamResult result{};
  std::string_view group_name{};

  void operator()(const ParamMeta& m, const float& v) {
    if (!result.ok()) return;
    if (__builtin_isnan(v)) {
      result = ParamResult::fail(ParamError::out_of_range, m.name, "not a number", group_name);
    } else if (v < m.min) {
      result = ParamResult::fail(ParamError::out_of_range, m.name, "below its minimum", group_name);
    } else if (v > m.max) {
      result = ParamResult::fail(ParamError::out_of_range, m.name, "above its maximum", group_name);
    }
  }
  void operator()(const ParamMeta&, const bool&) {}  // a bool in memory is always 0 or 1
  template <typename E>
  requires std::is_enum_v<E>
  void operator()(const ParamMeta& m, const E& v) {
    if (!result.ok()) return;
    const auto i = static_cast<std::underlying_type_t<E>>(v);
    if (i < 0 || static_cast<unsigned>(i) >= m.choice_count) {
      result = ParamResult::fail(ParamError::out_of_range, m.name, "not one of its choices", group_name);
    }
  }
  template <typename C>
  void group(std::string_view name, const C& sub) {
    if (!result.ok()) return;
    const std::string_view outer = group_name;
    group_name = name;
    C::visit_params(sub, *this);
    group_name = outer;
  }
};

}  // namespace detail

/// A Config the image code can size at compile time.
template <typename Config>
concept SerialisableConfig = std::is_default_constructible_v<Config> && std::is_copy_assignable_v<Config> &&
    requires(const Config& c) {
  { c.validate() } -> std::convertible_to<Validation>;
  typename std::integral_constant<std::size_t, detail::compute_payload_size<Config>()>;
};

/// Payload bytes of a Config (compile-time).
template <typename Config>
inline constexpr std::size_t payload_size_v = [] {
  static_assert(SerialisableConfig<Config>,
                "Config must be default-constructible as a literal type, have validate(), and declare "
                "`template <class Self, class V> static constexpr void visit_params(Self&, V&)`");
  return detail::compute_payload_size<Config>();
}();

/// Header + payload bytes of a Config (compile-time).
template <typename Config>
inline constexpr std::size_t image_size_v = kImageHeaderSize + payload_size_v<Config>;

template <typename Config>
using ImageBuffer = std::array<std::uint8_t, image_size_v<Config>>;

/// Ranges (ParamMeta) of every field, then Config::validate(). What commit()
/// and store() check, and the last two steps of deserialise().
template <typename Config>
[[nodiscard]] ParamResult check_config(const Config& cfg) {
  detail::RangeCheck range{};
  Config::visit_params(cfg, range);
  if (!range.result.ok()) return range.result;
  const Validation v = cfg.validate();
  if (!v.ok()) return ParamResult::fail(ParamError::invalid, v.field, v.reason);
  return ParamResult::pass();
}

/// Writes the 24 header bytes (computing header_crc).
inline void encode_header(ImageHeader h, std::uint8_t* out) {
  detail::put_u32(out + 0, h.magic);
  detail::put_u16(out + 4, h.schema_version);
  detail::put_u16(out + 6, h.format);
  detail::put_u32(out + 8, h.payload_length);
  detail::put_u32(out + 12, h.sequence);
  detail::put_u32(out + 16, h.payload_crc);
  detail::put_u32(out + 20, crc32(out, 20));
}

/// Decodes and checks magic, format and header CRC (not schema or length).
/// `bytes` must hold at least kImageHeaderSize bytes.
[[nodiscard]] inline ParamResult decode_header(const std::uint8_t* bytes, ImageHeader& h) {
  h.magic = detail::get_u32(bytes + 0);
  h.schema_version = detail::get_u16(bytes + 4);
  h.format = detail::get_u16(bytes + 6);
  h.payload_length = detail::get_u32(bytes + 8);
  h.sequence = detail::get_u32(bytes + 12);
  h.payload_crc = detail::get_u32(bytes + 16);
  h.header_crc = detail::get_u32(bytes + 20);
  if (h.magic != kImageMagic) return ParamResult::fail(ParamError::bad_magic, "magic", "not a parameter image");
  if (h.format != kImageFormat) return ParamResult::fail(ParamError::bad_magic, "format", "unknown image format");
  if (crc32(bytes, 20) != h.header_crc) return ParamResult::fail(ParamError::bad_crc, "header", "header CRC mismatch");
  return ParamResult::pass();
}

/// Serialises cfg (whatever its values: checking is the caller's business)
/// into out: header then payload. Always writes image_size_v<Config> bytes.
template <typename Config>
void serialize(const Config& cfg, std::uint16_t schema_version, std::uint32_t sequence,
               std::span<std::uint8_t, image_size_v<Config>> out) {
  detail::Writer writer{out.data() + kImageHeaderSize};
  Config::visit_params(cfg, writer);
  ImageHeader h{};
  h.schema_version = schema_version;
  h.payload_length = static_cast<std::uint32_t>(payload_size_v<Config>);
  h.sequence = sequence;
  h.payload_crc = crc32(out.data() + kImageHeaderSize, payload_size_v<Config>);
  encode_header(h, out.data());
}

/// Checks and decodes an image (see the top of this file for the order).
/// `image` may be longer than the image. On success `out` holds the set and
/// `header` (if given) the decoded header; on failure `out` is untouched
/// (`header` is filled whenever the header itself passed its CRC).
template <typename Config>
[[nodiscard]] ParamResult deserialize(std::span<const std::uint8_t> image, std::uint16_t expected_schema, Config& out,
                                      ImageHeader* header = nullptr) {
  if (image.size() < kImageHeaderSize)
    return ParamResult::fail(ParamError::bad_length, "header", "buffer shorter than a header");
  ImageHeader h{};
  if (const ParamResult r = decode_header(image.data(), h); !r.ok()) return r;
  if (header != nullptr) *header = h;
  if (h.schema_version != expected_schema) {
    return ParamResult::fail(ParamError::wrong_schema, "schema_version", "image of another schema version");
  }
  if (h.payload_length != payload_size_v<Config> || image.size() - kImageHeaderSize < payload_size_v<Config>) {
    return ParamResult::fail(ParamError::bad_length, "payload_length", "payload length differs from this schema's");
  }
  const std::uint8_t* payload = image.data() + kImageHeaderSize;
  if (crc32(payload, payload_size_v<Config>) != h.payload_crc) {
    return ParamResult::fail(ParamError::bad_crc, "payload", "payload CRC mismatch");
  }
  Config candidate = out;  // every field is overwritten by the reader
  detail::Reader reader{payload};
  Config::visit_params(candidate, reader);
  if (!reader.result.ok()) return reader.result;
  if (const ParamResult r = check_config(candidate); !r.ok()) return r;
  out = candidate;
  return ParamResult::pass();
}

}  // namespace phalanx::firmware
