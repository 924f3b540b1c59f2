// SPDX-License-Identifier: Apache-2.0
// A node, wired: the device behind its guard, the DDS endpoints, the start handshake, the I/O
// thread, one of the two clock drivers, and the ControlTick they all serve. The logic lives in
// the pieces (control_tick.hpp, drivers.hpp, io_thread.hpp, handshake.hpp, run_report.cpp);
// docs/architecture.md says which thread owns what.
#include "node.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "drivers.hpp"
#include "handshake.hpp"
#include "io_thread.hpp"
#include "phases.hpp"
#include "run_report.hpp"
#include "teleop/dds/shutdown_watchdog.hpp"
#include "teleop/hw/factory.hpp"
#include "teleop/hw/guarded_device.hpp"
#include "teleop/runtime/realtime.hpp"

namespace teleop::runtime {
namespace {

/// The smallest queue capacity of at least `items` (and 1023) that SpscQueue stores without
/// waste: one less than a power of two (it rounds capacity + 1 up to one; 4096 took 8192 slots).
std::size_t queueCapacity(double items) {
  std::size_t slots = 1024;
  while (static_cast<double>(slots) < items + 1.0 && slots < (std::size_t{1} << 22)) slots <<= 1;
  return slots - 1;
}

/// The inbox (listener -> loop). Real time: the loop drains it every tick, so it rides out a
/// 2 s stall of the loop (a longer one drops and counts, "samples dropped by full queues"; the
/// watchdog has long gone safe by then). Lock-step: it holds the peer's lead, at most both
/// delays and a batch (the pipeline), with room to spare; a drop there would stall the run.
std::size_t inboxCapacity(bool lockstep, std::size_t pipeline, double period_s) {
  return queueCapacity(lockstep ? static_cast<double>(pipeline) : 2.0 / period_s);
}

/// The loop -> I/O thread queues. Real time: 2 s of ticks, as the inbox. Lock-step waits for
/// room instead of dropping, and the I/O thread takes 32 ticks per wake-up: 1023 is plenty.
std::size_t outboxCapacity(bool lockstep, double period_s) {
  return queueCapacity(lockstep ? 0.0 : 2.0 / period_s);
}

std::string deviceName(const config::SystemConfig& cfg, hw::Side side) {
  const config::DeviceConfig& d = side == hw::Side::kMaster ? cfg.master_device : cfg.slave_device;
  return d.driver == config::DeviceConfig::Driver::kPlugin ? d.library : "simulated";
}

template <class W>
class Node {
 public:
  using Tick = control::ControlTick<typename W::Policy>;
  using StateWriter = typename IoThread<W>::StateWriter;
  using TelemetryWriter = typename IoThread<W>::TelemetryWriter;

  Node(const NodeOptions& options, const config::SystemConfig& cfg)
      : opt_(options),
        cfg_(cfg),
        lockstep_(options.clock == ClockMode::kLockstep),
        // The lock-step pipeline holds at most both delays' worth of samples.
        pipeline_(2 * (cfg.delayMasterToSlaveTicks() + cfg.delaySlaveToMasterTicks()) + 64),
        capacity_(std::max<std::size_t>(4096, pipeline_)),
        session_(static_cast<std::uint32_t>(std::random_device{}()) | 1U),
        device_(hw::makeDevice(cfg, W::kSide)),
        guard_(*device_, deviceName(cfg, W::kSide)),
        tick_(Tick::fromSystem(cfg, !lockstep_, false), W::Policy::sideConfig(cfg), guard_),
        inbox_(inboxCapacity(lockstep_, pipeline_, cfg.control_period_s), cfg.axes),
        channel_(outboxCapacity(lockstep_, cfg.control_period_s), lockstep_,
                 options.peer_timeout_s) {
    tick_.prepare(record_.tick);
    if (lockstep_) {
      lockstep_driver_.emplace(cfg, capacity_, inbox_, options.peer_timeout_s);
    } else {
      realtime_driver_.emplace(cfg, capacity_, inbox_);
    }
  }

