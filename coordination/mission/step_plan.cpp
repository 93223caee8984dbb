// The names of the plan's enums (planner.hpp), apart from the Planner: the run folder and the
// mission need them, and the DDS world process links no Planner (ripsnav::mission).
#include "coordination/mission/step_plan.hpp"

namespace ripsnav {

const char* to_string(FrontierKind k) {
  switch (k) {
    case FrontierKind::Fence: return "fence";
    case FrontierKind::Degenerate1: return "degenerate-1";
    case FrontierKind::Degenerate0: return "degenerate-0";
    case FrontierKind::Passage: return "passage";
  }
  return "?";
}

const char* to_string(Reject r) {
  switch (r) {
    case Reject::None: return "chosen";
    case Reject::NoVirtualNode: return "no_virtual_node";
    case Reject::Obstacle: return "obstacle_or_bounds";
    case Reject::BodyOverlap: return "body_overlap";
    case Reject::CutsSensingEdge: return "cuts_sensing_edge";
    case Reject::NotVisible: return "not_visible";
    case Reject::NoProgress: return "no_progress";
    case Reject::PushBlocked: return "push_blocked";
    case Reject::CapReached: return "cap_reached";
  }
  return "?";
}

}  // namespace ripsnav
