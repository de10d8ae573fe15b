# Small programs a user reads in one sitting; each runs as a test.
add_executable(seed_mechanism seed_mechanism.cpp)
target_link_libraries(seed_mechanism PRIVATE flexcrank::flexcrank)
flexcrank_warnings(seed_mechanism)

add_executable(flexible_rod_in_your_system flexible_rod_in_your_system.cpp)
target_link_libraries(flexible_rod_in_your_system PRIVATE flexcrank::flexcrank flexcrank::simbody)
flexcrank_warnings(flexible_rod_in_your_system)

add_executable(flexible_pendulum flexible_pendulum.cpp)
target_link_libraries(flexible_pendulum PRIVATE flexcrank::simbody flexcrank_svg_chart)
flexcrank_warnings(flexible_pendulum)

add_executable(four_bar_coupler_curve four_bar_coupler_curve.cpp)
target_link_libraries(four_bar_coupler_curve PRIVATE flexcrank::simbody)
flexcrank_warnings(four_bar_coupler_curve)
