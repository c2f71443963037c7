// The problem's side of the sparse interior-point backend: its sparsity pattern (H with both
// triangles and the whole diagonal, and C, in compressed columns), whether a later problem has
// the same one, and its values on that pattern. A dense-form problem's pattern is read off its
// nonzeros, a sparse-form problem's taken as given (docs/backends.md, "Problem forms").
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <vector>

#include "sparse_ldl_ip_impl.hpp"

namespace hitask {

namespace {

using detail::SparsePattern;

std::size_t at(int k) {
  return static_cast<std::size_t>(k);
}

bool same(const std::vector<int>& stored, const int* given, int size) {
  return static_cast<int>(stored.size()) == size && std::equal(stored.begin(), stored.end(), given);
}

// True if every nonzero of the dense H (upper triangle) and C lies in the stored pattern, which
// then serves (explicit zeros are harmless to the factorization). No allocation.
bool dense_pattern_holds(const SparsePattern& pattern, const QpProblem& p) {
  const int n = p.variables();
  const auto H = p.H();
  const auto C = p.C();
  for (int j = 0; j < n; ++j) {
    int k = pattern.hp[at(j)];
    const int end = pattern.hp[at(j) + 1];
    for (int i = 0; i < j; ++i) {
      if (H(i, j) == 0.0)
        continue;
      while (k < end && pattern.hi[at(k)] < i)
        ++k;
      if (k == end || pattern.hi[at(k)] != i)
        return false;
    }
    k = pattern.cp[at(j)];
    const int cend = pattern.cp[at(j) + 1];
    for (int i = 0; i < p.rows(); ++i) {
      if (C(i, j) == 0.0)
        continue;
      while (k < cend && pattern.ci[at(k)] < i)
        ++k;
      if (k == cend || pattern.ci[at(k)] != i)
        return false;
    }
  }
  return true;
}

// True if the stored pattern was taken from a sparse problem with the same index arrays. O(nnz),
// no allocation.
bool sparse_pattern_holds(const SparsePattern& pattern, const QpProblem& p) {
  if (!pattern.from_sparse)
    return false;
  const int n = p.variables();
  const auto H = p.sparse_H();
  const auto C = p.sparse_C();
  return same(pattern.given_hp, H.outerIndexPtr(), n + 1) &&
         same(pattern.given_hi, H.innerIndexPtr(), H.outerIndexPtr()[n]) &&
         same(pattern.cp, C.outerIndexPtr(), n + 1) &&
         same(pattern.ci, C.innerIndexPtr(), C.outerIndexPtr()[n]);
}

// The pattern of the dense storage: H's nonzeros off the diagonal (taken from its upper
// triangle, mirrored), the whole diagonal, and C's nonzeros. Allocates.
void extract_dense_pattern(SparsePattern& pattern, const QpProblem& p) {
  const int n = p.variables();
  const int m = p.rows();
  const auto H = p.H();
  const auto C = p.C();
  // Upper-triangle nonzeros per column, then mirrored: column j holds rows i < j with
  // H(i, j) != 0, j itself, and rows i > j with H(j, i) != 0.
  std::vector<int> count(at(n), 1);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      if (H(i, j) != 0.0) {
        ++count[at(i)];
        ++count[at(j)];
      }
    }
  }
  pattern.hp.assign(at(n) + 1, 0);
  for (int j = 0; j < n; ++j)
    pattern.hp[at(j) + 1] = pattern.hp[at(j)] + count[at(j)];
  pattern.hi.assign(at(pattern.hp.back()), 0);
  std::vector<int> next(pattern.hp.begin(), pattern.hp.end() - 1);
  // Columns in order: for column j, rows i < j arrive from the upper triangle of column j and
  // rows i > j from the upper triangle of later columns, so each column comes out sorted when
  // entries are placed column by column with j's diagonal between them.
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      if (H(i, j) != 0.0)
        pattern.hi[at(next[at(j)]++)] = i;
    }
    pattern.hi[at(next[at(j)]++)] = j;
    for (int i = 0; i < j; ++i) {
      if (H(i, j) != 0.0)
        pattern.hi[at(next[at(i)]++)] = j;
    }
  }
  pattern.cp.assign(at(n) + 1, 0);
  pattern.ci.clear();
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      if (C(i, j) != 0.0)
        pattern.ci.push_back(i);
    }
    pattern.cp[at(j) + 1] = static_cast<int>(pattern.ci.size());
  }
  pattern.from_sparse = false;
  pattern.given_hp.clear();
  pattern.given_hi.clear();
  pattern.hsrc.clear();
}

