// bench_dynamics: the cost of core::DynamicsModel per control period and per observer sub-step,
// for LinearDynamics (1, 2, 3, 6 axes) and, where teleop::mujoco is built, MujocoDynamics on
// config/mujoco's slide1 (1 DOF), arm2 (2), chain3 (3) and chain6 (6).
//
// Run (medians over 5 repetitions):
//   bench_dynamics --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// What is measured (q and q' move along a slow sine, so every call sees a new state):
//   <model>/period/dof:<n>    update(q, q') + solveM: what a control period evaluates once
//                             (M, its LDLT, g, c, f) and one M^-1 solve.
//   <model>/substep/dof:<n>   updateVelocity(q') + solveM: what an observer sub-step would
//                             evaluate (c, f at the held q) and one solve with the stored LDLT.
//   <model>/solve/dof:<n>     solveM alone (the right-hand side changes every call).

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "teleop/app/exit_codes.hpp"
#include "teleop/core/dynamics.hpp"
#if TELEOP_HAVE_MUJOCO
#include "teleop/mujoco/mujoco_dynamics.hpp"
#endif

namespace {

namespace tc = teleop::core;

using Factory = std::unique_ptr<tc::DynamicsModel> (*)(int dof);

std::unique_ptr<tc::DynamicsModel> linear(int dof) {
  tc::LinearDynamics::Config c;
  c.dof = dof;
  for (int i = 0; i < dof; ++i) c.axes[i] = {5.0, 1.5, 1.0};  // the paper's plant
  return std::make_unique<tc::LinearDynamics>(c);
}

#if TELEOP_HAVE_MUJOCO
std::unique_ptr<tc::DynamicsModel> mujoco(int dof) {
  const char* name = dof == 1 ? "slide1" : dof == 2 ? "arm2" : dof == 3 ? "chain3" : "chain6";
  return std::make_unique<teleop::mujoco::MujocoDynamics>(teleop::mujoco::MujocoDynamics::Config{
      std::string(TELEOP_MUJOCO_MODEL_DIR "/") + name + ".xml"});
}
#endif

/// States precomputed outside the timed loop: each joint on its own phase of a 0.5 rad, ~1 Hz
/// sine sampled at 1 kHz, kStates of them replayed in turn.
constexpr int kStates = 1024;
struct States {
  std::vector<tc::JointVector> q, qd;
  explicit States(int n) : q(kStates, tc::JointVector(n)), qd(kStates, tc::JointVector(n)) {
    for (int k = 0; k < kStates; ++k) {
      for (int i = 0; i < n; ++i) {
        const double phase = 6e-3 * k + 0.7 * i;
        q[static_cast<std::size_t>(k)](i) = 0.5 * std::sin(phase);
        qd[static_cast<std::size_t>(k)](i) = 3.0 * std::cos(phase);
      }
    }
  }
};

enum class What { kPeriod, kSubstep, kSolve };

void run(benchmark::State& st, Factory make, What what) {
  const int n = static_cast<int>(st.range(0));
  auto dyn = make(n);
  const States states(n);
  tc::JointVector rhs = tc::JointVector::Constant(n, 1.0);
  tc::JointVector x(n);
  dyn->update(states.q[0], states.qd[0]);
  std::size_t k = 0;
  for (auto _ : st) {
    k = (k + 1) % kStates;
    switch (what) {
      case What::kPeriod:
        dyn->update(states.q[k], states.qd[k]);
        break;
      case What::kSubstep:
        dyn->updateVelocity(states.qd[k]);
        break;
      case What::kSolve:
        rhs(0) = states.q[k](0);
        break;
    }
    dyn->solveM(rhs, x);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  st.counters["dof"] = n;
}

void registerModel(const char* model, Factory make) {
  const struct {
    const char* name;
    What what;
  } kinds[] = {{"period", What::kPeriod}, {"substep", What::kSubstep}, {"solve", What::kSolve}};
  for (const auto& kind : kinds) {
    const std::string name = std::string(model) + "/" + kind.name;
    const What what = kind.what;
    benchmark::RegisterBenchmark(name.c_str(),
                                 [make, what](benchmark::State& st) { run(st, make, what); })
        ->ArgName("dof")
        ->Arg(1)
        ->Arg(2)
        ->Arg(3)
        ->Arg(6);
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    registerModel("linear", linear);
#if TELEOP_HAVE_MUJOCO
    registerModel("mujoco", mujoco);
#endif
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return teleop::app::kExitBadInput;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dynamics: %s\n", e.what());
    return teleop::app::kExitRuntimeError;
  }
  return teleop::app::kExitOk;
}
