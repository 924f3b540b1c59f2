// SPDX-License-Identifier: Apache-2.0
#include "read.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "teleop/dds/ros2_types.hpp"
#include "teleop/dds/topics.hpp"
#include "teleop/mcap/reader.hpp"
#include "teleopPubSubTypes.h"

namespace teleop::record {

/// A channel's pair (metadata `pair`); a recording from before pairs has none: "".
std::string pairOf(const mcap::Channel& ch) {
  const auto it = ch.metadata.find("pair");
  return it == ch.metadata.end() ? std::string() : it->second;
}

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

/// The schema names of a telemetry channel: native (omgidl), or ROS 2 naming's (ros2msg).
constexpr const char* kTelemetrySchema = "teleop::msg::Telemetry";
constexpr const char* kRos2TelemetrySchema = "teleop_msgs/msg/Telemetry";

/// Deserializes the CDR payload of a Telemetry message with its PubSubType, or (`ros2`: a
/// --dds-naming ros2 recording) from teleop_msgs/msg/Telemetry's CDR.
class TelemetryDecoder {
 public:
  TelemetryDecoder() : payload_(std::max(type_.m_typeSize, ros2_.m_typeSize)) {}

  void decode(const mcap::Message& m, const std::string& topic, msg::Telemetry& out, bool ros2) {
    if (m.size > payload_.max_size || m.size < 4) {
      throw BadRecording("a " + topic + " message of " + std::to_string(m.size) +
                         " bytes is not a CDR teleop::msg::Telemetry");
    }
    std::memcpy(payload_.data, m.data, m.size);
    payload_.length = static_cast<std::uint32_t>(m.size);
    payload_.pos = 0;
    bool ok = false;
    try {
      ok = ros2 ? ros2_.deserialize(&payload_, &out) : type_.deserialize(&payload_, &out);
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok || out.axes() < 1 || out.axes() > msg::MAX_AXES) {
      throw BadRecording("a " + topic + " message (sequence " + std::to_string(m.sequence) +
                         ") does not decode as teleop::msg::Telemetry");
    }
  }

 private:
  msg::TelemetryPubSubType type_;
  dds::Ros2Type<msg::TelemetryPubSubType> ros2_;
  SerializedPayload_t payload_;
};

/// What the first pass learns about one node's telemetry.
struct Stream {
  const char* topic = nullptr;
  const char* node = nullptr;
  std::uint16_t channel = 0;
  bool ros2 = false;  // the channel holds teleop_msgs/msg/Telemetry (ROS 2 naming)
  std::uint64_t count = 0;
  std::map<std::uint32_t, std::uint64_t> sessions;
  int axes = 0;
  std::uint64_t first_seq = 0, last_seq = 0;
  std::int64_t first_stamp = 0, last_stamp = 0;
  bool ordered = true;
  // Least-squares fit of stamp against tick (relative to the first): its slope is the period.
  double fit_n = 0, fit_k = 0, fit_t = 0, fit_kk = 0, fit_kt = 0;
  // Lock-step stamps are exactly seq * period_ns.
  bool lockstep = true;
  std::int64_t lockstep_period_ns = 0;

