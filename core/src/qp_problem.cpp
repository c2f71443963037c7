#include "hitask/core/qp_problem.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask {

namespace {

std::string dims_text(QpDims d) {
  return std::to_string(d.variables) + " variables x " + std::to_string(d.rows) + " rows";
}

// Why a compressed-column pattern of `cols` columns over `rows` rows cannot be stored in
// `capacity` nonzeros, or null if it can. `upper`: rows at most the column (H's triangle).
const char* pattern_error(std::span<const int> start, std::span<const int> index, int rows,
                          int cols, int capacity, bool upper) {
  if (static_cast<int>(start.size()) != cols + 1)
    return "expected one column start per variable and one more";
  if (start[0] != 0)
    return "the first column start must be 0";
  if (start[static_cast<std::size_t>(cols)] != static_cast<int>(index.size()))
    return "the last column start must equal the number of row indices";
  if (static_cast<int>(index.size()) > capacity)
    return "more nonzeros than the sparse capacity";
  for (int j = 0; j < cols; ++j) {
    const int begin = start[static_cast<std::size_t>(j)];
    const int end = start[static_cast<std::size_t>(j) + 1];
    if (end < begin)
      return "column starts must not decrease";
    for (int k = begin; k < end; ++k) {
      const int i = index[static_cast<std::size_t>(k)];
      if (i < 0 || i >= rows || (upper && i > j))
        return upper ? "a row index outside the upper triangle" : "a row index out of range";
      if (k > begin && i <= index[static_cast<std::size_t>(k) - 1])
        return "row indices must be strictly ascending in each column";
    }
  }
  return nullptr;
}

// The value at (i, j) of a compressed-column matrix, 0 off its pattern.
double csc_entry(const Eigen::VectorXi& start, const Eigen::VectorXi& index,
                 const Eigen::VectorXd& values, int i, int j) {
  const int* begin = index.data() + start(j);
  const int* end = index.data() + start(j + 1);
  const int* at = std::lower_bound(begin, end, i);
  return at != end && *at == i ? values(at - index.data()) : 0.0;
}

double max_abs(const double* a, Eigen::Index n) {
  return n == 0 ? 0.0 : Eigen::Map<const Eigen::VectorXd>(a, n).cwiseAbs().maxCoeff();
}

}  // namespace

QpProblem::QpProblem(QpDims capacity) {
  reserve(capacity);
}

QpProblem::QpProblem(QpDims capacity, SparseCapacity nonzeros) {
  reserve_sparse(capacity, nonzeros);
}

void QpProblem::reserve_vectors(QpDims capacity) {
  if (capacity.variables < 0 || capacity.rows < 0) {
    throw InvalidArgument("QpProblem capacity must be non-negative, got " + dims_text(capacity));
  }
  capacity_ = capacity;
  dims_ = capacity;
  g_.resize(capacity.variables);
  lbC_.resize(capacity.rows);
  ubC_.resize(capacity.rows);
  lb_.resize(capacity.variables);
  ub_.resize(capacity.variables);
}

void QpProblem::reserve(QpDims capacity) {
  reserve_vectors(capacity);
  form_ = QpForm::dense;
  nonzeros_capacity_ = SparseCapacity{};
  H_.resize(capacity.variables, capacity.variables);
  C_.resize(capacity.rows, capacity.variables);
  h_start_.resize(0);
  h_rows_.resize(0);
  h_values_.resize(0);
  c_start_.resize(0);
  c_rows_.resize(0);
  c_values_.resize(0);
  clear();
}

void QpProblem::reserve_sparse(QpDims capacity, SparseCapacity nonzeros) {
  if (nonzeros.hessian < 0 || nonzeros.constraints < 0) {
    throw InvalidArgument("QpProblem sparse capacity must be non-negative, got " +
                          std::to_string(nonzeros.hessian) + " Hessian and " +
                          std::to_string(nonzeros.constraints) + " constraint nonzeros");
  }
  reserve_vectors(capacity);
  form_ = QpForm::sparse;
  nonzeros_capacity_ = nonzeros;
  H_.resize(0, 0);
  C_.resize(0, 0);
  h_start_.setZero(capacity.variables + 1);
  h_rows_.setZero(nonzeros.hessian);
  h_values_.setZero(nonzeros.hessian);
  c_start_.setZero(capacity.variables + 1);
  c_rows_.setZero(nonzeros.constraints);
  c_values_.setZero(nonzeros.constraints);
  clear();
}

