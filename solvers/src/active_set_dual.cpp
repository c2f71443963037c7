#include "active_set_dual.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "active_set_farkas.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask::detail {

namespace {
// Every tolerance of the iteration is a field of ActiveSetSettings (active_set_settings.hpp, with
// its reason), copied into tuning_ by configure().

double sign_of(Side s) {
  return static_cast<double>(static_cast<int>(s));
}

ActiveSide to_active_side(Side s) {
  switch (s) {
    case Side::lower:
      return ActiveSide::lower;
    case Side::upper:
      return ActiveSide::upper;
    case Side::equality:
      return ActiveSide::equality;
  }
  return ActiveSide::inactive;
}

// The side a warm-start entry asks for, if it is valid for the current bounds.
bool side_from_guess(ActiveSide guess, int k, const DualBounds& b, Side& side) {
  if (guess == ActiveSide::inactive)
    return false;
  if (b.equality[k] != 0) {
    side = Side::equality;
    return true;
  }
  if (guess == ActiveSide::upper && b.hi[k] < kInfinity) {
    side = Side::upper;
    return true;
  }
  if (guess == ActiveSide::lower && b.lo[k] > -kInfinity) {
    side = Side::lower;
    return true;
  }
  return false;
}

ActiveSide guess_of(const ActiveSet& warm, int rows, int k) {
  return k < rows ? warm.row(k) : warm.bound(k - rows);
}
}  // namespace

void DualActiveSet::reserve(QpDims capacity) {
  const int n = capacity.variables;
  const int total = capacity.rows + capacity.variables;
  ldl_.reserve(n);
  index_.assign(static_cast<std::size_t>(n), -1);
  side_.assign(static_cast<std::size_t>(n), Side::equality);
  position_.assign(static_cast<std::size_t>(total), -1);
  y_.setZero(n);
  y_target_.setZero(n);
  cross_.setZero(n);
  ray_.setZero(capacity.rows);
  offset_.setZero(n);
  u_.setZero(n);
  du_.setZero(n);
  values_.setZero(total);
  saved_values_.setZero(total);
  step_values_.setZero(total);
  skipped_.assign(static_cast<std::size_t>(total), 0);
  entries_.assign(static_cast<std::size_t>(total), 0);
  entered_.assign(static_cast<std::size_t>(total), -1);
  entered_count_ = 0;
  pending_.assign(static_cast<std::size_t>(total), -1);
  pending_side_.assign(static_cast<std::size_t>(total), Side::equality);
  load_order_.assign(static_cast<std::size_t>(total), 0);
  reach_.assign(static_cast<std::size_t>(n), -1);
}

void DualActiveSet::configure(const ActiveSetSettings& settings) {
  tuning_ = settings;
}

void DualActiveSet::clear() {
  for (int p = 0; p < ldl_.size(); ++p)
    position_[index_[p]] = -1;
  ldl_.clear();
}

bool DualActiveSet::matches(const ActiveSet& warm, int rows, const DualBounds& b) const {
  const int total = rows + warm.dims().variables;
  int count = 0;
  for (int k = 0; k < total; ++k) {
    const ActiveSide guess = guess_of(warm, rows, k);
    const int p = position_[k];
    if (p < 0) {
      if (guess != ActiveSide::inactive)
        return false;
      continue;
    }
    Side side;
    if (!side_from_guess(guess, k, b, side) || side != side_[p])
      return false;
    ++count;
  }
  return count == ldl_.size();
}

void DualActiveSet::load(const ActiveSet& warm, const LeastDistanceForm& form,
                         const DualBounds& b) {
  clear();
  if (form.keeps_supports()) {
    load_in_column_order(warm, form, b);
    return;
  }
  const int rows = form.rows();
  const int n = form.variables();
  // Equalities first: they never leave, so a dependent inequality should give way to them.
  // One scan of the warm start appends the equalities and keeps the inequalities for after.
  int inequalities = 0;
  for (int k = 0; k < rows + n; ++k) {
    Side side;
    if (!side_from_guess(guess_of(warm, rows, k), k, b, side))
      continue;
    if (side != Side::equality) {
      pending_[static_cast<std::size_t>(inequalities)] = k;
      pending_side_[static_cast<std::size_t>(inequalities)] = side;
      ++inequalities;
    } else if (ldl_.size() < n) {
      append(form, k, side, 0.0, b, tuning_.dependence_tolerance);
    }
  }
  for (int q = 0; q < inequalities && ldl_.size() < n; ++q) {
    append(form, pending_[static_cast<std::size_t>(q)], pending_side_[static_cast<std::size_t>(q)],
           0.0, b, tuning_.dependence_tolerance);
  }
  offsets_fresh_ = true;  // append() took them from this x_unc
}

