// SPDX-License-Identifier: Apache-2.0
#include "teleop/dds/convert.hpp"

#include "teleop/core/task_mapping.hpp"

#include <array>
#include <cmath>

namespace teleop::dds {

static_assert(kMaxFollowState ==
                      static_cast<unsigned>(core::TaskSpaceMapping::State::kCannotFollow) &&
                  kMaxFollowReason ==
                      static_cast<unsigned>(core::TaskSpaceMapping::Reason::kSlaveCannotReach),
              "the wire's follow state and reason bounds are the mapping's last enumerators");

namespace {

/// The worse of the two faults over the first `axes` values: non-finite, then out of range.
template <class Array>
SampleCheck values(const Array& a, int axes) {
  SampleCheck r = SampleCheck::kOk;
  for (int i = 0; i < axes; ++i) {
    const double v = a[static_cast<std::size_t>(i)];
    if (!std::isfinite(v)) return SampleCheck::kNonFinite;
    if (std::abs(v) > kMaxWireMagnitude) r = SampleCheck::kOutOfRange;
  }
  return r;
}

template <class... Arrays>
SampleCheck allValues(int axes, const Arrays&... arrays) {
  SampleCheck r = SampleCheck::kOk;
  for (const SampleCheck c : {values(arrays, axes)...}) {
    if (c == SampleCheck::kNonFinite) return c;
    if (c == SampleCheck::kOutOfRange) r = c;
  }
  return r;
}

template <class Array>
void get(const Array& a, int axes, core::AxisVector& v) {
  for (int i = 0; i < axes; ++i) v[i] = a[static_cast<std::size_t>(i)];
}

/// Every value of a fixed-size array (a tool's 3 or 4, not an axis vector's first `axes`).
template <class Array>
SampleCheck whole(const Array& a) {
  return values(a, static_cast<int>(a.size()));
}

/// The worse of two checks.
SampleCheck worse(SampleCheck a, SampleCheck b) {
  if (a == SampleCheck::kNonFinite || b == SampleCheck::kNonFinite) return SampleCheck::kNonFinite;
  if (a == SampleCheck::kOutOfRange || b == SampleCheck::kOutOfRange)
    return SampleCheck::kOutOfRange;
  return SampleCheck::kOk;
}

/// A tool's orientation: a unit quaternion as sent (its norm far from 1 is corruption).
SampleCheck orientation(const std::array<double, 4>& q) {
  const SampleCheck c = whole(q);
  if (c != SampleCheck::kOk) return c;
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  return n2 > 0.25 && n2 < 4.0 ? SampleCheck::kOk : SampleCheck::kOutOfRange;
}

/// The task-space fields of a master sample (all of them, valid or not: garbage is never copied).
SampleCheck tool(const msg::MasterState& s) {
  SampleCheck r = worse(whole(s.tool_position_m()), whole(s.tool_velocity_m_per_s()));
  const double scale = s.position_scale();
  if (!std::isfinite(scale)) return SampleCheck::kNonFinite;
  if (s.tool_valid()) {
    r = worse(r, orientation(s.tool_orientation_wxyz()));
    if (!(scale >= kMinPositionScale && scale <= kMaxPositionScale))
      r = worse(r, SampleCheck::kOutOfRange);
  } else {
    r = worse(r, whole(s.tool_orientation_wxyz()));
  }
  return r;
}

SampleCheck tool(const msg::SlaveState& s) {
  SampleCheck r = worse(worse(whole(s.render_force_N()), whole(s.tool_position_m())),
                        worse(whole(s.tool_target_m()), whole(s.wrench_hat())));
  if (s.tool_valid()) {
    r = worse(r, orientation(s.tool_orientation_wxyz()));
    if (s.follow_state() > kMaxFollowState || s.follow_reason() > kMaxFollowReason) {
      r = worse(r, SampleCheck::kOutOfRange);
    }
  } else {
    r = worse(r, whole(s.tool_orientation_wxyz()));
  }
  return r;
}

Eigen::Vector3d vector3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
Eigen::Quaterniond quaternion(const std::array<double, 4>& a) {
  return Eigen::Quaterniond(a[0], a[1], a[2], a[3]);
}

}  // namespace

bool validCommand(const msg::OperatorCommand& c) {
  const unsigned known = kCommandFollow | kCommandClutch | kCommandScale;
  if (c.fields() == 0 || (c.fields() & ~known) != 0) return false;
  if ((c.fields() & kCommandScale) == 0) return true;
  const double s = c.position_scale();
  return std::isfinite(s) && s >= kMinPositionScale && s <= kMaxPositionScale;
}

SampleCheck check(const msg::MasterState& s, int axes) {
  if (s.axes() != axes) return SampleCheck::kWrongAxes;
  return worse(
      allValues(axes, s.position_hat_m(), s.velocity_hat_m_per_s(), s.human_force_hat_N(),
                s.injection_m_per_s2(), s.env_force_hat_echo_N(), s.energy_in_J(), s.wave()),
      tool(s));
}

SampleCheck check(const msg::SlaveState& s, int axes) {
  if (s.axes() != axes) return SampleCheck::kWrongAxes;
  return worse(allValues(axes, s.env_force_hat_N(), s.position_hat_m(), s.velocity_hat_m_per_s(),
                         s.energy_in_J(), s.wave()),
               tool(s));
}

void toWire(const core::MasterToSlave& in, std::int64_t stamp_ns, std::uint32_t session,
            msg::MasterState& out) {
  out.seq(in.seq);
  out.stamp_ns(stamp_ns);
  out.session(session);
  out.axes(static_cast<std::uint8_t>(in.position_hat_m.size()));
  put(in.position_hat_m, out.position_hat_m());
  put(in.velocity_hat_m_per_s, out.velocity_hat_m_per_s());
  put(in.human_force_hat_N, out.human_force_hat_N());
  put(in.injection_m_per_s2, out.injection_m_per_s2());
  put(in.env_force_hat_echo_N, out.env_force_hat_echo_N());
  out.echo_seq(in.echo_seq);
  out.echo_valid(in.echo_valid);
  put(in.energy_in_J, out.energy_in_J());
  out.echo_stamp_ns(in.echo_stamp_ns);
  out.echo_arrival_ns(in.echo_arrival_ns);
  put(in.wave, out.wave());
  const core::MasterTool& t = in.tool;
  out.tool_valid(t.valid);
  put3(t.position_m, out.tool_position_m());
  putQuaternion(t.orientation, out.tool_orientation_wxyz());
  put3(t.velocity_m_per_s, out.tool_velocity_m_per_s());
  out.follow_enabled(t.enabled);
  out.clutch(t.clutch);
  out.position_scale(t.position_scale);
}

void toWire(const core::SlaveToMaster& in, std::int64_t stamp_ns, std::uint32_t session,
            msg::SlaveState& out) {
  out.seq(in.seq);
  out.stamp_ns(stamp_ns);
  out.session(session);
  out.axes(static_cast<std::uint8_t>(in.env_force_hat_N.size()));
  put(in.env_force_hat_N, out.env_force_hat_N());
  put(in.position_hat_m, out.position_hat_m());
  put(in.velocity_hat_m_per_s, out.velocity_hat_m_per_s());
  put(in.energy_in_J, out.energy_in_J());
  out.echo_seq(in.echo_seq);
  out.echo_valid(in.echo_valid);
  out.echo_stamp_ns(in.echo_stamp_ns);
  out.echo_arrival_ns(in.echo_arrival_ns);
  put(in.wave, out.wave());
  const core::SlaveTool& t = in.tool;
  out.tool_valid(t.valid);
  put3(t.render_force_N, out.render_force_N());
  out.follow_state(t.follow_state);
  out.follow_reason(t.reason);
  put3(t.position_m, out.tool_position_m());
  putQuaternion(t.orientation, out.tool_orientation_wxyz());
  put3(t.target_m, out.tool_target_m());
  for (std::size_t i = 0; i < 6; ++i)
    out.wrench_hat()[i] = t.wrench_hat[static_cast<Eigen::Index>(i)];
}

void fromWire(const msg::MasterState& in, int axes, core::MasterToSlave& out) {
  out.valid = true;
  out.seq = in.seq();
  out.stamp_s = static_cast<double>(in.stamp_ns()) * 1e-9;
  get(in.position_hat_m(), axes, out.position_hat_m);
  get(in.velocity_hat_m_per_s(), axes, out.velocity_hat_m_per_s);
  get(in.human_force_hat_N(), axes, out.human_force_hat_N);
  get(in.injection_m_per_s2(), axes, out.injection_m_per_s2);
  get(in.env_force_hat_echo_N(), axes, out.env_force_hat_echo_N);
  out.echo_seq = in.echo_seq();
  out.echo_valid = in.echo_valid();
  get(in.energy_in_J(), axes, out.energy_in_J);
  out.wire_stamp_ns = in.stamp_ns();
  out.echo_stamp_ns = in.echo_stamp_ns();
  out.echo_arrival_ns = in.echo_arrival_ns();
  get(in.wave(), axes, out.wave);
  core::MasterTool& t = out.tool;
  t.valid = in.tool_valid();
  t.position_m = vector3(in.tool_position_m());
  t.orientation = quaternion(in.tool_orientation_wxyz());
  t.velocity_m_per_s = vector3(in.tool_velocity_m_per_s());
  t.enabled = in.follow_enabled();
  t.clutch = in.clutch();
  t.position_scale = in.position_scale();
}

void fromWire(const msg::SlaveState& in, int axes, core::SlaveToMaster& out) {
  out.valid = true;
  out.seq = in.seq();
  out.stamp_s = static_cast<double>(in.stamp_ns()) * 1e-9;
  get(in.env_force_hat_N(), axes, out.env_force_hat_N);
  get(in.position_hat_m(), axes, out.position_hat_m);
  get(in.velocity_hat_m_per_s(), axes, out.velocity_hat_m_per_s);
  get(in.energy_in_J(), axes, out.energy_in_J);
  out.wire_stamp_ns = in.stamp_ns();
  out.echo_seq = in.echo_seq();
  out.echo_valid = in.echo_valid();
  out.echo_stamp_ns = in.echo_stamp_ns();
  out.echo_arrival_ns = in.echo_arrival_ns();
  get(in.wave(), axes, out.wave);
  core::SlaveTool& t = out.tool;
  t.valid = in.tool_valid();
  t.render_force_N = vector3(in.render_force_N());
  t.follow_state = in.follow_state();
  t.reason = in.follow_reason();
  t.position_m = vector3(in.tool_position_m());
  t.orientation = quaternion(in.tool_orientation_wxyz());
  t.target_m = vector3(in.tool_target_m());
  for (std::size_t i = 0; i < 6; ++i)
    t.wrench_hat[static_cast<Eigen::Index>(i)] = in.wrench_hat()[i];
}

}  // namespace teleop::dds
