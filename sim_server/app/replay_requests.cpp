// Replay requests (HISTORY, SNAPSHOT, REVERT, REPLAY, TAKEOVER, CLEAR_HISTORY, SAVE, LOAD)
// wired to sim_server/replay's ReplaySystem when it is part of the build
// (TUNESIM_HAVE_REPLAY); otherwise each gets a "not available in this build" error reply.
#include <nlohmann/json.hpp>

#include "sim_server/app/log.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/app/server.hpp"

namespace tunesim::app {

struct ReplayBridge {};

std::string Server::init_replay() {
  if (!options_.inject_desync.empty())
    return "inject-desync = '" + options_.inject_desync + "': replay is not available in this build";
  return "";
}

bool Server::handle_replay_request(const tunesim::request_t& r) {
  using R = tunesim::request_t;
  if (r.kind < R::HISTORY || r.kind > R::LOAD) return false;
  ++stats_.rejected;
  reply_error(r, std::string(request_kind_name(r.kind)) + ": not available in this build (no replay system)");
  return true;
}

int8_t Server::replay_mode_on_sim_thread() const { return 0; }

std::string Server::replay_status_json() { return "{\"available\": false}"; }

}  // namespace tunesim::app
