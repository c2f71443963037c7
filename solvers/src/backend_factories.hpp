// Factories behind the registry. Each optional backend has a real implementation and a stub
// (compiled when its CMake option is off) that is never called: the registry checks
// availability first.
#pragma once

#include <memory>

#include "hitask/core/qp_backend.hpp"

namespace hitask::detail {

std::unique_ptr<QpBackend> make_active_set_backend();

extern const bool kIpoptAvailable;
std::unique_ptr<QpBackend> make_ipopt_backend();

extern const bool kNloptAvailable;
enum class NloptAlgorithm { slsqp, auglag_lbfgs };
std::unique_ptr<QpBackend> make_nlopt_backend(NloptAlgorithm algorithm);

extern const bool kSparseLdlIpAvailable;
std::unique_ptr<QpBackend> make_sparse_ldl_ip_backend();

}  // namespace hitask::detail
