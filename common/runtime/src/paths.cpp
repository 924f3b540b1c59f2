// Where the nodes find their default DDS profiles.
#include <string>

#include "teleop/runtime/node.hpp"

namespace teleop::runtime {

std::string defaultDdsProfile() { return TELEOP_DDS_CONFIG_DIR "/loopback.xml"; }
std::string defaultDdsQos() { return TELEOP_DDS_CONFIG_DIR "/qos.xml"; }

}  // namespace teleop::runtime
