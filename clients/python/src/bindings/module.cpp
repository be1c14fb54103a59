// tunesim._core: the nanobind module behind the tunesim package. Thin conversions only; the work
// is in sim_core / evaluate / tuning_spec, which know nothing about Python. The GIL is released
// wherever the simulation runs (SimCore.step, evaluate_batch).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <stdexcept>
#include <string>

#include "evaluate.hpp"
#include "sim_core.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/config/tuning_json.hpp"
#include "sim_server/replay/world_processors.hpp"
#include "sim_server/study/metric_names.hpp"
#include "sim_server/tuning/parameter_table.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace tunesim;
using namespace tunesim::py;

namespace {

using Assignments = std::vector<std::pair<std::string, std::string>>;

TuningSpec make_spec(const std::string& file, const Assignments& assignments, double dt_s, bool force) {
  return TuningSpec{file, assignments, dt_s, force};
}

// A numpy array that owns the moved vector (freed when the array is).
template <class T, class Elem = T>
nb::object to_numpy(std::vector<T>&& v, std::vector<size_t> shape) {
  auto* heap = new std::vector<T>(std::move(v));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return nb::cast(nb::ndarray<nb::numpy, Elem>(heap->data(), shape.size(), shape.data(), owner));
}

nb::dict metrics_dict(const MetricValues& metrics) {
  nb::dict d;
  for (const auto& [name, value] : metrics) d[nb::str(name.c_str())] = value;
  return d;
}

nb::dict result_dict(Result<EvalResult>& evaluated) {
  nb::dict d;
  if (auto* e = evaluated.if_error()) {
    d["error"] = e->message;
    return d;
  }
  EvalResult& r = *evaluated;
  d["manoeuvre"] = r.manoeuvre;
  d["metrics"] = metrics_dict(r.metrics);
  d["simulated_s"] = r.simulated_s;
  if (r.has_telemetry) {
    Telemetry& t = r.telemetry;
    const size_t n = t.t_s.size();
    nb::dict tel;
    tel["t_s"] = to_numpy(std::move(t.t_s), {n});
    tel["speed_m_per_s"] = to_numpy(std::move(t.speed_m_per_s), {n});
    tel["height_m"] = to_numpy(std::move(t.height_m), {n});
    tel["pitch_rad"] = to_numpy(std::move(t.pitch_rad), {n});
    tel["roll_rad"] = to_numpy(std::move(t.roll_rad), {n});
    tel["yaw_rate_rad_per_s"] = to_numpy(std::move(t.yaw_rate_rad_per_s), {n});
    tel["compression_fraction"] = to_numpy(std::move(t.compression_fraction), {n, kWheelCount});
    tel["suspension_length_m"] = to_numpy(std::move(t.suspension_length_m), {n, kWheelCount});
    tel["normal_force_n"] = to_numpy(std::move(t.normal_force_n), {n, kWheelCount});
    tel["in_contact"] = to_numpy<uint8_t, bool>(std::move(t.in_contact), {n, kWheelCount});
    tel["sliding"] = to_numpy<uint8_t, bool>(std::move(t.sliding), {n, kWheelCount});
    d["telemetry"] = tel;
  }
  return d;
}

nb::list parameter_list() {
  nb::list out;
  for (const ParameterInfo& p : parameter_table()) {
    nb::dict d;
    d["key"] = p.key();
    d["section"] = p.section;
    d["name"] = p.name;
    d["unit"] = p.unit;
    d["kind"] = p.kind == ParameterKind::kScalar ? "scalar" : "array";
    if (p.kind == ParameterKind::kScalar) d["default"] = p.default_value;
    else d["default"] = p.default_values;
    d["min"] = p.min_value;
    d["max"] = p.max_value;
    d["max_exclusive"] = p.max_exclusive;
    d["range"] = p.range_text();
    if (p.kind == ParameterKind::kArray) {
      d["min_count"] = p.min_count;
      d["max_count"] = p.max_count;
    }
    d["help"] = p.description;
    out.append(d);
  }
  return out;
}

std::string tuning_report_json(const ResolvedTuning& t) {
  return solve_result_to_json(t.designer, t.solved).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nb::bytes to_bytes(const std::vector<uint8_t>& v) { return nb::bytes(reinterpret_cast<const char*>(v.data()), v.size()); }

const SnapshotRegistry& world_registry() {
  static const SnapshotRegistry registry = [] {
    SnapshotRegistry r;
    register_world_processors(r);
    return r;
  }();
  return registry;
}

// A snapshot from its parts (pickle, files): the images must fit the registry; CRCs are recomputed.
Snapshot snapshot_from(uint64_t tick, nb::bytes data, const std::vector<uint32_t>& offsets) {
  const SnapshotRegistry& reg = world_registry();
  if (offsets.size() != reg.size() + 1) {
    throw std::invalid_argument("snapshot offsets: " + std::to_string(offsets.size()) + " given, must be " +
                                std::to_string(reg.size() + 1) + " (one per component + 1)");
  }
  if (offsets.front() != 0 || offsets.back() != data.size())
    throw std::invalid_argument("snapshot offsets must start at 0 and end at the data size " + std::to_string(data.size()));
  for (size_t i = 0; i < reg.size(); ++i) {
    if (offsets[i + 1] - offsets[i] != reg.at(i).byte_size() || offsets[i + 1] < offsets[i])
      throw std::invalid_argument("snapshot component " + reg.at(i).name() + ": image of " +
                                  std::to_string(offsets[i + 1] - offsets[i]) + " bytes, must be " +
                                  std::to_string(reg.at(i).byte_size()));
  }
  Snapshot s;
  s.tick = tick;
  const auto* p = static_cast<const uint8_t*>(static_cast<const void*>(data.c_str()));
  s.bytes.assign(p, p + data.size());
  s.offsets = offsets;
  compute_crcs(reg, s);
  return s;
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "tunesim's C++ simulation core (use the tunesim package, not this module directly)";

  m.def("parameters", &parameter_list,
        "The designer parameter table in file order: one dict per parameter with key, section, name, unit, kind, "
        "default, min, max, max_exclusive, range, min_count / max_count (arrays) and help.");
  m.def("metric_names", [] {
    std::vector<std::pair<std::string, std::string>> out;
    for (const MetricInfo& i : kMetricInfos) out.emplace_back(i.name, i.meaning);
    return out;
  }, "Every metric a manoeuvre may report, with what it measures.");

  m.def("tuning_report", [](const std::string& file, const Assignments& assignments, double dt_s, bool force) {
    const auto t = resolve_tuning(make_spec(file, assignments, dt_s, force));
    if (auto* e = t.if_error()) throw std::invalid_argument(e->message);
    return tuning_report_json(*t);
  }, "file"_a, "assignments"_a, "dt_s"_a, "force"_a, "The solver's report (JSON text) of a tuning; ValueError names key, value and range.");
  m.def("tuning_toml", [](const std::string& file, const Assignments& assignments) {
    // The designer values as given: a tuning the solver refuses is still written out.
    const auto designer = resolve_designer(make_spec(file, assignments, kDefaultTickDtS, true));
    if (auto* e = designer.if_error()) throw std::invalid_argument(e->message);
    return tuning_to_toml(*designer);
  }, "file"_a, "assignments"_a, "A tuning as a designer TOML document (what tunesim-tune and the daemon read).");

  m.def("evaluate_batch",
        [](const std::vector<std::tuple<std::string, std::string, Assignments, double, bool>>& jobs,
           const std::string& manoeuvre_dir, double rate_hz, int threads) {
          std::vector<EvalJob> batch;
          batch.reserve(jobs.size());
          for (const auto& [manoeuvre, file, assignments, dt_s, force] : jobs)
            batch.push_back({manoeuvre, make_spec(file, assignments, dt_s, force)});
          std::vector<Result<EvalResult>> results;
          {
            nb::gil_scoped_release release;
            results = evaluate_batch(batch, manoeuvre_dir, rate_hz, threads);
          }
          nb::list out;
          for (Result<EvalResult>& r : results) out.append(result_dict(r));
          return out;
        },
        "jobs"_a, "manoeuvre_dir"_a, "rate_hz"_a, "threads"_a,
        "Runs (manoeuvre, tuning file, assignments, dt_s, force) jobs; one dict per job, with 'error' when it failed.");

  nb::class_<Snapshot>(m, "Snapshot", "Every world component's image at one tick, with CRC-32s (the replay module's).")
      .def("__init__", [](Snapshot* self, uint64_t tick, nb::bytes data, const std::vector<uint32_t>& offsets) {
        new (self) Snapshot(snapshot_from(tick, data, offsets));
      }, "tick"_a, "data"_a, "offsets"_a, "A snapshot from tick, data and offsets (as a Snapshot gives them); the CRCs are recomputed.")
      .def("__getstate__", [](const Snapshot& s) { return std::make_tuple(s.tick, to_bytes(s.bytes), s.offsets); })
      .def("__setstate__", [](Snapshot& self, const std::tuple<uint64_t, nb::bytes, std::vector<uint32_t>>& state) {
        new (&self) Snapshot(snapshot_from(std::get<0>(state), std::get<1>(state), std::get<2>(state)));
      })
      .def_ro("tick", &Snapshot::tick)
      .def_prop_ro("crc", [](const Snapshot& s) { return s.crc.whole; }, "CRC-32 of the component CRCs (the daemon's snapshot CRC)")
      .def_prop_ro("component_crcs", [](const Snapshot& s) { return s.crc.components; })
      .def_prop_ro("data", [](const Snapshot& s) { return to_bytes(s.bytes); }, "the component images back to back")
      .def_prop_ro("offsets", [](const Snapshot& s) { return s.offsets; });

  nb::class_<SimCore>(m, "SimCore", "The engine of tunesim.Sim.")
      .def("__init__", [](SimCore* self, const std::string& track, const std::string& file, const Assignments& assignments,
                          double dt_s, bool force) { new (self) SimCore(track, make_spec(file, assignments, dt_s, force)); },
           "track_path"_a, "tuning_file"_a, "assignments"_a, "dt_s"_a, "force"_a)
      .def("step", [](SimCore& s, uint64_t ticks) {
        nb::gil_scoped_release release;
        s.step(ticks);
      }, "ticks"_a)
      .def("set_input", [](SimCore& s, double throttle, double brake, double steer, double handbrake) {
        s.set_input(InputValues{throttle, brake, steer, handbrake});
      }, "throttle"_a, "brake"_a, "steer"_a, "handbrake"_a)
      .def("held_inputs", [](const SimCore& s) {
        const InputValues& v = s.held_inputs();
        return std::make_tuple(v.throttle, v.brake, v.steer, v.handbrake);
      })
      .def("path_follower_inputs", [](SimCore& s) {
        const InputValues v = s.path_follower_inputs();
        return std::make_tuple(v.throttle, v.brake, v.steer, v.handbrake);
      })
      .def_prop_ro("lap_completed", &SimCore::lap_completed)
      .def("queue_event", [](SimCore& s, const std::string& name) {
        const auto e = input_event_from_string(name);
        if (!e) throw std::invalid_argument("event = '" + name + "' is not an input event: must be one of reset_car, shift_up, shift_down, toggle_auto_gearbox");
        s.queue_event(*e);
      }, "name"_a)
      .def("retune", [](SimCore& s, const std::string& file, const Assignments& assignments, double dt_s, bool force) {
        s.retune(make_spec(file, assignments, dt_s, force));
      }, "tuning_file"_a, "assignments"_a, "dt_s"_a, "force"_a)
      .def("write_state", [](const SimCore& s, nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu> out) {
        s.write_state(std::span<double>(out.data(), out.shape(0)));
      }, "out"_a)
      .def_static("state_layout", &SimCore::state_layout)
      .def_prop_ro("tick", [](const SimCore& s) { return s.world().tick; })
      .def_prop_ro("tick_dt_s", [](const SimCore& s) { return s.world().params.tick_dt_s; })
      .def("snapshot", &SimCore::snapshot)
      .def("restore", &SimCore::restore, "snapshot"_a)
      .def("component_names", [](const SimCore& s) {
        std::vector<std::string> names;
        for (size_t i = 0; i < s.registry().size(); ++i) names.push_back(s.registry().at(i).name());
        return names;
      })
      .def("state_message", [](const SimCore& s, bool paused, int run_mode, double speed_factor, int replay_mode,
                               int64_t tuning_revision) {
        if (run_mode < 0 || run_mode > 2) throw std::invalid_argument("run_mode = " + std::to_string(run_mode) + " is not allowed: must be 0, 1 or 2");
        return to_bytes(s.state_message({paused, run_mode, speed_factor, replay_mode, tuning_revision}));
      }, "paused"_a, "run_mode"_a, "speed_factor"_a, "replay_mode"_a, "tuning_revision"_a)
      .def("tuning_report", [](const SimCore& s) { return tuning_report_json(s.tuning()); })
      .def("tuning_toml", [](const SimCore& s) { return tuning_to_toml(s.tuning().designer); })
      .def("last_events", [](const SimCore& s) {
        std::vector<std::tuple<std::string, int, double>> out;
        for (const SimEvent& e : s.last_report().events) out.emplace_back(to_string(e.kind), e.wheel, e.value);
        return out;
      });
}
