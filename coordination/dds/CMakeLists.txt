# ripsnav::dds: the Cyclone DDS transport. The only target that includes or links Cyclone.
idlc_generate(TARGET ripsnav_dds_msgs FILES ${CMAKE_CURRENT_SOURCE_DIR}/ripsnav_msgs.idl)
add_library(ripsnav_dds STATIC dds_transport.cpp)
add_library(ripsnav::dds ALIAS ripsnav_dds)
target_include_directories(ripsnav_dds PUBLIC ${CMAKE_SOURCE_DIR})
# The generated C sources and headers stay private: users see dds_transport.hpp only.
target_link_libraries(ripsnav_dds PUBLIC ripsnav::coordination PRIVATE ripsnav_dds_msgs CycloneDDS::ddsc)
