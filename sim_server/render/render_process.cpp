#include "sim_server/render/render_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <thread>

#include "sim_server/render/render_wire.hpp"

extern char** environ;

namespace tunesim {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kChildSocketFd = 3;  // where the child finds its end of the socketpair
constexpr auto kHangTimeout = std::chrono::seconds(30);  // pending requests and no byte for this long
constexpr const char* kClosed = "closed its socket";

// One child process and the daemon's end of its socket. The fd is closed when the last user
// lets go, so a thread still writing to a dead child never writes to a reused descriptor.
struct Child {
  int fd = -1;
  pid_t pid = -1;
  ~Child() {
    if (fd >= 0) ::close(fd);
  }
};

bool write_all(int fd, const uint8_t* p, size_t n) {
  while (n > 0) {
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

// Reads exactly n bytes. deadline: give up then (nullopt = wait as long as it takes, but check
// `alive` once a second so a hung child is noticed). The Error says why (kClosed: the child's end closed).
Result<void> read_exact(int fd, uint8_t* p, size_t n, Clock::time_point deadline,
                       const std::function<std::string()>& still_waiting) {
  while (n > 0) {
    pollfd pfd{fd, POLLIN, 0};
    const int r = ::poll(&pfd, 1, 1000);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return error(std::string("poll failed: ") + std::strerror(errno));
    if (r == 0) {
      if (Clock::now() >= deadline) return error("sent nothing before the deadline");
      if (still_waiting) {
        if (auto e = still_waiting(); !e.empty()) return error(e);
      }
      continue;
    }
    const ssize_t got = ::recv(fd, p, n, 0);
    if (got < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (got < 0 && errno == ECONNRESET) return error(kClosed);  // it died with a job unread
    if (got < 0) return error(std::string("read failed: ") + std::strerror(errno));
    if (got == 0) return error(kClosed);
    p += got;
    n -= static_cast<size_t>(got);
  }
  return {};
}

// The daemon's sender and receiver threads run under SCHED_IDLE: waking them (request() does)
// never hands them the sim thread's CPU, and a waking sim thread preempts them at once.
// Measured (tunesim-frame-request-cost-bench): request() p50 10.9 us with a normal sender thread,
// which ran on the caller's CPU before request() returned. Best effort.
void lower_this_thread() {
  sched_param sp{};
  ::sched_setscheduler(0, SCHED_IDLE, &sp);
}

std::string describe_exit(int status) {
  if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "ended";
}

}  // namespace

std::string default_renderer_program() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  std::string self(buf, static_cast<size_t>(n));
  const size_t slash = self.rfind('/');
  if (slash == std::string::npos) return {};
  return self.substr(0, slash + 1) + "tunesim-renderer";
}

struct RenderProcess::Impl {
  struct Job {
    World world;
    FrameOverlay overlay;
    FrameParams params;
    std::function<void(FrameResult)> done;
  };
  struct Answer {
    FrameResult result;
    std::function<void(FrameResult)> done;
  };
  struct Pending {
    render_wire::Expected expected;
    std::function<void(FrameResult)> done;
  };

  RenderProcessOptions options;
  render_wire::WorldImage image;

  mutable std::mutex mutex;
  std::condition_variable cv;  // jobs, answers, stopping
  std::deque<Job> jobs;        // accepted, not yet sent
  std::deque<Answer> answers;  // refusals, answered on the sender thread
  std::map<uint64_t, Pending> pending;  // sent, not yet answered, by request id
  uint64_t next_id = 1;
  std::shared_ptr<Child> child;  // null while (re)starting or stopped
  std::string down_reason;       // why there is no child
  bool started = false, stopping = false;
  int failures_in_a_row = 0;
  RenderProcessStats stats;
  std::thread sender, receiver;

  FrameResult error_result(uint64_t tick, FrameFormat format, std::string error) const {
    FrameResult r;
    r.tick = tick;
    r.format = format;
    r.error = std::move(error);
    return r;
  }

  // Starts a child and waits for its READY. On success *out holds it.
  Result<void> spawn(std::shared_ptr<Child>* out);
  void run_sender();
  void run_receiver();
  // Reads RESULTs from c until it fails; returns why.
  std::string serve(const std::shared_ptr<Child>& c);
  // Reaps c (killing it unless it ended by itself: its socket closed), fails every pending
  // request with a message naming reason and how it ended.
  void bury(const std::shared_ptr<Child>& c, const std::string& reason);
};

Result<void> RenderProcess::Impl::spawn(std::shared_ptr<Child>* out) {
  const std::string program = options.program.empty() ? default_renderer_program() : options.program;
  if (program.empty() || ::access(program.c_str(), X_OK) != 0)
    return Error{"renderer program '" + program + "' is not an executable file (it is built beside tunesim-server)",
                 "program", program, "an executable file"};
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    return error(std::string("socketpair failed: ") + std::strerror(errno));
  auto c = std::make_shared<Child>();
  c->fd = sv[0];
  if (sv[1] == kChildSocketFd) {  // dup2 onto itself would leave close-on-exec set
    const int moved = ::fcntl(sv[1], F_DUPFD_CLOEXEC, kChildSocketFd + 1);
    ::close(sv[1]);
    sv[1] = moved;
  }
  const std::string parent = std::to_string(::getpid());
  const std::string fd_arg = std::to_string(kChildSocketFd);
  std::vector<char*> argv = {const_cast<char*>(program.c_str()), const_cast<char*>("--socket-fd"),
                             const_cast<char*>(fd_arg.c_str()), const_cast<char*>("--parent-pid"),
                             const_cast<char*>(parent.c_str()), nullptr};
  posix_spawn_file_actions_t fa;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, sv[1], kChildSocketFd);
  posix_spawnattr_init(&attr);
  // The daemon's session, so its scheduling group (render_process.hpp). Default
  // signal handling (the daemon catches SIGTERM / SIGINT).
  sigset_t all, none;
  sigfillset(&all);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, program.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  ::close(sv[1]);
  if (rc != 0) return Error{"cannot start renderer program '" + program + "': " + std::strerror(rc), "program", program, ""};
  c->pid = pid;
  {
    std::lock_guard<std::mutex> lock(mutex);
    ++stats.starts;
    stats.pid = pid;
  }

  auto fail = [&](const std::string& why) {
    ::kill(c->pid, SIGKILL);
    int status = 0;
    while (::waitpid(c->pid, &status, 0) < 0 && errno == EINTR) {
    }
    std::lock_guard<std::mutex> lock(mutex);
    stats.pid = -1;
    return error("renderer process: " + why);
  };
  render_wire::Setup setup;
  setup.world_image_bytes = image.bytes();
  setup.track_toml = options.track_toml;
  setup.track_origin = options.track_origin;
  setup.max_queue_depth = static_cast<uint32_t>(std::clamp<size_t>(options.max_pending, 1, 64));
  std::vector<uint8_t> buf;
  render_wire::encode_setup(setup, buf);
  if (!write_all(c->fd, buf.data(), buf.size())) return fail("could not be sent its set-up (it exited at once)");
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.start_timeout_s));
  auto stopping_now = [this]() -> std::string {
    std::lock_guard<std::mutex> lock(mutex);
    return stopping ? "stopped while starting" : "";
  };
  uint8_t head[render_wire::kHeaderBytes];
  render_wire::Header h;
  if (auto r = read_exact(c->fd, head, sizeof head, deadline, stopping_now); auto* e = r.if_error())
    return fail(e->message + " (no READY within " + std::to_string(int(options.start_timeout_s)) + " s)");
  if (auto r = render_wire::decode_header(head, h); auto* e = r.if_error()) return fail(e->message);
  if (h.type != render_wire::MessageType::Ready) return fail("sent message type " + std::to_string(int(h.type)) + " before READY");
  buf.assign(h.body_bytes, 0);
  if (auto r = read_exact(c->fd, buf.data(), buf.size(), deadline, stopping_now); auto* e = r.if_error())
    return fail(e->message);
  render_wire::Ready ready;
  if (auto r = render_wire::decode_ready(buf, ready); auto* e = r.if_error()) return fail(e->message);
  if (ready.protocol_version != render_wire::kProtocolVersion || ready.world_image_bytes != image.bytes())
    return fail("is from another build (protocol " + std::to_string(ready.protocol_version) + ", world image " +
                std::to_string(ready.world_image_bytes) + " bytes; this daemon: protocol " +
                std::to_string(render_wire::kProtocolVersion) + ", " + std::to_string(image.bytes()) + " bytes)");
  if (!ready.error.empty()) return fail(ready.error);
  *out = std::move(c);
  return {};
}

