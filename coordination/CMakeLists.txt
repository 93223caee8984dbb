ripsnav_module(coordination)
target_link_libraries(ripsnav_coordination PUBLIC ripsnav::topology ripsnav::maps OpenMP::OpenMP_CXX)
