// Between the wire types (idl/teleop.idl) and the core's messages, with validation: a sample
// with the wrong axis count or a non-finite value is rejected, never used.
#pragma once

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

SampleCheck check(const msg::MasterState& s, int axes);
SampleCheck check(const msg::SlaveState& s, int axes);

/// Core -> wire. `stamp_ns` is the sender's clock; `session` identifies the sender's run.
void toWire(const core::MasterToSlave& in, std::int64_t stamp_ns, std::uint32_t session,
            msg::MasterState& out);
void toWire(const core::SlaveToMaster& in, std::int64_t stamp_ns, std::uint32_t session,
            msg::SlaveState& out);

/// Wire -> core, for a sample that passed check(). `out` must be sized to `axes`.
void fromWire(const msg::MasterState& in, int axes, core::MasterToSlave& out);
void fromWire(const msg::SlaveState& in, int axes, core::SlaveToMaster& out);

}  // namespace teleop::dds
