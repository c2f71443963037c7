// Compiled when HITASK_WITH_SUITESPARSE is OFF: the name exists, the backend does not.
#include "backend_factories.hpp"
#include "hitask/core/error.hpp"
#include "hitask/solvers/sparse_ldl_ip_solver.hpp"

namespace hitask {

namespace {
[[noreturn]] void not_available() {
  throw NotAvailable(
      "the sparse_ldl_ip backend is not compiled in; reconfigure with "
      "-DHITASK_WITH_SUITESPARSE=ON");
}
}  // namespace

struct SparseLdlIpSolver::Impl {
  SparseLdlIpSettings settings;
  SparseLdlIpStatistics statistics;
};

SparseLdlIpSolver::SparseLdlIpSolver(const SparseLdlIpSettings&) {
  not_available();
}
SparseLdlIpSolver::~SparseLdlIpSolver() = default;
void SparseLdlIpSolver::setup(QpDims, const QpOptions&) {
  not_available();
}
QpStatus SparseLdlIpSolver::solve(const QpProblem&, QpSolution& solution,
                                  const ActiveSet*) noexcept {
  solution.status = QpStatus::numerical_error;
  return solution.status;
}
QpDims SparseLdlIpSolver::capacity() const noexcept {
  return QpDims{};
}
std::unique_ptr<QpBackend> SparseLdlIpSolver::fresh_instance() const {
  not_available();
}
const SparseLdlIpSettings& SparseLdlIpSolver::settings() const noexcept {
  return impl_->settings;
}
const SparseLdlIpStatistics& SparseLdlIpSolver::statistics() const noexcept {
  return impl_->statistics;
}
bool SparseLdlIpSolver::available() noexcept {
  return false;
}

namespace detail {

const bool kSparseLdlIpAvailable = false;

std::unique_ptr<QpBackend> make_sparse_ldl_ip_backend() {
  not_available();
}

}  // namespace detail
}  // namespace hitask
