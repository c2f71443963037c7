#include "hitask/solvers/registry.hpp"

#include <array>
#include <string>

#include "backend_factories.hpp"
#include "hitask/core/error.hpp"

namespace hitask {

namespace {

const std::array<BackendInfo, 5>& table() {
  static const std::array<BackendInfo, 5> entries{{
      {"active_set", "in-house dual active-set solver (default, real-time)", "", true},
      {"ipopt", "Ipopt interior point through its TNLP interface (MUMPS)", "HITASK_WITH_IPOPT",
       detail::kIpoptAvailable},
      {"nlopt_slsqp", "NLopt LD_SLSQP sequential quadratic programming", "HITASK_WITH_NLOPT",
       detail::kNloptAvailable},
      {"nlopt_auglag", "NLopt AUGLAG augmented Lagrangian with LD_LBFGS inside",
       "HITASK_WITH_NLOPT", detail::kNloptAvailable},
      {"sparse_ldl_ip", "interior point on the sparse KKT system, SuiteSparse LDL + AMD",
       "HITASK_WITH_SUITESPARSE", detail::kSparseLdlIpAvailable},
  }};
  return entries;
}

std::string known_names() {
  std::string names;
  for (const BackendInfo& info : table()) {
    if (!names.empty())
      names += ", ";
    names += info.name;
  }
  return names;
}

}  // namespace

std::span<const BackendInfo> backends() {
  return table();
}

std::unique_ptr<QpBackend> make_backend(std::string_view name) {
  for (const BackendInfo& info : table()) {
    if (info.name != name)
      continue;
    if (!info.available) {
      throw NotAvailable("QP backend '" + std::string(name) +
                         "' is not compiled into this build; reconfigure with -D" +
                         std::string(info.cmake_option) + "=ON");
    }
    if (name == "active_set")
      return detail::make_active_set_backend();
    if (name == "ipopt")
      return detail::make_ipopt_backend();
    if (name == "sparse_ldl_ip")
      return detail::make_sparse_ldl_ip_backend();
    if (name == "nlopt_slsqp")
      return detail::make_nlopt_backend(detail::NloptAlgorithm::slsqp);
    return detail::make_nlopt_backend(detail::NloptAlgorithm::auglag_lbfgs);
  }
  throw InvalidArgument("unknown QP backend '" + std::string(name) +
                        "'; known backends: " + known_names());
}

}  // namespace hitask
