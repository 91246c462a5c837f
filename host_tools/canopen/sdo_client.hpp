#pragma once
// SDO client (CiA 301 7.2.4), the host side of every object read and write:
// expedited, segmented and block transfers in both directions, one transfer
// at a time, to one node (requests on 0x600+n, responses on 0x580+n).
//
// Blocking and sequential like HostBus: every call returns when the transfer
// is complete or throws SdoError; every wait has a deadline (options.timeout
// per response, measured on the bus clock, so the same code is deterministic
// on the simulated hand and real-time on SocketCAN).
//
// What it tolerates (a bus with retransmissions and a busy node):
//  - frames that are not 0x580+n (heartbeats, PDOs, EMCY) are handed to the
//    listener and do not disturb the transfer;
//  - a duplicated response (a CAN retransmission) is recognised and dropped
//    where the protocol makes it recognisable (same bytes as the response
//    just accepted, or a block ack for more segments than were sent), and a
//    stale initiate response for another object is ignored;
//  - block download: a short ack (ackseq < segments sent) makes the client
//    send again from segment ackseq+1 (CiA 301); block upload: segments out
//    of sequence are dropped and acknowledged up to the last good one, a
//    sub-block whose end never arrives is acknowledged once after a timeout,
//    and when nothing of a sub-block arrives the request the node has not
//    answered ("start upload" or the last ack) goes once more, as it was
//    (so one lost frame costs a resend, not the transfer); a download
//    sub-block whose ack never comes gets its last segment sent once more.
//    A sized upload's segments must end at the indicated size: one that
//    cannot be placed after such a resend aborts with bad_sequence (the
//    node resent from elsewhere; retry the transfer), without one with a
//    length error (the node's own).
// Anything else (timeout, toggle error, CRC mismatch, wrong response) ends
// the transfer with an abort frame to the node and an SdoError.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "drivers/can/can_frame.hpp"
#include "firmware/canopen/cia301.hpp"
#include "host_tools/bus/host_bus.hpp"
#include "host_tools/canopen/frame_listener.hpp"

namespace phalanx::host {

using canopen::SdoAbort;

/// (bytes done, bytes total) during a transfer; total is 0 when the node did
/// not indicate the size of an upload. Monotonic; the last call has
/// done == total (or done == bytes received when the size was unknown).
using Progress = std::function<void(std::size_t done, std::size_t total)>;

struct SdoClientOptions {
  Micros timeout{500'000};        // per response from the node
  std::uint8_t block_size = 127;  // segments per block the client accepts (block upload), 1..127
  bool crc = true;                // offer CRC-16 in block transfers
  std::uint8_t pst = 0;           // block upload: the node may switch to segmented at <= pst bytes (0 = never)
};

/// Counters over the client's life (reset_stats() clears them).
struct SdoStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;   // SDO responses of this node (including dropped duplicates)
  std::uint64_t frames_passed_on = 0;  // other frames, handed to the listener
  std::uint64_t duplicates_dropped = 0;
  std::uint64_t stale_dropped = 0;    // responses left over from an earlier transfer
  std::uint64_t segments_resent = 0;  // block download segments sent again after a short ack
  std::uint64_t gap_recoveries = 0;   // timeouts inside a block transfer answered by a resend: an ack
                                      // or the unanswered request (upload), the last segment (download)
  std::uint64_t transfers = 0;        // transfers started
  std::uint64_t bytes = 0;            // payload bytes of the transfers completed
  Micros bus_time{0};                 // bus clock spent inside transfers
};

class SdoError : public std::runtime_error {
 public:
  /// `message` is the whole text (SdoClient composes it: node, transfer,
  /// object, reason).
  SdoError(SdoAbort code, std::uint8_t node, std::uint16_t index, std::uint8_t sub, bool remote,
           const std::string& message)
      : std::runtime_error(message), code_(code), node_(node), index_(index), sub_(sub), remote_(remote) {}

  [[nodiscard]] SdoAbort code() const { return code_; }
  [[nodiscard]] std::uint8_t node() const { return node_; }
  [[nodiscard]] std::uint16_t index() const { return index_; }
  [[nodiscard]] std::uint8_t sub() const { return sub_; }
  /// True if the node aborted (an abort frame was received); false if the
  /// client ended the transfer (timeout, protocol or CRC error, length).
  [[nodiscard]] bool remote() const { return remote_; }

 private:
  SdoAbort code_;
  std::uint8_t node_;
  std::uint16_t index_;
  std::uint8_t sub_;
  bool remote_;
};

class SdoClient {
 public:
  using Payload = std::array<std::uint8_t, 8>;

  SdoClient(HostBus& bus, std::uint8_t node, SdoClientOptions options = {});

  /// Expedited or segmented, as the node chooses.
  std::vector<std::uint8_t> upload(std::uint16_t index, std::uint8_t sub, const Progress& progress = {});
  /// Expedited for 1..4 bytes, segmented otherwise (also for 0 bytes).
  void download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data,
                const Progress& progress = {});

