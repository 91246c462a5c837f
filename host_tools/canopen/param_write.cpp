#include "host_tools/canopen/param_write.hpp"

#include <cstdio>

namespace phalanx::host {

namespace {

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08X", static_cast<unsigned>(v));
  return b;
}

SetInPlace classify(std::uint32_t crc, std::uint32_t old_crc, std::uint32_t new_crc) {
  if (crc == new_crc) return SetInPlace::new_set;
  if (crc == old_crc) return SetInPlace::old_set;
  return SetInPlace::other;
}

}  // namespace

Located locate(HostBus& bus, std::uint8_t node, std::uint32_t old_crc, std::uint32_t old_stored, std::uint32_t new_crc,
               Micros patience) {
  Located l;
  const Micros give_up = bus.now() + patience;
  while (true) {
    try {
      ParamLink link(bus, node);
      const FingerParamState st = link.state();
      l.committed_crc = st.committed_crc;
      l.stored_crc = st.stored_crc;
      l.committed = classify(st.committed_crc, old_crc, new_crc);
      l.stored = classify(st.stored_crc, old_stored, new_crc);
      return l;
    } catch (const SdoError&) {
      if (bus.now() >= give_up) return l;
      bus.wait(Micros(50'000));
    }
  }
}

std::string WriteReport::summary() const {
  std::string retries;
  if (!retried.empty()) {
    // Every retry is shown: a lost frame costs an attempt, and what failed
    // in it is the one trace of that loss the report gives.
    retries = "; " + std::to_string(attempts) + " attempts, retried after: ";
    for (std::size_t i = 0; i < retried.size(); ++i) retries += (i == 0 ? "" : " / ") + retried[i];
  }
  if (ok) {
    if (!written)
      return "unchanged (committed CRC " + hex32(committed_crc) + ")" +
             (stored == SetInPlace::new_set ? ", stored" : "") + retries;
    return "ok, committed CRC " + hex32(committed_crc) + ", verified" +
           (stored == SetInPlace::new_set ? ", stored" : " (not stored: lost at power-off; use --store)") + retries;
  }
  if (not_a_finger) return "refused: " + error;
  if (refused) return "refused: " + error + "; nothing applied" + retries;
  if (error.empty()) return "dry run";
  if (!sent) return "FAILED: " + error + " (the finger keeps the set it had)" + retries;
  return "FAILED: " + error + "; the finger holds " + to_string(committed) + " (committed CRC " + hex32(committed_crc) +
         "), stored: " + to_string(stored) + " (CRC " + hex32(stored_crc) + ")" + retries;
}

WriteReport write_set(HostBus& bus, std::uint8_t node, const FirmwareParams& p, const WriteOptions& o) {
  WriteReport r;
  r.new_crc = payload_crc(p);
  bool have_old = false;  // the finger's sets before anything was sent
  for (r.attempts = 1;; ++r.attempts) {
    try {
      ParamLink link(bus, node, o.sdo);
      if (o.identity && o.identity->finger()) link.set_identity(*o.identity);
      link.require_finger();  // identity first: nothing before it is sent
      const FingerParamState st = link.state();
      if (st.schema != firmware::kFirmwareParamsSchema) {
        r.refused = true;
        r.error = "the finger speaks parameter schema " + std::to_string(st.schema) + ", this tool " +
                  std::to_string(firmware::kFirmwareParamsSchema);
        r.committed = SetInPlace::old_set;
        r.committed_crc = st.committed_crc;
        return r;
      }
      if (!have_old) {
        r.changes = diff(link.read_committed(), p);
        r.old_crc = st.committed_crc;
        r.old_stored_crc = st.stored_crc;
        have_old = true;
      }
      if (o.dry_run) {
        r.committed = classify(st.committed_crc, r.old_crc, r.new_crc);
        r.committed_crc = st.committed_crc;
        return r;
      }
      if (st.committed_crc != r.new_crc) {
        r.sent = true;
        link.write(p, o.progress);
        r.written = true;
      }
      if (o.verify) link.verify(p);
      std::uint32_t stored = st.stored_crc;
      if (o.store && stored != r.new_crc) {
        r.sent = true;
        link.store();
        stored = r.new_crc;
      }
      r.ok = true;
      // The write of an earlier attempt that failed after it (in the commit's
      // wait, the readback) is this run's write too: not "unchanged".
      if (r.sent && r.old_crc != r.new_crc) r.written = true;
      r.error.clear();
      r.committed = SetInPlace::new_set;
      r.committed_crc = r.new_crc;
      r.stored_crc = stored;
      r.stored = classify(stored, r.old_stored_crc, r.new_crc);
      return r;
    } catch (const NotAFinger& e) {
      // Only the first check throws this, before anything was sent.
      if (e.kind() == NodeKind::absent && r.attempts <= o.retries) {
        r.retried.emplace_back(e.what());
        bus.wait(Micros(100'000));
        continue;
      }
      r.not_a_finger = e.kind() == NodeKind::foreign;
      r.error = std::string(e.what()) + "; nothing was sent";
      return r;
    } catch (const ParamRefused& e) {
      r.refused = true;
      r.error = e.what();
      const Located l = locate(bus, node, r.old_crc, r.old_stored_crc, r.new_crc);
      r.committed = l.committed;
      r.stored = l.stored;
      r.committed_crc = l.committed_crc;
      r.stored_crc = l.stored_crc;
      return r;
    } catch (const std::exception& e) {
      r.error = e.what();
      if (!have_old) {
        // Nothing was sent yet: the finger did not answer the first reads.
        if (r.attempts <= o.retries) {
          r.retried.push_back(r.error);
          bus.wait(Micros(100'000));
          continue;
        }
        r.error += "; nothing was sent";  // summary(): "the finger keeps the set it had"
        return r;
      }
      const Located l = locate(bus, node, r.old_crc, r.old_stored_crc, r.new_crc);
      r.committed = l.committed;
      r.stored = l.stored;
      r.committed_crc = l.committed_crc;
      r.stored_crc = l.stored_crc;
      if (r.attempts <= o.retries) {
        r.retried.push_back(r.error);
        continue;
      }
      return r;
    }
  }
}

}  // namespace phalanx::host
