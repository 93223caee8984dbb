ripsnav_module(topology)
target_link_libraries(ripsnav_topology PUBLIC ripsnav::geometry OpenMP::OpenMP_CXX)
