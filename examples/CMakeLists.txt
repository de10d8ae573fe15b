# The command-line tool and the example programs.
add_library(flexcrank_cli STATIC flexcrank/cli_common.cpp flexcrank/svg_chart.cpp
  flexcrank/commands.cpp flexcrank/workprecision.cpp flexcrank/corotational.cpp)
target_include_directories(flexcrank_cli PUBLIC flexcrank)
find_package(Threads REQUIRED)
target_link_libraries(flexcrank_cli PUBLIC flexcrank::flexcrank flexcrank::simbody nlohmann_json::nlohmann_json
  Threads::Threads)
if(TARGET CLI11::CLI11)
  target_link_libraries(flexcrank_cli PUBLIC CLI11::CLI11)
endif()
flexcrank_warnings(flexcrank_cli)

add_executable(flexcrank flexcrank/main.cpp)
target_link_libraries(flexcrank PRIVATE flexcrank_cli)
flexcrank_warnings(flexcrank)
install(TARGETS flexcrank RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(seed_mechanism seed_mechanism.cpp)
target_link_libraries(seed_mechanism PRIVATE flexcrank::flexcrank)
flexcrank_warnings(seed_mechanism)

add_executable(flexible_rod_in_your_system flexible_rod_in_your_system.cpp)
target_link_libraries(flexible_rod_in_your_system PRIVATE flexcrank::flexcrank flexcrank::simbody)
flexcrank_warnings(flexible_rod_in_your_system)

add_executable(flexible_pendulum flexible_pendulum.cpp)
target_link_libraries(flexible_pendulum PRIVATE flexcrank_cli)
flexcrank_warnings(flexible_pendulum)
