// SPDX-License-Identifier: Apache-2.0
// The node's I/O thread and the queues the loop feeds it: DDS writes (state and telemetry,
// per tick or in lock-step batches), the status topic while running, the CSV and the live
// status line. The loop only copies into preallocated queues and posts a semaphore, so it never
// allocates, locks, prints or waits on the middleware.
#pragma once

#include <semaphore.h>

#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <thread>

#include "dds_io.hpp"
#include "status.hpp"
#include "teleop/config/config.hpp"
#include "teleop/control/control_tick.hpp"
#include "teleop/dds/spsc_queue.hpp"
#include "teleop/runtime/clock.hpp"
#include "teleop/runtime/node.hpp"
#include "teleop/runtime/stop_signal.hpp"
#include "teleop/telemetry/csv.hpp"
#include "wire.hpp"

namespace teleop::runtime {

inline msg::Mode wireMode(control::Supervisor::Mode m) {
  switch (m) {
    case control::Supervisor::Mode::kRunning:
      return msg::Mode::RUNNING;
    case control::Supervisor::Mode::kSafe:
      return msg::Mode::SAFE;
    case control::Supervisor::Mode::kStopped:
      return msg::Mode::STOPPED;
    default:
      return msg::Mode::WAITING_FOR_PEER;
  }
}

/// What the loop hands the I/O thread every tick: the tick's own record and the link's state.
template <class W>
struct NodeRecord {
  typename control::ControlTick<typename W::Policy>::Record tick;
  std::uint64_t peer_seq = 0;
  std::int64_t peer_stamp_ns = 0;
  std::int64_t peer_age_ns = 0;
  std::uint64_t received = 0;
  std::uint64_t lost = 0;
  std::uint64_t rejected = 0;
  std::uint64_t overruns = 0;
  core::ClockEstimator::Estimate clock;  ///< the clock exchange's (real time)
};

/// Real time: how long the I/O thread may show no sign of life, while the loop runs, before the
/// loop ends the run.
/// Its legitimate stalls are a write blocked up to the QoS's max_blocking_time (100 ms) and
/// its 100 ms wake-up; one that lasts is a write that never returns. Fast DDS 2.9.1 has been
/// seen to deadlock a writer for good when a reliable reader left while repairs to it were
/// queued (docs/safety.md), and a --csv pipe nobody reads blocks the same way. The peer then
/// hears nothing and goes to its safe state; this side must not run on blind and silent.
inline constexpr std::int64_t kIoStallNs = 2'000'000'000;
/// How long the end of a run waits for the I/O thread beyond its own deadline.
inline constexpr std::chrono::seconds kIoFinishGrace{5};

/// Loop -> I/O thread. The loop is the only producer, the I/O thread the only consumer.
template <class W>
class IoChannel {
 public:
  IoChannel(std::size_t capacity, bool lockstep, double peer_timeout_s)
      : state_out(capacity),
        records(capacity),
        lockstep_(lockstep),
        peer_timeout_ns_(static_cast<std::int64_t>(peer_timeout_s * 1e9)) {
    sem_init(&sem, 0, 0);
  }
  ~IoChannel() { sem_destroy(&sem); }
  IoChannel(const IoChannel&) = delete;
  IoChannel& operator=(const IoChannel&) = delete;

