// Copyright (c) hitask contributors. BSD-3-Clause.
// The task registry: task type name -> factory building a Task from its file parameters. No
// global state: an application makes a registry (usually TaskRegistry::with_builtins()), adds its
// own types and passes it to the task-stack loader.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hitask/core/task.hpp"
#include "hitask/tasks/parameters.hpp"

namespace hitask {

/// What a factory knows about the robot when it builds a task.
struct TaskSetup {
  int dof = 0;  ///< number of joints n
  /// The robot model, when the caller has one: factories check frame names against it. Null:
  /// names are checked by the resolver at setup.
  const RobotModel* robot = nullptr;
};

/// Builds a task from its parameters. Read fields with the TaskParameters accessors (fields left
/// unread are reported as unknown by the loader) and report problems with parameters.fail(...).
using TaskFactory =
    std::function<std::unique_ptr<Task>(const TaskParameters& parameters, const TaskSetup& setup)>;

class TaskRegistry {
 public:
  /// An empty registry.
  TaskRegistry() = default;
  /// The four built-in types: cartesian_pose, joint_position, wrench, joint_torque.
  static TaskRegistry with_builtins();

  /// Registers a type. Throws InvalidArgument for an empty or already registered name or an
  /// empty factory.
  void add(std::string type, TaskFactory factory, std::string description = {});
  bool contains(std::string_view type) const;
  /// Registered type names, sorted.
  std::vector<std::string> types() const;
  /// One-line description given to add() ("" if none).
  const std::string& description(std::string_view type) const;

  /// Builds the task for parameters.type(). Throws InvalidArgument naming the file and line for
  /// an unknown type (listing the known ones), for errors the factory reports, and for fields
  /// the factory did not read ("unknown field"). The task is returned prepare()d for setup.dof.
  std::unique_ptr<Task> make(const TaskParameters& parameters, const TaskSetup& setup) const;

 private:
  struct Entry {
    TaskFactory factory;
    std::string description;
  };
  std::map<std::string, Entry, std::less<>> entries_;
};

}  // namespace hitask
