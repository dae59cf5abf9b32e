find_package(GTest REQUIRED)
include(GoogleTest)

set(NHTRACK_TEST_DEFS NHTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(NHTRACK_SANITIZE)
  list(APPEND NHTRACK_TEST_DEFS NHTRACK_SANITIZED_BUILD=1)  # hour-long soaks run in Release only
endif()

add_executable(nhtrack_tests
  test_model.cpp
  test_reference.cpp
  test_velocity_controller.cpp
  test_adaptive_torque.cpp
  test_simulator.cpp
  test_scenario_io.cpp
  test_peer.cpp
  test_sweep.cpp
  test_sampled.cpp
  test_reference_custom.cpp
  test_reference_custom_io.cpp
  test_outcome.cpp
  test_maneuver.cpp
  test_parking_scenarios.cpp
  test_parking_control.cpp
  test_dop853.cpp
  test_shared_trig.cpp
  test_sensing.cpp
  test_long_run.cpp
  test_robust_adaptation.cpp
  test_internal_model.cpp
  test_reference_limits.cpp
  test_corridor.cpp
  test_corridor_search.cpp
  test_collision.cpp
  test_obstacle_plan.cpp
  test_shuffle.cpp
  test_hold_map.cpp
  test_messages.cpp
  test_controller.cpp
  test_wire.cpp
  test_held_period.cpp
  test_estimator.cpp
  test_identification.cpp
)
target_link_libraries(nhtrack_tests PRIVATE nhtrack::nhtrack GTest::gtest_main nlohmann_json::nlohmann_json
  ${NHTRACK_OMPL_LIBRARY})
target_include_directories(nhtrack_tests PRIVATE ${NHTRACK_OMPL_INCLUDE_DIR})
target_compile_definitions(nhtrack_tests PRIVATE ${NHTRACK_TEST_DEFS})
target_compile_options(nhtrack_tests PRIVATE ${NHTRACK_WARNINGS})
# unity batches of six files (CMake's UNITY_BUILD; NHTRACK_UNITY_BUILD=OFF compiles them one by
# one): most of a test file's compile time goes to parsing and instantiating the same gtest,
# Eigen and nhtrack headers; six batches keep two cores busy. File-local names must therefore be
# distinct across the test files (shared ones live in test_util.hpp)
set_target_properties(nhtrack_tests PROPERTIES UNITY_BUILD ${NHTRACK_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 6)
gtest_discover_tests(nhtrack_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# nhtrack identify's fit against closed forms (its own executable: it builds in seconds)
add_executable(nhtrack_identify_tests test_identify.cpp)
target_link_libraries(nhtrack_identify_tests PRIVATE nhtrack::nhtrack GTest::gtest_main)
target_compile_options(nhtrack_identify_tests PRIVATE ${NHTRACK_WARNINGS})
gtest_discover_tests(nhtrack_identify_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# the centre-of-mass offset term (its own executable: it builds in seconds; on MuJoCo, the
# parking built-ins on tests/data/diffdrive_com_heavy.xml)
add_executable(nhtrack_com_tests test_com_offset.cpp $<$<BOOL:${NHTRACK_WITH_MUJOCO}>:test_com_mujoco.cpp>)
target_link_libraries(nhtrack_com_tests PRIVATE nhtrack::nhtrack GTest::gtest_main)
target_compile_definitions(nhtrack_com_tests PRIVATE ${NHTRACK_TEST_DEFS})
target_compile_options(nhtrack_com_tests PRIVATE ${NHTRACK_WARNINGS})
set_target_properties(nhtrack_com_tests PROPERTIES UNITY_BUILD ${NHTRACK_UNITY_BUILD})
gtest_discover_tests(nhtrack_com_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# the ideal plant's Coulomb wheel friction (src/sim/coulomb_plant.hpp) against closed forms
add_executable(nhtrack_coulomb_tests test_coulomb_plant.cpp)
target_link_libraries(nhtrack_coulomb_tests PRIVATE nhtrack::nhtrack GTest::gtest_main)
target_compile_definitions(nhtrack_coulomb_tests PRIVATE ${NHTRACK_TEST_DEFS})
target_compile_options(nhtrack_coulomb_tests PRIVATE ${NHTRACK_WARNINGS})
gtest_discover_tests(nhtrack_coulomb_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# the C API (include/nhtrack/controller.h) from a C program
enable_language(C)
add_executable(nhtrack_c_api_test c_api_test.c)
set_target_properties(nhtrack_c_api_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  LINKER_LANGUAGE CXX)  # the static library is C++
target_compile_options(nhtrack_c_api_test PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(nhtrack_c_api_test PRIVATE nhtrack::nhtrack m)
add_test(NAME c_api_drives_a_robot_and_reports_bad_input
  COMMAND nhtrack_c_api_test ${PROJECT_SOURCE_DIR}/scenarios/circle.yaml)

# (Release only, like the mcu tests: the sanitized build checks the same controller sources
# with exceptions, in nhtrack_tests; this build's own check is its messages without them)
if(NOT NHTRACK_SANITIZE)
# the controller built without exceptions and RTTI, as for a microcontroller (issue 30)
add_library(nhtrack_controller_noexcept STATIC EXCLUDE_FROM_ALL
  ${PROJECT_SOURCE_DIR}/src/core/error.cpp ${PROJECT_SOURCE_DIR}/src/model/robot.cpp
  ${PROJECT_SOURCE_DIR}/src/control/velocity_controller.cpp
  ${PROJECT_SOURCE_DIR}/src/control/adaptive_torque.cpp
  ${PROJECT_SOURCE_DIR}/src/control/adaptive_torque_params.cpp
  ${PROJECT_SOURCE_DIR}/src/control/controller.cpp
  ${PROJECT_SOURCE_DIR}/src/control/estimator.cpp
  ${PROJECT_SOURCE_DIR}/src/control/odometry.cpp
  ${PROJECT_SOURCE_DIR}/src/control/pose_filter.cpp)
target_include_directories(nhtrack_controller_noexcept PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(nhtrack_controller_noexcept PUBLIC Eigen3::Eigen)
target_compile_options(nhtrack_controller_noexcept PUBLIC -fno-exceptions -fno-rtti PRIVATE ${NHTRACK_WARNINGS})
set_target_properties(nhtrack_controller_noexcept PROPERTIES UNITY_BUILD ${NHTRACK_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 5)
add_executable(nhtrack_controller_noexcept_test controller_noexcept_test.cpp)
target_link_libraries(nhtrack_controller_noexcept_test PRIVATE nhtrack_controller_noexcept)
add_test(NAME controller_without_exceptions_gives_the_same_messages COMMAND nhtrack_controller_noexcept_test)
endif()

# the robot's odometry and fused filter (control/odometry.hpp, pose_filter.hpp) against closed
# forms, and their parameter checks: the controller library alone (it builds in seconds)
add_executable(nhtrack_odometry_tests test_odometry.cpp)
target_link_libraries(nhtrack_odometry_tests PRIVATE nhtrack::controller GTest::gtest_main)
target_compile_options(nhtrack_odometry_tests PRIVATE ${NHTRACK_WARNINGS})
gtest_discover_tests(nhtrack_odometry_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# counts operator new; must be its own executable
add_executable(nhtrack_no_alloc_test test_no_alloc.cpp)
target_link_libraries(nhtrack_no_alloc_test PRIVATE nhtrack::nhtrack GTest::gtest_main)
target_compile_definitions(nhtrack_no_alloc_test PRIVATE ${NHTRACK_TEST_DEFS})
gtest_discover_tests(nhtrack_no_alloc_test DISCOVERY_TIMEOUT 60)

# the optimisation options: configure errors, and each unit's level (unity and file by file)
add_test(NAME build_options_set_each_units_optimisation
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_options_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(build_options_set_each_units_optimisation PROPERTIES TIMEOUT 300)

if(TARGET nhtrack_cli)
  add_test(NAME cli_bad_input
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:nhtrack_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_bad_input PROPERTIES TIMEOUT 600)
  # replay.html, compare.html, report.html in headless Chromium; the video with ffprobe;
  # animate's bad input (exit 77 = skipped where Chromium or ffmpeg is absent)
  foreach(part bad_input browser video)
    add_test(NAME replay_${part}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.sh $<TARGET_FILE:nhtrack_cli> ${PROJECT_SOURCE_DIR} ${part})
    set_tests_properties(replay_${part} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77
      ENVIRONMENT "NHTRACK_SANITIZED=$<BOOL:${NHTRACK_SANITIZE}>")
  endforeach()
  # two processes, address-space randomisation on: byte-identical reference.csv and trace.csv
  add_test(NAME expression_reference_is_the_same_in_two_processes
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reference_determinism_test.sh $<TARGET_FILE:nhtrack_cli> 3)
  set_tests_properties(expression_reference_is_the_same_in_two_processes PROPERTIES TIMEOUT 120
    SKIP_RETURN_CODE 77)
  # every built-in's show output through PyYAML (YAML 1.1) and back validates and shows the same
  add_test(NAME show_round_trips_through_a_yaml_1_1_reader
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/yaml_roundtrip_test.sh $<TARGET_FILE:nhtrack_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(show_round_trips_through_a_yaml_1_1_reader PROPERTIES TIMEOUT 300)
  # excite on robots unlike the paper's, then identify; an unexciting log; bad logs
  add_test(NAME identify_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/identify_test.sh $<TARGET_FILE:nhtrack_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(identify_cli PROPERTIES TIMEOUT 300)
  add_test(NAME reference_limits_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reference_limits_cli_test.sh $<TARGET_FILE:nhtrack_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(reference_limits_cli PROPERTIES TIMEOUT 120
    ENVIRONMENT "NHTRACK_SANITIZED=$<BOOL:${NHTRACK_SANITIZE}>")
  add_test(NAME sweep_shards_merge_to_the_unsharded_result
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_shards_test.sh $<TARGET_FILE:nhtrack_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(sweep_shards_merge_to_the_unsharded_result PROPERTIES TIMEOUT 600)
  add_test(NAME sweep_merge_rejects_what_is_not_the_unsharded_sweep
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/merge_test.sh $<TARGET_FILE:nhtrack_cli>)
  set_tests_properties(sweep_merge_rejects_what_is_not_the_unsharded_sweep PROPERTIES TIMEOUT 300
    ENVIRONMENT "NHTRACK_SANITIZED=$<BOOL:${NHTRACK_SANITIZE}>")
  add_test(NAME sweep_png_plots_what_the_outcome_was_judged_on
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_report_test.sh $<TARGET_FILE:nhtrack_cli>)
  set_tests_properties(sweep_png_plots_what_the_outcome_was_judged_on PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  # any input ends with exit 0, 2 (nothing written) or 3 (a run's partial trace) within 10 s of
  # CPU and 1 GB: 300 seeded mutations (tests/property_test.sh; more by hand: BIN . N SEED). The
  # bounds are the Release build's; the ASan build runs 5-10x slower and reserves terabytes
  if(NOT NHTRACK_SANITIZE)
    add_test(NAME any_input_ends_within_the_bounds
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/property_test.sh $<TARGET_FILE:nhtrack_cli> ${PROJECT_SOURCE_DIR} 300 1)
    set_tests_properties(any_input_ends_within_the_bounds PROPERTIES TIMEOUT 900)
  endif()
  # the Slurm job array on a one-node Slurm started by the test (exit 77 = skipped without Slurm)
  add_test(NAME sweep_slurm_array_on_a_local_slurm
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:nhtrack_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(sweep_slurm_array_on_a_local_slurm PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()

# the speed guard (issue 32): instruction counts of five whole runs under callgrind against
# bench/instruction_budgets.tsv (fails above 1.2 x a budget; exit 77, skipped, without
# valgrind unless NHTRACK_REQUIRE_TOOLS=1). The budgets are for the Release flags, with MuJoCo,
# not sanitized. It counts two cases at once (PROCESSORS 2); `ctest -LE speed_guard` leaves it out.
if(TARGET nhtrack_cli AND NHTRACK_WITH_MUJOCO AND NOT NHTRACK_SANITIZE
   AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME speed_guard
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/speed_guard.sh $<TARGET_FILE:nhtrack_cli>)
  set_tests_properties(speed_guard PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77 PROCESSORS 2
    LABELS "speed_guard;valgrind")
endif()

add_test(NAME install_find_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_find_package PROPERTIES TIMEOUT 900)

if(NHTRACK_WITH_MUJOCO)
  add_executable(nhtrack_mujoco_tests test_mujoco_plant.cpp test_mujoco_loop.cpp)
  target_link_libraries(nhtrack_mujoco_tests PRIVATE nhtrack::nhtrack mujoco::mujoco GTest::gtest_main)
  target_compile_definitions(nhtrack_mujoco_tests PRIVATE ${NHTRACK_TEST_DEFS})
  target_compile_options(nhtrack_mujoco_tests PRIVATE ${NHTRACK_WARNINGS})
  set_target_properties(nhtrack_mujoco_tests PROPERTIES UNITY_BUILD ${NHTRACK_UNITY_BUILD})
  gtest_discover_tests(nhtrack_mujoco_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# Python: pytest files in tests/python/, each its own ctest test, against build/python
if(NHTRACK_PYTHON)
  set(NHTRACK_PYTEST_ENV
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python" PYTHONDONTWRITEBYTECODE=1 MPLBACKEND=Agg
    "NHTRACK_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(TARGET nhtrack_cli)
    list(APPEND NHTRACK_PYTEST_ENV "NHTRACK_CLI=$<TARGET_FILE:nhtrack_cli>")
  endif()
  # under the sanitizers: the runtimes preloaded (NHTRACK_PY_SANITIZER_ENV, CMakeLists.txt)
  list(APPEND NHTRACK_PYTEST_ENV ${NHTRACK_PY_SANITIZER_ENV})
  foreach(t api errors cli_agreement step_loop plant_loop controller sweep docs)
    add_test(NAME python_${t}
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
              ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${t}.py)
    set_tests_properties(python_${t} PROPERTIES ENVIRONMENT "${NHTRACK_PYTEST_ENV}" TIMEOUT 600)
  endforeach()
  add_test(NAME python_install
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/install_test.sh ${PROJECT_BINARY_DIR}
            ${Python3_EXECUTABLE} ${NHTRACK_PYTHON_INSTALL_DIR})
  set_tests_properties(python_install PROPERTIES TIMEOUT 900 ENVIRONMENT "${NHTRACK_PY_SANITIZER_ENV}")
else()
  add_test(NAME python_tests COMMAND sh -c
    "echo 'skipped: the Python module is not built: ${NHTRACK_PYTHON_WHY}'; exit 77")
  set_tests_properties(python_tests PROPERTIES SKIP_RETURN_CODE 77)
endif()

# a short libFuzzer run (fuzz/run_short.sh: build, then a fixed seed and number of runs per
# target, about 25 s each), only where clang is;
# in the Release build only: the fuzz targets are their own ASan + UBSan build
find_program(NHTRACK_CLANGXX_FUZZ clang++-14)
if(NHTRACK_CLANGXX_FUZZ AND NOT NHTRACK_SANITIZE)
  add_test(NAME fuzz_short
    COMMAND bash ${PROJECT_SOURCE_DIR}/fuzz/run_short.sh ${PROJECT_BINARY_DIR}/fuzz 60)
  set_tests_properties(fuzz_short PROPERTIES TIMEOUT 1800 SKIP_RETURN_CODE 77)
endif()

# The order of a first run. ctest -j2 starts the tests by descending COST, and a clean clone has
# no measured costs yet (Testing/Temporary/CTestCostData.txt, written by a run): without these,
# the long script tests, registered after the gtests, would start last and finish one by one on
# a machine with a core idle. Seconds measured on an idle 2-core machine (CI: .ci/run), rounded
# up; the mcu tests set theirs in mcu/CMakeLists.txt
foreach(_tc "replay_browser;100" "install_find_package;50" "sweep_slurm_array_on_a_local_slurm;40"
    "any_input_ends_within_the_bounds;34" "speed_guard;30" "cli_bad_input;30"
    "python_cli_agreement;15" "replay_video;12" "build_options_set_each_units_optimisation;11"
    "show_round_trips_through_a_yaml_1_1_reader;9" "sweep_merge_rejects_what_is_not_the_unsharded_sweep;8"
    "identify_cli;6" "reference_limits_cli;5")
  list(GET _tc 0 _name)
  list(GET _tc 1 _cost)
  if(TEST ${_name})
    set_tests_properties(${_name} PROPERTIES COST ${_cost})
  endif()
endforeach()
