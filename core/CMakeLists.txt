hitask_add_module(NAME core
  SOURCES
    src/active_set.cpp
    src/block_splitting.cpp
    src/conflict_diagnosis.cpp
    src/frame_kinematics.cpp
    src/impedance.cpp
    src/joint_limit_shaping.cpp
    src/level_backends.cpp
    src/level_builder.cpp
    src/qp_check.cpp
    src/qp_options.cpp
    src/qp_problem.cpp
    src/qp_solution.cpp
    src/qp_status.cpp
    src/resolver.cpp
    src/resolver_diagnosis.cpp
    src/resolver_options.cpp
    src/resolver_report.cpp
    src/robot_model.cpp
    src/sparse_levels.cpp
    src/task.cpp
    src/warm_start.cpp
  PUBLIC_DEPS Eigen3::Eigen)
