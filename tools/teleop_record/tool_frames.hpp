// SPDX-License-Identifier: Apache-2.0
// A task-space pair's tools as Foxglove frame transforms (docs/task_space.md): from each node's
// telemetry, the recorder derives a foxglove.FrameTransforms message (JSON) on the channels
// teleop/master_tool_frames and teleop/slave_tool_frames, recorded and served to the live view,
// so Foxglove's 3D panel shows both tools moving. The channels appear with the first task-space
// telemetry sample (a joint-space recording has none). The frames:
//   world -> slave_base    identity: the slave's base is the scene's origin
//   slave_base -> slave_tool, slave_base -> slave_target   the measured tool, the mapped target
//   world -> master_base   a display offset (kMasterDisplayOffsetY_m), the two devices side by
//                          side (their base frames are unrelated; the registration is the
//                          mapping's, not a place)
//   master_base -> master_tool
// The target frame carries the tool's orientation (the telemetry has the target's position).
#pragma once

#include <array>
#include <cinttypes>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>

#include "live_feed.hpp"
#include "teleop.h"
#include "teleop/dds/convert.hpp"
#include "teleop/mcap/writer.hpp"

namespace teleop::record {

inline constexpr const char* kMasterToolFramesTopic = "teleop/master_tool_frames";
inline constexpr const char* kSlaveToolFramesTopic = "teleop/slave_tool_frames";
inline constexpr const char* kFrameTransformsSchemaName = "foxglove.FrameTransforms";
/// Where the master's base is drawn, world frame: beside the slave's workspace.
inline constexpr double kMasterDisplayOffsetY_m = -0.5;
/// The largest message toolFramesJson writes (three transforms of bounded numbers).
inline constexpr std::size_t kMaxToolFramesBytes = 1024;

/// The JSON Schema of foxglove.FrameTransforms (Foxglove's field table: an array of transforms,
/// each a timestamp, parent and child frame ids, a translation and a rotation quaternion).
inline constexpr const char* kFrameTransformsSchema = R"({
  "title": "foxglove.FrameTransforms",
  "type": "object",
  "properties": {
    "transforms": {
      "type": "array",
      "items": {
        "type": "object",
        "properties": {
          "timestamp": {"type": "object", "properties": {
            "sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0}}},
          "parent_frame_id": {"type": "string"},
          "child_frame_id": {"type": "string"},
          "translation": {"type": "object", "properties": {
            "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}},
          "rotation": {"type": "object", "properties": {
            "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"},
            "w": {"type": "number"}}}
        }
      }
    }
  }
})";

namespace detail {

/// One transform's JSON at `out + used`; returns the new length, or `size` (full) on overflow.
inline std::size_t appendTransform(char* out, std::size_t size, std::size_t used, bool first,
                                   std::uint64_t ns, const char* parent, const char* child,
                                   const double (&p)[3], const double (&q_wxyz)[4]) {
  if (used >= size) return size;
  const int n = std::snprintf(
      out + used, size - used,
      "%s{\"timestamp\":{\"sec\":%" PRIu64 ",\"nsec\":%" PRIu64
      "},\"parent_frame_id\":\"%s\",\"child_frame_id\":\"%s\",\"translation\":{\"x\":%.9g,"
      "\"y\":%.9g,\"z\":%.9g},\"rotation\":{\"x\":%.9g,\"y\":%.9g,\"z\":%.9g,\"w\":%.9g}}",
      first ? "" : ",", ns / 1000000000U, ns % 1000000000U, parent, child, p[0], p[1], p[2],
      q_wxyz[1], q_wxyz[2], q_wxyz[3], q_wxyz[0]);
  if (n < 0 || static_cast<std::size_t>(n) >= size - used) return size;
  return used + static_cast<std::size_t>(n);
}

/// A quaternion the viewer can use: the sample's if it has a sensible norm, else identity (a
/// checked sample always has one; this keeps a zero one of a joint-space node out of the JSON).
inline void unitOrIdentity(const std::array<double, 4>& in, double (&q)[4]) {
  const double n2 = in[0] * in[0] + in[1] * in[1] + in[2] * in[2] + in[3] * in[3];
  const bool ok = n2 > 0.25 && n2 < 4.0;
  for (std::size_t i = 0; i < 4; ++i) q[i] = ok ? in[i] : (i == 0 ? 1.0 : 0.0);
}

}  // namespace detail

/// The transforms of one telemetry sample (a task-space node's; see above) as a
/// foxglove.FrameTransforms JSON message into `out`, stamped `log_time_ns`. Returns its length,
/// or 0: the sample is not on the task-space path, a value is not finite, or it does not fit.
/// Does not allocate.
inline std::size_t toolFramesJson(const msg::Telemetry& t, std::uint64_t log_time_ns, char* out,
                                  std::size_t size) {
  if (!t.task_space() || size < 32) return 0;
  // Not finite, or beyond the wire's bound: nothing (the JSON holds what a viewer can draw).
  for (const auto* a : {&t.tool_position_m(), &t.tool_target_m()}) {
    for (const double v : *a) {
      if (!std::isfinite(v) || std::abs(v) > dds::kMaxWireMagnitude) return 0;
    }
  }
  const bool master = t.role() == msg::Role::MASTER;
  const double identity[4] = {1.0, 0.0, 0.0, 0.0};
  double q[4];
  detail::unitOrIdentity(t.tool_orientation_wxyz(), q);
  const double base[3] = {0.0, master ? kMasterDisplayOffsetY_m : 0.0, 0.0};
  const double tool[3] = {t.tool_position_m()[0], t.tool_position_m()[1], t.tool_position_m()[2]};
  std::size_t used = static_cast<std::size_t>(std::snprintf(out, size, "{\"transforms\":["));
  used = detail::appendTransform(out, size, used, true, log_time_ns, "world",
                                 master ? "master_base" : "slave_base", base, identity);
  used = detail::appendTransform(out, size, used, false, log_time_ns,
                                 master ? "master_base" : "slave_base",
                                 master ? "master_tool" : "slave_tool", tool, q);
  if (!master) {
    const double target[3] = {t.tool_target_m()[0], t.tool_target_m()[1], t.tool_target_m()[2]};
    used = detail::appendTransform(out, size, used, false, log_time_ns, "slave_base",
                                   "slave_target", target, q);
  }
  if (used + 3 > size) return 0;
  used += static_cast<std::size_t>(std::snprintf(out + used, size - used, "]}"));
  return used;
}

/// One pair's two frame channels, on the writer thread: added to the recording (and the live
/// view) with the first task-space telemetry sample of each side, then one message per sample.
class ToolFrames {
 public:
  /// Before the first sample: where the schema ids live (shared by the recording's pairs), the
  /// live view (null: none), each channel's topic in the recording and in the live view, and
  /// the metadata of the pair's channels.
  void prepare(std::map<std::string, std::uint16_t>* schema_ids, live::LiveFeed* live,
               const std::array<std::string, 2>& topics,
               const std::array<std::string, 2>& live_topics,
               std::map<std::string, std::string> metadata) {
    schema_ids_ = schema_ids;
    live_ = live;
    topics_ = topics;
    live_topics_ = live_topics;
    metadata_ = std::move(metadata);
  }

  /// The frames of one telemetry sample, if it is a task-space node's.
  void write(mcap::Writer& writer, const msg::Telemetry& t, std::uint64_t log_time_ns) {
    if (schema_ids_ == nullptr || !t.task_space()) return;
    const std::size_t side = t.role() == msg::Role::MASTER ? 0 : 1;
    const std::size_t n = toolFramesJson(t, log_time_ns, buffer_.data(), buffer_.size());
    if (n == 0) return;
    Channel& c = channels_[side];
    if (c.id == 0) add(writer, side);
    writer.write(c.id, ++c.sequence, log_time_ns, log_time_ns, buffer_.data(), n);
    if (live_ != nullptr && c.live_id != 0) {
      live_->offer(c.live_id, log_time_ns, static_cast<std::int64_t>(log_time_ns),
                   reinterpret_cast<const std::uint8_t*>(buffer_.data()), n);
    }
  }

 private:
  struct Channel {
    std::uint16_t id = 0;
    std::uint32_t live_id = 0;
    std::uint32_t sequence = 0;
  };

  void add(mcap::Writer& writer, std::size_t side) {
    auto it = schema_ids_->find(kFrameTransformsSchemaName);
    if (it == schema_ids_->end()) {
      it = schema_ids_
               ->emplace(kFrameTransformsSchemaName,
                         writer.addSchema(kFrameTransformsSchemaName, "jsonschema",
                                          kFrameTransformsSchema))
               .first;
    }
    std::map<std::string, std::string> metadata = metadata_;
    metadata["teleop_topic"] = side == 0 ? kMasterToolFramesTopic : kSlaveToolFramesTopic;
    metadata["derived_from"] = side == 0 ? "teleop/master_telemetry" : "teleop/slave_telemetry";
    channels_[side].id = writer.addChannel(it->second, topics_[side], "json", metadata);
    if (live_ != nullptr) {
      live::ChannelInfo info;
      info.topic = live_topics_[side];
      info.encoding = "json";
      info.schema_name = kFrameTransformsSchemaName;
      info.schema = kFrameTransformsSchema;
      info.schema_encoding = "jsonschema";
      channels_[side].live_id = live_->addChannel(info, kMaxToolFramesBytes);
    }
  }

  std::map<std::string, std::uint16_t>* schema_ids_ = nullptr;
  live::LiveFeed* live_ = nullptr;
  std::array<std::string, 2> topics_, live_topics_;
  std::map<std::string, std::string> metadata_;
  std::array<Channel, 2> channels_{};
  std::array<char, kMaxToolFramesBytes> buffer_{};
};

}  // namespace teleop::record
