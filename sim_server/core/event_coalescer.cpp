#include "sim_server/core/event_coalescer.hpp"

#include <cmath>
#include <vector>

namespace tunesim {

namespace {
constexpr int kNewton = 0;
constexpr int kGrip = kWheelCount;
constexpr int kClamp = 2 * kWheelCount;
constexpr int kBlocker = 2 * kWheelCount + 1;

int wheel_of(int c) { return c < kClamp ? c % kWheelCount : -1; }
SimEventKind start_kind(int c) {
  if (c < kGrip) return SimEventKind::NewtonNotConverged;
  if (c < kClamp) return SimEventKind::GripLost;
  return c == kClamp ? SimEventKind::DamperClamp : SimEventKind::BlockerHit;
}
SimEventKind end_kind(int c) {
  if (c < kGrip) return SimEventKind::NewtonConverged;
  if (c < kClamp) return SimEventKind::GripRegained;
  return c == kClamp ? SimEventKind::DamperClampEnded : SimEventKind::BlockerContactEnded;
}
bool valid_wheel(int32_t w) { return w >= 0 && w < kWheelCount; }

void end_condition(ConditionState& c, int index, std::vector<SimEvent>& out) {
  const double lasted = static_cast<double>(c.last_seen_tick - c.started_tick + 1);
  out.push_back({end_kind(index), wheel_of(index), lasted});
  c.active = false;
}
void end_all(EventCoalescerState& s, std::vector<SimEvent>& out) {
  for (int i = 0; i < kConditionCount; ++i) {
    if (s.conditions[i].active) end_condition(s.conditions[i], i, out);
    s.conditions[i].level = false;
  }
}
}  // namespace

uint64_t end_quiet_ticks(double tick_dt_s) {
  if (!(tick_dt_s > 0)) return 1;
  const double n = std::ceil(0.1 / tick_dt_s - 1e-9);
  return n < 1 ? 1 : static_cast<uint64_t>(n);
}

void coalesce_events(EventCoalescerState& s, uint64_t tick, double tick_dt_s, bool blocker_contact,
                     TickReport& report) {
  std::vector<SimEvent> out;
  out.reserve(report.events.size());
  std::array<bool, kConditionCount> present{};
  std::array<double, kConditionCount> value{};
  bool reset_before = false, reset_after = false;
  for (const SimEvent& e : report.events) {
    switch (e.kind) {
      case SimEventKind::NewtonNotConverged:
        if (!valid_wheel(e.wheel)) break;
        present[kNewton + e.wheel] = true;
        value[kNewton + e.wheel] = e.value;
        continue;
      case SimEventKind::GripLost:
        if (!valid_wheel(e.wheel)) break;
        s.conditions[kGrip + e.wheel].level = true;
        value[kGrip + e.wheel] = e.value;
        continue;
      case SimEventKind::GripRegained:
        if (!valid_wheel(e.wheel)) break;
        s.conditions[kGrip + e.wheel].level = false;
        continue;
      case SimEventKind::DamperClamp:
        present[kClamp] = true;
        continue;
      case SimEventKind::BlockerHit:
        present[kBlocker] = true;
        value[kBlocker] = e.value;
        continue;
      case SimEventKind::CarReset:  // applied before this tick's physics
        reset_before = true;
        break;
      case SimEventKind::StateNotFinite:  // the car was reset after this tick's physics
        reset_after = true;
        break;
      default:
        break;
    }
    out.push_back(e);
  }
  std::vector<SimEvent> coalesced;
  if (reset_before) end_all(s, coalesced);
  present[kBlocker] = present[kBlocker] || blocker_contact;
  for (int w = 0; w < kWheelCount; ++w) present[kGrip + w] = s.conditions[kGrip + w].level;
  const uint64_t quiet = end_quiet_ticks(tick_dt_s);
  for (int i = 0; i < kConditionCount; ++i) {
    ConditionState& c = s.conditions[i];
    if (present[i]) {
      if (!c.active) {
        c.active = true;
        c.started_tick = tick;
        c.value = value[i];
        coalesced.push_back({start_kind(i), wheel_of(i), value[i]});
      } else {
        ++s.events_folded;
      }
      c.last_seen_tick = tick;
      if (i < kGrip) ++s.newton_failure_ticks;
      else if (i < kClamp) ++s.grip_loss_ticks;
      else if (i == kClamp) ++s.damper_clamp_ticks;
      else ++s.blocker_contact_ticks;
    } else if (c.active && tick - c.last_seen_tick >= quiet) {
      end_condition(c, i, coalesced);
    }
  }
  if (reset_after) end_all(s, coalesced);
  out.insert(out.end(), coalesced.begin(), coalesced.end());
  report.events.swap(out);
}

}  // namespace tunesim
