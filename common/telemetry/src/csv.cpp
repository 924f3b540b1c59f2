// SPDX-License-Identifier: Apache-2.0
#include "teleop/telemetry/csv.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iterator>
#include <stdexcept>

namespace teleop::telemetry {

const std::vector<std::string>& csvQuantities() {
  static const std::vector<std::string> q = {
      "xm", "xm_hat", "vm", "vm_hat", "xs",    "xs_hat",      "vs",   "vs_hat", "Fh", "Fh_hat",
      "Fe", "Fe_hat", "um", "us",     "s_hat", "Fe_rendered", "xm_d", "W_m",    "W_s"};
  return q;
}

const std::vector<std::string>& cartesianColumns(bool master) {
  static const std::vector<std::string> m = {"xm_ee_x", "xm_ee_y", "xm_ee_z",
                                             "Fh_ee_x", "Fh_ee_y", "Fh_ee_z"};
  static const std::vector<std::string> s = {"xs_ee_x", "xs_ee_y", "xs_ee_z",
                                             "Fe_ee_x", "Fe_ee_y", "Fe_ee_z"};
  return master ? m : s;
}

const std::vector<std::string>& taskColumns(bool master) {
  static const std::vector<std::string> m = {"clutch", "Fm_render_x", "Fm_render_y", "Fm_render_z"};
  static const std::vector<std::string> s = {"xs_ee_ref_x",    "xs_ee_ref_y", "xs_ee_ref_z",
                                             "ee_rot_err_rad", "Fe_ee_hat_x", "Fe_ee_hat_y",
                                             "Fe_ee_hat_z",    "follow_state"};
  return master ? m : s;
}

namespace {

/// The optional groups' names, in column order.
std::vector<std::string> optionalColumns(const RowLayout& l) {
  std::vector<std::string> h;
  auto add = [&h](const std::vector<std::string>& names) {
    h.insert(h.end(), names.begin(), names.end());
  };
  if (l.master_cartesian) add(cartesianColumns(true));
  if (l.slave_cartesian) add(cartesianColumns(false));
  if (l.master_task) add(taskColumns(true));
  if (l.slave_task) add(taskColumns(false));
  return h;
}

/// The optional groups' values of `r`, in column order, to `put`.
template <typename Put>
void eachOptionalValue(const TelemetryRow& r, const RowLayout& l, Put&& put) {
  auto vector3 = [&put](const Eigen::Vector3d& e) {
    for (int k = 0; k < 3; ++k) put(e[k]);
  };
  if (l.master_cartesian) {
    vector3(r.xm_ee);
    vector3(r.fh_ee);
  }
  if (l.slave_cartesian) {
    vector3(r.xs_ee);
    vector3(r.fe_ee);
  }
  if (l.master_task) {
    put(r.clutch);
    vector3(r.fm_render);
  }
  if (l.slave_task) {
    vector3(r.xs_ee_ref);
    put(r.ee_rot_err_rad);
    vector3(r.fe_ee_hat);
    put(r.follow_state);
  }
}

std::vector<std::size_t> selection(CsvColumns columns) {
  static const std::vector<std::string> master = {"xm",     "xm_hat", "vm",          "vm_hat", "Fh",
                                                  "Fh_hat", "um",     "Fe_rendered", "W_m"};
  const auto& q = csvQuantities();
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const bool is_master = std::find(master.begin(), master.end(), q[i]) != master.end();
    if (columns == CsvColumns::kAll || (columns == CsvColumns::kMaster) == is_master) {
      out.push_back(i);
    }
  }
  return out;
}

/// The number of per-axis quantities (csvQuantities().size()).
constexpr std::size_t kQuantityCount = 19;

/// One axis's quantities of `r`, in csvQuantities() order.
void quantities(const TelemetryRow& r, int i, double (&v)[kQuantityCount]) {
  const double q[] = {r.xm[i],          r.xm_hat[i], r.vm[i],     r.vm_hat[i], r.xs[i],
                      r.xs_hat[i],      r.vs[i],     r.vs_hat[i], r.fh[i],     r.fh_hat[i],
                      r.fe[i],          r.fe_hat[i], r.um[i],     r.us[i],     r.s_hat[i],
                      r.fe_rendered[i], r.xm_d[i],   r.w_m[i],    r.w_s[i]};
  static_assert(sizeof q == sizeof v, "one value per quantity");
  std::copy(std::begin(q), std::end(q), std::begin(v));
}

}  // namespace

std::vector<std::string> analysisColumns(int axes, const RowLayout& layout) {
  std::vector<std::string> h = csvHeader(axes, CsvColumns::kAll);
  const std::vector<std::string> more = optionalColumns(layout);
  h.insert(h.end(), more.begin(), more.end());
  return h;
}

