#include "teleop/runtime/node.hpp"

#include <semaphore.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include <unistd.h>

#include "teleop.h"
#include "teleop/config/config.hpp"
#include "teleop/core/sides.hpp"
#include "teleop/dds/convert.hpp"
#include "teleop/dds/delay_injector.hpp"
#include "teleop/dds/entities.hpp"
#include "teleop/dds/link_health.hpp"
#include "teleop/dds/shutdown_watchdog.hpp"
#include "teleop/dds/spsc_queue.hpp"
#include "teleop/hw/factory.hpp"
#include "teleop/hw/plugin_loader.hpp"
#include "teleop/runtime/clock.hpp"
#include "teleop/runtime/realtime.hpp"
#include "teleop/runtime/stop_signal.hpp"
#include "teleop/runtime/supervisor.hpp"
#include "teleop/telemetry/csv.hpp"
#include "teleopPubSubTypes.h"

namespace teleop::runtime {
namespace {

/// Waits on `sem` until CLOCK_REALTIME-free deadline `ns_from_now` (sem_clockwait is glibc 2.30+).
void semWaitFor(sem_t* sem, std::int64_t ns_from_now) {
  timespec deadline = toTimespec(monotonicNs() + ns_from_now);
  while (sem_clockwait(sem, CLOCK_MONOTONIC, &deadline) != 0 && errno == EINTR) {
  }
}

// ------------------------------------------------------------------------------------------
// Latency statistics without allocation in the loop: a fixed histogram in microseconds.

class Histogram {
 public:
  void add(std::int64_t ns) {
    const std::int64_t us = std::max<std::int64_t>(0, ns / 1000);
    ++bins_[static_cast<std::size_t>(std::min<std::int64_t>(us, kBins - 1))];
    ++count_;
    max_ns_ = std::max(max_ns_, ns);
  }
  [[nodiscard]] std::uint64_t count() const { return count_; }
  [[nodiscard]] double maxUs() const { return static_cast<double>(max_ns_) / 1000.0; }
  /// The q-quantile in microseconds (bin resolution 1 us; the last bin is open-ended).
  [[nodiscard]] double quantileUs(double q) const {
    if (count_ == 0) return 0.0;
    const auto target = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      seen += bins_[i];
      if (seen >= target) return static_cast<double>(i);
    }
    return static_cast<double>(kBins - 1);
  }

 private:
  static constexpr std::int64_t kBins = 100000;  // 100 ms in 1 us bins
  std::vector<std::uint64_t> bins_ = std::vector<std::uint64_t>(kBins, 0);
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

// ------------------------------------------------------------------------------------------
// What differs between the two nodes.

struct MasterTraits {
  using Side = core::MasterSide;
  using OutWire = msg::MasterState;
  using OutWirePubSub = msg::MasterStatePubSubType;
  using InWire = msg::SlaveState;
  using InWirePubSub = msg::SlaveStatePubSubType;
  using OutBatchPubSub = msg::MasterStateBatchPubSubType;
  using InBatchPubSub = msg::SlaveStateBatchPubSubType;
  using InCore = core::SlaveToMaster;
  static constexpr hw::Side kSide = hw::Side::kMaster;
  static constexpr msg::Role kRole = msg::Role::MASTER;
  static constexpr const char* kName = "master";
  static constexpr const char* kProcess = "master_node";
  static constexpr const char* kPeer = "slave_node";
  static constexpr const char* kOutTopic = "teleop/master_state";
  static constexpr const char* kInTopic = "teleop/slave_state";
  static constexpr const char* kTelemetryTopic = "teleop/master_telemetry";
  static constexpr telemetry::CsvColumns kColumns = telemetry::CsvColumns::kMaster;

  static const Side::Config& sideConfig(const config::SystemConfig& c) { return c.master; }
  static std::uint32_t inDelayTicks(const config::SystemConfig& c) {
    return c.delaySlaveToMasterTicks();
  }
  static double inDelayS(const config::SystemConfig& c) { return c.delay_slave_to_master_s; }
  static const core::MasterToSlave& outgoing(const Side::Result& r) { return r.to_slave; }

  static void fillRow(const hw::Reading& rd, const Side::Telemetry& t, core::TelemetryRow& row) {
    row.xm = rd.true_position_m;
    row.vm = rd.true_velocity_m_per_s;
    row.fh = rd.true_force_N;
    row.xm_hat = t.position_hat_m;
    row.vm_hat = t.velocity_hat_m_per_s;
    row.fh_hat = t.human_force_hat_N;
    row.um = t.command_N;
  }
  static void fillTelemetry(const Side::Telemetry& t, msg::Telemetry& m) {
    put(t.position_hat_m, m.position_hat_m());
    put(t.velocity_hat_m_per_s, m.velocity_hat_m_per_s());
    put(t.human_force_hat_N, m.force_hat_N());
    put(t.env_force_hat_delayed_N, m.peer_force_N());
    put(t.command_N, m.command_N());
    m.sliding_variable().fill(0.0);
  }
  /// The master holds nothing: safe mode only fades the reflected force.
  struct Hold {};
  static void initHold(int /*axes*/, Hold& /*hold*/) {}

  /// Safe mode at the master: the reflected force is faded with the engagement (never cut);
  /// the impedance controller keeps the device stable on its own.
  static void applySafety(const Supervisor::Output& o, const InCore& live, double /*period_s*/,
                          double /*fade_s*/, Hold& /*hold*/, InCore& used) {
    used = live;
    if (o.engagement < 1.0) used.env_force_hat_N *= o.engagement;
  }
  /// Joining a running slave: the master has no reference to hold (the force ramps in).
  static void holdAt(const core::AxisVector& /*position_m*/, Hold& /*hold*/) {}
  static void reseatHold(const core::AxisVector& /*position_m*/,
                         const core::AxisVector& /*velocity_m_per_s*/, Hold& /*hold*/) {}

  /// Every vector of a step result sized to `axes` (a tick whose read failed is recorded
  /// before the side ever stepped).
  static void sizeResult(int axes, Side::Result& r) {
    r.command_N = core::zeroAxes(axes);
    r.to_slave = core::MasterToSlave::zeros(axes);
    for (core::AxisVector* v : {&r.telemetry.position_hat_m, &r.telemetry.velocity_hat_m_per_s,
                                &r.telemetry.human_force_hat_N,
                                &r.telemetry.env_force_hat_delayed_N, &r.telemetry.command_N}) {
      *v = core::zeroAxes(axes);
    }
  }

  /// Live status: tick, the operator force estimate, the reflected force.
  static void status(const Side::Telemetry& t, char* buf, std::size_t n) {
    std::snprintf(buf, n, "Fh^ %+7.2f N  Fe^d %+7.2f N  um %+8.2f N", t.human_force_hat_N[0],
                  t.env_force_hat_delayed_N[0], t.command_N[0]);
  }

  template <class Array>
  static void put(const core::AxisVector& v, Array& a) {
    a.fill(0.0);
    for (int i = 0; i < v.size(); ++i) a[static_cast<std::size_t>(i)] = v[i];
  }
};

struct SlaveTraits {
  using Side = core::SlaveSide;
  using OutWire = msg::SlaveState;
  using OutWirePubSub = msg::SlaveStatePubSubType;
  using InWire = msg::MasterState;
  using InWirePubSub = msg::MasterStatePubSubType;
  using OutBatchPubSub = msg::SlaveStateBatchPubSubType;
  using InBatchPubSub = msg::MasterStateBatchPubSubType;
  using InCore = core::MasterToSlave;
  static constexpr hw::Side kSide = hw::Side::kSlave;
  static constexpr msg::Role kRole = msg::Role::SLAVE;
  static constexpr const char* kName = "slave";
  static constexpr const char* kProcess = "slave_node";
  static constexpr const char* kPeer = "master_node";
  static constexpr const char* kOutTopic = "teleop/slave_state";
  static constexpr const char* kInTopic = "teleop/master_state";
  static constexpr const char* kTelemetryTopic = "teleop/slave_telemetry";
  static constexpr telemetry::CsvColumns kColumns = telemetry::CsvColumns::kSlave;

  static const Side::Config& sideConfig(const config::SystemConfig& c) { return c.slave; }
  static std::uint32_t inDelayTicks(const config::SystemConfig& c) {
    return c.delayMasterToSlaveTicks();
  }
  static double inDelayS(const config::SystemConfig& c) { return c.delay_master_to_slave_s; }
  static const core::SlaveToMaster& outgoing(const Side::Result& r) { return r.to_master; }

