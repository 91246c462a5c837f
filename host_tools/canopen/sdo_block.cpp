// SDO client, block transfers (CiA 301 7.2.4.3.9 - 7.2.4.3.16): sub-blocks of
// up to 127 segments of 7 bytes, one acknowledgement per sub-block, the
// CRC-16 of the whole value at the end.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <utility>

#include "firmware/canopen/crc16.hpp"
#include "host_tools/canopen/sdo_client.hpp"
#include "host_tools/canopen/sdo_frames.hpp"

namespace phalanx::host {

namespace sdo = canopen::sdo;
using namespace sdo_frames;

namespace {

/// Sub-blocks in a row that the node acknowledges with ackseq 0 before the
/// client gives up (each costs a resend of the whole sub-block).
constexpr int kMaxStalledBlocks = 8;

std::string crc_text(std::uint16_t crc) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%04X", static_cast<unsigned>(crc));
  return text;
}

bool valid_block_size(std::uint8_t blksize) { return blksize >= 1 && blksize <= sdo::kMaxBlockSize; }

/// Block upload of a sized value: why the next in-sequence segment (at
/// `position`, 1-based, c as given) does not fit a value of `total` segments
/// (`size` bytes); empty when it does.
std::string misplaced(std::size_t position, std::size_t total, bool c, std::size_t size) {
  const std::string of =
      " of the " + std::to_string(size) + " bytes indicated (" + std::to_string(total) + " segments)";
  if (position > total) return "node sent more than the " + std::to_string(size) + " bytes it indicated";
  if (c && position < total) return "segment " + std::to_string(position) + " ends the value, before the last" + of;
  if (!c && position == total) return "segment " + std::to_string(position) + ", the last" + of + ", does not end it";
  return {};
}

}  // namespace

// ---- block upload ---------------------------------------------------------------

std::vector<std::uint8_t> SdoClient::block_upload(std::uint16_t index, std::uint8_t sub, const Progress& progress) {
  const Ctx ctx{"block upload", index, sub};
  Session session(*this);
  bool recovered = false;
  try {
    return run_block_upload(ctx, progress, recovered);
  } catch (const SdoError& e) {
    // A node that aborts right after a request we sent again (start, ack)
    // may be answering the copy: say so, its reason alone would mislead.
    if (!e.remote() || !recovered) throw;
    throw SdoError(e.code(), e.node(), e.index(), e.sub(), true,
                   std::string(e.what()) + " (after a lost frame: the client had sent its last request again)");
  }
}

