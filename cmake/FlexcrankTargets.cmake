# Helpers shared by every target of the project.

# Warnings on, and fatal for our own code.
function(flexcrank_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
    $<$<BOOL:${FLEXCRANK_WERROR}>:-Werror>)
endfunction()

# Debian's Simbody 3.7 is built without NDEBUG, and SimTKcommon changes class
# layouts under NDEBUG: any translation unit that includes Simbody headers and
# is compiled with -DNDEBUG crashes in realizeTopology. We therefore build the
# whole project without NDEBUG (keeping -O2) so that no target, test or user of
# our headers can mix the two layouts. Eigen's assertions stay cheap at -O2.
foreach(cfg RELEASE RELWITHDEBINFO MINSIZEREL)
  string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_${cfg} "${CMAKE_CXX_FLAGS_${cfg}}")
endforeach()
set(CMAKE_CXX_FLAGS_RELEASE "-O2" CACHE STRING "Release flags (no -DNDEBUG: see FlexcrankTargets.cmake)" FORCE)
