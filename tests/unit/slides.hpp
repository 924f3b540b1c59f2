// SPDX-License-Identifier: Apache-2.0
// A Cartesian robot for closed-form task-space tests: three slides along x, y, z, so the tool is
// q and its Jacobian [I; 0].
#pragma once

#include "teleop/core/kinematics.hpp"

namespace teleop::test {

class Slides final : public core::KinematicsModel {
 public:
  Slides() : KinematicsModel(3) {}
  void update(const core::JointVector& q) override {
    position_m_ = q.head<3>();
    jacobian_.setZero(6, 3);
    jacobian_.topRows<3>().setIdentity();
  }
};

}  // namespace teleop::test
