#pragma once
// The renderer's FrameParams a FRAME_REQUEST asks for (validated by validate_frame_params).
#include <tunesim/frame_request_t.hpp>

#include "sim_server/render/frame_service.hpp"

namespace tunesim::app {

FrameParams frame_params_from(const tunesim::frame_request_t& r);

}  // namespace tunesim::app
