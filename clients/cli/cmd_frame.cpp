// `tunesim frame` and `tunesim frames`: fetch offscreen-rendered frames from the server; every
// frame's crc32 and size are checked end to end and lost or corrupt frames are requested again.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "clients/cli/commands.hpp"
#include "clients/cli/output.hpp"
#include "clients/cli/signals.hpp"

namespace tunesim::cli {
namespace {

struct FrameArgs {
  std::string camera = "chase";
  std::string size = "640x360";
  std::string format = "png";
  double orbit_angle_rad = 0;
  std::string eye = "0,0,10", target = "0,0,0";
  bool no_hud = false;
  bool legend = false;
  double distance_m = 0, height_m = 0;  // 0 = the camera's default
};

void add_frame_options(CLI::App* app, FrameArgs& f) {
  app->add_option("--camera", f.camera, "Camera: chase, orbit, top, free")->capture_default_str();
  app->add_option("--size", f.size, "WIDTHxHEIGHT, width [16, 1920], height [16, 1080]")->capture_default_str();
  app->add_option("--format", f.format, "png or rgba (raw RGBA rows, top to bottom)")->capture_default_str();
  app->add_option("--orbit-angle", f.orbit_angle_rad, "Orbit camera: angle around the car, radians");
  app->add_option("--eye", f.eye, "Free camera: eye position x,y,z in metres")->capture_default_str();
  app->add_option("--target", f.target, "Free camera: look-at point x,y,z in metres")->capture_default_str();
  app->add_flag("--no-hud", f.no_hud, "Do not draw the HUD text");
  app->add_flag("--legend", f.legend, "Draw the legend of the debug shapes' colours");
  app->add_option("--distance", f.distance_m,
                  "Chase / orbit: eye distance from the car, top: height above it, metres [1, 500] "
                  "(default chase 8, orbit 10, top 45)");
  app->add_option("--height", f.height_m, "Chase / orbit: eye height above the car, metres [0.1, 200] (default chase 3, orbit 4)");
}

// Reads "x,y,z" into out; the error names the option and the value.
Result<void> parse_vec3(const std::string& field, const std::string& text, double out[3]) {
  std::stringstream ss(text);
  std::string part;
  int n = 0;
  while (std::getline(ss, part, ',')) {
    if (n == 3) break;
    auto v = parse_double_field(field, part);
    if (!v) return v.error();
    out[n++] = *v;
  }
  if (n != 3 || std::getline(ss, part, ','))
    return Error{field + " = '" + text + "' is not x,y,z", field, text, "x,y,z"};
  return {};
}

// Builds the request; the error names the option, the value and the allowed range.
Result<tunesim::frame_request_t> build_request(const FrameArgs& f) {
  tunesim::frame_request_t r{};
  if (f.camera == "chase") r.camera = tunesim::frame_request_t::CAMERA_CHASE;
  else if (f.camera == "orbit") r.camera = tunesim::frame_request_t::CAMERA_ORBIT;
  else if (f.camera == "top" || f.camera == "top-down") r.camera = tunesim::frame_request_t::CAMERA_TOP_DOWN;
  else if (f.camera == "free") r.camera = tunesim::frame_request_t::CAMERA_FREE;
  else
    return Error{"camera = '" + f.camera + "' is not one of chase, orbit, top, free", "camera", f.camera,
                 "chase, orbit, top, free"};
  if (f.format == "png") r.format = tunesim::frame_request_t::FORMAT_PNG;
  else if (f.format == "rgba") r.format = tunesim::frame_request_t::FORMAT_RAW_RGBA;
  else return Error{"format = '" + f.format + "' is not one of png, rgba", "format", f.format, "png, rgba"};
  size_t x = f.size.find('x');
  if (x == std::string::npos)
    return Error{"size = '" + f.size + "' is not WIDTHxHEIGHT", "size", f.size, "WIDTHxHEIGHT"};
  using F = tunesim::frame_request_t;
  auto w = parse_int_field("width", f.size.substr(0, x), F::MIN_WIDTH, F::MAX_WIDTH);
  if (!w) return w.error();
  auto h = parse_int_field("height", f.size.substr(x + 1), F::MIN_HEIGHT, F::MAX_HEIGHT);
  if (!h) return h.error();
  r.width = static_cast<int32_t>(*w);
  r.height = static_cast<int32_t>(*h);
  if (!std::isfinite(f.orbit_angle_rad))
    return Error{"orbit-angle is not finite", "orbit-angle", std::to_string(f.orbit_angle_rad), "finite"};
  r.orbit_angle_rad = f.orbit_angle_rad;
  if (auto eye = parse_vec3("eye", f.eye, r.eye_m); !eye) return eye.error();
  if (auto target = parse_vec3("target", f.target, r.target_m); !target) return target.error();
  if (r.camera == tunesim::frame_request_t::CAMERA_FREE && r.eye_m[0] == r.target_m[0] &&
      r.eye_m[1] == r.target_m[1] && r.eye_m[2] == r.target_m[2])
    return Error{"target = '" + f.target + "' must differ from eye", "target", f.target, "not the eye"};
  r.hud = !f.no_hud;
  r.legend = f.legend;
  if (f.distance_m != 0 && !(f.distance_m >= 1 && f.distance_m <= 500))
    return Error{"distance = " + std::to_string(f.distance_m) + " is out of range [1, 500] m", "distance",
                 std::to_string(f.distance_m), "[1, 500] m"};
  if (f.height_m != 0 && !(f.height_m >= 0.1 && f.height_m <= 200))
    return Error{"height = " + std::to_string(f.height_m) + " is out of range [0.1, 200] m", "height",
                 std::to_string(f.height_m), "[0.1, 200] m"};
  r.camera_distance_m = f.distance_m;
  r.camera_height_m = f.height_m;
  return r;
}

Result<void> write_file(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) return Error{"output = '" + path + "' cannot be written", "output", path, "a writable file"};
  return {};
}

nlohmann::json frame_json(const FrameResult& r, const std::string& path) {
  return {{"path", path},          {"tick", r.frame.tick},         {"width", r.frame.width},
          {"height", r.frame.height}, {"format", r.frame.format == 0 ? "png" : "rgba"},
          {"bytes", r.frame.size},    {"crc32", r.frame.crc32},      {"crc_ok", true},
          {"render_ms", r.frame.render_ms}, {"latency_ms", r.latency_ms}, {"attempts", r.attempts},
          {"crc_failures", r.crc_failures}};
}

}  // namespace

