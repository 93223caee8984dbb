# ripsnav::planner: the centralized planner (thesis Ch. 4), one file per phase.
ripsnav_module(planner)
target_link_libraries(ripsnav_planner PUBLIC ripsnav::mission)