  static void fillRow(const hw::Reading& rd, const Side::Telemetry& t, core::TelemetryRow& row) {
    row.xs = rd.true_position_m;
    row.vs = rd.true_velocity_m_per_s;
    row.fe = rd.true_force_N;
    row.xs_hat = t.position_hat_m;
    row.vs_hat = t.velocity_hat_m_per_s;
    row.fe_hat = t.env_force_hat_N;
    row.us = t.command_N;
    row.s_hat = t.sliding_variable;
  }
  static void fillTelemetry(const Side::Telemetry& t, msg::Telemetry& m) {
    MasterTraits::put(t.position_hat_m, m.position_hat_m());
    MasterTraits::put(t.velocity_hat_m_per_s, m.velocity_hat_m_per_s());
    MasterTraits::put(t.env_force_hat_N, m.force_hat_N());
    m.peer_force_N().fill(0.0);
    MasterTraits::put(t.master_position_hat_delayed_m, m.reference_position_m());
    MasterTraits::put(t.command_N, m.command_N());
    MasterTraits::put(t.sliding_variable, m.sliding_variable());
  }
  /// What the slave holds when it is not following the master: the reference it was using at
  /// the fault, coming to rest, then at rest.
  struct Hold {
    InCore ref;             ///< the held reference (its position moves on while it stops)
    InCore at_fault;        ///< the reference in use at the fault: its velocity, its forces
    double stopping = 0.0;  ///< 1 at the fault .. 0 once at rest, over safety.fade_s
  };
  static void initHold(int axes, Hold& hold) {
    hold.ref = InCore::zeros(axes);  // before the first sample: zeros, as teleop_sim
    hold.at_fault = InCore::zeros(axes);
  }

  /// Quintic smootherstep 10x^3 - 15x^4 + 6x^5 and its slope: 0 -> 1 with zero first and second
  /// derivatives at both ends.
  static double smootherstep(double x) { return x * x * x * (10.0 + x * (-15.0 + 6.0 * x)); }
  static double smootherstepSlope(double x) { return 30.0 * x * x * (1.0 - x) * (1.0 - x); }

  /// Safe mode at the slave: the reference it was following at the fault (the live one, or a
  /// blend if the fault came during a re-engagement) is brought to rest: its velocity and the
  /// master's forces fade out along a smootherstep over safety.fade_s while its position
  /// follows that velocity, so the slave stops v0 fade_s / 2 further on, with no step in the
  /// reference (nor in the command). On re-engagement the held reference is blended back to
  /// the live one.
  static void applySafety(const Supervisor::Output& o, const InCore& live, double period_s,
                          double fade_s, Hold& hold, InCore& used) {
    if (o.fault_edge) {
      hold.ref = used;  // `used` still holds the previous tick's reference
      hold.at_fault = used;
      hold.stopping = 1.0;
    }
    if (hold.stopping > 0.0) {
      hold.stopping = std::max(0.0, hold.stopping - period_s / fade_s);
      const double g = smootherstep(hold.stopping);
      hold.ref.velocity_hat_m_per_s = g * hold.at_fault.velocity_hat_m_per_s;
      hold.ref.position_hat_m += period_s * hold.ref.velocity_hat_m_per_s;
      hold.ref.human_force_hat_N = g * hold.at_fault.human_force_hat_N;
      hold.ref.injection_m_per_s2 = g * hold.at_fault.injection_m_per_s2;
      hold.ref.env_force_hat_echo_N = g * hold.at_fault.env_force_hat_echo_N;
    }
    if (o.mode != Supervisor::Mode::kRunning) {
      used = hold.ref;
      return;
    }
    used = live;
    if (o.engagement >= 1.0) return;
    // Blend held -> live with b = smootherstep(engagement): the reference's velocity and
    // acceleration are continuous at both ends (with a cubic smoothstep the acceleration steps
    // to 6 gap / reengage_s^2 at the start, and the command with it). position = held +
    // b (live - held), velocity = (1 - b) v_held + b v_live + b' (live - held), consistent, so
    // the sliding surface sees no phantom error. Peak reference speed: 1.875 gap / reengage_s
    // on top of the master's own.
    const double e = o.engagement;
    const double b = smootherstep(e);
    const double b_rate = smootherstepSlope(e) * o.engagement_rate_per_s;
    const InCore& h = hold.ref;
    used.valid = live.valid || h.valid;
    used.position_hat_m = h.position_hat_m + b * (live.position_hat_m - h.position_hat_m);
    used.velocity_hat_m_per_s = (1.0 - b) * h.velocity_hat_m_per_s + b * live.velocity_hat_m_per_s +
                                b_rate * (live.position_hat_m - h.position_hat_m);
    used.human_force_hat_N = (1.0 - b) * h.human_force_hat_N + b * live.human_force_hat_N;
    used.injection_m_per_s2 = (1.0 - b) * h.injection_m_per_s2 + b * live.injection_m_per_s2;
    used.env_force_hat_echo_N = (1.0 - b) * h.env_force_hat_echo_N + b * live.env_force_hat_echo_N;
  }
  /// Joining a running master: the slave holds where it is (its first measurement, at rest)
  /// until the master's samples come, then blends to them as on a re-engagement.
  static void holdAt(const core::AxisVector& position_m, Hold& hold) {
    hold.ref.valid = true;
    hold.ref.position_hat_m = position_m;
    hold.ref.velocity_hat_m_per_s.setZero();
    hold.ref.human_force_hat_N.setZero();
    hold.ref.injection_m_per_s2.setZero();
    hold.ref.env_force_hat_echo_N.setZero();
    hold.ref.echo_valid = false;
    hold.stopping = 0.0;
  }
  /// Back from a gap in the measurements (device read errors): what was held no longer matches
  /// where the device is, so the held reference is re-seated at the device, moving as it
  /// moves, and brought to rest from there as after a fault.
  static void reseatHold(const core::AxisVector& position_m,
                         const core::AxisVector& velocity_m_per_s, Hold& hold) {
    holdAt(position_m, hold);
    hold.ref.velocity_hat_m_per_s = velocity_m_per_s;
    hold.at_fault = hold.ref;
    hold.stopping = 1.0;
  }

  static void sizeResult(int axes, Side::Result& r) {
    r.command_N = core::zeroAxes(axes);
    r.to_master = core::SlaveToMaster::zeros(axes);
    for (core::AxisVector* v :
         {&r.telemetry.position_hat_m, &r.telemetry.velocity_hat_m_per_s,
          &r.telemetry.env_force_hat_N, &r.telemetry.command_N, &r.telemetry.sliding_variable,
          &r.telemetry.position_error_m, &r.telemetry.master_position_hat_delayed_m}) {
      *v = core::zeroAxes(axes);
    }
  }

  /// Live status: tracking error against the delayed master, the environment force estimate.
  static void status(const Side::Telemetry& t, char* buf, std::size_t n) {
    std::snprintf(buf, n, "e %+8.4f m  Fe^ %+7.2f N  s^ %+7.4f  us %+8.2f N", t.position_error_m[0],
                  t.env_force_hat_N[0], t.sliding_variable[0], t.command_N[0]);
  }
};

// ------------------------------------------------------------------------------------------

/// Lock-step's batch topics need their own QoS profiles (KEEP_ALL writers: a reader that
/// falls behind holds the pair back instead of losing samples). A QoS file from before they
/// existed (--dds-qos) is a configuration error, named here, not a silent change of behaviour.
void requireProfile(dds::Participant& p, bool writer, const char* name) {
  if (writer ? p.hasWriterProfile(name) : p.hasReaderProfile(name)) return;
  throw dds::DdsError(std::string("the QoS profiles have no ") +
                      (writer ? "data_writer" : "data_reader") + " '" + name +
                      "', which lock-step needs (copy it from config/fastdds/qos.xml)");
}

/// When the I/O thread stops retrying a lock-step write that a reader holds up: on a stop
/// signal, when the run failed (`abort`), or once the run is over and `deadline_ns` (on
/// CLOCK_MONOTONIC; 0 = none yet) has passed, so a reader still catching up at the end gets the
/// tail too.
struct GiveUp {
  const std::atomic<bool>& abort;
  const std::atomic<std::int64_t>& deadline_ns;
  [[nodiscard]] bool operator()() const {
    const std::int64_t d = deadline_ns.load();
    return g_stop.load() || abort.load() || (d > 0 && monotonicNs() > d);
  }
};

template <class TickPubSub, class BatchPubSub>
class TickWriter {
 public:
  using Tick = typename TickPubSub::type;

  /// `stuck`: set while a write is refused after the profile's blocking time (a reader not
  /// acknowledging), for the loop's diagnosis. Lock-step needs the batch profile: without it
  /// (an old --dds-qos file) this throws, naming it.
  TickWriter(dds::Participant& p, const std::string& topic, bool batched, const char* tick_profile,
             const char* batch_profile, std::atomic<bool>& stuck)
      : stuck_(stuck) {
    if (batched) {
      requireProfile(p, true, batch_profile);
      batch_writer_.emplace(p, topic + "_batch", batch_profile);
    } else {
      tick_writer_.emplace(p, topic, tick_profile);
    }
  }