  int run() {
    // A driver that cannot start is a setup problem, like a bad config: exit 2.
    for (auto [what, call] : {std::pair{"configure", &hw::Device::configure},
                              std::pair{"activate", &hw::Device::activate}}) {
      const hw::Result r = (guard_.*call)();
      if (!r.ok()) {
        std::fprintf(stderr, "%s: device %s failed: %s\n", W::kProcess, what, r.message);
        if (std::strcmp(what, "activate") == 0) guard_.deactivate();
        return kExitBadInput;
      }
    }
    hw::Activation activation(guard_);
    std::unique_ptr<telemetry::CsvWriter> csv;
    if (!opt_.csv_path.empty()) {
      // Before anything runs: an unwritable --csv is bad input, not a run without its record.
      try {
        csv = std::make_unique<telemetry::CsvWriter>(opt_.csv_path, cfg_.axes, W::kColumns);
        csv->linkColumns();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", W::kProcess, e.what());
        return kExitBadInput;
      }
    }

    Phases& ph = phases();
    ph.configured_ns = monotonicNs();
    // Every publisher and subscriber of this node (handshake included) in its pair: its
    // partition (native naming) or its topic namespace (ROS 2 naming).
    const std::string& pair = opt_.pair.empty() ? cfg_.pair : opt_.pair;
    const config::DdsNaming naming =
        opt_.dds_naming.empty() ? cfg_.dds_naming : *config::parseDdsNaming(opt_.dds_naming);
    dds::Participant participant(opt_.domain, opt_.participant_profile,
                                 std::string("teleop_") + W::kName, dds::PairScope{naming, pair},
                                 nullptr, dds::DiscoveryClient{opt_.discovery_servers, false});
    StateWriter state_writer(participant, W::kOut.state, W::kOut.state_batch, lockstep_,
                             dds::profiles::kStateWriter, dds::profiles::kStateBatchWriter,
                             channel_.stuck);
    TelemetryWriter telemetry_writer(participant, W::kOut.telemetry, W::kOut.telemetry_batch,
                                     lockstep_, dds::profiles::kTelemetryWriter,
                                     dds::profiles::kTelemetryBatchWriter, channel_.stuck);
    StatusPublisher status(participant, W::kOut.status, W::kRole, session_, published_);
    StateReader<W> state_reader(
        participant, lockstep_,
        lockstep_ ? std::string() : realtimeStateReaderProfile(participant, W::kProcess),
        [this](const typename W::InWire& s, bool last) { inbox_.onSample(s, last); },
        [this] { inbox_.rejected.fetch_add(1, std::memory_order_relaxed); });
    StartHandshake<W> handshake(participant, opt_, session_);
    // The master takes the operator's run-time commands (teleop_ctl) in real time; lock-step,
    // which must equal teleop_sim, takes none. The listener only validates and hands over.
    std::optional<dds::Reader<msg::OperatorCommandPubSubType>> command_reader;
    if (W::kMaster && !lockstep_) {
      if (participant.hasReaderProfile(dds::profiles::kCommandReader)) {
        try {
          command_reader.emplace(
              participant, dds::topics::kOperatorCommand, dds::profiles::kCommandReader,
              [this](const msg::OperatorCommand& c, const dds::fdds::SampleInfo&) {
                if (!dds::validCommand(c) || !commands_.push(c)) {
                  commands_rejected_.fetch_add(1, std::memory_order_relaxed);
                }
              });
        } catch (const dds::DdsError& e) {
          // e.g. DDS Security permissions from before the topic existed: the pair runs, the
          // operator's console cannot reach it, and the node says so.
          std::fprintf(stderr, "%s: warning: operator commands (teleop_ctl) are not taken: %s\n",
                       W::kProcess, e.what());
        }
      } else {
        std::fprintf(stderr,
                     "%s: warning: the QoS profiles have no data_reader 'command_reader': "
                     "operator commands (teleop_ctl) are not taken\n",
                     W::kProcess);
      }
    }

    ph.entities_ns = monotonicNs();
    status.publish(msg::Mode::WAITING_FOR_PEER, false, 0);
    if (!opt_.quiet) {
      std::fprintf(stderr, "%s: waiting for %s on DDS domain %u, pair %s%s (session %08x)\n",
                   W::kProcess, W::kPeer, opt_.domain, pair.c_str(),
                   naming == config::DdsNaming::kRos2 ? ", ROS 2 naming" : "", session_);
    }
    const int wait = handshake.waitForPeer(state_writer.matches(), state_reader.matches(),
                                           telemetry_writer.matches(), status);
    if (wait != kExitOk) return wait;
    ph.handshake_ns = handshake.agreedNs() > 0 ? handshake.agreedNs() : monotonicNs();
    if (handshake.joinedLate()) {
      tick_.joinRunningPeer();
      std::fprintf(stderr,
                   "%s: %s is already running (its tick %" PRIu64
                   ", session %08x): joining it, ramping in over %.3g s\n",
                   W::kProcess, W::kPeer, handshake.peerTick(), handshake.peerSession(),
                   cfg_.safety_reengage_s);
    }

    IoThread<W> io(channel_, state_writer, telemetry_writer, status, published_, std::move(csv),
                   opt_, cfg_, session_);
    auto step = [this](std::uint64_t k, std::int64_t stamp, const typename Tick::Peer& peer) {
      return this->step(k, stamp, peer);
    };
    const std::uint64_t ticks = cfg_.durationTicks();
    const std::int64_t wall_start = monotonicNs();
    bool completed = false;
    if (realtime_driver_) {
      prepareRealtime(W::kProcess, opt_.rt_priority, io.nativeHandle());
      const std::int64_t start = handshake.startNs();
      ph.tick0_ns = start > 0 ? start : monotonicNs();
      completed = realtime_driver_->run(ph.tick0_ns, ticks, step);
    } else {
      lockstep_driver_->expectSession(handshake.peerSession());
      ph.tick0_ns = wall_start;
      completed = lockstep_driver_->run(ticks, step, [this] { channel_.wake(); });
    }
    ph.last_tick_ns = monotonicNs();
    const std::int64_t wall_ns = ph.last_tick_ns - wall_start;
    activation.release();

    // Lock-step's tail: a reader still catching up gets --peer-timeout more to take it.
    if (completed) {
      channel_.deadline_ns.store(monotonicNs() +
                                 static_cast<std::int64_t>(opt_.peer_timeout_s * 1e9));
    } else {
      channel_.abort.store(true);
    }
    // Lock-step's tail may take until the deadline; beyond it (and in real time) the thread is
    // given kIoFinishGrace.
    const std::int64_t tail_ns =
        completed && lockstep_ ? channel_.deadline_ns.load() - monotonicNs() : 0;
    const auto finished =
        io.finish(std::chrono::nanoseconds(std::max<std::int64_t>(tail_ns, 0)) + kIoFinishGrace);
    const bool csv_ok = finished == IoThread<W>::Finish::kOk;
    ph.reported_ns = monotonicNs();
    // The run's result is known: say it before the middleware's shutdown, which can hang.
    std::string error = completed ? silentPeer() : failure();
    if (finished == IoThread<W>::Finish::kStuck && error.empty()) {
      error = "the I/O thread (DDS writes, the CSV) did not finish within " +
              std::to_string(kIoFinishGrace.count()) +
              " s: a write that does not return (docs/safety.md)";
    }
    RunFacts f = facts(completed, wall_ns);
    f.malformed = state_reader.malformed() + handshake.malformed();
    f.ignored_status = handshake.ignored();
    printRunReport(f);
    const std::uint64_t rejected_commands =
        commands_rejected_.load() + (command_reader ? command_reader->malformed() : 0);
    if (commands_applied_ > 0 || rejected_commands > 0) {
      std::fprintf(stderr, "%s: operator: %" PRIu64 " command(s) applied, %" PRIu64 " rejected\n",
                   W::kProcess, commands_applied_, rejected_commands);
    }
    printStartup(W::kProcess, ph);
    if (!error.empty()) std::fprintf(stderr, "%s: %s\n", W::kProcess, error.c_str());
    if (finished == IoThread<W>::Finish::kStuck) {
      // That thread is inside the middleware (or a write to the CSV) for good: destroying the
      // entities it holds would hang or crash. The result is said; leave without destructors.
      std::fflush(stderr);
      std::fflush(stdout);
      _exit(kExitRuntimeError);
    }
    const int code = error.empty() && csv_ok ? kExitOk : kExitRuntimeError;
    // Let the peer (and a recorder) acknowledge everything before the writers go away: the
    // state and telemetry writers share one budget. A recorder we were told to wait for gets
    // 8 s: on an overloaded host (8 recorded pairs on 2 vCPUs) a live recorder was more than
    // the former 2 s per writer behind, and what it had not acknowledged was lost with the
    // writer. A recorder that died is unmatched after its lease (5 s) and ends the wait sooner.
    // The waits take at most budget + 0.5 s; the watchdog ends a teardown that hangs.
    const auto budget = std::chrono::milliseconds(opt_.wait_for_recorder ? 8000 : 4000);
    dds::armShutdownWatchdog(
        W::kProcess, code,
        std::chrono::duration_cast<std::chrono::seconds>(budget) + std::chrono::seconds(6));
    status.publish(msg::Mode::STOPPED, true, tick_.ticksDone());
    const auto acks_until = std::chrono::steady_clock::now() + budget;
    // What is left of the budget, at least `floor`.
    auto rest = [&](std::chrono::milliseconds floor) {
      return std::max(floor, std::chrono::duration_cast<std::chrono::milliseconds>(
                                 acks_until - std::chrono::steady_clock::now()));
    };
    state_writer.waitForAcks(budget);
    telemetry_writer.waitForAcks(rest(std::chrono::milliseconds(1)));
    // The final status carries the counts a recorder's loss check compares against.
    status.waitForAcks(rest(std::chrono::milliseconds(500)));
    ph.acked_ns = monotonicNs();
    return code;  // the DDS entities are deleted on the way out
  }

