// Link health from the receiver's side: sequence gaps, duplicates, sample age and silence.
#pragma once

#include <cstdint>

namespace teleop::dds {

/// Fed with every sample the loop accepts (after the injected delay). Sequence numbers are
/// the sender's ticks: a jump of n > 1 means n - 1 samples were lost (or dropped on purpose).
class LinkHealth {
 public:
  /// Which run of the sender a sample comes from (every sample carries its sender's session).
  enum class Session {
    kCurrent,  ///< the session in use
    kNew,      ///< a new sender run (first, or restarted): its sequence numbers start over
    kRetired,  ///< a late sample of a session already replaced: never use it
    kForeign,  ///< another session while the current one is alive: a second sender, not used
  };

  /// Call before accept(), at the sample's release time. A new session is taken only once the
  /// current one has been silent for `takeover_silence_ns` (the watchdog time: a restarted
  /// peer cannot be back sooner, while a second live sender on the same topic can, and must
  /// not take over); it restarts the sequence tracking (a restarted peer's seq starts at 0
  /// again and must not be taken for stale). A sample of the session it replaced is counted
  /// stale. The counts (received, lost, stale) carry on across sessions.
  Session session(std::uint32_t id, std::int64_t now_ns, std::int64_t takeover_silence_ns) {
    if (has_session_ && id == session_) return Session::kCurrent;
    if (has_session_ && has_retired_ && id == retired_) {
      ++received_;
      ++stale_;
      return Session::kRetired;
    }
    if (has_session_ && has_last_ && silenceNs(now_ns) < takeover_silence_ns) {
      ++foreign_;
      return Session::kForeign;
    }
    if (has_session_) {
      retired_ = session_;
      has_retired_ = true;
    }
    session_ = id;
    has_session_ = true;
    has_last_ = false;
    has_offset_ = false;
    ++sessions_;
    return Session::kNew;
  }

  /// True (and counted) if the sample arrived more than `limit_ns` later than the link's best
  /// so far: arrival - sender stamp against the smallest such difference seen in this session.
  /// Only the two clocks' rates matter, not their offset (no clock synchronisation between
  /// hosts): the smallest difference leaks upward at 100 ppm, so the clocks may drift apart
  /// that fast. A late sample is old data (a burst of retransmissions after a partition, a
  /// stalled path): never fresh. Call after session(), before accept().
  bool late(std::int64_t sender_stamp_ns, std::int64_t arrival_ns, std::int64_t limit_ns) {
    const std::int64_t offset = arrival_ns - sender_stamp_ns;
    if (has_offset_) {
      const std::int64_t since = arrival_ns - best_arrival_ns_;
      const std::int64_t leaked = best_offset_ns_ + (since > 0 ? since / kLeakDivisor : 0);
      if (offset <= leaked) {
        best_offset_ns_ = offset;
        best_arrival_ns_ = arrival_ns;
      } else if (offset - leaked > limit_ns) {
        ++late_;
        return true;
      }
    } else {
      has_offset_ = true;
      best_offset_ns_ = offset;
      best_arrival_ns_ = arrival_ns;
    }
    return false;
  }

  /// Returns false for a duplicate or an older sample (not newer than the last one used).
  bool accept(std::uint64_t seq, std::int64_t release_ns, std::int64_t sender_stamp_ns,
              std::int64_t arrival_ns) {
    ++received_;
    if (has_last_ && seq <= last_seq_) {
      ++stale_;
      return false;
    }
    if (has_last_ && seq > last_seq_ + 1) lost_ += seq - last_seq_ - 1;
    has_last_ = true;
    last_seq_ = seq;
    last_release_ns_ = release_ns;
    last_stamp_ns_ = sender_stamp_ns;
    last_transit_ns_ = arrival_ns - sender_stamp_ns;
    last_delay_ns_ = release_ns - sender_stamp_ns;
    return true;
  }

  [[nodiscard]] bool hasSample() const { return has_last_; }
  [[nodiscard]] std::uint64_t lastSeq() const { return last_seq_; }
  /// The sender's clock on the last sample used.
  [[nodiscard]] std::int64_t lastStampNs() const { return last_stamp_ns_; }
  [[nodiscard]] std::uint64_t received() const { return received_; }
  [[nodiscard]] std::uint64_t lost() const { return lost_; }
  [[nodiscard]] std::uint64_t stale() const { return stale_; }
  /// Sender sessions taken (1 for a run without a peer restart).
  [[nodiscard]] std::uint64_t sessions() const { return sessions_; }
  /// Samples of another sender while the current one was alive (not used, not received).
  [[nodiscard]] std::uint64_t foreign() const { return foreign_; }
  /// Samples that came too late to be fresh (late()): not used.
  [[nodiscard]] std::uint64_t late() const { return late_; }
  /// Time since the last sample was released to the loop (the watchdog's input).
  [[nodiscard]] std::int64_t silenceNs(std::int64_t now_ns) const {
    return has_last_ ? now_ns - last_release_ns_ : 0;
  }
  /// arrival - sender stamp of the last sample: the network latency when both ends share a
  /// clock (one host, CLOCK_MONOTONIC); meaningless across hosts.
  [[nodiscard]] std::int64_t lastTransitNs() const { return last_transit_ns_; }
  /// release - sender stamp: the one-way delay the controller actually saw (same caveat).
  [[nodiscard]] std::int64_t lastDelayNs() const { return last_delay_ns_; }

 private:
  bool has_last_ = false;
  std::uint64_t last_seq_ = 0;
  std::uint64_t received_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t stale_ = 0;
  std::int64_t last_release_ns_ = 0;
  std::int64_t last_stamp_ns_ = 0;
  std::int64_t last_transit_ns_ = 0;
  std::int64_t last_delay_ns_ = 0;
  bool has_session_ = false;
  bool has_retired_ = false;
  std::uint32_t session_ = 0;
  std::uint32_t retired_ = 0;
  std::uint64_t sessions_ = 0;
  std::uint64_t foreign_ = 0;
  std::uint64_t late_ = 0;
  bool has_offset_ = false;
  std::int64_t best_offset_ns_ = 0;                    // smallest arrival - stamp (leaking upward)
  std::int64_t best_arrival_ns_ = 0;                   // when it was seen
  static constexpr std::int64_t kLeakDivisor = 10000;  // 100 ppm
};

}  // namespace teleop::dds
