#include "teleop/telemetry/csv.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace teleop::telemetry {

const std::vector<std::string>& csvQuantities() {
  static const std::vector<std::string> q = {"xm",     "xm_hat", "vm",     "vm_hat", "xs",
                                             "xs_hat", "vs",     "vs_hat", "Fh",     "Fh_hat",
                                             "Fe",     "Fe_hat", "um",     "us",     "s_hat"};
  return q;
}

namespace {

std::vector<std::size_t> selection(CsvColumns columns) {
  static const std::vector<std::string> master = {"xm", "xm_hat", "vm", "vm_hat",
                                                  "Fh", "Fh_hat", "um"};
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

}  // namespace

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
      file_(std::fopen(path.c_str(), "w")) {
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

void CsvWriter::finishHeader() {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    std::fprintf(file_, i == 0 ? "%s" : ",%s", header_[i].c_str());
  }
  std::fputc('\n', file_);
  header_done_ = true;
}

CsvWriter::~CsvWriter() {
  if (file_ != nullptr && !header_done_) finishHeader();
  if (file_ != nullptr) std::fclose(file_);
}

void CsvWriter::writeWithLink(const TelemetryRow& row, std::uint64_t tick, std::int64_t stamp_ns,
                              std::uint64_t peer_seq, std::int64_t peer_stamp_ns, int mode,
                              double engagement) {
  writeFields(row);
  std::fprintf(file_, ",%llu,%lld,%llu,%lld,%d,%.6g\n", static_cast<unsigned long long>(tick),
               static_cast<long long>(stamp_ns), static_cast<unsigned long long>(peer_seq),
               static_cast<long long>(peer_stamp_ns), mode, engagement);
}

void CsvWriter::write(const TelemetryRow& row) {
  writeFields(row);
  std::fputc('\n', file_);
}

void CsvWriter::writeFields(const TelemetryRow& r) {
  if (!header_done_) finishHeader();
  std::fprintf(file_, "%.17g", r.t_s);
  for (int i = 0; i < axes_; ++i) {
    const double v[] = {r.xm[i],     r.xm_hat[i], r.vm[i],     r.vm_hat[i], r.xs[i],
                        r.xs_hat[i], r.vs[i],     r.vs_hat[i], r.fh[i],     r.fh_hat[i],
                        r.fe[i],     r.fe_hat[i], r.um[i],     r.us[i],     r.s_hat[i]};
    for (std::size_t k : selected_) std::fprintf(file_, ",%.17g", v[k]);
  }
}

void CsvWriter::close() {
  if (file_ == nullptr) return;
  if (!header_done_) finishHeader();
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed) {
    throw std::runtime_error("writing CSV file '" + path_ + "' failed");
  }
}

}  // namespace teleop::telemetry