 private:
  /// One tick, on the loop thread: the tick itself, its state handed to the I/O thread before
  /// the device write, then its record. Returns false to end the run.
  bool step(std::uint64_t k, std::int64_t stamp_ns, const typename Tick::Peer& peer) {
    // Real time: an I/O thread that stopped (a write that never returns) leaves the peer
    // without our samples and this side without its record: end the run and say so.
    if (realtime_driver_ && channel_.ioStalled(stamp_ns)) {
      channel_.stalled_at = k;
      return false;
    }
    if constexpr (W::kMaster) applyCommands();
    const auto outcome =
        tick_.tick(k, stamp_ns, peer, record_.tick, [&](const typename Tick::Record& r) {
          dds::toWire(r.outgoing, stamp_ns, session_, out_wire_);
          return channel_.handOver(channel_.state_out, out_wire_, channel_.state_out_overflow, k);
        });
    if (tick_.ticksDone() != k + 1) return false;  // ended before the tick was done: no record
    const dds::LinkHealth& h = health();
    record_.peer_seq = h.lastSeq();
    record_.peer_stamp_ns = h.lastStampNs();
    record_.peer_age_ns = realtime_driver_ ? realtime_driver_->silenceNs(stamp_ns) : 0;
    record_.received = h.received();
    // A sample the injector dropped never reaches the link health: it is a sequence gap there.
    record_.lost = h.lost();
    record_.rejected = inbox_.rejected.load(std::memory_order_relaxed);
    record_.overruns = realtime_driver_ ? realtime_driver_->overruns() : 0;
    if (realtime_driver_) record_.clock = realtime_driver_->clock().estimate();
    if (!channel_.handOver(channel_.records, record_, channel_.records_overflow, k)) return false;
    channel_.recorded();
    return outcome == Tick::Outcome::kContinue;
  }