void add_frame_commands(CLI::App& app, CommonOptions& o, Commands& out) {
  {
    auto f = std::make_shared<FrameArgs>();
    auto path = std::make_shared<std::string>();
    Command c;
    c.app = app.add_subcommand("frame", "Fetch one rendered frame and write it to a file");
    c.app->add_option("-o,--output", *path, "Output file (.png, or raw RGBA bytes with --format rgba)")->required();
    add_frame_options(c.app, *f);
    c.run = [&o, f, path] {
      const std::string cmd = "frame";
      std::string err = finish_common_options(o).message();
      if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
      auto req = build_request(*f);
      if (!req) return report_error(cmd, req.error().message, kExitUsage, o.json);
      int code = 0;
      auto client = connect_or_report(cmd, o, &code);
      if (!client) return code;
      auto r = client->fetch_frame(*req, std::max(o.timeout_s, 5.0));
      if (!r) return report_error(cmd, r.error().message, kExitTimeout, o.json);
      if (!r->frame.ok) return report_error(cmd, "server error: " + r->frame.error, kExitFailed, o.json);
      if (auto w = write_file(*path, r->frame.data); !w) return report_error(cmd, w.error().message, kExitFailed, o.json);
      if (o.json) {
        nlohmann::json j = frame_json(*r, *path);
        j["ok"] = true;
        j["command"] = cmd;
        std::cout << j.dump(2) << "\n";
      } else {
        std::printf("frame: %s (%dx%d %s, tick %lld, %d bytes, crc32 ok, render %.1f ms, %.1f ms end to end)\n",
                    path->c_str(), r->frame.width, r->frame.height, r->frame.format == 0 ? "png" : "rgba",
                    static_cast<long long>(r->frame.tick), r->frame.size, r->frame.render_ms, r->latency_ms);
      }
      return static_cast<int>(kExitOk);
    };
    out.push_back(c);
  }
  {
    struct SeqArgs {
      double fps = 10;
      std::string dir;
      int64_t count = 0;
      double seconds = 0;
      int64_t every_ticks = 0;  // > 0: one frame every N simulation ticks, stepping a paused server
    };
    auto f = std::make_shared<FrameArgs>();
    auto s = std::make_shared<SeqArgs>();
    Command c;
    c.app = app.add_subcommand("frames", "Grab a sequence of frames at a given rate into a directory");
    c.app->add_option("--fps", s->fps, "Frames per second (0, 240]")->capture_default_str();
    c.app->add_option("--dir", s->dir, "Output directory (created)")->required();
    auto* count = c.app->add_option("--count", s->count, "Number of frames [1, 100000]");
    auto* secs = c.app->add_option("--seconds", s->seconds, "Grab for this many seconds (0, 3600]");
    auto* every = c.app->add_option("--every-ticks", s->every_ticks,
                                    "Take a frame every N simulation ticks [1, 1000000] instead of by the wall clock: "
                                    "pauses the server, then steps it N ticks before each frame after the first, so a "
                                    "replayed session gives the same ticks and the same bytes every time");
    count->excludes(secs);
    every->excludes(secs);
    add_frame_options(c.app, *f);
    c.run = [&o, f, s, every] {
      const std::string cmd = "frames";
      std::string err = finish_common_options(o).message();
      if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
      if (!(s->fps > 0 && s->fps <= 240))
        return report_error(cmd, "fps = " + std::to_string(s->fps) + " out of range (0, 240]", kExitUsage, o.json);
      if (s->count == 0 && s->seconds == 0) s->count = 10;
      if (s->count < 0 || s->count > 100000)
        return report_error(cmd, "count = " + std::to_string(s->count) + " out of range [1, 100000]", kExitUsage,
                            o.json);
      if (s->seconds < 0 || s->seconds > 3600)
        return report_error(cmd, "seconds = " + std::to_string(s->seconds) + " out of range (0, 3600]", kExitUsage,
                            o.json);
      if (every->count() > 0 && (s->every_ticks < 1 || s->every_ticks > tunesim::request_t::MAX_STEP_COUNT))
        return report_error(cmd, "every-ticks = " + std::to_string(s->every_ticks) + " out of range [" +
                                     "1, " + std::to_string(tunesim::request_t::MAX_STEP_COUNT) + "]",
                            kExitUsage, o.json);
      int64_t total = s->count > 0 ? s->count : static_cast<int64_t>(std::ceil(s->seconds * s->fps));
      auto req = build_request(*f);
      if (!req) return report_error(cmd, req.error().message, kExitUsage, o.json);
      std::error_code ec;
      std::filesystem::create_directories(s->dir, ec);
      if (ec) return report_error(cmd, "dir = '" + s->dir + "' cannot be created: " + ec.message(), kExitFailed, o.json);
      int code = 0;
      auto client = connect_or_report(cmd, o, &code);
      if (!client) return code;
      install_stop_signals();
      const char* ext = req->format == 0 ? "png" : "rgba";
      nlohmann::json frames = nlohmann::json::array();
      int64_t retries = 0, crc_failures = 0;
      std::vector<double> latencies;
      const auto t0 = std::chrono::steady_clock::now();
      const auto period = std::chrono::duration<double>(1.0 / s->fps);
      int64_t expected_tick = -1;  // --every-ticks: the tick the next frame must show
      if (s->every_ticks > 0) {
        RequestSpec pause;
        pause.kind = RequestKind::Pause;
        auto rep = client->request(pause);
        if (!rep) return report_error(cmd, "pause: " + rep.error().message, kExitTimeout, o.json);
        if (!rep->ok) return report_error(cmd, "pause: server error: " + rep->error, kExitFailed, o.json);
        expected_tick = rep->tick;
      }
      for (int64_t i = 0; i < total && !stop_requested(); ++i) {
        if (s->every_ticks > 0 && i > 0) {
          RequestSpec step;
          step.kind = RequestKind::Step;
          step.count = s->every_ticks;
          auto rep = client->request(step);
          if (!rep)
            return report_error(cmd, "frame " + std::to_string(i) + ": step: " + rep.error().message, kExitTimeout,
                                o.json);
          if (!rep->ok)
            return report_error(cmd, "frame " + std::to_string(i) + ": step: server error: " + rep->error, kExitFailed,
                                o.json);
          expected_tick += s->every_ticks;
        } else if (s->every_ticks == 0) {
          std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * i));
        }
        auto r = client->fetch_frame(*req, std::max(o.timeout_s, 5.0));
        if (!r) return report_error(cmd, "frame " + std::to_string(i) + ": " + r.error().message, kExitTimeout, o.json);
        if (!r->frame.ok)
          return report_error(cmd, "frame " + std::to_string(i) + ": server error: " + r->frame.error, kExitFailed,
                              o.json);
        if (expected_tick >= 0 && r->frame.tick != expected_tick)
          return report_error(cmd, "frame " + std::to_string(i) + " shows tick " + std::to_string(r->frame.tick) +
                                       ", expected " + std::to_string(expected_tick) +
                                       " (another client moved the paused server?)",
                              kExitFailed, o.json);
        char name[64];
        std::snprintf(name, sizeof name, "frame_%06lld.%s", static_cast<long long>(i), ext);
        std::string path = (std::filesystem::path(s->dir) / name).string();
        if (auto w = write_file(path, r->frame.data); !w) return report_error(cmd, w.error().message, kExitFailed, o.json);
        retries += r->attempts - 1;
        crc_failures += r->crc_failures;
        latencies.push_back(r->latency_ms);
        frames.push_back(frame_json(*r, path));
        if (!o.json)
          std::printf("%s  tick %lld  %d bytes  %.1f ms\n", path.c_str(), static_cast<long long>(r->frame.tick),
                      r->frame.size, r->latency_ms);
      }
      double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::sort(latencies.begin(), latencies.end());
      auto pct = [&](double p) {
        return latencies.empty() ? 0.0 : latencies[std::min(latencies.size() - 1, size_t(p * double(latencies.size())))];
      };
      nlohmann::json summary{{"ok", true},
                             {"command", cmd},
                             {"dir", s->dir},
                             {"frames", frames.size()},
                             {"requested", total},
                             {"elapsed_s", elapsed_s},
                             {"achieved_fps", elapsed_s > 0 ? double(frames.size()) / elapsed_s : 0.0},
                             {"latency_p50_ms", pct(0.5)},
                             {"latency_p99_ms", pct(0.99)},
                             {"retries", retries},
                             {"crc_failures", crc_failures}};
      if (o.json) {
        summary["files"] = frames;
        std::cout << summary.dump(2) << "\n";
      } else {
        std::printf("frames: %zu in %.2f s (%.1f fps), latency p50 %.1f ms p99 %.1f ms, %lld retries, %lld crc failures\n",
                    frames.size(), elapsed_s, summary["achieved_fps"].get<double>(), pct(0.5), pct(0.99),
                    static_cast<long long>(retries), static_cast<long long>(crc_failures));
      }
      return frames.size() == static_cast<size_t>(total) ? static_cast<int>(kExitOk) : static_cast<int>(kExitFailed);
    };
    out.push_back(c);
  }
}

}  // namespace tunesim::cli
