#pragma once
// The parameter set in the manufacturer range of the object dictionary
// (docs/canopen.md, "Parameters"): generated at compile time from the set's
// own description (visit_params), so that a parameter added to a Config
// appears in the dictionary, the EDS and the tests without another edit.
//
//   index  0x2000 + k for the k-th group (pre-order: a group before its
//          subgroups, the root not counted) that holds parameters directly;
//   sub    1..n, the group's own parameters in visiting order (sub 0 = n);
//   type   float -> REAL32, bool -> BOOLEAN, enum -> UNSIGNED8 (choice index).
//
// The tables (entries, groups, dotted names) are constexpr arrays of exact
// size, built by two visiting passes in a consteval function over scratch
// arrays of generous fixed bounds that never reach the image. Access to one
// field goes through the same visitor, counting to the entry's ordinal:
// linear in the number of parameters, which is fine on the SDO path.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <type_traits>

#include "control/params/param.hpp"
#include "firmware/app/finger_params.hpp"
#include "firmware/canopen/cia301.hpp"

namespace phalanx::canopen {

inline constexpr std::uint16_t kParameterIndexFirst = 0x2000;
inline constexpr std::uint16_t kParameterIndexLast = 0x20FF;

enum class ParamType : std::uint8_t { real32, boolean, choice };

/// One parameter as a dictionary entry.
struct ParamEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  ParamType type = ParamType::real32;
  control::ParamMeta meta{};
  float default_value = 0.0F;        // bool: 0/1, enum: choice index
  std::uint16_t ordinal = 0;         // position in visiting order
  std::uint16_t payload_offset = 0;  // byte offset in the image payload
  std::uint16_t name_begin = 0;      // full dotted name in the name table
  std::uint16_t name_size = 0;
  std::uint16_t group_size = 0;  // the first group_size chars of the name: the dotted group

  [[nodiscard]] constexpr DataType data_type() const {
    switch (type) {
      case ParamType::real32:
        return DataType::real32;
      case ParamType::boolean:
        return DataType::boolean;
      case ParamType::choice:
        return DataType::unsigned8;
    }
    return DataType::real32;
  }
  [[nodiscard]] constexpr std::uint32_t size() const { return type == ParamType::real32 ? 4U : 1U; }
  /// Range as the dictionary reports it (enum: 0..choices-1, bool 0..1).
  [[nodiscard]] constexpr float low_limit() const { return type == ParamType::real32 ? meta.min : 0.0F; }
  [[nodiscard]] constexpr float high_limit() const {
    if (type == ParamType::boolean) return 1.0F;
    if (type == ParamType::choice) return static_cast<float>(meta.choice_count) - 1.0F;
    return meta.max;
  }
};

/// One index of the parameter range: a group holding parameters directly.
struct ParamGroup {
  std::uint16_t index = 0;
  std::uint16_t first = 0;  // its first entry
  std::uint8_t count = 0;   // its parameters (= highest sub-index)
  std::uint16_t name_begin = 0;
  std::uint16_t name_size = 0;
};

namespace param_detail {

inline constexpr std::size_t kMaxGroups = 128;
inline constexpr std::size_t kMaxParams = 512;
inline constexpr std::size_t kMaxChars = 16384;
inline constexpr std::size_t kMaxDepth = 12;

template <typename T>
constexpr ParamType type_of() {
  if constexpr (std::is_same_v<T, float>) {
    return ParamType::real32;
  } else if constexpr (std::is_same_v<T, bool>) {
    return ParamType::boolean;
  } else {
    static_assert(std::is_enum_v<T>, "parameters are float, bool or enum");
    return ParamType::choice;
  }
}

struct Scratch {
  // pass 1: groups in pre-order (0 = the root)
  std::array<std::string_view, kMaxGroups> group_name{};
  std::array<std::size_t, kMaxGroups> parent{};
  std::array<std::size_t, kMaxGroups> direct{};  // parameters held directly
  std::array<std::size_t, kMaxGroups> index_of{};
  std::array<std::size_t, kMaxGroups> name_begin{};
  std::array<std::size_t, kMaxGroups> name_size{};
  std::size_t group_count = 1;
  // pass 2
  std::array<ParamEntry, kMaxParams> entries{};
  std::size_t param_count = 0;
  std::array<ParamGroup, kMaxGroups> groups{};
  std::size_t index_count = 0;
  std::array<char, kMaxChars> chars{};
  std::size_t char_count = 0;
  bool overflow = false;