  /// The operator's commands received since the last tick, in order, each field as its `fields`
  /// bit says, into the master's controls for this tick on. Does not allocate or lock.
  void applyCommands() {
    msg::OperatorCommand c;
    while (commands_.pop(c)) {
      core::MasterSide::Controls controls = tick_.commands();
      if (c.fields() & dds::kCommandFollow) controls.enabled = c.follow_enabled();
      if (c.fields() & dds::kCommandClutch) controls.clutch = c.clutch();
      if (c.fields() & dds::kCommandScale) controls.position_scale = c.position_scale();
      tick_.setCommands(controls);
      ++commands_applied_;
    }
  }

  [[nodiscard]] const dds::LinkHealth& health() const {
    return realtime_driver_ ? realtime_driver_->health() : lockstep_driver_->health();
  }

  /// Lock-step's writers are KEEP_ALL: a reader that is alive but does not acknowledge (a
  /// recorder whose disk hangs, a tool that stopped taking samples) makes them refuse writes.
  static std::string stuckReaderText() {
    return std::string("a reader of ") + W::kOut.state_batch + " or " + W::kOut.telemetry_batch +
           " does not acknowledge (a stuck recorder or tool?)";
  }

  /// A real-time run that completed without a single sample from the peer (long enough for
  /// one to arrive: the delay and a watchdog period) had no peer: a failure, not "finished".
  std::string silentPeer() const {
    if (lockstep_ || health().received() > 0) return {};
    const double needed_s = W::inDelayS(cfg_) + cfg_.safety_watchdog_s;
    if (static_cast<double>(tick_.ticksDone()) * cfg_.control_period_s <= needed_s) return {};
    return std::string("no sample from ") + W::kPeer + " was received during the run";
  }

