// libFuzzer harness: a REQUEST datagram as Server::on_request_bytes handles it before the
// request reaches the sim thread: checked decode, client id check, kind and argument validation.
#include <cstdint>

#include "sim_server/app/message_validation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tunesim::app;
  tunesim::request_t r;
  if (!decode_request(data, size, r)) return 0;
  if (!validate_client_id("request_t", r.client_id)) return 0;
  const tunesim::Result<void> checked = validate_request(r);
  (void)request_kind_name(r.kind);
  if (checked && r.kind == tunesim::request_t::STEP && (r.count < 1 || r.count > tunesim::request_t::MAX_STEP_COUNT)) __builtin_trap();
  return 0;
}