void DualActiveSet::load_in_column_order(const ActiveSet& warm, const LeastDistanceForm& form,
                                         const DualBounds& b) {
  const int rows = form.rows();
  const int n = form.variables();
  // Keys (inequality, first column, index, side), sorted: equalities still come first, and members
  // touching the same columns (one arm's rows) sit together, so that the Gram matrix's factor
  // keeps a narrow profile.
  int count = 0;
  for (int k = 0; k < rows + n; ++k) {
    Side side;
    if (!side_from_guess(guess_of(warm, rows, k), k, b, side))
      continue;
    const std::uint64_t inequality = side != Side::equality ? 1 : 0;
    const auto column = static_cast<std::uint64_t>(form.first_column(k));
    load_order_[static_cast<std::size_t>(count++)] =
        (column << 33) | (inequality << 32) | (static_cast<std::uint64_t>(k) << 2) |
        static_cast<std::uint64_t>(static_cast<int>(side) + 1);
  }
  std::sort(load_order_.begin(), load_order_.begin() + count);
  // reach_[p]: the last column any of members 0..p may share with another constraint
  // (last_linked_column). Members up to a reach before k's first column share no column with
  // k: their products with it are zero and not formed.
  for (int q = 0; q < count && ldl_.size() < n; ++q) {
    const std::uint64_t key = load_order_[static_cast<std::size_t>(q)];
    const int k = static_cast<int>((key & 0xffffffffu) >> 2);
    const auto side = static_cast<Side>(static_cast<int>(key & 3u) - 1);
    const int size = ldl_.size();
    const int orthogonal = static_cast<int>(
        std::lower_bound(reach_.begin(), reach_.begin() + size, form.first_column(k)) -
        reach_.begin());
    if (append(form, k, side, 0.0, b, tuning_.dependence_tolerance, orthogonal)) {
      const int reach = std::max(size > 0 ? reach_[static_cast<std::size_t>(size) - 1] : -1,
                                 form.last_linked_column(k, b.lo + rows, b.hi + rows));
      reach_[static_cast<std::size_t>(size)] = reach;
    }
  }
  offsets_fresh_ = true;
}

bool DualActiveSet::append(const LeastDistanceForm& form, int k, Side side, double y,
                           const DualBounds& b, double tolerance, int orthogonal) {
  const int size = ldl_.size();
  if (size >= form.variables())
    return false;
  double self = 0.0;
  for (int p = 0; p < orthogonal; ++p)
    cross_[p] = 0.0;
  form.gram_row(k, index_.data() + orthogonal, size - orthogonal, cross_.data() + orthogonal,
                &self);
  if (!ldl_.append(cross_.data(), self, tolerance, form.keeps_supports()))
    return false;
  index_[size] = k;
  side_[size] = side;
  y_[size] = y;
  offset_[size] = form.unconstrained_offset(k, b.x_unc);
  position_[k] = size;
  return true;
}

void DualActiveSet::remove(int position) {
  const int size = ldl_.size();
  ldl_.remove(position);
  position_[index_[position]] = -1;
  for (int p = position + 1; p < size; ++p) {
    index_[p - 1] = index_[p];
    side_[p - 1] = side_[p];
    y_[p - 1] = y_[p];
    offset_[p - 1] = offset_[p];
    position_[index_[p - 1]] = p - 1;
  }
}

double DualActiveSet::target(int p, const DualBounds& b) const {
  return bound_of(p, b) - offset_[p];
}

void DualActiveSet::solve_multipliers(const DualBounds& b) {
  // M_W u = t with u = -M_W' y  =>  (M_W M_W') y = -t.
  const int size = ldl_.size();
  for (int p = 0; p < size; ++p)
    y_target_[p] = -target(p, b);
  solve_gram(y_target_.data());
}

