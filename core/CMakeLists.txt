hitask_add_module(NAME core
  SOURCES
    src/active_set.cpp
    src/conflict_diagnosis.cpp
    src/impedance.cpp
    src/joint_limit_shaping.cpp
    src/qp_check.cpp
    src/qp_options.cpp
    src/qp_problem.cpp
    src/qp_solution.cpp
    src/qp_status.cpp
    src/resolver.cpp
    src/resolver_diagnosis.cpp
    src/robot_model.cpp
    src/task.cpp
  PUBLIC_DEPS Eigen3::Eigen)