  /// Why a run that did not complete ended (empty: a stop signal).
  std::string failure() const {
    const std::string timeout = std::to_string(static_cast<int>(opt_.peer_timeout_s));
    const char* device = tick_.deviceError();
    if (guard_.threw()) return std::string(guard_.threwMessage()) + " (device deactivated)";
    if (device != nullptr && tick_.deviceDeactivated()) {
      return std::string("the device asked to be deactivated: ") + device;
    }
    if (device != nullptr && !lockstep_) {
      char buf[112];
      std::snprintf(buf, sizeof buf,
                    " (failing for %" PRIu64 " ticks in a row: safety.device_error_s = %.3g s)",
                    tick_.deviceErrorRun(), cfg_.safety_device_error_s);
      return std::string("device error: ") + device + buf;
    }
    if (device != nullptr) return std::string("device error: ") + device;
    if (channel_.stalled_at != UINT64_MAX) {
      return "tick " + std::to_string(channel_.stalled_at) + ": the I/O thread (DDS writes, " +
             "the CSV) made no progress for " + std::to_string(kIoStallNs / 1000000000) +
             " s: a write that does not return (docs/safety.md); the run ended";
    }
    if (channel_.stuck_at != UINT64_MAX) {
      return "tick " + std::to_string(channel_.stuck_at) + ": nothing published for " + timeout +
             " s: " + stuckReaderText();
    }
    if (lockstep_driver_ && lockstep_driver_->lostPeerAt() != UINT64_MAX) {
      return "lost " + std::string(W::kPeer) + ": no sample for its tick " +
             std::to_string(lockstep_driver_->lostPeerAt()) + " within " + timeout + " s" +
             (channel_.stuck.load() ? "; meanwhile our own writes were refused: " +
                                          stuckReaderText() + ", which stalls the peer too"
                                    : std::string());
    }
    return {};
  }