namespace {

/// Hands every analysis value of `r`, in column order, to `put`.
template <typename Put>
void eachAnalysisValue(const TelemetryRow& r, int axes, const RowLayout& layout, Put&& put) {
  put(r.t_s);
  double v[kQuantityCount];
  for (int i = 0; i < axes; ++i) {
    quantities(r, i, v);
    for (const double x : v) put(x);
  }
  eachOptionalValue(r, layout, put);
}

}  // namespace

void appendAnalysisValues(const TelemetryRow& r, int axes, const RowLayout& layout,
                          std::vector<double>& out) {
  eachAnalysisValue(r, axes, layout, [&out](double x) { out.push_back(x); });
}

void storeAnalysisValues(const TelemetryRow& r, int axes, const RowLayout& layout, double* first,
                         std::size_t stride) {
  eachAnalysisValue(r, axes, layout, [&first, stride](double x) {
    *first = x;
    first += stride;
  });
}

std::vector<std::string> csvHeader(int axes, CsvColumns columns) {
  std::vector<std::string> h{"t"};
  const auto& q = csvQuantities();
  const std::vector<std::size_t> sel = selection(columns);
  for (int i = 0; i < axes; ++i) {
    for (std::size_t k : sel) h.push_back(axes == 1 ? q[k] : q[k] + "_" + std::to_string(i));
  }
  return h;
}

CsvWriter::CsvWriter(const std::string& path, int axes, CsvColumns columns)
    : path_(path),
      axes_(axes),
      selected_(selection(columns)),
      file_(std::fopen(path.c_str(), "w")),
      columns_(columns) {
  if (file_ == nullptr) {
    throw std::runtime_error("cannot open CSV file '" + path +
                             "' for writing: " + std::strerror(errno));
  }
  header_ = csvHeader(axes, columns);
}

void CsvWriter::linkColumns() {
  if (header_done_) return;
  link_columns_ = true;
  for (const char* c : {"tick", "stamp_ns", "peer_seq", "peer_stamp_ns", "mode", "engagement"}) {
    header_.emplace_back(c);
  }
}

void CsvWriter::finishHeader(const TelemetryRow* first) {
  if (first != nullptr) {
    const bool master = columns_ != CsvColumns::kSlave;
    const bool slave = columns_ != CsvColumns::kMaster;
    layout_.master_cartesian = first->master_cartesian && master;
    layout_.slave_cartesian = first->slave_cartesian && slave;
    layout_.master_task = first->master_task && master;
    layout_.slave_task = first->slave_task && slave;
    // After the contract columns, before the link columns.
    const auto at =
        header_.begin() + static_cast<std::ptrdiff_t>(csvHeader(axes_, columns_).size());
    const std::vector<std::string> names = optionalColumns(layout_);
    header_.insert(at, names.begin(), names.end());
  }
  for (std::size_t i = 0; i < header_.size(); ++i) {
    std::fprintf(file_, i == 0 ? "%s" : ",%s", header_[i].c_str());
  }
  std::fputc('\n', file_);
  header_done_ = true;
}

CsvWriter::~CsvWriter() {
  if (file_ != nullptr && !header_done_) finishHeader(nullptr);
  if (file_ != nullptr) std::fclose(file_);
}

void CsvWriter::writeWithLink(const TelemetryRow& row, std::uint64_t tick, std::int64_t stamp_ns,
                              std::uint64_t peer_seq, std::int64_t peer_stamp_ns, int mode,
                              double engagement) {
  writeFields(row);
  writeOptional(row);
  std::fprintf(file_, ",%llu,%lld,%llu,%lld,%d,%.6g\n", static_cast<unsigned long long>(tick),
               static_cast<long long>(stamp_ns), static_cast<unsigned long long>(peer_seq),
               static_cast<long long>(peer_stamp_ns), mode, engagement);
}

void CsvWriter::write(const TelemetryRow& row) {
  writeFields(row);
  writeOptional(row);
  std::fputc('\n', file_);
}

void CsvWriter::writeOptional(const TelemetryRow& r) {
  eachOptionalValue(r, layout_, [this](double x) { std::fprintf(file_, ",%.17g", x); });
}

void CsvWriter::writeFields(const TelemetryRow& r) {
  if (!header_done_) finishHeader(&r);
  std::fprintf(file_, "%.17g", r.t_s);
  double v[kQuantityCount];
  for (int i = 0; i < axes_; ++i) {
    quantities(r, i, v);
    for (std::size_t k : selected_) std::fprintf(file_, ",%.17g", v[k]);
  }
}

void CsvWriter::close() {
  if (file_ == nullptr) return;
  if (!header_done_) finishHeader(nullptr);
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed) {
    throw std::runtime_error("writing CSV file '" + path_ + "' failed");
  }
}

}  // namespace teleop::telemetry
