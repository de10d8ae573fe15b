# A downstream project: find_package(flexcrank) and link flexcrank::flexcrank
# (run by the install_consumer test through run_consumer.sh).
cmake_minimum_required(VERSION 3.16)
project(consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(flexcrank REQUIRED)
add_executable(my_app main.cpp)
target_link_libraries(my_app PRIVATE flexcrank::flexcrank)

# A Simbody program against the installed plugin, in Release (-DNDEBUG):
# flexcrank::simbody's interface undoes NDEBUG for Debian's Simbody ABI.
add_executable(my_simbody_app simbody_main.cpp)
target_link_libraries(my_simbody_app PRIVATE flexcrank::flexcrank)

# The corotational beam from its headers: a transient from a state file's text.
add_executable(my_corotational_app corotational_main.cpp)
target_link_libraries(my_corotational_app PRIVATE flexcrank::flexcrank)
