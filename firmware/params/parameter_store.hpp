#pragma once
// Persistent parameter set in two flash slots (A/B) with sequence numbers:
// boot picks the newest valid slot, a store always overwrites the other one,
// so that a power loss at any step of a store leaves the last good set
// bootable.
//
// Slot layout (from the slot's first byte; a slot is one or more pages):
//
//   0   24 B  image header (parameter_image.hpp): magic, schema, format,
//             payload length, sequence, payload CRC, header CRC
//   24   8 B  commit record: u32 kCommitMagic, u32 header_crc (a copy of
//             header bytes 20..23, binding the record to this header)
//   32   n B  payload, padded with 0xFF to a multiple of 8
//
// Store sequence, into the slot that does not hold the current set:
//   1. erase the slot's pages (one operation per page);
//   2. program the payload (one operation per page touched);
//   3. program the header (one operation per page touched);
//   4. program the commit record (one double word, the last operation);
//   5. read the slot back and check it as boot would.
// A slot is bootable only if its commit record is exactly right AND the
// header CRC, schema, length, payload CRC, ranges and validate() pass. The
// commit record is written by the last operation, after every other byte of
// the image is complete, and the flash executes operations in order; so an
// interrupted store (torn at any step, the half-written double word included:
// a partly programmed double word never equals its target unless all of its
// bits made it) never shows a commit record that belongs to its header. The
// only slot ever erased is the one not holding the current set, so the
// current set is never touched. A torn erase can leave arbitrary bits in
// that other slot; those are refused by the header and payload CRCs (and
// could at worst resurrect the older set, which loses to the newer by
// sequence number).
//
// No heap, no exceptions; the buffer is sized at compile time.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>

#include "drivers/flash/flash_device.hpp"
#include "firmware/params/parameter_image.hpp"

namespace phalanx::firmware {

using drivers::FlashDevice;
using drivers::FlashStatus;

inline constexpr std::uint32_t kCommitMagic = 0x54494D43U;  // "CMIT" in memory order
inline constexpr std::size_t kCommitOffset = kImageHeaderSize;
inline constexpr std::size_t kSlotPayloadOffset = kImageHeaderSize + FlashDevice::kProgramUnit;
static_assert(kImageHeaderSize % FlashDevice::kProgramUnit == 0);

/// Where the two slots live, in pages of the device.
struct SlotLayout {
  std::size_t first_page_a = 0;
  std::size_t first_page_b = 1;
  std::size_t pages_per_slot = 1;
};

enum class Slot : std::uint8_t { a = 0, b = 1, none = 2 };

/// What boot found in one slot.
enum class SlotState : std::uint8_t {
  valid = 0,    // bootable
  empty,        // fully erased
  uncommitted,  // no (matching) commit record: an interrupted store or garbage
  rejected,     // committed, but the image failed a check (see SlotReport::image)
  read_error,   // the device refused the read (see SlotReport::flash)
};

struct SlotReport {
  SlotState state = SlotState::empty;
  ParamResult image{};                  // reason when rejected (or uncommitted with a readable header)
  FlashStatus flash = FlashStatus::ok;  // reason when read_error
  bool header_intact = false;           // magic, format and header CRC passed: sequence is meaningful
  std::uint32_t sequence = 0;
};

enum class BootSource : std::uint8_t { slot_a = 0, slot_b = 1, defaults = 2 };

enum class StoreError : std::uint8_t {
  ok = 0,
  not_booted,      // store() before boot()
  bad_layout,      // slots overlap, lie outside the device or are too small for the image
  invalid_config,  // the set failed its checks (see StoreResult::param); flash untouched
  flash_error,     // erase/program/read failed (see StoreResult::flash); the current set is intact
  verify_failed,   // written, but reading it back did not give a valid image
};

[[nodiscard]] constexpr std::string_view to_string(StoreError e) {
  switch (e) {
    case StoreError::ok:
      return "ok";
    case StoreError::not_booted:
      return "not_booted";
    case StoreError::bad_layout:
      return "bad_layout";
    case StoreError::invalid_config:
      return "invalid_config";
    case StoreError::flash_error:
      return "flash_error";
    case StoreError::verify_failed:
      return "verify_failed";
  }
  return "?";
}

struct BootReport {
  StoreError error = StoreError::ok;  // ok or bad_layout (then source == defaults)
  BootSource source = BootSource::defaults;
  /// A committed image newer than the one booted was refused (corruption,
  /// another schema, out of range...): the set booted is not the last one
  /// written. Interrupted stores (uncommitted) do not count.
  bool fell_back = false;
  std::uint32_t sequence = 0;  // of the booted image (0 for defaults)
  SlotReport a{};
  SlotReport b{};
};

struct [[nodiscard]] StoreResult {
  StoreError error = StoreError::ok;
  Slot slot = Slot::none;      // the slot written (or attempted)
  std::uint32_t sequence = 0;  // its sequence number
  FlashStatus flash = FlashStatus::ok;
  ParamResult param{};
  [[nodiscard]] constexpr bool ok() const { return error == StoreError::ok; }
};

/// True if sequence a is newer than b (serial-number arithmetic, wraps).
[[nodiscard]] constexpr bool sequence_newer(std::uint32_t a, std::uint32_t b) {
  return a != b && (a - b) < 0x80000000U;
}

template <class Config>
class ParameterStore {
 public:
  static constexpr std::size_t kPayloadSize = payload_size_v<Config>;
  static constexpr std::size_t kImageSize = image_size_v<Config>;
  /// Bytes of a slot in use: header, commit record, payload padded to 8.
  static constexpr std::size_t kSlotBytes = kSlotPayloadOffset + (kPayloadSize + FlashDevice::kProgramUnit - 1U) /
                                                                     FlashDevice::kProgramUnit *
                                                                     FlashDevice::kProgramUnit;