void DualActiveSet::update_primal(const LeastDistanceForm& form, const DualBounds& b) {
  form.set_to_minus_sum(index_.data(), y_.data(), ldl_.size(), u_.data());  // u = -M_W' y
  form.primal_values(u_.data(), b.x_unc, values_.data());
}

double DualActiveSet::bound_of(int p, const DualBounds& b) const {
  const int k = index_[p];
  return side_[p] == Side::upper ? b.hi[k] : b.lo[k];
}

void DualActiveSet::snap_bound_members(const LeastDistanceForm& form, const DualBounds& b) {
  // u = -M_W' y sums terms as large as the multipliers: with |y| ~ 1e5 in u-space (bounds
  // against a wrench row) x carries ~1e-9 of rounding that C (~1e3) turns into ~1e-6 in a row.
  // The solver returns the bound members exactly at their bounds, so the row values are taken
  // at that point: shifted by C(:, j) times each member's change.
  const int m = form.rows();
  for (int p = 0; p < ldl_.size(); ++p) {
    const int k = index_[p];
    if (k < m)
      continue;
    const double bound = bound_of(p, b);
    if (values_[k] != bound) {
      form.shift_variable(k - m, bound - values_[k], values_.data());
      values_[k] = bound;
    }
  }
}

double DualActiveSet::member_residuals(const DualBounds& b) {
  double off = 0.0;
  for (int p = 0; p < ldl_.size(); ++p) {
    const double r = bound_of(p, b) - values_[index_[p]];
    cross_[p] = -r;
    off = std::max(off, std::abs(r));
  }
  return off;
}

double DualActiveSet::infeasibility(int total, const DualBounds& b) const {
  double worst = 0.0;
  for (int k = 0; k < total; ++k) {
    const double v = values_[k];
    const int p = position_[k];
    const double violation =
        p >= 0 ? std::abs(bound_of(p, b) - v) : std::max(v - b.hi[k], b.lo[k] - v);
    if (!(violation <= worst))
      worst = violation;  // a NaN sticks: the step that made it is undone
  }
  return worst;
}

bool DualActiveSet::refine(const LeastDistanceForm& form, const DualBounds& b,
                           const DualSettings& settings) {
  // Optimal in exact arithmetic. A nearly dependent working set (frozen rows of the levels
  // above plus active bounds) or a badly scaled one (Gram matrix conditioned ~1e8: bounds
  // against a wrench row with a slack) leaves its members off their bounds by more than the
  // tolerance: refine y with the residual of M_W u = t, G dy = -(t - M_W u). The residual is
  // taken at the snapped point (exact for bound members), and the step moves the values by
  // R^-1 (-M_W' dy) instead of forming u again from y, which would bring back the rounding of
  // the large multipliers that the step is meant to remove.
  snap_bound_members(form, b);
  const int size = ldl_.size();
  const double off = member_residuals(b);
  if (off <= tuning_.refine_fraction * settings.primal_tolerance ||
      refinements_ >= tuning_.max_refinements)
    return false;
  ++refinements_;
  solve_gram(cross_.data());  // dy
  double largest = 0.0;
  for (int p = 0; p < size; ++p)
    largest = std::max(largest, std::abs(y_[p] + cross_[p]));
  for (int p = 0; p < size; ++p) {
    if (sign_of(side_[p]) * (y_[p] + cross_[p]) < -tuning_.sign_tolerance * largest)
      return false;  // y and the values are those before the step
  }
  const int total = form.constraints();
  const double before = infeasibility(total, b);
  for (int p = 0; p < size; ++p) {
    y_target_[p] = y_[p];  // kept to undo the step
    y_[p] += cross_[p];
  }
  form.set_to_minus_sum(index_.data(), cross_.data(), size, du_.data());  // du = -M_W' dy
  saved_values_.head(total) = values_.head(total);
  form.primal_step(du_.data(), step_values_.data());
  values_.head(total) += step_values_.head(total);
  snap_bound_members(form, b);
  // The step must reduce the worst violation over all constraints, not only the members':
  // with G too ill-conditioned for refinement it amplifies the error (and flips signs), and
  // in a nearly dependent working set the exact vertex can violate a left-out candidate.
  if (!(infeasibility(total, b) < before)) {
    for (int p = 0; p < size; ++p)
      y_[p] = y_target_[p];
    values_.head(total) = saved_values_.head(total);
    return false;
  }
  return true;
}

