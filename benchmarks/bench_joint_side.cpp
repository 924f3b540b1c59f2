// SPDX-License-Identifier: Apache-2.0
// bench_joint_side: one control period of a whole side (observer over its 100 sub-steps, model,
// controller, limits) on the rigid_body path, for 1, 2, 3 and 6 DOF (config/mujoco's slide1,
// arm2, chain3, chain6), beside the linear per-axis path with the same axis count measured in
// the same run. Issue 13's target: at most 10 us per period at 6 DOF on this machine.
//
// Run (medians over 5 repetitions):
//   bench_joint_side --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
//   <path>/<side>/dof:<n>   MasterSide::step or SlaveSide::step, the measurement moving along a
//                           slow sine per joint, the peer sample held.
//   <path> = linear (the scalar path of eqs. 14-21), rigid_body (M, g, c once per period),
//            rigid_body_per_substep (every model term at every sub-step: the reference the
//            per-period choice is measured against in test_joint_space).
//   task_space/<side>/dof:6  issue 21's task-space path at 6 DOF (docs/task_space.md): the
//            side itself on that path (MasterSide / SlaveSide::step): the joint-space observer,
//            the model and the tool's kinematics, then the slave's mapping (following) and
//            task-space law on arm6.xml, or the master's rendering on desk3.xml. Issue 21's
//            target: at most 15 us per period, beside rigid_body/dof:6.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "teleop/app/exit_codes.hpp"
#include "teleop/core/joint_observer.hpp"
#include "teleop/core/sides.hpp"
#include "teleop/core/task_controllers.hpp"
#include "teleop/core/task_mapping.hpp"
#include "teleop/mujoco/mujoco_dynamics.hpp"
#include "teleop/mujoco/mujoco_kinematics.hpp"

namespace {

namespace tc = teleop::core;

enum class Path { kLinear, kRigidBody, kRigidBodyPerSubstep };

std::string modelFile(int dof) {
  const char* name = dof == 1 ? "slide1" : dof == 2 ? "arm2" : dof == 3 ? "chain3" : "chain6";
  return std::string(TELEOP_MUJOCO_MODEL_DIR "/") + name + ".xml";
}

/// Every joint's observer (the arms' gains, improved mode, 100 sub-steps).
tc::SlidingModeObserver::Config observerConfig() {
  tc::SlidingModeObserver::Config o;
  o.mass_kg = 5.0;
  o.damping_Ns_per_m = 1.5;
  o.stiffness_N_per_m = 1.0;
  o.lambda1_m_per_s = 10.0;
  o.lambda2_m_per_s2 = 200.0;
  o.w1_rad_per_s = 628.0;
  o.w2_rad_per_s = 30.0;
  o.substep_s = 1e-5;
  o.substeps_per_period = 100;
  o.mode = tc::ObserverMode::kImproved;
  return o;
}

template <class Side>
Side makeSide(int dof, Path path) {
  typename Side::AxisConfig a;
  a.observer = observerConfig();
  const tc::Impedance plant{5.0, 1.5, 1.0}, target{5.0, 50.0, 125.0};
  if constexpr (std::is_same_v<Side, tc::MasterSide>) {
    a.controller = {plant, target};
  } else {
    a.controller.slave_plant = plant;
    a.controller.slave_desired = target;
    a.controller.master_desired = target;
    a.controller.master_mass_kg = 5.0;
    a.controller.gain_Kg = 50.0;
    a.controller.boundary_layer_eps = 0.05;
    a.controller.dt_s = 1e-3;
  }
  typename Side::Config c{
      dof, 1e-3, std::vector<typename Side::AxisConfig>(static_cast<std::size_t>(dof), a),
      {},  {},   {},
      {},  {},   {}};
  if (path != Path::kLinear) {
    const std::string file = modelFile(dof);
    c.make_dynamics = [file] {
      return std::make_unique<teleop::mujoco::MujocoDynamics>(
          teleop::mujoco::MujocoDynamics::Config{file});
    };
    c.model_evaluation = path == Path::kRigidBodyPerSubstep ? tc::ModelEvaluation::kPerSubstep
                                                            : tc::ModelEvaluation::kPerPeriod;
  }
  return Side(c);
}

template <class Side, class Peer>
void run(benchmark::State& st, Path path) {
  const int n = static_cast<int>(st.range(0));
  Side side = makeSide<Side>(n, path);
  typename Side::Result out = Side::Result::zeros(n);
  const Peer peer = Peer::zeros(n);
  constexpr int kStates = 1024;
  std::vector<tc::AxisVector> q(kStates, tc::AxisVector(n));
  for (int k = 0; k < kStates; ++k) {
    for (int i = 0; i < n; ++i) q[static_cast<std::size_t>(k)](i) = 0.3 * std::sin(6e-3 * k + i);
  }
  std::uint64_t tick = 0;
  for (auto _ : st) {
    const auto status = side.step(tick, q[tick % kStates], peer, out);
    ++tick;
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.command_N.data());
    benchmark::ClobberMemory();
  }
  st.counters["dof"] = n;
}