  ParameterStore(FlashDevice& flash, SlotLayout layout, std::uint16_t schema_version)
      : flash_(flash), layout_(layout), schema_(schema_version) {}
  ParameterStore(const ParameterStore&) = delete;
  ParameterStore& operator=(const ParameterStore&) = delete;

  /// Reads both slots and loads the newest valid set into `out`, or the
  /// defaults (Config{}) if neither is valid. Never fails: the report says
  /// where the set came from and what was found in each slot.
  BootReport boot(Config& out) {
    BootReport report{};
    booted_ = false;
    current_ = Slot::none;
    current_seq_ = 0;
    if (!layout_ok()) {
      report.error = StoreError::bad_layout;
      out = Config{};
      return report;
    }
    Config scratch{};
    report.a = check_slot(Slot::a, out);  // out is only written if slot A is valid
    report.b = check_slot(Slot::b, scratch);
    const bool a_ok = report.a.state == SlotState::valid;
    const bool b_ok = report.b.state == SlotState::valid;
    if (b_ok && (!a_ok || sequence_newer(report.b.sequence, report.a.sequence))) {
      out = scratch;
      current_ = Slot::b;
      current_seq_ = report.b.sequence;
      report.source = BootSource::slot_b;
    } else if (a_ok) {
      current_ = Slot::a;
      current_seq_ = report.a.sequence;
      report.source = BootSource::slot_a;
    } else {
      out = Config{};
      report.source = BootSource::defaults;
    }
    report.sequence = current_seq_;

    // Next sequence: above every intact header seen (valid or not), so that a
    // new image always wins over anything still readable.
    bool any = current_ != Slot::none;
    std::uint32_t highest = current_seq_;
    for (const SlotReport* s : {&report.a, &report.b}) {
      if (!s->header_intact) continue;
      if (!any || sequence_newer(s->sequence, highest)) highest = s->sequence;
      any = true;
      if (s->state == SlotState::rejected && (current_ == Slot::none || sequence_newer(s->sequence, current_seq_))) {
        report.fell_back = true;
      }
    }
    next_seq_ = any ? highest + 1U : 1U;
    booted_ = true;
    return report;
  }

  /// Checks cfg and writes it to the slot not holding the current set. On
  /// success that slot becomes current. On failure the current set (in RAM
  /// and in flash) is what it was; a power loss is reported as flash_error
  /// with flash == power_lost.
  StoreResult store(const Config& cfg) {
    StoreResult res{};
    if (!layout_ok()) {
      res.error = StoreError::bad_layout;
      return res;
    }
    if (!booted_) {
      res.error = StoreError::not_booted;
      return res;
    }
    res.param = check_config(cfg);
    if (!res.param.ok()) {
      res.error = StoreError::invalid_config;
      return res;
    }
    res.slot = current_ == Slot::a ? Slot::b : Slot::a;
    res.sequence = next_seq_;

    buf_.fill(FlashDevice::kErased);
    serialize(cfg, schema_, res.sequence, std::span<std::uint8_t, kImageSize>(image_bytes(), kImageSize));
    // The image is header+payload contiguous; move the payload up past the
    // commit record (back to front: the regions overlap).
    for (std::size_t i = kPayloadSize; i-- > 0;) {
      buf_[kSlotPayloadOffset + i] = buf_[kImageHeaderSize + i];
    }
    for (std::size_t i = kSlotPayloadOffset + kPayloadSize; i < kSlotBytes; ++i) buf_[i] = FlashDevice::kErased;
    detail::put_u32(&buf_[kCommitOffset], kCommitMagic);
    detail::put_u32(&buf_[kCommitOffset + 4], detail::get_u32(&buf_[20]));

    const std::size_t base = slot_base(res.slot);
    const std::size_t page = flash_.page_size();
    const std::size_t first_page = base / page;
    const std::size_t used_pages = (kSlotBytes + page - 1U) / page;
    for (std::size_t p = 0; p < used_pages; ++p) {
      if (!step(res, flash_.erase(first_page + p))) return res;
    }
    if (!program_range(res, base, kSlotPayloadOffset, kSlotBytes)) return res;
    if (!program_range(res, base, 0, kImageHeaderSize)) return res;
    if (!program_range(res, base, kCommitOffset, kCommitOffset + FlashDevice::kProgramUnit)) return res;

    Config readback{};
    const SlotReport check = check_slot(res.slot, readback);
    if (check.state == SlotState::read_error) {
      res.error = StoreError::flash_error;
      res.flash = check.flash;
      return res;
    }
    if (check.state != SlotState::valid || check.sequence != res.sequence) {
      res.error = StoreError::verify_failed;
      res.param = check.image;
      return res;
    }
    current_ = res.slot;
    current_seq_ = res.sequence;
    next_seq_ = res.sequence + 1U;
    return res;
  }