  constexpr std::size_t append(std::string_view s) {
    const std::size_t at = char_count;
    for (const char c : s) {
      if (char_count >= kMaxChars) {
        overflow = true;
        return at;
      }
      chars[char_count++] = c;
    }
    return at;
  }
};

// Pass 1: number the groups in pre-order, count their own parameters.
struct GroupPass {
  Scratch* s;
  std::array<std::size_t, kMaxDepth> stack{};
  std::size_t depth = 0;  // stack[depth] = the current group

  template <typename T>
  constexpr void operator()(const control::ParamMeta&, const T&) {
    ++s->direct[stack[depth]];
  }
  template <typename C>
  constexpr void group(std::string_view name, const C& sub) {
    if (s->group_count >= kMaxGroups || depth + 1 >= kMaxDepth) {
      s->overflow = true;
      return;
    }
    const std::size_t id = s->group_count++;
    s->group_name[id] = name;
    s->parent[id] = stack[depth];
    stack[++depth] = id;
    C::visit_params(sub, *this);
    --depth;
  }
};

// Pass 2: the entries, in visiting order.
struct EntryPass {
  Scratch* s;
  std::array<std::size_t, kMaxDepth> stack{};
  std::size_t depth = 0;
  std::array<std::size_t, kMaxGroups> subs{};
  std::size_t next_group = 1;
  std::size_t offset = 0;

  template <typename T>
  constexpr void operator()(const control::ParamMeta& m, const T& v) {
    if (s->param_count >= kMaxParams) {
      s->overflow = true;
      return;
    }
    const std::size_t g = stack[depth];
    ParamEntry e{};
    e.index = static_cast<std::uint16_t>(s->index_of[g]);
    e.sub = static_cast<std::uint8_t>(++subs[g]);
    e.type = type_of<T>();
    e.meta = m;
    if constexpr (std::is_same_v<T, float>) {
      e.default_value = v;
    } else if constexpr (std::is_same_v<T, bool>) {
      e.default_value = v ? 1.0F : 0.0F;
    } else {
      e.default_value = static_cast<float>(static_cast<std::underlying_type_t<T>>(v));
    }
    e.ordinal = static_cast<std::uint16_t>(s->param_count);
    e.payload_offset = static_cast<std::uint16_t>(offset);
    offset += e.size();
    e.name_begin = static_cast<std::uint16_t>(s->char_count);
    for (std::size_t i = s->name_begin[g]; i < s->name_begin[g] + s->name_size[g]; ++i) s->append({&s->chars[i], 1});
    e.group_size = static_cast<std::uint16_t>(s->name_size[g]);
    if (g != 0) s->append(".");
    s->append(m.name);
    e.name_size = static_cast<std::uint16_t>(s->char_count - e.name_begin);
    s->entries[s->param_count++] = e;
  }
  template <typename C>
  constexpr void group(std::string_view, const C& sub) {
    const std::size_t id = next_group++;
    stack[++depth] = id;
    C::visit_params(sub, *this);
    --depth;
  }
};

template <typename Config>
consteval Scratch build() {
  Scratch s{};
  const Config cfg{};
  GroupPass p1{&s};
  Config::visit_params(cfg, p1);
  // Dotted group names (parents come first in pre-order) and indices.
  for (std::size_t g = 1; g < s.group_count; ++g) {
    const std::size_t parent = s.parent[g];
    s.name_begin[g] = s.char_count;
    if (parent != 0) {
      for (std::size_t i = 0; i < s.name_size[parent]; ++i) s.append({&s.chars[s.name_begin[parent] + i], 1});
      s.append(".");
    }
    s.append(s.group_name[g]);
    s.name_size[g] = s.char_count - s.name_begin[g];
  }
  for (std::size_t g = 0; g < s.group_count; ++g) {
    if (s.direct[g] == 0) continue;
    ParamGroup pg{};
    pg.index = static_cast<std::uint16_t>(kParameterIndexFirst + s.index_count);
    pg.count = static_cast<std::uint8_t>(s.direct[g]);
    pg.name_begin = static_cast<std::uint16_t>(s.name_begin[g]);
    pg.name_size = static_cast<std::uint16_t>(s.name_size[g]);
    if (s.direct[g] > 254U) s.overflow = true;
    s.index_of[g] = pg.index;
    s.groups[s.index_count++] = pg;
  }
  EntryPass p2{&s};
  Config::visit_params(cfg, p2);
  // First entry of each index (entries of one group need not be contiguous
  // in visiting order, so the lookup goes through sub_table below).
  for (std::size_t i = 0; i < s.index_count; ++i) {
    for (std::size_t e = 0; e < s.param_count; ++e) {
      if (s.entries[e].index == s.groups[i].index && s.entries[e].sub == 1) {
        s.groups[i].first = static_cast<std::uint16_t>(e);
        break;
      }
    }
  }
  if (s.index_count > kParameterIndexLast - kParameterIndexFirst + 1U) s.overflow = true;
  return s;
}

// Reaches the field with a given ordinal and calls fn(meta, field).
template <typename Fn>
struct AtOrdinal {
  std::size_t target;
  Fn* fn;
  std::size_t n = 0;
  template <typename T>
  constexpr void operator()(const control::ParamMeta& m, T& v) {
    if (n++ == target) (*fn)(m, v);
  }
  template <typename C>
  constexpr void group(std::string_view, C& sub) {
    if (n <= target) C::visit_params(sub, *this);
  }
};

}  // namespace param_detail