void RenderProcess::Impl::bury(const std::shared_ptr<Child>& c, const std::string& reason) {
  ::shutdown(c->fd, SHUT_RDWR);
  // A child whose socket closed is exiting: give it a moment, so the message says how it
  // ended (a signal, an exit status); one that is alive but broken is killed at once.
  int status = 0;
  pid_t r = 0;
  bool stopping_now = false;
  {
    std::lock_guard<std::mutex> lock(mutex);
    stopping_now = stopping;
  }
  if (reason == kClosed && !stopping_now)
    for (int i = 0; i < 50 && (r = ::waitpid(c->pid, &status, WNOHANG)) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::string how;
  if (r == c->pid) {
    how = describe_exit(status);
  } else {
    ::kill(c->pid, SIGKILL);
    while (::waitpid(c->pid, &status, 0) < 0 && errno == EINTR) {
    }
    how = "was killed by the daemon";
  }
  std::map<uint64_t, Pending> failed;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (child == c) child = nullptr;
    failed.swap(pending);
    ++stats.exits;
    stats.pid = -1;
    down_reason = stopping_now ? "frame service stopped before the frame was rendered"
                               : "frames: the renderer process " + how + " (" + reason + "); it is being restarted, retry";
  }
  if (options.on_warning && !stopping_now) options.on_warning(down_reason);
  for (auto& [id, p] : failed)
    if (p.done) p.done(error_result(p.expected.tick, p.expected.params.format, down_reason));
}

