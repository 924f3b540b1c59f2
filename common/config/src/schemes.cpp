// SPDX-License-Identifier: Apache-2.0
// The control scheme's sections of a config (docs/stiff_contact.md): the hand operator's path,
// the link's delay trace and bursty loss, the passivity layer and the contact law; and the
// link model a SystemConfig describes.
#include "schemes.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace teleop::config {
namespace detail {

/// A hand's intended path: `path: [[t_s, position_m], ...]`, times strictly increasing.
void readHandPath(MapReader& r, core::HumanForce::Config& h) {
  constexpr std::size_t kMaxPathPoints = 100000;
  const YAML::Node n = r.get("path", "list of [time_s, position_m]");
  const std::string where = r.pathOf("path");
  if (!n.IsSequence() || n.size() == 0) {
    r.fail("path", "expected a list of [time_s, position_m] points");
  }
  if (n.size() > kMaxPathPoints) {
    r.fail("path", "at most " + std::to_string(kMaxPathPoints) + " points, got " +
                       std::to_string(n.size()));
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node pt = n[i];
    const std::string at = where + "[" + std::to_string(i) + "]";
    double t = 0.0;
    double x = 0.0;
    if (!pt.IsSequence() || pt.size() != 2 || !pt[0].IsScalar() || !pt[1].IsScalar() ||
        !YAML::convert<double>::decode(pt[0], t) || !YAML::convert<double>::decode(pt[1], x)) {
      r.context().fail(at, "expected [time_s, position_m]");
    }
    if (!std::isfinite(t) || !std::isfinite(x)) r.context().fail(at, "must be finite");
    if (i > 0 && !(t > h.path_time_s.back())) {
      r.context().fail(at, "times must be strictly increasing, got " + fmt(t) + " after " +
                               fmt(h.path_time_s.back()));
    }
    h.path_time_s.push_back(t);
    h.path_position_m.push_back(x);
  }
}

/// `link.loss`: Gilbert-Elliott bursty loss (core::LinkModel::GilbertElliott), instead of the
/// independent `link.loss_probability`.
void readBurstLoss(MapReader& l, SystemConfig& cfg) {
  if (!l.has("loss")) {
    l.allow("loss");
    return;
  }
  if (cfg.link_loss_probability > 0.0) {
    l.fail("loss", "give link.loss (bursty) or link.loss_probability (independent), not both");
  }
  MapReader g = l.child("loss");
  const std::string model = g.choice("model", {"gilbert_elliott"}, "");
  if (model.empty()) g.get("model");
  auto probability = [&g](const char* key, double fallback) {
    const double p = g.number(key, fallback, Constraint::kNonNegative);
    if (p > 1.0) g.fail(key, "must be a probability in [0, 1], got " + fmt(p));
    return p;
  };
  core::LinkModel::GilbertElliott& ge = cfg.link_loss;
  ge.p_good_to_bad = probability("p_good_to_bad", 0.0);
  ge.p_bad_to_good = probability("p_bad_to_good", 1.0);
  ge.loss_good = probability("loss_good", 0.0);
  ge.loss_bad = probability("loss_bad", 1.0);
  if (ge.loss_good >= 1.0) g.fail("loss_good", "must be < 1 (the link would carry nothing)");
  if (ge.p_good_to_bad > 0.0 && ge.p_bad_to_good == 0.0) {
    g.fail("p_bad_to_good", "must be > 0 when the bad state can be entered (else the link is cut)");
  }
  g.finish();
}

/// `link.delay_trace`: a CSV of `time_s,master_to_slave_s,slave_to_master_s`, the extra delay
/// each direction adds to its constant delay at each send time.
void readDelayTrace(MapReader& l, const Context& ctx, SystemConfig& cfg) {
  if (!l.has("delay_trace")) {
    l.allow("delay_trace");
    return;
  }
  const YAML::Node f = l.get("delay_trace", "file name (CSV)");
  if (!f.IsScalar()) l.fail("delay_trace", "expected a file name");
  const auto rows = detail::readNumberTable(f.Scalar(), l.pathOf("delay_trace"), ctx, "delay trace",
                                            {"time_s", "master_to_slave_s", "slave_to_master_s"});
  for (const auto& r : rows) {
    if (r[1] < 0.0 || r[2] < 0.0) l.fail("delay_trace", "delays must be >= 0");
    cfg.link_trace_time_s.push_back(r[0]);
    cfg.link_trace_master_to_slave_s.push_back(r[1]);
    cfg.link_trace_slave_to_master_s.push_back(r[2]);
  }
}

/// `passivity`: the passivity layer at both ports (core::PassivityPort). The observer always
/// runs; the controller is on under `scheme: passivity` unless `passivity.controller` says, and
/// off under the other schemes unless it says so.
void readPassivity(MapReader& top, SystemConfig& cfg) {
  core::PassivityPort::Config& p = cfg.master.passivity;
  p.controller = cfg.scheme == Scheme::kPassivity;
  if (top.has("passivity")) {
    MapReader r = top.child("passivity");
    p.controller = r.boolean("controller", p.controller);
    p.horizon_s = r.number("horizon_s", p.horizon_s, Constraint::kPositive);
    p.max_damping_Ns_per_m =
        r.number("max_damping_Ns_per_m", p.max_damping_Ns_per_m, Constraint::kPositive);
    p.max_step_m = r.number("max_step_m", p.max_step_m, Constraint::kPositive);
    p.min_velocity_m_per_s =
        r.number("min_velocity_m_per_s", p.min_velocity_m_per_s, Constraint::kPositive);
    p.min_force_N = r.number("min_force_N", p.min_force_N, Constraint::kPositive);
    p.drift_return_m_per_s =
        r.number("drift_return_m_per_s", p.drift_return_m_per_s, Constraint::kNonNegative);
    p.energy_reflection = r.boolean("energy_reflection", p.energy_reflection);
    p.tank = r.boolean("tank", p.tank);
    p.tank_reserve_J = r.number("tank_reserve_J", p.tank_reserve_J, Constraint::kNonNegative);
    if (p.tank && !p.controller) {
      r.fail("tank",
             "needs the controllers (passivity.controller: true): the tank is what they "
             "spend");
    }
    r.finish();
  } else {
    top.allow("passivity");
  }
  cfg.slave.passivity = p;
}

/// `slave.contact`: the contact law's damper and its engagement.
core::SlidingModeController::Contact readContact(MapReader& slave, Scheme scheme,
                                                 std::size_t axis) {
  // Read and checked under every scheme, used under `contact`: one `scheme` switch compares the
  // schemes on one file.
  core::SlidingModeController::Contact c;
  c.enabled = usesContactLaw(scheme);
  c.damping_Ns_per_m = kDefaultContactDamping_Ns_per_m;
  if (!slave.has("contact")) {
    slave.allow("contact");
    return c;
  }
  MapReader k = slave.child("contact");
  c.damping_Ns_per_m = k.perAxis("damping_Ns_per_m", kDefaultContactDamping_Ns_per_m,
                                 Constraint::kNonNegative)[axis];
  c.force_on_N = k.perAxis("force_on_N", c.force_on_N, Constraint::kPositive)[axis];
  c.force_off_N = k.perAxis("force_off_N", c.force_off_N, Constraint::kPositive)[axis];
  c.equivalent_force = k.boolean("equivalent_force", c.equivalent_force);
  if (!(c.force_on_N > c.force_off_N)) {
    k.fail("force_on_N",
           "must be > force_off_N (" + fmt(c.force_off_N) + "), got " + fmt(c.force_on_N));
  }
  k.finish();
  return c;
}

core::WavePort::Config readWave(MapReader& top, Scheme scheme, std::size_t axis,
                                double default_impedance, double period_s) {
  // Read and checked under every scheme, used under `wave` (as slave.contact).
  core::WavePort::Config w;
  w.enabled = usesWaves(scheme);
  w.impedance_Ns_per_m = default_impedance;
  // The drift correction is a position feedback, not passive in itself: against a wall the
  // contact law's coupling turns it into channel energy (-6 to -10 mJ at 50 ms each way,
  // measured), so wave_contact runs without it unless told.
  if (scheme == Scheme::kWaveContact) w.drift_rad_per_s = 0.0;
  if (!top.has("wave")) {
    top.allow("wave");
  } else {
    MapReader r = top.child("wave");
    w.impedance_Ns_per_m =
        r.perAxis("impedance_Ns_per_m", default_impedance, Constraint::kPositive)[axis];
    w.filter_rad_per_s =
        r.perAxis("filter_rad_per_s", w.filter_rad_per_s, Constraint::kNonNegative)[axis];
    w.drift_rad_per_s =
        r.perAxis("drift_rad_per_s", w.drift_rad_per_s, Constraint::kNonNegative)[axis];
    if (!(w.drift_rad_per_s * period_s < 1.0)) {
      r.fail("drift_rad_per_s", "must be below 1 / timing.control_period_s (" +
                                    fmt(1.0 / period_s) + "), got " + fmt(w.drift_rad_per_s));
    }
    r.finish();
  }
  if (w.enabled && !(w.impedance_Ns_per_m > 0.0)) {
    top.fail("wave",
             "scheme wave needs wave.impedance_Ns_per_m > 0 (the slave's target damping, "
             "its default, is 0)");
  }
  return w;
}

}  // namespace detail

core::LinkModel::Config SystemConfig::linkModel(bool master_to_slave) const {
  core::LinkModel::Config m;
  m.delay_s = master_to_slave ? delay_master_to_slave_s : delay_slave_to_master_s;
  if (!link_trace_time_s.empty()) {
    m.trace_time_s = link_trace_time_s;
    m.trace_delay_s = master_to_slave ? link_trace_master_to_slave_s : link_trace_slave_to_master_s;
  }
  m.jitter_s = link_jitter_s;
  m.keep_order = link_keep_order;
  m.loss = link_loss;
  // The receiver's constant: the slave receives master -> slave (0xA), the master the other.
  m.seed = link_seed ^ (master_to_slave ? 0xAu : 0x5u);
  return m;
}

bool SystemConfig::linkVaries() const {
  return core::LinkModel(linkModel(true)).varies() || core::LinkModel(linkModel(false)).varies();
}

}  // namespace teleop::config
