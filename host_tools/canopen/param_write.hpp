#pragma once
// One finger's parameter write as `phalanx params write` does it, with the
// report the tool prints: the diff against the finger's committed set, the
// transfer (write, readback, store), and after a failure which set the
// finger holds (it may have restarted: the report waits for it to answer
// again). A refusal by the finger is not retried; a transfer that failed on
// the bus is retried up to `retries` times.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "host_tools/canopen/node_identity.hpp"
#include "host_tools/canopen/param_transfer.hpp"
#include "host_tools/params/param_diff.hpp"

namespace phalanx::host {

struct WriteOptions {
  bool dry_run = false;  // diff only
  bool verify = true;    // readback after the write
  bool store = false;    // 0x1010 after the verify
  int retries = 0;
  Progress progress;
  SdoClientOptions sdo{};
  /// Identity first: a check of this node made earlier in the command (not
  /// read again when it says phalanx finger); without one the write reads it.
  /// A node that is not a finger is never written (WriteReport::not_a_finger).
  std::optional<IdentityCheck> identity;
};

struct WriteReport {
  bool ok = false;            // the new set is committed (and stored, with store)
  bool refused = false;       // the finger refused it (reason in error); nothing applied
  bool written = false;       // a transfer took place (false: dry run or no change)
  bool sent = false;          // anything that could change the finger was sent
  bool not_a_finger = false;  // the node is another device: nothing was sent to it
  int attempts = 0;
  std::vector<std::string> retried;  // the error of each attempt that was retried, in order
  std::vector<ParamChange> changes;
  std::uint32_t old_crc = 0, old_stored_crc = 0, new_crc = 0;
  SetInPlace committed = SetInPlace::unknown;  // after the operation
  SetInPlace stored = SetInPlace::unknown;
  std::uint32_t committed_crc = 0, stored_crc = 0;
  std::string error;  // what went wrong (empty when ok)
  /// One line: "ok, committed CRC 0x..., verified, stored" or "FAILED: ...; the finger holds the old set ...",
  /// then "; N attempts, retried after: ..." when attempts were retried.
  [[nodiscard]] std::string summary() const;
};

[[nodiscard]] WriteReport write_set(HostBus& bus, std::uint8_t node, const FirmwareParams& p, const WriteOptions& o);

/// Which sets a finger holds now, compared with the old and the new one;
/// waits up to `patience` for a finger that restarts.
struct Located {
  SetInPlace committed = SetInPlace::unknown;
  SetInPlace stored = SetInPlace::unknown;
  std::uint32_t committed_crc = 0;
  std::uint32_t stored_crc = 0;
};
[[nodiscard]] Located locate(HostBus& bus, std::uint8_t node, std::uint32_t old_crc, std::uint32_t old_stored,
                             std::uint32_t new_crc, Micros patience = Micros(2'000'000));

}  // namespace phalanx::host
