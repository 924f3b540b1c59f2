# SPDX-License-Identifier: Apache-2.0
# The operator's run-time controls of a task-space pair (topic /teleop/operator_command, DDS
# rt/teleop/operator_command), from teleop_ctl to the master_node. The same fields, in the same
# order, as teleop::msg::OperatorCommand in idl/teleop.idl. A field applies only when its bit is
# in `fields`: 1 follow_enabled, 2 clutch, 4 position_scale (in [1e-3, 1e3]).

uint8 fields
bool follow_enabled             # false: hold (the slave holds its pose)
bool clutch                     # true: clutched (the slave holds, the master is free)
float64 position_scale          # applied with a re-anchor: nothing jumps