void QpProblem::resize(QpDims dims) {
  if (form_ == QpForm::sparse)
    throw InvalidArgument("QpProblem::resize: a sparse problem takes its size from set_pattern");
  if (!capacity_.holds(dims)) {
    throw InvalidArgument("QpProblem::resize: " + dims_text(dims) + " exceeds the capacity " +
                          dims_text(capacity_));
  }
  dims_ = dims;
}

void QpProblem::clear() {
  if (form_ == QpForm::dense) {
    H().setZero();
    C().setZero();
  } else {
    h_values_.setZero();
    c_values_.setZero();
  }
  g().setZero();
  lbC().setConstant(-kInfinity);
  ubC().setConstant(kInfinity);
  lb().setConstant(-kInfinity);
  ub().setConstant(kInfinity);
}

bool QpProblem::set_pattern(QpDims dims, std::span<const int> h_start, std::span<const int> h_rows,
                            std::span<const int> c_start, std::span<const int> c_rows) noexcept {
  if (form_ != QpForm::sparse || !capacity_.holds(dims))
    return false;
  const int n = dims.variables;
  if (pattern_error(h_start, h_rows, n, n, nonzeros_capacity_.hessian, true) != nullptr ||
      pattern_error(c_start, c_rows, dims.rows, n, nonzeros_capacity_.constraints, false) !=
          nullptr)
    return false;
  dims_ = dims;
  std::copy(h_start.begin(), h_start.end(), h_start_.data());
  std::copy(h_rows.begin(), h_rows.end(), h_rows_.data());
  std::copy(c_start.begin(), c_start.end(), c_start_.data());
  std::copy(c_rows.begin(), c_rows.end(), c_rows_.data());
  h_values_.head(static_cast<Eigen::Index>(h_rows.size())).setZero();
  c_values_.head(static_cast<Eigen::Index>(c_rows.size())).setZero();
  return true;
}

void QpProblem::set_sparse(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& H,
                           const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& C) {
  if (form_ != QpForm::sparse)
    throw InvalidArgument("QpProblem::set_sparse: the problem is in the dense form");
  if (H.rows() != H.cols() || C.cols() != H.cols()) {
    throw InvalidArgument("QpProblem::set_sparse: H must be n x n and C m x n, got H " +
                          std::to_string(H.rows()) + " x " + std::to_string(H.cols()) + ", C " +
                          std::to_string(C.rows()) + " x " + std::to_string(C.cols()));
  }
  const QpDims dims{static_cast<int>(H.cols()), static_cast<int>(C.rows())};
  if (!capacity_.holds(dims)) {
    throw InvalidArgument("QpProblem::set_sparse: " + dims_text(dims) + " exceeds the capacity " +
                          dims_text(capacity_));
  }
  const int n = dims.variables;
  // Compressed copies: the upper triangle of H, and C (an uncompressed input is compressed).
  std::vector<int> hp(static_cast<std::size_t>(n) + 1, 0), hi,
      cp(static_cast<std::size_t>(n) + 1, 0), ci;
  std::vector<double> hv, cv;
  for (int j = 0; j < n; ++j) {
    for (Eigen::SparseMatrix<double, Eigen::ColMajor, int>::InnerIterator it(H, j); it; ++it) {
      if (it.row() <= j) {
        hi.push_back(static_cast<int>(it.row()));
        hv.push_back(it.value());
      }
    }
    hp[static_cast<std::size_t>(j) + 1] = static_cast<int>(hi.size());
    for (Eigen::SparseMatrix<double, Eigen::ColMajor, int>::InnerIterator it(C, j); it; ++it) {
      ci.push_back(static_cast<int>(it.row()));
      cv.push_back(it.value());
    }
    cp[static_cast<std::size_t>(j) + 1] = static_cast<int>(ci.size());
  }
  if (const char* why = pattern_error(hp, hi, n, n, nonzeros_capacity_.hessian, true))
    throw InvalidArgument(std::string("QpProblem::set_sparse: H: ") + why);
  if (const char* why = pattern_error(cp, ci, dims.rows, n, nonzeros_capacity_.constraints, false))
    throw InvalidArgument(std::string("QpProblem::set_sparse: C: ") + why);
  set_pattern(dims, hp, hi, cp, ci);
  std::copy(hv.begin(), hv.end(), h_values_.data());
  std::copy(cv.begin(), cv.end(), c_values_.data());
}

QpProblem::ConstSparseView QpProblem::sparse_H() const {
  eigen_assert(form_ == QpForm::sparse);
  const int n = dims_.variables;
  return ConstSparseView(n, n, h_start_(n), h_start_.data(), h_rows_.data(), h_values_.data());
}

