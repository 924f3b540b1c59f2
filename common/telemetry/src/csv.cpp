#include "teleop/telemetry/csv.hpp"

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

std::vector<std::string> csvHeader(int axes) {
  std::vector<std::string> h{"t"};
  for (int i = 0; i < axes; ++i) {
    for (const std::string& q : csvQuantities()) {
      h.push_back(axes == 1 ? q : q + "_" + std::to_string(i));
    }
  }
  return h;
}

CsvWriter::CsvWriter(const std::string& path, int axes)
    : path_(path), axes_(axes), file_(std::fopen(path.c_str(), "w")) {
  if (file_ == nullptr) {
    throw std::runtime_error("cannot open CSV file '" + path +
                             "' for writing: " + std::strerror(errno));
  }
  const std::vector<std::string> header = csvHeader(axes);
  for (std::size_t i = 0; i < header.size(); ++i) {
    std::fprintf(file_, i == 0 ? "%s" : ",%s", header[i].c_str());
  }
  std::fputc('\n', file_);
}

CsvWriter::~CsvWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvWriter::write(const core::TelemetryRow& r) {
  std::fprintf(file_, "%.17g", r.t_s);
  for (int i = 0; i < axes_; ++i) {
    const double v[] = {r.xm[i],     r.xm_hat[i], r.vm[i],     r.vm_hat[i], r.xs[i],
                        r.xs_hat[i], r.vs[i],     r.vs_hat[i], r.fh[i],     r.fh_hat[i],
                        r.fe[i],     r.fe_hat[i], r.um[i],     r.us[i],     r.s_hat[i]};
    for (double x : v) std::fprintf(file_, ",%.17g", x);
  }
  std::fputc('\n', file_);
}

void CsvWriter::close() {
  if (file_ == nullptr) return;
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed) {
    throw std::runtime_error("writing CSV file '" + path_ + "' failed");
  }
}

}  // namespace teleop::telemetry
