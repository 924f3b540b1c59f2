#include "teleop/core/simulation.hpp"

#include <stdexcept>
#include <string>

namespace teleop::core {
namespace {

template <class T>
void requireAxes(const std::vector<T>& v, int axes, const char* what) {
  if (v.size() != static_cast<std::size_t>(axes)) {
    throw std::invalid_argument(std::string("Simulation: ") + what + " has " +
                                std::to_string(v.size()) + " entries, expected " +
                                std::to_string(axes));
  }
}

AxisVector initialPositions(const std::vector<PlantSimulator::Config>& plants) {
  AxisVector x = zeroAxes(static_cast<int>(plants.size()));
  for (std::size_t i = 0; i < plants.size(); ++i)
    x[static_cast<int>(i)] = plants[i].initial.position_m;
  return x;
}

}  // namespace

TelemetryRow TelemetryRow::zeros(int axes) {
  TelemetryRow r;
  for (AxisVector* v : {&r.xm, &r.xm_hat, &r.vm, &r.vm_hat, &r.xs, &r.xs_hat, &r.vs, &r.vs_hat,
                        &r.fh, &r.fh_hat, &r.fe, &r.fe_hat, &r.um, &r.us, &r.s_hat}) {
    *v = zeroAxes(axes);
  }
  return r;
}

Simulation::Simulation(const Config& config)
    : config_(config),
      master_(config.master),
      slave_(config.slave),
      master_sensor_(config.master_sensor, config.master.axes,
                     initialPositions(config.master_plant)),
      slave_sensor_(config.slave_sensor, config.master.axes, initialPositions(config.slave_plant)),
      master_limit_(config.master_force_limit_N, config.master.axes),
      slave_limit_(config.slave_force_limit_N, config.master.axes),
      to_slave_(config.delay_master_to_slave_ticks, MasterToSlave::zeros(config.master.axes)),
      to_master_(config.delay_slave_to_master_ticks, SlaveToMaster::zeros(config.master.axes)) {
  const int n = config.master.axes;
  if (config.slave.axes != n) {
    throw std::invalid_argument("Simulation: master and slave axis counts differ");
  }
  requireAxes(config.master_plant, n, "master_plant");
  requireAxes(config.slave_plant, n, "slave_plant");
  requireAxes(config.human, n, "human");
  requireAxes(config.environment, n, "environment");
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    master_plant_.emplace_back(config.master_plant[ui]);
    slave_plant_.emplace_back(config.slave_plant[ui]);
    human_.emplace_back(config.human[ui]);
    environment_.emplace_back(config.environment[ui]);
  }
  xm_ = zeroAxes(n);
  xs_ = zeroAxes(n);
  row_ = TelemetryRow::zeros(n);
}

const TelemetryRow& Simulation::step() {
  const int n = axes();
  const double dt = config_.master.control_period_s;
  const double t = static_cast<double>(tick_) * dt;
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    xm_[i] = master_plant_[ui].state().position_m;
    xs_[i] = slave_plant_[ui].state().position_m;
  }
  // Both sides run tick k on what the peer sent at k - D: the delay lines hand it over.
  // The observers see what the sensors measure (ideal by default: the true positions).
  master_.step(tick_, master_sensor_.measure(xm_), to_master_.oldest(), master_out_);
  slave_.step(tick_, slave_sensor_.measure(xs_), to_slave_.oldest(), slave_out_);
  to_slave_.push(master_out_.to_slave);
  to_master_.push(slave_out_.to_master);

  row_.t_s = t;
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const PlantState& pm = master_plant_[ui].state();
    const PlantState& ps = slave_plant_[ui].state();
    row_.xm[i] = pm.position_m;
    row_.vm[i] = pm.velocity_m_per_s;
    row_.xs[i] = ps.position_m;
    row_.vs[i] = ps.velocity_m_per_s;
    row_.fh[i] = human_[ui].force_N(t);
    row_.fe[i] = environment_[ui].force_N(ps.position_m, ps.velocity_m_per_s);
    row_.xm_hat[i] = master_out_.telemetry.position_hat_m[i];
    row_.vm_hat[i] = master_out_.telemetry.velocity_hat_m_per_s[i];
    row_.fh_hat[i] = master_out_.telemetry.human_force_hat_N[i];
    row_.um[i] = master_out_.command_N[i];
    row_.xs_hat[i] = slave_out_.telemetry.position_hat_m[i];
    row_.vs_hat[i] = slave_out_.telemetry.velocity_hat_m_per_s[i];
    row_.fe_hat[i] = slave_out_.telemetry.env_force_hat_N[i];
    row_.us[i] = slave_out_.command_N[i];
    row_.s_hat[i] = slave_out_.telemetry.sliding_variable[i];
  }

  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const HumanForce& human = human_[ui];
    const Environment& env = environment_[ui];
    master_plant_[ui].step(t, master_limit_.apply(i, master_out_.command_N[i]),
                           [&human](double ts, double, double) { return human.force_N(ts); });
    slave_plant_[ui].step(t, slave_limit_.apply(i, slave_out_.command_N[i]),
                          [&env](double, double x, double v) {
                            return -env.force_N(x, v);  // eq. (11): the environment pushes back
                          });
  }
  ++tick_;
  return row_;
}

}  // namespace teleop::core
