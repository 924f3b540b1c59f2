// SPDX-License-Identifier: Apache-2.0
// Config loader: the shipped files load to the paper's numbers, every bad input is rejected
// with a one-line message naming the file and the exact key path, --set overrides, per-axis
// values, force tables, warnings and the delay -> tick conversion.
#include "teleop/config/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <typeinfo>
#include <utility>
#include <vector>

#include "teleop/control/simulation.hpp"
#include "teleop/core/axes.hpp"

namespace {

namespace fs = std::filesystem;
using teleop::config::ConfigError;
using teleop::config::loadConfig;
using teleop::config::loadConfigFromString;
using teleop::config::SystemConfig;
using teleop::core::Environment;
using teleop::core::HumanForce;
using teleop::core::ObserverMode;
using Overrides = std::vector<std::string>;

const std::string kPaper = std::string(TELEOP_SOURCE_DIR) + "/config/paper.yaml";
const std::string kPaperAsPrinted =
    std::string(TELEOP_SOURCE_DIR) + "/config/paper_as_printed.yaml";
constexpr double kPi = 3.14159265358979323846;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string& paperText() {
  static const std::string text = slurp(kPaper);
  return text;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

/// `text` with the first occurrence of `from` replaced; fails the test if `from` is absent (so
/// an edit of paper.yaml cannot silently turn a negative test into a no-op).
std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  if (pos == std::string::npos) {
    ADD_FAILURE() << "test setup: '" << from << "' not found in the YAML text";
    return text;
  }
  std::string out = text;
  out.replace(pos, from.size(), to);
  return out;
}

/// paper.yaml with its `master.human` block replaced by `block` (indented YAML lines).
std::string withHuman(const std::string& block) {
  const std::string& text = paperText();
  const auto begin = text.find("  human:");
  const auto end = text.find("\nslave:");
  if (begin == std::string::npos || end == std::string::npos || end < begin) {
    ADD_FAILURE() << "test setup: master.human block not found in paper.yaml";
    return text;
  }
  return text.substr(0, begin) + block + "\n" + text.substr(end);
}

/// The ConfigError message thrown by `f`; fails the test if nothing or something else is thrown.
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw " << typeid(e).name() << " instead of ConfigError: " << e.what();
    return "";
  } catch (...) {
    ADD_FAILURE() << "threw a non-std exception instead of ConfigError";
    return "";
  }
  ADD_FAILURE() << "expected a ConfigError, but the config loaded";
  return "";
}

std::string setError(const Overrides& overrides) {
  return errorOf([&] { (void)loadConfig(kPaper, overrides); });
}

std::string textError(const std::string& text, const std::string& name = "test.yaml",
                      const Overrides& overrides = {}, const std::string& base_dir = ".") {
  return errorOf([&] { (void)loadConfigFromString(text, name, overrides, base_dir); });
}

#define EXPECT_HAS(msg, sub)          \
  EXPECT_TRUE(contains((msg), (sub))) \
      << "message: " << (msg) << "\n  expected to contain: " << (sub)
#define EXPECT_HASNT(msg, sub)         \
  EXPECT_FALSE(contains((msg), (sub))) \
      << "message: " << (msg) << "\n  should not contain: " << (sub)

/// One line, starting with the file name.
void expectOneLineFromFile(const std::string& msg, const std::string& file) {
  EXPECT_FALSE(msg.empty());
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "multi-line message: " << msg;
  EXPECT_EQ(msg.rfind(file + ":", 0), 0U)
      << "message does not start with '" << file << ":': " << msg;
}

/// "<file>: <key.path>: <problem...>" with the exact key path.
void expectKeyError(const std::string& msg, const std::string& file, const std::string& key,
                    const std::string& problem) {
  expectOneLineFromFile(msg, file);
  EXPECT_HAS(msg, file + ": " + key + ": ");
  EXPECT_HAS(msg, problem);
}

void expectSetError(const Overrides& overrides, const std::string& key,
                    const std::string& problem) {
  SCOPED_TRACE("--set " + overrides.back());
  expectKeyError(setError(overrides), kPaper, key, problem);
}

// --------------------------------------------------------------------------------------------
// The shipped files
// --------------------------------------------------------------------------------------------

TEST(ConfigPaper, LoadsThePapersSetup) {
  const SystemConfig c = loadConfig(kPaper);
  EXPECT_EQ(c.source, kPaper);
  EXPECT_EQ(c.axes, 1);
  EXPECT_DOUBLE_EQ(c.control_period_s, 0.001);
  EXPECT_DOUBLE_EQ(c.observer_substep_s, 1e-5);
  EXPECT_DOUBLE_EQ(c.plant_substep_s, 1e-4);
  EXPECT_DOUBLE_EQ(c.duration_s, 20.0);
  EXPECT_DOUBLE_EQ(c.delay_master_to_slave_s, 0.25);
  EXPECT_DOUBLE_EQ(c.delay_slave_to_master_s, 0.25);
  EXPECT_EQ(c.delayMasterToSlaveTicks(), 250U);
  EXPECT_EQ(c.delaySlaveToMasterTicks(), 250U);
  EXPECT_EQ(c.durationTicks(), 20000U);
  EXPECT_TRUE(c.warnings.empty()) << c.warnings.front();

  ASSERT_EQ(c.master.axes, 1);
  ASSERT_EQ(c.slave.axes, 1);
  ASSERT_EQ(c.master.axis.size(), 1U);
  ASSERT_EQ(c.slave.axis.size(), 1U);
  ASSERT_EQ(c.master_plant.size(), 1U);
  ASSERT_EQ(c.slave_plant.size(), 1U);
  ASSERT_EQ(c.human.size(), 1U);
  ASSERT_EQ(c.environment.size(), 1U);
  EXPECT_DOUBLE_EQ(c.master.control_period_s, 0.001);
  EXPECT_DOUBLE_EQ(c.slave.control_period_s, 0.001);

  // Observers: 100 sub-steps of 10 us, the plant's model, the paper's gains and x^(0).
  for (const auto* o : {&c.master.axis[0].observer, &c.slave.axis[0].observer}) {
    EXPECT_EQ(o->substeps_per_period, 100);
    EXPECT_DOUBLE_EQ(o->substep_s, 1e-5);
    EXPECT_EQ(o->mode, ObserverMode::kPaper);
    EXPECT_DOUBLE_EQ(o->mass_kg, 5.0);
    EXPECT_DOUBLE_EQ(o->damping_Ns_per_m, 1.5);
    EXPECT_DOUBLE_EQ(o->stiffness_N_per_m, 1.0);
    EXPECT_DOUBLE_EQ(o->lambda1_m_per_s, 10.0);
    EXPECT_DOUBLE_EQ(o->lambda2_m_per_s2, 20.0);
    EXPECT_DOUBLE_EQ(o->w1_rad_per_s, 628.0);
    EXPECT_DOUBLE_EQ(o->w2_rad_per_s, 30.0);
    EXPECT_DOUBLE_EQ(o->initial_position_m, 0.1);
    EXPECT_DOUBLE_EQ(o->initial_velocity_m_per_s, 0.0);
    EXPECT_FALSE(o->e1_gate);
  }
  // Simulated plants: 10 RK4 sub-steps of 0.1 ms, at rest at 0.
  for (const auto* p : {&c.master_plant[0], &c.slave_plant[0]}) {
    EXPECT_EQ(p->substeps_per_period, 10);
    EXPECT_DOUBLE_EQ(p->substep_s, 1e-4);
    EXPECT_DOUBLE_EQ(p->plant.mass_kg, 5.0);
    EXPECT_DOUBLE_EQ(p->plant.damping_Ns_per_m, 1.5);
    EXPECT_DOUBLE_EQ(p->plant.stiffness_N_per_m, 1.0);
    EXPECT_DOUBLE_EQ(p->initial.position_m, 0.0);
    EXPECT_DOUBLE_EQ(p->initial.velocity_m_per_s, 0.0);
  }

  const auto& mc = c.master.axis[0].controller;
  EXPECT_DOUBLE_EQ(mc.plant.mass_kg, 5.0);
  EXPECT_DOUBLE_EQ(mc.desired.mass_kg, 5.0);
  EXPECT_DOUBLE_EQ(mc.desired.damping_Ns_per_m, 50.0);
  EXPECT_DOUBLE_EQ(mc.desired.stiffness_N_per_m, 125.0);

  const auto& sc = c.slave.axis[0].controller;
  EXPECT_DOUBLE_EQ(sc.sigma, 1.0);
  EXPECT_DOUBLE_EQ(sc.boundary_layer_eps, 0.05);
  EXPECT_DOUBLE_EQ(sc.gain_Kg, 50.0);
  EXPECT_DOUBLE_EQ(sc.dt_s, 0.001);
  EXPECT_DOUBLE_EQ(sc.slave_plant.mass_kg, 5.0);
  EXPECT_DOUBLE_EQ(sc.slave_plant.damping_Ns_per_m, 1.5);
  EXPECT_DOUBLE_EQ(sc.slave_plant.stiffness_N_per_m, 1.0);
  EXPECT_DOUBLE_EQ(sc.slave_desired.mass_kg, 5.0);
  EXPECT_DOUBLE_EQ(sc.slave_desired.damping_Ns_per_m, 50.0);
  EXPECT_DOUBLE_EQ(sc.slave_desired.stiffness_N_per_m, 125.0);
  // Eq. (21) needs the master's target impedance and the master's mass at the slave.
  EXPECT_DOUBLE_EQ(sc.master_desired.mass_kg, 5.0);
  EXPECT_DOUBLE_EQ(sc.master_desired.damping_Ns_per_m, 50.0);
  EXPECT_DOUBLE_EQ(sc.master_desired.stiffness_N_per_m, 125.0);
  EXPECT_DOUBLE_EQ(sc.master_mass_kg, 5.0);

  const HumanForce::Config& h = c.human[0];
  EXPECT_EQ(h.profile, HumanForce::Profile::kSine);
  EXPECT_DOUBLE_EQ(h.amplitude_N, 20.0);
  EXPECT_NEAR(h.frequency_rad_per_s, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(h.phase_rad, -kPi / 4.0, 1e-15);
  EXPECT_DOUBLE_EQ(h.offset_N, 0.0);
  const HumanForce::Config paper = HumanForce::paperSine();
  EXPECT_EQ(paper.profile, h.profile);
  EXPECT_NEAR(paper.amplitude_N, h.amplitude_N, 1e-12);
  EXPECT_NEAR(paper.frequency_rad_per_s, h.frequency_rad_per_s, 1e-12);
  EXPECT_NEAR(paper.phase_rad, h.phase_rad, 1e-12);

  const Environment::Config& e = c.environment[0];
  EXPECT_EQ(e.kind, Environment::Kind::kSpringWall);
  EXPECT_DOUBLE_EQ(e.wall_position_m, 0.1);
  EXPECT_DOUBLE_EQ(e.stiffness_N_per_m, 150.0);
  EXPECT_DOUBLE_EQ(e.damping_Ns_per_m, 0.0);
}

TEST(ConfigPaper, AsPrintedHasTheNegativeSignAndWarnsAboutTheRelay) {
  const SystemConfig c = loadConfig(kPaperAsPrinted);
  ASSERT_EQ(c.slave.axis.size(), 1U);
  EXPECT_DOUBLE_EQ(c.slave.axis[0].controller.sigma, -1.0);
  EXPECT_DOUBLE_EQ(c.slave.axis[0].controller.boundary_layer_eps, 0.01);
  ASSERT_EQ(c.warnings.size(), 1U);
  const std::string& w = c.warnings[0];
  EXPECT_HAS(w, "boundary_layer_eps");
  EXPECT_HAS(w, "relay");
  expectOneLineFromFile(w, kPaperAsPrinted);
}

TEST(ConfigPaper, TheLoadedConfigIsAcceptedByTheCore) {
  // The loader's validation must not let through anything the core rejects.
  for (const Overrides& o :
       {Overrides{}, Overrides{"axes=3", "master.plant.mass_kg=[1, 2, 3]"},
        Overrides{"master.observer.mode=improved", "slave.observer.e1_gate=true"},
        Overrides{"master.human={profile: chirp, amplitude_N: 5, start_frequency_rad_per_s: 1,"
                  " end_frequency_rad_per_s: 10, sweep_duration_s: 5}",
                  "slave.environment={type: free_space}"},
        Overrides{"link.delay_master_to_slave_s=0"}}) {
    SCOPED_TRACE(o.empty() ? std::string("paper.yaml") : o.back());
    const SystemConfig c = loadConfig(kPaper, o);
    teleop::control::Simulation sim(c.simulation());
    for (int i = 0; i < 5; ++i) (void)sim.step();
    EXPECT_EQ(sim.tick(), 5U);
  }
}

// --------------------------------------------------------------------------------------------
// Bad files
// --------------------------------------------------------------------------------------------

TEST(ConfigErrors, MissingFile) {
  const std::string path = "/nonexistent-teleop-dir/missing.yaml";
  const std::string msg = errorOf([&] { (void)loadConfig(path); });
  expectOneLineFromFile(msg, path);
  EXPECT_HAS(msg, "cannot open");
}

TEST(ConfigErrors, YamlSyntaxErrorNamesTheLine) {
  // An unterminated flow sequence on line 8 (timing.duration_s).
  const std::string text = replaced(paperText(), "  duration_s: 20.0", "  duration_s: [20.0, : }");
  const std::string msg = textError(text, "broken.yaml");
  expectOneLineFromFile(msg, "broken.yaml");
  EXPECT_HAS(msg, "YAML syntax error");
  // The line of the offending text, 1-based.
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.find("[20.0, : }"); ++i)
    if (text[i] == '\n') ++line;
  EXPECT_HAS(msg, "broken.yaml:" + std::to_string(line) + ":");
}

