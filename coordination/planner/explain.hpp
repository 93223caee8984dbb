// Re-planning one step of a run folder (`ripsnav explain`): from the positions after step K-1,
// the planner plans step K again with every examined candidate recorded. Re-planning is
// deterministic, so it reproduces the recorded step.
#pragma once
#include <string>

namespace ripsnav {

// What the planner saw at step `step` of the run folder `dir`: fences, the first `limit`
// examined candidates with their keys and why they were rejected, the chosen tail, the path and
// its moves, as text. InputError (naming --step) for a step outside the recorded ones or at or
// after the first scenario event (events are not replayed yet).
std::string explain_step(const std::string& dir, int step, int limit = 40);

}  // namespace ripsnav
