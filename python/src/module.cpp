// SPDX-License-Identifier: Apache-2.0
// teleop._teleop: the project's own code from Python (python/teleop/__init__.py re-exports it).
// load_config is the loader (its checks, its one-line errors as teleop.ConfigError); simulate
// is teleop_sim's run (the same Simulation, devices and rows), returned as numpy columns with
// teleop_sim's CSV names, bit for bit its values, with the GIL released while it runs;
// read_mcap is teleop_record's reader (its bounds, its errors as teleop.RecordingError): the
// two telemetry topics decoded field by field, and export's merged table.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "teleop/config/config.hpp"
#include "teleop/control/simulation.hpp"
#include "teleop/telemetry/csv.hpp"
#include "teleop/telemetry/row.hpp"
#ifdef TELEOP_PYTHON_RECORDINGS
#include "read.hpp"
#endif

namespace py = pybind11;

namespace {

/// A loaded config: the loader's SystemConfig, and the file and overrides it came from (the
/// analysis, teleop.metrics, reads the same file: python/teleop/run_config.py).
struct Config {
  std::string path;
  std::vector<std::string> overrides;
  teleop::config::SystemConfig system;
};

/// An override's value as the YAML text --set would be given: a str as it is, anything else
/// as JSON (which is YAML: numbers with every digit, true/false, lists, maps).
std::string yamlText(const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  return py::module_::import("json").attr("dumps")(value).cast<std::string>();
}

std::vector<std::string> overridesOf(const py::object& overrides) {
  std::vector<std::string> out;
  if (overrides.is_none()) return out;
  if (py::isinstance<py::dict>(overrides)) {
    for (const auto& kv : overrides.cast<py::dict>()) {
      if (!py::isinstance<py::str>(kv.first)) {
        throw teleop::config::ConfigError("overrides: keys must be key paths (str), got " +
                                          py::repr(kv.first).cast<std::string>());
      }
      out.push_back(kv.first.cast<std::string>() + "=" + yamlText(kv.second));
    }
    return out;
  }
  if (py::isinstance<py::str>(overrides)) {
    throw teleop::config::ConfigError(
        "overrides: expected a dict {key.path: value} or a list of 'key.path=value', got a str");
  }
  for (const auto& item : overrides) {
    if (!py::isinstance<py::str>(item)) {
      throw teleop::config::ConfigError("overrides: expected 'key.path=value' strings, got " +
                                        py::repr(item).cast<std::string>());
    }
    out.push_back(item.cast<std::string>());
  }
  return out;
}

Config loadConfig(const std::string& path, const py::object& overrides) {
  Config c;
  c.path = path;
  c.overrides = overridesOf(overrides);
  c.system = teleop::config::loadConfig(path, c.overrides);
  return c;
}

/// `values` (rows x n_cols, row-major) column after column: done without the GIL, so that
/// only contiguous copies into numpy hold it.
std::vector<double> transposed(const std::vector<double>& values, std::size_t n_cols) {
  const std::size_t rows = n_cols == 0 ? 0 : values.size() / n_cols;
  std::vector<double> out(values.size());
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < n_cols; ++c) out[c * rows + r] = values[r * n_cols + c];
  }
  return out;
}

