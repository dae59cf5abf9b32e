# Numbered examples. Built in-tree, or standalone against an installed nhtrack:
#   cmake -S examples -B build-ex -DCMAKE_PREFIX_PATH=/path/to/prefix
cmake_minimum_required(VERSION 3.20)
if(NOT TARGET nhtrack::nhtrack)
  project(nhtrack_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  find_package(nhtrack REQUIRED)
endif()

foreach(ex 01_track_line 02_kanayama_circle 03_controller_in_your_loop)
  add_executable(${ex} ${ex}.cpp)
  target_link_libraries(${ex} PRIVATE nhtrack::nhtrack)
  if(BUILD_TESTING OR NHTRACK_BUILD_TESTS)
    add_test(NAME example_${ex} COMMAND ${ex})
  endif()
endforeach()

# Python examples (examples/python/), run by ctest when the module is built in this tree
if(TARGET _nhtrack AND (BUILD_TESTING OR NHTRACK_BUILD_TESTS))
  foreach(ex 01_reproduce_case3 02_sweep_mass 03_own_loop)
    add_test(NAME example_python_${ex}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/${ex}.py
              ${PROJECT_BINARY_DIR}/out/python)
    set_tests_properties(example_python_${ex} PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1;${NHTRACK_PY_SANITIZER_ENV}")
  endforeach()
endif()
