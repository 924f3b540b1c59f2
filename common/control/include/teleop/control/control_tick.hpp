// SPDX-License-Identifier: Apache-2.0
// One control period of a node, whole: device read -> measurement check -> join and gap
// handling -> supervisor and safe mode (real time) -> side step (observer + controller) ->
// publish -> device write -> device-error accounting. No DDS, no threads, no clocks: the drivers
// (real time, lock-step) decide when a tick runs and which peer sample it sees, teleop_sim runs
// two of these against each other in one process, and the unit tests drive it directly.
//
// Device errors (real time): a failed read, or a reading the side rejects (wrong axis count, a
// non-finite position), means nothing usable was measured, so the side is not stepped (no stale
// measurement enters the observers), nothing is published (the peer's watchdog sees the silence
// and holds) and the device is commanded zero; a failed write leaves the step valid. Either puts
// the supervisor in SAFE until the device works again; device_error_limit_ticks failing ticks in
// a row end the run. Lock-step (exact, simulated time) ends at the first error, and a device
// asking to be deactivated (its own e-stop, or a driver that threw: hw::GuardedDevice) ends the
// run in either clock.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "teleop/control/side_policy.hpp"
#include "teleop/control/supervisor.hpp"
#include "teleop/core/axes.hpp"
#include "teleop/hw/device.hpp"

namespace teleop::control {

template <class Policy>
class ControlTick {
 public:
  using Side = typename Policy::Side;
  using InCore = typename Policy::InCore;
  using OutCore = typename Policy::OutCore;

  struct Config {
    int axes = 1;
    double period_s = 0.001;
    /// Real time: the watchdog and the safe modes shape what the side is given. Lock-step is
    /// data-driven and exact (it must equal teleop_sim), so it is not supervised.
    bool supervised = false;
    Supervisor::Config supervisor;
    double fade_s = 0.2;  ///< safety.fade_s: how the slave brings its held reference to rest
    /// safety.device_error_s in ticks (>= 1); unsupervised runs stop at the first error.
    std::uint64_t device_error_limit_ticks = 1;
  };

  /// The peer's side of this tick, as the driver admitted it.
  struct Peer {
    const InCore& latest;       ///< the newest usable peer sample (zeros before the first)
    bool fresh = false;         ///< a new one was admitted for this tick
    std::uint32_t session = 0;  ///< its sender's session (0: none yet)
  };

  /// What the tick did, for telemetry, the CSV and the run report.
  struct Record {
    std::uint64_t tick = 0;
    std::int64_t stamp_ns = 0;
    hw::Reading reading;
    typename Side::Telemetry side;
    /// This tick's outgoing state; only meaningful when `published`.
    OutCore outgoing;
    bool published = false;
    Supervisor::Mode mode = Supervisor::Mode::kRunning;
    double engagement = 1.0;
    Supervisor::Reason reason = Supervisor::Reason::kNone;
    std::uint32_t peer_session = 0;
    std::uint64_t saturations = 0;
    const char* device_message = nullptr;  ///< the device's last error (static or device-owned)
  };

  enum class Outcome {
    kContinue,
    kStop,  ///< the run ends: device error limit, a device's deactivation, or publish refused
  };

  /// The config of one side of `system`, as a node or teleop_sim runs it.
  static Config fromSystem(const config::SystemConfig& system, bool supervised, bool soft_start) {
    Config c;
    c.axes = system.axes;
    c.period_s = system.control_period_s;
    c.supervised = supervised;
    c.supervisor = Supervisor::Config{system.control_period_s,
                                      system.safety_watchdog_s,
                                      system.safety_fade_s,
                                      system.safety_reengage_s,
                                      soft_start,
                                      Policy::kSide == hw::Side::kSlave};
    c.fade_s = system.safety_fade_s;
    const double limit = std::round(system.safety_device_error_s / system.control_period_s);
    c.device_error_limit_ticks =
        limit >= 1.0 && limit < 1e15 ? static_cast<std::uint64_t>(limit) : 1;
    return c;
  }

  /// Throws std::invalid_argument for a bad side config or a device with another axis count.
  ControlTick(const Config& config, const typename Side::Config& side, hw::Device& device)
      : config_(config),
        side_(side),
        device_(device),
        supervisor_(config.supervisor),
        commands_(Policy::initCommands(side)) {
    if (device.axes() != config.axes || side.axes != config.axes) {
      throw std::invalid_argument(
          "ControlTick: the device, the side and the config disagree on "
          "the axis count");
    }
    const int n = config_.axes;
    Policy::initHold(n, hold_);
    used_ = InCore::zeros(n);
    result_ = Side::Result::zeros(n);
    last_position_m_ = core::zeroAxes(n);
    gap_velocity_m_per_s_ = core::zeroAxes(n);
    zero_command_N_ = core::zeroAxes(n);
  }