/// Column-major `columns` (names.size() columns of equal length) as a dict of 1-D float64
/// arrays: views into the one buffer, which the arrays own together (no copy with the GIL held).
py::dict columnsOf(const std::vector<std::string>& names, std::vector<double>&& columns) {
  const std::size_t n_cols = names.size();
  const std::size_t rows = n_cols == 0 ? 0 : columns.size() / n_cols;
  auto* buffer = new std::vector<double>(std::move(columns));
  const py::capsule owner(buffer, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  py::dict out;
  for (std::size_t c = 0; c < n_cols; ++c) {
    out[py::str(names[c])] =
        py::array_t<double>(static_cast<py::ssize_t>(rows), buffer->data() + c * rows, owner);
  }
  return out;
}

/// The in-process run of `config` (teleop_sim's), `duration_s` (None: the config's).
py::dict simulate(const Config& config, const std::optional<double>& duration_s) {
  if (duration_s && (!std::isfinite(*duration_s) || *duration_s <= 0.0)) {
    throw teleop::config::ConfigError("duration: must be a positive number of seconds");
  }
  std::vector<std::string> names;
  std::vector<double> values;
  {
    py::gil_scoped_release release;
    teleop::config::SystemConfig system = config.system;
    if (duration_s) {
      // As teleop_sim's --duration: the config key it overrides, through the loader's checks.
      std::vector<std::string> overrides = config.overrides;
      char text[64];
      std::snprintf(text, sizeof text, "timing.duration_s=%.17g", *duration_s);
      overrides.emplace_back(text);
      system = teleop::config::loadConfig(config.path, overrides);
    }
    teleop::control::Simulation sim(system);
    const int axes = sim.axes();
    const auto rows = static_cast<std::size_t>(system.durationTicks());  // one per step
    std::size_t row_index = 0;
    constexpr std::size_t kBlockRows = 256;
    std::vector<double> block;
    auto flush = [&](std::size_t n) {
      const std::size_t first = row_index - n;
      for (std::size_t c = 0; c < names.size(); ++c) {
        std::copy_n(block.data() + c * kBlockRows, n, values.data() + c * rows + first);
      }
    };
    teleop::telemetry::RowLayout layout;
    while (!sim.done()) {
      const teleop::telemetry::TelemetryRow& row = sim.step();
      if (names.empty()) {
        // The first row decides the optional columns, as for teleop_sim's CsvWriter.
        layout = teleop::telemetry::RowLayout::of(row);
        names = teleop::telemetry::analysisColumns(axes, layout);
        values.assign(rows * names.size(), 0.0);  // column-major: rows per column
        block.assign(kBlockRows * names.size(), 0.0);
      }
      // Rows go into a small column-major block first, then a block's columns into the table
      // as contiguous runs (rows strided across 3 MB would miss the cache on every value).
      const std::size_t in_block = row_index % kBlockRows;
      teleop::telemetry::storeAnalysisValues(row, axes, layout, block.data() + in_block,
                                             kBlockRows);
      ++row_index;
      if (in_block + 1 == kBlockRows || row_index == rows) flush(in_block + 1);
    }
  }
  return columnsOf(names, std::move(values));
}

#ifdef TELEOP_PYTHON_RECORDINGS
/// One telemetry topic's messages, field by field: scalars as (n,), per-axis arrays as
/// (n, axes), the end effector's as (n, 3).
class TopicColumns {
 public:
  void add(const teleop::msg::Telemetry& t) {
    if (n_ == 0) axes_ = t.axes();
    c_ = 0;
    scalar("seq", static_cast<double>(t.seq()));
    scalar("stamp_ns", static_cast<double>(t.stamp_ns()));
    scalar("session", static_cast<double>(t.session()));
    array("measured_position_m", t.measured_position_m(), axes_);
    array("true_position_m", t.true_position_m(), axes_);
    array("true_velocity_m_per_s", t.true_velocity_m_per_s(), axes_);
    array("true_force_N", t.true_force_N(), axes_);
    array("position_hat_m", t.position_hat_m(), axes_);
    array("velocity_hat_m_per_s", t.velocity_hat_m_per_s(), axes_);
    array("force_hat_N", t.force_hat_N(), axes_);
    array("peer_force_N", t.peer_force_N(), axes_);
    array("reference_position_m", t.reference_position_m(), axes_);
    array("command_N", t.command_N(), axes_);
    array("sliding_variable", t.sliding_variable(), axes_);
    array("ee_position_m", t.ee_position_m(), 3);
    array("ee_force_N", t.ee_force_N(), 3);
    array("energy_in_J", t.energy_in_J(), axes_);
    array("energy_out_J", t.energy_out_J(), axes_);
    array("energy_margin_J", t.energy_margin_J(), axes_);
    // The task-space path's (docs/task_space.md); zeros on the joint-space path.
    array("tool_position_m", t.tool_position_m(), 3);
    array("tool_target_m", t.tool_target_m(), 3);
    scalar("tool_rotation_error_rad", t.tool_rotation_error_rad());
    array("tool_force_N", t.tool_force_N(), 3);
    array("tool_torque_Nm", t.tool_torque_Nm(), 3);
    array("tool_orientation_wxyz", t.tool_orientation_wxyz(), 4);
    scalar("clutch", t.clutch() ? 1.0 : 0.0);
    scalar("follow_state", static_cast<double>(t.follow_state()));
    ++n_;
  }

  [[nodiscard]] py::dict arrays() const {
    py::dict out;
    for (std::size_t c = 0; c < names_.size(); ++c) {
      py::array_t<double> a = widths_[c] == 0
                                  ? py::array_t<double>(static_cast<py::ssize_t>(n_))
                                  : py::array_t<double>({static_cast<py::ssize_t>(n_),
                                                         static_cast<py::ssize_t>(widths_[c])});
      std::copy(cols_[c].begin(), cols_[c].end(), a.mutable_data());
      out[py::str(names_[c])] = std::move(a);
    }
    return out;
  }

 private:
  void column(const char* name, int width) {
    if (n_ == 0) {
      names_.emplace_back(name);
      widths_.push_back(width);
      cols_.emplace_back();
    }
  }
  void scalar(const char* name, double v) {
    column(name, 0);
    cols_[c_++].push_back(v);
  }
  template <typename A>
  void array(const char* name, const A& a, int width) {
    column(name, width);
    for (int i = 0; i < width; ++i) cols_[c_].push_back(a[static_cast<std::size_t>(i)]);
    ++c_;
  }

  std::vector<std::string> names_;
  std::vector<int> widths_;
  std::vector<std::vector<double>> cols_;
  int axes_ = 0;
  std::size_t n_ = 0;
  std::size_t c_ = 0;
};

py::dict readMcap(const std::string& path, const std::optional<std::string>& pair_opt,
                  double period_s) {
  const std::string pair = pair_opt.value_or("");
  std::vector<std::string> names;
  std::vector<double> values;
  TopicColumns topic[2];
  teleop::record::ExportSummary summary;
  try {
    py::gil_scoped_release release;
    teleop::telemetry::RowLayout layout;
    int axes = 0;
    summary = teleop::record::readOnePass(
        path, period_s, pair,
        [&](const teleop::telemetry::TelemetryRow& row) {
          if (names.empty()) {
            axes = static_cast<int>(row.xm.size());
            layout = teleop::telemetry::RowLayout::of(row);
            names = teleop::telemetry::analysisColumns(axes, layout);
          }
          teleop::telemetry::appendAnalysisValues(row, axes, layout, values);
        },
        [&](bool master, const teleop::msg::Telemetry& t) { topic[master ? 0 : 1].add(t); });
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    // The file's problem (its bounds, its records, its payloads), as teleop_record says it.
    throw teleop::record::BadRecording(path + ": " + e.what());
  }
  if (summary.rows == 0) {
    throw teleop::record::BadRecording(path + ": the master and slave telemetry share no tick");
  }
  // t = tick * period, as export computes it (the one pass learns the period at its end).
  for (std::size_t i = 0; i < values.size(); i += names.size()) values[i] *= summary.period_s;
  {
    py::gil_scoped_release release;
    values = transposed(values, names.size());
  }
  py::dict topics;
  topics["teleop/master_telemetry"] = topic[0].arrays();
  topics["teleop/slave_telemetry"] = topic[1].arrays();
  py::dict info;
  info["axes"] = summary.axes;
  info["period_s"] = summary.period_s;
  info["period_from"] = summary.period_from;
  info["rows"] = summary.rows;
  info["first_tick"] = summary.first_tick;
  info["last_tick"] = summary.last_tick;
  info["complete"] = summary.complete;
  py::dict out;
  out["table"] = columnsOf(names, std::move(values));
  out["topics"] = topics;
  out["info"] = info;
  return out;
}
#endif

}  // namespace

