// The quadratic program every backend solves:
//
//   min 1/2 x'Hx + g'x   s.t.   lbC <= C x <= ubC,   lb <= x <= ub
//
// H is symmetric positive semi-definite. Rows are two-sided; lbC(i) == ubC(i) makes row i an
// equality; -inf/+inf bounds mean "unbounded on that side".
//
// A problem is held in one of two forms (docs/solvers.md, "Problem forms"): dense (H and C as
// dense matrices) or sparse (H's upper triangle and C in compressed-column form, with a pattern
// set once and values written in place). The bounds and g are dense in both.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <span>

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

/// How a problem holds H and C. A backend declares the forms it takes (QpBackend::takes_sparse).
enum class QpForm : std::uint8_t {
  dense,   ///< H (n x n, symmetric) and C (m x n) as dense matrices
  sparse,  ///< H's upper triangle and C in compressed-column form, on a fixed pattern
};

/// Storage for the nonzeros of a sparse problem: H's upper triangle (diagonal included) and C.
struct SparseCapacity {
  int hessian = 0;
  int constraints = 0;

  friend bool operator==(const SparseCapacity&, const SparseCapacity&) = default;
};

/// Storage for one QP, sized once for a maximum size (the capacity). `resize` to anything that
/// fits never allocates, so a control loop can change the number of rows every cycle.
/// The accessors return views of the active top-left part of the storage.
///
/// In the sparse form H() and C() are not available (asserted); H and C are read through
/// sparse_H() / sparse_C() or the form-independent H_entry(), C_entry() and multiply_*().
class QpProblem {
 public:
  using MatrixView = Eigen::Block<Eigen::MatrixXd>;
  using ConstMatrixView = Eigen::Block<const Eigen::MatrixXd>;
  using VectorView = Eigen::VectorBlock<Eigen::VectorXd>;
  using ConstVectorView = Eigen::VectorBlock<const Eigen::VectorXd>;
  /// Compressed-column views of the sparse form: column j's entries are at
  /// [outerIndexPtr()[j], outerIndexPtr()[j + 1]), rows strictly ascending.
  using ConstSparseView = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>>;
  using ValuesView = Eigen::Map<Eigen::VectorXd>;

  QpProblem() = default;
  /// Allocates storage for `capacity` and sets dims() = capacity: H = 0, g = 0, C = 0, all
  /// bounds infinite.
  explicit QpProblem(QpDims capacity);

  /// The sparse form: storage for `capacity` and for `nonzeros`, dims() = capacity, an empty
  /// pattern (H = 0, C = 0), g = 0, all bounds infinite. Throws InvalidArgument on a negative
  /// size.
  QpProblem(QpDims capacity, SparseCapacity nonzeros);

  /// Allocates storage for `capacity` (dense form) and resets to the state of the constructor.
  void reserve(QpDims capacity);
  /// Allocates storage for `capacity` and `nonzeros` (sparse form), as the constructor above.
  void reserve_sparse(QpDims capacity, SparseCapacity nonzeros);
  /// Dense form: changes the active size without allocating. Entries that become visible keep
  /// whatever the storage held; fill them before solving. Throws InvalidArgument if `dims`
  /// exceeds capacity, or in the sparse form (whose size comes with its pattern).
  void resize(QpDims dims);
  /// Sets H = 0, g = 0, C = 0 and all bounds to +-infinity in the active part (the sparse form
  /// keeps its pattern and zeroes its values).
  void clear();

  /// Sparse form: sets the size and the pattern of H's upper triangle and of C in
  /// compressed-column form (column starts of n + 1 entries from 0, row indices strictly
  /// ascending in each column, H's rows at most the column's index), and zeroes their values.
  /// g and the bounds keep their storage. Does not allocate. Returns false and changes nothing
  /// if the pattern is malformed or exceeds the capacity, or in the dense form.
  bool set_pattern(QpDims dims, std::span<const int> h_start, std::span<const int> h_rows,
                   std::span<const int> c_start, std::span<const int> c_rows) noexcept;
  /// Sparse form: set_pattern() and values from compressed matrices (H: its upper triangle is
  /// read, the lower ignored; explicit zeros are kept as pattern entries). Throws
  /// InvalidArgument naming what does not fit or is malformed. For setup code: it allocates.
  void set_sparse(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& H,
                  const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& C);

