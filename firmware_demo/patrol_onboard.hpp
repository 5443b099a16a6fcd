#pragma once
/// \file
/// The patrol observer as firmware: one program for the host, aarch64 Linux and the Cortex-M7.
/// It holds the small patrol map (124 patroller states) and what an observer saw of two
/// patrollers in 90 steps (patrol_log.inc) as constant data, learns the patrollers' rewards and
/// their equilibrium with mIRL*+Int, predicts them from where they were last seen, plans the
/// observer's way past them, learns their transition function from the same log (transition
/// features, chapter 5) and prints one JSON object. Everything in it but the "target" member
/// is the same, byte for byte, on every target; firmware_demo/README.md explains the fields.

namespace irl::firmware {

/// Runs the observer and prints its JSON report through irl::platform::WriteText, one member per
/// line. Returns 0 on success, or 1 after printing a report whose "status" names the step that
/// failed. Uses only static storage; allocates nothing.
int RunPatrolOnboard();

}  // namespace irl::firmware