  void add(const msg::Telemetry& t) {
    if (count > 0 && t.seq() <= last_seq) ordered = false;
    if (count == 0) {
      first_seq = t.seq();
      first_stamp = t.stamp_ns();
    }
    last_seq = t.seq();
    last_stamp = t.stamp_ns();
    const double k = static_cast<double>(t.seq() - first_seq);
    const double ts = static_cast<double>(t.stamp_ns() - first_stamp);
    fit_n += 1.0;
    fit_k += k;
    fit_t += ts;
    fit_kk += k * k;
    fit_kt += k * ts;
    ++count;
    ++sessions[t.session()];
    if (axes == 0) axes = t.axes();
    if (axes != t.axes()) {
      throw BadRecording(std::string(topic) + " changes its axis count within the recording");
    }
    if (!lockstep) return;
    const auto seq = static_cast<std::int64_t>(t.seq());
    if (seq == 0) {
      lockstep = t.stamp_ns() == 0;
    } else if (t.stamp_ns() <= 0 || t.stamp_ns() % seq != 0) {
      lockstep = false;
    } else if (lockstep_period_ns == 0) {
      lockstep_period_ns = t.stamp_ns() / seq;
    } else {
      lockstep = t.stamp_ns() / seq == lockstep_period_ns;
    }
  }
};

/// One node's values at one tick: master xm, xm_hat, vm, vm_hat, Fh, Fh_hat, um, Fe_rendered,
/// W_m; slave xs, xs_hat, vs, vs_hat, Fe, Fe_hat, us, s_hat, xm_d, W_s.
struct Half {
  std::uint64_t seq = 0;
  std::array<std::array<double, msg::MAX_AXES>, 10> v{};
  /// The device's end effector (cartesian_known): position and force, world frame.
  bool cartesian = false;
  std::array<double, 3> ee_position_m{};
  std::array<double, 3> ee_force_N{};
  /// The task-space path's fields (docs/task_space.md).
  bool task = false;
  std::array<double, 3> tool_target_m{}, tool_force_N{};
  double rotation_error_rad = 0.0;
  bool clutch = false;
  std::uint8_t follow_state = 0;
};

Half halfOf(const msg::Telemetry& t, bool master) {
  Half h;
  h.seq = t.seq();
  h.v[0] = t.true_position_m();
  h.v[1] = t.position_hat_m();
  h.v[2] = t.true_velocity_m_per_s();
  h.v[3] = t.velocity_hat_m_per_s();
  h.v[4] = t.true_force_N();
  h.v[5] = t.force_hat_N();
  h.v[6] = t.command_N();
  h.v[7] = master ? std::array<double, msg::MAX_AXES>{} : t.sliding_variable();
  h.v[8] = master ? t.peer_force_N() : t.reference_position_m();  // Fe_rendered, xm_d
  h.v[9] = t.energy_margin_J();                                   // W_m, W_s
  h.cartesian = t.cartesian_known();
  h.ee_position_m = t.ee_position_m();
  h.ee_force_N = t.ee_force_N();
  h.task = t.task_space();
  h.tool_target_m = t.tool_target_m();
  h.tool_force_N = t.tool_force_N();
  h.rotation_error_rad = t.tool_rotation_error_rad();
  h.clutch = t.clutch();
  h.follow_state = t.follow_state();
  return h;
}

void fillRow(const Half& m, const Half& s, int axes, double period_s,
             teleop::telemetry::TelemetryRow& row) {
  row.t_s = static_cast<double>(m.seq) * period_s;  // as the nodes and teleop_sim compute it
  for (int i = 0; i < axes; ++i) {
    const auto u = static_cast<std::size_t>(i);
    row.xm[i] = m.v[0][u];
    row.xm_hat[i] = m.v[1][u];
    row.vm[i] = m.v[2][u];
    row.vm_hat[i] = m.v[3][u];
    row.fh[i] = m.v[4][u];
    row.fh_hat[i] = m.v[5][u];
    row.um[i] = m.v[6][u];
    row.xs[i] = s.v[0][u];
    row.xs_hat[i] = s.v[1][u];
    row.vs[i] = s.v[2][u];
    row.vs_hat[i] = s.v[3][u];
    row.fe[i] = s.v[4][u];
    row.fe_hat[i] = s.v[5][u];
    row.us[i] = s.v[6][u];
    row.s_hat[i] = s.v[7][u];
    row.fe_rendered[i] = m.v[8][u];
    row.xm_d[i] = s.v[8][u];
    row.w_m[i] = m.v[9][u];
    row.w_s[i] = s.v[9][u];
  }
  // The Cartesian columns: a side's, when its device reported them (the CSV writer decides
  // from the first row, as for teleop_sim's).
  row.master_cartesian = m.cartesian;
  row.slave_cartesian = s.cartesian;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto e = static_cast<Eigen::Index>(k);
    row.xm_ee[e] = m.ee_position_m[k];
    row.fh_ee[e] = m.ee_force_N[k];
    row.xs_ee[e] = s.ee_position_m[k];
    row.fe_ee[e] = s.ee_force_N[k];
    row.fm_render[e] = m.tool_force_N[k];
    row.xs_ee_ref[e] = s.tool_target_m[k];
    row.fe_ee_hat[e] = s.tool_force_N[k];
  }
  // The task-space columns, as teleop_sim's: the master's clutch and rendered force, the slave's
  // target, orientation error, force estimate and follow state.
  row.master_task = m.task;
  row.slave_task = s.task;
  row.clutch = m.clutch ? 1.0 : 0.0;
  row.ee_rot_err_rad = s.rotation_error_rad;
  row.follow_state = s.follow_state;
}