  /// Reads and fully checks one slot; `out` receives its set only if valid.
  SlotReport check_slot(Slot s, Config& out) {
    SlotReport r{};
    const FlashStatus st = flash_.read(slot_base(s), buf_.data(), kSlotBytes);
    if (st != FlashStatus::ok) {
      r.state = SlotState::read_error;
      r.flash = st;
      return r;
    }
    bool erased = true;
    for (const std::uint8_t byte : buf_) erased = erased && byte == FlashDevice::kErased;
    if (erased) {
      r.state = SlotState::empty;
      return r;
    }
    ImageHeader h{};
    r.image = decode_header(buf_.data(), h);
    r.header_intact = r.image.ok();
    r.sequence = r.header_intact ? h.sequence : 0U;
    const bool committed = detail::get_u32(&buf_[kCommitOffset]) == kCommitMagic &&
                           detail::get_u32(&buf_[kCommitOffset + 4]) == detail::get_u32(&buf_[20]);
    if (!committed) {
      r.state = SlotState::uncommitted;
      return r;
    }
    // Bring header and payload together again (in place) for deserialize().
    for (std::size_t i = 0; i < kPayloadSize; ++i) buf_[kImageHeaderSize + i] = buf_[kSlotPayloadOffset + i];
    r.image = deserialize(std::span<const std::uint8_t>(buf_.data(), kImageSize), schema_, out);
    r.state = r.image.ok() ? SlotState::valid : SlotState::rejected;
    return r;
  }

  [[nodiscard]] Slot current_slot() const { return current_; }
  [[nodiscard]] std::uint32_t current_sequence() const { return current_seq_; }
  [[nodiscard]] bool booted() const { return booted_; }
  [[nodiscard]] std::uint16_t schema_version() const { return schema_; }
  /// Byte offset of a slot in the device.
  [[nodiscard]] std::size_t slot_base(Slot s) const {
    return (s == Slot::b ? layout_.first_page_b : layout_.first_page_a) * flash_.page_size();
  }

  [[nodiscard]] bool layout_ok() const {
    const std::size_t page = flash_.page_size();
    const std::size_t n = layout_.pages_per_slot;
    if (page == 0 || page % FlashDevice::kProgramUnit != 0 || n == 0) return false;
    if (n * page < kSlotBytes) return false;
    const std::size_t a = layout_.first_page_a;
    const std::size_t b = layout_.first_page_b;
    if (a > flash_.page_count() || n > flash_.page_count() - a) return false;
    if (b > flash_.page_count() || n > flash_.page_count() - b) return false;
    return a + n <= b || b + n <= a;  // disjoint
  }

 private:
  std::uint8_t* image_bytes() { return buf_.data(); }

  static bool step(StoreResult& res, FlashStatus st) {
    if (st == FlashStatus::ok) return true;
    res.error = StoreError::flash_error;
    res.flash = st;
    return false;
  }

  // Programs buf_[from, to) at base+from, one operation per page touched.
  bool program_range(StoreResult& res, std::size_t base, std::size_t from, std::size_t to) {
    const std::size_t page = flash_.page_size();
    std::size_t off = from;
    while (off < to) {
      const std::size_t addr = base + off;
      const std::size_t page_end = (addr / page + 1U) * page;
      const std::size_t chunk = (page_end - addr) < (to - off) ? (page_end - addr) : (to - off);
      if (!step(res, flash_.program(addr, &buf_[off], chunk))) return false;
      off += chunk;
    }
    return true;
  }

  FlashDevice& flash_;
  SlotLayout layout_;
  std::uint16_t schema_;
  bool booted_ = false;
  Slot current_ = Slot::none;
  std::uint32_t current_seq_ = 0;
  std::uint32_t next_seq_ = 1;
  std::array<std::uint8_t, kSlotBytes> buf_{};
};

}  // namespace phalanx::firmware
