// SPDX-License-Identifier: Apache-2.0
// The analysis contract: the per-tick CSV that teleop_sim, the nodes and the recorder export write.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "teleop/telemetry/row.hpp"

namespace teleop::telemetry {

/// Column order of the contract: t, then these per axis (unsuffixed for 1 axis, `_i` for N).
const std::vector<std::string>& csvQuantities();

/// Which quantities a file has: all of them (teleop_sim, the recorder's export) or one side's
/// (a node's own --csv), in contract order.
enum class CsvColumns { kAll, kMaster, kSlave };

/// The header names for `axes` axes: "t", "xm", ... or "t", "xm_0", ..., "xm_1", ...
std::vector<std::string> csvHeader(int axes, CsvColumns columns = CsvColumns::kAll);

/// The Cartesian columns a side adds when its device reports them (TelemetryRow), in order.
const std::vector<std::string>& cartesianColumns(bool master);
/// The task-space columns a side adds when it runs the task-space path, in order.
const std::vector<std::string>& taskColumns(bool master);

/// Which optional column groups a table has, after the per-axis ones: each side's Cartesian
/// truth, then each side's task-space columns. The first row decides.
struct RowLayout {
  bool master_cartesian = false;
  bool slave_cartesian = false;
  bool master_task = false;
  bool slave_task = false;
  static RowLayout of(const TelemetryRow& r) {
    return {r.master_cartesian, r.slave_cartesian, r.master_task, r.slave_task};
  }
};

/// The whole analysis table in memory (the Python module's simulate and read_mcap): the columns
/// a CsvWriter of every quantity writes for `axes` and the first row's layout, and each row's
/// values in that order, bit for bit what the CSV holds.
std::vector<std::string> analysisColumns(int axes, const RowLayout& layout);
/// Appends `row`'s values (analysisColumns(axes, layout).size() of them) to `out`.
void appendAnalysisValues(const TelemetryRow& row, int axes, const RowLayout& layout,
                          std::vector<double>& out);
/// The same values, value k at `first[k * stride]` (a column-major table of `stride` rows).
void storeAnalysisValues(const TelemetryRow& row, int axes, const RowLayout& layout, double* first,
                         std::size_t stride);

/// Writes rows with full double precision (%.17g) so that two runs can be compared exactly.
/// Buffered stdio; one fprintf per value and no allocation per row. The first row decides
/// whether the Cartesian columns are written (a side's, when its device reports them): they come
/// after the contract columns (before a node's link columns), so every file without them is as
/// before.
class CsvWriter {
 public:
  /// Throws std::runtime_error naming the file if it cannot be opened.
  CsvWriter(const std::string& path, int axes, CsvColumns columns = CsvColumns::kAll);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void write(const TelemetryRow& row);

  /// For a node's own file: the contract columns, then the link columns `tick, stamp_ns,
  /// peer_seq, peer_stamp_ns, mode, engagement` (this tick's clock, the sender's tick and clock
  /// of the peer sample used, from which the one-way delay at use is measured, and the safety
  /// mode: 0 waiting for peer, 2 running, 3 safe; engagement 0..1). Enable with
  /// linkColumns(true) before the first row.
  void writeWithLink(const TelemetryRow& row, std::uint64_t tick, std::int64_t stamp_ns,
                     std::uint64_t peer_seq, std::int64_t peer_stamp_ns, int mode,
                     double engagement);
  /// Appends the link column names to the header (call before any row).
  void linkColumns();
  /// Flushes and closes; throws std::runtime_error if a write failed (e.g. disk full).
  void close();

 private:
  std::string path_;
  int axes_;
  std::vector<std::size_t> selected_;  ///< indices into csvQuantities()
  std::FILE* file_;
  bool header_done_ = false;
  bool link_columns_ = false;
  RowLayout layout_;  ///< decided by the first row (only this file's sides' groups)
  CsvColumns columns_;
  std::vector<std::string> header_;

  void finishHeader(const TelemetryRow* first);
  void writeFields(const TelemetryRow& row);
  void writeOptional(const TelemetryRow& row);
};

}  // namespace teleop::telemetry