/// Whether `ch` is our `topic`: by name, or in a ROS 2-named recording (channel topics
/// "/teleop/...", "/<pair>/teleop/...") by its metadata `teleop_topic`.
bool isTopic(const mcap::Channel& ch, const char* topic) {
  const auto it = ch.metadata.find("teleop_topic");
  return ch.topic == topic || (it != ch.metadata.end() && it->second == topic);
}

/// Whether channel `id` holds ROS 2 naming's telemetry (its schema, checked by telemetryChannel).
bool ros2Channel(const mcap::Reader& r, std::uint16_t id) {
  const auto schema = r.schemas().find(r.channels().at(id).schema_id);
  return schema != r.schemas().end() && schema->second.name == kRos2TelemetrySchema;
}

/// The channel of `topic` for `pair` (empty: the only pair the file has). A file of several
/// pairs without --pair, or without the one asked for, is an error naming the pairs it holds.
std::uint16_t telemetryChannel(const mcap::Reader& r, const char* topic, const std::string& pair) {
  std::uint16_t found = 0;
  std::set<std::string> pairs;
  for (const auto& [id, ch] : r.channels()) {
    if (!isTopic(ch, topic)) continue;
    const std::string p = pairOf(ch);
    pairs.insert(p.empty() ? "(none)" : p);
    if (!pair.empty() && p != pair) continue;
    const auto schema = r.schemas().find(ch.schema_id);
    if (ch.message_encoding != "cdr" || schema == r.schemas().end() ||
        (schema->second.name != kTelemetrySchema && schema->second.name != kRos2TelemetrySchema)) {
      throw BadRecording(std::string("channel ") + topic + " is not cdr-encoded " +
                         kTelemetrySchema + " or " + kRos2TelemetrySchema);
    }
    if (found == 0) found = id;
  }
  std::string list;
  for (const std::string& p : pairs) list += (list.empty() ? "" : ", ") + p;
  if (pair.empty() && pairs.size() > 1) {
    throw BadRecording("holds several pairs (" + list + "): choose one with --pair NAME");
  }
  if (found != 0) return found;
  if (!pair.empty() && !pairs.empty()) {
    throw BadRecording(std::string("no ") + topic + " channel of pair " + pair +
                       " (pairs: " + list + ")");
  }
  // A recorder of every pair makes a pair's channels once it sees the pair: a recording of no
  // pair has none.
  throw BadRecording(std::string("no ") + topic +
                     " messages (no channel: no pair recorded, or not a teleop_record recording)");
}

/// The master's (0) and the slave's (1) telemetry streams of a file.
void initStreams(Stream (&streams)[2]) {
  streams[0].topic = dds::topics::kMasterTelemetry;
  streams[0].node = "master";
  streams[1].topic = dds::topics::kSlaveTelemetry;
  streams[1].node = "slave";
}

