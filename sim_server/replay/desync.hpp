#pragma once
// What a replay reports when re-simulation diverges from the recording, and the fault
// injection used to test that detector.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sim_server/replay/snapshot_processor.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

struct DesyncReport {
  uint64_t detected_at_tick = 0;       // snapshot tick whose CRC mismatched
  uint64_t last_matching_tick = 0;     // previous snapshot tick that matched (re-run start)
  uint64_t first_diverging_tick = 0;   // first tick whose state hash differs from the recording
  std::vector<std::string> components; // components that differ at first_diverging_tick
  std::vector<FieldDiff> fields;       // recorded vs replayed values at fields_tick
  uint64_t fields_tick = 0;            // tick the field values are from
  bool fields_exact = false;           // true when fields_tick == first_diverging_tick
  std::string summary() const;         // one line for logs and EVENTS
};

// --inject-desync TICK:COMPONENT.FIELD, e.g. "1234:chassis.velocity_m_per_s.x".
struct FaultInjection {
  uint64_t tick = 0;      // >= 1: perturbed right after this tick is simulated
  std::string component;  // a registered processor name
  std::string field;      // one of its field names
};
// Parses and checks the spec against the registry (component and field must exist).
Result<FaultInjection> parse_fault_injection(std::string_view spec, const SnapshotRegistry& registry);
// The error names the component / field and lists what is allowed.
Result<void> validate_fault_injection(const FaultInjection& f, const SnapshotRegistry& registry);

}  // namespace tunesim
