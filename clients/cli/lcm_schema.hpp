#pragma once
// The run-time LCM schema model lives in msgs/ (the daemon's checked decode uses it too).
#include "msgs/lcm_schema.hpp"

namespace tunesim::cli {
using msgs::lcm_is_primitive;
using msgs::LcmConstant;
using msgs::LcmDimension;
using msgs::LcmMember;
using msgs::LcmSchema;
using msgs::LcmStruct;
using msgs::tunesim_schema;
}  // namespace tunesim::cli
