# ripsnav::decentralized: the robots as agents (one file per stage of their step), the in-process
# runtime, the simulated network and the reliable link.
ripsnav_module(decentralized)
target_link_libraries(ripsnav_decentralized PUBLIC ripsnav::mission)