  /// Sizes a record's vectors (so that recording a tick never allocates).
  void prepare(Record& rec) const {
    const int n = config_.axes;
    for (core::AxisVector* v : {&rec.reading.position_m, &rec.reading.true_position_m,
                                &rec.reading.true_velocity_m_per_s, &rec.reading.true_force_N}) {
      *v = core::zeroAxes(n);
    }
    rec.side = result_.telemetry;
    rec.outgoing = OutCore::zeros(n);
  }

  /// The peer has been running without us (we were restarted, or started late): our observers
  /// start on our first measurement, at rest, and we ramp in as on a re-engagement.
  void joinRunningPeer() {
    Supervisor::Config c = config_.supervisor;
    c.soft_start = true;
    supervisor_ = Supervisor(c);
    join_pending_ = true;
  }

  /// One control period at tick `k`, stamped `stamp_ns` on this node's clock. `publish(rec)` is
  /// called once the outgoing state is in `rec.outgoing` (before the device write, so the peer
  /// gets it as early as possible); it returns false to end the run. Does not allocate, lock or
  /// throw (a throwing `publish` is the caller's own).
  template <class Publish>
  [[nodiscard]] Outcome tick(std::uint64_t k, std::int64_t stamp_ns, const Peer& peer, Record& rec,
                             Publish&& publish) {
    const double t = static_cast<double>(k) * config_.period_s;
    const bool supervised = config_.supervised;
    rec.tick = k;
    rec.stamp_ns = stamp_ns;
    rec.published = false;
    hw::Result rd = device_.read(t, config_.period_s, rec.reading);
    if (rd.ok() && !measurementOk(rec.reading.position_m)) {
      rd = hw::Result::error(kBadMeasurement);
    }
    if (!rd.ok() && (!supervised || rd.status == hw::Status::kDeactivate)) {
      return stop(rd);
    }
    const bool read_ok = rd.ok();
    if (read_ok) {
      if (read_gap_ticks_ > 0) {
        // Back after a gap in the measurements: the observers restart on this one, moving at
        // the velocity the gap implies (their state is that many periods old), and the slave
        // re-seats its held reference there.
        const double gap_s = static_cast<double>(read_gap_ticks_ + 1) * config_.period_s;
        if (has_last_position_) {
          gap_velocity_m_per_s_ = (rec.reading.position_m - last_position_m_) / gap_s;
        }  // else: nothing measured before the gap: at rest (zero)
        side_.restartObserversAt(rec.reading.position_m, gap_velocity_m_per_s_);
        Policy::reseatHold(rec.reading.position_m, gap_velocity_m_per_s_, hold_);
      }
      read_gap_ticks_ = 0;
      last_position_m_ = rec.reading.position_m;
      has_last_position_ = true;
      if (!last_write_ok_) {
        // The device is not taking commands: the slave's held reference follows where the
        // device is, so the first command that gets through starts from there (no wind-up).
        Policy::reseatHold(rec.reading.position_m, result_.telemetry.velocity_hat_m_per_s, hold_);
      }
      if (join_pending_) {
        // Joining a running peer: the observers start on this measurement, at rest, and the
        // slave holds here until the master's samples blend in.
        side_.restartObserversAt(rec.reading.position_m);
        Policy::holdAt(rec.reading.position_m, hold_);
        join_pending_ = false;
      }
    } else {
      ++read_gap_ticks_;
    }
    if (supervised) {
      safety_ = supervisor_.step({peer.fresh, peer.session, read_ok && last_write_ok_});
      Policy::applySafety(safety_, peer.latest, config_.period_s, config_.fade_s, hold_, used_);
    }
    bool stepped = false;
    if (read_ok) {
      Policy::applyCommands(rec.reading, commands_, side_);
      stepped = side_.step(k, rec.reading.position_m, supervised ? used_ : peer.latest, result_) ==
                core::StepStatus::kOk;
    }
    if (stepped) {
      rec.outgoing = Policy::outgoing(result_);
      rec.published = true;
      if (!publish(rec)) {
        publish_refused_ = true;
        return Outcome::kStop;
      }
    } else {
      result_.command_N.setZero();  // nothing measured: no actuation
      result_.telemetry.command_N.setZero();
    }
    // Last line before the actuator: a non-finite command never reaches a device. The side's
    // command limit already zeroes and counts one (core::ActuatorLimit), so this only catches a
    // side or policy that bypasses it; it is not a device error (the device is fine, and the
    // count is the limit's), and the observer is told what was applied.
    if (!result_.command_N.allFinite()) {
      result_.command_N =
          result_.command_N.unaryExpr([](double u_N) { return std::isfinite(u_N) ? u_N : 0.0; });
      result_.telemetry.command_N = result_.command_N;
      side_.setAppliedCommand(result_.command_N);
    }
    const hw::Result wr = device_.write(t, config_.period_s, result_.command_N);
    if (!wr.ok() && (!supervised || wr.status == hw::Status::kDeactivate)) return stop(wr);
    last_write_ok_ = wr.ok();
    // Not applied: the observer must not integrate a command the device never got.
    if (!wr.ok()) side_.setAppliedCommand(zero_command_N_);
    Outcome outcome = Outcome::kContinue;
    if (read_ok && wr.ok()) {
      device_error_run_ = 0;
    } else {
      ++device_error_ticks_;
      device_message_ = !read_ok ? rd.message : wr.message;
      if (++device_error_run_ >= config_.device_error_limit_ticks) {
        device_error_ = device_message_;
        outcome = Outcome::kStop;  // this tick is still recorded
      }
    }
    rec.side = result_.telemetry;
    rec.mode = supervised ? safety_.mode : Supervisor::Mode::kRunning;
    rec.engagement = supervised ? safety_.engagement : 1.0;
    rec.reason = supervised ? safety_.reason : Supervisor::Reason::kNone;
    rec.peer_session = peer.session;
    rec.saturations = side_.saturations() + device_.saturationCount();
    rec.device_message = device_message_;
    ticks_done_ = k + 1;
    return outcome;
  }

