// FRAME_REQUEST -> FRAME through sim_server/render's FrameSource: the request is validated on
// the bus thread, the world is copied on the sim thread (FrameSource::request), and the frame
// is published with its CRC-32 from a render-side thread, through its own publish-only bus.
// By default a child process draws the frames (RenderProcess, tunesim-renderer);
// --render-process false draws them on threads of the daemon (FrameService).
#include <dirent.h>
#include <sched.h>
#include <zlib.h>

#include <cstdlib>

#include <chrono>
#include <future>
#include <thread>

#include <tunesim/frame_t.hpp>

#include "sim_server/app/frame_request_params.hpp"
#include "sim_server/app/log.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/app/server.hpp"
#include "sim_server/render/frame_service.hpp"
#include "sim_server/render/render_process.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "sim_server/transport/lcm_publisher.hpp"

namespace tunesim::app {

struct FrameBridge {
  std::unique_ptr<FrameSource> service;
  // Rendered frames leave through their own LCM instance (transport/lcm_publisher.hpp),
  // so the render threads never hold the transmit lock that the sim thread's STATE needs.
  std::unique_ptr<transport::Bus> publisher;
  std::string start_error;  // non-empty: frames are unavailable, requests get this error
};

namespace {
tunesim::frame_t frame_error(const tunesim::frame_request_t& r, const std::string& error) {
  tunesim::frame_t f;
  f.client_id = r.client_id;
  f.request_id = r.request_id;
  f.ok = false;
  f.error = error;
  f.tick = -1;
  f.width = r.width;
  f.height = r.height;
  f.format = r.format;
  f.size = 0;
  return f;
}
}  // namespace

std::string Server::init_frames() {
  frames_ = std::make_shared<FrameBridge>();
  if (!options_.render) {
    frames_->start_error = "frames: the renderer is off (--render false)";
    return "";
  }
  auto publisher = transport::make_publisher_bus(options_.transport);
  if (auto* e = publisher.if_error()) log_warn("frames go out on the main bus: " + e->message);
  else frames_->publisher = std::move(*publisher);
  if (options_.render_process) {
    RenderProcessOptions ro;
    ro.track_toml = track_text_;
    ro.track_origin = options_.track_path;
    ro.on_invalid_result = [this](const std::string& why) {
      ++stats_.malformed;
      stats_.reasons.add("malformed.RENDERER_RESULT");
      log_warn("frames: the renderer process sent an invalid result: " + why);
    };
    ro.on_warning = [](const std::string& message) { log_warn(message); };
    frames_->service = std::make_unique<RenderProcess>(std::move(ro));
  } else {
    frames_->service = std::make_unique<FrameService>(*track_);
  }
  frames_->start_error = frames_->service->start().message();
  if (!frames_->start_error.empty()) {
    frames_->start_error = "frames: renderer unavailable: " + frames_->start_error;
    frames_->service.reset();
    return frames_->start_error;
  }
  return "";
}

int32_t Server::frame_queue_depth() const {
  if (!frames_ || !frames_->service) return 0;
  return static_cast<int32_t>(frames_->service->queue_depth());
}

void Server::handle_frame_request(const tunesim::frame_request_t& r) {
  auto publish = [this](const tunesim::frame_t& f) {
    this->publish(channels::kFrame, f);
  };
  if (auto checked = validate_frame_request(r); !checked) {
    ++stats_.rejected;
    publish(frame_error(r, checked.error().message));
    return;
  }
  if (!frames_ || !frames_->service) {
    publish(frame_error(r, frames_ ? frames_->start_error : "frames: not available in this build"));
    return;
  }
  const FrameParams params = frame_params_from(r);
  if (auto v = validate_frame_params(params); !v) {
    ++stats_.rejected;
    publish(frame_error(r, "frame_request_t: " + v.error().message));
    return;
  }
  auto publish_frame = [this, publish](const tunesim::frame_t& f) {
    if (!frames_->publisher) return publish(f);
    if (auto p = transport::publish_message(*frames_->publisher, channel(channels::kFrame), f); !p) log_warn(p.error().message);
  };
  loop_->post([this, r, params, publish_frame](SimLoop& loop) {
    FrameOverlay overlay;
    overlay.paused = loop.paused();
    overlay.replaying = replay_mode_on_sim_thread() == 2;
    frames_->service->request(loop.world(), overlay, params, [r, publish_frame](FrameResult result) {
      if (!result.ok) {
        publish_frame(frame_error(r, result.error.empty() ? "frames: render failed" : result.error));
        return;
      }
      tunesim::frame_t f;
      f.client_id = r.client_id;
      f.request_id = r.request_id;
      f.ok = true;
      f.tick = static_cast<int64_t>(result.tick);
      f.width = result.width;
      f.height = result.height;
      f.format = static_cast<int8_t>(result.format);
      f.render_ms = result.render_ms;
      f.data = std::move(result.bytes);
      f.size = static_cast<int32_t>(f.data.size());
      f.crc32 = static_cast<int64_t>(::crc32(0L, f.data.data(), static_cast<uInt>(f.data.size())));
      publish_frame(f);
    });
  });
}

}  // namespace tunesim::app

namespace tunesim::app {
namespace {
// The render threads (and llvmpipe's) run at SCHED_IDLE, which a busy machine starves: they
// would need seconds to finish a frame, stop, and even to die at exit. Once the sim thread is
// stopped nothing needs protecting from them, so every SCHED_IDLE thread of the process goes
// back to normal scheduling (allowed for one's own threads within RLIMIT_NICE; best effort).
void end_idle_scheduling() {
  DIR* dir = ::opendir("/proc/self/task");
  if (!dir) return;
  while (const dirent* e = ::readdir(dir)) {
    const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
    if (tid <= 0 || ::sched_getscheduler(tid) != SCHED_IDLE) continue;
    sched_param sp{};
    ::sched_setscheduler(tid, SCHED_OTHER, &sp);
  }
  ::closedir(dir);
}
}  // namespace

void Server::stop_frames() {
  if (!frames_ || !frames_->service) return;
  end_idle_scheduling();
  // Even so a frame under way may take a while on a loaded machine. Shutdown waits for it at
  // most 200 ms; past that the service is left to the process exit (kept alive, never
  // destroyed, so its threads touch nothing freed).
  auto stopped = std::make_shared<std::promise<void>>();
  std::future<void> done = stopped->get_future();
  std::thread([service = frames_->service.get(), stopped] {
    service->stop();
    stopped->set_value();
  }).detach();
  if (done.wait_for(std::chrono::milliseconds(200)) == std::future_status::ready) return;
  log_warn("frames: the renderer did not stop within 200 ms; the daemon exits without waiting for it");
  static_cast<void>(frames_->service.release());
}

bool Server::renderer_started() const { return frames_ && frames_->start_error.empty() && options_.render; }
}  // namespace tunesim::app