/// Which stream a message's channel feeds: 0 none, 1 master, 2 slave. A recovered file's
/// channels are found as the scan reaches them (it decodes each chunk once), so each channel is
/// classified when its first message is seen (`role` remembers it).
int roleOf(const mcap::Reader& r, std::uint16_t channel_id, const std::string& pair,
           Stream (&streams)[2], std::map<std::uint16_t, int>& role) {
  auto it = role.find(channel_id);
  if (it == role.end()) {
    const mcap::Channel& ch = r.channels().at(channel_id);
    int k = 0;
    for (int i = 0; i < 2; ++i) {
      if (!isTopic(ch, streams[i].topic)) continue;
      streams[i].channel = telemetryChannel(r, streams[i].topic, pair);
      streams[i].ros2 = ros2Channel(r, streams[i].channel);
      if (streams[i].channel == channel_id) k = i + 1;
    }
    it = role.emplace(channel_id, k).first;
  }
  return it->second;
}

/// Pass 1 of a file: each stream's channel (of `pair`), count, sessions, order, axes and clock.
void firstPass(mcap::Reader& r, const std::string& pair, Stream (&streams)[2],
               TelemetryDecoder& decoder) {
  msg::Telemetry t;
  mcap::Message m;
  std::map<std::uint16_t, int> role;
  while (r.next(m)) {
    const int k = roleOf(r, m.channel_id, pair, streams, role);
    if (k == 0) continue;
    Stream& s = streams[k - 1];
    decoder.decode(m, s.topic, t, s.ros2);
    s.add(t);
  }
  for (Stream& s : streams) {
    s.channel = telemetryChannel(r, s.topic, pair);
    s.ros2 = ros2Channel(r, s.channel);
  }
}

}  // namespace

namespace {

/// After every message was counted: one session per node, in tick order, the same axes; the
/// period (`period_s` > 0: given; else from the stamps) into `out`.
void checkStreams(const Stream (&streams)[2], double period_s, ExportSummary& out) {
  for (const Stream& s : streams) {
    if (s.count == 0) throw BadRecording(std::string("no ") + s.topic + " messages");
    if (s.sessions.size() > 1) {
      throw BadRecording(std::string(s.topic) + " holds " + std::to_string(s.sessions.size()) +
                         " sessions (several " + s.node + " runs); export needs one run");
    }
    if (!s.ordered) throw BadRecording(std::string(s.topic) + " is not in tick order");
  }
  if (streams[0].axes != streams[1].axes) {
    throw BadRecording("master and slave telemetry have different axis counts");
  }
  out.axes = streams[0].axes;
  out.period_from = "--period";
  if (period_s <= 0.0) {
    if (streams[0].lockstep && streams[1].lockstep && streams[0].lockstep_period_ns != 0 &&
        streams[0].lockstep_period_ns == streams[1].lockstep_period_ns) {
      period_s = static_cast<double>(streams[0].lockstep_period_ns) / 1e9;
      out.period_from = "lock-step stamps";
    } else {
      // Real time: stamps are each tick's CLOCK_MONOTONIC wake-up, on absolute deadlines
      // k * period plus the wake-up lateness. The least-squares slope of stamp against tick,
      // rounded to the microsecond, is the period: a late first tick or a stall moves it by
      // nanoseconds (mean or median spacings of a noisy VM were off by a microsecond).
      const Stream& s = streams[0].fit_n >= streams[1].fit_n ? streams[0] : streams[1];
      const double var_k = s.fit_kk - s.fit_k * s.fit_k / s.fit_n;
      if (s.fit_n < 2.0 || !(var_k > 0.0)) {
        throw BadRecording("cannot infer the control period from a single tick: give --period");
      }
      const double slope_ns = (s.fit_kt - s.fit_k * s.fit_t / s.fit_n) / var_k;
      const double us = std::round(slope_ns / 1000.0);
      if (!(us >= 1.0)) {
        throw BadRecording("cannot infer the control period from the stamps: give --period");
      }
      period_s = us * 1000.0 / 1e9;
      out.period_from = "real-time stamps";
    }
  }
  out.period_s = period_s;
}

/// Joins the two tick-ordered streams on the tick (rows only one node has are dropped, as
/// scripts/merge_node_csv.py does).
class Joiner {
 public:
  Joiner(int axes, double period_s, ExportSummary& out,
         const std::function<void(const telemetry::TelemetryRow&)>& on_row)
      : axes_(axes),
        period_s_(period_s),
        out_(out),
        on_row_(on_row),
        row_(telemetry::TelemetryRow::zeros(axes)) {}

