// SPDX-License-Identifier: Apache-2.0
// teleop::config internals: the reader of the `task_space` section (task_space.cpp).
#pragma once

#include <string>

#include "teleop/config/config.hpp"
#include "yaml_reader.hpp"

namespace teleop::config::detail {

/// The rigid_body models of both sides (their `dynamics.mjcf`, resolved; empty: none).
struct TaskSpaceModels {
  std::string master_mjcf;
  std::string slave_mjcf;
};

/// `task_space`: the task-space path into both sides' configs (docs/task_space.md).
void readTaskSpace(MapReader& top, const TaskSpaceModels& models, SystemConfig& cfg);

}  // namespace teleop::config::detail
