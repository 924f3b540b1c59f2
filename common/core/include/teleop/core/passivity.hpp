// SPDX-License-Identifier: Apache-2.0
// The time-domain passivity layer (docs/stiff_contact.md "Passivity"): a passivity observer at
// each port of the delayed channel, and optionally a passivity controller that dissipates what
// the channel would otherwise generate (Hannaford & Ryu 2002; with the energies exchanged as in
// Ryu & Preusche 2007, so that delay, loss and reordering can only under-state them).
//
// The channel's two ports, per axis:
//   master port: flow = the master's velocity estimate x^m2, effort = the force the master
//     renders from the channel (F^_e^d). Energy entering the channel here is the work the
//     operator does against the rendered force.
//   slave port: flow = the reference the slave tracks (x^m1^d and x^m2^d), effort = the slave's
//     force estimate F^_e. Energy leaving the channel here is the work the reference does on the
//     environment.
// Work is booked from the zero-order hold the device sees, effort over the period times the
// displacement over it (Stramigioli et al. 2005), not effort x velocity at an instant.
// Each port sends its cumulative input energy E_in with its state; the other keeps the largest it
// has received. The observed energy at a port is the peer's E_in (as received) less this port's
// E_out: W >= 0 at both ports means the channel has given out no more than it took in.
//
// Energy reflection (Panzirsch et al. 2019, "Reducing the conservatism of the time domain
// passivity approach through consideration of energy reflection in delayed coupled network
// systems"): each W alone is a per-direction bound, so energy a port put out and gets back (a
// spring it compressed, released) counts against it there and for the peer. With reflection on,
// energy entering the channel at a port whose W is negative pays that deficit first and only the
// rest is sent: the energy is counted once, so W_m + W_s still bounds the channel's energy, and
// the port's controller stops acting as soon as its own side gives the energy back.
//
// The energy tank (`tank`; after the two-layer approach of Franken, Stramigioli, Misra, Secchi
// and Macchelli 2011, "Bilateral telemanipulation with time delays: a two-layer approach
// combining passivity and transparency"): a position-force channel generates energy at the
// touch (the slave's reference presses before the master has felt anything) and lends it on
// the way out (the master is pushed back before the slave has given the energy back), so
// per-port controllers alone either let W go negative or, holding the slave back until the
// operator has paid, feel nothing. Three things make the budget flow where it is needed:
//   1. the master's target damper goes through the channel: MasterSide renders bbar_m x^m2 as
//      part of the channel's force (and eq. 18 realises the rest of the target without it, so
//      the command is the same), so the operator's work against it is the channel's input,
//      booked here like any rendered force: the slave has a budget for the touch before the
//      master has felt it (wave variables' impedance b does the same);
//   2. sharing: the slave port's margin above `tank_reserve_J` is sent on to the master as
//      input (and booked out here: counted once), so what the slave did not spend pays for the
//      master's way out; the master port dissipates its own above the reserve, so the energy
//      in the layer stays bounded;
//   3. the master's controller may cancel the rendered force altogether (its damper bounded by
//      the force it damps, never reversing it), not only up to max_damping: the operator is
//      never pushed by energy the channel does not have.
#pragma once

namespace teleop::core {

class PassivityPort {
 public:
  struct Config {
    /// Act on W < 0 (else observe only).
    bool controller = false;
    double dt_s = 0.001;
    /// The controller spreads what it dissipates over this long (at least one period; one
    /// period is the classic one-step controller, the default): longer is smoother and lets W
    /// dip below 0 by about what the channel generates over that time.
    double horizon_s = 0.001;
    /// Master port (impedance type): the damper the controller may add, N s/m.
    double max_damping_Ns_per_m = 500.0;
    /// Slave port (admittance type): the most the controller may hold the reference back in
    /// one period, m.
    double max_step_m = 0.001;
    /// Below these the controller does not act (a damper on no velocity or an admittance on no
    /// force would be unbounded): the guarantee is weakened by at most effort x flow x dt there.
    double min_velocity_m_per_s = 1e-4;
    double min_force_N = 0.01;
    /// Slave port: the rate at which the reference's drift (what the controller held back) is
    /// given back while the port has energy to spare, m/s.
    double drift_return_m_per_s = 0.05;
    /// Energy reflection (above): this port's input pays its own deficit before it is sent.
    bool energy_reflection = false;
    /// The energy tank (above): sharing and a force-cancelling master controller (the damper
    /// through the channel is MasterSide's).
    bool tank = false;
    /// Tank: the margin a port keeps, J: above it the slave port sends the rest on to the
    /// master and the master port dissipates it (so the layer holds a bounded energy). About
    /// the slave's kinetic energy at a brisk touch (5 kg at 0.2 m/s: 0.1 J), which the slave
    /// port pays at the impact.
    double tank_reserve_J = 0.1;
  };

  struct Energies {
    double in_J = 0.0;          ///< this port's cumulative input energy sent to the peer
    double out_J = 0.0;         ///< this port's cumulative output energy
    double peer_in_J = 0.0;     ///< the largest peer E_in received
    double margin_J = 0.0;      ///< W = peer_in - out
    double dissipated_J = 0.0;  ///< by the controller, cumulative
    double reflected_J = 0.0;   ///< input kept to pay this port's deficit (energy reflection)
    double shared_J = 0.0;      ///< tank: margin sent on to the peer, cumulative
  };

  /// Throws std::invalid_argument naming the bad field.
  explicit PassivityPort(const Config& config);

  /// The peer's E_in, as received (any order, any age): only a larger value counts.
  void receivePeer(double peer_in_J);

  /// Master port, once per period: books the work of the force rendered over the last period
  /// (the one this returned last time, after the controller) over the master's displacement
  /// (`position_m` less the last one), then returns the force to render for the next period: the
  /// channel's `rendered_N` plus, while W < 0, the damper alpha v that dissipates -W over the
  /// period (alpha = -W / (dt v^2), at most max_damping, or under the tank at most what cancels
  /// the rendered force).
  double masterStep(double position_m, double velocity_m_per_s, double rendered_N);

  /// Slave port, once per period: the reference the slave should track this period, from the
  /// channel's (`reference_m`, `reference_velocity_m_per_s`) and the slave's force estimate.
  /// Books the work of the force over the reference's step; while W < 0 it holds the reference
  /// back (an admittance controller) by the step that dissipates -W, at most max_step; what is
  /// held back is drift, given back at drift_return while W > 0 and the return costs no more
  /// energy than W has.
  struct Reference {
    double position_m = 0.0;
    double velocity_m_per_s = 0.0;
  };
  Reference slaveStep(double reference_m, double reference_velocity_m_per_s, double force_N);

  [[nodiscard]] const Energies& energies() const { return e_; }
  /// Slave port: how far the reference is held back from the channel's, m.
  [[nodiscard]] double drift_m() const { return drift_m_; }
  [[nodiscard]] const Config& config() const { return config_; }

 private:
  Config config_;
  Energies e_;
  bool started_ = false;
  double last_position_m_ = 0.0;  ///< master: x^m1; slave: the reference tracked
  double last_rendered_N_ = 0.0;  ///< master: the force rendered over the last period
  double drift_m_ = 0.0;

  void book(double work_J);
  void share(bool send);
  void updateMargin() { e_.margin_J = e_.peer_in_J - e_.out_J + e_.reflected_J; }
};

}  // namespace teleop::core