  [[nodiscard]] const dds::MatchCounter& matches() const {
    return tick_writer_ ? static_cast<const dds::MatchCounter&>(*tick_writer_) : *batch_writer_;
  }

  /// The sample to fill for the next tick; then commit().
  Tick& next() { return tick_writer_ ? tick_ : batch_.ticks()[static_cast<std::size_t>(staged_)]; }

  /// Publishes the tick filled in next(): at once, or once the batch is full. Returns the
  /// ticks the middleware took.
  std::uint64_t commit(const GiveUp& give_up) {
    if (tick_writer_) return tick_writer_->write(tick_) ? 1U : 0U;
    return ++staged_ == dds::kMaxBatchTicks ? flush(give_up) : 0U;
  }

  /// Lock-step: publishes the partial batch. A write refused after the profile's blocking
  /// time (a reader far behind) is retried until `give_up`; after that this writer drops what
  /// it is given at once (its ticks are counted as not published), so a stuck reader costs one
  /// blocking time, not one per batch.
  std::uint64_t flush(const GiveUp& give_up) {
    if (!batch_writer_ || staged_ == 0) return 0;
    auto& ticks = batch_.ticks();
    for (std::size_t i = static_cast<std::size_t>(staged_); i < batch_.count(); ++i) ticks[i] = {};
    batch_.count(static_cast<std::uint8_t>(staged_));
    const auto n = static_cast<std::uint64_t>(staged_);
    staged_ = 0;
    while (!gave_up_) {
      if (batch_writer_->write(batch_)) {
        stuck_.store(false);
        return n;
      }
      stuck_.store(true);
      gave_up_ = give_up();
    }
    return 0;
  }

  void waitForAcks(std::chrono::milliseconds timeout) {
    if (tick_writer_) tick_writer_->waitForAcks(timeout);
    if (batch_writer_) batch_writer_->waitForAcks(timeout);
  }

 private:
  std::atomic<bool>& stuck_;
  std::optional<dds::Writer<TickPubSub>> tick_writer_;
  std::optional<dds::Writer<BatchPubSub>> batch_writer_;
  Tick tick_;
  typename BatchPubSub::type batch_;
  int staged_ = 0;
  bool gave_up_ = false;
};

/// The peer's state: per tick in real time, in batches in lock-step (see TickWriter). A batch
/// with a bad tick count is one rejected sample; each tick of a good one is checked alone.
/// The callbacks run on a middleware thread.
template <class Tr>
class StateReader {
 public:
  /// (tick, last): `last` is false for all but the last tick of a batch, so the loop is woken
  /// once per batch.
  using OnSample = std::function<void(const typename Tr::InWire&, bool)>;
  using OnBadBatch = std::function<void()>;

  StateReader(dds::Participant& p, bool batched, const std::string& tick_profile,
              OnSample on_sample, OnBadBatch on_bad_batch)
      : on_sample_(std::move(on_sample)), on_bad_batch_(std::move(on_bad_batch)) {
    if (!batched) {
      tick_reader_.emplace(p, Tr::kInTopic, tick_profile,
                           [this](const typename Tr::InWire& s, const dds::fdds::SampleInfo&) {
                             on_sample_(s, true);
                           });
      return;
    }
    requireProfile(p, false, "state_batch_reader");
    batch_reader_.emplace(
        p, std::string(Tr::kInTopic) + "_batch", "state_batch_reader",
        [this](const typename Tr::InBatchPubSub::type& b, const dds::fdds::SampleInfo&) {
          if (!dds::validCount(b)) {
            on_bad_batch_();
            return;
          }
          for (std::size_t i = 0; i < b.count(); ++i) on_sample_(b.ticks()[i], i + 1 == b.count());
        });
  }

  [[nodiscard]] const dds::MatchCounter& matches() const {
    return tick_reader_ ? static_cast<const dds::MatchCounter&>(*tick_reader_) : *batch_reader_;
  }

 private:
  OnSample on_sample_;
  OnBadBatch on_bad_batch_;
  std::optional<dds::Reader<typename Tr::InWirePubSub>> tick_reader_;
  std::optional<dds::Reader<typename Tr::InBatchPubSub>> batch_reader_;
};

/// What the loop hands the I/O thread every tick (copied into a preallocated queue).
template <class Tr>
struct TickRecord {
  std::uint64_t tick = 0;
  std::int64_t stamp_ns = 0;
  hw::Reading reading;
  typename Tr::Side::Telemetry side;
  std::uint64_t peer_seq = 0;
  std::int64_t peer_stamp_ns = 0;
  std::int64_t peer_age_ns = 0;
  std::uint64_t received = 0;
  std::uint64_t lost = 0;
  std::uint64_t rejected = 0;
  std::uint64_t overruns = 0;
  std::uint64_t saturations = 0;
  msg::Mode mode = msg::Mode::RUNNING;
  double engagement = 1.0;
  Supervisor::Reason reason = Supervisor::Reason::kNone;
  std::uint32_t peer_session = 0;        // the session of the peer sample in use (0: none yet)
  const char* device_message = nullptr;  // the device's last error (static or device-owned)
};

template <class Tr>
struct Inbound {
  typename Tr::InWire sample;
  std::int64_t arrival_ns = 0;
};

template <class Tr>
class Node {
 public:
  using StateWriter = TickWriter<typename Tr::OutWirePubSub, typename Tr::OutBatchPubSub>;
  using TelemetryWriter = TickWriter<msg::TelemetryPubSubType, msg::TelemetryBatchPubSubType>;

  Node(const NodeOptions& options, const config::SystemConfig& cfg)
      : opt_(options),
        cfg_(cfg),
        axes_(cfg.axes),
        period_ns_(std::llround(cfg.control_period_s * 1e9)),
        ticks_(cfg.durationTicks()),
        in_delay_ticks_(Tr::inDelayTicks(cfg)),
        side_(Tr::sideConfig(cfg)),
        device_(hw::makeDevice(cfg, Tr::kSide)),
        // The lock-step pipeline holds at most both delays' worth of samples.
        capacity_(std::max<std::size_t>(
            4096, 2 * (cfg.delayMasterToSlaveTicks() + cfg.delaySlaveToMasterTicks()) + 64)),
        inbox_(capacity_),
        state_out_(capacity_),
        records_(capacity_),
        injector_(dds::DelayConfig{std::llround(Tr::inDelayS(cfg) * 1e9),
                                   std::llround(cfg.link_jitter_s * 1e9), cfg.link_keep_order,
                                   cfg.link_loss_probability,
                                   cfg.link_seed ^ (Tr::kSide == hw::Side::kMaster ? 0x5u : 0xAu)},
                  capacity_),
        slots_(capacity_),
        slot_seq_(capacity_, UINT64_MAX),
        supervisor_(supervisorConfig(cfg, false)),
        watchdog_ns_(std::llround(cfg.safety_watchdog_s * 1e9)),
        device_error_limit_ticks_(std::max<std::uint64_t>(
            1, static_cast<std::uint64_t>(
                   std::llround(cfg.safety_device_error_s / cfg.control_period_s)))) {
    std::random_device rd;
    session_ = static_cast<std::uint32_t>(rd()) | 1U;
    sem_init(&inbox_sem_, 0, 0);
    sem_init(&io_sem_, 0, 0);
    peer_ = Tr::InCore::zeros(axes_);
    Tr::initHold(axes_, hold_);
    used_ = Tr::InCore::zeros(axes_);
    Tr::sizeResult(axes_, result_);
    last_position_m_ = core::zeroAxes(axes_);
    gap_velocity_m_per_s_ = core::zeroAxes(axes_);
    for (core::AxisVector* v :
         {&record_.reading.position_m, &record_.reading.true_position_m,
          &record_.reading.true_velocity_m_per_s, &record_.reading.true_force_N}) {
      *v = core::zeroAxes(axes_);
    }
  }

  ~Node() {
    sem_destroy(&inbox_sem_);
    sem_destroy(&io_sem_);
  }

