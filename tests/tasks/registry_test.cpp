// Copyright (c) hitask contributors. BSD-3-Clause.
// The registry and the parameter view used without any file: parameters built in code.
#include "hitask/tasks/registry.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "hitask/core/error.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "hitask/tasks/parameters.hpp"

namespace hitask {
namespace {

TaskParameters make_parameters(const std::string& type, const std::string& name) {
  return TaskParameters(type, name, 2, SourceLocation{"code", 12, 3});
}

TEST(TaskRegistry, BuiltinsAreRegistered) {
  const TaskRegistry r = TaskRegistry::with_builtins();
  EXPECT_EQ(r.types(), (std::vector<std::string>{"cartesian_pose", "joint_position", "joint_torque",
                                                 "wrench"}));
  for (const std::string& t : r.types())
    EXPECT_FALSE(r.description(t).empty());
  EXPECT_FALSE(r.contains("elbow_height"));
  EXPECT_TRUE(TaskRegistry().types().empty());
}

TEST(TaskRegistry, RejectsBadRegistrations) {
  TaskRegistry r = TaskRegistry::with_builtins();
  const TaskFactory f = [](const TaskParameters& p, const TaskSetup& s) -> std::unique_ptr<Task> {
    return std::make_unique<JointPositionTask>(p.name(), s.dof);
  };
  EXPECT_THROW(r.add("wrench", f), InvalidArgument);  // already registered
  EXPECT_THROW(r.add("", f), InvalidArgument);
  EXPECT_THROW(r.add("nothing", TaskFactory{}), InvalidArgument);
  EXPECT_THROW(r.description("nothing"), InvalidArgument);
  r.add("mine", f, "a test type");
  EXPECT_TRUE(r.contains("mine"));
}

TEST(TaskRegistry, MakesBuiltinsFromParametersBuiltInCode) {
  const TaskRegistry r = TaskRegistry::with_builtins();
  TaskParameters p = make_parameters("cartesian_pose", "box");
  p.set("axes", ParameterValue::word_list({"x", "z"}));
  p.set("min", ParameterValue::list({0.1, -std::numeric_limits<double>::infinity()}));
  p.set("max", ParameterValue::number(0.5));
  p.set("gain", ParameterValue::list({2.0, 3.0}));
  const std::unique_ptr<Task> task = r.make(p, TaskSetup{7});
  ASSERT_NE(task, nullptr);
  EXPECT_EQ(task->type(), "cartesian_pose");
  EXPECT_EQ(task->name(), "box");
  EXPECT_EQ(task->rows(), 2);
  EXPECT_EQ(task->dof(), 7);
  EXPECT_DOUBLE_EQ(task->subspace()(1, 2), 1.0);
  EXPECT_DOUBLE_EQ(task->sigma_max()(1), 0.5);
  EXPECT_DOUBLE_EQ(task->gain()(1), 3.0);
  EXPECT_TRUE(p.unused().empty());

  TaskParameters q = make_parameters("joint_torque", "tau");
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(1, 7);
  S(0, 6) = 1.0;
  q.set("subspace", ParameterValue::matrix(S));
  q.set("target", ParameterValue::number(0.0));
  q.set("gain", ParameterValue::number(100.0));
  EXPECT_EQ(r.make(q, TaskSetup{7})->rows(), 1);
}

TEST(TaskRegistry, ErrorsCarryTheEntryLocation) {
  const TaskRegistry r = TaskRegistry::with_builtins();
  try {
    r.make(make_parameters("no_such_type", "x"), TaskSetup{7});
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(e.location().line, 12);
    EXPECT_NE(std::string(e.what()).find("code:12:3: task 2 'x' (no_such_type): unknown task type"),
              std::string::npos)
        << e.what();
  }
  // A factory that throws a plain InvalidArgument gets the entry's location added.
  TaskRegistry custom;
  custom.add("broken", [](const TaskParameters&, const TaskSetup&) -> std::unique_ptr<Task> {
    throw InvalidArgument("no robot model for this task");
  });
  custom.add("null", [](const TaskParameters&, const TaskSetup&) -> std::unique_ptr<Task> {
    return nullptr;
  });
  try {
    custom.make(make_parameters("broken", "b"), TaskSetup{7});
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("code:12:3: task 2 'b' (broken): no robot model"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(custom.make(make_parameters("null", "n"), TaskSetup{7}), FileError);
}

TEST(TaskParameters, TypedAccessors) {
  TaskParameters p = make_parameters("t", "n");
  p.set("k", ParameterValue::number(2.0, SourceLocation{"code", 20, 5}));
  p.set("v", ParameterValue::list({1, 2, 3}));
  p.set("w", ParameterValue::word("initial"));
  p.set("m", ParameterValue::matrix(Eigen::Matrix2d::Identity()));
  EXPECT_EQ(p.keys(), (std::vector<std::string>{"k", "m", "v", "w"}));
  EXPECT_EQ(p.unused().size(), 4u);
  EXPECT_DOUBLE_EQ(p.number("k"), 2.0);
  EXPECT_TRUE(p.vector("k", 3).isApproxToConstant(2.0));  // one number for all
  EXPECT_EQ(p.vector("v").size(), 3);
  EXPECT_THROW(p.vector("v", 2), FileError);
  EXPECT_THROW(p.number("v"), FileError);
  EXPECT_EQ(p.word("w"), "initial");
  EXPECT_EQ(p.words("w").size(), 1u);
  EXPECT_THROW(p.word("k"), FileError);
  EXPECT_TRUE(p.matrix("m", 2, 2).isIdentity());
  EXPECT_THROW(p.matrix("m", 3, 2), FileError);
  EXPECT_EQ(p.matrix("v", 1, 3).cols(), 3);  // a list is a one-row matrix
  EXPECT_THROW(p.value("missing"), FileError);
  EXPECT_TRUE(p.unused().empty());
  try {
    p.fail("k", "expected something else");
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()),
              "code:20:5: task 2 'n' (t): field 'k': expected something else");
  }
  EXPECT_EQ(ParameterValue::list({1, 2}).describe(), "a list of 2 numbers");
  EXPECT_EQ(ParameterValue::matrix(Eigen::MatrixXd::Zero(3, 6)).describe(), "a 3 x 6 matrix");
}

}  // namespace
}  // namespace hitask
