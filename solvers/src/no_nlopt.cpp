// Compiled when HITASK_WITH_NLOPT is OFF: the names exist, the backends do not.
#include "backend_factories.hpp"
#include "hitask/core/error.hpp"

namespace hitask::detail {

const bool kNloptAvailable = false;

std::unique_ptr<QpBackend> make_nlopt_backend(NloptAlgorithm) {
  throw NotAvailable(
      "the NLopt backends are not compiled in; reconfigure with -DHITASK_WITH_NLOPT=ON");
}

}  // namespace hitask::detail