  int run() {
    const hw::Result conf = device_->configure();
    // A driver that cannot start is a setup problem, like a bad config: exit 2.
    if (!conf.ok()) {
      fail(std::string("device configure failed: ") + conf.message);
      return kExitBadInput;
    }
    const hw::Result act = device_->activate();
    if (!act.ok()) {
      fail(std::string("device activate failed: ") + act.message);
      return kExitBadInput;
    }

    dds::Participant participant(opt_.domain, opt_.participant_profile,
                                 std::string("teleop_") + Tr::kName);
    const bool batched = opt_.clock == ClockMode::kLockstep;
    StateWriter state_writer(participant, Tr::kOutTopic, batched, "state_writer",
                             "state_batch_writer", io_stuck_);
    TelemetryWriter telemetry_writer(participant, Tr::kTelemetryTopic, batched, "telemetry_writer",
                                     "telemetry_batch_writer", io_stuck_);
    dds::Writer<msg::StatusPubSubType> status_writer(
        participant, std::string("teleop/") + Tr::kName + "_status", "status_writer");
    StateReader<Tr> state_reader(
        participant, batched, batched ? std::string() : stateReaderProfile(participant),
        [this](const typename Tr::InWire& s, bool last) { onPeerSample(s, last); },
        [this] { rejected_.fetch_add(1, std::memory_order_relaxed); });
    const std::string peer_status_topic =
        std::string("teleop/") + (Tr::kSide == hw::Side::kMaster ? "slave" : "master") + "_status";
    dds::Reader<msg::StatusPubSubType> status_reader(
        participant, peer_status_topic, "status_reader",
        [this](const msg::Status& s, const dds::fdds::SampleInfo& info) {
          {
            // Which participant is the peer: its state reader is the one to wait for.
            const std::lock_guard<std::mutex> lock(peer_key_mutex_);
            peer_key_ = dds::participantOf(info.publication_handle);
          }
          // The master repeats RUNNING during its start lead; a copy delivered late (after a
          // retransmission) implies a later start, so the earliest implied start is the one.
          if (s.mode() == msg::Mode::RUNNING && s.start_in_ns() > 0) {
            const std::int64_t implied = monotonicNs() + s.start_in_ns();
            const std::int64_t known = peer_start_ns_.load();
            if (known == 0 || implied < known) peer_start_ns_.store(implied);
          }
          // A status with ticks done comes from a peer whose loop already runs (this node was
          // restarted, or started late): it is joined at once, without a shared tick 0.
          peer_in_loop_.store(s.tick() > 0 && s.mode() != msg::Mode::STOPPED && !s.finished());
          peer_tick_.store(s.tick());
          peer_session_.store(s.session());
          peer_mode_.store(static_cast<int>(s.mode()));
        });

    // --wait-for-recorder: teleop_record says READY for this session once its readers have
    // matched our writers. Our writers knowing its readers is not enough: a VOLATILE reader
    // that learns of a writer late treats what was written before as lost.
    std::optional<dds::Reader<msg::StatusPubSubType>> recorder_status_reader;
    if (opt_.wait_for_recorder) {
      recorder_status_reader.emplace(
          participant, "teleop/recorder_status", "status_reader",
          [this](const msg::Status& s, const dds::fdds::SampleInfo&) {
            if (s.role() == Tr::kRole && s.session() == session_ && s.mode() == msg::Mode::READY) {
              recorder_ready_.store(true);
            }
          });
    }
    publishStatus(status_writer, msg::Mode::WAITING_FOR_PEER, false);
    if (!quiet()) {
      std::fprintf(stderr, "%s_node: waiting for %s on DDS domain %u (session %08x)\n", Tr::kName,
                   Tr::kPeer, opt_.domain, session_);
    }
    const int wait = waitForPeer(state_writer.matches(), state_reader.matches(),
                                 telemetry_writer.matches(), status_writer, status_reader);
    if (wait != kExitOk) return wait;
    if (joined_late_) {
      // The peer has been running without us (we were restarted, or started late): our
      // observers start on our first measurement, and we ramp in as on a re-engagement.
      supervisor_ = Supervisor(supervisorConfig(cfg_, true));
      join_pending_ = true;
      std::fprintf(stderr,
                   "%s_node: %s is already running (its tick %" PRIu64
                   ", session %08x): joining it, ramping in over %.3g s\n",
                   Tr::kName, Tr::kPeer, peer_tick_.load(), peer_session_.load(),
                   cfg_.safety_reengage_s);
    }

    std::thread io([&] { ioThread(state_writer, telemetry_writer, status_writer); });
    if (opt_.clock == ClockMode::kRealtime) prepareRealtime(io.native_handle());
    const std::int64_t wall_start = monotonicNs();
    const bool completed = opt_.clock == ClockMode::kRealtime ? loopRealtime() : loopLockstep();
    const std::int64_t wall_ns = monotonicNs() - wall_start;
    device_->deactivate();

    // Lock-step's tail: a reader still catching up gets --peer-timeout more to take it.
    if (completed) {
      io_deadline_ns_.store(monotonicNs() + std::llround(opt_.peer_timeout_s * 1e9));
    } else {
      io_abort_.store(true);
    }
    io_stop_.store(true);
    sem_post(&io_sem_);
    io.join();
    // The run's result is known: say it before the middleware's shutdown, which can hang.
    summary(wall_ns, completed);
    const int code = error_.empty() ? kExitOk : fail(error_);
    // The acknowledgement waits below take at most 4.5 s.
    dds::armShutdownWatchdog(Tr::kProcess, code);
    publishStatus(status_writer, msg::Mode::STOPPED, true);
    // Let the peer (and a recorder) acknowledge everything before the writers go away.
    state_writer.waitForAcks(std::chrono::milliseconds(2000));
    telemetry_writer.waitForAcks(std::chrono::milliseconds(2000));
    status_writer.waitForAcks(std::chrono::milliseconds(500));
    return code;  // the DDS entities are deleted on the way out
  }

 private:
  [[nodiscard]] bool quiet() const { return opt_.quiet; }

  int fail(const std::string& what) {
    std::fprintf(stderr, "%s_node: %s\n", Tr::kName, what.c_str());
    return kExitRuntimeError;
  }

  /// Real time reads the peer's state best effort (qos.xml state_reader_realtime): after a
  /// partition the first sample through is fresh, where a reliable reader delivers the whole
  /// repaired backlog first, in order (seen taking seconds after a 1 s partition). (Lock-step
  /// reads its reliable batch topic, state_batch_reader.) A QoS file without the real-time
  /// profile falls back to the reliable one, with a warning.
  std::string stateReaderProfile(dds::Participant& participant) const {
    if (participant.hasReaderProfile("state_reader_realtime")) return "state_reader_realtime";
    std::fprintf(stderr,
                 "%s_node: warning: the QoS profiles have no data_reader 'state_reader_realtime'; "
                 "using 'state_reader' (reliable: after a partition the link returns only once "
                 "the backlog is repaired)\n",
                 Tr::kName);
    return "state_reader";
  }

  // -- middleware threads: validate and hand over, nothing else -----------------------------

  /// `wake`: post the loop's semaphore (once per DDS sample: a batch's ticks are queued first).
  void onPeerSample(const typename Tr::InWire& s, bool wake) {
    if (dds::check(s, axes_) != dds::SampleCheck::kOk) {
      rejected_.fetch_add(1, std::memory_order_relaxed);
    } else if (!inbox_.push(Inbound<Tr>{s, monotonicNs()})) {
      inbox_overflow_.fetch_add(1, std::memory_order_relaxed);
    }
    if (wake) sem_post(&inbox_sem_);
  }

  // -- start -------------------------------------------------------------------------------

  /// `ticks` is the number of ticks done (the loop's own count; the I/O thread passes the one
  /// of the record it is publishing, so it never reads the loop's variables).
  void publishStatus(dds::Writer<msg::StatusPubSubType>& w, msg::Mode mode, bool finished,
                     std::int64_t start_at_ns = 0, std::uint64_t ticks = UINT64_MAX) {
    msg::Status s;
    s.start_in_ns(start_at_ns > 0 ? start_at_ns - monotonicNs() : 0);
    s.role(Tr::kRole);
    s.mode(mode);
    s.session(session_);
    s.tick(ticks == UINT64_MAX ? ticks_done_ : ticks);
    s.state_published(state_published_.load());
    s.telemetry_published(telemetry_published_.load());
    s.finished(finished);
    w.write(s);
  }

