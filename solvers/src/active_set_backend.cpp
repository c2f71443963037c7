// Registry entry of the in-house solver.
#include "backend_factories.hpp"
#include "hitask/solvers/active_set_solver.hpp"

namespace hitask::detail {

std::unique_ptr<QpBackend> make_active_set_backend() {
  return std::make_unique<ActiveSetSolver>();
}

}  // namespace hitask::detail
