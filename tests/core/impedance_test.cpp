// The joint-impedance relations: stiffness validation, tau = K (q_v - q) and the static wrench
// estimate h = (J(q)^T)^+ tau with its conditioning measure.
#include "hitask/core/impedance.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <random>

#include "allocation_counter.hpp"
#include "dh_robot.hpp"
#include "hitask/core/error.hpp"

namespace hitask {
namespace {

#define EXPECT_THROW_WITH(statement, part)                                      \
  try {                                                                         \
    statement;                                                                  \
    ADD_FAILURE() << "expected InvalidArgument";                                \
  } catch (const InvalidArgument& e) {                                          \
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what(); \
  }

Eigen::MatrixXd coupled_stiffness(int n) {
  // SPD with off-diagonal coupling: 200 I + small symmetric part.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      A(i, j) = std::sin(1.0 + i + 2.0 * j);
  }
  return 200.0 * Eigen::MatrixXd::Identity(n, n) + 5.0 * (A + A.transpose());
}

TEST(Stiffness, Validation) {
  EXPECT_NO_THROW(validate_stiffness(200.0 * Eigen::MatrixXd::Identity(7, 7), 7));
  EXPECT_NO_THROW(validate_stiffness(coupled_stiffness(7), 7));
  EXPECT_THROW_WITH(validate_stiffness(Eigen::MatrixXd::Identity(6, 7), 7, "K"),
                    "K: is 6 x 7, expected 7 x 7");
  Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(3, 3);
  K(1, 2) = std::nan("");
  EXPECT_THROW_WITH(validate_stiffness(K, 3), "entry (2, 3) is not finite");
  K = 200.0 * Eigen::MatrixXd::Identity(3, 3);
  K(0, 2) = 1.0;
  EXPECT_THROW_WITH(validate_stiffness(K, 3), "not symmetric");
  K = 200.0 * Eigen::MatrixXd::Identity(3, 3);
  K(1, 1) = -1.0;
  EXPECT_THROW_WITH(validate_stiffness(K, 3), "not positive definite");
  K(1, 1) = 0.0;
  EXPECT_THROW_WITH(validate_stiffness(K, 3), "not positive definite");
}

TEST(JointTorque, SpringLawWithoutAllocation) {
  const Eigen::MatrixXd K = coupled_stiffness(7);
  const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(7, -1.0, 1.0);
  const Eigen::VectorXd q_v = q + Eigen::VectorXd::LinSpaced(7, 0.01, -0.02);
  Eigen::VectorXd tau(7);
  {
    test::AllocationScope scope;
    for (int k = 0; k < 100; ++k)
      joint_torque(K, q_v, q, tau);
    EXPECT_EQ(scope.count(), 0u);
  }
  const Eigen::VectorXd expected = K * (q_v - q);
  EXPECT_LE((tau - expected).cwiseAbs().maxCoeff(), 1e-12);
}

// A well-conditioned LBR IV pose (elbow and wrist bent).
Eigen::VectorXd bent_pose() {
  Eigen::VectorXd q(7);
  q << 0.3, 0.7, -0.4, -1.3, 0.5, 0.9, -0.2;
  return q;
}

TEST(WrenchEstimator, RecoversAnAppliedWrench) {
  const test::DhRobot robot = test::lbr4_dh();
  const Eigen::MatrixXd K = coupled_stiffness(7);
  const Eigen::VectorXd q = bent_pose();
  Jacobian J(6, 7);
  robot.jacobian(q, J);
  Vector6d h;
  h << 8.0, -3.0, 5.0, 0.4, -0.7, 0.2;  // N, Nm
  const Eigen::VectorXd tau = J.transpose() * h;
  const Eigen::VectorXd q_v = q + K.lu().solve(tau);  // deflection that produces tau

  WrenchEstimator exact(7, 0.0);
  exact.update(J, K, q_v, q);
  EXPECT_LE((exact.wrench() - h).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(exact.conditioning(), 0.05);
  EXPECT_LE(exact.conditioning(), 1.0);
  // The map is the wrench Jacobian with respect to q_v.
  EXPECT_LE((exact.map() * (q_v - q) - exact.wrench()).cwiseAbs().maxCoeff(), 1e-9);

  // Damped: the closed form (J J' + lambda^2 I)^-1 J K, and close to h for a small lambda.
  const double lambda = 1e-3;
  WrenchEstimator damped(7, lambda);
  damped.update(J, K, q_v, q);
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
  const Eigen::Matrix<double, 6, 7> map =
      (JJt + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity()).inverse() * J * K;
  EXPECT_LE((damped.map() - map).cwiseAbs().maxCoeff(), 1e-9 * map.cwiseAbs().maxCoeff());
  EXPECT_LE((damped.wrench() - h).norm(), 1e-3 * h.norm());
  // A diagonal K takes the column-scaling path: the same closed form.
  const Eigen::MatrixXd K_diagonal = K.diagonal().asDiagonal();
  damped.update(J, K_diagonal, q_v, q);
  const Eigen::Matrix<double, 6, 7> map_diagonal =
      (JJt + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity()).inverse() * J * K_diagonal;
  EXPECT_LE((damped.map() - map_diagonal).cwiseAbs().maxCoeff(),
            1e-9 * map_diagonal.cwiseAbs().maxCoeff());
  EXPECT_LE((damped.wrench() - map_diagonal * (q_v - q)).cwiseAbs().maxCoeff(),
            1e-9 * damped.wrench().cwiseAbs().maxCoeff());

  // Singular values against an independent SVD.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  EXPECT_NEAR(damped.smallest_singular_value(), svd.singularValues()(5), 1e-12);
  EXPECT_NEAR(damped.conditioning(), svd.singularValues()(5) / svd.singularValues()(0), 1e-12);
}

TEST(WrenchEstimator, ConditioningDropsTowardASingularity) {
  // q = 0 stretches the LBR IV straight up: singular.
  const test::DhRobot robot = test::lbr4_dh();
  const Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(7, 7);
  WrenchEstimator estimator(7);
  Jacobian J(6, 7);
  double previous = 2.0;
  for (double t : {1.0, 0.3, 0.1, 0.03, 0.01, 0.0}) {
    const Eigen::VectorXd q = t * bent_pose();
    robot.jacobian(q, J);
    const Eigen::VectorXd q_v = q + Eigen::VectorXd::Constant(7, 0.01);
    estimator.update(J, K, q_v, q);
    EXPECT_LT(estimator.conditioning(), previous) << "t = " << t;
    previous = estimator.conditioning();
    EXPECT_TRUE(estimator.wrench().allFinite());
    EXPECT_TRUE(estimator.map().allFinite());
  }
  EXPECT_LT(previous, 1e-6);  // exact value 0, resolved to about 1e-8
  // Bounded by the damping: |h| <= |tau| / (2 lambda).
  EXPECT_LE(estimator.wrench().norm(), (K * Eigen::VectorXd::Constant(7, 0.01)).norm() / 2e-3);
}

TEST(WrenchEstimator, UpdateDoesNotAllocate) {
  const test::DhRobot robot = test::lbr4_dh();
  const Eigen::MatrixXd K = coupled_stiffness(7);
  WrenchEstimator estimator(7);
  Jacobian J(6, 7);
  Eigen::VectorXd q = bent_pose();
  const Eigen::VectorXd q_v = q + Eigen::VectorXd::Constant(7, 0.02);
  robot.jacobian(q, J);
  estimator.update(J, K, q_v, q);
  double sink = 0.0;
  {
    test::AllocationScope scope;
    for (int k = 0; k < 1000; ++k) {
      J(k % 6, k % 7) += 1e-6;
      estimator.update(J, K, q_v, q);
      sink += estimator.wrench()(0) + estimator.conditioning();
    }
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(WrenchEstimator, FewerJointsThanSix) {
  // A planar-ish 3-joint arm: J is 6 x 3 with three singular values.
  test::DhRobot robot({{0.3, 0, 0, 0}, {0.25, 0, 0, 0}, {0.1, 0, 0, 0}}, JointLimits::unlimited(3));
  Jacobian J(6, 3);
  const Eigen::Vector3d q(0.2, 0.5, -0.4);
  robot.jacobian(q, J);
  WrenchEstimator estimator(3, 0.0);
  const Eigen::MatrixXd K = 100.0 * Eigen::MatrixXd::Identity(3, 3);
  estimator.update(J, K, q + Eigen::Vector3d(0.01, 0.0, -0.01), q);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  EXPECT_NEAR(estimator.conditioning(), svd.singularValues()(2) / svd.singularValues()(0), 1e-12);
  // The estimate reproduces the torque: J' h = tau (tau lies in the range of J').
  const Eigen::Vector3d tau = K * Eigen::Vector3d(0.01, 0.0, -0.01);
  EXPECT_LE((J.transpose() * estimator.wrench() - tau).cwiseAbs().maxCoeff(), 1e-9);
}

// The eigendecomposition formula of the map, computed here independently of the estimator:
// (J J^T + lambda^2 I)^-1 J K with J J^T = U diag(sigma^2) U^T.
Eigen::Matrix<double, 6, Eigen::Dynamic> eigen_formula_map(const Jacobian& J,
                                                           const Eigen::MatrixXd& K,
                                                           double lambda) {
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(JJt);
  Vector6d gain;
  for (int k = 0; k < 6; ++k)
    gain(k) = 1.0 / (std::max(eig.eigenvalues()(k), 0.0) + lambda * lambda);
  const Eigen::Matrix<double, 6, 6> inverse =
      eig.eigenvectors() * gain.asDiagonal() * eig.eigenvectors().transpose();
  return inverse * J * K;
}

TEST(WrenchEstimator, CholeskyPathAgreesWithTheEigendecomposition) {
  const test::DhRobot robot = test::lbr4_dh();
  const Eigen::MatrixXd K = coupled_stiffness(7);
  Jacobian J(6, 7);
  // From well conditioned to the exact singularity at q = 0, damped and (away from the
  // singularity) undamped.
  for (double lambda : {1e-3, 1e-2, 0.0}) {
    for (double t : {1.0, 0.3, 0.1, 0.03, 0.01, 0.0}) {
      if (lambda == 0.0 && t < 0.1)
        continue;
      const Eigen::VectorXd q = t * bent_pose();
      robot.jacobian(q, J);
      const Eigen::VectorXd q_v = q + Eigen::VectorXd::LinSpaced(7, 0.01, -0.02);
      WrenchEstimator estimator(7, lambda);
      estimator.update(J, K, q_v, q);
      EXPECT_FALSE(estimator.used_eigen_path()) << "lambda = " << lambda << ", t = " << t;
      const Eigen::Matrix<double, 6, Eigen::Dynamic> expected = eigen_formula_map(J, K, lambda);
      // Both paths round like cond(J J^T + lambda^2 I) * eps.
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
      const double s_max = svd.singularValues()(0), s_min = svd.singularValues()(5);
      const double cond = (s_max * s_max + lambda * lambda) / (s_min * s_min + lambda * lambda);
      const double tolerance = 1e-14 * cond * expected.cwiseAbs().maxCoeff();
      EXPECT_LE((estimator.map() - expected).cwiseAbs().maxCoeff(), tolerance)
          << "lambda = " << lambda << ", t = " << t << ", cond = " << cond;
      const Vector6d wrench = expected * (q_v - q);
      EXPECT_LE((estimator.wrench() - wrench).cwiseAbs().maxCoeff(),
                1e-14 * cond * (expected.cwiseAbs() * (q_v - q).cwiseAbs()).maxCoeff());
      // The lazily computed singular values match an SVD.
      EXPECT_NEAR(estimator.smallest_singular_value(), s_min, 1e-12);
      EXPECT_NEAR(estimator.conditioning(), s_min / s_max, 1e-12);
    }
  }
}

TEST(WrenchEstimator, RankDeficientWithoutDampingFallsBackToTheEigendecomposition) {
  // q = 0 is exactly singular for the LBR IV: J J^T has no Cholesky factor worth using, and
  // without damping the pseudo-inverse drops the lost directions.
  const test::DhRobot robot = test::lbr4_dh();
  const Eigen::MatrixXd K = coupled_stiffness(7);
  Jacobian J(6, 7);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  robot.jacobian(q, J);
  const Eigen::VectorXd q_v = q + Eigen::VectorXd::LinSpaced(7, 0.01, -0.02);
  WrenchEstimator estimator(7, 0.0);
  estimator.update(J, K, q_v, q);
  EXPECT_TRUE(estimator.used_eigen_path());
  EXPECT_TRUE(estimator.map().allFinite());
  EXPECT_TRUE(estimator.wrench().allFinite());
  EXPECT_LT(estimator.conditioning(), 1e-6);
  // h is the minimum-norm least-squares solution of J^T h = tau: the part of tau in the range
  // of J^T is reproduced, and h has no component in the null space of J^T.
  const Eigen::VectorXd tau = K * (q_v - q);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J.transpose(),
                                              Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd h = svd.solve(tau);
  EXPECT_LE((estimator.wrench() - h).cwiseAbs().maxCoeff(), 1e-8 * h.cwiseAbs().maxCoeff());

  // The same estimator switches back to the Cholesky path at a regular pose, and the cached
  // singular values follow the update.
  robot.jacobian(bent_pose(), J);
  estimator.update(J, K, bent_pose() + (q_v - q), bent_pose());
  EXPECT_FALSE(estimator.used_eigen_path());
  const Eigen::JacobiSVD<Eigen::MatrixXd> regular(J);
  EXPECT_NEAR(estimator.conditioning(), regular.singularValues()(5) / regular.singularValues()(0),
              1e-12);

  // Fewer joints than six: J J^T always has rank n < 6.
  test::DhRobot arm({{0.3, 0, 0, 0}, {0.25, 0, 0, 0}, {0.1, 0, 0, 0}}, JointLimits::unlimited(3));
  Jacobian J3(6, 3);
  arm.jacobian(Eigen::Vector3d(0.2, 0.5, -0.4), J3);
  WrenchEstimator small(3, 0.0);
  small.update(J3, 100.0 * Eigen::MatrixXd::Identity(3, 3), Eigen::Vector3d(0.21, 0.5, -0.41),
               Eigen::Vector3d(0.2, 0.5, -0.4));
  EXPECT_TRUE(small.used_eigen_path());
}

// One arm of a cell: the arm's 7 joints sit at columns 5..11 of 16, J is zero elsewhere. An
// estimator told the path reads those columns only, and must give what the one reading every
// column gives, with either K, and after a coupled K's map a diagonal K's must be zero off the
// path again.
TEST(WrenchEstimator, ThePathsColumnsGiveTheWholeEstimate) {
  const test::DhRobot robot = test::lbr4_dh();
  const int n = 16;
  std::vector<int> path;
  for (int j = 5; j < 12; ++j)
    path.push_back(j);
  Jacobian arm(6, 7);
  robot.jacobian(bent_pose(), arm);
  Jacobian J = Jacobian::Zero(6, n);
  J.middleCols(5, 7) = arm;
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, -0.5, 0.7);
  Eigen::VectorXd q_v = q + 0.01 * Eigen::VectorXd::LinSpaced(n, 1.0, -2.0);
  const Eigen::MatrixXd coupled = coupled_stiffness(n);
  const Eigen::MatrixXd diagonal = coupled.diagonal().asDiagonal();
  WrenchEstimator whole(n, 1e-3);
  WrenchEstimator on_path(n, 1e-3, path);
  for (const Eigen::MatrixXd* K : {&diagonal, &coupled, &diagonal}) {
    whole.update(J, *K, q_v, q);
    on_path.update(J, *K, q_v, q);
    const double scale = whole.map().cwiseAbs().maxCoeff();
    EXPECT_LE((on_path.map() - whole.map()).cwiseAbs().maxCoeff(), 1e-12 * scale);
    EXPECT_LE((on_path.wrench() - whole.wrench()).cwiseAbs().maxCoeff(),
              1e-12 * whole.wrench().cwiseAbs().maxCoeff());
    EXPECT_NEAR(on_path.conditioning(), whole.conditioning(), 1e-12);
  }
  EXPECT_TRUE(on_path.map().leftCols(5).isZero(0.0));
  EXPECT_TRUE(on_path.map().rightCols(4).isZero(0.0));
}

TEST(WrenchEstimator, ConstructorChecks) {
  EXPECT_THROW_WITH(WrenchEstimator(7, 0.0, {0, 7}), "columns must be strictly increasing");
  EXPECT_THROW_WITH(WrenchEstimator(7, 0.0, {2, 2}), "at position 1");
  EXPECT_THROW_WITH(WrenchEstimator(7, 0.0, {-1}), "in [0, 7)");
  EXPECT_THROW_WITH(WrenchEstimator(0), "dof must be >= 1");
  EXPECT_THROW_WITH(WrenchEstimator(7, -1.0), "damping must be finite and >= 0");
  EXPECT_THROW_WITH(WrenchEstimator(7, std::nan("")), "damping");
  WrenchEstimator a(7, 0.01);
  WrenchEstimator b(3);
  b = a;  // copyable, as owners of estimators need
  EXPECT_EQ(b.dof(), 7);
  EXPECT_DOUBLE_EQ(b.damping(), 0.01);
}

}  // namespace
}  // namespace hitask