  /// Queues for the I/O thread. Real time never waits: a full queue drops and counts.
  /// Lock-step waits for room (the I/O thread behind a slow reader, a recorder): the run slows
  /// down and loses nothing. A wait longer than --peer-timeout (a reader that stays alive but
  /// never acknowledges holds the I/O thread's writes) ends the run: returns false, and
  /// `stuck_at` says at which tick.
  template <class Queue, class Item>
  bool handOver(Queue& queue, const Item& item, std::atomic<std::uint64_t>& overflow,
                std::uint64_t tick) {
    std::int64_t waited_from = 0;
    while (!queue.push(item)) {
      if (!lockstep_ || g_stop.load(std::memory_order_relaxed)) {
        overflow.fetch_add(1, std::memory_order_relaxed);
        return true;
      }
      const std::int64_t now = monotonicNs();
      if (waited_from == 0) waited_from = now;
      if (now - waited_from > peer_timeout_ns_) {
        stuck_at = tick;
        return false;
      }
      unposted_ = 1;
      wake();
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return true;
  }

  /// Real time wakes the I/O thread every tick (the peer needs the sample now). Lock-step hands
  /// over in batches, and before it blocks for the peer, so a small delay never waits for a
  /// batch: waking a thread per tick costs more than the tick.
  void recorded() {
    if (!lockstep_ || ++unposted_ >= dds::kMaxBatchTicks) wake();
  }
  void wake() {
    if (unposted_ == 0 && lockstep_) return;
    unposted_ = 0;
    sem_post(&sem);
  }

  dds::SpscQueue<typename W::OutWire> state_out;
  dds::SpscQueue<NodeRecord<W>> records;
  sem_t sem{};
  std::atomic<std::uint64_t> state_out_overflow{0};  // written by the loop
  std::atomic<std::uint64_t> records_overflow{0};    // written by the loop
  std::uint64_t stuck_at = UINT64_MAX;               // loop only: the tick it gave up at
  std::atomic<bool> stop{false};                     // main -> I/O: drain and leave
  std::atomic<bool> abort{false};                    // the run failed: stop retrying writes
  std::atomic<std::int64_t> deadline_ns{0};          // the run is over: retry until then
  std::atomic<bool> stuck{false};                    // I/O: a lock-step write is being refused
  // The I/O thread's signs of life: one at every wake-up and after every record.
  std::atomic<std::uint64_t> io_beats{0};
  std::uint64_t stalled_at = UINT64_MAX;  // loop only: the tick that found the I/O thread stalled

  /// Real time, on the loop, once per tick: true once the I/O thread has shown no sign of life
  /// for kIoStallNs while the loop itself ran. The silence is timed from the later of the last
  /// beat seen and the loop's own last gap of more than kLoopGapNs: a process frozen as a whole
  /// (SIGSTOP, a suspended VM) is not taken for a stall when it is thawed, nor is the burst of
  /// late ticks it then runs (2000 ticks in a fraction of a second, before the I/O thread is
  /// scheduled again; a count of ticks without a beat took that for a stall).
  [[nodiscard]] bool ioStalled(std::int64_t now_ns) {
    const std::uint64_t beats = io_beats.load(std::memory_order_relaxed);
    if (beats != beats_seen_ || now_ns - last_check_ns_ > kLoopGapNs) {
      beats_seen_ = beats;
      silent_since_ns_ = now_ns;
    }
    last_check_ns_ = now_ns;
    return now_ns - silent_since_ns_ > kIoStallNs;
  }

 private:
  bool lockstep_;
  std::int64_t peer_timeout_ns_;
  int unposted_ = 0;  // loop only: records queued since the I/O thread was last woken
  // Loop only: the I/O thread's beats as last seen, since when, and the loop's last check.
  static constexpr std::int64_t kLoopGapNs = 100'000'000;
  std::uint64_t beats_seen_ = 0;
  std::int64_t silent_since_ns_ = 0;
  std::int64_t last_check_ns_ = 0;
};

template <class W>
class IoThread {
 public:
  using StateWriter = TickWriter<typename W::OutWirePubSub, typename W::OutBatchPubSub>;
  using TelemetryWriter = TickWriter<msg::TelemetryPubSubType, msg::TelemetryBatchPubSubType>;

  /// `csv` may be null (no --csv). Starts the thread.
  IoThread(IoChannel<W>& channel, StateWriter& state, TelemetryWriter& telemetry,
           StatusPublisher& status, PublishedCounts& published,
           std::unique_ptr<telemetry::CsvWriter> csv, const NodeOptions& opt,
           const config::SystemConfig& cfg, std::uint32_t session)
      : ch_(channel),
        state_(state),
        telemetry_(telemetry),
        status_(status),
        published_(published),
        csv_(std::move(csv)),
        opt_(opt),
        cfg_(cfg),
        session_(session),
        thread_([this] { run(); }) {}

  /// Joins (a thread left joinable would std::terminate on any way out). After a kStuck finish
  /// the owner leaves with _exit and never gets here.
  ~IoThread() {
    if (thread_.joinable()) {
      ch_.stop.store(true);
      sem_post(&ch_.sem);
      thread_.join();
    }
  }
  IoThread(const IoThread&) = delete;
  IoThread& operator=(const IoThread&) = delete;

