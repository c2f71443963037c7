// Helpers shared by the resolver tests: a linear test task (sigma = B q_v, A = B), a model with
// free-form limits and no kinematics of interest, and backend selection from the registry.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "hitask/core/resolver.hpp"
#include "hitask/core/task.hpp"
#include "hitask/solvers/registry.hpp"

/// Declares `var`, a new instance of the tests' backend, or skips the test if there is none.
#define REQUIRE_DEFAULT_BACKEND(var)                        \
  std::unique_ptr<QpBackend> var = test::default_backend(); \
  if (!var)                                                 \
  GTEST_SKIP() << "the default backend cannot be created in this build"

namespace hitask::test {

/// sigma = B q_v, A = B: the rows' Jacobian is constant, ideal for property tests.
class LinearTask : public Task {
 public:
  LinearTask(std::string name, Eigen::MatrixXd B)
      : Task(std::move(name), static_cast<int>(B.rows())), B_(std::move(B)) {}
  std::string_view type() const override { return "linear_test"; }
  const Eigen::MatrixXd& B() const { return B_; }

 protected:
  void evaluate(const TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override {
    sigma.noalias() = B_ * context.q_v;
    jacobian = B_;
  }

 private:
  Eigen::MatrixXd B_;
};

/// prefix followed by the number (append form: GCC 12 warns falsely on "literal" + string).
inline std::string numbered(const char* prefix, int number) {
  std::string name(prefix);
  name += std::to_string(number);
  return name;
}

/// A robot with the given limits whose tool sits at the origin (the linear tasks ignore it).
class FreeModel : public RobotModel {
 public:
  explicit FreeModel(JointLimits limits) : limits_(std::move(limits)) {
    for (int i = 0; i < limits_.size(); ++i)
      names_.push_back(numbered("j", i + 1));
  }
  int dof() const override { return limits_.size(); }
  const std::vector<std::string>& joint_names() const override { return names_; }
  const JointLimits& limits() const override { return limits_; }
  void forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>&, Pose& tool) const override {
    tool = Pose{};
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Jacobian& J) const override {
    // A fixed, well-conditioned map so the wrench estimator has something to invert.
    J.setZero();
    for (int c = 0; c < q.size(); ++c)
      J(c % 6, c) = 1.0 + 0.1 * c;
  }

 private:
  JointLimits limits_;
  std::vector<std::string> names_;
};

/// Box limits |q| <= q_max, |qd| <= v_max, no acceleration or torque limit.
inline JointLimits box_limits(int n, double q_max, double v_max) {
  JointLimits limits = JointLimits::unlimited(n);
  limits.position_min.setConstant(-q_max);
  limits.position_max.setConstant(q_max);
  limits.velocity_max.setConstant(v_max);
  return limits;
}

/// The backends compiled into this build that can be created (an in-progress backend whose
/// factory still throws is skipped).
inline std::vector<std::string> usable_backends() {
  std::vector<std::string> names;
  for (const BackendInfo& info : backends()) {
    if (!info.available)
      continue;
    try {
      (void)make_backend(info.name);
      names.emplace_back(info.name);
    } catch (const std::exception&) {
    }
  }
  return names;
}

/// The backend the tests run on: the default ("active_set") if it can be created, else the
/// first other usable one; "" if none.
inline std::string primary_backend_name() {
  const std::vector<std::string> names = usable_backends();
  for (const std::string& name : names) {
    if (name == default_backend_name())
      return name;
  }
  return names.empty() ? std::string() : names.front();
}

/// A new instance of primary_backend_name(), or null if there is none.
inline std::unique_ptr<QpBackend> default_backend() {
  const std::string name = primary_backend_name();
  if (name.empty())
    return nullptr;
  return make_backend(name);
}

inline Eigen::MatrixXd random_matrix(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd M(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      M(r, c) = normal(rng);
  return M;
}

inline Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> uniform(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i)
    v(i) = uniform(rng);
  return v;
}

/// Distance of A qd from the band [lo, hi], Euclidean norm over the rows.
inline double band_violation(const Eigen::MatrixXd& A, const Eigen::VectorXd& qd,
                             const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const Eigen::VectorXd r = A * qd;
  double sum = 0.0;
  for (int i = 0; i < r.size(); ++i) {
    const double d = r(i) < lo(i) ? lo(i) - r(i) : (r(i) > hi(i) ? r(i) - hi(i) : 0.0);
    sum += d * d;
  }
  return std::sqrt(sum);
}

}  // namespace hitask::test
