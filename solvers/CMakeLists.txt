# The QP backends and their registry. Optional backends: ON by default when their library is
# found; an explicit ON without the library is a configure error.

# --- in-house active-set solver (always built) ---
set(HITASK_SOLVER_SOURCES
  src/registry.cpp
  src/active_set_backend.cpp)

# --- Ipopt (HITASK_WITH_IPOPT) and NLopt (HITASK_WITH_NLOPT) ---
list(APPEND HITASK_SOLVER_SOURCES src/no_ipopt.cpp src/no_nlopt.cpp)

hitask_add_module(NAME solvers
  SOURCES ${HITASK_SOLVER_SOURCES}
  PUBLIC_DEPS hitask::core)