inline void DualActiveSet::begin_run(const LeastDistanceForm& form, const DualBounds& b) {
  bland_ = false;
  refinements_ = 0;
  for (int e = 0; e < entered_count_; ++e) {
    const auto k = static_cast<std::size_t>(entered_[static_cast<std::size_t>(e)]);
    entries_[k] = 0;
    skipped_[k] = 0;
  }
  entered_count_ = 0;
  // The bounds and x_unc are new: start from y = 0 with fresh shifts (those of a working set
  // just loaded are).
  for (int p = 0; p < ldl_.size(); ++p) {
    y_[p] = 0.0;
    if (!offsets_fresh_)
      offset_[p] = form.unconstrained_offset(index_[p], b.x_unc);
  }
  offsets_fresh_ = false;
}

inline bool DualActiveSet::drop_wrong_sign_members(const DualBounds& b,
                                                   const DualSettings& settings, int& iterations) {
  // A warm start may hold constraints whose multipliers have the wrong sign. With y = 0 every
  // subset is dual feasible, so they can all go at once.
  for (;;) {
    solve_multipliers(b);
    const double largest = largest_target();
    bool removed = false;
    for (int p = ldl_.size() - 1; p >= 0; --p) {
      if (side_[p] == Side::equality)
        continue;
      if (sign_of(side_[p]) * y_target_[p] < -tuning_.sign_tolerance * largest) {
        if (iterations >= settings.max_iterations)
          return false;
        remove(p);
        ++iterations;
        removed = true;
      }
    }
    if (!removed)
      break;
  }
  for (int p = 0; p < ldl_.size(); ++p)
    y_[p] = y_target_[p];
  return true;
}

inline double DualActiveSet::largest_target() const {
  double largest = 0.0;
  for (int p = 0; p < ldl_.size(); ++p)
    largest = std::max(largest, std::abs(y_target_[p]));
  return largest;
}

inline DualActiveSet::Candidate DualActiveSet::most_violated(const LeastDistanceForm& form,
                                                             const DualBounds& b,
                                                             const DualSettings& settings) const {
  const int total = form.constraints();
  const double* v = values_.data();
  Candidate add{-1, Side::upper};
  double worst = settings.primal_tolerance;
  for (int k = 0; k < total; ++k) {
    if (position_[k] >= 0 || skipped_[static_cast<std::size_t>(k)] != 0)
      continue;
    const double above = v[k] - b.hi[k];
    const double below = b.lo[k] - v[k];
    const double violation = std::max(above, below);
    if (violation > worst) {
      worst = violation;
      add.k = k;
      add.bound = above > below ? Side::upper : Side::lower;
      if (bland_)
        break;  // Bland's rule: the first violated constraint
    }
  }
  return add;
}

inline bool DualActiveSet::entered_too_often(int k) {
  // Only a constraint that entered can be skipped: the list of those that entered covers both.
  if (entries_[static_cast<std::size_t>(k)] == 0)
    entered_[static_cast<std::size_t>(entered_count_++)] = k;
  if (++entries_[static_cast<std::size_t>(k)] > tuning_.max_entries) {
    // Rounding cycles it in and out (ActiveSetSettings::max_entries): left out; the residuals
    // judge.
    skipped_[static_cast<std::size_t>(k)] = 1;
    return true;
  }
  return false;
}

