# The command-line tool and the chart writer it (and the examples) use.

# A dependency-free SVG chart writer: its own small target.
add_library(flexcrank_svg_chart STATIC svg_chart/svg_chart.cpp)
target_include_directories(flexcrank_svg_chart PUBLIC svg_chart)
flexcrank_warnings(flexcrank_svg_chart)

# The subcommands as a library, so that the tests can link what main links.
add_library(flexcrank_cli STATIC
  flexcrank/options.cpp flexcrank/errors.cpp flexcrank/output_files.cpp flexcrank/json_writer.cpp
  flexcrank/target_error_options.cpp
  flexcrank/modes_command.cpp flexcrank/hb_command.cpp flexcrank/sweep_command.cpp flexcrank/simulate_command.cpp
  flexcrank/compare_command.cpp flexcrank/stability_command.cpp flexcrank/workprecision_command.cpp
  flexcrank/linearization_command.cpp flexcrank/corotational_command.cpp flexcrank/mechanism_command.cpp)
target_include_directories(flexcrank_cli PUBLIC flexcrank)
find_package(Threads REQUIRED)
target_link_libraries(flexcrank_cli PUBLIC flexcrank::flexcrank flexcrank_svg_chart nlohmann_json::nlohmann_json
  Threads::Threads)
if(TARGET CLI11::CLI11)
  target_link_libraries(flexcrank_cli PUBLIC CLI11::CLI11)
endif()
flexcrank_warnings(flexcrank_cli)

add_executable(flexcrank flexcrank/main.cpp)
target_link_libraries(flexcrank PRIVATE flexcrank_cli)
flexcrank_warnings(flexcrank)
install(TARGETS flexcrank RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
