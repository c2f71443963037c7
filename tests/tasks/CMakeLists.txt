hitask_add_test(hitask_tasks_tests
  SOURCES task_base_test.cpp task_jacobian_test.cpp wrench_task_test.cpp user_task_test.cpp
          registry_test.cpp pose_convergence_test.cpp
          task_stack_test.cpp
  LIBS hitask::tasks yaml-cpp)
target_compile_definitions(hitask_tasks_tests PRIVATE HITASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A stack file's levels driving the Resolver (needs a QP backend, so a target of its own: the
# tasks module itself depends only on core).
hitask_add_test(hitask_task_stack_resolver_tests
  SOURCES task_stack_resolver_test.cpp frame_tasks_test.cpp dual_arm_separation_test.cpp
    workcell_blocks_test.cpp workcell_backends_test.cpp workcell_sparse_levels_test.cpp
  LIBS hitask::tasks hitask::solvers hitask::robots)
target_compile_definitions(hitask_task_stack_resolver_tests PRIVATE
  HITASK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
