# libFuzzer targets (clang with libclang-rt): -DFLEXCRANK_FUZZ=ON.
# Configure the whole build with -fsanitize=fuzzer-no-link,address,undefined
# in CMAKE_CXX_FLAGS so that our libraries carry coverage (.ci/run does).
add_executable(model_loader_fuzz model_loader_fuzz.cpp)
target_link_libraries(model_loader_fuzz PRIVATE flexcrank::model)
target_compile_options(model_loader_fuzz PRIVATE -fsanitize=fuzzer)
target_link_options(model_loader_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(state_file_fuzz state_file_fuzz.cpp)
target_link_libraries(state_file_fuzz PRIVATE flexcrank::model)
target_compile_options(state_file_fuzz PRIVATE -fsanitize=fuzzer)
target_link_options(state_file_fuzz PRIVATE -fsanitize=fuzzer)
