#include "active_set_factor_cache.hpp"

#include <algorithm>
#include <cmath>

namespace hitask::detail {

void FactorCache::setup(QpDims capacity, const ActiveSetSettings& settings, bool validate_problem) {
  form_.reserve(capacity);
  semidefinite_pivot_ = settings.semidefinite_pivot;
  proximal_weight_ = settings.proximal_weight;
  validate_problem_ = validate_problem;
  valid_ = false;
}

FactorCache::Match FactorCache::match(const QpProblem& p, bool copy_matches,
                                      int copy_version) const {
  Match m;
  m.same_hessian = valid_ && ((copy_matches && version_ == copy_version) || form_.same_hessian(p));
  m.same_matrices = m.same_hessian && form_.same_constraints(p);
  return m;
}

bool FactorCache::update(const QpProblem& p, Match match, int version, DualActiveSet& dual) {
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

bool FactorCache::refactor(const QpProblem& p, DualActiveSet& dual) {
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