inline DualActiveSet::Addition DualActiveSet::add_constraint(const LeastDistanceForm& form,
                                                             const DualBounds& b,
                                                             const DualSettings& settings,
                                                             Candidate add, int& iterations) {
  const Side side = b.equality[add.k] != 0 ? Side::equality : add.bound;
  const double sigma = sign_of(add.bound);
  // If the candidate is a combination of the working set, move the multipliers along the
  // direction that keeps u fixed and raises the dual objective until one of them reaches zero;
  // that constraint leaves and the candidate can enter. No such constraint means the dual is
  // unbounded: the problem is infeasible.
  double y_new = 0.0;
  while (!append(form, add.k, side, y_new, b, tuning_.dependence_tolerance)) {
    const Block block = block_on_dual_ray(form, add.k, sigma);
    if (block.p < 0) {
      // Infeasible, unless the candidate was only nearly dependent, in which case it enters
      // with its small pivot.
      if (append(form, add.k, side, y_new, b, tuning_.last_resort_tolerance))
        break;
      if (certifies_infeasibility(form, b, settings, add))
        return Addition::infeasible;
      skipped_[static_cast<std::size_t>(add.k)] = 1;
      return Addition::left_out;
    }
    if (iterations >= settings.max_iterations)
      return Addition::iteration_limit;
    for (int p = 0; p < ldl_.size(); ++p)
      y_[p] -= block.step * sigma * cross_[p];
    y_new += block.step * sigma;
    remove_blocking(block, iterations);
  }
  if (iterations >= settings.max_iterations)
    return Addition::iteration_limit;
  ++iterations;
  return Addition::entered;
}

inline DualActiveSet::Block DualActiveSet::block_on_dual_ray(const LeastDistanceForm& form, int add,
                                                             double sigma) {
  const int size = ldl_.size();
  form.gram_row(add, index_.data(), size, cross_.data());
  solve_gram(cross_.data());  // m_add = M_W' alpha, alpha in cross_
  double alpha_max = 0.0;
  for (int p = 0; p < size; ++p)
    alpha_max = std::max(alpha_max, std::abs(cross_[p]));
  Block block{-1, kInfinity};
  for (int p = 0; p < size; ++p) {
    if (side_[p] == Side::equality)
      continue;
    // Coefficients at rounding level are zero: m_add does not depend on that constraint.
    if (std::abs(cross_[p]) <= tuning_.sign_tolerance * alpha_max)
      continue;
    const double dy = -sigma * cross_[p];
    if (sign_of(side_[p]) * dy >= 0.0)
      continue;
    const double t = std::max(0.0, -y_[p] / dy);
    // t overflows to infinity for a tiny dy: no block then (nor a tie with the initial step).
    if (t < block.step ||
        (bland_ && t == block.step && block.p >= 0 && index_[p] < index_[block.p])) {
      block.step = t;
      block.p = p;
    }
  }
  return block;
}

bool DualActiveSet::certifies_infeasibility(const LeastDistanceForm& form, const DualBounds& b,
                                            const DualSettings& settings, Candidate add) {
  // The ray proves infeasibility only if the candidate is violated at the exact solution of
  // M_W u = t, not at the computed u: since m_add = M_W' alpha, removing the members' residuals
  // r_p = bound_p - m_p u moves it by sum_p alpha_p r_p. In a nearly dependent working set
  // (frozen rows of the levels above; Fig. 5, rho = 0: |alpha| ~ 3e5) members off by 1e-8 show
  // a violation of 2e-3 that the exact vertex does not have. A certified violation below
  // unresolvable_factor tolerances is rounding too: the candidate is left out for this run and
  // the residual check judges the result.
  const int size = ldl_.size();
  form.gram_row(add.k, index_.data(), size, cross_.data());  // append() overwrote alpha
  solve_gram(cross_.data());
  double shift = 0.0;
  double magnitude = std::abs(values_[add.k]);  // of the terms summed, for their rounding
  double weights = 1.0;                         // 1 + sum |alpha_p|
  for (int p = 0; p < size; ++p) {
    const double term = cross_[p] * (bound_of(p, b) - values_[index_[p]]);
    shift += term;
    magnitude += std::abs(term);
    weights += std::abs(cross_[p]);
  }
  // Each value is itself a rounded sum: a scaled row C(i, :) x (|C(i, :)| <= 1) is off by up to
  // a rounding of sqrt(n) |x|_inf, whatever the cancellation that made it small.
  const int m = form.rows();
  const int n = form.variables();
  double x_size = 0.0;
  for (int j = 0; j < n; ++j)
    x_size = std::max(x_size, std::abs(values_[m + j]));
  magnitude += weights * std::sqrt(static_cast<double>(n)) * x_size;
  const double exact = values_[add.k] + shift;
  const double certified = add.bound == Side::upper ? exact - b.hi[add.k] : b.lo[add.k] - exact;
  // A certificate must also exceed the rounding of its own sum: with huge entries the members'
  // error can dwarf the "exact" violation.
  const double noise =
      tuning_.certificate_rounding * std::numeric_limits<double>::epsilon() * magnitude;
  if (!(certified > std::max(tuning_.unresolvable_factor * settings.primal_tolerance, noise)))
    return false;
  if (b.given == nullptr)
    return true;
  // The test above is a rounding estimate; this one is a proof (active_set_farkas.hpp). The ray
  // reads s_add a_add = sum_p alpha_p s_p a_p, with a_k row k of C scaled by s_k (bounds need
  // no weight).
  ray_.head(m).setZero();
  if (add.k < m)
    ray_[add.k] = form.row_scale(add.k);
  for (int p = 0; p < size; ++p) {
    const int k = index_[p];
    if (k < m)
      ray_[k] = -cross_[p] * form.row_scale(k);
  }
  return check_farkas(*b.given, ray_.data()) != FarkasResult::not_proven;
}

