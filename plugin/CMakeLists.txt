# One target per folder (docs/architecture.md): element math never includes
# Simbody or urdfdom.
function(flexcrank_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(flexcrank_${name} ${ARG_SOURCES})
  add_library(flexcrank::${name} ALIAS flexcrank_${name})
  set_target_properties(flexcrank_${name} PROPERTIES EXPORT_NAME ${name}
    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(flexcrank_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(flexcrank_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  target_compile_features(flexcrank_${name} PUBLIC cxx_std_17)
  flexcrank_warnings(flexcrank_${name})
  install(TARGETS flexcrank_${name} EXPORT flexcrankTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

flexcrank_library(fe
  SOURCES src/fe/beam_section.cpp src/fe/timoshenko_element.cpp src/fe/rod_mesh.cpp
          src/fe/corotational_element.cpp
  PUBLIC Eigen3::Eigen)
flexcrank_library(mechanism
  SOURCES src/mechanism/slider_crank_kinematics.cpp src/mechanism/periodic_model.cpp
  PUBLIC flexcrank::fe)
flexcrank_library(hb
  SOURCES src/hb/fourier.cpp src/hb/periodic_solution.cpp src/hb/harmonic_balance.cpp
          src/hb/radau.cpp src/hb/floquet.cpp src/hb/steady_state.cpp src/hb/target_error.cpp src/hb/block_tridiagonal.cpp
          src/hb/harmonic_major.cpp src/hb/node_major.cpp
  PUBLIC flexcrank::mechanism)
# Element math: Eigen's internal assertions off (a pure speed switch; it
# changes no layout, unlike NDEBUG for Simbody).
foreach(t fe mechanism hb)
  target_compile_definitions(flexcrank_${t} PRIVATE EIGEN_NO_DEBUG)
endforeach()

flexcrank_library(model
  SOURCES src/model/mechanism_spec.cpp src/model/model_loader.cpp src/model/state_file.cpp
          src/model/urdf_fidelity.cpp src/model/xml_reader.cpp src/model/urdf_document.cpp src/model/planar_loader.cpp
          src/model/planar_slider_crank.cpp
  PUBLIC flexcrank::mechanism
  PRIVATE urdfdom::urdfdom_model PkgConfig::TINYXML console_bridge::console_bridge)

# Simbody adapters (built without NDEBUG: see cmake/FlexcrankTargets.cmake).
flexcrank_library(simbody
  SOURCES src/simbody/slider_crank_system.cpp src/simbody/node_body_slider_crank.cpp
          src/simbody/corotational_beam.cpp src/simbody/consistent_slider_crank.cpp
          src/simbody/time_domain.cpp src/simbody/integrators.cpp src/simbody/corotational_run.cpp
          src/simbody/corotational_start.cpp src/simbody/generalized_alpha.cpp
          src/simbody/planar_mechanism.cpp src/simbody/planar_run.cpp src/simbody/planar_shooting.cpp src/simbody/planar_state.cpp
          src/simbody/stepping.cpp
          src/simbody/cpodes_stepper.cpp src/simbody/fixed_step.cpp src/simbody/radau_iia.cpp
          src/simbody/slider_crank_sample.cpp src/simbody/flexible_slider_crank.cpp src/simbody/planar_slider_crank.cpp
  PUBLIC flexcrank::hb flexcrank::model SimTKsimbody SimTKmath SimTKcommon)
target_include_directories(flexcrank_simbody SYSTEM PUBLIC ${Simbody_INCLUDE_DIR})
# Debian's Simbody is built without NDEBUG and SimTKcommon's layout depends
# on it: every consumer that includes these headers must not define it. The
# compile options come after CMAKE_CXX_FLAGS_RELEASE's -DNDEBUG, so this
# undoes it for downstream Release builds too (tests/install checks it).
target_compile_options(flexcrank_simbody INTERFACE -UNDEBUG)

# The umbrella target another project links: flexcrank::flexcrank.
# (The CMake target is flexcrank_all because the executable is `flexcrank`.)
add_library(flexcrank_all INTERFACE)
add_library(flexcrank::flexcrank ALIAS flexcrank_all)
set_target_properties(flexcrank_all PROPERTIES EXPORT_NAME flexcrank)
target_link_libraries(flexcrank_all INTERFACE flexcrank_fe flexcrank_mechanism flexcrank_hb
  flexcrank_model flexcrank_simbody)
install(TARGETS flexcrank_all EXPORT flexcrankTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