/// The dictionary view of one parameter set type (FirmwareParams below).
template <typename Config>
class ParameterObjects {
  static constexpr param_detail::Scratch kShape = param_detail::build<Config>();
  static_assert(!kShape.overflow, "parameter set too large for the dictionary tables (raise the bounds)");

 public:
  static constexpr std::size_t kParamCount = kShape.param_count;
  static constexpr std::size_t kIndexCount = kShape.index_count;
  static constexpr std::size_t kNameChars = kShape.char_count;

 private:
  struct Tables {
    std::array<ParamEntry, kParamCount> entries{};
    std::array<ParamGroup, kIndexCount> groups{};
    std::array<char, kNameChars> chars{};
    // sub_table[groups[i].first_slot + sub - 1] = entry number
    std::array<std::uint16_t, kParamCount> by_index{};
    std::array<std::uint16_t, kIndexCount> first_slot{};
  };
  static constexpr Tables make() {  // constexpr, not consteval: clang 14 cannot take it in a static member initializer
    const param_detail::Scratch s = param_detail::build<Config>();
    Tables t{};
    for (std::size_t i = 0; i < kParamCount; ++i) t.entries[i] = s.entries[i];
    for (std::size_t i = 0; i < kIndexCount; ++i) t.groups[i] = s.groups[i];
    for (std::size_t i = 0; i < kNameChars; ++i) t.chars[i] = s.chars[i];
    std::size_t slot = 0;
    for (std::size_t g = 0; g < kIndexCount; ++g) {
      t.first_slot[g] = static_cast<std::uint16_t>(slot);
      for (std::size_t sub = 1; sub <= t.groups[g].count; ++sub) {
        for (std::size_t e = 0; e < kParamCount; ++e) {
          if (t.entries[e].index == t.groups[g].index && t.entries[e].sub == sub) {
            t.by_index[slot++] = static_cast<std::uint16_t>(e);
            break;
          }
        }
      }
    }
    return t;
  }

 public:
  static constexpr Tables kTables = make();

  /// Every parameter, in visiting order (= payload order).
  [[nodiscard]] static constexpr std::span<const ParamEntry> entries() { return kTables.entries; }
  /// Every index of the range, ascending.
  [[nodiscard]] static constexpr std::span<const ParamGroup> groups() { return kTables.groups; }

  [[nodiscard]] static constexpr bool in_range(std::uint16_t index) {
    return index >= kParameterIndexFirst && index < kParameterIndexFirst + kIndexCount;
  }
  /// The group at `index`, or nullptr.
  [[nodiscard]] static constexpr const ParamGroup* find_group(std::uint16_t index) {
    return in_range(index) ? &kTables.groups[index - kParameterIndexFirst] : nullptr;
  }
  /// The parameter at (index, sub >= 1), or nullptr.
  [[nodiscard]] static constexpr const ParamEntry* find(std::uint16_t index, std::uint8_t sub) {
    if (!in_range(index)) return nullptr;
    const std::size_t g = index - kParameterIndexFirst;
    if (sub == 0 || sub > kTables.groups[g].count) return nullptr;
    return &kTables.entries[kTables.by_index[kTables.first_slot[g] + sub - 1U]];
  }