PYBIND11_MODULE(_teleop, m) {
  m.doc() = "teleop-dds from Python: the config loader, the in-process run, recordings";
  static py::exception<teleop::config::ConfigError> config_error(m, "ConfigError",
                                                                 PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const teleop::config::ConfigError& e) {
      config_error(e.what());
    }
  });
#ifdef TELEOP_PYTHON_RECORDINGS
  static py::exception<teleop::record::BadRecording> recording_error(m, "RecordingError",
                                                                     PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const teleop::record::BadRecording& e) {
      recording_error(e.what());
    }
  });
  m.attr("HAVE_RECORDINGS") = true;
#else
  m.attr("HAVE_RECORDINGS") = false;
#endif

  py::class_<Config>(m, "Config", "A validated config (teleop.load_config)")
      .def_readonly("path", &Config::path)
      .def_readonly("overrides", &Config::overrides)
      .def_property_readonly("axes", [](const Config& c) { return c.system.axes; })
      .def_property_readonly("control_period_s",
                             [](const Config& c) { return c.system.control_period_s; })
      .def_property_readonly("duration_s", [](const Config& c) { return c.system.duration_s; })
      .def_property_readonly("delay_master_to_slave_s",
                             [](const Config& c) { return c.system.delay_master_to_slave_s; })
      .def_property_readonly("delay_slave_to_master_s",
                             [](const Config& c) { return c.system.delay_slave_to_master_s; })
      .def_property_readonly("pair", [](const Config& c) { return c.system.pair; })
      .def_property_readonly("warnings", [](const Config& c) { return c.system.warnings; })
      .def("__repr__", [](const Config& c) {
        return "<teleop.Config " + c.path + " (" + std::to_string(c.system.axes) + " axes, " +
               std::to_string(c.system.duration_s) + " s)>";
      });

  m.def("load_config", &loadConfig, py::arg("path"), py::arg("overrides") = py::none(),
        "Loads and validates a config file; overrides: {key.path: value} or "
        "['key.path=value', ...] (teleop_sim's --set). Raises teleop.ConfigError.");
  m.def("simulate", &simulate, py::arg("config"), py::arg("duration") = py::none(),
        "teleop_sim's in-process run of config: a dict of numpy columns with teleop_sim's CSV "
        "names, equal to its CSV bit for bit. The GIL is released while it runs.");
#ifdef TELEOP_PYTHON_RECORDINGS
  m.def("read_mcap", &readMcap, py::arg("path"), py::arg("pair") = py::none(),
        py::arg("period_s") = 0.0,
        "A teleop_record recording: {'table': export's merged analysis table, 'topics': the "
        "two telemetry topics field by field, 'info': axes, period, rows}. Raises "
        "teleop.RecordingError.");
#endif
}