  /// Start handshake. Local matching alone is not enough: a reader that has not yet discovered
  /// a writer drops its samples until a retransmission (tens of ms later). So the slave says
  /// READY once its readers know the master's writers; the master then picks its tick-0 time a
  /// little in the future and says RUNNING with "tick 0 is start_in_ns from now"; the slave
  /// starts at its receipt time plus that, i.e. one network latency after the master, on its
  /// own clock (no clock synchronisation between hosts). Both loops start at an absolute
  /// deadline, so the set-up each side still does after the handshake costs nothing.
  /// A peer that is already in its loop (its periodic status carries its ticks: this node was
  /// restarted after a crash) does not repeat the handshake: it is joined at once (real time
  /// only), and the supervisor treats us as its new session.
  int waitForPeer(const dds::MatchCounter& writer, const dds::MatchCounter& reader,
                  const dds::MatchCounter& telemetry_writer,
                  dds::Writer<msg::StatusPubSubType>& status_writer,
                  dds::Reader<msg::StatusPubSubType>& status_reader) {
    const std::int64_t deadline = monotonicNs() + std::llround(opt_.peer_timeout_s * 1e9);
    auto timedOut = [&] {
      std::fprintf(stderr,
                   "%s_node: no %s found on DDS domain %u within %g s (start it with the same "
                   "--domain and --dds-profile)\n",
                   Tr::kName, Tr::kPeer, opt_.domain, opt_.peer_timeout_s);
      return kExitRuntimeError;
    };
    auto waitUntil = [&](auto&& done) {
      while (!done()) {
        if (g_stop.load()) return false;
        if (monotonicNs() > deadline) return false;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      return true;
    };
    auto peerMode = [&] { return peer_mode_.load(); };
    const int ready = static_cast<int>(msg::Mode::READY);
    const int running = static_cast<int>(msg::Mode::RUNNING);
    // The peer's status, then both directions of the state topic matched with the peer's
    // participant specifically: a recorder's reader on our state topic must not count, or the
    // first samples go out before the peer's reader is known and are lost (VOLATILE).
    auto peerMatched = [&] {
      std::optional<dds::ParticipantKey> key;
      {
        const std::lock_guard<std::mutex> lock(peer_key_mutex_);
        key = peer_key_;
      }
      return key && status_reader.matched() >= 1 && writer.matchedParticipant(*key) &&
             reader.matchedParticipant(*key);
    };
    // A recorder reads both of our per-tick topics: the state writer then has the peer's
    // reader and one more, the telemetry writer at least one, and the recorder says its
    // readers know our writers.
    auto recorderMatched = [&] {
      return !opt_.wait_for_recorder ||
             (writer.matched() >= 2 && telemetry_writer.matched() >= 1 && recorder_ready_.load());
    };
    bool peer_seen = false;  // the peer may give up first and leave: remember it was there
    if (!waitUntil([&] {
          const bool peer = peerMatched();
          peer_seen = peer_seen || peer;
          return peer && recorderMatched();
        })) {
      if (g_stop.load()) return kExitOk;
      if (peer_seen) {
        std::fprintf(stderr,
                     "%s_node: --wait-for-recorder: no teleop_record found on DDS domain %u "
                     "within %g s (start it first, with the same --domain)\n",
                     Tr::kName, opt_.domain, opt_.peer_timeout_s);
        return kExitRuntimeError;
      }
      return timedOut();
    }
    if (Tr::kSide == hw::Side::kMaster) {
      // The slave says READY once it knows our writer too; only then is tick 0 safe to send.
      if (!waitUntil([&] {
            return peerMode() == ready || peerMode() == running || peer_in_loop_.load();
          })) {
        return g_stop.load() ? kExitOk : timedOut();
      }
      if (opt_.clock == ClockMode::kLockstep) return kExitOk;  // the data itself paces lock-step
      if (peer_in_loop_.load()) {
        joined_late_ = true;  // the slave runs on; tick 0 is now
        return kExitOk;
      }
      start_ns_ = monotonicNs() + kStartLeadNs;
      while (monotonicNs() < start_ns_ - kStartLeadNs / 10) {
        publishStatus(status_writer, msg::Mode::RUNNING, false, start_ns_);
        std::this_thread::sleep_for(std::chrono::nanoseconds(kStartLeadNs / 10));
      }
      return kExitOk;
    }
    publishStatus(status_writer, msg::Mode::READY, false);
    if (opt_.clock == ClockMode::kLockstep) return kExitOk;  // paced by the master's tick 0
    if (!waitUntil([&] { return peerMode() == running || peer_in_loop_.load(); })) {
      return g_stop.load() ? kExitOk : timedOut();
    }
    // No tick-0 time from the master but it is in its loop: join it now.
    if (peer_start_ns_.load() == 0 && peer_in_loop_.load()) joined_late_ = true;
    publishStatus(status_writer, msg::Mode::RUNNING, false);
    return kExitOk;
  }

  /// Timer slack, and with --rt-priority SCHED_FIFO, mlockall and the I/O thread pinned beside
  /// the loop: the per-tick wake-up of an I/O thread idling on another vCPU cost 13-21 us at
  /// the median under SCHED_FIFO, 2-4 us on the loop's own CPU (bench_loop, BENCHMARKS.md 3).
  void prepareRealtime(pthread_t io_thread) {
    prctl(PR_SET_TIMERSLACK, 1UL);  // wake up within 1 ns of the deadline, not 50 us
    if (opt_.rt_priority > 0) {
      sched_param sp{};
      sp.sched_priority = opt_.rt_priority;
      if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
        std::fprintf(stderr,
                     "%s_node: warning: SCHED_FIFO %d not permitted (%s); running "
                     "with the default scheduler\n",
                     Tr::kName, opt_.rt_priority, std::strerror(errno));
      } else if (pinBesideCaller(io_thread) < 0) {
        std::fprintf(stderr,
                     "%s_node: warning: could not pin the I/O thread beside the loop (%s)\n",
                     Tr::kName, std::strerror(errno));
      }
      if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
        std::fprintf(stderr, "%s_node: warning: mlockall not permitted (%s)\n", Tr::kName,
                     std::strerror(errno));
      }
    }
  }

  // -- the loop ----------------------------------------------------------------------------

  /// One control period. No allocation, no locks, no stdout, no exceptions.
  ///
  /// Device errors (real time): a failed read means nothing was measured, so the side is not
  /// stepped (no stale measurement enters the observers), no state is published (the peer's
  /// watchdog sees the silence and holds) and the device is commanded zero; a failed write
  /// leaves the step valid. Either puts the supervisor in SAFE until the device works again;
  /// device_error_limit_ticks_ failing ticks in a row end the run. Lock-step (exact, simulated
  /// time) ends at the first error, and a device asking to be deactivated (its own e-stop)
  /// ends the run in either clock.
  bool tickOnce(std::uint64_t tick, std::int64_t stamp_ns) {
    const double t = static_cast<double>(tick) * cfg_.control_period_s;
    const bool realtime = opt_.clock == ClockMode::kRealtime;
    const hw::Result rd = device_->read(t, cfg_.control_period_s, record_.reading);
    if (!rd.ok() && (!realtime || rd.status == hw::Status::kDeactivate)) {
      device_error_ = rd.message;
      device_deactivated_ = rd.status == hw::Status::kDeactivate;
      return false;
    }
    const bool read_ok = rd.ok();
    if (read_ok) {
      if (read_gap_ticks_ > 0) {
        // Back after a gap in the measurements: the observers restart on this one, moving at
        // the velocity the gap implies (their state is that many periods old), and the slave
        // re-seats its held reference there.
        const double gap_s = static_cast<double>(read_gap_ticks_ + 1) * cfg_.control_period_s;
        if (has_last_position_) {
          gap_velocity_m_per_s_ = (record_.reading.position_m - last_position_m_) / gap_s;
        }  // else: nothing measured before the gap: at rest (zero)
        side_.restartObserversAt(record_.reading.position_m, gap_velocity_m_per_s_);
        Tr::reseatHold(record_.reading.position_m, gap_velocity_m_per_s_, hold_);
      }
      read_gap_ticks_ = 0;
      last_position_m_ = record_.reading.position_m;
      has_last_position_ = true;
      if (!last_write_ok_) {
        // The device is not taking commands: the slave's held reference follows where the
        // device is, so the first command that gets through starts from there (no wind-up).
        Tr::reseatHold(record_.reading.position_m, result_.telemetry.velocity_hat_m_per_s, hold_);
      }
    } else {
      ++read_gap_ticks_;
    }
    if (read_ok && join_pending_) {
      // Joining a running peer: the observers start on this measurement, at rest, and the
      // slave holds here until the master's samples blend in.
      side_.restartObserversAt(record_.reading.position_m);
      Tr::holdAt(record_.reading.position_m, hold_);
      join_pending_ = false;
    }
    // Real time: the supervisor's watchdog and safe mode shape what the side is given.
    // Lock-step is data-driven and exact (it must equal teleop_sim), so it has no watchdog.
    if (realtime) {
      safety_ = supervisor_.step({fresh_, peer_session_now_, read_ok && last_write_ok_});
      Tr::applySafety(safety_, peer_, cfg_.control_period_s, cfg_.safety_fade_s, hold_, used_);
      fresh_ = false;
    }
    if (read_ok) {
      side_.step(tick, record_.reading.position_m, realtime ? used_ : peer_, result_);
      dds::toWire(Tr::outgoing(result_), stamp_ns, session_, out_wire_);
      if (!handOver(state_out_, out_wire_, state_out_overflow_, tick)) return false;
    } else {
      result_.command_N.setZero();  // nothing measured: no actuation
      result_.telemetry.command_N.setZero();
    }
    const hw::Result wr = device_->write(t, cfg_.control_period_s, result_.command_N);
    if (!wr.ok() && (!realtime || wr.status == hw::Status::kDeactivate)) {
      device_error_ = wr.message;
      device_deactivated_ = wr.status == hw::Status::kDeactivate;
      return false;
    }
    last_write_ok_ = wr.ok();
    // Not applied: the observer must not integrate a command the device never got.
    if (!wr.ok()) side_.setAppliedCommand(core::zeroAxes(axes_));
    bool keep_going = true;
    if (read_ok && wr.ok()) {
      device_error_run_ = 0;
    } else {
      ++device_error_ticks_;
      device_message_ = !read_ok ? rd.message : wr.message;
      if (++device_error_run_ >= device_error_limit_ticks_) {
        device_error_ = device_message_;
        keep_going = false;  // this tick is still recorded
      }
    }
    record_.tick = tick;
    record_.stamp_ns = stamp_ns;
    record_.side = result_.telemetry;
    record_.peer_seq = health_.lastSeq();
    record_.peer_stamp_ns = health_.lastStampNs();
    record_.peer_age_ns = opt_.clock == ClockMode::kRealtime ? health_.silenceNs(stamp_ns) : 0;
    record_.received = health_.received();
    // A sample the injector dropped never reaches health_: it is already a sequence gap there.
    record_.lost = health_.lost();
    record_.rejected = rejected_.load(std::memory_order_relaxed);
    record_.overruns = overruns_;
    record_.saturations = side_.saturations() + device_->saturationCount();
    record_.mode = !realtime || safety_.mode == Supervisor::Mode::kRunning ? msg::Mode::RUNNING
                   : safety_.mode == Supervisor::Mode::kSafe               ? msg::Mode::SAFE
                                                             : msg::Mode::WAITING_FOR_PEER;
    record_.engagement = realtime ? safety_.engagement : 1.0;
    record_.reason = realtime ? safety_.reason : Supervisor::Reason::kNone;
    record_.peer_session = peer_session_now_;
    record_.device_message = device_message_;
    if (!handOver(records_, record_, records_overflow_, tick)) return false;
    // Real time wakes the I/O thread every tick (the peer needs the sample now). Lock-step
    // hands over in batches, and before it blocks for the peer (holdPeerSample), so a small
    // delay never waits for a batch: waking a thread per tick costs more than the tick.
    if (opt_.clock == ClockMode::kRealtime || ++unposted_ >= kIoBatch) wakeIo();
    ticks_done_ = tick + 1;
    return keep_going;
  }