std::string RenderProcess::Impl::serve(const std::shared_ptr<Child>& c) {
  std::vector<uint8_t> body;
  auto last_byte = Clock::now();
  // A child with requests pending that sends nothing for kHangTimeout is treated as hung.
  auto still_waiting = [&]() -> std::string {
    std::lock_guard<std::mutex> lock(mutex);
    if (stopping) return "stopped";
    if (!pending.empty() && Clock::now() - last_byte > kHangTimeout) return "sent no result for 30 s";
    if (pending.empty()) last_byte = Clock::now();
    return {};
  };
  for (;;) {
    uint8_t head[render_wire::kHeaderBytes];
    render_wire::Header h;
    if (auto r = read_exact(c->fd, head, sizeof head, Clock::time_point::max(), still_waiting); auto* e = r.if_error())
      return e->message;
    last_byte = Clock::now();
    std::string invalid = render_wire::decode_header(head, h).message();
    if (invalid.empty() && h.type != render_wire::MessageType::Result)
      invalid = "message type " + std::to_string(int(h.type)) + " where a RESULT belongs";
    if (!invalid.empty()) {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.invalid_results;
    }
    if (!invalid.empty()) {
      if (options.on_invalid_result) options.on_invalid_result(invalid);
      return "sent an invalid message: " + invalid;
    }
    body.resize(h.body_bytes);
    if (auto r = read_exact(c->fd, body.data(), body.size(), Clock::time_point::max(), still_waiting); auto* e = r.if_error())
      return e->message;
    last_byte = Clock::now();
    render_wire::Reply reply;
    invalid = render_wire::decode_result(body, reply).message();
    Pending p;
    bool found = false;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (invalid.empty()) {
        auto it = pending.find(reply.request_id);
        if (it == pending.end()) {
          invalid = "RESULT for request " + std::to_string(reply.request_id) + ", which is not pending";
        } else {
          p = std::move(it->second);
          pending.erase(it);
          found = true;
          invalid = render_wire::check_result(reply.result, p.expected).message();
        }
      }
      if (!invalid.empty()) ++stats.invalid_results;
      if (invalid.empty() && reply.result.ok) {
        ++stats.frames;
        failures_in_a_row = 0;
      }
    }
    if (!invalid.empty()) {
      if (options.on_invalid_result) options.on_invalid_result(invalid);
      if (found && p.done)
        p.done(error_result(p.expected.tick, p.expected.params.format, "frames: the renderer sent an invalid result: " + invalid));
      return "sent an invalid result: " + invalid;
    }
    if (p.done) p.done(std::move(reply.result));
  }
}

void RenderProcess::Impl::run_receiver() {
  pthread_setname_np(pthread_self(), "tunesim-frame-rx");
  lower_this_thread();
  std::shared_ptr<Child> c;
  {
    std::lock_guard<std::mutex> lock(mutex);
    c = child;
  }
  for (;;) {
    if (c) {
      const std::string why = serve(c);
      bury(c, why);
      c = nullptr;
    }
    int n = 0;
    {
      std::unique_lock<std::mutex> lock(mutex);
      if (stopping) return;
      n = ++failures_in_a_row;
      if (n > options.max_restarts) {
        down_reason = "frames: the renderer process failed " + std::to_string(n) +
                      " times in a row; frames stay off until the daemon restarts (last: " + down_reason + ")";
        if (options.on_warning) options.on_warning(down_reason);
        return;
      }
      // A growing pause: 0.1, 0.2, 0.4 ... 3.2 s, so a renderer that dies at once does not spin.
      const auto pause = std::chrono::milliseconds(100 << std::min(n - 1, 5));
      cv.wait_for(lock, pause, [&] { return stopping; });
      if (stopping) return;
    }
    std::shared_ptr<Child> fresh;
    const std::string e = spawn(&fresh).message();
    if (!e.empty() && options.on_warning) options.on_warning("frames: restart failed: " + e);
    std::lock_guard<std::mutex> lock(mutex);
    if (!e.empty()) {
      down_reason = "frames: " + e + "; retrying";
      continue;
    }
    if (stopping) {
      // stop() found no child to shut down: do it here.
      ::shutdown(fresh->fd, SHUT_RDWR);
    }
    child = fresh;
    stats.pid = fresh->pid;
    c = std::move(fresh);
  }
}

