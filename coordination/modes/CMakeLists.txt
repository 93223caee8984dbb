# ripsnav::modes: the in-process planners of a scenario's mode (centralized Planner, decentralized
# agents) as a PlannerSource for the mission API (coordination/mission/session.hpp).
ripsnav_module(modes)
target_link_libraries(ripsnav_modes PUBLIC ripsnav::planner ripsnav::decentralized ripsnav::mission)
