# A program that uses only nhtrack's controller, built against an installed nhtrack with
# find_package(nhtrack REQUIRED COMPONENTS controller) (tests/install_test.sh).
cmake_minimum_required(VERSION 3.20)
project(nhtrack_controller_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(nhtrack REQUIRED COMPONENTS controller)
if(TARGET nhtrack::nhtrack)
  message(FATAL_ERROR "COMPONENTS controller also imported the full library")
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE nhtrack::controller)
