#pragma once
// Frames rendered in a child process (tunesim-renderer), so that none of the render work shares
// the daemon's address space: llvmpipe's JIT and buffer mmap / munmap take the mm lock that the
// sim thread's page faults need and send TLB-shootdown interrupts to its CPU. The child stays in
// the daemon's session, so in the daemon's scheduling group (autogroup), where its threads, all
// SCHED_IDLE and nice 19, weigh 3 against the sim thread's 1024: a waking sim thread always wins.
// In a session of its own the renderer was a full-weight group beside the daemon's and made more
// ticks late (README, "Frame streaming and tick lateness").
//
// Daemon side: request() copies the world (as FrameService does) and returns; a sender thread
// turns it into the snapshot image (render_wire.hpp) and writes the job to the socketpair; a
// receiver thread reads each result, holds it to what was asked (render_wire::check_result) and
// calls done. If the child dies or sends anything invalid, every pending request gets an error
// naming the cause, the child is killed and started again (at most max_restarts times in a row
// without a good frame in between, with a growing pause). The child dies with the daemon
// (PR_SET_PDEATHSIG, and it exits when the socket closes).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "sim_server/render/frame_service.hpp"

namespace tunesim {

struct RenderProcessOptions {
  std::string program;       // empty: tunesim-renderer in the directory of this executable
  std::string track_toml;    // the track the daemon runs (TOML text)
  std::string track_origin;  // its name, for error messages
  size_t max_pending = 7;    // requests sent and not answered: FrameService's 4 queued + 1 drawn + 2 encoded
  int max_restarts = 5;      // consecutive restarts without a good frame in between; then frames stay off
  double start_timeout_s = 30;  // READY must arrive within this (shader compilation on a loaded machine)
  // A RESULT that failed its checks (counted by the daemon as malformed); any thread.
  std::function<void(const std::string& why)> on_invalid_result;
  // The child ended, a restart failed, or restarts were given up (for the daemon's log); any thread.
  std::function<void(const std::string& message)> on_warning;
};

// Counters since construction (any thread).
struct RenderProcessStats {
  int64_t starts = 0;           // child processes started
  int64_t exits = 0;            // children that died or were killed for an invalid message
  int64_t invalid_results = 0;  // RESULT messages that failed decoding or check_result
  int64_t frames = 0;           // good frames passed on
  int pid = -1;                 // the current child, -1 when none
};

class RenderProcess : public FrameSource {
 public:
  explicit RenderProcess(RenderProcessOptions options);
  ~RenderProcess() override;
  // Starts the child and waits for its READY. The Error says why not (no program, no OSMesa in
  // the child, track rejected, timeout).
  Result<void> start() override;
  void stop() override;
  void request(const World& world, const FrameOverlay& overlay, const FrameParams& params,
               std::function<void(FrameResult)> done) override;
  size_t queue_depth() const override;  // requests accepted and not yet answered
  RenderProcessStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// tunesim-renderer next to the running executable (/proc/self/exe), or "" if that is unknown.
std::string default_renderer_program();

}  // namespace tunesim
