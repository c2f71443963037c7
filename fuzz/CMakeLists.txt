# libFuzzer targets (clang only). Built when HITASK_BUILD_FUZZERS=ON; the top-level CMakeLists
# then compiles everything with -fsanitize=fuzzer-no-link so the libraries are instrumented.
# Run them with scripts/fuzz.sh [SECONDS]. The target bodies (*_target.cpp) are also compiled
# into tests/robustness, which runs them over the corpora below in every CI build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HITASK_BUILD_FUZZERS needs clang (libFuzzer), e.g. "
    "-DCMAKE_CXX_COMPILER=clang++-14; see scripts/fuzz.sh")
endif()

add_library(hitask_fuzz_check STATIC fuzz_check.cpp)
target_include_directories(hitask_fuzz_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hitask_fuzz_check PRIVATE hitask_build_flags)

# hitask_add_fuzzer(<name> LIBS ...): executable hitask_fuzz_<name> from fuzz_<name>.cpp and
# <name>_target.cpp.
function(hitask_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(hitask_fuzz_${name} fuzz_${name}.cpp ${name}_target.cpp)
  target_link_libraries(hitask_fuzz_${name} PRIVATE hitask_fuzz_check ${ARG_LIBS}
    hitask_build_flags)
  target_link_options(hitask_fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

hitask_add_fuzzer(qp_solver LIBS hitask::core hitask::solvers)
hitask_add_fuzzer(task_stack LIBS hitask::core hitask::solvers hitask::robots hitask::tasks)
if(TARGET hitask_app)
  hitask_add_fuzzer(qp_replay LIBS hitask_app)
endif()