  enum class Finish { kOk, kCsvFailed, kStuck };
  /// Drains what is queued and ends the thread, waiting at most `bound` for it. kCsvFailed: the
  /// CSV could not be written (the message is printed). kStuck: the thread is still inside a
  /// write that does not return; it is left running, and the caller must leave with _exit
  /// (destroying what that thread uses would hang or crash).
  Finish finish(std::chrono::nanoseconds bound) {
    if (thread_.joinable()) {
      ch_.stop.store(true);
      sem_post(&ch_.sem);
      const auto until = std::chrono::steady_clock::now() + bound;
      while (!done_.load()) {
        if (std::chrono::steady_clock::now() > until) return Finish::kStuck;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      thread_.join();
    }
    return csv_ok_ ? Finish::kOk : Finish::kCsvFailed;
  }

  [[nodiscard]] pthread_t nativeHandle() { return thread_.native_handle(); }

 private:
  void run() {
    telemetry::TelemetryRow row = telemetry::TelemetryRow::zeros(cfg_.axes);
    NodeRecord<W> rec;
    const GiveUp give_up{ch_.abort, ch_.deadline_ns};
    const bool realtime = opt_.clock == ClockMode::kRealtime;
    std::int64_t next_line = monotonicNs();
    std::int64_t next_status = 0;
    msg::Mode last_mode = msg::Mode::WAITING_FOR_PEER;
    std::uint32_t last_peer_session = 0;
    bool printed = false;
    while (true) {
      semWaitFor(&ch_.sem, 100000000);
      ch_.io_beats.fetch_add(1, std::memory_order_relaxed);
      bool any = false;
      // Lock-step: what the loop queued since the last wake-up goes out in batches, the last
      // one partial (the loop wakes us before it waits for the peer).
      while (ch_.state_out.pop(state_.next())) {
        any = true;
        published_.state.fetch_add(state_.commit(give_up));
      }
      published_.state.fetch_add(state_.flush(give_up));
      while (ch_.records.pop(rec)) {
        any = true;
        // Real time without a telemetry reader (no recorder): nothing to send, and the write
        // would cost the history's bookkeeping every tick. A recorder's loss check counts
        // what was written, so this loses it nothing.
        if (telemetry_.unread()) {
          published_.telemetry_unread.fetch_add(1);
        } else {
          toTelemetry(rec, telemetry_.next());
          published_.telemetry.fetch_add(telemetry_.commit(give_up));
        }
        const msg::Mode mode = wireMode(rec.tick.mode);
        const bool mode_changed = mode != last_mode;
        if (realtime) {
          if (printed && (mode_changed || rec.tick.peer_session != last_peer_session)) {
            std::fputc('\n', stderr);
          }
          reportEvents(rec, last_mode, last_peer_session);
          // The status while running: the mode and the ticks done, every kStatusPeriodNs and at
          // every mode change (a restarted peer learns from it that we are already running).
          const std::int64_t now_ns = monotonicNs();
          if (mode_changed || now_ns >= next_status) {
            status_.publish(mode, false, rec.tick.tick + 1);
            next_status = now_ns + kStatusPeriodNs;
          }
        }
        last_mode = mode;
        last_peer_session = rec.tick.peer_session;
        if (csv_) {
          row.t_s = static_cast<double>(rec.tick.tick) * cfg_.control_period_s;
          W::Policy::fillRow(rec.tick.reading, rec.tick.side, row);
          csv_->writeWithLink(row, rec.tick.tick, rec.tick.stamp_ns, rec.peer_seq,
                              rec.peer_stamp_ns, static_cast<int>(mode), rec.tick.engagement);
        }
        const std::int64_t now = monotonicNs();
        ch_.io_beats.fetch_add(1, std::memory_order_relaxed);
        if (!opt_.quiet && now >= next_line) {
          next_line = now + static_cast<std::int64_t>(opt_.status_interval_s * 1e9);
          printLine(rec);
          printed = true;
        }
      }
      published_.telemetry.fetch_add(telemetry_.flush(give_up));
      if (!any && ch_.stop.load()) break;
    }
    if (printed) std::fputc('\n', stderr);
    if (csv_) {
      try {
        csv_->close();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", W::kProcess, e.what());
        csv_ok_ = false;
      }
    }
    done_.store(true);
  }

  void printLine(const NodeRecord<W>& rec) const {
    char line[160];
    W::Policy::status(rec.tick.side, line, sizeof line);
    std::fprintf(stderr,
                 "\r%s t %7.2f s  %s  link age %5.1f ms  lost %" PRIu64 "  overruns %" PRIu64 "   ",
                 W::kName, static_cast<double>(rec.tick.tick) * cfg_.control_period_s, line,
                 static_cast<double>(rec.peer_age_ns) * 1e-6, rec.lost, rec.overruns);
  }

  /// One line on stderr per safety event: entering safe mode and why, running again, a
  /// restarted peer.
  void reportEvents(const NodeRecord<W>& rec, msg::Mode before, std::uint32_t peer_before) const {
    const double t_s = static_cast<double>(rec.tick.tick) * cfg_.control_period_s;
    const std::uint32_t peer = rec.tick.peer_session;
    if (peer_before != 0 && peer != peer_before) {
      std::fprintf(stderr, "%s: t %.3f s: %s restarted: new session %08x (was %08x)\n", W::kProcess,
                   t_s, W::kPeer, peer, peer_before);
    }
    const msg::Mode mode = wireMode(rec.tick.mode);
    if (mode == before) return;
    if (mode == msg::Mode::SAFE) {
      const bool device = rec.tick.reason == control::Supervisor::Reason::kDeviceError;
      const char* why = device && rec.tick.device_message ? rec.tick.device_message : "";
      std::fprintf(
          stderr, "%s: t %.3f s: safe mode (%s%s%s): %s\n", W::kProcess, t_s,
          control::toString(rec.tick.reason), *why ? ": " : "", why,
          W::kSide == hw::Side::kMaster ? "reflected force fading out" : "holding position");
    } else if (mode == msg::Mode::RUNNING && before == msg::Mode::SAFE) {
      std::fprintf(stderr, "%s: t %.3f s: running again, ramping in over %.3g s\n", W::kProcess,
                   t_s, cfg_.safety_reengage_s);
    }
  }

  void toTelemetry(const NodeRecord<W>& rec, msg::Telemetry& m) const {
    const auto& t = rec.tick;
    m.seq(t.tick);
    m.stamp_ns(t.stamp_ns);
    m.session(session_);
    m.role(W::kRole);
    m.mode(wireMode(t.mode));
    m.axes(static_cast<std::uint8_t>(cfg_.axes));
    m.truth_known(t.reading.truth_known);
    dds::put(t.reading.position_m, m.measured_position_m());
    dds::put(t.reading.true_position_m, m.true_position_m());
    dds::put(t.reading.true_velocity_m_per_s, m.true_velocity_m_per_s());
    dds::put(t.reading.true_force_N, m.true_force_N());
    W::fillTelemetry(t.side, m);
    m.peer_valid(t.side.peer_valid);
    m.peer_seq(rec.peer_seq);
    m.peer_age_ns(rec.peer_age_ns);
    m.samples_received(rec.received);
    m.samples_lost(rec.lost);
    m.samples_rejected(rec.rejected);
    m.overruns(rec.overruns);
    m.round_trip_ns(rec.clock.round_trip_ns);
    m.clock_offset_ns(rec.clock.offset_ns);
    m.delay_in_ns(rec.clock.delay_in_ns);
    m.delay_out_ns(rec.clock.delay_out_ns);
    m.actuator_saturations(t.saturations);
    m.cartesian_known(t.reading.cartesian_known);
    for (std::size_t i = 0; i < 3; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      m.ee_position_m()[i] = t.reading.end_effector_m[k];
      m.ee_force_N()[i] = t.reading.cartesian_force_N[k];
    }
  }

  static constexpr std::int64_t kStatusPeriodNs = 100000000;  // 10 Hz status while running

  IoChannel<W>& ch_;
  StateWriter& state_;
  TelemetryWriter& telemetry_;
  StatusPublisher& status_;
  PublishedCounts& published_;
  std::unique_ptr<telemetry::CsvWriter> csv_;
  const NodeOptions& opt_;
  const config::SystemConfig& cfg_;
  std::uint32_t session_;
  bool csv_ok_ = true;
  std::atomic<bool> done_{false};  // run() has returned: finish() may join
  std::thread thread_;             // last: started once everything above is set
};

}  // namespace teleop::runtime
