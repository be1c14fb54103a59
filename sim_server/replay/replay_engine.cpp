#include "sim_server/replay/replay_engine.hpp"

#include "sim_server/replay/error_context.hpp"

namespace tunesim {

void apply_fault(const SnapshotRegistry& registry, const FaultInjection* fault, World& world) {
  if (!fault || fault->tick != world.tick) return;
  const int c = registry.find(fault->component);
  if (c >= 0) registry.at(c).perturb(world, fault->field);
}

Result<void> seek(const SnapshotRegistry& registry, const Track& track, const Recording& rec, uint64_t tick,
                  World& world, KeyframeStore* densify) {
  const History& h = rec.history;
  if (!h.active() || tick < h.first_tick() || tick > h.last_tick()) {
    const std::string range = "[" + std::to_string(h.first_tick()) + ", " + std::to_string(h.last_tick()) + "]";
    return Error{"tick: " + std::to_string(tick) + " outside history " + range, "tick", std::to_string(tick), range};
  }
  const Snapshot* key = rec.keyframes.at_or_before(tick);
  if (!key)
    return Error{"tick: no keyframe at or before " + std::to_string(tick), "tick", std::to_string(tick),
                 "a tick at or after a keyframe"};
  World w = world;
  if (auto restored = restore_snapshot(registry, *key, w); !restored) return restored;
  if (key->tick < tick) {
    History::Cursor c = h.cursor_at(key->tick + 1);
    TickInputs in;
    TickReport report;
    Snapshot snap;
    while (w.tick < tick) {
      h.read(c, in);
      report.events.clear();
      step_world(w, track, in, report);
      if (!densify) continue;
      const SnapshotCrc* crc = h.snapshot_crc_at(w.tick);
      if (!crc || densify->find(w.tick)) continue;
      take_snapshot(registry, w, snap);
      if (snap.crc.whole == crc->whole) densify->put(snap, false);
    }
  }
  world = w;
  return {};
}

DesyncReport localise_desync(const SnapshotRegistry& registry, const Track& track, const Recording& rec,
                             const World& start, const Snapshot& replayed_at_detected, const FaultInjection* fault) {
  const History& h = rec.history;
  DesyncReport r;
  r.last_matching_tick = start.tick;
  r.detected_at_tick = replayed_at_detected.tick;
  World rep = start;
  History::Cursor c = h.cursor_at(start.tick + 1);
  TickInputs in;
  TickReport report;
  Snapshot snap;
  bool found = false;
  while (rep.tick < r.detected_at_tick) {
    h.read(c, in);
    report.events.clear();
    step_world(rep, track, in, report);
    apply_fault(registry, fault, rep);
    take_snapshot(registry, rep, snap);
    const TickHash recorded = h.hash_at(rep.tick);
    const TickHash replayed = tick_hash_of(snap.crc);
    if (recorded == replayed) continue;
    found = true;
    r.first_diverging_tick = rep.tick;
    for (size_t i = 0; i < registry.size(); ++i)
      if (recorded.components[i] != replayed.components[i]) r.components.push_back(registry.at(i).name());
    // Reference: the same interval without the injected fault. When it reproduces the recorded
    // hash at the diverging tick, its state is the recorded one and fields can be named exactly.
    World ref = start;
    History::Cursor rc = h.cursor_at(start.tick + 1);
    while (ref.tick < rep.tick) {
      h.read(rc, in);
      report.events.clear();
      step_world(ref, track, in, report);
    }
    Snapshot ref_snap;
    take_snapshot(registry, ref, ref_snap);
    if (ref_snap.crc.whole == recorded.whole) {
      r.fields = diff_snapshots(registry, ref_snap, snap);
      r.fields_tick = rep.tick;
      r.fields_exact = true;
      if (r.components.empty())
        r.components = differing_components(registry, ref_snap.crc, snap.crc);
    }
    break;
  }
  if (!found) r.first_diverging_tick = r.detected_at_tick;
  if (!r.fields_exact) {
    if (const Snapshot* key = rec.keyframes.find(r.detected_at_tick)) {
      r.fields = diff_snapshots(registry, *key, replayed_at_detected);
      r.fields_tick = r.detected_at_tick;
      r.fields_exact = r.first_diverging_tick == r.detected_at_tick;
    }
    if (r.components.empty())
      if (const SnapshotCrc* crc = h.snapshot_crc_at(r.detected_at_tick))
        r.components = differing_components(registry, *crc, replayed_at_detected.crc);
  }
  return r;
}

Result<VerifyResult> verify_recording(const SnapshotRegistry& registry, const Track& track, const Recording& rec,
                                      const VerifyOptions& opt) {
  VerifyResult out;
  const History& h = rec.history;
  if (!h.active()) return error("history is empty");
  const uint64_t from = opt.from_tick.value_or(h.first_tick());
  const uint64_t to = opt.to_tick.value_or(h.last_tick());
  const std::string history_range = "[" + std::to_string(h.first_tick()) + ", " + std::to_string(h.last_tick()) + "]";
  if (from < h.first_tick() || from > h.last_tick())
    return Error{"from_tick: " + std::to_string(from) + " outside history " + history_range, "from_tick",
                 std::to_string(from), history_range};
  if (to < from || to > h.last_tick()) {
    const std::string range = "[" + std::to_string(from) + ", " + std::to_string(h.last_tick()) + "]";
    return Error{"to_tick: " + std::to_string(to) + " outside " + range, "to_tick", std::to_string(to), range};
  }
  const Snapshot* key = rec.keyframes.at_or_before(from);
  if (!key)
    return Error{"from_tick: no keyframe at or before " + std::to_string(from), "from_tick", std::to_string(from),
                 "a tick at or after a keyframe"};
  World w{};
  if (auto restored = restore_snapshot(registry, *key, w); !restored)
    return with_context("keyframe " + std::to_string(key->tick) + ": ", restored.error());
  out.from_tick = key->tick;
  out.to_tick = to;
  // A fault after a tick that is never simulated would pass silently: refuse it.
  if (opt.fault && (opt.fault->tick <= key->tick || opt.fault->tick > to)) {
    const std::string range = "[" + std::to_string(key->tick + 1) + ", " + std::to_string(to) + "]";
    return Error{"inject-desync tick = " + std::to_string(opt.fault->tick) + " is outside the verified ticks: must be in " +
                     range + " (history " + history_range + ")",
                 "inject-desync", std::to_string(opt.fault->tick), range};
  }
  const FaultInjection* fault = opt.fault ? &*opt.fault : nullptr;
  Snapshot snap;
  if (const SnapshotCrc* crc = h.snapshot_crc_at(w.tick)) {
    take_snapshot(registry, w, snap);
    if (snap.crc.whole != crc->whole)
      return error("keyframe " + std::to_string(w.tick) + ": its CRC does not match the snapshot CRC record");
    ++out.snapshots_compared;
  }
  World last_ok = w;
  History::Cursor c = h.cursor_at(w.tick + 1 <= h.last_tick() + 1 ? w.tick + 1 : h.last_tick() + 1);
  TickInputs in;
  TickReport report;
  while (w.tick < to) {
    h.read(c, in);
    report.events.clear();
    step_world(w, track, in, report);
    apply_fault(registry, fault, w);
    ++out.ticks_simulated;
    const SnapshotCrc* crc = h.snapshot_crc_at(w.tick);
    if (!crc) continue;
    take_snapshot(registry, w, snap);
    ++out.snapshots_compared;
    if (snap.crc.whole == crc->whole) {
      last_ok = w;
      continue;
    }
    out.desync = localise_desync(registry, track, rec, last_ok, snap, fault);
    break;
  }
  return out;
}

}  // namespace tunesim
