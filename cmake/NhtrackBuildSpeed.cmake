# Build speed (docs/build.md has the profile from scripts/build_profile.sh).
#
# Unity build: most of the compile time of a translation unit goes to instantiating the same
# Eigen, odeint, yaml-cpp and nlohmann templates and parsing their headers, again in every
# file. With NHTRACK_UNITY_BUILD=ON (the default) the library's sources are compiled as two
# translation units and the command's as one, so they are instantiated three times, not fifty;
# two groups, so that the two cores of a small machine each compile one, the command's with
# the smaller of them. The code is the same; the files are only concatenated (each .cpp must
# therefore keep its file-local names distinct from every other's). For editing, configure
# with -DNHTRACK_UNITY_BUILD=OFF: a change then recompiles one file, not a group.
#
#   nhtrack_unity_group(TARGET GROUP source...)   puts the sources into TARGET's unity GROUP;
#                                                 a source in no group compiles on its own
option(NHTRACK_UNITY_BUILD "Compile the library and the command as a few unity translation units" ON)

function(nhtrack_unity_group target group)
  if(NOT NHTRACK_UNITY_BUILD)
    return()
  endif()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(${ARGN} TARGET_DIRECTORY ${target} PROPERTIES UNITY_GROUP ${group})
endfunction()

# Release optimisation level. CMake's Release default is -O3; nhtrack's is -O2, which spends
# less time optimising (docs/build.md has the profile) with the same results: GCC
# keeps IEEE semantics at every level (no -ffast-math, and no FMA contraction on the x86-64
# baseline), and the traces are byte-identical. In the benchmarks (bench/compare_optimization,
# docs/build.md) the controller and the right-hand side are 1-4 % faster, and two whole
# built-ins 9 % slower. -DNHTRACK_RELEASE_OPTIMIZATION=-O3 gives CMake's.
set(NHTRACK_RELEASE_OPTIMIZATION "-O2" CACHE STRING
  "Optimisation flag of Release builds (-O2; CMake's default is -O3)")
if(NOT NHTRACK_RELEASE_OPTIMIZATION MATCHES "^-O[0-3s]$")
  message(FATAL_ERROR "NHTRACK_RELEASE_OPTIMIZATION: ${NHTRACK_RELEASE_OPTIMIZATION}: must be one of -O0, -O1, -O2, -O3, -Os")
endif()
string(REGEX REPLACE "(^| )-O[0-3s]( |$)" "\\1${NHTRACK_RELEASE_OPTIMIZATION}\\2"
  CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
