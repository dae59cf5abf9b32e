cmake_minimum_required(VERSION 3.20)
project(nhtrack VERSION 0.1.0 LANGUAGES CXX)

option(NHTRACK_BUILD_TESTS "Build the nhtrack test suite" ON)
option(NHTRACK_BUILD_BENCHMARKS "Build the nhtrack Google Benchmark suite" OFF)
option(NHTRACK_BUILD_CLI "Build the nhtrack command-line tool" ON)
option(NHTRACK_BUILD_EXAMPLES "Build the numbered examples" ON)
option(NHTRACK_WITH_MUJOCO "Build the MuJoCo plant (needs libmujoco-dev)" ON)
option(NHTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(NHTRACK_BUILD_PYTHON AUTO CACHE STRING
  "Build the Python module: ON, OFF, or AUTO (ON when pybind11 and NumPy are found)")
set_property(CACHE NHTRACK_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/NhtrackBuildSpeed.cmake)
if(NHTRACK_BUILD_TESTS)
  enable_testing()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# expression references: GiNaC parses and differentiates, muparser checks syntax with columns
find_package(PkgConfig REQUIRED)
pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)
pkg_check_modules(MUPARSER REQUIRED IMPORTED_TARGET muparser)
# planned manoeuvres: OMPL's Reeds-Shepp and Dubins paths (only libompl itself is linked; its
# pkg-config file would also pull in Boost libraries these two state spaces do not need)
find_library(NHTRACK_OMPL_LIBRARY NAMES ompl REQUIRED)
find_path(NHTRACK_OMPL_INCLUDE_DIR ompl/base/spaces/ReedsSheppStateSpace.h PATH_SUFFIXES ompl-1.5 ompl REQUIRED)

