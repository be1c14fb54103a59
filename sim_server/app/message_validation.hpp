#pragma once
// Boundary checks of what clients send: decoding that never throws or over-allocates, and
// validation whose errors name the message field, the value and the allowed range
// (e.g. "input_t.throttle = 1.5 out of range [0, 1]"): Result<void>, ok or the Error.
#include <cstddef>
#include <cstdint>
#include <string>

#include <tunesim/frame_request_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/request_t.hpp>

#include "sim_server/util/result.hpp"

namespace tunesim::app {

// The wire limits are the schemas' constants (request_t::MAX_STEP_COUNT, input_t::MAX_EVENTS, ...).
constexpr size_t kMaxClientIdChars = tunesim::request_t::MAX_CLIENT_ID_CHARS;
constexpr size_t kMaxEventsPerTick = 255;  // what one tick's history record holds

// Decoders: an Error for undecodable, truncated or trailing bytes, or a length beyond the schema's
// limit (counted as malformed); all go through transport::decode_message's checked path.
Result<void> decode_input(const uint8_t* data, size_t size, tunesim::input_t& out);
Result<void> decode_request(const uint8_t* data, size_t size, tunesim::request_t& out);
Result<void> decode_frame_request(const uint8_t* data, size_t size, tunesim::frame_request_t& out);

Result<void> validate_client_id(const std::string& message, const std::string& client_id);
// Values are checked only where value_mask selects them; events always.
Result<void> validate_input(const tunesim::input_t& in);
// Kind and the arguments that kind reads.
Result<void> validate_request(const tunesim::request_t& r);
const char* request_kind_name(int32_t kind);  // "PAUSE", ..., or "UNKNOWN"
// Sizes, camera, format, finite camera vectors (render/frame_service.hpp ranges).
Result<void> validate_frame_request(const tunesim::frame_request_t& r);

}  // namespace tunesim::app
