// SPDX-License-Identifier: Apache-2.0
// Between the wire types (idl/teleop.idl) and the core's messages, with validation: a sample
// with the wrong axis count or a non-finite value is rejected, never used.
#pragma once

#include <array>
#include <cstddef>
#include <tuple>
#include <type_traits>

#include "teleop.h"
#include "teleop/core/messages.hpp"

namespace teleop::dds {

static_assert(teleop::msg::MAX_AXES == core::kMaxAxes, "IDL MAX_AXES must equal kMaxAxes");

/// Why a received sample was rejected.
enum class SampleCheck { kOk, kWrongAxes, kNonFinite, kOutOfRange };

/// Largest magnitude a received value may have (SI units: m, m/s, m/s^2, N). No haptic device
/// or arm gets near it; a larger finite value is corruption or an attack, and would wreck the
/// observers and controllers as surely as a NaN.
inline constexpr double kMaxWireMagnitude = 1e6;

/// The task-space fields' bounds (core::MasterTool, core::SlaveTool): the operator's position
/// scale, and the follow state and reason enumerations (core::TaskSpaceMapping).
inline constexpr double kMinPositionScale = 1e-3;
inline constexpr double kMaxPositionScale = 1e3;
inline constexpr unsigned kMaxFollowState = 4;
inline constexpr unsigned kMaxFollowReason = 5;

/// msg::OperatorCommand's `fields` bits.
inline constexpr std::uint8_t kCommandFollow = 1;
inline constexpr std::uint8_t kCommandClutch = 2;
inline constexpr std::uint8_t kCommandScale = 4;
/// An operator command the master may apply: one or more known bits, and with kCommandScale a
/// scale in [kMinPositionScale, kMaxPositionScale].
[[nodiscard]] bool validCommand(const msg::OperatorCommand& c);

SampleCheck check(const msg::MasterState& s, int axes);
SampleCheck check(const msg::SlaveState& s, int axes);

/// Ticks a lock-step batch can carry (idl/teleop.idl MasterStateBatch, SlaveStateBatch,
/// TelemetryBatch).
inline constexpr int kMaxBatchTicks = 32;
template <class Batch>
inline constexpr bool kBatchSizeMatches =
    std::tuple_size<std::remove_reference_t<decltype(Batch{}.ticks())>>::value ==
    static_cast<std::size_t>(kMaxBatchTicks);
static_assert(kBatchSizeMatches<msg::MasterStateBatch> && kBatchSizeMatches<msg::SlaveStateBatch> &&
                  kBatchSizeMatches<msg::TelemetryBatch>,
              "IDL batch size must equal kMaxBatchTicks");

/// A batch's tick count is valid: 1..kMaxBatchTicks. Its ticks are checked one by one, with
/// check(): one bad tick does not spoil the others.
template <class Batch>
bool validCount(const Batch& b) {
  return b.count() >= 1 && b.count() <= kMaxBatchTicks;
}

/// An axis vector into a wire array of MAX_AXES: the first axes, zeros after them (so nothing
/// from a previous sample survives in the unused tail).
template <class Array>
void put(const core::AxisVector& v, Array& a) {
  a.fill(0.0);
  for (int i = 0; i < v.size(); ++i) a[static_cast<std::size_t>(i)] = v[i];
}

/// A 3-vector into a wire array of 3, and a quaternion into one of 4 as (w, x, y, z): the
/// task-space fields (the tool's position, force, orientation).
inline void put3(const Eigen::Vector3d& v, std::array<double, 3>& a) {
  for (std::size_t i = 0; i < 3; ++i) a[i] = v[static_cast<Eigen::Index>(i)];
}
inline void putQuaternion(const Eigen::Quaterniond& q, std::array<double, 4>& a) {
  a = {q.w(), q.x(), q.y(), q.z()};
}

/// Core -> wire. `stamp_ns` is the sender's clock; `session` identifies the sender's run.
void toWire(const core::MasterToSlave& in, std::int64_t stamp_ns, std::uint32_t session,
            msg::MasterState& out);
void toWire(const core::SlaveToMaster& in, std::int64_t stamp_ns, std::uint32_t session,
            msg::SlaveState& out);

/// Wire -> core, for a sample that passed check(). `out` must be sized to `axes`.
void fromWire(const msg::MasterState& in, int axes, core::MasterToSlave& out);
void fromWire(const msg::SlaveState& in, int axes, core::SlaveToMaster& out);

}  // namespace teleop::dds