  /// "controller.limits.dist_min"
  [[nodiscard]] static constexpr std::string_view name(const ParamEntry& e) {
    return {kTables.chars.data() + e.name_begin, e.name_size};
  }
  /// name(*e), or empty for nullptr.
  [[nodiscard]] static constexpr std::string_view name_or_empty(const ParamEntry* e) {
    if (e == nullptr) return {};
    return {kTables.chars.data() + e->name_begin, e->name_size};
  }
  /// "controller.limits"
  [[nodiscard]] static constexpr std::string_view group_name(const ParamEntry& e) {
    return {kTables.chars.data() + e.name_begin, e.group_size};
  }
  [[nodiscard]] static constexpr std::string_view name(const ParamGroup& g) {
    return {kTables.chars.data() + g.name_begin, g.name_size};
  }

  /// The one parameter whose field name is `field` and whose innermost group
  /// is `group` (any group if empty), or nullptr if none or several match.
  /// Turns a ParamResult (field, innermost group) into a dotted name.
  [[nodiscard]] static constexpr const ParamEntry* find_by_field(std::string_view group, std::string_view field) {
    const ParamEntry* found = nullptr;
    for (const ParamEntry& e : kTables.entries) {
      if (e.meta.name != field) continue;
      if (!group.empty()) {
        const std::string_view g = group_name(e);
        const std::size_t dot = g.rfind('.');
        const std::string_view inner = dot == std::string_view::npos ? g : g.substr(dot + 1);
        if (inner != group) continue;
      }
      if (found != nullptr) return nullptr;
      found = &e;
    }
    return found;
  }

  /// The value of `e` in `cfg`, little-endian, e.size() bytes.
  static void read(const Config& cfg, const ParamEntry& e, std::span<std::uint8_t, 4> out) {
    auto fn = [&out](const control::ParamMeta&, const auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, float>) {
        const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
        for (std::size_t i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>((bits >> (8U * i)) & 0xFFU);
      } else if constexpr (std::is_same_v<T, bool>) {
        out[0] = v ? 1U : 0U;
      } else {
        out[0] = static_cast<std::uint8_t>(static_cast<std::underlying_type_t<T>>(v));
      }
    };
    param_detail::AtOrdinal<decltype(fn)> visitor{e.ordinal, &fn};
    Config::visit_params(cfg, visitor);
  }

  /// Checks `data` against e's type and range and stores it into cfg; on a
  /// refusal cfg is unchanged. Codes as in docs/canopen.md.
  [[nodiscard]] static SdoAbort write(Config& cfg, const ParamEntry& e, std::span<const std::uint8_t> data) {
    if (data.size() != e.size()) return SdoAbort::length_mismatch;
    SdoAbort result = SdoAbort::none;
    auto fn = [&data, &result](const control::ParamMeta& m, auto& v) {
      using T = std::remove_cvref_t<decltype(v)>;
      if constexpr (std::is_same_v<T, float>) {
        const std::uint32_t bits = static_cast<std::uint32_t>(data[0]) | static_cast<std::uint32_t>(data[1]) << 8U |
                                   static_cast<std::uint32_t>(data[2]) << 16U |
                                   static_cast<std::uint32_t>(data[3]) << 24U;
        const float x = std::bit_cast<float>(bits);
        if (x != x) {
          result = SdoAbort::invalid_value;
        } else if (x > m.max) {
          result = SdoAbort::value_too_high;
        } else if (x < m.min) {
          result = SdoAbort::value_too_low;
        } else {
          v = x;
        }
      } else if constexpr (std::is_same_v<T, bool>) {
        if (data[0] > 1U) {
          result = SdoAbort::invalid_value;
        } else {
          v = data[0] != 0U;
        }
      } else {
        if (data[0] >= m.choice_count) {
          result = SdoAbort::invalid_value;
        } else {
          v = static_cast<T>(static_cast<std::underlying_type_t<T>>(data[0]));
        }
      }
    };
    param_detail::AtOrdinal<decltype(fn)> visitor{e.ordinal, &fn};
    Config::visit_params(cfg, visitor);
    return result;
  }
};

using FingerParameterObjects = ParameterObjects<firmware::FirmwareParams>;

}  // namespace phalanx::canopen
