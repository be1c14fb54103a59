#pragma once
// Per-channel traffic statistics for `tunesim spy`, like lcm-spy: message count, rate, jitter
// (standard deviation of inter-arrival times), bandwidth, undecodable count and the latest
// decoded message. Rates are over a sliding window of recent arrivals (window_s, default 2 s).
#include <cstdint>
#include <deque>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace tunesim::cli {

struct ChannelStats {
  std::string type;            // decoded type name, or "?" while none decoded
  int64_t count = 0;           // messages received
  int64_t undecodable = 0;     // unknown fingerprint, truncated or trailing bytes
  int64_t bytes = 0;           // total payload bytes
  double hz = 0;               // over the window
  double jitter_ms = 0;        // std dev of inter-arrival intervals in the window
  double bandwidth_bytes_per_s = 0;
  std::string last_error;      // why the last undecodable message failed
  nlohmann::ordered_json latest;  // decoded fields of the latest decodable message
  int64_t last_arrival_ns = 0;
};

class SpyStats {
 public:
  explicit SpyStats(double window_s = 2.0) : window_ns_(static_cast<int64_t>(window_s * 1e9)) {}

  // One message arrived at now_ns (monotonic wall time). decoded == nullptr when undecodable.
  void add(const std::string& channel, int64_t now_ns, size_t size, const std::string& type,
           const nlohmann::ordered_json* decoded, const std::string& error);
  // Recomputes rates at now_ns (arrivals older than the window are dropped).
  void update(int64_t now_ns);

  const std::map<std::string, ChannelStats>& channels() const { return stats_; }
  nlohmann::ordered_json to_json(bool with_latest) const;
  // Table like lcm-spy's; then the decoded latest message of `detail_channel` if non-empty.
  std::string to_text(const std::string& detail_channel) const;

 private:
  struct Arrival {
    int64_t t_ns;
    size_t size;
  };
  int64_t window_ns_;
  std::map<std::string, ChannelStats> stats_;
  std::map<std::string, std::deque<Arrival>> arrivals_;
};

}  // namespace tunesim::cli
