# The task types (paper Table I), user-defined tasks, the task registry and task-stack files.
find_package(yaml-cpp REQUIRED)

hitask_add_module(NAME tasks
  SOURCES
    src/builtin_tasks.cpp
    src/parameters.cpp
    src/registry.cpp
    src/rotation.cpp
    src/task_stack.cpp
  PUBLIC_DEPS hitask::core
  PRIVATE_DEPS yaml-cpp)
