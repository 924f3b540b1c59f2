// The control loop does not allocate: a counting global operator new around the node's
// per-tick work (device read, side step, wire conversion, queue hand-off, device write) for both
// sides and both observer modes, and around the in-process run's step.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "teleop.h"
#include "teleop/config/config.hpp"
#include "teleop/core/sides.hpp"
#include "teleop/control/simulation.hpp"
#include "teleop/dds/convert.hpp"
#include "teleop/dds/delay_injector.hpp"
#include "teleop/dds/spsc_queue.hpp"
#include "teleop/hw/simulated_device.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tc = teleop::core;
namespace th = teleop::hw;

namespace {

class Counting {
 public:
  Counting() {
    g_allocations = 0;
    g_counting = true;
  }
  ~Counting() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

teleop::config::SystemConfig paper(const std::string& mode) {
  return teleop::config::loadConfig(TELEOP_SOURCE_DIR "/config/paper.yaml",
                                    {"master.observer.mode=" + mode, "slave.observer.mode=" + mode,
                                     "slave.device={encoder_resolution_m: 1.0e-6, "
                                     "noise_stddev_m: 1.0e-6, sample_delay_ticks: 2, "
                                     "force_limit_N: 100}",
                                     // side-level limits low enough to clip (docs/safety.md)
                                     "master.command_limit_N=10", "slave.command_limit_N=50"});
}

}  // namespace

class NoAllocation : public ::testing::TestWithParam<std::string> {};

TEST_P(NoAllocation, NodeTickWork) {
  const auto cfg = paper(GetParam());
  tc::MasterSide master(cfg.master);
  tc::SlaveSide slave(cfg.slave);
  th::SimulatedDevice md(th::SimulatedDevice::fromSystem(cfg, th::Side::kMaster));
  th::SimulatedDevice sd(th::SimulatedDevice::fromSystem(cfg, th::Side::kSlave));
  ASSERT_TRUE(md.configure().ok() && md.activate().ok());
  ASSERT_TRUE(sd.configure().ok() && sd.activate().ok());
  th::Reading mr;
  th::Reading sr;
  tc::MasterSide::Result mo;
  tc::SlaveSide::Result so;
  teleop::msg::MasterState mw;
  teleop::msg::SlaveState sw;
  tc::MasterToSlave m_in = tc::MasterToSlave::zeros(1);
  tc::SlaveToMaster s_in = tc::SlaveToMaster::zeros(1);
  teleop::dds::SpscQueue<teleop::msg::MasterState> queue(64);
  teleop::dds::DelayInjector<teleop::msg::SlaveState> injector({250000000, 1000000, true, 0.1, 3},
                                                               4096);
  // Warm up once (first-tick sizing of outputs happens here, outside the measured loop).
  md.read(0, 1e-3, mr);
  sd.read(0, 1e-3, sr);
  master.step(0, mr.position_m, s_in, mo);
  slave.step(0, sr.position_m, m_in, so);
  Counting counting;
  // A node joining a running peer restarts its observers on its first measurement.
  master.restartObserversAt(mr.position_m);
  slave.restartObserversAt(sr.position_m);
  for (std::uint64_t k = 1; k < 3000; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    md.read(t, 1e-3, mr);
    sd.read(t, 1e-3, sr);
    master.step(k, mr.position_m, s_in, mo);
    slave.step(k, sr.position_m, m_in, so);
    teleop::dds::toWire(mo.to_slave, static_cast<std::int64_t>(k), 1, mw);
    teleop::dds::toWire(so.to_master, static_cast<std::int64_t>(k), 2, sw);
    ASSERT_EQ(teleop::dds::check(mw, 1), teleop::dds::SampleCheck::kOk);
    queue.push(mw);
    teleop::msg::MasterState popped;
    queue.pop(popped);
    teleop::dds::fromWire(popped, 1, m_in);
    injector.arrive(sw, static_cast<std::int64_t>(k) * 1000000);
    injector.release(
        static_cast<std::int64_t>(k) * 1000000,
        [&](const teleop::msg::SlaveState& s, std::int64_t) { teleop::dds::fromWire(s, 1, s_in); });
    md.write(t, 1e-3, mo.command_N);
    sd.write(t, 1e-3, so.command_N);
  }
  EXPECT_EQ(counting.count(), 0);
  EXPECT_GT(master.saturations() + slave.saturations(), 0U);  // the limits were exercised
}

TEST_P(NoAllocation, InProcessStep) {
  teleop::control::Simulation sim(paper(GetParam()).simulation());
  sim.step();
  Counting counting;
  for (int k = 0; k < 3000; ++k) sim.step();
  EXPECT_EQ(counting.count(), 0);
}

TEST(NoAllocationCanFail, TheCounterSeesAnAllocation) {
  Counting counting;
  auto* p = new int(3);
  const long seen = counting.count();
  delete p;
  EXPECT_EQ(seen, 1);
}

INSTANTIATE_TEST_SUITE_P(Modes, NoAllocation, ::testing::Values("paper", "improved"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });
