# The controller on a microcontroller, tested processor-in-the-loop (docs/deploy.md):
# - nhtrack_device_float: the board's loop (device.cpp) natively, with the controller in single
#   precision and without exceptions, as the firmware builds it: the host's float controller;
# - nhtrack_pil_host: the plant and the sensing of a scenario on the host, the controller on a
#   device over its serial line;
# - the firmware itself is cross-compiled by mcu/build.sh (gcc-arm-none-eabi), run by the ctest
#   tests named mcu_* (tests/mcu_test.sh) in qemu-system-arm.
set(_ctl_sources)
foreach(s IN LISTS NHTRACK_SOURCES_CONTROLLER NHTRACK_SOURCES_CONTROLLER_SETUP)
  list(APPEND _ctl_sources ${PROJECT_SOURCE_DIR}/${s})
endforeach()
add_executable(nhtrack_device_float device.cpp main_native.cpp ${_ctl_sources})
target_include_directories(nhtrack_device_float PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(nhtrack_device_float PRIVATE Eigen3::Eigen)
target_compile_definitions(nhtrack_device_float PRIVATE NHTRACK_FLOAT EIGEN_DONT_VECTORIZE)
target_compile_options(nhtrack_device_float PRIVATE -fsingle-precision-constant -ffp-contract=off -fno-exceptions -fno-rtti
  ${NHTRACK_WARNINGS})
# two unity batches (the library's controller sources are written to be concatenated)
set_target_properties(nhtrack_device_float PROPERTIES UNITY_BUILD ${NHTRACK_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 6)

add_executable(nhtrack_pil_host pil_host.cpp)
target_link_libraries(nhtrack_pil_host PRIVATE nhtrack::nhtrack nlohmann_json::nlohmann_json)
target_compile_options(nhtrack_pil_host PRIVATE ${NHTRACK_WARNINGS})

# the tests (tests/mcu_test.sh): the firmware's build first (a fixture), then the boards
set(_mcu_out ${CMAKE_CURRENT_BINARY_DIR}/fw)
add_test(NAME mcu_firmware_builds_without_heap_or_unwinding
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mcu_test.sh build ${PROJECT_SOURCE_DIR} ${_mcu_out})
set_tests_properties(mcu_firmware_builds_without_heap_or_unwinding PROPERTIES FIXTURES_SETUP mcu_firmware TIMEOUT 900
  COST 200)  # the highest (tests/CMakeLists.txt: COST): it starts first, then the boards
foreach(_case "an386;float" "an500;float" "an386;double")
  list(GET _case 0 _board)
  list(GET _case 1 _scalar)
  add_test(NAME mcu_pil_${_board}_${_scalar}_circle
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mcu_test.sh pil ${_board} ${_scalar} ${PROJECT_SOURCE_DIR}
      ${_mcu_out} ${PROJECT_BINARY_DIR})
  set_tests_properties(mcu_pil_${_board}_${_scalar}_circle PROPERTIES FIXTURES_REQUIRED mcu_firmware TIMEOUT 600 COST 60)
endforeach()
# the board's pose filter: field_circle's first 20 s (fused)
add_test(NAME mcu_pil_an386_float_field_circle
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mcu_test.sh fused an386 float ${PROJECT_SOURCE_DIR}
    ${_mcu_out} ${PROJECT_BINARY_DIR})
set_tests_properties(mcu_pil_an386_float_field_circle PROPERTIES FIXTURES_REQUIRED mcu_firmware TIMEOUT 300 COST 20)
# the boards' refusals of bad parameters: about 8 runs of a fraction of a second each
add_test(NAME mcu_boards_refuse_bad_parameters
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mcu_test.sh refuse ${PROJECT_SOURCE_DIR} ${_mcu_out} ${PROJECT_BINARY_DIR})
set_tests_properties(mcu_boards_refuse_bad_parameters PROPERTIES FIXTURES_REQUIRED mcu_firmware TIMEOUT 300 COST 10)
add_test(NAME float_controller_stays_near_the_double_one
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mcu_test.sh float ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/float ${PROJECT_BINARY_DIR})
set_tests_properties(float_controller_stays_near_the_double_one PROPERTIES TIMEOUT 900 COST 32)