QpProblem::ConstSparseView QpProblem::sparse_C() const {
  eigen_assert(form_ == QpForm::sparse);
  const int n = dims_.variables;
  return ConstSparseView(dims_.rows, n, c_start_(n), c_start_.data(), c_rows_.data(),
                         c_values_.data());
}

QpProblem::ValuesView QpProblem::H_values() {
  eigen_assert(form_ == QpForm::sparse);
  return ValuesView(h_values_.data(), h_start_(dims_.variables));
}

QpProblem::ValuesView QpProblem::C_values() {
  eigen_assert(form_ == QpForm::sparse);
  return ValuesView(c_values_.data(), c_start_(dims_.variables));
}

double QpProblem::H_entry(int i, int j) const {
  if (form_ == QpForm::dense)
    return H_(i, j);
  return i <= j ? csc_entry(h_start_, h_rows_, h_values_, i, j)
                : csc_entry(h_start_, h_rows_, h_values_, j, i);
}

double QpProblem::C_entry(int i, int j) const {
  if (form_ == QpForm::dense)
    return C_(i, j);
  return csc_entry(c_start_, c_rows_, c_values_, i, j);
}

void QpProblem::multiply_H(const Eigen::Ref<const Eigen::VectorXd>& x,
                           Eigen::Ref<Eigen::VectorXd> out) const {
  if (form_ == QpForm::dense) {
    out.noalias() = H() * x;
    return;
  }
  out.setZero();
  for (int j = 0; j < dims_.variables; ++j) {
    for (int k = h_start_(j); k < h_start_(j + 1); ++k) {
      const int i = h_rows_(k);
      out(i) += h_values_(k) * x(j);
      if (i != j)
        out(j) += h_values_(k) * x(i);
    }
  }
}

void QpProblem::multiply_C(const Eigen::Ref<const Eigen::VectorXd>& x,
                           Eigen::Ref<Eigen::VectorXd> out) const {
  if (form_ == QpForm::dense) {
    out.noalias() = C() * x;
    return;
  }
  out.setZero();
  for (int j = 0; j < dims_.variables; ++j) {
    for (int k = c_start_(j); k < c_start_(j + 1); ++k)
      out(c_rows_(k)) += c_values_(k) * x(j);
  }
}

void QpProblem::multiply_C_transpose(const Eigen::Ref<const Eigen::VectorXd>& y,
                                     Eigen::Ref<Eigen::VectorXd> out) const {
  if (form_ == QpForm::dense) {
    out.noalias() = C().transpose() * y;
    return;
  }
  for (int j = 0; j < dims_.variables; ++j) {
    double sum = 0.0;
    for (int k = c_start_(j); k < c_start_(j + 1); ++k)
      sum += c_values_(k) * y(c_rows_(k));
    out(j) = sum;
  }
}

double QpProblem::H_max_abs() const {
  if (form_ == QpForm::dense)
    return dims_.variables == 0 ? 0.0 : H().cwiseAbs().maxCoeff();
  return max_abs(h_values_.data(), h_start_(dims_.variables));
}

double QpProblem::C_max_abs() const {
  if (form_ == QpForm::dense)
    return dims_.variables == 0 || dims_.rows == 0 ? 0.0 : C().cwiseAbs().maxCoeff();
  return max_abs(c_values_.data(), c_start_(dims_.variables));
}

QpProblem QpProblem::to_dense() const {
  QpProblem dense(dims_);
  dense.g() = g();
  dense.lbC() = lbC();
  dense.ubC() = ubC();
  dense.lb() = lb();
  dense.ub() = ub();
  if (form_ == QpForm::dense) {
    dense.H() = H();
    dense.C() = C();
    return dense;
  }
  for (int j = 0; j < dims_.variables; ++j) {
    for (int k = h_start_(j); k < h_start_(j + 1); ++k) {
      dense.H()(h_rows_(k), j) = h_values_(k);
      dense.H()(j, h_rows_(k)) = h_values_(k);
    }
    for (int k = c_start_(j); k < c_start_(j + 1); ++k)
      dense.C()(c_rows_(k), j) = c_values_(k);
  }
  return dense;
}

double QpProblem::objective(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  double value = 0.0;
  if (form_ == QpForm::dense) {
    const auto h = H();
    for (int j = 0; j < dims_.variables; ++j)
      value += x(j) * (0.5 * h.col(j).dot(x) + g_(j));
    return value;
  }
  for (int j = 0; j < dims_.variables; ++j) {
    value += g_(j) * x(j);
    for (int k = h_start_(j); k < h_start_(j + 1); ++k) {
      const int i = h_rows_(k);
      value += (i == j ? 0.5 : 1.0) * h_values_(k) * x(i) * x(j);
    }
  }
  return value;
}

}  // namespace hitask
