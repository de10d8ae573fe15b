include(GoogleTest)

# One executable per folder, mirroring plugin/ (docs/architecture.md).
function(flexcrank_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    FLEXCRANK_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
    FLEXCRANK_CLI="$<TARGET_FILE:flexcrank>")
  flexcrank_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

flexcrank_test(fe_test SOURCES fe/timoshenko_element_test.cpp fe/modes_test.cpp fe/rod_mesh_test.cpp
  fe/corotational_element_test.cpp
  LIBS flexcrank::mechanism)
flexcrank_test(mechanism_test SOURCES mechanism/kinematics_test.cpp
  mechanism/periodic_model_test.cpp mechanism/mode_kind_test.cpp LIBS flexcrank::mechanism)
flexcrank_test(hb_test SOURCES hb/harmonic_balance_test.cpp hb/floquet_test.cpp hb/modal_reduction_test.cpp
  hb/target_error_test.cpp hb/periodic_solution_test.cpp hb/lifetime_test.cpp hb/fourier_test.cpp hb/radau_test.cpp hb/block_tridiagonal_test.cpp
  LIBS flexcrank::hb flexcrank::model)
flexcrank_test(model_test SOURCES model/model_loader_test.cpp model/mechanism_spec_test.cpp model/planar_loader_test.cpp
  LIBS flexcrank::model)
flexcrank_test(cli_test SOURCES cli/cli_test.cpp cli/chart_layout_test.cpp cli/corotational_cli_test.cpp cli/mechanism_cli_test.cpp LIBS nlohmann_json::nlohmann_json flexcrank::hb flexcrank::model)
add_dependencies(cli_test flexcrank)

# The exported CMake package, used from a downstream project.
add_test(NAME install_consumer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.sh ${PROJECT_BINARY_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/install)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)

# The slider-crank's reference system (support/corotational_slider_crank.h),
# which the product's PlanarSliderCrank is tested against.
add_library(flexcrank_reference_slider_crank STATIC support/corotational_slider_crank.cpp)
target_link_libraries(flexcrank_reference_slider_crank PUBLIC flexcrank::simbody flexcrank::model)
target_include_directories(flexcrank_reference_slider_crank PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
flexcrank_warnings(flexcrank_reference_slider_crank)

flexcrank_test(simbody_test SOURCES simbody/slider_crank_test.cpp simbody/torque_energy_test.cpp
  simbody/stability_limits_test.cpp simbody/corotational_beam_test.cpp simbody/corotational_slider_crank_test.cpp
  simbody/corotational_run_test.cpp simbody/lifetime_test.cpp simbody/generalized_alpha_test.cpp
  simbody/planar_mechanism_test.cpp
  simbody/planar_loads_test.cpp
  simbody/planar_flexible_test.cpp
  simbody/planar_steady_test.cpp
  simbody/planar_state_test.cpp
  simbody/planar_alpha_test.cpp simbody/radau_iia_test.cpp
  simbody/planar_slider_crank_test.cpp
  LIBS flexcrank_reference_slider_crank flexcrank::simbody flexcrank::hb flexcrank::model)

# The examples run as tests: they must keep working, not only compile.
add_test(NAME example_flexible_rod_in_your_system
  COMMAND flexible_rod_in_your_system ${PROJECT_SOURCE_DIR}/models/fung_chen_1997.urdf)
add_test(NAME example_seed_mechanism COMMAND seed_mechanism ${PROJECT_SOURCE_DIR}/models/fung_chen_1997.urdf)
add_test(NAME example_flexible_pendulum COMMAND flexible_pendulum)
add_test(NAME example_four_bar_coupler_curve
  COMMAND four_bar_coupler_curve ${PROJECT_SOURCE_DIR}/models/four_bar.urdf)
