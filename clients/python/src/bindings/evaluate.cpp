#include "evaluate.hpp"

#include <atomic>
#include <map>
#include <mutex>
#include <thread>
#include <variant>

#include "sim_server/config/manoeuvre_setup.hpp"
#include "sim_server/study/report.hpp"
#include "sim_server/study/runner.hpp"

namespace tunesim::py {

namespace {

Telemetry resample(const Trace& trace, const PhysicsParams& params, double rate_hz) {
  Telemetry t;
  const SuspensionParams& sp = params.suspension;
  for (size_t i : resample_indices(trace, rate_hz)) {
    const TraceSample& s = trace.samples[i];
    t.t_s.push_back(s.t_s);
    t.speed_m_per_s.push_back(s.speed_m_per_s);
    t.height_m.push_back(s.height_m);
    t.pitch_rad.push_back(s.pitch_rad);
    t.roll_rad.push_back(s.roll_rad);
    t.yaw_rate_rad_per_s.push_back(s.yaw_rate_rad_per_s);
    for (int w = 0; w < kWheelCount; ++w) {
      // Same expression as the telemetry CSV (report.cpp), so the columns agree bit for bit.
      t.compression_fraction.push_back((sp.max_length_m - s.suspension_length_m[w]) / (sp.max_length_m - sp.min_length_m));
      t.suspension_length_m.push_back(s.suspension_length_m[w]);
      t.normal_force_n.push_back(s.normal_force_n[w]);
      t.in_contact.push_back(s.in_contact[w]);
      t.sliding.push_back(s.sliding[w]);
    }
  }
  return t;
}

// Manoeuvre files are read once per batch; the setups are shared read-only by the threads.
class SetupCache {
 public:
  explicit SetupCache(std::string dir) : dir_(std::move(dir)) {}
  const Result<ManoeuvreSetup>& get(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = cache_.find(name);
    if (it == cache_.end()) it = cache_.emplace(name, load_manoeuvre_setup(name, dir_)).first;
    return it->second;
  }

 private:
  std::string dir_;
  std::mutex mutex_;
  std::map<std::string, Result<ManoeuvreSetup>> cache_;
};

Result<EvalResult> evaluate_one(const EvalJob& job, SetupCache& setups, double rate_hz) {
  EvalResult out;
  const auto& setup_or = setups.get(job.manoeuvre);
  if (auto* e = setup_or.if_error()) return *e;
  const ManoeuvreSetup& setup = *setup_or;
  out.manoeuvre = setup.manoeuvre.name;
  const auto tuning = resolve_tuning(job.tuning);
  if (auto* e = tuning.if_error()) return *e;
  const PhysicsParams& physics = tuning->solved.physics;
  const Result<Trace> r = run_manoeuvre(setup.manoeuvre, setup.track, physics);
  if (auto* e = r.if_error()) return Error{job.manoeuvre + ": " + e->message, e->field, e->value, e->range};
  out.metrics = compute_metrics(setup.manoeuvre, *r, physics);
  out.simulated_s = r->samples.empty() ? 0.0 : r->samples.back().t_s;
  if (rate_hz > 0) {
    out.has_telemetry = true;
    out.telemetry = resample(*r, physics, rate_hz);
  }
  return out;
}

}  // namespace

std::vector<Result<EvalResult>> evaluate_batch(const std::vector<EvalJob>& jobs, const std::string& manoeuvre_dir,
                                               double rate_hz, int threads) {
  std::vector<Result<EvalResult>> results(jobs.size(), Result<EvalResult>(EvalResult{}));
  SetupCache setups(manoeuvre_dir);
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i; (i = next.fetch_add(1)) < jobs.size();) results[i] = evaluate_one(jobs[i], setups, rate_hz);
  };
  const size_t n = std::min<size_t>(threads < 1 ? 1 : threads, jobs.size());
  std::vector<std::thread> pool;
  for (size_t k = 1; k < n; ++k) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return results;
}

}  // namespace tunesim::py
