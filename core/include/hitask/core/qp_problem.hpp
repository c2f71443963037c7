// The quadratic program every backend solves:
//
//   min 1/2 x'Hx + g'x   s.t.   lbC <= C x <= ubC,   lb <= x <= ub
//
// H is symmetric positive semi-definite. Rows are two-sided; lbC(i) == ubC(i) makes row i an
// equality; -inf/+inf bounds mean "unbounded on that side".
#pragma once

#include <Eigen/Core>

namespace hitask {

/// Problem size: n variables and m general constraint rows (bounds on x are not rows).
struct QpDims {
  int variables = 0;
  int rows = 0;

  friend bool operator==(const QpDims&, const QpDims&) = default;
  /// True if a problem of size `other` fits into storage of this size.
  bool holds(const QpDims& other) const {
    return other.variables >= 0 && other.rows >= 0 && other.variables <= variables &&
           other.rows <= rows;
  }
};

/// Storage for one QP, sized once for a maximum size (the capacity). `resize` to anything that
/// fits never allocates, so a control loop can change the number of rows every cycle.
/// The accessors return views of the active top-left part of the storage.
class QpProblem {
 public:
  using MatrixView = Eigen::Block<Eigen::MatrixXd>;
  using ConstMatrixView = Eigen::Block<const Eigen::MatrixXd>;
  using VectorView = Eigen::VectorBlock<Eigen::VectorXd>;
  using ConstVectorView = Eigen::VectorBlock<const Eigen::VectorXd>;

  QpProblem() = default;
  /// Allocates storage for `capacity` and sets dims() = capacity: H = 0, g = 0, C = 0, all
  /// bounds infinite.
  explicit QpProblem(QpDims capacity);

  /// Allocates storage for `capacity` and resets to the state of the constructor above.
  void reserve(QpDims capacity);
  /// Changes the active size without allocating. Entries that become visible keep whatever the
  /// storage held; fill them before solving. Throws InvalidArgument if `dims` exceeds capacity.
  void resize(QpDims dims);
  /// Sets H = 0, g = 0, C = 0 and all bounds to +-infinity in the active part.
  void clear();

  QpDims dims() const { return dims_; }
  QpDims capacity() const { return capacity_; }
  int variables() const { return dims_.variables; }
  int rows() const { return dims_.rows; }

  MatrixView H() { return H_.topLeftCorner(dims_.variables, dims_.variables); }
  ConstMatrixView H() const { return H_.topLeftCorner(dims_.variables, dims_.variables); }
  VectorView g() { return g_.head(dims_.variables); }
  ConstVectorView g() const { return g_.head(dims_.variables); }
  MatrixView C() { return C_.topLeftCorner(dims_.rows, dims_.variables); }
  ConstMatrixView C() const { return C_.topLeftCorner(dims_.rows, dims_.variables); }
  VectorView lbC() { return lbC_.head(dims_.rows); }
  ConstVectorView lbC() const { return lbC_.head(dims_.rows); }
  VectorView ubC() { return ubC_.head(dims_.rows); }
  ConstVectorView ubC() const { return ubC_.head(dims_.rows); }
  VectorView lb() { return lb_.head(dims_.variables); }
  ConstVectorView lb() const { return lb_.head(dims_.variables); }
  VectorView ub() { return ub_.head(dims_.variables); }
  ConstVectorView ub() const { return ub_.head(dims_.variables); }

  /// Objective value 1/2 x'Hx + g'x at x (size variables()). Does not allocate.
  double objective(const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  QpDims dims_;
  QpDims capacity_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_;
  Eigen::MatrixXd C_;
  Eigen::VectorXd lbC_;
  Eigen::VectorXd ubC_;
  Eigen::VectorXd lb_;
  Eigen::VectorXd ub_;
};

}  // namespace hitask
