#pragma once
// How subcommands report: one JSON document on stdout with --json, human-readable text
// otherwise; errors always go to stderr as "tunesim <command>: <message>". Exit statuses are
// shared by every subcommand.
#include <string>

#include <nlohmann/json.hpp>

#include "clients/cli/client.hpp"

namespace tunesim::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitFailed = 1,     // the server answered with an error, or a check / script step failed
  kExitUsage = 2,      // bad command line or value, rejected before anything was sent
  kExitTimeout = 3,    // no reply / state within --timeout
  kExitTransport = 4,  // the bus could not be created or started
};

// Prints an error for command to stderr (and, with json, {"ok":false,"error":...} to stdout).
int report_error(const std::string& command, const std::string& message, int code, bool json);
// Connects or reports a transport error (returns nullptr and sets *code).
std::unique_ptr<Client> connect_or_report(const std::string& command, const CommonOptions& o, int* code);
// Reply as JSON: ok, command, request_id, tick, attempts, latency_ms, error, result.
nlohmann::json reply_to_json(const std::string& command, const ReplyResult& r);
// Prints a reply (JSON or text) and returns the exit status (0 when ok).
int print_reply(const std::string& command, const ReplyResult& r, bool json);
// Indented "key: value" lines for a JSON object (nested objects indented further).
std::string json_to_text(const nlohmann::json& j, int indent = 2);
// A decoded message of a known type as ordered JSON, via the embedded schemas.
nlohmann::ordered_json message_to_json(const std::vector<uint8_t>& encoded);

}  // namespace tunesim::cli
