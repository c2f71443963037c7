// The LDL' factor of the working set's Gram matrix G = M_W M_W', kept up to date by rank-one
// changes as constraints enter and leave the working set. Storage is sized once by reserve().
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hitask::detail {

class LdlWorkingSet {
 public:
  /// Allocates for at most `capacity` rows.
  void reserve(int capacity);
  void clear() {
    size_ = 0;
    profiled_ = false;
  }
  int size() const { return size_; }
  int capacity() const { return static_cast<int>(d_.size()); }

  /// Appends a row whose Gram entries with the rows already in the factor are cross[0..size())
  /// and with itself `self`. Returns false, leaving the factor unchanged, if the new row is
  /// numerically a combination of the others (its pivot is below relative_tolerance * self) or
  /// the factor is full. Allocates nothing (its scratch is sized by reserve()).
  /// `profile`: skip the zeros of cross and of L's rows (large sparse problems); off, the
  /// products run over whole rows, as the small QPs' arithmetic always has.
  bool append(const double* cross, double self, double relative_tolerance, bool profile);

  /// Deletes row and column `position`; the rows after it move up by one.
  void remove(int position);

  /// Solves G x = rhs in place (rhs has size() entries).
  void solve(double* rhs) const;
  /// The same within the rows' profiles: for a factor with profiled(), where it skips their
  /// zeros (solve() stays the loop of the small QPs).
  void solve_in_profile(double* rhs) const;
  /// True if some row's profile starts after column 0 (an append with `profile` skipped zeros).
  bool profiled() const { return profiled_; }

 private:
  // The forward substitution of append() into work_, returning the new pivot: over whole rows,
  // or within the rows' profiles (`start`: cross's first nonzero).
  double forward(const double* cross, double self);
  double forward_in_profile(const double* cross, double self, int& start);

  // Unit lower triangular, row-major so that forward substitution reads rows.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> l_;
  Eigen::VectorXd d_;
  Eigen::VectorXd inv_d_;   // 1 / d_: the updates and solves multiply
  Eigen::VectorXd work_;    // scratch of append() and remove(), capacity entries
  std::vector<int> first_;  // row i of L is zero before column first_[i] (its profile)
  bool profiled_ = false;   // some row's profile starts after column 0
  int size_ = 0;
};

}  // namespace hitask::detail
