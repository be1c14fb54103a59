#include "clients/cli/output.hpp"

#include <cstdio>
#include <iostream>

#include "msgs/lcm_schema.hpp"

namespace tunesim::cli {

int report_error(const std::string& command, const std::string& message, int code, bool json) {
  std::cerr << "tunesim " << command << ": " << message << "\n";
  if (json) {
    nlohmann::json j{{"ok", false}, {"command", command}, {"error", message}, {"exit_status", code}};
    std::cout << j.dump(2) << "\n";
  }
  return code;
}

std::unique_ptr<Client> connect_or_report(const std::string& command, const CommonOptions& o, int* code) {
  auto c = Client::connect(o);
  if (auto* e = c.if_error()) {
    *code = report_error(command, e->message, kExitTransport, o.json);
    return nullptr;
  }
  return std::move(*c);
}

nlohmann::json reply_to_json(const std::string& command, const ReplyResult& r) {
  nlohmann::json j{{"ok", r.ok},
                   {"command", command},
                   {"request_id", r.request_id},
                   {"tick", r.tick},
                   {"attempts", r.attempts},
                   {"latency_ms", r.latency_ms}};
  if (!r.ok) j["error"] = r.error;
  j["result"] = r.payload.is_null() ? nlohmann::json(r.payload_text) : r.payload;
  return j;
}

std::string json_to_text(const nlohmann::json& j, int indent) {
  std::string out;
  if (!j.is_object()) return std::string(indent, ' ') + j.dump() + "\n";
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.value().is_object() && !it.value().empty()) {
      out += std::string(indent, ' ') + it.key() + ":\n" + json_to_text(it.value(), indent + 2);
    } else if (it.value().is_string()) {
      out += std::string(indent, ' ') + it.key() + ": " + it.value().get<std::string>() + "\n";
    } else {
      out += std::string(indent, ' ') + it.key() + ": " + it.value().dump() + "\n";
    }
  }
  return out;
}

int print_reply(const std::string& command, const ReplyResult& r, bool json) {
  if (json) {
    std::cout << reply_to_json(command, r).dump(2) << "\n";
  } else if (r.ok) {
    std::cout << command << ": ok (tick " << r.tick << ")\n";
    if (r.payload.is_object() && !r.payload.empty()) std::cout << json_to_text(r.payload);
    else if (!r.payload.is_null() && !r.payload.is_object()) std::cout << "  " << r.payload.dump() << "\n";
  }
  if (!r.ok) {
    std::cerr << "tunesim " << command << ": server error: " << r.error << "\n";
    return kExitFailed;
  }
  return kExitOk;
}

nlohmann::ordered_json message_to_json(const std::vector<uint8_t>& encoded) {
  std::string type;
  auto j = msgs::tunesim_schema().decode(encoded.data(), encoded.size(), &type);
  if (!j) return nlohmann::ordered_json{{"decode_error", j.error().message}};
  return std::move(*j);
}

}  // namespace tunesim::cli
