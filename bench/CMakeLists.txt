# Google Benchmark suites. Add a suite with hitask_add_bench(<target> SOURCES ... LIBS ...).
# Run with --benchmark_repetitions=10 --benchmark_report_aggregates_only=true and quote medians.
find_package(benchmark REQUIRED)

function(hitask_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark hitask_build_flags)
endfunction()

# QP backends on drifting robot-sized problems. Reuses the test catalogue's problem generators.
hitask_add_bench(hitask_bench_qp
  SOURCES qp_bench.cpp ${PROJECT_SOURCE_DIR}/tests/solvers/qp_catalogue.cpp
  LIBS hitask::solvers)
target_include_directories(hitask_bench_qp PRIVATE ${PROJECT_SOURCE_DIR}/tests/solvers)

# Robot model kinematics (LBR IV): FK and the Jacobians at q and q_v, wrench estimate, dynamics.
hitask_add_bench(hitask_bench_robot
  SOURCES robot_bench.cpp
  LIBS hitask::robots)

# Every compiled-in backend (active_set, ipopt, nlopt_*, sparse_ldl_ip) on the same drifting QP
# sequences, and the large sparse workcell levels (sparse_ldl_ip, active_set).
hitask_add_bench(hitask_bench_backends
  SOURCES backends_bench.cpp ${PROJECT_SOURCE_DIR}/tests/solvers/qp_catalogue.cpp
    ${PROJECT_SOURCE_DIR}/tests/solvers/qp_workcell.cpp
  LIBS hitask::solvers)
target_include_directories(hitask_bench_backends PRIVATE ${PROJECT_SOURCE_DIR}/tests/solvers)

# One full control cycle (Resolver::resolve) per backend on scaled stacks (2/4/8 levels x
# 7/14/28 joints, DH chains). Used by scripts/latency-report.sh.
hitask_add_bench(hitask_bench_cycle
  SOURCES cycle_bench.cpp
  LIBS hitask::core hitask::solvers hitask::tasks)
target_include_directories(hitask_bench_cycle PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# One full resolver cycle of the Table II / III stacks on the LBR IV, per backend.
hitask_add_bench(hitask_bench_resolver
  SOURCES resolver_bench.cpp
  LIBS hitask::core hitask::solvers hitask::robots hitask::tasks)
target_compile_definitions(hitask_bench_resolver PRIVATE
  HITASK_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