TEST(ConfigErrors, YamlSyntaxErrorOnAnotherLine) {
  // "a: b: c" is an illegal map value on line 4 (column 7).
  const std::string text = "axes: 1\ntiming:\n  control_period_s: 0.001\n  a: b: c\n";
  const std::string msg = textError(text, "colon.yaml");
  expectOneLineFromFile(msg, "colon.yaml");
  EXPECT_HAS(msg, "YAML syntax error");
  EXPECT_HAS(msg, "colon.yaml:4:");
}

TEST(ConfigErrors, UnknownTopLevelKey) {
  const std::string msg = textError(paperText() + "colour: red\n");
  expectKeyError(msg, "test.yaml", "colour", "unknown key");
  EXPECT_HASNT(msg, "--set");
}

TEST(ConfigErrors, UnknownNestedKeyNamesTheFullPath) {
  expectKeyError(textError(replaced(paperText(), "plant:       { mass_kg: 5.0,",
                                    "plant:       { colour: red, mass_kg: 5.0,")),
                 "test.yaml", "master.plant.colour", "unknown key");
  // The second plant block is the slave's.
  std::string text = paperText();
  const auto second = text.find("plant:       {", text.find("\nslave:"));
  ASSERT_NE(second, std::string::npos);
  text.insert(second + std::string("plant:       {").size(), " colour: red,");
  expectKeyError(textError(text), "test.yaml", "slave.plant.colour", "unknown key");

  expectKeyError(textError(replaced(paperText(), "    gain_Kg: 50.0\n",
                                    "    gain_Kg: 50.0\n    gian_Kg: 50.0\n")),
                 "test.yaml", "slave.controller.gian_Kg", "unknown key");
  expectKeyError(textError(replaced(paperText(), "    profile: sine\n",
                                    "    profile: sine\n    force_N: 3\n")),
                 "test.yaml", "master.human.force_N", "unknown key");
  expectKeyError(textError(replaced(paperText(), "  duration_s: 20.0\n",
                                    "  duration_s: 20.0\n  durration_s: 20.0\n")),
                 "test.yaml", "timing.durration_s", "unknown key");
  expectKeyError(textError(replaced(paperText(), "    type: spring_wall\n",
                                    "    type: spring_wall\n    wall_stiffness: 1\n")),
                 "test.yaml", "slave.environment.wall_stiffness", "unknown key");
}

TEST(ConfigErrors, MissingRequiredKey) {
  expectKeyError(
      textError(replaced(paperText(), "plant:       { mass_kg: 5.0, ", "plant:       { ")),
      "test.yaml", "master.plant.mass_kg", "missing required key");
  expectKeyError(textError(replaced(paperText(), "    gain_Kg: 50.0\n", "")), "test.yaml",
                 "slave.controller.gain_Kg", "missing required key");
  expectKeyError(textError(replaced(paperText(), "    boundary_layer_eps: 0.05", "    # none")),
                 "test.yaml", "slave.controller.boundary_layer_eps", "missing required key");
  expectKeyError(textError(replaced(paperText(), "axes: 1\n", "")), "test.yaml", "axes",
                 "missing required key");
  expectKeyError(textError(replaced(paperText(), "  control_period_s: 0.001", "")), "test.yaml",
                 "timing.control_period_s", "missing required key");
  expectKeyError(textError(replaced(paperText(), "    profile: sine\n", "")), "test.yaml",
                 "master.human.profile", "missing required key");
  expectKeyError(textError(replaced(paperText(), "    type: spring_wall\n", "")), "test.yaml",
                 "slave.environment.type", "missing required key");
  // A whole block, and a key given without a value (null counts as missing).
  std::string no_link = paperText();
  const auto link = no_link.find("link:");
  ASSERT_NE(link, std::string::npos);
  no_link.erase(link, no_link.find("\nmaster:") - link);
  expectKeyError(textError(no_link), "test.yaml", "link", "missing required key");
  expectKeyError(textError(replaced(paperText(), "  delay_slave_to_master_s: 0.25",
                                    "  delay_slave_to_master_s:")),
                 "test.yaml", "link.delay_slave_to_master_s", "missing required key");
}

TEST(ConfigErrors, WrongType) {
  expectSetError({"master.plant.mass_kg=heavy"}, "master.plant.mass_kg",
                 "expected a number, got 'heavy'");
  expectSetError({"slave.controller.gain_Kg={a: 1}"}, "slave.controller.gain_Kg",
                 "expected a number, got 'a map'");
  expectSetError({"timing.control_period_s=[0.001]"}, "timing.control_period_s",
                 "expected a number, got 'a list'");
  expectSetError({"master.observer.e1_gate=maybe"}, "master.observer.e1_gate",
                 "expected true or false, got 'maybe'");
  expectSetError({"slave.observer.e1_gate=[true]"}, "slave.observer.e1_gate",
                 "expected true or false");
  expectSetError({"axes=2.5"}, "axes", "expected an integer, got 2.5");
  expectSetError({"master.plant=5"}, "master.plant", "expected a map of keys");
  // The same through the text.
  expectKeyError(textError(replaced(paperText(), "lambda1_m_per_s: 10.0", "lambda1_m_per_s: ten")),
                 "test.yaml", "master.observer.lambda1_m_per_s", "expected a number, got 'ten'");
  // And a proper boolean is accepted.
  const SystemConfig c = loadConfig(kPaper, {"master.observer.e1_gate=true"});
  EXPECT_TRUE(c.master.axis[0].observer.e1_gate);
  EXPECT_FALSE(c.slave.axis[0].observer.e1_gate);
}

TEST(ConfigErrors, NanAndInfinityAreRejected) {
  expectKeyError(textError(replaced(paperText(), "gain_Kg: 50.0", "gain_Kg: .nan")), "test.yaml",
                 "slave.controller.gain_Kg", "must be finite");
  expectSetError({"master.plant.mass_kg=.nan"}, "master.plant.mass_kg", "must be finite");
  expectSetError({"master.impedance.damping_Ns_per_m=.inf"}, "master.impedance.damping_Ns_per_m",
                 "must be finite");
  // Values without a sign constraint must be finite too.
  expectSetError({"slave.environment.wall_position_m=-.inf"}, "slave.environment.wall_position_m",
                 "must be finite");
  expectSetError({"master.human.amplitude_N=.NaN"}, "master.human.amplitude_N", "must be finite");
  expectSetError({"master.observer.initial_position_m=.inf"}, "master.observer.initial_position_m",
                 "must be finite");
}

TEST(ConfigErrors, MassMustBePositive) {
  for (const char* key : {"master.plant.mass_kg", "master.impedance.mass_kg", "slave.plant.mass_kg",
                          "slave.impedance.mass_kg"}) {
    expectSetError({std::string(key) + "=0"}, key, "must be > 0, got 0");
    expectSetError({std::string(key) + "=-5"}, key, "must be > 0, got -5");
  }
}

TEST(ConfigErrors, DampingAndStiffnessMustBeNonNegative) {
  for (const char* key : {"master.plant.damping_Ns_per_m", "master.impedance.damping_Ns_per_m",
                          "slave.plant.damping_Ns_per_m", "slave.impedance.damping_Ns_per_m",
                          "slave.environment.damping_Ns_per_m"}) {
    expectSetError({std::string(key) + "=-1.5"}, key, "must be >= 0, got -1.5");
  }
  for (const char* key : {"master.plant.stiffness_N_per_m", "master.impedance.stiffness_N_per_m",
                          "slave.plant.stiffness_N_per_m", "slave.impedance.stiffness_N_per_m",
                          "slave.environment.stiffness_N_per_m"}) {
    expectSetError({std::string(key) + "=-2"}, key, "must be >= 0, got -2");
  }
  // Zero is allowed.
  const SystemConfig c = loadConfig(
      kPaper, {"master.plant.damping_Ns_per_m=0", "slave.impedance.stiffness_N_per_m=0"});
  EXPECT_DOUBLE_EQ(c.master_plant[0].plant.damping_Ns_per_m, 0.0);
  EXPECT_DOUBLE_EQ(c.slave.axis[0].controller.slave_desired.stiffness_N_per_m, 0.0);
}

