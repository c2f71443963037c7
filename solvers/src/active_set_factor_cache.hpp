// Which factors of the last solve the next one keeps. The Cholesky factor of H and M = C R^-1
// live in the least-distance form; a new problem is compared with their copies entry by entry
// rather than trusted by any flag. In a control loop only g and the bounds change between most
// solves, and an unchanged H keeps its factor (and its validation) even when C changes.
#pragma once

#include <algorithm>
#include <cmath>

#include "active_set_dual.hpp"
#include "active_set_least_distance.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/solvers/active_set_settings.hpp"

namespace hitask::detail {

class FactorCache {
 public:
  /// What a problem shares with the factored one.
  struct Match {
    bool same_hessian = false;
    bool same_matrices = false;  // H and C
  };

  void setup(QpDims capacity, const ActiveSetSettings& settings, bool validate_problem);

  /// Compares p with the factored copies. `copy_matches`: an equal copy of p's H is held
  /// elsewhere (by the slack elimination) at `copy_version`; if the factored H is that copy, the
  /// one comparison already made answers for both.
  Match match(const QpProblem& p, bool copy_matches, int copy_version) const;
  /// Brings the form up to p: factors H afresh (which empties the working set) unless it is the
  /// same, else takes a changed C. `version`: the copy version of p's H (see match()), or -1.
  /// False if even H + eps I cannot be factored (H indefinite).
  bool update(const QpProblem& p, Match match, int version, DualActiveSet& dual);
  /// Forgets the factors: the next problem is factored afresh.
  void forget() { valid_ = false; }

  const LeastDistanceForm& form() const { return form_; }
  LeastDistanceForm& form() { return form_; }
  /// H was only positive semi-definite: H + eps I is factored.
  bool semidefinite() const { return semidefinite_; }
  /// The factored H and C passed validation when they were taken.
  bool validated() const { return validated_; }

 private:
  // Factors H, adding the proximal weight if H is only semi-definite.
  bool refactor(const QpProblem& p, DualActiveSet& dual);

  LeastDistanceForm form_;
  double semidefinite_pivot_ = 0.0;
  double proximal_weight_ = 0.0;
  bool validate_problem_ = true;
  bool valid_ = false;
  bool validated_ = false;
  bool semidefinite_ = false;
  int version_ = -1;  // the copy version of the factored H, or -1
};

// Defined here so that the solve path compiles to one piece with the solver's steps.
inline void FactorCache::setup(QpDims capacity, const ActiveSetSettings& settings,
                               bool validate_problem) {
  form_.reserve(capacity, settings.sparse_rows_from);
  semidefinite_pivot_ = settings.semidefinite_pivot;
  proximal_weight_ = settings.proximal_weight;
  validate_problem_ = validate_problem;
  valid_ = false;
}

inline FactorCache::Match FactorCache::match(const QpProblem& p, bool copy_matches,
                                             int copy_version) const {
  Match m;
  m.same_hessian = valid_ && ((copy_matches && version_ == copy_version) || form_.same_hessian(p));
  m.same_matrices = m.same_hessian && form_.same_constraints(p);
  return m;
}

inline bool FactorCache::update(const QpProblem& p, Match match, int version, DualActiveSet& dual) {
  if (!match.same_hessian) {
    version_ = version;
    return refactor(p, dual);
  }
  if (!match.same_matrices) {
    dual.clear();  // the working set's factor belongs to the old C
    form_.set_constraints(p);
  }
  return true;
}

inline bool FactorCache::refactor(const QpProblem& p, DualActiveSet& dual) {
  const int n = p.variables();
  dual.clear();
  double diag_max = 0.0;
  for (int j = 0; j < n; ++j)
    diag_max = std::max(diag_max, std::abs(p.H()(j, j)));
  const double floor = semidefinite_pivot_ * (1.0 + diag_max);
  semidefinite_ = !form_.factor(p, 0.0, floor);
  // H + eps I has pivots of at least about eps if H is semi-definite.
  valid_ = !semidefinite_ || form_.refactor(proximal_weight_, 1e-3 * proximal_weight_);
  validated_ = validate_problem_;
  return valid_;
}

}  // namespace hitask::detail
