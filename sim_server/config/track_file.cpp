#include "sim_server/config/track_file.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "sim_server/config/toml_document.hpp"
#include "sim_server/tuning/parameter_table.hpp"

namespace tunesim {
namespace {

struct Reader {
  const std::string& origin;
  std::string error;

  bool fail(const std::string& msg) {
    if (error.empty()) error = origin + ": " + msg;
    return false;
  }
  std::string fmt(double v) { return format_number(v); }  // exact, never rounded to 6 digits
  // Reads a number key into out; missing keys keep the default unless required.
  bool number(const toml::table& t, const std::string& where, const char* key, double lo,
              double hi, double& out, bool required) {
    const auto* node = t.get(key);
    if (!node) return required ? fail(where + "." + key + " is missing") : true;
    std::optional<double> v = node->value<double>();
    if (!v) return fail(where + "." + key + " must be a number");
    if (!std::isfinite(*v) || *v < lo || *v > hi)
      return fail(where + "." + key + " = " + fmt(*v) + " is outside the allowed range [" + fmt(lo) +
                  ", " + fmt(hi) + "]");
    out = *v;
    return true;
  }
  bool only_keys(const toml::table& t, const std::string& where, std::set<std::string> allowed) {
    for (const auto& [k, v] : t)
      if (!allowed.count(std::string(k.str())))
        return fail("unknown key " + where + "." + std::string(k.str()));
    return true;
  }
};

}  // namespace

Result<Track> parse_track_toml(const std::string& text, const std::string& origin) {
  Result<toml::table> document = parse_toml_document(text, origin);
  if (!document) return document.error();
  const toml::table& root = *document;
  Reader r{origin, {}};
  TrackDescription d;
  r.only_keys(root, "track", {"name", "type", "half_width_m", "shoulder_width_m", "ground_z_m",
                              "embankment_slope", "segment", "bump", "bollard", "wall"});
  d.name = root["name"].value_or(std::string("unnamed"));
  const std::string type = root["type"].value_or(std::string("loop"));
  if (type != "loop" && type != "plane") r.fail("type = \"" + type + "\" must be \"loop\" or \"plane\"");
  d.flat_plane = type == "plane";
  d.half_width_m = d.flat_plane ? 1000 : 6;
  r.number(root, "track", "half_width_m", 1, d.flat_plane ? 1e6 : 50, d.half_width_m, false);
  r.number(root, "track", "shoulder_width_m", 0, 20, d.shoulder_width_m, false);
  r.number(root, "track", "ground_z_m", -100, 100, d.ground_z_m, false);
  r.number(root, "track", "embankment_slope", 0.1, 2, d.embankment_slope, false);

  auto each = [&](const char* key, auto&& fn) {
    const auto* arr = root[key].as_array();
    if (!arr) return;
    int i = 0;
    for (const auto& node : *arr) {
      const std::string where = std::string(key) + "[" + std::to_string(i++) + "]";
      if (!node.is_table()) { r.fail(where + " must be a table"); continue; }
      fn(*node.as_table(), where);
    }
  };
  each("segment", [&](const toml::table& t, const std::string& w) {
    TrackSegment s;
    const std::string kind = t["kind"].value_or(std::string());
    if (kind == "straight") {
      r.only_keys(t, w, {"kind", "length_m"});
      r.number(t, w, "length_m", 1e-3, 10000, s.length_m, true);
    } else if (kind == "arc") {
      r.only_keys(t, w, {"kind", "turn", "radius_m", "angle_deg", "bank_deg", "bank_transition_m"});
      s.kind = TrackSegment::Kind::Arc;
      const std::string turn = t["turn"].value_or(std::string());
      if (turn != "left" && turn != "right") r.fail(w + ".turn = \"" + turn + "\" must be \"left\" or \"right\"");
      s.turn_sign = turn == "right" ? -1 : 1;
      double angle_deg = 0, bank_deg = 0;
      s.bank_transition_m = 20;
      r.number(t, w, "radius_m", d.half_width_m + d.shoulder_width_m + 1, 10000, s.radius_m, true);
      r.number(t, w, "angle_deg", 1e-3, 360, angle_deg, true);
      r.number(t, w, "bank_deg", 0, 45, bank_deg, false);
      s.length_m = s.radius_m * angle_deg * kPi / 180;
      s.bank_rad = bank_deg * kPi / 180;
      r.number(t, w, "bank_transition_m", 0, s.length_m / 2, s.bank_transition_m, false);
    } else {
      r.fail(w + ".kind = \"" + kind + "\" must be \"straight\" or \"arc\"");
    }
    d.segments.push_back(s);
  });
  each("bump", [&](const toml::table& t, const std::string& w) {
    TrackBump b;
    r.only_keys(t, w, {"u_m", "length_m", "height_m"});
    r.number(t, w, "u_m", -1e6, 1e6, b.u_m, true);
    r.number(t, w, "length_m", 1e-3, 100, b.length_m, true);
    r.number(t, w, "height_m", -0.5, 0.5, b.height_m, true);
    d.bumps.push_back(b);
  });
  each("bollard", [&](const toml::table& t, const std::string& w) {
    Bollard b;
    r.only_keys(t, w, {"u_m", "v_m", "radius_m", "height_m"});
    r.number(t, w, "u_m", -1e6, 1e6, b.u_m, true);
    r.number(t, w, "v_m", -1e6, 1e6, b.v_m, true);
    r.number(t, w, "radius_m", 1e-3, 5, b.radius_m, false);
    r.number(t, w, "height_m", 1e-3, 5, b.height_m, false);
    d.bollards.push_back(b);
  });
  each("wall", [&](const toml::table& t, const std::string& w) {
    TrackWall wall;
    r.only_keys(t, w, {"u_start_m", "u_end_m", "v_m", "height_m"});
    r.number(t, w, "u_start_m", -1e6, 1e6, wall.u_start_m, true);
    r.number(t, w, "u_end_m", -1e6, 1e6, wall.u_end_m, true);
    r.number(t, w, "v_m", -1e6, 1e6, wall.v_m, true);
    r.number(t, w, "height_m", 1e-3, 10, wall.height_m, false);
    if (wall.u_end_m <= wall.u_start_m) r.fail(w + ": u_end_m must be greater than u_start_m");
    d.walls.push_back(wall);
  });
  if (!d.flat_plane && d.segments.empty()) r.fail("a loop needs at least one [[segment]]");
  if (!r.error.empty()) return error(r.error);
  Track track(std::move(d));
  if (track.is_loop() && (track.closure_error_m() > 1e-3 || std::abs(track.closure_heading_error_rad()) > 1e-3)) {
    std::ostringstream o;
    o << origin << ": the loop does not close: its end misses the start by " << track.closure_error_m()
      << " m and " << track.closure_heading_error_rad() << " rad (allowed 0.001)";
    return error(o.str());
  }
  // The road and the embankment on the inside of each arc must stay clear of its centre, or the
  // world's cross-sections would cross there (the surface would fold).
  for (size_t i = 0; track.is_loop() && i < track.description().segments.size(); ++i) {
    const TrackSegment& seg = track.description().segments[i];
    if (seg.kind != TrackSegment::Kind::Arc) continue;
    double u0 = 0;
    for (size_t j = 0; j < i; ++j) u0 += track.description().segments[j].length_m;
    double need = 0;
    for (double s = 0; s <= seg.length_m; s += 0.5) {
      const EdgeSample e = track.edge(u0 + std::min(s, seg.length_m - 1e-9), seg.turn_sign);
      need = std::max(need, e.edge_offset_m + e.ramp_width_m + 1.0);
    }
    if (seg.radius_m < need) {
      std::ostringstream o;
      o << origin << ": segment[" << i << "].radius_m = " << seg.radius_m
        << " is outside the allowed range [" << need << ", 10000]: the road (half_width_m + shoulder_width_m)"
        << " and the inside embankment (bank, ground_z_m, embankment_slope) need " << need << " m";
      return error(o.str());
    }
  }
  return track;
}

Result<Track> load_track_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return error(path + ": cannot open track file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_track_toml(ss.str(), path);
}

}  // namespace tunesim
