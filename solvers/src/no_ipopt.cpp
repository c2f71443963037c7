// Compiled when HITASK_WITH_IPOPT is OFF: the name exists, the backend does not.
#include "backend_factories.hpp"
#include "hitask/core/error.hpp"

namespace hitask::detail {

const bool kIpoptAvailable = false;

std::unique_ptr<QpBackend> make_ipopt_backend() {
  throw NotAvailable(
      "the ipopt backend is not compiled in; reconfigure with -DHITASK_WITH_IPOPT=ON");
}

}  // namespace hitask::detail