  /// The operator's commands from now on (the master's task-space controls: enable, clutch,
  /// scale; the command topic's). Does not allocate.
  void setCommands(const typename Policy::Commands& commands) { commands_ = commands; }
  [[nodiscard]] const typename Policy::Commands& commands() const { return commands_; }

  /// Why the run stopped on the device's account (nullptr: it did not).
  [[nodiscard]] const char* deviceError() const { return device_error_; }
  /// The device asked to be deactivated (or its driver threw).
  [[nodiscard]] bool deviceDeactivated() const { return device_deactivated_; }
  [[nodiscard]] bool publishRefused() const { return publish_refused_; }
  [[nodiscard]] std::uint64_t deviceErrorRun() const { return device_error_run_; }
  [[nodiscard]] std::uint64_t deviceErrorTicks() const { return device_error_ticks_; }
  [[nodiscard]] std::uint64_t ticksDone() const { return ticks_done_; }
  [[nodiscard]] const Supervisor& supervisor() const { return supervisor_; }
  [[nodiscard]] const Supervisor::Output& safety() const { return safety_; }
  [[nodiscard]] const Side& side() const { return side_; }
  [[nodiscard]] const Config& config() const { return config_; }
  /// What the side was given this tick (real time: after the safe-mode shaping).
  [[nodiscard]] const InCore& used() const { return used_; }

  /// The message a rejected measurement is reported with.
  static constexpr const char* kBadMeasurement =
      "the device returned a bad measurement (wrong axis count or a non-finite position)";

 private:
  [[nodiscard]] bool measurementOk(const core::AxisVector& x) const {
    return x.size() == config_.axes && x.allFinite();
  }

  Outcome stop(const hw::Result& r) {
    device_error_ = r.message;
    device_deactivated_ = r.status == hw::Status::kDeactivate;
    return Outcome::kStop;
  }

  Config config_;
  Side side_;
  hw::Device& device_;
  Supervisor supervisor_;
  Supervisor::Output safety_;
  typename Policy::Commands commands_;
  typename Policy::Hold hold_;
  InCore used_;
  typename Side::Result result_;
  core::AxisVector last_position_m_;       // the last good measurement
  core::AxisVector gap_velocity_m_per_s_;  // across a gap in the measurements
  core::AxisVector zero_command_N_;
  std::uint64_t read_gap_ticks_ = 0;  // failed reads since the last good one
  bool has_last_position_ = false;
  bool last_write_ok_ = true;
  bool join_pending_ = false;
  std::uint64_t device_error_run_ = 0;    // failing ticks in a row
  std::uint64_t device_error_ticks_ = 0;  // failing ticks in all
  const char* device_message_ = nullptr;  // the last device error
  const char* device_error_ = nullptr;    // the error that ended the run
  bool device_deactivated_ = false;
  bool publish_refused_ = false;
  std::uint64_t ticks_done_ = 0;
};

}  // namespace teleop::control
