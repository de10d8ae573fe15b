# Google Benchmark programs (speed goals are measured here, never in tests).
add_executable(bench_hb hb_bench.cpp)
target_link_libraries(bench_hb PRIVATE flexcrank::flexcrank benchmark::benchmark)
target_compile_definitions(bench_hb PRIVATE FLEXCRANK_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
flexcrank_warnings(bench_hb)

add_executable(bench_simulate simulate_bench.cpp)
target_link_libraries(bench_simulate PRIVATE flexcrank::flexcrank)
target_compile_definitions(bench_simulate PRIVATE FLEXCRANK_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
flexcrank_warnings(bench_simulate)

add_executable(bench_corotational corotational_bench.cpp)
target_link_libraries(bench_corotational PRIVATE flexcrank::flexcrank)
target_compile_definitions(bench_corotational PRIVATE FLEXCRANK_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
flexcrank_warnings(bench_corotational)

# Accuracy per node of the corotational beam (docs/model.md; writes the chart).
find_package(Threads REQUIRED)
add_executable(bench_corotational_convergence corotational_convergence.cpp)
target_link_libraries(bench_corotational_convergence PRIVATE flexcrank::flexcrank flexcrank_svg_chart Threads::Threads)
target_compile_definitions(bench_corotational_convergence PRIVATE FLEXCRANK_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
flexcrank_warnings(bench_corotational_convergence)

# Work against precision of the corotational integrators (docs/benchmarks.md; writes the chart).
add_executable(bench_corotational_workprecision corotational_workprecision.cpp)
target_link_libraries(bench_corotational_workprecision PRIVATE flexcrank::flexcrank flexcrank_svg_chart Threads::Threads)
target_compile_definitions(bench_corotational_workprecision PRIVATE FLEXCRANK_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
flexcrank_warnings(bench_corotational_workprecision)

add_executable(bench_corotational_period corotational_period_bench.cpp)
target_link_libraries(bench_corotational_period PRIVATE flexcrank::flexcrank benchmark::benchmark)
target_compile_definitions(bench_corotational_period PRIVATE FLEXCRANK_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
flexcrank_warnings(bench_corotational_period)

# Cost per simulated period of any planar mechanism, over node count and mechanism (docs/benchmarks.md).
add_executable(bench_mechanism mechanism_bench.cpp)
target_link_libraries(bench_mechanism PRIVATE flexcrank::flexcrank benchmark::benchmark)
target_compile_definitions(bench_mechanism PRIVATE FLEXCRANK_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
flexcrank_warnings(bench_mechanism)