// The pattern of a sparse problem: its H's upper triangle mirrored, with the diagonal entries it
// does not store added (value 0), and its C as given. The same placement as the dense one, so a
// sparse problem on the dense one's nonzeros gets the same pattern. Allocates.
void extract_sparse_pattern(SparsePattern& pattern, const QpProblem& p) {
  const int n = p.variables();
  const auto H = p.sparse_H();
  const auto C = p.sparse_C();
  const int* up = H.outerIndexPtr();
  const int* ui = H.innerIndexPtr();
  std::vector<int> count(at(n), 1);
  for (int j = 0; j < n; ++j) {
    for (int k = up[j]; k < up[j + 1]; ++k) {
      if (ui[k] != j) {
        ++count[at(ui[k])];
        ++count[at(j)];
      }
    }
  }
  pattern.hp.assign(at(n) + 1, 0);
  for (int j = 0; j < n; ++j)
    pattern.hp[at(j) + 1] = pattern.hp[at(j)] + count[at(j)];
  pattern.hi.assign(at(pattern.hp.back()), 0);
  pattern.hsrc.assign(pattern.hi.size(), -1);
  std::vector<int> next(pattern.hp.begin(), pattern.hp.end() - 1);
  const auto place = [&](int col, int row, int source) {
    const int slot = next[at(col)]++;
    pattern.hi[at(slot)] = row;
    pattern.hsrc[at(slot)] = source;
  };
  for (int j = 0; j < n; ++j) {
    int diagonal = -1;
    for (int k = up[j]; k < up[j + 1]; ++k) {
      if (ui[k] < j)
        place(j, ui[k], k);
      else
        diagonal = k;  // rows ascend to at most j: the diagonal is the column's last entry
    }
    place(j, j, diagonal);
    for (int k = up[j]; k < up[j + 1]; ++k) {
      if (ui[k] < j)
        place(ui[k], j, k);
    }
  }
  pattern.cp.assign(C.outerIndexPtr(), C.outerIndexPtr() + n + 1);
  pattern.ci.assign(C.innerIndexPtr(), C.innerIndexPtr() + C.outerIndexPtr()[n]);
  pattern.from_sparse = true;
  pattern.given_hp.assign(up, up + n + 1);
  pattern.given_hi.assign(ui, ui + up[n]);
}

}  // namespace

bool SparseLdlIpSolver::Impl::pattern_holds(const QpProblem& p) const {
  if (p.variables() != pattern.n || p.rows() != pattern.m)
    return false;
  return p.is_sparse() ? sparse_pattern_holds(pattern, p) : dense_pattern_holds(pattern, p);
}

void SparseLdlIpSolver::Impl::extract_pattern(const QpProblem& p) {
  if (p.is_sparse())
    extract_sparse_pattern(pattern, p);
  else
    extract_dense_pattern(pattern, p);
  pattern.n = p.variables();
  pattern.m = p.rows();
  hv.assign(pattern.hi.size(), 0.0);
  cv.assign(pattern.ci.size(), 0.0);
}

// Values of H and C on the stored pattern: a dense H's entries read from its upper triangle, a
// sparse problem's values through the sources of the pattern. No allocation.
void SparseLdlIpSolver::Impl::load_values(const QpProblem& p) {
  const int n = pattern.n;
  if (p.is_sparse()) {
    const double* h = p.sparse_H().valuePtr();
    for (std::size_t k = 0; k < hv.size(); ++k)
      hv[k] = pattern.hsrc[k] >= 0 ? h[at(pattern.hsrc[k])] : 0.0;
    const double* c = p.sparse_C().valuePtr();
    std::copy(c, c + cv.size(), cv.begin());
    return;
  }
  const auto H = p.H();
  const auto C = p.C();
  for (int j = 0; j < n; ++j) {
    for (int k = pattern.hp[at(j)]; k < pattern.hp[at(j) + 1]; ++k) {
      const int i = pattern.hi[at(k)];
      hv[at(k)] = i <= j ? H(i, j) : H(j, i);
    }
    for (int k = pattern.cp[at(j)]; k < pattern.cp[at(j) + 1]; ++k)
      cv[at(k)] = C(pattern.ci[at(k)], j);
  }
}

}  // namespace hitask