  RunFacts facts(bool completed, std::int64_t wall_ns) const {
    RunFacts f;
    f.process = W::kProcess;
    f.side = W::kName;
    f.realtime = !lockstep_;
    f.completed = completed;
    f.stopped_by_signal = g_stop.load();
    f.ticks_done = tick_.ticksDone();
    f.period_s = cfg_.control_period_s;
    f.wall_ns = wall_ns;
    const dds::LinkHealth& h = health();
    f.received = h.received();
    f.lost = h.lost();
    f.rejected = inbox_.rejected.load();
    f.stale = h.stale();
    f.late = h.late();
    f.foreign = h.foreign() + (lockstep_driver_ ? lockstep_driver_->foreign() : 0);
    f.implausible = h.implausible();
    f.rebased = h.rebased();
    f.state_published = published_.state.load();
    f.telemetry_published = published_.telemetry.load();
    f.telemetry_unread = published_.telemetry_unread.load();
    f.queue_overflow = inbox_.overflow.load() + channel_.state_out_overflow.load() +
                       channel_.records_overflow.load();
    if (realtime_driver_) {
      const RealtimeDriver<W>& d = *realtime_driver_;
      f.dropped_by_loss = d.injector().droppedByLoss();
      f.overruns = d.overruns();
      f.lateness = &d.lateness();
      f.transit = &d.transit();
      f.extra_delay = &d.extraDelay();
      f.in_delay_s = W::inDelayS(cfg_);
      f.clock = d.clock().estimate();
      f.round_trip = &d.roundTrip();
    }
    const control::Supervisor& s = tick_.supervisor();
    f.faults = s.faults();
    f.last_fault = control::toString(s.lastFault());
    f.peer_sessions = s.peerSessions();
    f.device_error_ticks = tick_.deviceErrorTicks();
    f.mode_at_exit = control::toString(tick_.safety().mode);
    const auto& limit = W::Policy::sideConfig(cfg_).command_limit_N;
    f.limited = std::any_of(limit.begin(), limit.end(), [](double l) { return l > 0.0; });
    f.side_saturations = tick_.side().saturations();
    f.device_saturations = guard_.saturationCount();
    f.stuck_reader = stuckReaderText();
    return f;
  }

  // Set up once, read by every thread.
  const NodeOptions& opt_;
  const config::SystemConfig& cfg_;
  const bool lockstep_;
  const std::size_t pipeline_;  // lock-step: the most peer samples held at once, with room
  const std::size_t capacity_;  // lock-step's reorder slots; the delay injector's bound
  const std::uint32_t session_;
  // The loop's own (and the main thread's before and after it).
  std::unique_ptr<hw::Device> device_;
  hw::GuardedDevice guard_;
  Tick tick_;
  NodeRecord<W> record_;
  typename W::OutWire out_wire_;
  std::optional<RealtimeDriver<W>> realtime_driver_;
  std::optional<LockstepDriver<W>> lockstep_driver_;
  // Crossing threads: listener -> loop, loop -> I/O thread, I/O thread -> status and report.
  Inbox<W> inbox_;
  IoChannel<W> channel_;
  PublishedCounts published_;
  // The operator's commands (the master's command listener -> the loop), checked.
  dds::SpscQueue<msg::OperatorCommand> commands_{63};
  std::atomic<std::uint64_t> commands_rejected_{0};  // invalid, or the queue full
  std::uint64_t commands_applied_ = 0;               // the loop's
};

}  // namespace

int runMaster(const NodeOptions& options, const config::SystemConfig& cfg) {
  Node<MasterWire> node(options, cfg);
  return node.run();
}

int runSlave(const NodeOptions& options, const config::SystemConfig& cfg) {
  Node<SlaveWire> node(options, cfg);
  return node.run();
}

}  // namespace teleop::runtime
