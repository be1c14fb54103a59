#include "clients/cli/spy_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tunesim::cli {

void SpyStats::add(const std::string& channel, int64_t now_ns, size_t size, const std::string& type,
                   const nlohmann::ordered_json* decoded, const std::string& error) {
  ChannelStats& s = stats_[channel];
  if (s.type.empty()) s.type = "?";
  ++s.count;
  s.bytes += static_cast<int64_t>(size);
  s.last_arrival_ns = now_ns;
  if (decoded) {
    s.type = type;
    s.latest = *decoded;
  } else {
    ++s.undecodable;
    s.last_error = error;
  }
  arrivals_[channel].push_back({now_ns, size});
}

void SpyStats::update(int64_t now_ns) {
  for (auto& [channel, q] : arrivals_) {
    while (!q.empty() && q.front().t_ns < now_ns - window_ns_) q.pop_front();
    ChannelStats& s = stats_[channel];
    s.hz = 0;
    s.jitter_ms = 0;
    s.bandwidth_bytes_per_s = 0;
    if (q.size() < 2) continue;
    double span_s = double(q.back().t_ns - q.front().t_ns) * 1e-9;
    if (span_s <= 0) continue;
    s.hz = double(q.size() - 1) / span_s;
    double mean = span_s / double(q.size() - 1), var = 0;
    size_t bytes = 0;
    for (size_t i = 1; i < q.size(); ++i) {
      double d = double(q[i].t_ns - q[i - 1].t_ns) * 1e-9 - mean;
      var += d * d;
      bytes += q[i].size;
    }
    s.jitter_ms = std::sqrt(var / double(q.size() - 1)) * 1e3;
    s.bandwidth_bytes_per_s = double(bytes) / span_s;
  }
}

nlohmann::ordered_json SpyStats::to_json(bool with_latest) const {
  nlohmann::ordered_json channels = nlohmann::ordered_json::array();
  for (const auto& [name, s] : stats_) {
    nlohmann::ordered_json c{{"channel", name},
                             {"type", s.type},
                             {"count", s.count},
                             {"hz", s.hz},
                             {"jitter_ms", s.jitter_ms},
                             {"bandwidth_bytes_per_s", s.bandwidth_bytes_per_s},
                             {"bytes", s.bytes},
                             {"undecodable", s.undecodable}};
    if (!s.last_error.empty()) c["last_error"] = s.last_error;
    if (with_latest && !s.latest.is_null()) c["latest"] = s.latest;
    channels.push_back(std::move(c));
  }
  return channels;
}

namespace {

void flatten(const nlohmann::ordered_json& j, const std::string& prefix, std::string& out, int depth) {
  char buf[512];
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out, depth + 1);
    return;
  }
  if (j.is_array()) {
    bool scalars = true;
    for (const auto& e : j)
      if (e.is_structured()) scalars = false;
    if (scalars) {
      // Long scalar arrays (e.g. the 32-byte auth_tag) on one line: the first 8 and a count.
      std::string v = "[";
      for (size_t i = 0; i < std::min<size_t>(j.size(), 8); ++i) {
        if (i) v += ", ";
        if (j[i].is_number_float()) {
          std::snprintf(buf, sizeof buf, "%.6g", j[i].get<double>());
          v += buf;
        } else {
          v += j[i].dump();
        }
      }
      if (j.size() > 8) v += ", ... (" + std::to_string(j.size()) + " values)";
      v += "]";
      std::snprintf(buf, sizeof buf, "  %-40s %s\n", prefix.c_str(), v.c_str());
      out += buf;
      return;
    }
    // An array of flat structs (e.g. the four wheels): one row per field, one column per element.
    bool flat_structs = !j.empty() && j.size() <= 8;
    for (const auto& e : j) {
      if (!e.is_object() || e.size() != j[0].size()) flat_structs = false;
      else
        for (auto it = e.begin(); it != e.end(); ++it)
          if (it.value().is_structured() && !(it.value().is_array() && it.value().size() <= 3)) flat_structs = false;
    }
    if (flat_structs) {
      std::string head = "  " + prefix;
      head.resize(std::max<size_t>(head.size(), 42), ' ');
      for (size_t i = 0; i < j.size(); ++i) {
        std::snprintf(buf, sizeof buf, " %-14s", ("[" + std::to_string(i) + "]").c_str());
        head += buf;
      }
      auto rtrim = [](std::string r) { return r.erase(r.find_last_not_of(' ') + 1); };
      out += rtrim(head) + "\n";
      for (auto it = j[0].begin(); it != j[0].end(); ++it) {
        std::string row = "    " + it.key();
        row.resize(std::max<size_t>(row.size(), 42), ' ');
        for (size_t i = 0; i < j.size(); ++i) {
          const auto& v = j[i][it.key()];
          std::string cell;
          auto one = [&](const nlohmann::ordered_json& x) {
            if (x.is_number_float()) {
              std::snprintf(buf, sizeof buf, "%.6g", x.get<double>());
              return std::string(buf);
            }
            return x.dump();
          };
          if (v.is_array()) {
            for (size_t k = 0; k < v.size(); ++k) {
              if (k) cell += ',';
              cell += one(v[k]);
            }
          } else {
            cell = one(v);
          }
          std::snprintf(buf, sizeof buf, " %-14s", cell.c_str());
          row += buf;
        }
        out += rtrim(row) + "\n";
      }
      return;
    }
    for (size_t i = 0; i < j.size(); ++i) flatten(j[i], prefix + "[" + std::to_string(i) + "]", out, depth + 1);
    return;
  }
  std::string v;
  if (j.is_number_float()) {
    std::snprintf(buf, sizeof buf, "%.6g", j.get<double>());
    v = buf;
  } else if (j.is_string()) {
    v = j.get<std::string>();
    if (v.size() > 200) v = v.substr(0, 200) + "... (" + std::to_string(v.size()) + " chars)";
    for (char& c : v)
      if (c == '\n') c = ' ';
  } else {
    v = j.dump();
  }
  std::snprintf(buf, sizeof buf, "  %-40s %s\n", prefix.c_str(), v.c_str());
  out += buf;
}

}  // namespace

std::string SpyStats::to_text(const std::string& detail_channel) const {
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-32s %-22s %9s %9s %10s %12s %7s\n", "channel", "type", "count", "Hz",
                "jitter ms", "bandwidth", "undec.");
  out += buf;
  for (const auto& [name, s] : stats_) {
    char bw[32];
    if (s.bandwidth_bytes_per_s >= 1e6) std::snprintf(bw, sizeof bw, "%.2f MB/s", s.bandwidth_bytes_per_s / 1e6);
    else std::snprintf(bw, sizeof bw, "%.2f KB/s", s.bandwidth_bytes_per_s / 1e3);
    std::snprintf(buf, sizeof buf, "%-32s %-22s %9lld %9.2f %10.3f %12s %7lld\n", name.c_str(), s.type.c_str(),
                  static_cast<long long>(s.count), s.hz, s.jitter_ms, bw, static_cast<long long>(s.undecodable));
    out += buf;
  }
  if (!detail_channel.empty()) {
    auto it = stats_.find(detail_channel);
    out += "\n" + detail_channel + ":\n";
    if (it == stats_.end() || it->second.latest.is_null()) {
      out += "  (no decodable message yet)\n";
    } else {
      flatten(it->second.latest, "", out, 0);
    }
  }
  return out;
}

}  // namespace tunesim::cli