inline bool DualActiveSet::step_to_working_set_optimum(const DualBounds& b,
                                                       const DualSettings& settings,
                                                       int& iterations) {
  for (;;) {
    solve_multipliers(b);
    const Block block = first_sign_change();
    if (block.p < 0) {
      for (int p = 0; p < ldl_.size(); ++p)
        y_[p] = y_target_[p];
      return true;
    }
    if (iterations >= settings.max_iterations)
      return false;
    for (int p = 0; p < ldl_.size(); ++p)
      y_[p] += block.step * (y_target_[p] - y_[p]);
    remove_blocking(block, iterations);
  }
}

inline DualActiveSet::Block DualActiveSet::first_sign_change() const {
  const double largest = largest_target();
  Block block{-1, 1.0};
  for (int p = 0; p < ldl_.size(); ++p) {
    if (side_[p] == Side::equality)
      continue;
    const double s = sign_of(side_[p]);
    if (s * y_target_[p] >= -tuning_.sign_tolerance * largest)
      continue;
    const double t = std::max(0.0, y_[p] / (y_[p] - y_target_[p]));
    if (block.p < 0 || t < block.step ||
        (bland_ && t == block.step && index_[p] < index_[block.p])) {
      block.step = t;
      block.p = p;
    }
  }
  return block;
}

inline void DualActiveSet::remove_blocking(Block block, int& iterations) {
  remove(block.p);
  ++iterations;
  // A degenerate step changes the working set but not the dual objective: switch to Bland's
  // rule for the rest of the run (docs/solvers.md, "Anti-cycling").
  if (block.step <= tuning_.degenerate_step)
    bland_ = tuning_.anti_cycling;
}

// The steps above are inline: run() compiles to one loop, as if written out.
DualOutcome DualActiveSet::run(const LeastDistanceForm& form, const DualBounds& b,
                               const DualSettings& settings, int& iterations) {
  begin_run(form, b);
  if (!drop_wrong_sign_members(b, settings, iterations))
    return DualOutcome::iteration_limit;
  update_primal(form, b);
  for (;;) {
    // y is optimal for the working set and the values are at its point.
    const Candidate add = most_violated(form, b, settings);
    if (add.k < 0) {
      if (!refine(form, b, settings))
        return DualOutcome::optimal;
      continue;  // refine() moved the values with the multipliers
    }
    if (entered_too_often(add.k))
      continue;  // y and the values are unchanged
    switch (add_constraint(form, b, settings, add, iterations)) {
      case Addition::infeasible:
        return DualOutcome::infeasible;
      case Addition::iteration_limit:
        return DualOutcome::iteration_limit;
      case Addition::entered:
      case Addition::left_out:  // the ray steps before it was left out still moved y
        break;
    }
    if (!step_to_working_set_optimum(b, settings, iterations))
      return DualOutcome::iteration_limit;
    update_primal(form, b);
  }
}

void DualActiveSet::export_to(ActiveSet& out, int rows) const {
  out.clear();
  for (int p = 0; p < ldl_.size(); ++p) {
    const int k = index_[p];
    if (k < rows) {
      out.set_row(k, to_active_side(side_[p]));
    } else {
      out.set_bound(k - rows, to_active_side(side_[p]));
    }
  }
}

}  // namespace hitask::detail