  /// Block transfers (CRC-16-CCITT when both sides offer it). A block upload
  /// that the node answers as a plain upload (pst) completes as one.
  std::vector<std::uint8_t> block_upload(std::uint16_t index, std::uint8_t sub, const Progress& progress = {});
  void block_download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data,
                      const Progress& progress = {});

  // Typed access, little-endian as on the bus. A read whose length does not
  // match the type throws SdoError(length_mismatch, remote = false).
  std::uint8_t read_u8(std::uint16_t index, std::uint8_t sub);
  std::uint16_t read_u16(std::uint16_t index, std::uint8_t sub);
  std::uint32_t read_u32(std::uint16_t index, std::uint8_t sub);
  std::int16_t read_i16(std::uint16_t index, std::uint8_t sub);
  std::int32_t read_i32(std::uint16_t index, std::uint8_t sub);
  float read_f32(std::uint16_t index, std::uint8_t sub);
  /// VISIBLE_STRING; trailing NULs (some nodes send a terminator) dropped.
  std::string read_string(std::uint16_t index, std::uint8_t sub);

  void write_u8(std::uint16_t index, std::uint8_t sub, std::uint8_t value);
  void write_u16(std::uint16_t index, std::uint8_t sub, std::uint16_t value);
  void write_u32(std::uint16_t index, std::uint8_t sub, std::uint32_t value);
  void write_i16(std::uint16_t index, std::uint8_t sub, std::int16_t value);
  void write_i32(std::uint16_t index, std::uint8_t sub, std::int32_t value);
  void write_f32(std::uint16_t index, std::uint8_t sub, float value);
  void write_string(std::uint16_t index, std::uint8_t sub, std::string_view value);

  /// Receives every frame the client reads that is not its SDO response
  /// (heartbeats, PDOs, EMCY, other nodes' SDO traffic).
  void set_listener(FrameListener listener) { listener_ = std::move(listener); }
  [[nodiscard]] std::uint8_t node() const { return node_; }
  [[nodiscard]] const SdoClientOptions& options() const { return options_; }
  [[nodiscard]] const SdoStats& stats() const { return stats_; }
  void reset_stats() { stats_ = {}; }

 private:
  /// The transfer in progress, for abort frames and error messages.
  struct Ctx {
    const char* op;  // "upload", "block download", ...
    std::uint16_t index;
    std::uint8_t sub;
  };
  enum class Dedupe : std::uint8_t { same_as_last, none };
  class Session;

  void send_payload(const Payload& payload);
  /// The next SDO response of this node within the timeout (nullopt when it
  /// passed). Throws SdoError(remote) on an abort frame; drops a response
  /// equal to the last accepted one when `dedupe` says so.
  std::optional<Payload> receive_response(const Ctx& ctx, Dedupe dedupe);
  /// Classifies one received frame: not ours -> listener; abort -> throws;
  /// duplicate -> dropped (nullopt); else the payload.
  std::optional<Payload> accept(const Ctx& ctx, const drivers::CanFrame& frame, Dedupe dedupe);
  /// receive_response(), but a timeout aborts the transfer and throws.
  Payload expect_response(const Ctx& ctx, Dedupe dedupe = Dedupe::same_as_last);
  /// expect_response() for an initiate response: one for another object (an
  /// earlier transfer's late answer) is skipped.
  Payload expect_initiate(const Ctx& ctx);
  /// What has already arrived (receive with zero timeout): throws on abort,
  /// drops duplicates, returns the first other response.
  std::optional<Payload> poll_response(const Ctx& ctx);
  /// Hands every waiting frame to the listener and forgets stale SDO responses.
  void drain();
  void pass_on(const drivers::CanFrame& frame);

  /// Ends the transfer from the client's side: abort frame (if `send_abort`)
  /// and SdoError(code, remote = false) with "<where>: <detail>".
  [[noreturn]] void fail(const Ctx& ctx, SdoAbort code, const std::string& detail, bool send_abort = true);
  [[noreturn]] void fail_timeout(const Ctx& ctx);
  [[nodiscard]] std::string where(const Ctx& ctx) const;

  /// Initiate-upload response onwards (shared by upload and the pst switch of block upload).
  std::vector<std::uint8_t> finish_upload(const Ctx& ctx, const Payload& initiate, const Progress& progress);
  /// block_upload() after the Session opened; `recovered` is set once the
  /// client has sent a request again after a timeout.
  std::vector<std::uint8_t> run_block_upload(const Ctx& ctx, const Progress& progress, bool& recovered);
  std::vector<std::uint8_t> read_exact(std::uint16_t index, std::uint8_t sub, std::size_t size);

  HostBus& bus_;
  std::uint8_t node_;
  SdoClientOptions options_;
  FrameListener listener_;
  SdoStats stats_;
  std::optional<Payload> last_;  // last response accepted in this transfer
};

/// Brackets a transfer: forgets what the node said before (stale responses,
/// the duplicate detector's memory) and books the bus time spent.
class SdoClient::Session {
 public:
  explicit Session(SdoClient& client);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

 private:
  SdoClient& client_;
  Micros start_;
};

/// "0x2100/1" as used in messages.
[[nodiscard]] std::string object_name(std::uint16_t index, std::uint8_t sub);
/// "500 ms" or "1500 us".
[[nodiscard]] std::string duration_text(Micros d);

}  // namespace phalanx::host