std::vector<std::uint8_t> SdoClient::run_block_upload(const Ctx& ctx, const Progress& progress, bool& recovered) {
  const std::uint16_t index = ctx.index;
  const std::uint8_t sub = ctx.sub;
  const std::uint8_t blksize = options_.block_size;
  Payload init =
      request(static_cast<std::uint8_t>(kBlockUploadInitiate | (options_.crc ? kCrcSupported : 0U)), index, sub);
  init[4] = blksize;
  init[5] = options_.pst;
  send_payload(init);

  const Payload r = expect_initiate(ctx);
  // At or below the protocol switch threshold the node answers as to a plain upload.
  if (scs_of(r) == sdo::kScsInitiateUpload) return finish_upload(ctx, r, progress);
  if ((r[0] & 0xE1U) != kBlockUploadInitiated) {
    fail(ctx, SdoAbort::bad_command, "expected an initiate block upload response, got " + hex(r));
  }
  const bool use_crc = options_.crc && (r[0] & kCrcSupported) != 0;
  const bool sized = (r[0] & 0x02U) != 0;
  const std::size_t size = sized ? get_u32(r, 4) : 0;
  // Segments the value takes when its size is indicated: the one at position
  // `total` carries c = 1, none before it does, none comes after it.
  const std::size_t total = sized ? std::max<std::size_t>(1, (size + 6) / 7) : 0;
  std::vector<std::uint8_t> data;
  data.reserve(std::min<std::size_t>(size + 7, std::size_t{1} << 20));
  // The request the node has not answered yet ("start upload", then the ack
  // of each sub-block): until a segment of the next sub-block arrives, the
  // node may still be waiting for it.
  Payload unanswered{kBlockUploadStart};
  send_payload(unanswered);

  Payload ack{kBlockUploadAck};
  ack[2] = blksize;
  bool complete = false;  // the segment with c = 1 is in `data`
  while (!complete) {
    // One sub-block: take segments in sequence, drop the rest; it ends with
    // its last segment (seqno = blksize or c = 1, received or not in order)
    // or, if that never comes, with a timeout.
    std::uint8_t last_good = 0;
    bool heard = false;  // a segment of this sub-block came, in sequence or not
    bool stalled = false;
    while (true) {
      const std::optional<Payload> seg = receive_response(ctx, Dedupe::same_as_last);
      if (!seg) {
        if (stalled) fail_timeout(ctx);
        stalled = true;
        ++stats_.gap_recoveries;
        recovered = true;
        if (!heard) {
          // Nothing of this sub-block came: our last request (or the node's
          // whole answer) was lost. The node still waits for that request,
          // so it goes again as it was; an ack 0 instead would make a node
          // that missed our ack resend the sub-block we already hold.
          send_payload(unanswered);
          continue;
        }
        // The node is in this sub-block and its last segment was lost: say
        // how far we got; the node resends from there as a new sub-block.
        ack[1] = last_good;
        send_payload(ack);
        unanswered = ack;
        last_good = 0;
        heard = false;
        continue;
      }
      const auto seqno = static_cast<std::uint8_t>((*seg)[0] & 0x7FU);
      const bool c = ((*seg)[0] & kLastSegment) != 0;
      if (seqno == 0 || seqno > blksize) {
        fail(ctx, SdoAbort::bad_sequence,
             "segment with sequence number " + std::to_string(seqno) + " in a block of " + std::to_string(blksize));
      }
      stalled = false;
      heard = true;
      if (seqno == last_good + 1) {
        if (sized) {
          const std::size_t position = data.size() / 7 + 1;
          if (const std::string wrong = misplaced(position, total, c, size); !wrong.empty()) {
            // After a request sent again the node may be resending a
            // sub-block from where it was, not from where we are (two frames
            // lost): the data cannot be placed. Without one, the node broke
            // its own indicated size.
            if (recovered) {
              fail(ctx, SdoAbort::bad_sequence,
                   "sub-block cannot be placed after a lost frame: " + wrong + " (the transfer is void)");
            }
            fail(ctx, position > total || !c ? SdoAbort::length_too_high : SdoAbort::length_too_low, wrong);
          }
        }
        data.insert(data.end(), seg->begin() + 1, seg->end());
        last_good = seqno;
        complete = c;
      }
      if (seqno == blksize || c) break;
    }
    ack[1] = last_good;
    send_payload(ack);
    unanswered = ack;
    if (progress && !complete) progress(sized ? std::min(data.size(), size) : data.size(), size);
  }

  // End: n = bytes of the last segment that carry no data, and the CRC.
  Payload end{};
  for (bool resent = false;;) {
    const std::optional<Payload> e = receive_response(ctx, Dedupe::same_as_last);
    if (e) {
      end = *e;
      break;
    }
    if (resent) fail_timeout(ctx);
    resent = true;  // our last ack may have been lost
    recovered = true;
    ++stats_.gap_recoveries;
    send_payload(ack);
  }
  if ((end[0] & kBlockMask) != kBlockUploadEnd) {
    fail(ctx, SdoAbort::bad_command, "expected the end of a block upload, got " + hex(end));
  }
  const std::size_t unused = (end[0] >> 2) & 0x07U;
  if (unused > data.size())
    fail(ctx, SdoAbort::bad_command, "end frame says " + std::to_string(unused) + " unused bytes");
  data.erase(data.end() - static_cast<std::ptrdiff_t>(unused), data.end());
  if (sized && data.size() != size) {
    fail(ctx, SdoAbort::length_mismatch,
         "node indicated " + std::to_string(size) + " bytes and sent " + std::to_string(data.size()));
  }
  if (use_crc) {
    const std::uint16_t expected = get_u16(end, 1);
    const std::uint16_t computed = canopen::crc16_ccitt(data);
    if (expected != computed) {
      fail(ctx, SdoAbort::crc_error,
           "CRC error: node sent " + crc_text(expected) + ", data received has " + crc_text(computed));
    }
  }
  send_payload(Payload{kBlockUploadEndResponse});
  stats_.bytes += data.size();
  if (progress) progress(data.size(), sized ? size : data.size());
  return data;
}

// ---- block download -------------------------------------------------------------

