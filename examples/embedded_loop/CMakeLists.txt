# A consumer of an installed hitask: configure with
#   cmake -S examples/embedded_loop -B build-example -DCMAKE_PREFIX_PATH=<hitask prefix>
cmake_minimum_required(VERSION 3.25)
project(hitask_embedded_loop LANGUAGES CXX)

find_package(hitask CONFIG REQUIRED)

add_executable(embedded_loop main.cpp)
target_compile_features(embedded_loop PRIVATE cxx_std_20)
target_link_libraries(embedded_loop PRIVATE hitask::core hitask::solvers hitask::tasks)