  QpForm form() const { return form_; }
  bool is_sparse() const { return form_ == QpForm::sparse; }
  SparseCapacity sparse_capacity() const { return nonzeros_capacity_; }
  QpDims dims() const { return dims_; }
  QpDims capacity() const { return capacity_; }
  int variables() const { return dims_.variables; }
  int rows() const { return dims_.rows; }

  MatrixView H() {
    eigen_assert(form_ == QpForm::dense);
    return H_.topLeftCorner(dims_.variables, dims_.variables);
  }
  ConstMatrixView H() const {
    eigen_assert(form_ == QpForm::dense);
    return H_.topLeftCorner(dims_.variables, dims_.variables);
  }
  VectorView g() { return g_.head(dims_.variables); }
  ConstVectorView g() const { return g_.head(dims_.variables); }
  MatrixView C() {
    eigen_assert(form_ == QpForm::dense);
    return C_.topLeftCorner(dims_.rows, dims_.variables);
  }
  ConstMatrixView C() const {
    eigen_assert(form_ == QpForm::dense);
    return C_.topLeftCorner(dims_.rows, dims_.variables);
  }
  VectorView lbC() { return lbC_.head(dims_.rows); }
  ConstVectorView lbC() const { return lbC_.head(dims_.rows); }
  VectorView ubC() { return ubC_.head(dims_.rows); }
  ConstVectorView ubC() const { return ubC_.head(dims_.rows); }
  VectorView lb() { return lb_.head(dims_.variables); }
  ConstVectorView lb() const { return lb_.head(dims_.variables); }
  VectorView ub() { return ub_.head(dims_.variables); }
  ConstVectorView ub() const { return ub_.head(dims_.variables); }

  /// Sparse form: H's upper triangle and C on their patterns (sparse form only, asserted).
  ConstSparseView sparse_H() const;
  ConstSparseView sparse_C() const;
  /// Sparse form: the values of sparse_H() / sparse_C(), in pattern order, to write in place.
  ValuesView H_values();
  ValuesView C_values();

  /// Either form: the entry H(i, j) (from the upper triangle in the sparse form) and C(i, j),
  /// 0 off the pattern. A sparse lookup is a binary search in column j.
  double H_entry(int i, int j) const;
  double C_entry(int i, int j) const;
  /// Either form: out = H x, out = C x, out = C' y (out sized variables(), rows(), variables()).
  /// Do not allocate.
  void multiply_H(const Eigen::Ref<const Eigen::VectorXd>& x,
                  Eigen::Ref<Eigen::VectorXd> out) const;
  void multiply_C(const Eigen::Ref<const Eigen::VectorXd>& x,
                  Eigen::Ref<Eigen::VectorXd> out) const;
  void multiply_C_transpose(const Eigen::Ref<const Eigen::VectorXd>& y,
                            Eigen::Ref<Eigen::VectorXd> out) const;
  /// Either form: the largest |entry| of H and of C (0 when empty). Does not allocate.
  double H_max_abs() const;
  double C_max_abs() const;

  /// A dense copy (allocates): for tools that print, record or compare problems.
  QpProblem to_dense() const;

  /// Objective value 1/2 x'Hx + g'x at x (size variables()). Does not allocate.
  double objective(const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  QpForm form_ = QpForm::dense;
  QpDims dims_;
  QpDims capacity_;
  SparseCapacity nonzeros_capacity_;
  // Sparse form: compressed columns of H's upper triangle and of C.
  Eigen::VectorXi h_start_;
  Eigen::VectorXi h_rows_;
  Eigen::VectorXd h_values_;
  Eigen::VectorXi c_start_;
  Eigen::VectorXi c_rows_;
  Eigen::VectorXd c_values_;

  void reserve_vectors(QpDims capacity);
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_;
  Eigen::MatrixXd C_;
  Eigen::VectorXd lbC_;
  Eigen::VectorXd ubC_;
  Eigen::VectorXd lb_;
  Eigen::VectorXd ub_;
};

}  // namespace hitask