# -Wno-restrict: GCC 12 false positives on std::string concatenation (GCC bug 105329)
set(NHTRACK_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wno-restrict)
if(NHTRACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# the library, in two groups for the unity build (cmake/NhtrackBuildSpeed.cmake):
# - sim: what runs at every step (the model, the controllers, sensing, the simulators, the
#   references' evaluation), and the sweeps and the trace's output, which run with it;
# - setup: what runs once per run, compiled as COLD (NHTRACK_COLD_OPTIMIZATION): the checks of
#   the parameters, the references' compilation and planning, reading and writing scenarios.
# The split also balances the two units on two cores with the command's unit after setup
# (docs/build.md).
# the controller a robot runs (nhtrack::controller, the CMake component `controller`, pkg-config
# nhtrack-controller): Eigen alone, no scenario files, no simulator (docs/deploy.md); in two
# groups like the library's: the per-step code, and the parameter checks (COLD)
set(NHTRACK_SOURCES_CONTROLLER
  src/model/robot.cpp
  src/control/velocity_controller.cpp
  src/control/adaptive_torque.cpp
  src/control/controller.cpp
  src/control/estimator.cpp
  src/control/odometry.cpp
  src/control/pose_filter.cpp
)
set(NHTRACK_SOURCES_CONTROLLER_SETUP
  src/control/wire.cpp
  src/core/error.cpp
  src/control/adaptive_torque_params.cpp
  src/control/derived_settings.cpp
)
add_library(nhtrack_controller ${NHTRACK_SOURCES_CONTROLLER} ${NHTRACK_SOURCES_CONTROLLER_SETUP})
nhtrack_unity_group(nhtrack_controller step ${NHTRACK_SOURCES_CONTROLLER})
nhtrack_unity_group(nhtrack_controller setup COLD ${NHTRACK_SOURCES_CONTROLLER_SETUP})
add_library(nhtrack::controller ALIAS nhtrack_controller)
target_include_directories(nhtrack_controller PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(nhtrack_controller PUBLIC Eigen3::Eigen)
target_compile_options(nhtrack_controller PRIVATE ${NHTRACK_WARNINGS})
set_target_properties(nhtrack_controller PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME controller)

set(NHTRACK_SOURCES_SIM
  src/core/large_blocks.cpp
  src/sim/controller_scenario.cpp
  src/disturbance/disturbance.cpp
  src/sensing/sensors.cpp
  src/sensing/actuator.cpp
  src/sim/closed_loop.cpp
  src/sim/simulator.cpp
  src/sim/collision.cpp
  src/model/polygon.cpp
  src/sim/sampled.cpp
  src/sim/plant.cpp
  src/reference/reference.cpp
  src/reference/expression.cpp
  src/reference/quintic_spline.cpp
  src/reference/samples.cpp
  src/reference/speed_profile.cpp
  src/sim/sweep.cpp
  src/sim/sweep_merge.cpp
  src/io/output.cpp
)
set(NHTRACK_SOURCES_SETUP
  src/core/data_dir.cpp
  src/sim/outcome.cpp
  src/reference/expression_compile.cpp
  src/reference/samples_csv.cpp
  src/reference/obstacle_planner.cpp
  src/reference/waypoints.cpp
  src/reference/maneuver.cpp
  src/sim/scenario.cpp
  src/io/yaml_reader.cpp
  src/io/yaml_reference.cpp
  src/io/reference_output.cpp
  src/io/yaml_control.cpp
  src/io/yaml_sensing.cpp
  src/io/scenario_yaml.cpp
  src/io/scenario_emit.cpp
  src/io/builtin_scenarios.cpp
  src/io/scenario_load.cpp
  src/io/controller_c.cpp
  src/sim/identify.cpp
  src/sim/identify_io.cpp
)
if(NHTRACK_WITH_MUJOCO)
  list(APPEND NHTRACK_SOURCES_SIM src/sim/mujoco_plant.cpp)
endif()
add_library(nhtrack ${NHTRACK_SOURCES_SIM} ${NHTRACK_SOURCES_SETUP})
nhtrack_unity_group(nhtrack sim ${NHTRACK_SOURCES_SIM})
nhtrack_unity_group(nhtrack setup COLD ${NHTRACK_SOURCES_SETUP})
add_library(nhtrack::nhtrack ALIAS nhtrack)
if(NHTRACK_SANITIZE)
  # compiled into each executable that links nhtrack: a third-party static leak (see the file)
  target_sources(nhtrack INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src/core/lsan_suppressions.cpp>)
endif()
if(NHTRACK_WITH_MUJOCO)
  find_package(mujoco REQUIRED)
  target_link_libraries(nhtrack PRIVATE mujoco::mujoco)
  target_compile_definitions(nhtrack PRIVATE NHTRACK_HAVE_MUJOCO=1)
endif()
target_include_directories(nhtrack PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(nhtrack PUBLIC nhtrack_controller Eigen3::Eigen Boost::headers Threads::Threads PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
target_link_libraries(nhtrack PRIVATE PkgConfig::GINAC PkgConfig::MUPARSER ${NHTRACK_OMPL_LIBRARY})
# SYSTEM: OMPL's headers are not held to our warnings (ProblemDefinition.h trips -Wconversion)
target_include_directories(nhtrack SYSTEM PRIVATE ${NHTRACK_OMPL_INCLUDE_DIR})
target_compile_options(nhtrack PRIVATE ${NHTRACK_WARNINGS})
set_target_properties(nhtrack PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME nhtrack)
target_compile_definitions(nhtrack PRIVATE NHTRACK_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  NHTRACK_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/nhtrack")

if(NHTRACK_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_executable(nhtrack_cli cli/main.cpp cli/common.cpp cli/cmd_run.cpp cli/cmd_compare.cpp
    cli/cmd_reference.cpp
    cli/cmd_sweep.cpp cli/figures.cpp
    cli/replay_data.cpp cli/replay_html.cpp cli/replay_template.cpp
    cli/cmd_animate.cpp cli/replay_cairo.cpp cli/sweep_report.cpp cli/cmd_identify.cpp)
  set_target_properties(nhtrack_cli PROPERTIES OUTPUT_NAME nhtrack)
  get_target_property(_cli_sources nhtrack_cli SOURCES)
  nhtrack_unity_group(nhtrack_cli cli COLD ${_cli_sources})
  # nhtrack animate draws its frames with Cairo
  pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
  pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
  target_link_libraries(nhtrack_cli PRIVATE nhtrack CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::CAIRO
    PkgConfig::FONTCONFIG)
  target_compile_options(nhtrack_cli PRIVATE ${NHTRACK_WARNINGS})
  target_compile_definitions(nhtrack_cli PRIVATE NHTRACK_VERSION_STRING="${PROJECT_VERSION}")
  install(TARGETS nhtrack_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Python module (python/): pybind11 and NumPy for Debian's /usr/bin/python3 by default
set(NHTRACK_PYTHON OFF)
set(NHTRACK_PYTHON_WHY "NHTRACK_BUILD_PYTHON=OFF")  # why not, for the tests' skip message
if(NHTRACK_SANITIZE AND NOT NHTRACK_BUILD_PYTHON STREQUAL "OFF")
  # python3 is not instrumented: an instrumented extension loads into it only when the
  # sanitizer runtimes come first, so the Python tests run with them in LD_PRELOAD
  # (tests/CMakeLists.txt); the compiler says where they are
  set(NHTRACK_SANITIZER_PRELOAD "")
  foreach(_rt libasan.so libubsan.so)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${_rt}
      OUTPUT_VARIABLE _rt_path OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(IS_ABSOLUTE "${_rt_path}" AND EXISTS "${_rt_path}")
      list(APPEND NHTRACK_SANITIZER_PRELOAD ${_rt_path})
    endif()
  endforeach()
  list(LENGTH NHTRACK_SANITIZER_PRELOAD _n_rt)
  if(NOT _n_rt EQUAL 2)
    set(NHTRACK_SANITIZER_PRELOAD "")
  endif()
  list(JOIN NHTRACK_SANITIZER_PRELOAD ":" NHTRACK_SANITIZER_PRELOAD)
endif()
# what every Python test and example runs with under the sanitizers (the uninstrumented
# python3 loads the runtimes first; no leak check: CPython itself leaves its interned objects
# and module state allocated at exit)
set(NHTRACK_PY_SANITIZER_ENV "")
if(NHTRACK_SANITIZE AND NHTRACK_SANITIZER_PRELOAD)
  set(NHTRACK_PY_SANITIZER_ENV "LD_PRELOAD=${NHTRACK_SANITIZER_PRELOAD}"
    "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1" "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()
if(NHTRACK_SANITIZE AND NOT NHTRACK_SANITIZER_PRELOAD AND NOT NHTRACK_BUILD_PYTHON STREQUAL "OFF")
  # an instrumented module cannot load into python3 without the runtimes preloaded
  set(NHTRACK_PYTHON_WHY "with NHTRACK_SANITIZE=ON it needs the compiler's libasan.so and libubsan.so (${CMAKE_CXX_COMPILER} -print-file-name=) to preload into python3; they were not found")
  if(NHTRACK_BUILD_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "NHTRACK_BUILD_PYTHON=ON: the Python module ${NHTRACK_PYTHON_WHY}")
  endif()
  message(STATUS "nhtrack: Python module not built: ${NHTRACK_PYTHON_WHY}")
elseif(NOT NHTRACK_BUILD_PYTHON STREQUAL "OFF")
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the nhtrack module and its tests")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
  if(Python3_FOUND AND Python3_NumPy_FOUND)
    find_package(pybind11 2.10 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
    set(NHTRACK_PYTHON ON)
  else()
    set(_why "needs pybind11 (pybind11-dev), NumPy (python3-numpy) and the Python headers (python3-dev) for ${Python3_EXECUTABLE}")
    if(NHTRACK_BUILD_PYTHON STREQUAL "ON")
      message(FATAL_ERROR "NHTRACK_BUILD_PYTHON=ON: the Python module ${_why}")
    endif()
    set(NHTRACK_PYTHON_WHY "it ${_why} (bash scripts/setup.sh installs them)")
    message(STATUS "nhtrack: Python module not built: ${NHTRACK_PYTHON_WHY}")
  endif()
endif()
if(NHTRACK_PYTHON)
  # relative to the install prefix; Debian's Python reads <prefix>/lib/python3.X/dist-packages
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import sysconfig; p = sysconfig.get_paths()['platlib']; print('lib/python' + sysconfig.get_python_version() + ('/dist-packages' if p.endswith('dist-packages') else '/site-packages'))"
    OUTPUT_VARIABLE _pydir OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(NHTRACK_PYTHON_INSTALL_DIR ${_pydir} CACHE STRING
    "Where cmake --install puts the nhtrack Python package, relative to the prefix")
  message(STATUS "nhtrack: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}); installs to <prefix>/${NHTRACK_PYTHON_INSTALL_DIR}")
  add_subdirectory(python)
endif()

if(NHTRACK_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(NHTRACK_BUILD_TESTS)
  add_subdirectory(tests)
  # the processor-in-the-loop and single-precision tests run in Release (their wire format and
  # controller code run under the sanitizers in the gtests: test_wire.cpp)
  if(NOT NHTRACK_SANITIZE)
    add_subdirectory(mcu)
  endif()
endif()

if(NHTRACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# install and package config
# two export sets: the controller alone (find_package(nhtrack COMPONENTS controller), which
# needs Eigen only) and the full library
install(TARGETS nhtrack_controller EXPORT nhtrackControllerTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT nhtrackControllerTargets NAMESPACE nhtrack:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nhtrack)
install(TARGETS nhtrack EXPORT nhtrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# relocatable: the prefix relative to the .pc file (cmake --install --prefix anywhere)
file(RELATIVE_PATH NHTRACK_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" NHTRACK_PC_TO_PREFIX "${NHTRACK_PC_TO_PREFIX}")
configure_file(cmake/nhtrack-controller.pc.in ${CMAKE_CURRENT_BINARY_DIR}/nhtrack-controller.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/nhtrack-controller.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(DIRECTORY include/nhtrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nhtrack/scenarios)
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nhtrack/models)
install(EXPORT nhtrackTargets NAMESPACE nhtrack:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nhtrack)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/nhtrackConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/nhtrackConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nhtrack)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/nhtrackConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/nhtrackConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/nhtrackConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nhtrack)