void RenderProcess::Impl::run_sender() {
  pthread_setname_np(pthread_self(), "tunesim-frame-tx");
  lower_this_thread();
  std::vector<uint8_t> world_bytes, message;
  for (;;) {
    Job job;
    std::shared_ptr<Child> c;
    uint64_t id = 0;
    {
      std::unique_lock<std::mutex> lock(mutex);
      cv.wait(lock, [&] { return stopping || !answers.empty() || !jobs.empty(); });
      if (!answers.empty()) {
        Answer a = std::move(answers.front());
        answers.pop_front();
        lock.unlock();
        if (a.done) a.done(std::move(a.result));
        continue;
      }
      if (stopping) return;
      job = std::move(jobs.front());
      jobs.pop_front();
      c = child;
      if (c) {
        id = next_id++;
        pending[id] = Pending{render_wire::Expected{job.world.tick, job.params}, std::move(job.done)};
      }
    }
    if (!c) {
      std::string why;
      {
        std::lock_guard<std::mutex> lock(mutex);
        why = down_reason.empty() ? "frames: the renderer process is starting; retry" : down_reason;
      }
      if (job.done) job.done(error_result(job.world.tick, job.params.format, why));
      continue;
    }
    world_bytes.clear();
    image.save(job.world, world_bytes);
    message.clear();
    render_wire::encode_job(id, job.params, job.overlay, world_bytes, message);
    // A failed write means the child is gone or broken: the receiver then reads the end of the
    // socket and fails everything pending, this job included.
    if (!write_all(c->fd, message.data(), message.size())) ::shutdown(c->fd, SHUT_RDWR);
  }
}

RenderProcess::RenderProcess(RenderProcessOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
}

RenderProcess::~RenderProcess() { stop(); }

Result<void> RenderProcess::start() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->started) return {};
  }
  std::shared_ptr<Child> c;
  if (auto r = impl_->spawn(&c); !r) return r;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->child = c;
    impl_->stats.pid = c->pid;
    impl_->started = true;
    impl_->stopping = false;
  }
  impl_->sender = std::thread([this] { impl_->run_sender(); });
  impl_->receiver = std::thread([this] { impl_->run_receiver(); });
  return {};
}

void RenderProcess::stop() {
  std::shared_ptr<Child> c;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (!impl_->started) return;
    impl_->stopping = true;
    c = impl_->child;
  }
  impl_->cv.notify_all();
  if (c) ::shutdown(c->fd, SHUT_RDWR);  // the receiver's read ends; it kills and reaps the child
  if (impl_->sender.joinable()) impl_->sender.join();
  if (impl_->receiver.joinable()) impl_->receiver.join();
  std::deque<Impl::Job> jobs;
  std::deque<Impl::Answer> answers;
  std::map<uint64_t, Impl::Pending> pending;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    jobs.swap(impl_->jobs);
    answers.swap(impl_->answers);
    pending.swap(impl_->pending);
    impl_->started = false;
    impl_->child = nullptr;
  }
  for (auto& a : answers)
    if (a.done) a.done(std::move(a.result));
  const std::string stopped = "frame service stopped before the frame was rendered";
  for (auto& j : jobs)
    if (j.done) j.done(impl_->error_result(j.world.tick, j.params.format, stopped));
  for (auto& [id, p] : pending)
    if (p.done) p.done(impl_->error_result(p.expected.tick, p.expected.params.format, stopped));
}

void RenderProcess::request(const World& world, const FrameOverlay& overlay, const FrameParams& params,
                            std::function<void(FrameResult)> done) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->started && !impl_->stopping) {
      const size_t waiting = impl_->jobs.size() + impl_->pending.size();
      if (waiting < impl_->options.max_pending) {
        impl_->jobs.push_back(Impl::Job{world, overlay, params, std::move(done)});
      } else {
        impl_->answers.push_back(Impl::Answer{
            impl_->error_result(world.tick, params.format,
                                "frame queue full (" + std::to_string(waiting) + " of " +
                                    std::to_string(impl_->options.max_pending) + " requests pending); retry later"),
            std::move(done)});
      }
      impl_->cv.notify_all();
      return;
    }
  }
  // No sender thread to answer on: answer here.
  if (done) done(impl_->error_result(world.tick, params.format, "frame service is not running (start() not called or stopped)"));
}

size_t RenderProcess::queue_depth() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->jobs.size() + impl_->pending.size();
}

RenderProcessStats RenderProcess::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

}  // namespace tunesim