  bool loopRealtime() {
    if (Tr::kSide == hw::Side::kSlave) start_ns_ = peer_start_ns_.load();  // latest estimate
    const std::int64_t start = start_ns_ > 0 ? start_ns_ : monotonicNs();
    for (std::uint64_t k = 0; k < ticks_ && !g_stop.load(std::memory_order_relaxed); ++k) {
      const std::int64_t deadline = start + static_cast<std::int64_t>(k) * period_ns_;
      const timespec ts = toTimespec(deadline);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      const std::int64_t now = monotonicNs();
      lateness_.add(now - deadline);
      // Samples that arrived are held until arrival + delay, then the newest is used.
      Inbound<Tr> in;
      while (inbox_.pop(in)) injector_.arrive(in, in.arrival_ns);
      injector_.release(now, [this](const Inbound<Tr>& s, std::int64_t release_ns) {
        // A restarted peer is a new session: its sequence numbers start over. It is taken
        // once the current session has been silent for the watchdog time; a second sender
        // while the peer is alive, and late samples of a replaced session, are never used.
        const auto from = health_.session(s.sample.session(), release_ns, watchdog_ns_);
        if (from == dds::LinkHealth::Session::kRetired ||
            from == dds::LinkHealth::Session::kForeign) {
          return;
        }
        // Data that arrived a watchdog time later than the link's best is old (retransmitted
        // after a partition, or stuck on a stalled path): never fresh, never used.
        if (health_.late(s.sample.stamp_ns(), s.arrival_ns, watchdog_ns_)) return;
        if (health_.accept(s.sample.seq(), release_ns, s.sample.stamp_ns(), s.arrival_ns)) {
          dds::fromWire(s.sample, axes_, peer_);
          fresh_ = true;
          peer_session_now_ = s.sample.session();
          transit_.add(health_.lastTransitNs());
          extra_delay_.add(health_.lastDelayNs() - injector_.config().delay_ns);
        }
      });
      if (!tickOnce(k, now)) return false;
      if (monotonicNs() > deadline + period_ns_) ++overruns_;
    }
    return !g_stop.load();
  }

  bool loopLockstep() {
    for (std::uint64_t k = 0; k < ticks_ && !g_stop.load(std::memory_order_relaxed); ++k) {
      if (k >= in_delay_ticks_ && !holdPeerSample(k - in_delay_ticks_)) return false;
      if (!tickOnce(k, static_cast<std::int64_t>(k) * period_ns_)) return false;
    }
    return !g_stop.load();
  }

  /// Lock-step: waits until the peer's sample `seq` is held, then makes it the current one.
  bool holdPeerSample(std::uint64_t seq) {
    const std::size_t slot = seq % capacity_;
    std::int64_t waited_from = 0;
    while (true) {
      Inbound<Tr> in;
      while (inbox_.pop(in)) {
        const std::size_t s = in.sample.seq() % capacity_;
        slots_[s] = in.sample;
        slot_seq_[s] = in.sample.seq();
      }
      if (slot_seq_[slot] == seq) break;
      if (g_stop.load(std::memory_order_relaxed)) return false;
      const std::int64_t now = monotonicNs();
      if (waited_from == 0) waited_from = now;
      if (now - waited_from > std::llround(opt_.peer_timeout_s * 1e9)) {
        lost_peer_at_ = seq;
        lost_while_stuck_ = io_stuck_.load();
        return false;
      }
      wakeIo();  // what we owe the peer goes out before we wait for it
      semWaitFor(&inbox_sem_, 100000000);
    }
    health_.accept(seq, 0, slots_[slot].stamp_ns(), 0);
    dds::fromWire(slots_[slot], axes_, peer_);
    return true;
  }

