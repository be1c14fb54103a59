// tunesim-renderer: the daemon's frame renderer as a process of its own (render_process.hpp).
// Started by tunesim-server with its end of a socketpair as fd 3; not meant to be run by hand.
// It takes the track and settings from SETUP, starts a FrameService, then lowers itself (every
// thread SCHED_IDLE and nice 19, in the daemon's session and scheduling group) and serves JOBs: the
// world image back into a World, rendered and encoded, the FrameResult sent as a RESULT. It ends
// when the socket closes or the daemon dies (PR_SET_PDEATHSIG).
#include <dirent.h>
#include <malloc.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sim_server/config/track_file.hpp"
#include "sim_server/render/frame_service.hpp"
#include "sim_server/render/frame_service_options.hpp"
#include "sim_server/render/render_wire.hpp"

namespace {

using namespace tunesim;

int g_fd = -1;
std::mutex g_write_mutex;

void fail(const std::string& why) {
  std::fprintf(stderr, "tunesim-renderer: %s\n", why.c_str());
  std::fflush(stderr);
  std::_Exit(1);
}

// Whole message out, or the daemon is gone: end (without Mesa's exit handlers, which wait for
// llvmpipe's idle threads).
void send_message(const std::vector<uint8_t>& m) {
  std::lock_guard<std::mutex> lock(g_write_mutex);
  const uint8_t* p = m.data();
  size_t n = m.size();
  while (n > 0) {
    const ssize_t w = ::send(g_fd, p, n, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) std::_Exit(0);
    p += w;
    n -= static_cast<size_t>(w);
  }
}

// False at the end of the stream.
bool read_exact(uint8_t* p, size_t n) {
  while (n > 0) {
    const ssize_t r = ::recv(g_fd, p, n, 0);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<size_t>(r);
  }
  return true;
}

bool read_message(render_wire::Header& h, std::vector<uint8_t>& body) {
  uint8_t head[render_wire::kHeaderBytes];
  if (!read_exact(head, sizeof head)) return false;
  if (auto r = render_wire::decode_header(head, h); auto* e = r.if_error()) fail(e->message);
  body.resize(h.body_bytes);
  return read_exact(body.data(), body.size());
}

// After start-up (which runs at the priority the daemon gave, so a loaded machine does not
// hold up the daemon's start), every thread of this process, llvmpipe's included, steps back.
// An unprivileged process may raise its nice values and move to SCHED_IDLE; best effort.
void lower_this_process() {
  DIR* dir = ::opendir("/proc/self/task");
  if (!dir) return;
  while (const dirent* e = ::readdir(dir)) {
    const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
    if (tid <= 0) continue;
    ::setpriority(PRIO_PROCESS, static_cast<id_t>(tid), 19);
    sched_param sp{};
    ::sched_setscheduler(tid, SCHED_IDLE, &sp);
  }
  ::closedir(dir);
}

}  // namespace

int main(int argc, char** argv) {
  int parent = -1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--socket-fd") == 0) g_fd = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--parent-pid") == 0) parent = std::atoi(argv[i + 1]);
  }
  if (g_fd < 0 || parent <= 0) {
    std::fprintf(stderr, "tunesim-renderer: started by tunesim-server (--socket-fd N --parent-pid PID), not by hand\n");
    return 2;
  }
  // Dies with the daemon's thread that started it; if the daemon is already gone, end now.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) return 0;
  ::close_range(static_cast<unsigned>(g_fd) + 1, ~0u, 0);  // nothing of the daemon's but the socket
  ::signal(SIGPIPE, SIG_IGN);
  // Freed memory stays for the next frame. Otherwise llvmpipe's per-frame scene data and the
  // frame buffers go back to the kernel at every free (arena trim, mmap'd chunks) and are faulted
  // in and zeroed again: ~9,000 page faults a second at 640x360 and 30 fps, kernel work that the
  // sim thread's wake-up cannot preempt on a kernel without preemption. Measured after: none.
  ::mallopt(M_TRIM_THRESHOLD, 256 << 20);
  ::mallopt(M_MMAP_THRESHOLD, 32 << 20);

  render_wire::Header h;
  std::vector<uint8_t> body;
  if (!read_message(h, body)) return 0;
  if (h.type != render_wire::MessageType::Setup) fail("first message is not SETUP");
  render_wire::Setup setup;
  if (auto r = render_wire::decode_setup(body, setup); auto* e = r.if_error()) fail(e->message);
  const render_wire::WorldImage image;
  render_wire::Ready ready;
  ready.world_image_bytes = image.bytes();
  std::unique_ptr<FrameService> service;
  if (setup.protocol_version != render_wire::kProtocolVersion || setup.world_image_bytes != image.bytes()) {
    ready.error = "tunesim-renderer is from another build (protocol " + std::to_string(render_wire::kProtocolVersion) +
                  ", world image " + std::to_string(image.bytes()) + " bytes)";
  } else if (auto track = parse_track_toml(setup.track_toml, setup.track_origin); auto* e = track.if_error()) {
    ready.error = e->message;
  } else {
    FrameServiceOptions options;
    options.max_queue_depth = setup.max_queue_depth;  // the daemon bounds what it sends
    service = std::make_unique<FrameService>(*track, options);
    ready.error = service->start().message();
  }
  if (ready.error.empty()) lower_this_process();
  std::vector<uint8_t> out;
  render_wire::encode_ready(ready, out);
  send_message(out);
  if (!ready.error.empty()) std::_Exit(1);

  World world;
  for (;;) {
    if (!read_message(h, body)) break;
    if (h.type != render_wire::MessageType::Job) fail("message type " + std::to_string(int(h.type)) + " where a JOB belongs");
    render_wire::Job job;
    if (auto r = render_wire::decode_job(body, job); auto* e = r.if_error()) fail(e->message);
    const uint64_t id = job.request_id;
    auto reply = [id](FrameResult r) {
      std::vector<uint8_t> m;
      render_wire::encode_result(id, r, m);
      send_message(m);
    };
    if (auto loaded = image.load(job.world_image, world); auto* e = loaded.if_error()) {
      FrameResult r;
      r.format = job.params.format;
      r.error = "frames: renderer: " + e->message;
      reply(std::move(r));
      continue;
    }
    service->request(world, job.overlay, job.params, reply);
  }
  std::fflush(nullptr);
  std::_Exit(0);  // the daemon closed the socket
}