TEST(ConfigErrors, GainsMustBePositive) {
  expectSetError({"slave.controller.gain_Kg=0"}, "slave.controller.gain_Kg", "must be > 0");
  expectSetError({"slave.controller.boundary_layer_eps=-0.1"},
                 "slave.controller.boundary_layer_eps", "must be > 0");
  expectSetError({"master.observer.lambda2_m_per_s2=0"}, "master.observer.lambda2_m_per_s2",
                 "must be > 0");
  expectSetError({"slave.observer.w1_rad_per_s=-628"}, "slave.observer.w1_rad_per_s",
                 "must be > 0");
  expectSetError({"timing.control_period_s=0"}, "timing.control_period_s", "must be > 0");
  expectSetError({"link.delay_master_to_slave_s=-0.25"}, "link.delay_master_to_slave_s",
                 "must be >= 0");
}

TEST(ConfigErrors, DelayMustBeAWholeNumberOfPeriods) {
  expectSetError({"link.delay_master_to_slave_s=0.2505"}, "link.delay_master_to_slave_s",
                 "must be a whole multiple of timing.control_period_s");
  expectSetError({"link.delay_slave_to_master_s=0.0015"}, "link.delay_slave_to_master_s",
                 "must be a whole multiple of timing.control_period_s");
  const std::string msg = setError({"link.delay_master_to_slave_s=0.2505"});
  EXPECT_HAS(msg, "0.2505");
}

TEST(ConfigErrors, SubStepsMustDivideThePeriod) {
  expectSetError({"timing.observer_substep_s=3e-5"}, "timing.observer_substep_s",
                 "must divide timing.control_period_s");
  expectSetError({"timing.plant_substep_s=3e-4"}, "timing.plant_substep_s",
                 "must divide timing.control_period_s");
  // Longer than the period.
  expectSetError({"timing.plant_substep_s=0.002"}, "timing.plant_substep_s",
                 "must divide timing.control_period_s");
  // A divisor that is fine: 4 us -> 250 sub-steps.
  const SystemConfig c = loadConfig(kPaper, {"timing.observer_substep_s=4e-6"});
  EXPECT_EQ(c.master.axis[0].observer.substeps_per_period, 250);
}

TEST(ConfigErrors, AxesOutOfRange) {
  static_assert(teleop::core::kMaxAxes == 6, "the test names the maximum");
  expectSetError({"axes=0"}, "axes", "must be between 1 and 6, got 0");
  expectSetError({"axes=7"}, "axes", "must be between 1 and 6, got 7");
  expectSetError({"axes=-1"}, "axes", "must be between 1 and 6, got -1");
  expectKeyError(textError(replaced(paperText(), "axes: 1", "axes: 7")), "test.yaml", "axes",
                 "must be between 1 and 6, got 7");
  // The maximum itself is fine (scalars apply to every axis).
  const SystemConfig c = loadConfig(kPaper, {"axes=6"});
  EXPECT_EQ(c.axes, 6);
  EXPECT_EQ(c.master.axis.size(), 6U);
  EXPECT_EQ(c.slave.axis.size(), 6U);
  EXPECT_EQ(c.human.size(), 6U);
  EXPECT_EQ(c.environment.size(), 6U);
}

TEST(ConfigErrors, PerAxisListOfTheWrongLength) {
  expectSetError({"axes=3", "master.plant.mass_kg=[5, 5]"}, "master.plant.mass_kg",
                 "expected a number or a list of 3 numbers (one per axis), got a list of 2");
  expectSetError({"slave.controller.gain_Kg=[50, 50]"}, "slave.controller.gain_Kg",
                 "list of 1 numbers (one per axis), got a list of 2");
  expectSetError({"axes=2", "master.human=[{profile: constant, force_N: 1}]"}, "master.human",
                 "expected a map or a list of 2 maps (one per axis), got a list of 1");
  // A bad element names its index.
  expectSetError({"axes=3", "slave.plant.mass_kg=[5, 5, -5]"}, "slave.plant.mass_kg[2]",
                 "must be > 0, got -5");
}

TEST(ConfigErrors, SigmaMustBePlusOrMinusOne) {
  expectSetError({"slave.controller.sigma=0.5"}, "slave.controller.sigma",
                 "must be +1 (passive, default) or -1 (the paper as printed), got 0.5");
  expectSetError({"slave.controller.sigma=0"}, "slave.controller.sigma", "got 0");
  // sigma is optional: +1 by default.
  const SystemConfig c =
      loadConfigFromString(replaced(paperText(), "    sigma: 1 ", "    # sigma: 1 "), "x.yaml");
  EXPECT_DOUBLE_EQ(c.slave.axis[0].controller.sigma, 1.0);
}

TEST(ConfigErrors, UnknownChoices) {
  expectSetError({"master.observer.mode=fancy"}, "master.observer.mode",
                 "expected one of paper, improved, got 'fancy'");
  expectSetError({"master.human.profile=wobble"}, "master.human.profile",
                 "expected one of constant, sine, step, chirp, table, hand, got 'wobble'");
  expectSetError({"slave.environment.type=jelly"}, "slave.environment.type",
                 "expected one of free_space, spring_wall, got 'jelly'");
  const SystemConfig c = loadConfig(kPaper, {"slave.observer.mode=improved"});
  EXPECT_EQ(c.master.axis[0].observer.mode, ObserverMode::kPaper);
  EXPECT_EQ(c.slave.axis[0].observer.mode, ObserverMode::kImproved);
}

TEST(ConfigErrors, EmptyFile) {
  for (const char* text : {"", "\n", "# only a comment\n", "~\n"}) {
    SCOPED_TRACE(std::string("text: '") + text + "'");
    const std::string msg = textError(text, "empty.yaml");
    expectOneLineFromFile(msg, "empty.yaml");
    EXPECT_HAS(msg, "empty");
  }
  // A document that is not a map.
  expectOneLineFromFile(textError("- 1\n- 2\n", "list.yaml"), "list.yaml");
  EXPECT_HAS(textError("- 1\n- 2\n", "list.yaml"), "expected a map");
}

TEST(ConfigErrors, EveryMessageIsOneLineStartingWithTheFile) {
  // A sweep over bad overrides and bad texts; each must throw ConfigError, one line, file first.
  const std::vector<Overrides> bad_overrides = {
      {"axes=0"},
      {"axes=abc"},
      {"timing.control_period_s=-1"},
      {"timing.observer_substep_s=3e-5"},
      {"link.delay_slave_to_master_s=0.2505"},
      {"master.plant.mass_kg=0"},
      {"master.plant.mass_kg=.nan"},
      {"master.plant.colour=red"},
      {"master.impedance={mass_kg: 1}"},
      {"master.observer.mode=x"},
      {"master.observer.e1_gate=2"},
      {"master.human={profile: table, file: does-not-exist.csv}"},
      {"master.human=[1, 2]"},
      {"master.human=7"},
      {"slave.controller.sigma=2"},
      {"slave.environment={type: spring_wall}"},
      {"slave.environment=[]"},
      {"slave=[]"},
      {"extra={a: 1}"},
  };
  for (const Overrides& o : bad_overrides) {
    SCOPED_TRACE("--set " + o.back());
    expectOneLineFromFile(setError(o), kPaper);
  }
  const std::vector<std::string> bad_texts = {
      "",
      "axes: 1\n",
      "axes: [1\n",
      "axes: 1\ntiming: 3\n",
      "just a scalar\n",
      replaced(paperText(), "mass_kg: 5.0", "mass_kg: {}"),
      replaced(paperText(), "  human:", "  human: []\n  ignored:"),
  };
  for (const std::string& t : bad_texts) {
    SCOPED_TRACE("text: " + t.substr(0, 40));
    expectOneLineFromFile(textError(t, "some/dir/file.yaml"), "some/dir/file.yaml");
  }
}

// --------------------------------------------------------------------------------------------
// --set overrides
// --------------------------------------------------------------------------------------------

TEST(ConfigOverrides, Number) {
  const SystemConfig c =
      loadConfig(kPaper, {"slave.controller.gain_Kg=80", "timing.duration_s=2.5"});
  EXPECT_DOUBLE_EQ(c.slave.axis[0].controller.gain_Kg, 80.0);
  EXPECT_EQ(c.durationTicks(), 2500U);
  // The later of two overrides of one key wins.
  const SystemConfig d =
      loadConfig(kPaper, {"slave.controller.gain_Kg=10", "slave.controller.gain_Kg=20"});
  EXPECT_DOUBLE_EQ(d.slave.axis[0].controller.gain_Kg, 20.0);
  // Overrides are applied before validation, so they can complete a file.
  const SystemConfig e = loadConfigFromString(replaced(paperText(), "    gain_Kg: 50.0\n", ""),
                                              "partial.yaml", {"slave.controller.gain_Kg=30"});
  EXPECT_DOUBLE_EQ(e.slave.axis[0].controller.gain_Kg, 30.0);
}

TEST(ConfigOverrides, NestedMapValue) {
  const SystemConfig c = loadConfig(kPaper, {"master.human={profile: constant, force_N: 20}"});
  ASSERT_EQ(c.human.size(), 1U);
  EXPECT_EQ(c.human[0].profile, HumanForce::Profile::kConstant);
  EXPECT_DOUBLE_EQ(c.human[0].offset_N, 20.0);
  const SystemConfig s =
      loadConfig(kPaper, {"master.human={profile: step, time_s: 1.5, before_N: 2, after_N: 8}"});
  EXPECT_EQ(s.human[0].profile, HumanForce::Profile::kStep);
  EXPECT_DOUBLE_EQ(s.human[0].step_time_s, 1.5);
  EXPECT_DOUBLE_EQ(s.human[0].before_N, 2.0);
  EXPECT_DOUBLE_EQ(s.human[0].after_N, 8.0);
  const SystemConfig f = loadConfig(kPaper, {"slave.environment={type: free_space}"});
  EXPECT_EQ(f.environment[0].kind, Environment::Kind::kFreeSpace);
}

TEST(ConfigOverrides, PerAxisListWithThreeAxes) {
  const SystemConfig c = loadConfig(kPaper, {"axes=3", "master.plant.mass_kg=[1, 2, 3]"});
  ASSERT_EQ(c.axes, 3);
  ASSERT_EQ(c.master.axis.size(), 3U);
  ASSERT_EQ(c.slave.axis.size(), 3U);
  ASSERT_EQ(c.master_plant.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE("axis " + std::to_string(i));
    const double m = static_cast<double>(i + 1);
    EXPECT_DOUBLE_EQ(c.master.axis[i].controller.plant.mass_kg, m);
    EXPECT_DOUBLE_EQ(c.master.axis[i].observer.mass_kg, m);
    EXPECT_DOUBLE_EQ(c.master_plant[i].plant.mass_kg, m);
    EXPECT_DOUBLE_EQ(c.slave.axis[i].controller.master_mass_kg, m);
    // The slave's own plant is unchanged.
    EXPECT_DOUBLE_EQ(c.slave.axis[i].controller.slave_plant.mass_kg, 5.0);
    EXPECT_DOUBLE_EQ(c.slave_plant[i].plant.mass_kg, 5.0);
  }
}