  /// Queues for the I/O thread. Real time never waits: a full queue drops and counts.
  /// Lock-step waits for room (the I/O thread behind a slow reader, a recorder): the run
  /// slows down and loses nothing.
  /// A wait longer than --peer-timeout (a reader that stays alive but never acknowledges
  /// holds the I/O thread's writes) ends the run: returns false, and the summary says why.
  template <class Queue, class Item>
  bool handOver(Queue& queue, const Item& item, std::atomic<std::uint64_t>& overflow,
                std::uint64_t tick) {
    std::int64_t waited_from = 0;
    while (!queue.push(item)) {
      if (opt_.clock == ClockMode::kRealtime || g_stop.load(std::memory_order_relaxed)) {
        overflow.fetch_add(1, std::memory_order_relaxed);
        return true;
      }
      const std::int64_t now = monotonicNs();
      if (waited_from == 0) waited_from = now;
      if (now - waited_from > std::llround(opt_.peer_timeout_s * 1e9)) {
        io_stuck_at_ = tick;
        return false;
      }
      unposted_ = 1;
      wakeIo();
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return true;
  }

  void wakeIo() {
    if (unposted_ == 0 && opt_.clock == ClockMode::kLockstep) return;
    unposted_ = 0;
    sem_post(&io_sem_);
  }

  // -- I/O thread: DDS writes, telemetry, CSV and the live status line -----------------------

  void ioThread(StateWriter& state_writer, TelemetryWriter& telemetry_writer,
                dds::Writer<msg::StatusPubSubType>& status_writer) {
    std::unique_ptr<telemetry::CsvWriter> csv;
    if (!opt_.csv_path.empty()) {
      try {
        csv = std::make_unique<telemetry::CsvWriter>(opt_.csv_path, axes_, Tr::kColumns);
        csv->linkColumns();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s_node: %s\n", Tr::kName, e.what());
      }
    }
    core::TelemetryRow row = core::TelemetryRow::zeros(axes_);
    TickRecord<Tr> rec;
    const GiveUp give_up{io_abort_, io_deadline_ns_};
    std::int64_t next_status = monotonicNs();
    const bool live = !quiet();
    bool printed = false;
    // The status topic while running: the mode and the ticks done, every kStatusPeriodNs and
    // at every mode change (a restarted peer learns from it that we are already running).
    std::int64_t next_status_sample = 0;
    msg::Mode last_mode = msg::Mode::WAITING_FOR_PEER;
    std::uint32_t last_peer_session = 0;
    while (true) {
      semWaitFor(&io_sem_, 100000000);
      bool any = false;
      // Lock-step: what the loop queued since the last wake-up goes out in batches, the last
      // one partial (the loop wakes us before it waits for the peer).
      while (state_out_.pop(state_writer.next())) {
        any = true;
        state_published_.fetch_add(state_writer.commit(give_up));
      }
      state_published_.fetch_add(state_writer.flush(give_up));
      while (records_.pop(rec)) {
        any = true;
        toTelemetry(rec, telemetry_writer.next());
        telemetry_published_.fetch_add(telemetry_writer.commit(give_up));
        const bool mode_changed = rec.mode != last_mode;
        if (opt_.clock == ClockMode::kRealtime) {
          if (printed && (mode_changed || rec.peer_session != last_peer_session)) {
            std::fputc('\n', stderr);
          }
          reportEvents(rec, last_mode, last_peer_session);
        }
        last_mode = rec.mode;
        last_peer_session = rec.peer_session;
        const std::int64_t now_ns = monotonicNs();
        if (opt_.clock == ClockMode::kRealtime && (mode_changed || now_ns >= next_status_sample)) {
          publishStatus(status_writer, rec.mode, false, 0, rec.tick + 1);
          next_status_sample = now_ns + kStatusPeriodNs;
        }
        if (csv) {
          row.t_s = static_cast<double>(rec.tick) * cfg_.control_period_s;
          Tr::fillRow(rec.reading, rec.side, row);
          csv->writeWithLink(row, rec.tick, rec.stamp_ns, rec.peer_seq, rec.peer_stamp_ns,
                             static_cast<int>(rec.mode), rec.engagement);
        }
        const std::int64_t now = monotonicNs();
        if (live && now >= next_status) {
          next_status = now + std::llround(opt_.status_interval_s * 1e9);
          char line[160];
          Tr::status(rec.side, line, sizeof line);
          std::fprintf(stderr,
                       "\r%s t %7.2f s  %s  link age %5.1f ms  lost %" PRIu64 "  overruns %" PRIu64
                       "   ",
                       Tr::kName, static_cast<double>(rec.tick) * cfg_.control_period_s, line,
                       static_cast<double>(rec.peer_age_ns) * 1e-6, rec.lost, rec.overruns);
          printed = true;
        }
      }
      telemetry_published_.fetch_add(telemetry_writer.flush(give_up));
      if (!any && io_stop_.load()) break;
    }
    if (printed) std::fputc('\n', stderr);
    if (csv) {
      try {
        csv->close();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s_node: %s\n", Tr::kName, e.what());
      }
    }
  }

  /// One line on stderr per safety event (the I/O thread, never the loop): entering safe mode
  /// and why, running again, a restarted peer.
  void reportEvents(const TickRecord<Tr>& rec, msg::Mode before, std::uint32_t peer_before) const {
    const double t_s = static_cast<double>(rec.tick) * cfg_.control_period_s;
    if (peer_before != 0 && rec.peer_session != peer_before) {
      std::fprintf(stderr, "%s_node: t %.3f s: %s restarted: new session %08x (was %08x)\n",
                   Tr::kName, t_s, Tr::kPeer, rec.peer_session, peer_before);
    }
    if (rec.mode == before) return;
    if (rec.mode == msg::Mode::SAFE) {
      const bool device = rec.reason == Supervisor::Reason::kDeviceError;
      std::fprintf(
          stderr, "%s_node: t %.3f s: safe mode (%s%s%s): %s\n", Tr::kName, t_s,
          toString(rec.reason), device && rec.device_message ? ": " : "",
          device && rec.device_message ? rec.device_message : "",
          Tr::kSide == hw::Side::kMaster ? "reflected force fading out" : "holding position");
    } else if (rec.mode == msg::Mode::RUNNING && before == msg::Mode::SAFE) {
      std::fprintf(stderr, "%s_node: t %.3f s: running again, ramping in over %.3g s\n", Tr::kName,
                   t_s, cfg_.safety_reengage_s);
    }
  }

  void toTelemetry(const TickRecord<Tr>& rec, msg::Telemetry& m) const {
    m.seq(rec.tick);
    m.stamp_ns(rec.stamp_ns);
    m.session(session_);
    m.role(Tr::kRole);
    m.mode(rec.mode);
    m.axes(static_cast<std::uint8_t>(axes_));
    m.truth_known(rec.reading.truth_known);
    MasterTraits::put(rec.reading.position_m, m.measured_position_m());
    MasterTraits::put(rec.reading.true_position_m, m.true_position_m());
    MasterTraits::put(rec.reading.true_velocity_m_per_s, m.true_velocity_m_per_s());
    MasterTraits::put(rec.reading.true_force_N, m.true_force_N());
    Tr::fillTelemetry(rec.side, m);
    m.peer_valid(rec.side.peer_valid);
    m.peer_seq(rec.peer_seq);
    m.peer_age_ns(rec.peer_age_ns);
    m.samples_received(rec.received);
    m.samples_lost(rec.lost);
    m.samples_rejected(rec.rejected);
    m.overruns(rec.overruns);
    m.actuator_saturations(rec.saturations);
  }

  // -- exit --------------------------------------------------------------------------------

  /// Lock-step's writers are KEEP_ALL: a reader that is alive but does not acknowledge (a
  /// recorder whose disk hangs, a tool that stopped taking samples) makes them refuse writes.
  static std::string stuckReaderText() {
    return std::string("a reader of teleop/") + Tr::kName + "_state_batch or teleop/" + Tr::kName +
           "_telemetry_batch does not acknowledge (a stuck recorder or tool?)";
  }

  void summary(std::int64_t wall_ns, bool completed) {
    if (!completed && error_.empty()) {
      if (device_error_ != nullptr && device_deactivated_) {
        error_ = std::string("the device asked to be deactivated: ") + device_error_;
      } else if (device_error_ != nullptr && opt_.clock == ClockMode::kRealtime) {
        char buf[112];
        std::snprintf(buf, sizeof buf,
                      " (failing for %" PRIu64 " ticks in a row: safety.device_error_s = %.3g s)",
                      device_error_run_, cfg_.safety_device_error_s);
        error_ = std::string("device error: ") + device_error_ + buf;
      } else if (device_error_ != nullptr) {
        error_ = std::string("device error: ") + device_error_;
      } else if (io_stuck_at_ != UINT64_MAX) {
        error_ = "tick " + std::to_string(io_stuck_at_) + ": nothing published for " +
                 std::to_string(static_cast<int>(opt_.peer_timeout_s)) + " s: " + stuckReaderText();
      } else if (lost_peer_at_ != UINT64_MAX) {
        error_ =
            "lost " + std::string(Tr::kPeer) + ": no sample for its tick " +
            std::to_string(lost_peer_at_) + " within " +
            std::to_string(static_cast<int>(opt_.peer_timeout_s)) + " s" +
            (lost_while_stuck_ ? "; meanwhile our own writes were refused: " + stuckReaderText() +
                                     ", which stalls the peer too"
                               : std::string());
      }
    }
    const double wall_s = static_cast<double>(wall_ns) * 1e-9;
    const double sim_s = static_cast<double>(ticks_done_) * cfg_.control_period_s;
    std::fprintf(stderr,
                 "%s_node: %s after %" PRIu64
                 " ticks (%.3f s simulated, %.3f s wall, %.1fx real "
                 "time)\n",
                 Tr::kName,
                 completed ? "finished" : (g_stop.load() ? "stopped by signal" : "aborted"),
                 ticks_done_, sim_s, wall_s, wall_s > 0 ? sim_s / wall_s : 0.0);
    std::fprintf(stderr,
                 "%s_node: link: %" PRIu64 " samples received, %" PRIu64 " lost, %" PRIu64
                 " rejected, %" PRIu64 " stale, %" PRIu64 " too late, %" PRIu64
                 " from another sender (%" PRIu64
                 " of the lost dropped on purpose, link.loss_probability); published %" PRIu64
                 " state, %" PRIu64 " telemetry\n",
                 Tr::kName, health_.received(), health_.lost(), rejected_.load(), health_.stale(),
                 health_.late(), health_.foreign(), injector_.droppedByLoss(),
                 state_published_.load(), telemetry_published_.load());
    if (opt_.clock == ClockMode::kRealtime) {
      std::fprintf(stderr,
                   "%s_node: real time: %" PRIu64
                   " overruns; wake-up lateness p50 %.0f us, p99 "
                   "%.0f us, max %.0f us\n",
                   Tr::kName, overruns_, lateness_.quantileUs(0.5), lateness_.quantileUs(0.99),
                   lateness_.maxUs());
      if (transit_.count() > 0) {
        std::fprintf(stderr,
                     "%s_node: one-way (same-host clock): transit p50 %.0f us, p99 %.0f us; "
                     "delay at use = configured %.3f ms + p50 %.0f us, p99 %.0f us\n",
                     Tr::kName, transit_.quantileUs(0.5), transit_.quantileUs(0.99),
                     Tr::inDelayS(cfg_) * 1000.0, extra_delay_.quantileUs(0.5),
                     extra_delay_.quantileUs(0.99));
      }
    }
    if (opt_.clock == ClockMode::kRealtime) {
      std::fprintf(stderr,
                   "%s_node: safety: %" PRIu64 " fault(s)%s%s; %" PRIu64
                   " peer session(s); %" PRIu64 " device error tick(s); mode at exit: %s\n",
                   Tr::kName, supervisor_.faults(), supervisor_.faults() > 0 ? ", last: " : "",
                   supervisor_.faults() > 0 ? toString(supervisor_.lastFault()) : "",
                   supervisor_.peerSessions(), device_error_ticks_, toString(safety_.mode));
    }
    const auto& limit = Tr::sideConfig(cfg_).command_limit_N;
    const bool limited = std::any_of(limit.begin(), limit.end(), [](double l) { return l > 0.0; });
    if (limited || device_->saturationCount() > 0) {
      std::fprintf(stderr,
                   "%s_node: command limit: %" PRIu64
                   " command(s) clipped at %s.command_limit_N, %" PRIu64
                   " at the device's force limit\n",
                   Tr::kName, side_.saturations(), Tr::kName, device_->saturationCount());
    }
    if (opt_.clock == ClockMode::kLockstep &&
        (state_published_.load() < ticks_done_ || telemetry_published_.load() < ticks_done_)) {
      std::fprintf(stderr,
                   "%s_node: warning: of %" PRIu64 " ticks, %" PRIu64 " state and %" PRIu64
                   " telemetry not published: %s\n",
                   Tr::kName, ticks_done_,
                   ticks_done_ - std::min(ticks_done_, state_published_.load()),
                   ticks_done_ - std::min(ticks_done_, telemetry_published_.load()),
                   stuckReaderText().c_str());
    }
    const std::uint64_t overflow =
        inbox_overflow_.load() + state_out_overflow_.load() + records_overflow_.load();
    if (overflow > 0) {
      std::fprintf(stderr, "%s_node: warning: %" PRIu64 " samples dropped by full queues\n",
                   Tr::kName, overflow);
    }
  }

  const NodeOptions& opt_;
  const config::SystemConfig& cfg_;
  int axes_;
  std::int64_t period_ns_;
  std::uint64_t ticks_;
  std::uint32_t in_delay_ticks_;
  typename Tr::Side side_;
  std::unique_ptr<hw::Device> device_;
  std::size_t capacity_;
  std::uint32_t session_ = 0;

  dds::SpscQueue<Inbound<Tr>> inbox_;
  dds::SpscQueue<typename Tr::OutWire> state_out_;
  dds::SpscQueue<TickRecord<Tr>> records_;
  dds::DelayInjector<Inbound<Tr>> injector_;
  std::vector<typename Tr::InWire> slots_;  // lock-step reorder buffer, by seq % capacity
  std::vector<std::uint64_t> slot_seq_;
  dds::LinkHealth health_;
  sem_t inbox_sem_{};
  sem_t io_sem_{};

  typename Tr::InCore peer_;
  typename Tr::Hold hold_;    // real time: what the slave holds in safe mode
  typename Tr::InCore used_;  // what the side is given this tick
  Supervisor supervisor_;
  Supervisor::Output safety_;
  std::int64_t watchdog_ns_;                // safety.watchdog_s
  std::uint64_t device_error_limit_ticks_;  // safety.device_error_s in ticks
  std::uint64_t device_error_run_ = 0;      // failing ticks in a row
  std::uint64_t device_error_ticks_ = 0;    // failing ticks in all
  const char* device_message_ = nullptr;    // the last device error
  bool device_deactivated_ = false;
  bool last_write_ok_ = true;
  std::uint64_t read_gap_ticks_ = 0;  // failed reads since the last good one
  core::AxisVector last_position_m_;  // the last good measurement
  bool has_last_position_ = false;
  core::AxisVector gap_velocity_m_per_s_;  // across a gap in the measurements
  bool joined_late_ = false;               // the peer was already running: no shared tick 0
  bool join_pending_ = false;              // ... and the first measurement is still to come
  bool fresh_ = false;
  std::uint32_t peer_session_now_ = 0;
  typename Tr::Side::Result result_;
  typename Tr::OutWire out_wire_;
  TickRecord<Tr> record_;
  std::uint64_t ticks_done_ = 0;
  int unposted_ = 0;  // lock-step: records queued since the I/O thread was last woken
  static constexpr int kIoBatch = dds::kMaxBatchTicks;  // a full batch per wake-up
  std::uint64_t overruns_ = 0;
  std::uint64_t lost_peer_at_ = UINT64_MAX;
  const char* device_error_ = nullptr;
  std::string error_;
  Histogram lateness_;
  Histogram transit_;
  Histogram extra_delay_;  // delay at use minus the injected delay

  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> inbox_overflow_{0};
  std::atomic<std::uint64_t> state_out_overflow_{0};
  std::atomic<std::uint64_t> records_overflow_{0};
  std::atomic<std::uint64_t> state_published_{0};
  std::atomic<std::uint64_t> telemetry_published_{0};
  std::atomic<int> peer_mode_{-1};
  std::atomic<bool> recorder_ready_{false};  // teleop_record's READY for our session
  std::mutex peer_key_mutex_;                // start-up only, never the loop
  std::optional<dds::ParticipantKey> peer_key_;
  std::atomic<std::int64_t> peer_start_ns_{0};
  std::int64_t start_ns_ = 0;  // real time: the shared tick-0 deadline on this host's clock
  static constexpr std::int64_t kStartLeadNs = 100000000;  // 100 ms: covers set-up and latency
  std::atomic<std::uint32_t> peer_session_{0};
  std::atomic<bool> io_stop_{false};
  std::atomic<bool> io_abort_{false};            // the run failed: stop retrying writes
  std::atomic<std::int64_t> io_deadline_ns_{0};  // the run is over: retry until then
  std::atomic<bool> io_stuck_{false};            // a lock-step write is being refused
  std::uint64_t io_stuck_at_ = UINT64_MAX;       // lock-step: the tick the loop gave up at
  bool lost_while_stuck_ = false;  // lock-step: the peer was lost while our writes were refused
  std::atomic<bool> peer_in_loop_{false};
  std::atomic<std::uint64_t> peer_tick_{0};
  static constexpr std::int64_t kStatusPeriodNs = 100000000;  // 10 Hz status while running

  static Supervisor::Config supervisorConfig(const config::SystemConfig& c, bool soft_start) {
    return Supervisor::Config{c.control_period_s, c.safety_watchdog_s,
                              c.safety_fade_s,    c.safety_reengage_s,
                              soft_start,         Tr::kSide == hw::Side::kSlave};
  }
};

}  // namespace

int runNode(const NodeOptions& options) {
  const char* name = options.side == hw::Side::kMaster ? "master_node" : "slave_node";
  installStopHandlers();
  config::SystemConfig cfg;
  try {
    std::vector<std::string> overrides = options.overrides;
    if (options.duration_s > 0.0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "timing.duration_s=%.17g", options.duration_s);
      overrides.emplace_back(buf);
    }
    cfg = config::loadConfig(options.config_path, overrides);
    for (const std::string& w : cfg.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    if (options.clock == ClockMode::kLockstep &&
        (cfg.link_jitter_s > 0.0 || cfg.link_loss_probability > 0.0)) {
      std::fprintf(stderr,
                   "warning: %s: link.jitter_s and link.loss_probability apply to real "
                   "time only; the lock-step run uses the exact delays\n",
                   cfg.source.c_str());
    }
    dds::configureMiddlewareLog();
    dds::loadProfiles(options.dds_qos.empty() ? defaultDdsQos() : options.dds_qos);
    dds::loadProfiles(options.dds_profile.empty() ? defaultDdsProfile() : options.dds_profile);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return kExitBadInput;
  }
  try {
    if (options.side == hw::Side::kMaster) {
      Node<MasterTraits> node(options, cfg);
      return node.run();
    }
    Node<SlaveTraits> node(options, cfg);
    return node.run();
  } catch (const dds::DdsError& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return kExitBadInput;
  } catch (const hw::PluginError& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return kExitRuntimeError;
  }
}

}  // namespace teleop::runtime
