# harbour-dashboard: HTTP + WebSocket server of the live page. All Boost.Beast code is in
# src/http_server.cpp (slow to compile); the node and main never include it.
find_package(Boost 1.74 REQUIRED)
harbour_add_library(dashboard SOURCES src/http_server.cpp src/dashboard_node.cpp
  DEPS harbour::dds harbour::node harbour::protocol harbour::dynamics harbour::logstore harbour::common
       spdlog::spdlog fmt::fmt Threads::Threads
  PRIVATE_DEPS Boost::headers nlohmann_json::nlohmann_json)
harbour_add_executable(harbour-dashboard SOURCES main.cpp DEPS harbour::dashboard harbour::node)
# The page is share/harbour/www (cmake/HarbourShare.cmake), installed and in the build tree.