TEST(ConfigOverrides, TypoIsAnUnknownKeySetWithSet) {
  expectSetError({"master.plant.mas_kg=5"}, "master.plant.mas_kg", "unknown key (set with --set)");
  expectSetError({"axis=3"}, "axis", "unknown key (set with --set)");
  expectSetError({"slave.controler.gain_Kg=5"}, "slave.controler", "unknown key");
  // A bad value given with --set says so too.
  expectSetError({"slave.controller.gain_Kg=-1"}, "slave.controller.gain_Kg",
                 "must be > 0, got -1 (set with --set)");
}

TEST(ConfigOverrides, MalformedOverride) {
  for (const char* bad : {"slave.controller.gain_Kg", "=5", "gain_Kg 50"}) {
    SCOPED_TRACE(bad);
    const std::string msg = setError({bad});
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_HAS(msg, "--set");
    EXPECT_HAS(msg, "key.path=value");
    EXPECT_HAS(msg, std::string("'") + bad + "'");
  }
  const std::string empty_part = setError({"slave..gain_Kg=5"});
  EXPECT_HAS(empty_part, "--set");
  EXPECT_HAS(empty_part, "empty key");
  const std::string bad_value = setError({"master.plant.mass_kg=[1,"});
  EXPECT_HAS(bad_value, "--set master.plant.mass_kg");
  EXPECT_HAS(bad_value, "cannot parse value");
  EXPECT_EQ(bad_value.find('\n'), std::string::npos) << bad_value;
}

TEST(ConfigOverrides, CannotSetThroughAScalar) {
  const std::string msg = setError({"axes.x=1"});
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_HAS(msg, "--set axes.x");
  EXPECT_HAS(msg, "'axes' is not a map");
  const std::string deeper = setError({"master.plant.mass_kg.value=5"});
  EXPECT_HAS(deeper, "'mass_kg' is not a map");
}

// Every --set error, too, is one line that starts with the file the overrides apply to.
TEST(ConfigOverrides, MalformedOverrideMessagesStartWithTheFile) {
  for (const Overrides& o : {Overrides{"slave.controller.gain_Kg"}, Overrides{"axes.x=1"},
                             Overrides{"slave..gain_Kg=5"}, Overrides{"axes=[1,"}}) {
    SCOPED_TRACE("--set " + o.back());
    expectOneLineFromFile(setError(o), kPaper);
  }
}

// --------------------------------------------------------------------------------------------
// Multi-axis
// --------------------------------------------------------------------------------------------

TEST(ConfigMultiAxis, PerAxisListsGiveDifferentValuesPerAxis) {
  std::string t = replaced(paperText(), "axes: 1", "axes: 3");
  t = replaced(t, "plant:       { mass_kg: 5.0,", "plant:       { mass_kg: [1.0, 2.0, 3.0],");
  t = replaced(t, "    initial_position_m: 0.1 ", "    initial_position_m: [0.1, 0.2, 0.3] ");
  t = replaced(t, "    gain_Kg: 50.0", "    gain_Kg: [60.0, 70.0, 80.0]");
  t = replaced(t, "    boundary_layer_eps: 0.05", "    boundary_layer_eps: [0.05, 0.06, 0.07]");
  t = replaced(t, "    sigma: 1 ", "    sigma: [1, -1, 1] ");
  t = replaced(t, "    wall_position_m: 0.1", "    wall_position_m: [0.1, 0.2, 0.3]");
  // The slave's blocks come after "slave:".
  const auto slave_at = t.find("\nslave:");
  ASSERT_NE(slave_at, std::string::npos);
  t = t.substr(0, slave_at) +
      replaced(replaced(t.substr(slave_at), "impedance:   { mass_kg: 5.0, damping_Ns_per_m: 50.0,",
                        "impedance:   { mass_kg: 5.0, damping_Ns_per_m: [40.0, 50.0, 60.0],"),
               "    lambda1_m_per_s: 10.0", "    lambda1_m_per_s: [11.0, 12.0, 13.0]");

  const SystemConfig c = loadConfigFromString(t, "three.yaml");
  ASSERT_EQ(c.axes, 3);
  ASSERT_EQ(c.master.axes, 3);
  ASSERT_EQ(c.slave.axes, 3);
  ASSERT_EQ(c.master.axis.size(), 3U);
  ASSERT_EQ(c.slave.axis.size(), 3U);
  ASSERT_EQ(c.environment.size(), 3U);
  EXPECT_TRUE(c.warnings.empty()) << c.warnings.front();
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE("axis " + std::to_string(i));
    const double k = static_cast<double>(i);
    // master.plant.mass_kg (the master's plant): master controller, observer, slave's m_m.
    EXPECT_DOUBLE_EQ(c.master.axis[i].controller.plant.mass_kg, 1.0 + k);
    EXPECT_DOUBLE_EQ(c.master.axis[i].observer.mass_kg, 1.0 + k);
    EXPECT_DOUBLE_EQ(c.slave.axis[i].controller.master_mass_kg, 1.0 + k);
    // The slave's plant line has the same text; only the master's (the first) was changed.
    EXPECT_DOUBLE_EQ(c.slave.axis[i].controller.slave_plant.mass_kg, 5.0);
    EXPECT_DOUBLE_EQ(c.master.axis[i].observer.initial_position_m, 0.1 * (1.0 + k));
    EXPECT_DOUBLE_EQ(c.slave.axis[i].observer.initial_position_m, 0.1);
    EXPECT_DOUBLE_EQ(c.slave.axis[i].controller.gain_Kg, 60.0 + 10.0 * k);
    EXPECT_DOUBLE_EQ(c.slave.axis[i].controller.boundary_layer_eps, 0.05 + 0.01 * k);
    EXPECT_DOUBLE_EQ(c.slave.axis[i].controller.sigma, i == 1 ? -1.0 : 1.0);
    EXPECT_DOUBLE_EQ(c.slave.axis[i].controller.slave_desired.damping_Ns_per_m, 40.0 + 10.0 * k);
    EXPECT_DOUBLE_EQ(c.slave.axis[i].observer.lambda1_m_per_s, 11.0 + k);
    EXPECT_DOUBLE_EQ(c.master.axis[i].observer.lambda1_m_per_s, 10.0);
    EXPECT_DOUBLE_EQ(c.environment[i].wall_position_m, 0.1 * (1.0 + k));
    // Scalars apply to every axis.
    EXPECT_DOUBLE_EQ(c.master.axis[i].controller.desired.stiffness_N_per_m, 125.0);
    EXPECT_DOUBLE_EQ(c.slave.axis[i].controller.master_desired.damping_Ns_per_m, 50.0);
    EXPECT_EQ(c.human[i].profile, HumanForce::Profile::kSine);
    EXPECT_DOUBLE_EQ(c.human[i].amplitude_N, 20.0);
  }
}

TEST(ConfigMultiAxis, HumanAsAListOfMapsGivesPerAxisProfiles) {
  const SystemConfig c =
      loadConfig(kPaper, {"axes=3",
                          "master.human=[{profile: constant, force_N: 1},"
                          " {profile: sine, amplitude_N: 2, frequency_rad_per_s: 3},"
                          " {profile: step, time_s: 4, after_N: 5}]"});
  ASSERT_EQ(c.human.size(), 3U);
  EXPECT_EQ(c.human[0].profile, HumanForce::Profile::kConstant);
  EXPECT_DOUBLE_EQ(c.human[0].offset_N, 1.0);
  EXPECT_EQ(c.human[1].profile, HumanForce::Profile::kSine);
  EXPECT_DOUBLE_EQ(c.human[1].amplitude_N, 2.0);
  EXPECT_DOUBLE_EQ(c.human[1].frequency_rad_per_s, 3.0);
  EXPECT_DOUBLE_EQ(c.human[1].phase_rad, 0.0);
  EXPECT_EQ(c.human[2].profile, HumanForce::Profile::kStep);
  EXPECT_DOUBLE_EQ(c.human[2].step_time_s, 4.0);
  EXPECT_DOUBLE_EQ(c.human[2].after_N, 5.0);
  EXPECT_DOUBLE_EQ(c.human[2].before_N, 0.0);

  // An error in one of them names its index.
  expectSetError({"axes=3",
                  "master.human=[{profile: constant, force_N: 1}, {profile: wobble},"
                  " {profile: constant, force_N: 1}]"},
                 "master.human[1].profile", "got 'wobble'");
  expectSetError({"axes=2",
                  "master.human=[{profile: constant, force_N: 1},"
                  " {profile: constant, force_N: 2, force: 1}]"},
                 "master.human[1].force", "unknown key");
  expectSetError({"axes=2",
                  "master.human=[{profile: constant, force_N: 1},"
                  " {profile: constant, force: 1}]"},
                 "master.human[1].force_N", "missing required key");
  // Environments likewise.
  const SystemConfig e =
      loadConfig(kPaper, {"axes=2",
                          "slave.environment=[{type: free_space},"
                          " {type: spring_wall, wall_position_m: 0.3, stiffness_N_per_m: 99}]"});
  EXPECT_EQ(e.environment[0].kind, Environment::Kind::kFreeSpace);
  EXPECT_EQ(e.environment[1].kind, Environment::Kind::kSpringWall);
  EXPECT_DOUBLE_EQ(e.environment[1].wall_position_m, 0.3);
  EXPECT_DOUBLE_EQ(e.environment[1].stiffness_N_per_m, 99.0);
}

// --------------------------------------------------------------------------------------------
// Human force tables
// --------------------------------------------------------------------------------------------

class ConfigForceTable : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ =
        fs::temp_directory_path() / ("teleop_test_config_" + std::string(info->name()) + "_" +
                                     std::to_string(std::hash<std::string>{}(TELEOP_BINARY_DIR)));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  void write(const std::string& name, const std::string& content) const {
    std::ofstream out(dir_ / name, std::ios::binary);
    out << content;
  }

  static std::string tableYaml(const std::string& file) {
    return withHuman("  human:\n    profile: table\n    file: " + file);
  }

  SystemConfig load(const std::string& file) const {
    return loadConfigFromString(tableYaml(file), "table.yaml", {}, dir_.string());
  }

  std::string loadError(const std::string& file) const {
    return textError(tableYaml(file), "table.yaml", {}, dir_.string());
  }

  fs::path dir_;
};

TEST_F(ConfigForceTable, LoadsTheRows) {
  write("forces.csv", "t,F\n0,0\n1,10\n2.5,-5\n");
  const SystemConfig c = load("forces.csv");
  ASSERT_EQ(c.human.size(), 1U);
  const HumanForce::Config& h = c.human[0];
  EXPECT_EQ(h.profile, HumanForce::Profile::kTable);
  EXPECT_EQ(h.table_time_s, (std::vector<double>{0.0, 1.0, 2.5}));
  EXPECT_EQ(h.table_force_N, (std::vector<double>{0.0, 10.0, -5.0}));
  const HumanForce f(h);
  EXPECT_DOUBLE_EQ(f.force_N(0.5), 5.0);
  EXPECT_DOUBLE_EQ(f.force_N(1.75), 2.5);
  // And the core accepts it.
  teleop::control::Simulation sim(c.simulation());
  (void)sim.step();
}

