find_package(benchmark REQUIRED)
add_executable(nhtrack_bench bench_main.cpp)
target_link_libraries(nhtrack_bench PRIVATE nhtrack::nhtrack benchmark::benchmark)
target_compile_definitions(nhtrack_bench PRIVATE NHTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(nhtrack_solve_time solve_time.cpp)
target_link_libraries(nhtrack_solve_time PRIVATE nhtrack::nhtrack)

add_executable(nhtrack_work_precision work_precision.cpp)
target_link_libraries(nhtrack_work_precision PRIVATE nhtrack::nhtrack)
target_compile_definitions(nhtrack_work_precision PRIVATE NHTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(nhtrack_cold_start cold_start.cpp)
target_link_libraries(nhtrack_cold_start PRIVATE nhtrack::nhtrack)

# long sampled-data runs with sensing (docs/sensing.md, "Speed")
add_executable(nhtrack_bench_sensing sensing_speed.cpp)
target_link_libraries(nhtrack_bench_sensing PRIVATE nhtrack::nhtrack benchmark::benchmark)
target_compile_definitions(nhtrack_bench_sensing PRIVATE NHTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(NHTRACK_WITH_MUJOCO)  # BM_BareMjStep60s: the model stepped alone, beside the loop
  target_link_libraries(nhtrack_bench_sensing PRIVATE mujoco::mujoco)
  target_compile_definitions(nhtrack_bench_sensing PRIVATE NHTRACK_HAVE_MUJOCO)
endif()
