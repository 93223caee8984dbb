# CGAL lives only in the *_exact.cpp files; they share one precompiled header.
file(GLOB exact_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_exact.cpp)
file(GLOB plain_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM plain_srcs ${exact_srcs})

add_library(ripsnav_geometry_exact OBJECT ${exact_srcs})
target_include_directories(ripsnav_geometry_exact PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ripsnav_geometry_exact PUBLIC CGAL::CGAL Eigen3::Eigen)
target_precompile_headers(ripsnav_geometry_exact PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cgal_pch.hpp)
set_target_properties(ripsnav_geometry_exact PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(ripsnav_geometry STATIC ${plain_srcs} $<TARGET_OBJECTS:ripsnav_geometry_exact>)
add_library(ripsnav::geometry ALIAS ripsnav_geometry)
target_include_directories(ripsnav_geometry PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ripsnav_geometry PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE CGAL::CGAL embree)
