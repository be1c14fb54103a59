#include "sim_server/render/frame_service.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <future>
#include <mutex>
#include <thread>

#include "sim_server/render/frame_service_options.hpp"
#include "sim_server/render/renderer.hpp"
#include "sim_server/render/scene_geometry.hpp"

namespace tunesim {
namespace {

// Lowers the calling thread (and the llvmpipe workers it creates later, which inherit it).
// SCHED_IDLE first: a waking sim thread then preempts it at once, where CFS lets a running
// nice-19 thread go on until its vruntime lead is used up (up to a few ms at 1 kHz ticks).
// An unprivileged thread may always move itself to SCHED_IDLE; nice is the fallback.
void lower_this_thread(const FrameServiceOptions& o) {
  if (o.render_threads_sched_idle) {
    sched_param sp{};
    if (sched_setscheduler(0, SCHED_IDLE, &sp) == 0) return;
  }
  if (o.render_thread_nice > 0)
    setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), std::clamp(o.render_thread_nice, 0, 19));
}

}  // namespace

struct FrameService::Impl {
  struct Job {
    World world;
    FrameOverlay overlay;
    FrameParams params;
    std::function<void(FrameResult)> done;
  };
  struct Rejection {
    FrameResult result;
    std::function<void(FrameResult)> done;
  };

  struct Encoding {
    FrameResult result;
    FrameFormat format;
    std::function<void(FrameResult)> done;
  };
  static constexpr size_t kMaxEncoding = 2;
  // RGBA buffers that the encoder is done with, drawn into again by the render thread: a frame
  // then allocates nothing large (a fresh 640x360 buffer is 0.9 MB, above malloc's initial mmap
  // threshold: an mmap, up to 225 page faults and a munmap per frame whenever malloc does not
  // keep it). At most kMaxSpare kept.
  static constexpr size_t kMaxSpare = kMaxEncoding + 1;
  std::vector<std::vector<uint8_t>> spare_rgba;  // guarded by mutex

  FrameServiceOptions options;
  SceneGeometry geometry;
  std::thread thread;
  std::thread encode_thread;
  std::deque<Encoding> encoding;     // drawn, waiting for PNG encoding
  std::condition_variable encode_cv;  // encoding changed
  bool encode_stopping = false;
  mutable std::mutex mutex;
  std::condition_variable cv;
  std::deque<Job> queue;
  std::deque<Rejection> rejections;  // answered on the render thread, ahead of jobs
  bool started = false;
  bool stopping = false;
  Result<void> start_result;

  void run(std::promise<Result<void>> ready);
  void run_encoder();
  // Render thread: hands a drawn frame to the encoder (waits while it has kMaxEncoding).
  void hand_to_encoder(Encoding e);
};

void FrameService::Impl::hand_to_encoder(Encoding e) {
  std::unique_lock<std::mutex> lock(mutex);
  encode_cv.wait(lock, [&] { return encoding.size() < kMaxEncoding; });
  encoding.push_back(std::move(e));
  encode_cv.notify_all();
}

void FrameService::Impl::run_encoder() {
  pthread_setname_np(pthread_self(), "tunesim-png");  // for top -H and benchmarks
  lower_this_thread(options);
  for (;;) {
    Encoding e;
    {
      std::unique_lock<std::mutex> lock(mutex);
      encode_cv.wait(lock, [&] { return encode_stopping || !encoding.empty(); });
      if (encoding.empty()) break;  // stopping and drained
      e = std::move(encoding.front());
      encoding.pop_front();
      encode_cv.notify_all();
    }
    std::vector<uint8_t> spare;
    Renderer::encode_frame(e.result, e.format, options.renderer.png, &spare);
    if (spare.capacity() > 0) {
      std::lock_guard<std::mutex> lock(mutex);
      if (spare_rgba.size() < kMaxSpare) spare_rgba.push_back(std::move(spare));
    }
    if (e.done) e.done(std::move(e.result));
  }
}