  void add(int k, const msg::Telemetry& t) {
    pending_[k].push_back(halfOf(t, k == 0));
    while (!pending_[0].empty() && !pending_[1].empty()) {
      const Half& a = pending_[0].front();
      const Half& b = pending_[1].front();
      if (a.seq == b.seq) {
        fillRow(a, b, axes_, period_s_, row_);
        on_row_(row_);
        if (out_.rows == 0) out_.first_tick = a.seq;
        out_.last_tick = a.seq;
        ++out_.rows;
        pending_[0].pop_front();
        pending_[1].pop_front();
      } else if (a.seq < b.seq) {
        pending_[0].pop_front();
      } else {
        pending_[1].pop_front();
      }
    }
  }

 private:
  int axes_;
  double period_s_;
  ExportSummary& out_;
  const std::function<void(const telemetry::TelemetryRow&)>& on_row_;
  telemetry::TelemetryRow row_;
  std::deque<Half> pending_[2];
};

}  // namespace

ExportSummary exportRows(
    const std::string& path, double period_s, const std::string& pair,
    const std::function<void(const telemetry::TelemetryRow&)>& on_row,
    const std::function<void(bool master, const msg::Telemetry&)>& on_telemetry) {
  mcap::Reader r(path);
  Stream streams[2];
  initStreams(streams);
  TelemetryDecoder decoder;
  // Pass 1: one session per node, in tick order, the axis count and the clock of the stamps.
  firstPass(r, pair, streams, decoder);
  ExportSummary out;
  checkStreams(streams, period_s, out);
  // Pass 2: the join.
  Joiner join(out.axes, out.period_s, out, on_row);
  r.rewind();
  msg::Telemetry t;
  mcap::Message m;
  while (r.next(m)) {
    for (int k = 0; k < 2; ++k) {
      if (m.channel_id != streams[k].channel) continue;
      decoder.decode(m, streams[k].topic, t, streams[k].ros2);
      if (on_telemetry) on_telemetry(k == 0, t);
      join.add(k, t);
    }
  }
  out.complete = r.complete();
  return out;
}

ExportSummary readOnePass(
    const std::string& path, double period_s, const std::string& pair,
    const std::function<void(const telemetry::TelemetryRow&)>& on_row,
    const std::function<void(bool master, const msg::Telemetry&)>& on_telemetry) {
  mcap::Reader r(path);
  Stream streams[2];
  initStreams(streams);
  TelemetryDecoder decoder;
  ExportSummary out;
  msg::Telemetry t;
  mcap::Message m;
  std::map<std::uint16_t, int> role;
  std::optional<Joiner> join;
  while (r.next(m)) {
    const int role_k = roleOf(r, m.channel_id, pair, streams, role);
    if (role_k == 0) continue;
    const int k = role_k - 1;
    decoder.decode(m, streams[k].topic, t, streams[k].ros2);
    streams[k].add(t);
    if (on_telemetry) on_telemetry(k == 0, t);
    // The row's time is its tick until the period is known (checkStreams, at the end).
    if (!join) join.emplace(t.axes(), 1.0, out, on_row);
    join->add(k, t);
  }
  for (Stream& s : streams) s.channel = telemetryChannel(r, s.topic, pair);
  checkStreams(streams, period_s, out);
  out.complete = r.complete();
  return out;
}

}  // namespace teleop::record
