# Navigation: the harbour's local frame from a WGS-84 datum (GeographicLib), the estimator that
# turns fixes, heading and rate of turn into a ship state, the mapping from NMEA sentences to
# those measurements, and the simulated receiver; harbour files (datum and berth) read like ship
# files. Pure C++, no DDS, no sockets.
file(GLOB harbour_nav_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
harbour_add_library(nav SOURCES ${harbour_nav_sources}
  DEPS harbour::nmea harbour::dynamics harbour::config harbour::common Eigen3::Eigen
       ${GeographicLib_LIBRARIES})
target_include_directories(harbour_nav PUBLIC ${GeographicLib_INCLUDE_DIRS})
