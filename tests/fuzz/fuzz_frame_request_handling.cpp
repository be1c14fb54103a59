// libFuzzer harness: a FRAME_REQUEST datagram as Server::handle_frame_request checks it before
// it is queued for the renderer: checked decode, request validation, the FrameParams it maps to
// and their validation (render/frame_params.cpp).
#include <cstdint>

#include "sim_server/app/frame_request_params.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/render/frame_service.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tunesim;
  using namespace tunesim::app;
  frame_request_t r;
  if (!decode_frame_request(data, size, r)) return 0;
  (void)validate_client_id("frame_request_t", r.client_id);
  if (!validate_frame_request(r)) return 0;
  const FrameParams params = frame_params_from(r);
  (void)validate_frame_params(params);
  return 0;
}
