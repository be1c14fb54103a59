// Authentication of control messages (INPUT, REQUEST, FRAME_REQUEST): the key, the tag and
// replay checks, and what a rejection counts and logs. The crypto lives in transport/auth.
#include "sim_server/app/log.hpp"
#include "sim_server/app/server.hpp"

namespace tunesim::app {

std::string Server::init_auth() {
  if (options_.insecure) {
    log_warn("--insecure: INPUT / REQUEST / FRAME_REQUEST are NOT authenticated and nothing is signed; any "
             "process that reaches " + std::string(options_.transport.transport == "dds" ? "this DDS domain" : "this LCM group") +
             " can control the daemon");
    return "";
  }
  std::string err;
  bool created = false;
  auto key = transport::load_key_file(options_.key_file, true, &err, &created);
  if (!key) return err;
  if (created) log_info("created authentication key " + options_.key_file + " (mode 0600; copy it to other hosts' clients)");
  auth_ = std::make_unique<transport::MessageAuth>(*key);
  // The replay window is in memory: what was captured before this start must not pass it now.
  replay_window_.set_start_ns(transport::realtime_ns());
  options_.transport.sign_key = *key;
  options_.transport.sign_ordered = false;  // clients check tags, not counter order
  return "";
}

bool Server::authentic(const transport::ReceivedMessage& m, const char* kind, const std::string& client_id) {
  if (!auth_) return true;
  int64_t counter = 0;
  transport::AuthCheck check = auth_->verify(m.data, m.size, &counter);
  // The counter is recorded only for a valid tag: a forger cannot advance anyone's window.
  if (check == transport::AuthCheck::Ok)
    check = replay_window_.accept(std::string(kind) + "/" + client_id, counter, transport::realtime_ns());
  if (check == transport::AuthCheck::Ok) return true;
  ++stats_.rejected;
  stats_.reasons.add(transport::auth_reason(check));
  const std::string sender = client_id.substr(0, 64);
  if (auth_log_limit_.allow(sender, m.receive_time_ns))
    log_warn(std::string(kind) + " from '" + sender + "' rejected: " + transport::auth_explanation(check) +
             " (at most one line per sender per second)");
  return false;
}

}  // namespace tunesim::app