TEST_F(ConfigForceTable, HeaderCommentsBlankLinesAndAbsolutePaths) {
  write("f.csv", "time_s,force_N\n# a comment\n\n0.0,1.5\n0.5,2.5\n");
  const SystemConfig c = loadConfigFromString(tableYaml((dir_ / "f.csv").string()), "abs.yaml");
  EXPECT_EQ(c.human[0].table_time_s, (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(c.human[0].table_force_N, (std::vector<double>{1.5, 2.5}));
  // No header at all is fine too, and CRLF line ends.
  write("crlf.csv", "0,1\r\n1,2\r\n");
  const SystemConfig d = load("crlf.csv");
  EXPECT_EQ(d.human[0].table_force_N, (std::vector<double>{1.0, 2.0}));
}

TEST_F(ConfigForceTable, RelativeToTheConfigFileWithLoadConfig) {
  write("forces.csv", "t,F\n0,3\n1,4\n");
  const std::string yaml = (dir_ / "run.yaml").string();
  write("run.yaml", tableYaml("forces.csv"));
  const SystemConfig c = loadConfig(yaml);
  EXPECT_EQ(c.human[0].table_force_N, (std::vector<double>{3.0, 4.0}));
}

TEST_F(ConfigForceTable, MissingTable) {
  const std::string msg = loadError("nope.csv");
  expectKeyError(msg, "table.yaml", "master.human.file", "cannot open force table");
  EXPECT_HAS(msg, "nope.csv");
}

TEST_F(ConfigForceTable, NonIncreasingTime) {
  write("dup.csv", "t,F\n0,0\n1,1\n1,2\n");
  const std::string msg = loadError("dup.csv");
  expectKeyError(msg, "table.yaml", "master.human.file", "strictly increasing");
  EXPECT_HAS(msg, "dup.csv' line 4");
  write("back.csv", "t,F\n0,0\n2,1\n1,2\n");
  EXPECT_HAS(loadError("back.csv"), "back.csv' line 4: times must be strictly increasing");
}

TEST_F(ConfigForceTable, NonNumericLine) {
  write("bad.csv", "t,F\n0,0\nabc,1\n2,2\n");
  const std::string msg = loadError("bad.csv");
  expectKeyError(msg, "table.yaml", "master.human.file", "bad.csv' line 3");
  EXPECT_HAS(msg, "expected 'time_s,force_N'");
  write("nocomma.csv", "t,F\n0,0\n1 1\n");
  EXPECT_HAS(loadError("nocomma.csv"), "nocomma.csv' line 3");
  write("trail.csv", "t,F\n0,0\n1,1x\n");
  EXPECT_HAS(loadError("trail.csv"), "trail.csv' line 3");
  write("nan.csv", "t,F\n0,0\n1,nan\n");
  EXPECT_HAS(loadError("nan.csv"), "nan.csv' line 3: non-finite value");
  write("empty.csv", "t,F\n");
  EXPECT_HAS(loadError("empty.csv"), "has no rows");
  // A non-scalar file name.
  expectKeyError(textError(withHuman("  human:\n    profile: table\n    file: [a, b]")),
                 "test.yaml", "master.human.file", "expected a file name");
}

// CRLF line ends (a table saved on Windows) read like LF ones, blank lines included.
TEST_F(ConfigForceTable, CrlfBlankLineIsSkippedLikeAnLfBlankLine) {
  write("lf.csv", "t,F\n0,1\n\n1,2\n");
  EXPECT_EQ(load("lf.csv").human[0].table_force_N, (std::vector<double>{1.0, 2.0}));
  write("crlf.csv", "t,F\r\n0,1\r\n\r\n1,2\r\n");
  EXPECT_EQ(load("crlf.csv").human[0].table_force_N, (std::vector<double>{1.0, 2.0}));
}

// --------------------------------------------------------------------------------------------
// Warnings and ticks
// --------------------------------------------------------------------------------------------

TEST(ConfigWarnings, BoundaryLayerAtOrBelowTheRelayThreshold) {
  // Kg*Ts/2 = 50 * 0.001 / 2 = 0.025.
  for (const char* eps : {"0.01", "0.02", "0.025"}) {
    SCOPED_TRACE(std::string("eps = ") + eps);
    const SystemConfig c =
        loadConfig(kPaper, {std::string("slave.controller.boundary_layer_eps=") + eps});
    ASSERT_EQ(c.warnings.size(), 1U);
    EXPECT_HAS(c.warnings[0], "slave.controller.boundary_layer_eps = ");
    EXPECT_HAS(c.warnings[0], "relay");
    EXPECT_HAS(c.warnings[0], "0.025");
    expectOneLineFromFile(c.warnings[0], kPaper);
  }
  for (const char* eps : {"0.0251", "0.03", "1"}) {
    SCOPED_TRACE(std::string("eps = ") + eps);
    const SystemConfig c =
        loadConfig(kPaper, {std::string("slave.controller.boundary_layer_eps=") + eps});
    EXPECT_TRUE(c.warnings.empty()) << c.warnings.front();
  }
  // A larger gain moves the threshold: 100 * 0.001 / 2 = 0.05 >= the file's eps.
  EXPECT_EQ(loadConfig(kPaper, {"slave.controller.gain_Kg=100"}).warnings.size(), 1U);
  EXPECT_TRUE(loadConfig(kPaper, {"slave.controller.gain_Kg=99"}).warnings.empty());
}

TEST(ConfigWarnings, BoundaryLayerPerAxis) {
  // Thresholds 0.025, 0.005, 0.05 against eps 0.02 on every axis: axes 0 and 2 warn.
  const SystemConfig c = loadConfig(kPaper, {"axes=3", "slave.controller.gain_Kg=[50, 10, 100]",
                                             "slave.controller.boundary_layer_eps=0.02"});
  ASSERT_EQ(c.warnings.size(), 2U);
  EXPECT_HAS(c.warnings[0], "slave.controller.boundary_layer_eps[0] = ");
  EXPECT_HAS(c.warnings[1], "slave.controller.boundary_layer_eps[2] = ");
}

TEST(ConfigWarnings, ZeroDelayIsOnePeriod) {
  const SystemConfig c = loadConfig(kPaper, {"link.delay_master_to_slave_s=0"});
  ASSERT_EQ(c.warnings.size(), 1U);
  EXPECT_HAS(c.warnings[0], "link.delay_master_to_slave_s");
  EXPECT_HAS(c.warnings[0], "one control period");
  EXPECT_HAS(c.warnings[0], "one period");
  expectOneLineFromFile(c.warnings[0], kPaper);
  EXPECT_EQ(c.delayMasterToSlaveTicks(), 1U);
  EXPECT_EQ(c.delaySlaveToMasterTicks(), 250U);
  EXPECT_EQ(c.simulation().delay_master_to_slave_ticks, 1U);

  const SystemConfig both =
      loadConfig(kPaper, {"link.delay_master_to_slave_s=0", "link.delay_slave_to_master_s=0"});
  ASSERT_EQ(both.warnings.size(), 2U);
  EXPECT_HAS(both.warnings[1], "link.delay_slave_to_master_s");
  EXPECT_EQ(both.delaySlaveToMasterTicks(), 1U);
  // One period exactly is not a warning.
  const SystemConfig one = loadConfig(kPaper, {"link.delay_master_to_slave_s=0.001"});
  EXPECT_TRUE(one.warnings.empty()) << one.warnings.front();
  EXPECT_EQ(one.delayMasterToSlaveTicks(), 1U);
}

TEST(ConfigTicks, DelaysBecomeTicksInTheSimulation) {
  const SystemConfig c =
      loadConfig(kPaper, {"link.delay_master_to_slave_s=0.1", "link.delay_slave_to_master_s=0.3"});
  const teleop::core::SimulationConfig s = c.simulation();
  EXPECT_EQ(s.delay_master_to_slave_ticks, 100U);
  EXPECT_EQ(s.delay_slave_to_master_ticks, 300U);
  EXPECT_EQ(s.ticks, 20000U);
  EXPECT_EQ(s.master.axes, 1);
  EXPECT_EQ(s.slave.axis.size(), 1U);
  EXPECT_EQ(s.human.size(), 1U);
  EXPECT_EQ(s.environment.size(), 1U);
  EXPECT_EQ(s.master_plant.size(), 1U);
  EXPECT_EQ(s.slave_plant.size(), 1U);
  // The paper's 0.25 s each way, and another period: 2 ms period, 0.1 s -> 50 ticks.
  EXPECT_EQ(loadConfig(kPaper).simulation().delay_master_to_slave_ticks, 250U);
  const SystemConfig p =
      loadConfig(kPaper, {"timing.control_period_s=0.002", "link.delay_master_to_slave_s=0.1"});
  EXPECT_EQ(p.simulation().delay_master_to_slave_ticks, 50U);
  EXPECT_EQ(p.simulation().delay_slave_to_master_ticks, 125U);
  EXPECT_EQ(p.simulation().ticks, 10000U);
  EXPECT_EQ(p.master.axis[0].observer.substeps_per_period, 200);
  EXPECT_EQ(p.master_plant[0].substeps_per_period, 20);
}

// --------------------------------------------------------------------------------------------
// Inputs that once slipped through the loader (regression tests)
// --------------------------------------------------------------------------------------------

// A key given twice in one map: yaml-cpp keeps both pairs and a lookup finds the first, so a
// second value would be ignored without a word. The loader rejects duplicates.
TEST(ConfigRegression, DuplicateKeyIsRejected) {
  expectKeyError(textError(replaced(paperText(), "    gain_Kg: 50.0\n",
                                    "    gain_Kg: 50.0\n    gain_Kg: 80.0\n")),
                 "test.yaml", "slave.controller.gain_Kg", "");
}

// A map key that is not a scalar ("[1, 2]: 3") must name the map it is in.
TEST(ConfigRegression, NonScalarKeyNamesItsMap) {
  const std::string msg = textError(replaced(paperText(), "plant:       { mass_kg: 5.0,",
                                             "plant:       { [1, 2]: 3, mass_kg: 5.0,"));
  expectOneLineFromFile(msg, "test.yaml");
  EXPECT_HAS(msg, "master.plant");
}

// A delay of 2^32 periods would wrap the 32-bit tick count to 0: delays are bounded.
TEST(ConfigRegression, DelayTooLongForTheTickCounterIsRejected) {
  expectSetError({"link.delay_master_to_slave_s=4294967.296"}, "link.delay_master_to_slave_s", "");
  expectSetError({"link.delay_slave_to_master_s=5000000"}, "link.delay_slave_to_master_s", "");
}

// A duration below one period would give a zero-tick run, and 1e300 s would overflow llround.
TEST(ConfigRegression, DurationGivingNoTicksOrTooManyIsRejected) {
  expectSetError({"timing.duration_s=0.0004"}, "timing.duration_s", "");
  expectSetError({"timing.duration_s=1e300"}, "timing.duration_s", "");
}

// --------------------------------------------------------------------------------------------
// Safety (docs/safety.md): side-level command limits and the device-error time.

TEST(ConfigSafety, ShippedLimitsAndHalfASecond) {
  const SystemConfig c = loadConfig(kPaper);
  EXPECT_EQ(c.master.command_limit_N, std::vector<double>{100.0});
  EXPECT_EQ(c.slave.command_limit_N, std::vector<double>{500.0});
  EXPECT_DOUBLE_EQ(c.safety_device_error_s, 0.5);
  EXPECT_DOUBLE_EQ(c.safety_watchdog_s, 0.05);
}

// Without the key a side is limited to 100 N per axis: there is no unlimited default (one forged
// in-range sample could otherwise command up to the wire's 1e6 N bound).
TEST(ConfigSafety, AbsentCommandLimitsDefaultToAFiniteHundredNewtons) {
  std::string text = replaced(paperText(), "  command_limit_N: 100.0", "  #");
  text = replaced(text, "  command_limit_N: 500.0", "  #");
  const SystemConfig c = loadConfigFromString(text, "test.yaml", {"axes=2"});
  EXPECT_EQ(c.master.command_limit_N, (std::vector<double>{100.0, 100.0}));
  EXPECT_EQ(c.slave.command_limit_N, (std::vector<double>{100.0, 100.0}));
  EXPECT_EQ(c.simulation().master.command_limit_N, c.master.command_limit_N);
}

TEST(ConfigSafety, CommandLimitsAreScalarOrPerAxis) {
  const SystemConfig c =
      loadConfig(kPaper, {"axes=3", "master.command_limit_N=40",
                          "slave.command_limit_N=[10, 20, 30]", "safety={device_error_s: 0.25}"});
  EXPECT_EQ(c.master.command_limit_N, (std::vector<double>{40.0, 40.0, 40.0}));
  EXPECT_EQ(c.slave.command_limit_N, (std::vector<double>{10.0, 20.0, 30.0}));
  EXPECT_DOUBLE_EQ(c.safety_device_error_s, 0.25);
  // The in-process run gets them too (teleop_sim and lock-step stay equal).
  EXPECT_EQ(c.simulation().slave.command_limit_N, c.slave.command_limit_N);
}

TEST(ConfigSafety, BadValuesNameTheirKey) {
  expectSetError({"slave.command_limit_N=-1"}, "slave.command_limit_N", "must be >= 0, got -1");
  // 0 meant unlimited before; now it is refused, as is an implausible limit.
  expectSetError({"slave.command_limit_N=0"}, "slave.command_limit_N",
                 "must be in (0, 10000] N per axis (there is no unlimited), got 0");
  expectSetError({"axes=2", "master.command_limit_N=[50, 2e4]"}, "master.command_limit_N",
                 "must be in (0, 10000] N per axis (there is no unlimited), got 20000");
  expectSetError({"master.command_limit_N=.inf"}, "master.command_limit_N", "must be finite");
  expectSetError({"axes=2", "master.command_limit_N=[10, 10, 10]"}, "master.command_limit_N",
                 "expected a number or a list of 2 numbers (one per axis), got a list of 3");
  expectSetError({"master.command_limit_N=lots"}, "master.command_limit_N",
                 "expected a number, got 'lots'");
  expectSetError({"safety={device_error_s: 0.0001}"}, "safety.device_error_s",
                 "must be at least one control period");
  expectSetError({"safety={device_error_s: 0}"}, "safety.device_error_s", "must be > 0");
}

}  // namespace

// --------------------------------------------------------------------------------------------
// driver: mujoco (docs/manipulators.md "The MuJoCo device")
// --------------------------------------------------------------------------------------------
#if TELEOP_HAVE_MUJOCO
TEST(ConfigMujoco, TheShippedConfigsLoadWithTheirDevices) {
  const SystemConfig c = loadConfig(TELEOP_SOURCE_DIR "/config/mujoco_paper.yaml");
  using D = teleop::config::DeviceConfig;
  EXPECT_EQ(c.master_device.driver, D::Driver::kMujoco);
  EXPECT_EQ(c.slave_device.driver, D::Driver::kMujoco);
  EXPECT_EQ(c.slave_device.model, TELEOP_SOURCE_DIR "/config/mujoco/slide1_wall.xml");  // by YAML
  ASSERT_EQ(c.slave_device.compliant.size(), 1U);
  EXPECT_EQ(c.slave_device.compliant[0].geom, "wall");
  EXPECT_EQ(c.slave_device.compliant[0].stiffness_N_per_m, 150.0);
  EXPECT_EQ(c.master_device.op, D::Operator::kJoint);
  EXPECT_EQ(c.environment[0].kind, teleop::core::Environment::Kind::kFreeSpace);  // the model's
  const SystemConfig a = loadConfig(TELEOP_SOURCE_DIR "/config/arm2.yaml");
  EXPECT_EQ(a.master_device.op, D::Operator::kHand);
  EXPECT_EQ(a.master_device.hand_offset_m[2], -0.04);
  EXPECT_FALSE(a.slave_device.compensate_bias);  // the rigid_body controllers cancel gravity
  EXPECT_EQ(a.slave_device.end_effector, "tip");
  EXPECT_TRUE(static_cast<bool>(a.master.make_dynamics));  // dynamics: rigid_body, both sides
  EXPECT_TRUE(static_cast<bool>(a.slave.make_dynamics));
  EXPECT_FALSE(
      static_cast<bool>(loadConfig(TELEOP_SOURCE_DIR "/config/paper.yaml").master.make_dynamics));
}

TEST(ConfigMujoco, TheHandCanTurnTheHandle) {
  const std::string arm2 = TELEOP_SOURCE_DIR "/config/arm2.yaml";
  const SystemConfig c = loadConfig(
      arm2, {"master.device.operator.turn={stiffness_Nm_per_rad: 0.5, damping_Nms_per_rad: 0.01, "
             "axis: [0, 0, 2], amplitude_rad: 0.3, frequency_rad_per_s: 1.5}"});
  EXPECT_EQ(c.master_device.hand_turn_stiffness_Nm_per_rad, 0.5);
  EXPECT_EQ(c.master_device.hand_turn_axis[2], 2.0);  // the device normalises it
  EXPECT_EQ(c.master_device.hand_turn_amplitude_rad, 0.3);
  EXPECT_EQ(loadConfig(arm2).master_device.hand_turn_stiffness_Nm_per_rad, 0.0);  // none
  expectKeyError(errorOf([&] {
                   (void)loadConfig(arm2, {"master.device.operator.turn={stiffness_Nm_per_rad: "
                                           "0.5, axis: [0, 0, 0]}"});
                 }),
                 arm2, "master.device.operator.turn.axis", "must be a non-zero vector");
  expectKeyError(
      errorOf([&] { (void)loadConfig(arm2, {"master.device.operator.turn={axis: [0, 0, 1]}"}); }),
      arm2, "master.device.operator.turn.stiffness_Nm_per_rad", "missing required key");
}

TEST(ConfigMujoco, TheContactLawIsRefusedOnTheRigidBodyPath) {
  // The joint-space law has no contact law yet (docs/stiff_contact.md "Limits"): said at load,
  // not silently run as eq. (21). The passivity layer is there on both paths.
  const std::string arm2 = TELEOP_SOURCE_DIR "/config/arm2.yaml";
  for (const char* scheme : {"scheme=contact", "scheme=wave", "scheme=wave_contact"}) {
    expectKeyError(errorOf([&] { (void)loadConfig(arm2, {scheme}); }), arm2, "scheme",
                   "not yet available with slave.dynamics");
  }
  EXPECT_TRUE(loadConfig(arm2, {"scheme=passivity"}).slave.passivity.controller);
}

TEST(ConfigMujoco, TheTaskSpaceSectionLoadsIntoBothSides) {
  const std::string file = TELEOP_SOURCE_DIR "/config/desk_to_arm6.yaml";
  const SystemConfig c = loadConfig(file);
  ASSERT_TRUE(static_cast<bool>(c.master.task_space.make_kinematics));
  ASSERT_TRUE(static_cast<bool>(c.slave.task_space.make_kinematics));
  EXPECT_EQ(c.master.task_space.make_kinematics()->dof(), 6);
  EXPECT_EQ(c.master.task_space.renderer.actuated, 0b000111u);
  EXPECT_EQ(c.master.task_space.renderer.workspace_max_m.x(), 0.26);
  EXPECT_EQ(c.master.task_space.renderer.workspace_stiffness_N_per_m, 300.0);
  EXPECT_EQ(c.slave.task_space.mapping.position_scale, 2.0);
  EXPECT_EQ(c.master.task_space.position_scale, 2.0);  // the master sends the scale
  EXPECT_EQ(c.slave.task_space.mapping.force_scale, 0.1);
  EXPECT_EQ(c.slave.task_space.mapping.orientation,
            teleop::core::TaskSpaceMapping::OrientationMode::kRelative);
  EXPECT_EQ(c.slave.task_space.mapping.workspace_max_m.y(), 0.03);
  EXPECT_TRUE(c.slave.task_space.law.contact.enabled);  // scheme: contact
  EXPECT_EQ(c.slave.task_space.law.contact.damping_Ns_per_m, 600.0);
  EXPECT_FALSE(loadConfig(file, {"scheme=paper"}).slave.task_space.law.contact.enabled);
  EXPECT_EQ(c.slave.task_space.law.mass(3), 0.02);
  EXPECT_EQ(c.slave.task_space.law.task_rows, teleop::core::DampedLeastSquares::kFull);
  EXPECT_EQ(loadConfig(file, {"task_space.slave.rows=[x, z]"}).slave.task_space.law.task_rows,
            teleop::core::DampedLeastSquares::kX | teleop::core::DampedLeastSquares::kZ);
  EXPECT_EQ(c.master_device.hand_clutch_s.size(), 1u);
  // [] clears the scripted clutch (the clutch is then the operator's commands alone).
  EXPECT_TRUE(
      loadConfig(file, {"master.device.operator.clutch_s=[]"}).master_device.hand_clutch_s.empty());
  EXPECT_EQ(c.master_device.hand_path.size(), 13u);
  // A 90 degree registration about z, given as (w, x, y, z).
  const SystemConfig r = loadConfig(
      file, {"task_space.mapping.registration={rotation_wxyz: [1, 0, 0, 1], offset_m: [0, 0, 1]}"});
  EXPECT_NEAR(r.slave.task_space.mapping.registration_rotation.w(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(r.slave.task_space.mapping.registration_rotation.z(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(r.slave.task_space.mapping.registration_offset_m.z(), 1.0);
}

TEST(ConfigMujoco, BadTaskSpaceKeysAreOneLineErrorsNamingTheKey) {
  const std::string file = TELEOP_SOURCE_DIR "/config/desk_to_arm6.yaml";
  auto expect = [&](const Overrides& o, const std::string& key, const std::string& problem) {
    SCOPED_TRACE("--set " + o.back());
    expectKeyError(errorOf([&] { (void)loadConfig(file, o); }), file, key, problem);
  };
  expect({"task_space.slave.site=nope"}, "task_space.slave.site", "nope");
  expect({"task_space.master.actuated_joints=[0, 6]"}, "task_space.master.actuated_joints",
         "distinct joint indices in [0, 5]");
  expect({"task_space.master.actuated_joints=[1, 1]"}, "task_space.master.actuated_joints",
         "distinct joint indices");
  expect({"task_space.slave.rows=[x, w]"}, "task_space.slave.rows", "got 'w'");
  expect({"task_space.slave.rows=[]"}, "task_space.slave.rows", "one to six");
  expect({"task_space.slave.mass=[1, 1, 1]"}, "task_space.slave.mass", "a list of 6 numbers");
  expect({"task_space.slave.mass=[1, 1, 1, 1, 1, 0]"}, "task_space.slave.mass", "> 0");
  expect({"task_space.master.damping_Ns_per_m=[1, .nan, 1]"}, "task_space.master.damping_Ns_per_m",
         "finite");
  expect({"task_space.master.workspace.max_m=[0.0, 0.08, 0.05]"},
         "task_space.master.workspace.max_m", "must exceed min_m");
  expect({"task_space.mapping.workspace.max_m=[0.7, -0.05, 0.1]"},
         "task_space.mapping.workspace.max_m", "must exceed min_m");
  expect({"task_space.mapping.registration.rotation_wxyz=[0, 0, 0, 0]"},
         "task_space.mapping.registration.rotation_wxyz", "non-zero quaternion");
  expect({"task_space.mapping.position_scale=0"}, "task_space.mapping.position_scale", "> 0");
  expect({"task_space.mapping.orientation=sideways"}, "task_space.mapping.orientation",
         "expected one of");
  expect({"task_space.slave.contact.force_on_N=0.1"}, "task_space.slave.contact.force_on_N",
         "must be > force_off_N");
  expect({"task_space.mapping.spin=1"}, "task_space.mapping.spin", "unknown key");
  expect({"scheme=wave"}, "scheme", "scheme paper or contact");
  expect({"slave.dynamics={model: linear}"}, "task_space.master",
         "needs dynamics: {model: rigid_body} on both sides");
  expect({"master.device.operator.clutch_s=[[2, 1]]"}, "master.device.operator.clutch_s",
         "from_s < to_s");
  expect({"master.device.operator.path=[[1, 0, 0, 0], [1, 0, 0, 0.1]]"},
         "master.device.operator.path", "strictly increasing");
  expect({"master.device.operator.path=[[1, 0, 0]]"}, "master.device.operator.path",
         "[t_s, x_m, y_m, z_m]");
  expect({"master.device.operator.path=[]"}, "master.device.operator.path", "[t_s, x_m, y_m, z_m]");
}

TEST(ConfigMujoco, DynamicsKeysAreCheckedAtLoad) {
  // dynamics: rigid_body loads its MJCF once at start: a missing file, a model with another
  // joint count, a linear model with rigid_body keys and bad friction are one-line errors
  // naming the key.
  auto expect = [&](const Overrides& o, const std::string& key, const std::string& problem) {
    SCOPED_TRACE("--set " + o.back());
    expectKeyError(setError(o), kPaper, key, problem);
  };
  expect({"master.dynamics={model: rigid_body}"}, "master.dynamics.mjcf", "missing required key");
  expect({"master.dynamics={model: rigid_body, mjcf: mujoco/nope.xml}"}, "master.dynamics.mjcf",
         "cannot load");
  expect({"slave.dynamics={model: rigid_body, mjcf: mujoco/arm2.xml}"}, "slave.dynamics.mjcf",
         "the model has 2 joints, axes is 1");
  expect({"master.dynamics={model: linear, mjcf: mujoco/slide1.xml}"}, "master.dynamics.mjcf",
         "applies to model: rigid_body only");
  expect({"master.dynamics={model: rigid_body, mjcf: mujoco/slide1.xml, friction: {coulomb: -1}}"},
         "master.dynamics.friction.coulomb", ">= 0");
  expect({"master.dynamics={model: quantum}"}, "master.dynamics.model", "expected one of");
  const SystemConfig ok = loadConfig(
      kPaper, {"master.dynamics={model: rigid_body, mjcf: mujoco/slide1.xml, evaluation: "
               "per_substep, friction: {viscous: 0.5, coulomb: 0.2}}"});
  ASSERT_TRUE(static_cast<bool>(ok.master.make_dynamics));
  EXPECT_EQ(ok.master.make_dynamics()->dof(), 1);
  EXPECT_EQ(ok.master.model_evaluation, teleop::core::ModelEvaluation::kPerSubstep);
  EXPECT_EQ(ok.master.model_friction.coulomb(0), 0.2);
  EXPECT_FALSE(static_cast<bool>(ok.slave.make_dynamics));
}

TEST(ConfigMujoco, BadKeysAreOneLineErrorsNamingTheKey) {
  const std::string file = TELEOP_SOURCE_DIR "/config/mujoco_paper.yaml";
  auto expect = [&](const Overrides& o, const std::string& key, const std::string& problem) {
    SCOPED_TRACE("--set " + o.back());
    expectKeyError(errorOf([&] { (void)loadConfig(file, o); }), file, key, problem);
  };
  expect({"slave.device.operator={type: force, direction: [1, 0, 0]}"}, "slave.device.operator",
         "only the master has an operator");
  expect({"slave.environment={type: free_space}"}, "slave.environment",
         "not used with device.driver: mujoco");
  expect({"master.device.operator={type: force, direction: [1, 0]}"},
         "master.device.operator.direction", "expected a list of 3 numbers");
  expect({"master.device.operator={type: force, direction: [1, .nan, 0]}"},
         "master.device.operator.direction", "3 finite numbers");
  expect({"master.device.operator={type: hand, direction: [1, 0, 0]}"},
         "master.device.operator.stiffness_N_per_m", "missing required key");
  expect({"master.device.operator={type: elbow}"}, "master.device.operator.type",
         "expected one of joint, force, hand, got 'elbow'");
  expect(
      {"master.device.end_effector=", "master.device.operator={type: force, direction: [1, 0, 0]}"},
      "master.device.operator.type", "give device.end_effector");
  expect({"slave.device.compliant_contact={stiffness_N_per_m: 1}"},
         "slave.device.compliant_contact.geom", "missing required key");
  expect({"slave.device.compliant_contact={geom: wall, stiffness_N_per_m: -1}"},
         "slave.device.compliant_contact.stiffness_N_per_m", "must be >= 0");
  expect({"slave.device.model="}, "slave.device.model", "missing required key");
  expect({"slave.device.compensate_bias=maybe"}, "slave.device.compensate_bias",
         "expected true or false");
  expect({"slave.device.colour=red"}, "slave.device.colour", "unknown key");
}

TEST(ConfigMujoco, ModelProblemsAreOneLineErrorsFromTheFactory) {
  // What only the model can tell (its joints, sites, geoms, timestep) is checked when the device
  // is built, the way the nodes and teleop_sim build it.
  const std::string file = TELEOP_SOURCE_DIR "/config/mujoco_paper.yaml";
  const struct {
    Overrides set;
    const char* message;
  } cases[] = {
      {{"slave.device.model=mujoco/arm2_table.xml"}, "has 2 joints, the config's axes is 1"},
      {{"slave.device.model=mujoco/nothing.xml"}, "cannot open the file"},
      {{"slave.device.end_effector=handle"}, "has no site 'handle'"},
      {{"slave.device.compliant_contact={geom: floor, stiffness_N_per_m: 1}"},
       "has no geom 'floor'"},
      {{"timing.control_period_s=0.00105", "link.delay_master_to_slave_s=0.2499",
        "link.delay_slave_to_master_s=0.2499", "timing.observer_substep_s=0.00105",
        "timing.plant_substep_s=0.00105"},
       "whole number (1..100000) of the model's timestep"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.set.front());
    const SystemConfig cfg = loadConfig(file, c.set);
    std::string message;
    try {
      teleop::control::Simulation sim(cfg);
    } catch (const std::invalid_argument& e) {
      message = e.what();
    }
    EXPECT_HAS(message, c.message);
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}
#endif  // TELEOP_HAVE_MUJOCO

// --------------------------------------------------------------------------------------------
// Stiff contact: the scheme switch, the contact law's keys, the hand operator
// --------------------------------------------------------------------------------------------

TEST(ConfigStiffContact, TheShippedFileHasTheContactSchemeAndAHand) {
  const std::string path = std::string(TELEOP_SOURCE_DIR) + "/config/stiff_wall.yaml";
  const SystemConfig c = loadConfig(path);
  EXPECT_EQ(c.scheme, teleop::config::Scheme::kContact);
  const auto& k = c.slave.axis[0].controller.contact;
  EXPECT_TRUE(k.enabled);
  EXPECT_EQ(k.damping_Ns_per_m, 1000.0);
  EXPECT_EQ(k.force_on_N, 5.0);
  EXPECT_EQ(k.force_off_N, 1.0);
  EXPECT_EQ(c.human[0].profile, HumanForce::Profile::kHand);
  EXPECT_EQ(c.human[0].hand_mass_kg, 1.5);
  EXPECT_EQ(c.human[0].path_time_s.size(), c.human[0].path_position_m.size());
  EXPECT_EQ(c.environment[0].stiffness_N_per_m, 20000.0);
  // The passivity layer with the energy tank, at both ports; its reserve the default.
  EXPECT_TRUE(c.master.passivity.controller && c.master.passivity.tank);
  EXPECT_TRUE(c.slave.passivity.controller && c.slave.passivity.tank);
  EXPECT_EQ(c.master.passivity.tank_reserve_J, 0.1);
  // One switch: the same file under the paper's scheme reads the block and does not use it.
  const SystemConfig p = loadConfig(path, {"scheme=paper"});
  EXPECT_EQ(p.scheme, teleop::config::Scheme::kPaper);
  EXPECT_FALSE(p.slave.axis[0].controller.contact.enabled);
}

TEST(ConfigStiffContact, ThePaperFileKeepsThePapersScheme) {
  const SystemConfig c = loadConfig(kPaper);
  EXPECT_EQ(c.scheme, teleop::config::Scheme::kPaper);
  EXPECT_FALSE(c.slave.axis[0].controller.contact.enabled);
  const SystemConfig k = loadConfig(kPaper, {"scheme=contact"});
  EXPECT_TRUE(k.slave.axis[0].controller.contact.enabled);
  EXPECT_EQ(k.slave.axis[0].controller.contact.damping_Ns_per_m,
            teleop::config::kDefaultContactDamping_Ns_per_m);
}

TEST(ConfigStiffContact, TheTankNeedsTheControllersAndTheLinearPath) {
  expectSetError({"passivity={tank: true}"}, "passivity.tank", "needs the controllers");
  expectSetError({"passivity={controller: true, tank_reserve_J: -1}"}, "passivity.tank_reserve_J",
                 ">= 0");
  const std::string arm = std::string(TELEOP_SOURCE_DIR) + "/config/arm2.yaml";
  try {
    (void)loadConfig(arm, {"passivity={controller: true, tank: true}"});
    ADD_FAILURE() << "the tank on the rigid_body path was accepted";
  } catch (const teleop::config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("passivity.tank: is implemented on the linear path"),
              std::string::npos)
        << e.what();
  }
}

TEST(ConfigStiffContact, BadSchemeAndContactKeysNameTheKey) {
  expectSetError({"scheme=waves"}, "scheme", "expected one of paper, passivity, contact, wave");
  expectSetError({"slave.contact.force_on_N=0.5"}, "slave.contact.force_on_N",
                 "must be > force_off_N");
  expectSetError({"slave.contact.damping_Ns_per_m=-3"}, "slave.contact.damping_Ns_per_m",
                 "must be >= 0");
  expectSetError({"slave.contact.force_off_N=.nan"}, "slave.contact.force_off_N", "finite");
  expectSetError({"slave.contact.stiffness=3"}, "slave.contact.stiffness", "unknown key");
}

TEST(ConfigStiffContact, BadHandPathsNameThePoint) {
  const Overrides hand = {
      "master.human={profile: hand, mass_kg: 1, damping_Ns_per_m: 10, "
      "stiffness_N_per_m: 400, path: [[0, 0], [1, 0.2]]}"};
  const SystemConfig ok = loadConfig(kPaper, hand);
  EXPECT_EQ(ok.human[0].path_position_m.back(), 0.2);
  auto with = [](const std::string& path) {
    return Overrides{
        "master.human={profile: hand, mass_kg: 1, damping_Ns_per_m: 10, "
        "stiffness_N_per_m: 400, path: " +
        path + "}"};
  };
  expectKeyError(setError(with("[[0, 0], [0, 0.2]]")), kPaper, "master.human.path[1]",
                 "strictly increasing");
  expectKeyError(setError(with("[[0, 0], [1]]")), kPaper, "master.human.path[1]",
                 "expected [time_s, position_m]");
  expectKeyError(setError(with("[[0, 0], [1, .inf]]")), kPaper, "master.human.path[1]", "finite");
  expectKeyError(setError(with("[]")), kPaper, "master.human.path", "expected a list");
  expectKeyError(setError(with("3")), kPaper, "master.human.path", "expected a list");
  expectSetError({"master.human={profile: hand, damping_Ns_per_m: 10, stiffness_N_per_m: 400, "
                  "path: [[0, 0]]}"},
                 "master.human.mass_kg", "missing required key");
}

// --------------------------------------------------------------------------------------------
// Networks: the delay trace and bursty loss (core::LinkModel)
// --------------------------------------------------------------------------------------------

TEST(ConfigLink, TheWideAreaFileHasItsTraceAndItsBurstyLoss) {
  const SystemConfig c = loadConfig(std::string(TELEOP_SOURCE_DIR) + "/config/stiff_wall_wan.yaml");
  EXPECT_TRUE(c.linkVaries());
  EXPECT_GT(c.link_trace_time_s.size(), 1000U);
  EXPECT_EQ(c.link_loss.p_good_to_bad, 0.01);
  EXPECT_EQ(c.link_loss.p_bad_to_good, 0.19);
  EXPECT_EQ(c.link_loss.loss_bad, 1.0);
  const teleop::core::LinkModel m2s(c.linkModel(true));
  EXPECT_NEAR(m2s.meanLoss(), 0.05, 1e-12);
  EXPECT_NEAR(m2s.maxDelay_s(), 0.02 + 0.18 + 0.001, 1e-9);
  // The directions draw apart, as the two real-time receivers do.
  EXPECT_NE(c.linkModel(true).seed, c.linkModel(false).seed);
  EXPECT_NE(c.linkModel(true).trace_delay_s, c.linkModel(false).trace_delay_s);
  // The paper's link is a constant delay.
  EXPECT_FALSE(loadConfig(kPaper).linkVaries());
  EXPECT_TRUE(loadConfig(kPaper, {"link.jitter_s=0.001"}).linkVaries());
}

TEST(ConfigLink, BadTracesAndLossModelsNameTheKey) {
  const fs::path dir = fs::temp_directory_path() / ("teleop_link_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto trace = [&dir](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return "link.delay_trace=" + (dir / name).string();
  };
  expectSetError({trace("ok.csv", "time_s,a,b\n0,0.1\n")}, "link.delay_trace",
                 "expected 'time_s,master_to_slave_s,slave_to_master_s'");
  expectSetError({trace("neg.csv", "0,0.1,-0.1\n")}, "link.delay_trace", "delays must be >= 0");
  expectSetError({trace("order.csv", "0,0,0\n0,0,0\n")}, "link.delay_trace", "strictly increasing");
  expectSetError({trace("long.csv", "0,61,0\n")}, "link.delay_trace",
                 "the master -> slave delay reaches");
  expectSetError({"link.delay_trace=/nonexistent/trace.csv"}, "link.delay_trace", "cannot open");
  expectSetError({"link.loss={model: gilbert_elliott, p_good_to_bad: 1.5}"},
                 "link.loss.p_good_to_bad", "probability in [0, 1]");
  expectSetError({"link.loss={model: gilbert_elliott, p_good_to_bad: 0.1, p_bad_to_good: 0}"},
                 "link.loss.p_bad_to_good", "must be > 0");
  expectSetError({"link.loss={model: markov}"}, "link.loss.model", "expected one of");
  expectSetError({"link.loss={p_good_to_bad: 0.1}"}, "link.loss.model", "missing required key");
  expectSetError({"link.loss_probability=0.1", "link.loss={model: gilbert_elliott}"}, "link.loss",
                 "not both");
  const SystemConfig ok = loadConfig(kPaper, {trace("good.csv", "t,m,s\n0,0,0.01\n5,0.1,0\n")});
  EXPECT_EQ(ok.link_trace_master_to_slave_s.back(), 0.1);
  fs::remove_all(dir);
}

TEST(ConfigPassivity, TheSchemeSwitchesTheControllerAndTheBlockTunesIt) {
  EXPECT_FALSE(loadConfig(kPaper).master.passivity.controller);
  const SystemConfig p = loadConfig(kPaper, {"scheme=passivity"});
  EXPECT_EQ(p.scheme, teleop::config::Scheme::kPassivity);
  EXPECT_TRUE(p.master.passivity.controller);
  EXPECT_TRUE(p.slave.passivity.controller);
  EXPECT_FALSE(p.slave.axis[0].controller.contact.enabled);
  const SystemConfig c =
      loadConfig(kPaper, {"scheme=contact", "passivity.controller=true",
                          "passivity.max_damping_Ns_per_m=300", "passivity.horizon_s=0.01"});
  EXPECT_TRUE(c.slave.passivity.controller);
  EXPECT_TRUE(c.slave.axis[0].controller.contact.enabled);
  EXPECT_EQ(c.master.passivity.max_damping_Ns_per_m, 300.0);
  EXPECT_EQ(c.slave.passivity.horizon_s, 0.01);
  EXPECT_FALSE(loadConfig(kPaper, {"scheme=passivity", "passivity.controller=false"})
                   .master.passivity.controller);
  // Energy reflection: off unless told, then at both ports.
  EXPECT_FALSE(c.slave.passivity.energy_reflection);
  const SystemConfig r =
      loadConfig(kPaper, {"scheme=passivity", "passivity.energy_reflection=true"});
  EXPECT_TRUE(r.master.passivity.energy_reflection);
  EXPECT_TRUE(r.slave.passivity.energy_reflection);
  expectSetError({"passivity.max_step_m=0"}, "passivity.max_step_m", "must be > 0");
  expectSetError({"passivity.observer=true"}, "passivity.observer", "unknown key");
}

TEST(ConfigWave, TheSchemeSwitchesTheWavesAndTheBlockTunesThem) {
  EXPECT_FALSE(loadConfig(kPaper).master.axis[0].wave.enabled);
  const SystemConfig w = loadConfig(kPaper, {"scheme=wave"});
  EXPECT_EQ(w.scheme, teleop::config::Scheme::kWave);
  EXPECT_TRUE(w.master.axis[0].wave.enabled);
  EXPECT_TRUE(w.slave.axis[0].wave.enabled);
  // The impedance defaults to the slave's target damping (50 N s/m in the paper's config).
  EXPECT_EQ(w.slave.axis[0].wave.impedance_Ns_per_m, 50.0);
  EXPECT_FALSE(w.slave.axis[0].controller.contact.enabled);
  EXPECT_FALSE(w.master.passivity.controller);
  const SystemConfig t = loadConfig(kPaper, {"scheme=wave",
                                             "wave={impedance_Ns_per_m: 20, filter_rad_per_s: 30, "
                                             "drift_rad_per_s: 2}"});
  EXPECT_EQ(t.master.axis[0].wave.impedance_Ns_per_m, 20.0);
  EXPECT_EQ(t.slave.axis[0].wave.filter_rad_per_s, 30.0);
  EXPECT_EQ(t.slave.axis[0].wave.drift_rad_per_s, 2.0);
  // Read and checked under every scheme, used under wave only.
  EXPECT_FALSE(loadConfig(kPaper, {"wave.impedance_Ns_per_m=20"}).master.axis[0].wave.enabled);
  expectSetError({"wave.impedance_Ns_per_m=0"}, "wave.impedance_Ns_per_m", "must be > 0");
  expectSetError({"wave.filter_rad_per_s=-1"}, "wave.filter_rad_per_s", "must be >= 0");
  expectSetError({"wave.drift_rad_per_s=2000"}, "wave.drift_rad_per_s",
                 "must be below 1 / timing.control_period_s");
  expectSetError({"wave.gain=1"}, "wave.gain", "unknown key");
  expectSetError({"scheme=wave", "slave.impedance.damping_Ns_per_m=0"}, "wave",
                 "needs wave.impedance_Ns_per_m > 0");
}

TEST(ConfigWave, WaveContactIsTheContactLawBehindTheWaves) {
  const SystemConfig w = loadConfig(kPaper, {"scheme=wave_contact"});
  EXPECT_EQ(w.scheme, teleop::config::Scheme::kWaveContact);
  EXPECT_TRUE(w.master.axis[0].wave.enabled);
  EXPECT_TRUE(w.slave.axis[0].wave.enabled);
  EXPECT_TRUE(w.slave.axis[0].controller.contact.enabled);
  EXPECT_FALSE(w.slave.axis[0].controller.master_feed_forward);
  // No drift correction unless told (it is not passive); wave keeps its 0.2 rad/s.
  EXPECT_EQ(w.slave.axis[0].wave.drift_rad_per_s, 0.0);
  EXPECT_EQ(loadConfig(kPaper, {"scheme=wave"}).slave.axis[0].wave.drift_rad_per_s, 0.2);
  EXPECT_EQ(loadConfig(kPaper, {"scheme=wave_contact", "wave.drift_rad_per_s=0.5"})
                .slave.axis[0]
                .wave.drift_rad_per_s,
            0.5);
  EXPECT_FALSE(loadConfig(kPaper, {"scheme=contact"}).slave.axis[0].wave.enabled);
}
