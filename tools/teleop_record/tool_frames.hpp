// SPDX-License-Identifier: Apache-2.0
// A task-space pair's tools as Foxglove frame transforms (docs/task_space.md): from each node's
// telemetry, the recorder derives a foxglove.FrameTransforms message (JSON) on the channel
// teleop/tool_frames, recorded and served to the live view, so Foxglove's 3D panel shows both
// tools moving. The frames:
//   world -> slave_base    identity: the slave's base is the scene's origin
//   slave_base -> slave_tool, slave_base -> slave_target   the measured tool, the mapped target
//   world -> master_base   a display offset (kMasterDisplayOffsetY_m), the two devices side by
//                          side (their base frames are unrelated; the registration is the
//                          mapping's, not a place)
//   master_base -> master_tool
// The target frame carries the tool's orientation (the telemetry has the target's position).
#pragma once

#include <cinttypes>
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "teleop.h"

namespace teleop::record {

inline constexpr const char* kToolFramesTopic = "teleop/tool_frames";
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
  for (const double v : t.tool_position_m()) {
    if (!(v == v) || v > 1e6 || v < -1e6) return 0;  // not finite, or beyond the wire's bound
  }
  for (const double v : t.tool_target_m()) {
    if (!(v == v) || v > 1e6 || v < -1e6) return 0;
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

}  // namespace teleop::record
