// Placeholder until the in-house solver lands: the registry needs a factory to link.
#include "backend_factories.hpp"
#include "hitask/core/error.hpp"

namespace hitask::detail {

std::unique_ptr<QpBackend> make_active_set_backend() {
  throw NotAvailable("the active_set backend is being written");
}

}  // namespace hitask::detail