void SdoClient::block_download(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data,
                               const Progress& progress) {
  const Ctx ctx{"block download", index, sub};
  if (data.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument(where(ctx) + ": value too large for an SDO transfer");
  }
  Session session(*this);
  const std::size_t size = data.size();
  send_payload(request(static_cast<std::uint8_t>(kBlockDownloadInitiate | (options_.crc ? kCrcSupported : 0U)), index,
                       sub, static_cast<std::uint32_t>(size)));
  const Payload r = expect_initiate(ctx);
  if ((r[0] & kBlockMask) != kBlockDownloadInitiated) {
    fail(ctx, SdoAbort::bad_command, "expected an initiate block download response, got " + hex(r));
  }
  const bool use_crc = options_.crc && (r[0] & kCrcSupported) != 0;
  std::uint8_t blksize = r[4];
  if (!valid_block_size(blksize)) {
    fail(ctx, SdoAbort::bad_block_size, "node offered block size " + std::to_string(blksize));
  }

  // Even an empty value takes one segment (c = 1, no data bytes).
  const std::size_t segments = std::max<std::size_t>(1, (size + 6) / 7);
  std::size_t next = 0;  // first segment the node has not acknowledged
  int stalled_blocks = 0;
  while (next < segments) {
    const std::size_t count = std::min<std::size_t>(blksize, segments - next);
    std::size_t sent = 0;
    std::optional<Payload> early;  // a response that came before the sub-block was out
    Payload tail{};                // the sub-block's last segment sent
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t seg = next + k;
      const bool last = seg + 1 == segments;
      Payload p{static_cast<std::uint8_t>((last ? kLastSegment : 0U) | (k + 1))};
      const std::size_t from = seg * 7;
      const std::size_t n = std::min<std::size_t>(7, size - std::min(size, from));
      std::copy_n(data.begin() + static_cast<std::ptrdiff_t>(from), n, p.begin() + 1);
      send_payload(p);
      tail = p;
      ++sent;
      // An abort stops the sub-block at once: segments sent to a node that
      // has left the transfer would be read as new requests.
      if (k + 1 < count) {
        early = poll_response(ctx);
        if (early) break;
      }
    }

    std::uint8_t ackseq = 0;
    std::uint8_t next_blksize = 0;
    for (bool resent_tail = false;;) {
      const std::optional<Payload> got =
          early ? std::exchange(early, std::nullopt) : receive_response(ctx, Dedupe::none);
      if (!got) {
        // The node acks at the sub-block's last segment; if that one was lost
        // it waits. Sent once more it completes the sub-block (a node that
        // did get it and whose ack was lost answers it with ackseq 0).
        if (resent_tail) fail_timeout(ctx);
        resent_tail = true;
        ++stats_.gap_recoveries;
        ++stats_.segments_resent;
        send_payload(tail);
        continue;
      }
      const Payload a = *got;
      if ((a[0] & kBlockMask) == kBlockDownloadAck) {
        // An ack for more than was sent is the previous sub-block's, repeated.
        if (a[1] > sent) {
          ++stats_.duplicates_dropped;
          continue;
        }
        last_ = a;
        ackseq = a[1];
        next_blksize = a[2];
        break;
      }
      if (last_ && a == *last_) {
        ++stats_.duplicates_dropped;
        continue;
      }
      fail(ctx, SdoAbort::bad_command, "expected a block download acknowledgement, got " + hex(a));
    }
    stats_.segments_resent += sent - ackseq;
    next += ackseq;
    stalled_blocks = ackseq == 0 ? stalled_blocks + 1 : 0;
    if (stalled_blocks >= kMaxStalledBlocks) {
      fail(ctx, SdoAbort::general_error,
           "node acknowledged no segment of " + std::to_string(kMaxStalledBlocks) + " sub-blocks in a row");
    }
    if (next < segments) {
      if (!valid_block_size(next_blksize)) {
        fail(ctx, SdoAbort::bad_block_size, "node asked for block size " + std::to_string(next_blksize));
      }
      blksize = next_blksize;
      if (progress) progress(next * 7, size);
    }
  }

  const auto unused = static_cast<std::uint8_t>(segments * 7 - size);
  Payload end{static_cast<std::uint8_t>(kBlockDownloadEnd | (unused << 2))};
  put_u16(end, 1, use_crc ? canopen::crc16_ccitt(data) : std::uint16_t{0});
  send_payload(end);
  while (true) {
    const Payload e = expect_response(ctx);
    if ((e[0] & kBlockMask) == kBlockDownloadEnded) break;
    // The last sub-block's ack, repeated (not byte-equal: the first ack was
    // compared with an earlier response).
    if ((e[0] & kBlockMask) == kBlockDownloadAck) {
      ++stats_.duplicates_dropped;
      continue;
    }
    fail(ctx, SdoAbort::bad_command, "expected the end of a block download, got " + hex(e));
  }
  stats_.bytes += size;
  if (progress) progress(size, size);
}

}  // namespace phalanx::host