/// The task-space side's period at 6 DOF, the side itself (MasterSide / SlaveSide on the
/// task-space path, as a node runs it): the observer, the model, the kinematics (the slave's
/// twice: at q^ for its law, at the measured q for its mapping), then the slave's mapping,
/// following, and its task-space law with the contact law (arm6.xml), or the master's rendering
/// (desk3.xml), and the outgoing sample.
template <class Side, class Peer>
void runTaskSpace(benchmark::State& st) {
  constexpr bool kSlave = std::is_same_v<Side, tc::SlaveSide>;
  const std::string file =
      std::string(TELEOP_MUJOCO_MODEL_DIR "/") + (kSlave ? "arm6.xml" : "desk3.xml");
  const std::string site = kSlave ? "tool" : "stylus";
  typename Side::Config c = makeSide<Side>(6, Path::kRigidBody).config();
  c.make_dynamics = [file] {
    return std::make_unique<teleop::mujoco::MujocoDynamics>(
        teleop::mujoco::MujocoDynamics::Config{file});
  };
  c.task_space.make_kinematics = [file, site] {
    return std::make_unique<teleop::mujoco::MujocoKinematics>(
        teleop::mujoco::MujocoKinematics::Config{file, site});
  };
  c.task_space.renderer.actuated = 0b000111;
  c.task_space.law.contact.enabled = true;
  c.task_space.law.contact.damping_Ns_per_m = 600.0;
  c.task_space.mapping.orientation = tc::TaskSpaceMapping::OrientationMode::kRelative;
  Side side(c);
  typename Side::Result out = Side::Result::zeros(6);
  Peer peer = Peer::zeros(6);
  peer.valid = true;
  peer.tool.valid = true;
  if constexpr (kSlave) {
    peer.tool.enabled = true;  // following: the mapping and the law both run
    peer.tool.position_scale = 1.0;
    peer.position_hat_m = tc::JointVector::Zero(6);
  } else {
    peer.env_force_hat_N = tc::JointVector::Zero(6);
    peer.tool.render_force_N = Eigen::Vector3d(0.1, 0.0, 0.2);
  }
  constexpr int kStates = 1024;
  std::vector<tc::JointVector> q(kStates, tc::JointVector(6));
  for (int k = 0; k < kStates; ++k) {
    for (int i = 0; i < 6; ++i) q[static_cast<std::size_t>(k)](i) = 0.3 * std::sin(6e-3 * k + i);
  }
  std::uint64_t tick = 0;
  for (auto _ : st) {
    if constexpr (kSlave)
      peer.tool.position_m = Eigen::Vector3d(1e-4 * static_cast<double>(tick % 100), 0.0, 0.0);
    const auto status = side.step(tick, q[tick % kStates], peer, out);
    ++tick;
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.command_N.data());
    benchmark::ClobberMemory();
  }
  st.counters["dof"] = 6;
}

void registerAll() {
  const struct {
    const char* name;
    Path path;
  } paths[] = {{"linear", Path::kLinear},
               {"rigid_body", Path::kRigidBody},
               {"rigid_body_per_substep", Path::kRigidBodyPerSubstep}};
  for (const auto& p : paths) {
    const Path path = p.path;
    for (const char* side : {"master", "slave"}) {
      const std::string name = std::string(p.name) + "/" + side;
      auto* b =
          std::string(side) == "master"
              ? benchmark::RegisterBenchmark(name.c_str(),
                                             [path](benchmark::State& st) {
                                               run<tc::MasterSide, tc::SlaveToMaster>(st, path);
                                             })
              : benchmark::RegisterBenchmark(name.c_str(), [path](benchmark::State& st) {
                  run<tc::SlaveSide, tc::MasterToSlave>(st, path);
                });
      b->ArgName("dof")->Arg(1)->Arg(2)->Arg(3)->Arg(6)->Unit(benchmark::kMicrosecond);
    }
  }
  benchmark::RegisterBenchmark("task_space/master/dof:6",
                               runTaskSpace<tc::MasterSide, tc::SlaveToMaster>)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("task_space/slave/dof:6",
                               runTaskSpace<tc::SlaveSide, tc::MasterToSlave>)
      ->Unit(benchmark::kMicrosecond);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    registerAll();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return teleop::app::kExitBadInput;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_joint_side: %s\n", e.what());
    return teleop::app::kExitRuntimeError;
  }
  return teleop::app::kExitOk;
}
