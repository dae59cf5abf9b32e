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
