// Link health from the receiver's side: sequence gaps, duplicates, sample age and silence.
#pragma once

#include <cstdint>

namespace teleop::dds {

/// Fed with every sample the loop accepts (after the injected delay). Sequence numbers are
/// the sender's ticks: a jump of n > 1 means n - 1 samples were lost (or dropped on purpose).
class LinkHealth {
 public:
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
};

}  // namespace teleop::dds