void FrameService::Impl::run(std::promise<Result<void>> ready) {
  pthread_setname_np(pthread_self(), "tunesim-render");
  // Per-thread on Linux; threads created from here on (llvmpipe's) inherit it. Best effort.
  lower_this_thread(options);
  Renderer renderer(options.renderer);
  const Result<void> init = renderer.init();
  if (init) renderer.set_scene(geometry);
  ready.set_value(init);
  for (;;) {
    Job job;
    Rejection rejection;
    bool have_job = false, have_rejection = false;
    {
      std::unique_lock<std::mutex> lock(mutex);
      cv.wait(lock, [&] { return stopping || !queue.empty() || !rejections.empty(); });
      if (!rejections.empty()) {
        rejection = std::move(rejections.front());
        rejections.pop_front();
        have_rejection = true;
      } else if (!queue.empty() && !stopping) {
        job = std::move(queue.front());
        queue.pop_front();
        have_job = true;
      } else if (stopping) {
        break;
      }
    }
    if (have_rejection) {
      if (rejection.done) rejection.done(std::move(rejection.result));
    } else if (have_job) {
      if (auto* e = init.if_error()) {
        FrameResult r;
        r.tick = job.world.tick;
        r.format = job.params.format;
        r.error = "renderer unavailable: " + e->message;
        if (job.done) job.done(std::move(r));
      } else if (options.pipeline_encode && job.params.format == FrameFormat::Png) {
        std::vector<uint8_t> buffer;
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (!spare_rgba.empty()) {
            buffer = std::move(spare_rgba.back());
            spare_rgba.pop_back();
          }
        }
        FrameResult r = renderer.render_pixels(job.world, job.overlay, job.params, std::move(buffer));
        if (r.ok) {
          hand_to_encoder(Encoding{std::move(r), job.params.format, std::move(job.done)});
        } else if (job.done) {
          r.format = job.params.format;
          job.done(std::move(r));
        }
      } else {
        FrameResult r = renderer.render(job.world, job.overlay, job.params);
        if (job.done) job.done(std::move(r));
      }
    }
  }
  // Stopped: every request still queued gets its one reply.
  std::deque<Job> left;
  std::deque<Rejection> left_rejections;
  {
    std::lock_guard<std::mutex> lock(mutex);
    left.swap(queue);
    left_rejections.swap(rejections);
  }
  for (auto& rj : left_rejections)
    if (rj.done) rj.done(std::move(rj.result));
  for (auto& j : left) {
    FrameResult r;
    r.tick = j.world.tick;
    r.format = j.params.format;
    r.error = "frame service stopped before the frame was rendered";
    if (j.done) j.done(std::move(r));
  }
}

FrameService::FrameService(const Track& track) : FrameService(track, FrameServiceOptions{}) {}

FrameService::FrameService(const Track& track, const FrameServiceOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->geometry = build_scene_geometry(track, options.geometry);
}

FrameService::~FrameService() { stop(); }

Result<void> FrameService::start() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->started) return impl_->start_result;
    impl_->started = true;
    impl_->stopping = false;
  }
  std::promise<Result<void>> ready;
  std::future<Result<void>> result = ready.get_future();
  impl_->encode_stopping = false;
  impl_->encode_thread = std::thread([this] { impl_->run_encoder(); });
  impl_->thread = std::thread([this, p = std::move(ready)]() mutable { impl_->run(std::move(p)); });
  Result<void> started = result.get();
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->start_result = started;
  return started;
}

void FrameService::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (!impl_->started) return;
    impl_->stopping = true;
  }
  impl_->cv.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->encode_stopping = true;  // the encoder finishes what it holds, then exits
  }
  impl_->encode_cv.notify_all();
  if (impl_->encode_thread.joinable()) impl_->encode_thread.join();
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->started = false;
}

void FrameService::request(const World& world, const FrameOverlay& overlay, const FrameParams& params,
                           std::function<void(FrameResult)> done) {
  FrameResult rejected;
  rejected.tick = world.tick;
  rejected.format = params.format;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (!impl_->started || impl_->stopping) {
      rejected.error = "frame service is not running (start() not called or stopped)";
    } else if (auto v = validate_frame_params(params); !v) {
      rejected.error = v.error().message;
    } else if (impl_->queue.size() >= impl_->options.max_queue_depth) {
      rejected.error = "frame queue full (" + std::to_string(impl_->queue.size()) + " of " +
                       std::to_string(impl_->options.max_queue_depth) + " requests pending); retry later";
    } else {
      impl_->queue.push_back(Impl::Job{world, overlay, params, std::move(done)});
      impl_->cv.notify_one();
      return;
    }
    if (impl_->started && !impl_->stopping) {
      impl_->rejections.push_back(Impl::Rejection{std::move(rejected), std::move(done)});
      impl_->cv.notify_one();
      return;
    }
  }
  // No render thread to answer on: answer here.
  if (done) done(std::move(rejected));
}

size_t FrameService::queue_depth() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->queue.size();
}

}  // namespace tunesim
