ripsnav_module(maps)
target_link_libraries(ripsnav_maps PUBLIC ripsnav::geometry PRIVATE yaml-cpp nlohmann_json::nlohmann_json
                                          octomap)
