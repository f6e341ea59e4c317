// The small-system KKT solver behind the MA27 calling convention (kkt_solver.hpp; docs/physics.md
// §10 "The small-system KKT solver").
#include "planner/kkt_solver.hpp"

#include <sanitizer/asan_interface.h>
#include <suitesparse/amd.h>
#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>

extern "C" {
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work, const int* lwork,
             int* info);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda, const int* ipiv,
             double* b, const int* ldb, int* info);
}

namespace symdock::kkt {

namespace {

// IW's header after MA27BD: the sizes and the offsets of the factor's arrays in IW and A.
enum Header { kN, kPivots, kRemainder, kLnz, kOffD, kOffL, kOffR, kOffS, kHeaderSize = 16 };

/// Zero-filled memory in 2 MiB-aligned mappings that the kernel may back with transparent huge pages
/// (MADV_HUGEPAGE): a first touch then faults once per 2 MiB where 4 KiB pages fault 512 times
/// (Table 1's triangle, 0.8 MB, is 200 of them). Growing maps afresh, which is zero again.
/// docs/benchmarks.md "Page faults: the small KKT solver's scratch on huge pages".
class ZeroedPages {
 public:
  static constexpr std::size_t kAlign = std::size_t{2} << 20;
  ZeroedPages() = default;
  ZeroedPages(const ZeroedPages&) = delete;
  ZeroedPages& operator=(const ZeroedPages&) = delete;
  ~ZeroedPages() { release(); }
  /// At least `bytes` of zeroes when it has to grow (the old contents are dropped); else unchanged.
  void reserve(std::size_t bytes) {
    if (bytes <= size_) return;
    release();
    const std::size_t size = (bytes + kAlign - 1) / kAlign * kAlign;
    void* map = mmap(nullptr, size + kAlign, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (map == MAP_FAILED) throw std::bad_alloc();
    auto* raw = static_cast<unsigned char*>(map);
    const std::size_t head = (kAlign - reinterpret_cast<std::uintptr_t>(raw) % kAlign) % kAlign;
    if (head > 0) munmap(raw, head);
    munmap(raw + head + size, kAlign - head);
    base_ = raw + head;
    size_ = size;
#ifdef MADV_HUGEPAGE
    madvise(base_, size_, MADV_HUGEPAGE);  // a hint: without it the pages are 4 KiB, and as zero
#endif
  }
  unsigned char* data() const { return base_; }
  std::size_t size() const { return size_; }

 private:
  void release() {
    if (base_ == nullptr) return;
    ASAN_UNPOISON_MEMORY_REGION(base_, size_);  // the address range may be mapped again
    munmap(base_, size_);
    base_ = nullptr;
    size_ = 0;
  }
  unsigned char* base_ = nullptr;
  std::size_t size_ = 0;
};

/// Per-thread scratch of a factorization. Between calls `m` and `structural` are all zero (every
/// position a factorization touches is listed in `touched` and cleared before it returns).
struct Scratch {
  int n = -1;
  ZeroedPages pages;                     // m, a gap, then structural
  std::size_t capacity = 0;              // positions in m and structural
  double* m = nullptr;                   // packed lower triangle, column by column
  unsigned char* structural = nullptr;   // the same positions: an entry of the pattern or its fill
  std::vector<std::size_t> col_start;
  std::vector<std::size_t> touched;
  std::vector<std::vector<int>> adj;     // neighbours, both ways (eliminated ones are skipped)
  std::vector<unsigned char> remaining, pending;
  std::vector<int> seq, kind, colptr, rowidx, nbr, nbr2, rows, eliminated, stack, rem, ipiv;
  std::vector<unsigned char> mark;
  std::vector<double> d, lx, w, w2, l, l2, r, work, scale;  // d: (diagonal, off-diagonal) per pivot
  std::vector<std::pair<int, int>> entries;  // the assembled matrix's positions (row >= col)
  std::vector<int> amd_p, amd_i;

  void prepare(int size) {
    if (size != n) {
      n = size;
      col_start.resize(static_cast<std::size_t>(n));
      std::size_t s = 0;
      for (int j = 0; j < n; ++j) {
        col_start[static_cast<std::size_t>(j)] = s;
        s += static_cast<std::size_t>(n - j);
      }
      if (capacity < s) {  // all zero before (the invariant) and after (fresh pages)
        // m, a gap, then structural. Under AddressSanitizer the gap and the mapping's rest are
        // poisoned, so an index past either array is reported as it would be past a vector's end
        // (a mapping kept for a larger triangle is unpoisoned first: the old gap is now m's).
        const std::size_t m_bytes = s * sizeof(double), gap = 64;
        pages.reserve(m_bytes + gap + s);
        m = reinterpret_cast<double*>(pages.data());
        structural = pages.data() + m_bytes + gap;
        capacity = s;
        ASAN_UNPOISON_MEMORY_REGION(pages.data(), pages.size());
        ASAN_POISON_MEMORY_REGION(pages.data() + m_bytes, gap);
        ASAN_POISON_MEMORY_REGION(structural + s, pages.size() - (m_bytes + gap + s));
      }
      if (adj.size() < static_cast<std::size_t>(n)) adj.resize(static_cast<std::size_t>(n));
    }
    for (int i = 0; i < n; ++i) adj[static_cast<std::size_t>(i)].clear();
    remaining.assign(static_cast<std::size_t>(n), 1);
    pending.assign(static_cast<std::size_t>(n), 0);
    seq.clear();
    kind.clear();
    mark.assign(static_cast<std::size_t>(n), 0);
    colptr.assign(1, 0);
    rowidx.clear();
    d.clear();
    lx.clear();
    rem.clear();
    entries.clear();
    scale.assign(static_cast<std::size_t>(n), 1.0);
  }
  std::size_t pos(int i, int j) const {
    if (i < j) std::swap(i, j);
    return col_start[static_cast<std::size_t>(j)] + static_cast<std::size_t>(i - j);
  }
  /// Marks (i, j) structural (the first time: listed for clearing, and neighbours when off the
  /// diagonal); returns its position.
  std::size_t touch(int i, int j) {
    const std::size_t p = pos(i, j);
    if (!structural[p]) {
      structural[p] = 1;
      touched.push_back(p);
      if (i != j) {
        adj[static_cast<std::size_t>(i)].push_back(j);
        adj[static_cast<std::size_t>(j)].push_back(i);
      }
    }
    return p;
  }
  void clear() {
    for (const std::size_t p : touched) {
      m[p] = 0.0;
      structural[p] = 0;
    }
    touched.clear();
  }
};

/// This thread's scratch. Not inlined: the helpers then take it as the reference they are given,
/// where GCC's constant propagation would otherwise turn their parameter into the thread_local's
/// address and compute it anew (a __tls_get_addr call, in the dlopen'ed Ipopt module) at each use.
[[gnu::noinline]] Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

/// Clears the scratch on every way out of MA27BD.
struct ClearOnExit {
  Scratch& s;
  ~ClearOnExit() { s.clear(); }
};

/// Symmetric equilibration D A D of the assembled matrix (three Ruiz sweeps: each row's largest
/// entry towards 1), so that the threshold test compares like with like when the barrier terms span
/// many orders of magnitude. The inertia is unchanged (a congruence); the back-solve applies D.
void equilibrate(Scratch& s) {
  std::vector<double>& rowmax = s.work;
  for (int sweep = 0; sweep < 3; ++sweep) {
    rowmax.assign(static_cast<std::size_t>(s.n), 0.0);
    for (const auto& [i, j] : s.entries) {
      const double v = std::abs(s.m[s.pos(i, j)]) * s.scale[static_cast<std::size_t>(i)] *
                       s.scale[static_cast<std::size_t>(j)];
      rowmax[static_cast<std::size_t>(i)] = std::max(rowmax[static_cast<std::size_t>(i)], v);
      rowmax[static_cast<std::size_t>(j)] = std::max(rowmax[static_cast<std::size_t>(j)], v);
    }
    for (int i = 0; i < s.n; ++i) {
      const double r = rowmax[static_cast<std::size_t>(i)];
      if (r > 0.0 && std::isfinite(r)) s.scale[static_cast<std::size_t>(i)] /= std::sqrt(r);
    }
  }
  for (const auto& [i, j] : s.entries) {
    s.m[s.pos(i, j)] *= s.scale[static_cast<std::size_t>(i)] * s.scale[static_cast<std::size_t>(j)];
  }
}

/// The remaining neighbours of k into `out` (eliminated ones are dropped from k's list on the way),
/// leaving out `skip`; returns the largest |a_jk| over them.
double remainingNeighbours(Scratch& s, int k, int skip, std::vector<int>& out) {
  out.clear();
  double colmax = 0.0;
  std::vector<int>& list = s.adj[static_cast<std::size_t>(k)];
  std::size_t kept = 0;
  for (const int j : list) {
    if (!s.remaining[static_cast<std::size_t>(j)]) continue;
    list[kept++] = j;
    if (j == skip) continue;
    out.push_back(j);
    colmax = std::max(colmax, std::abs(s.m[s.pos(j, k)]));
  }
  list.resize(kept);
  return colmax;
}

/// One column of L: the multipliers of the pivot at seq position `t` for the rows `rows`.
void pushColumn(Scratch& s, int k, int kind, double diag, double offdiag, const std::vector<int>& rows,
                const std::vector<double>& l) {
  s.seq.push_back(k);
  s.kind.push_back(kind);
  s.d.push_back(diag);
  s.d.push_back(offdiag);
  s.lx.insert(s.lx.end(), l.begin(), l.end());
  s.rowidx.insert(s.rowidx.end(), rows.begin(), rows.end());
  s.colptr.push_back(static_cast<int>(s.rowidx.size()));
}

/// Schur update of the rows' lower triangle by a rank-1 or rank-2 term: column by column, with the
/// rows sorted (so that row a >= row b and position (a, b) is col_start[b] + a - b); new positions
/// become structural (the fill).
void schurUpdate(Scratch& s, const std::vector<int>& rows, const double* l, const double* w, const double* l2,
                 const double* w2) {
  const std::size_t count = rows.size();
  for (std::size_t b = 0; b < count; ++b) {
    const int j = rows[b];
    const std::size_t base = s.col_start[static_cast<std::size_t>(j)] - static_cast<std::size_t>(j);
    const double wb = w[b], w2b = w2 ? w2[b] : 0.0;
    for (std::size_t a = b; a < count; ++a) {
      const int i = rows[a];
      const std::size_t p = base + static_cast<std::size_t>(i);
      if (!s.structural[p]) s.touch(i, j);
      s.m[p] -= w2 ? l[a] * wb + l2[a] * w2b : l[a] * wb;
    }
  }
}

/// The 2x2 pivot of k with a partner j among its largest off-diagonals, when it passes MA27's
/// stability test |P^-1| (max_i |a_ik|, max_i |a_ij|) <= 1/u over the other rows. s.nbr and colmax
/// are k's remaining neighbours and its largest |a_jk| (tryPivot's).
bool tryPivot2(Scratch& s, int k, double colmax, double u, int& negative) {
  // The partner: among the neighbours whose |a_jk| is within a factor 10 of the largest, the one
  // with the fewest neighbours (a dense row, such as T's, paired early would fill everything).
  int j = -1;
  std::size_t fewest = 0;
  for (const int i : s.nbr) {
    if (std::abs(s.m[s.pos(i, k)]) < 0.1 * colmax) continue;
    const std::size_t degree = s.adj[static_cast<std::size_t>(i)].size();
    if (j < 0 || degree < fewest) {
      j = i;
      fewest = degree;
    }
  }
  if (j < 0) return false;
  const double ck = remainingNeighbours(s, k, j, s.nbr);
  const double cj = remainingNeighbours(s, j, k, s.nbr2);
  const double akk = s.m[s.pos(k, k)], akj = s.m[s.pos(j, k)], ajj = s.m[s.pos(j, j)];
  const double det = akk * ajj - akj * akj;
  if (!(std::abs(det) > 0.0)) return false;
  const double bound = std::abs(det) / u;
  if (std::abs(ajj) * ck + std::abs(akj) * cj > bound || std::abs(akj) * ck + std::abs(akk) * cj > bound) return false;
  // The rows of both columns, once each.
  s.rows.clear();
  for (const std::vector<int>* list : {&s.nbr, &s.nbr2}) {
    for (const int i : *list) {
      if (s.mark[static_cast<std::size_t>(i)]) continue;
      s.mark[static_cast<std::size_t>(i)] = 1;
      s.rows.push_back(i);
    }
  }
  for (const int i : s.rows) s.mark[static_cast<std::size_t>(i)] = 0;
  std::sort(s.rows.begin(), s.rows.end());
  const std::size_t count = s.rows.size();
  const double p11 = ajj / det, p12 = -akj / det, p22 = akk / det;  // P^-1
  s.w.resize(count);
  s.w2.resize(count);
  s.l.resize(count);
  s.l2.resize(count);
  for (std::size_t a = 0; a < count; ++a) {
    s.w[a] = s.m[s.pos(s.rows[a], k)];
    s.w2[a] = s.m[s.pos(s.rows[a], j)];
    s.l[a] = s.w[a] * p11 + s.w2[a] * p12;
    s.l2[a] = s.w[a] * p12 + s.w2[a] * p22;
  }
  s.remaining[static_cast<std::size_t>(k)] = 0;
  s.remaining[static_cast<std::size_t>(j)] = 0;
  s.pending[static_cast<std::size_t>(j)] = 0;
  pushColumn(s, k, 1, akk, akj, s.rows, s.l);
  pushColumn(s, j, 2, ajj, 0.0, s.rows, s.l2);
  negative += det < 0.0 ? 1 : (akk + ajj < 0.0 ? 2 : 0);
  schurUpdate(s, s.rows, s.l.data(), s.w.data(), s.l2.data(), s.w2.data());
  s.eliminated.push_back(j);
  return true;
}

/// Eliminates k, alone when its pivot passes the threshold test |d| >= u max_j |a_jk|, else, when
/// it was deferred before, with a partner (tryPivot2); false leaves everything unchanged. The
/// eliminated are in s.eliminated.
bool tryPivot(Scratch& s, int k, double u, int& negative) {
  s.eliminated.assign(1, k);
  const double colmax = remainingNeighbours(s, k, -1, s.nbr);
  std::sort(s.nbr.begin(), s.nbr.end());
  const double d = s.m[s.pos(k, k)];
  if (!(std::abs(d) > 0.0) || std::abs(d) < u * colmax) {
    // First deferred (a constraint row passes once one of its variables is eliminated); a pivot
    // that fails again is paired.
    return s.pending[static_cast<std::size_t>(k)] && tryPivot2(s, k, colmax, u, negative);
  }
  s.remaining[static_cast<std::size_t>(k)] = 0;
  if (d < 0.0) ++negative;
  const std::size_t count = s.nbr.size();
  s.w.resize(count);
  s.l.resize(count);
  for (std::size_t a = 0; a < count; ++a) {
    s.w[a] = s.m[s.pos(s.nbr[a], k)];
    s.l[a] = s.w[a] / d;
  }
  pushColumn(s, k, 0, d, 0.0, s.nbr, s.l);
  // Schur update of the remaining neighbours: a_ij -= a_ik a_jk / d (the fill becomes structural).
  schurUpdate(s, s.nbr, s.l.data(), s.w.data(), nullptr, nullptr);
  return true;
}

/// After a pivot: the deferred neighbours of what it eliminated are tried again, and so on for each
/// one that passes.
void retryDeferred(Scratch& s, double u, int& negative) {
  s.stack.clear();
  const auto pushDeferred = [&]() {
    for (const int k : s.eliminated) {
      for (const int j : s.adj[static_cast<std::size_t>(k)]) {
        if (s.remaining[static_cast<std::size_t>(j)] && s.pending[static_cast<std::size_t>(j)]) s.stack.push_back(j);
      }
    }
  };
  pushDeferred();
  while (!s.stack.empty()) {
    const int k = s.stack.back();
    s.stack.pop_back();
    if (!s.remaining[static_cast<std::size_t>(k)] || !s.pending[static_cast<std::size_t>(k)]) continue;
    if (tryPivot(s, k, u, negative)) {
      s.pending[static_cast<std::size_t>(k)] = 0;
      pushDeferred();
    }
  }
}

/// Bunch-Kaufman of the remainder's Schur complement (column-major r x r in s.r); false: singular.
bool factorRemainder(Scratch& s, int& negative) {
  const int r = static_cast<int>(s.rem.size());
  if (r == 0) return true;
  const auto ru = static_cast<std::size_t>(r);
  s.r.assign(ru * ru, 0.0);
  for (std::size_t b = 0; b < ru; ++b) {
    for (std::size_t a = b; a < ru; ++a) s.r[a + ru * b] = s.m[s.pos(s.rem[a], s.rem[b])];
  }
  s.ipiv.assign(ru, 0);
  const int lwork = std::max(1, 64 * r);
  s.work.resize(static_cast<std::size_t>(lwork));
  int info = 0;
  dsytrf_("L", &r, s.r.data(), &r, s.ipiv.data(), s.work.data(), &lwork, &info);
  if (info != 0) return false;  // > 0: an exactly zero pivot block
  for (std::size_t i = 0; i < ru;) {
    if (s.ipiv[i] > 0) {
      if (s.r[i + ru * i] < 0.0) ++negative;
      i += 1;
    } else {  // a 2 x 2 block
      const double a = s.r[i + ru * i], b = s.r[i + 1 + ru * i], c = s.r[i + 1 + ru * (i + 1)];
      const double det = a * c - b * b;
      if (det < 0.0) negative += 1;
      else if (det > 0.0) negative += (a + c < 0.0) ? 2 : 0;
      else return false;
      i += 2;
    }
  }
  return true;
}

}  // namespace

extern "C" {

void symdock_ma27id(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  icntl[0] = 6;  // error and diagnostic streams (unused: this solver prints nothing)
  icntl[1] = 6;
  cntl[0] = 0.1;  // the threshold u
  cntl[1] = 1.0;
  cntl[2] = 0.0;
  cntl[3] = cntl[4] = 0.0;
}

void symdock_ma27ad(int* n, int* nz, const int* irn, const int* icn, int* /*iw*/, int* /*liw*/, int* ikeep,
                    int* /*iw1*/, int* nsteps, int* iflag, int* /*icntl*/, double* /*cntl*/, int* info,
                    double* ops) {
  std::fill(info, info + 20, 0);
  *iflag = 0;
  const int size = *n, count = *nz;
  Scratch& s = scratch();
  // The whole pattern without its diagonal, column by column, as AMD reads it.
  s.amd_p.assign(static_cast<std::size_t>(size) + 1, 0);
  for (int t = 0; t < count; ++t) {
    const int i = irn[t] - 1, j = icn[t] - 1;
    if (i < 0 || j < 0 || i >= size || j >= size) {
      info[0] = 1;  // an index out of range
      info[1] = t + 1;
      return;
    }
    if (i == j) continue;
    ++s.amd_p[static_cast<std::size_t>(i) + 1];
    ++s.amd_p[static_cast<std::size_t>(j) + 1];
  }
  for (int j = 0; j < size; ++j) s.amd_p[static_cast<std::size_t>(j) + 1] += s.amd_p[static_cast<std::size_t>(j)];
  // At least one element: AMD refuses a null index array, even when there is no off-diagonal entry.
  s.amd_i.resize(std::max<std::size_t>(1, static_cast<std::size_t>(s.amd_p[static_cast<std::size_t>(size)])));
  std::vector<int> next(s.amd_p.begin(), s.amd_p.end() - 1);
  for (int t = 0; t < count; ++t) {
    const int i = irn[t] - 1, j = icn[t] - 1;
    if (i == j) continue;
    s.amd_i[static_cast<std::size_t>(next[static_cast<std::size_t>(j)]++)] = i;
    s.amd_i[static_cast<std::size_t>(next[static_cast<std::size_t>(i)]++)] = j;
  }
  double amd_info[AMD_INFO];
  const int status = size == 0 ? AMD_OK : amd_order(size, s.amd_p.data(), s.amd_i.data(), ikeep, nullptr, amd_info);
  if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) {
    info[0] = -1;
    info[1] = status;
    return;
  }
  const double lnz = size == 0 ? 0.0 : amd_info[AMD_LNZ];
  // Room for the factor with twice the fill AMD predicts and a remainder of up to 32 pivots;
  // MA27BD asks for more when a factorization needs it.
  const double reals = static_cast<double>(count) + 3.0 * size + 2.0 * lnz + 32.0 * 32.0;
  const double ints = static_cast<double>(kHeaderSize) + 4.0 * size + 1.0 + 2.0 * lnz + 64.0;
  const double cap = static_cast<double>(std::numeric_limits<int>::max());
  info[4] = static_cast<int>(std::min(reals, cap));
  info[5] = static_cast<int>(std::min(ints, cap));
  *nsteps = 1;
  *ops = size == 0 ? 0.0 : amd_info[AMD_NMULTSUBS_LDL];
}

void symdock_ma27bd(int* n, int* nz, const int* irn, const int* icn, double* a, int* la, int* iw, int* liw,
                    int* ikeep, int* /*nsteps*/, int* maxfrt, int* /*iw1*/, int* /*icntl*/, double* cntl,
                    int* info) {
  std::fill(info, info + 20, 0);
  const int size = *n, count = *nz;
  const double u = std::clamp(cntl[0], 0.0, 1.0);
  Scratch& s = scratch();
  s.prepare(size);
  const ClearOnExit clear{s};
  for (int t = 0; t < count; ++t) {
    const int i = irn[t] - 1, j = icn[t] - 1;
    if (i < 0 || j < 0 || i >= size || j >= size) {
      info[0] = 1;
      info[1] = t + 1;
      return;
    }
    if (!std::isfinite(a[t])) {
      info[0] = -5;
      info[1] = t + 1;
      return;
    }
    const std::size_t before = s.touched.size();
    s.m[s.touch(i, j)] += a[t];
    if (s.touched.size() != before) s.entries.emplace_back(std::max(i, j), std::min(i, j));
  }
  equilibrate(s);
  int negative = 0;
  for (int idx = 0; idx < size; ++idx) {
    const int k = ikeep[idx];
    if (!s.remaining[static_cast<std::size_t>(k)] || s.pending[static_cast<std::size_t>(k)]) continue;
    if (tryPivot(s, k, u, negative)) retryDeferred(s, u, negative);
    else s.pending[static_cast<std::size_t>(k)] = 1;
  }
  // Deferred pivots none of whose neighbours came after them: once more, now with 2x2 pivots.
  for (int idx = 0; idx < size; ++idx) {
    const int k = ikeep[idx];
    if (!s.remaining[static_cast<std::size_t>(k)]) continue;
    if (tryPivot(s, k, u, negative)) {
      s.pending[static_cast<std::size_t>(k)] = 0;
      retryDeferred(s, u, negative);
    }
  }
  for (int k = 0; k < size; ++k) {
    if (s.remaining[static_cast<std::size_t>(k)]) s.rem.push_back(k);
  }
  if (!factorRemainder(s, negative)) {
    info[0] = 3;  // singular
    info[1] = size - static_cast<int>(s.rem.size());
    return;
  }
  const long long pivots = static_cast<long long>(s.seq.size()), lnz = static_cast<long long>(s.rowidx.size());
  const long long r = static_cast<long long>(s.rem.size());
  const long long need_iw = kHeaderSize + pivots + (pivots + 1) + lnz + pivots + 2 * r;
  const long long off_s = count, off_d = off_s + size, off_l = off_d + 2 * pivots, off_r = off_l + lnz;
  const long long need_a = off_r + r * r;
  if (need_iw > std::numeric_limits<int>::max() || need_a > std::numeric_limits<int>::max()) {
    info[0] = -4;
    info[1] = std::numeric_limits<int>::max();
    return;
  }
  if (need_iw > *liw) {
    info[0] = -3;
    info[1] = static_cast<int>(need_iw);
    return;
  }
  if (need_a > *la) {
    info[0] = -4;
    info[1] = static_cast<int>(need_a);
    return;
  }
  iw[kN] = size;
  iw[kPivots] = static_cast<int>(pivots);
  iw[kRemainder] = static_cast<int>(r);
  iw[kLnz] = static_cast<int>(lnz);
  iw[kOffD] = static_cast<int>(off_d);
  iw[kOffL] = static_cast<int>(off_l);
  iw[kOffR] = static_cast<int>(off_r);
  iw[kOffS] = static_cast<int>(off_s);
  int* out = iw + kHeaderSize;
  out = std::copy(s.seq.begin(), s.seq.end(), out);
  out = std::copy(s.colptr.begin(), s.colptr.end(), out);
  out = std::copy(s.rowidx.begin(), s.rowidx.end(), out);
  out = std::copy(s.kind.begin(), s.kind.end(), out);
  out = std::copy(s.rem.begin(), s.rem.end(), out);
  std::copy(s.ipiv.begin(), s.ipiv.begin() + r, out);
  std::copy(s.scale.begin(), s.scale.begin() + size, a + off_s);
  std::copy(s.d.begin(), s.d.end(), a + off_d);
  std::copy(s.lx.begin(), s.lx.end(), a + off_l);
  std::copy(s.r.begin(), s.r.begin() + r * r, a + off_r);
  *maxfrt = static_cast<int>(std::max<long long>(1, r));
  info[14] = negative;
}

void symdock_ma27cd(int* /*n*/, double* a, int* /*la*/, int* iw, int* /*liw*/, double* w, int* /*maxfrt*/,
                    double* rhs, int* /*iw1*/, int* /*nsteps*/, int* /*icntl*/, double* /*cntl*/) {
  const int pivots = iw[kPivots], r = iw[kRemainder], lnz = iw[kLnz];
  const int* seq = iw + kHeaderSize;
  const int* colptr = seq + pivots;
  const int* rowidx = colptr + pivots + 1;
  const int* kind = rowidx + lnz;
  const int* rem = kind + pivots;
  const int* ipiv = rem + r;
  const double* d = a + iw[kOffD];
  const double* lx = a + iw[kOffL];
  const double* rfac = a + iw[kOffR];
  const double* scale = a + iw[kOffS];
  const int n = iw[kN];
  for (int i = 0; i < n; ++i) rhs[i] *= scale[i];  // (D A D) y = D b, x = D y
  for (int t = 0; t < pivots; ++t) {  // L y = b over the sparse pivots
    const double bk = rhs[seq[t]];
    if (bk == 0.0) continue;
    for (int q = colptr[t]; q < colptr[t + 1]; ++q) rhs[rowidx[q]] -= lx[q] * bk;
  }
  if (r > 0) {  // the remainder's own L D L^T
    for (int i = 0; i < r; ++i) w[i] = rhs[rem[i]];
    const int one = 1;
    int info = 0;
    dsytrs_("L", &r, &one, rfac, &r, ipiv, w, &r, &info);
    for (int i = 0; i < r; ++i) rhs[rem[i]] = w[i];
  }
  const auto backColumn = [&](int t, double z) {  // z - sum_i l_i x_i over the column's rows
    for (int q = colptr[t]; q < colptr[t + 1]; ++q) z -= lx[q] * rhs[rowidx[q]];
    return z;
  };
  for (int t = pivots - 1; t >= 0; --t) {  // D^-1, then L^T x = y
    if (kind[t] == 2) {  // the second pivot of a 2x2 block, the first at t - 1
      const int k = seq[t - 1], j = seq[t];
      const double akk = d[2 * (t - 1)], akj = d[2 * (t - 1) + 1], ajj = d[2 * t];
      const double det = akk * ajj - akj * akj, yk = rhs[k], yj = rhs[j];
      const double xk = backColumn(t - 1, (ajj * yk - akj * yj) / det);
      const double xj = backColumn(t, (akk * yj - akj * yk) / det);
      rhs[k] = xk;
      rhs[j] = xj;
      --t;
    } else {
      rhs[seq[t]] = backColumn(t, rhs[seq[t]] / d[2 * t]);
    }
  }
  for (int i = 0; i < n; ++i) rhs[i] *= scale[i];
}

}  // extern "C"

SparseLdl::SparseLdl(int n, const std::vector<int>& rows, const std::vector<int>& cols)
    : n_(n), nz_(static_cast<int>(rows.size())) {
  if (n < 0 || rows.size() != cols.size()) throw std::invalid_argument("SparseLdl: a bad pattern");
  irn_.resize(rows.size());
  icn_.resize(cols.size());
  for (std::size_t t = 0; t < rows.size(); ++t) {
    if (rows[t] < 0 || rows[t] >= n || cols[t] < 0 || cols[t] >= n) {
      throw std::invalid_argument("SparseLdl: entry " + std::to_string(t) + " is out of range");
    }
    irn_[t] = rows[t] + 1;
    icn_[t] = cols[t] + 1;
  }
  symdock_ma27id(icntl_, cntl_);
  ikeep_.resize(3 * static_cast<std::size_t>(std::max(n, 1)));
  int liw = 2 * (2 * nz_ + 3 * n_ + 1), iflag = 0, info[20];
  std::vector<int> iw(static_cast<std::size_t>(std::max(liw, 1))), iw1(2 * static_cast<std::size_t>(std::max(n, 1)));
  double ops = 0.0;
  symdock_ma27ad(&n_, &nz_, irn_.data(), icn_.data(), iw.data(), &liw, ikeep_.data(), iw1.data(), &nsteps_, &iflag,
                 icntl_, cntl_, info, &ops);
  if (info[0] != 0) throw std::invalid_argument("SparseLdl: the analysis failed");
  iw_.resize(static_cast<std::size_t>(info[5]));
  a_.resize(static_cast<std::size_t>(std::max(nz_, info[4])));
}

LdlStatus SparseLdl::factor(const std::vector<double>& values, double pivot_tolerance) {
  if (values.size() != static_cast<std::size_t>(nz_)) throw std::invalid_argument("SparseLdl: wrong number of values");
  cntl_[0] = pivot_tolerance;
  for (;;) {
    std::copy(values.begin(), values.end(), a_.begin());
    int la = static_cast<int>(a_.size()), liw = static_cast<int>(iw_.size()), info[20];
    std::vector<int> iw1(2 * static_cast<std::size_t>(std::max(n_, 1)));
    symdock_ma27bd(&n_, &nz_, irn_.data(), icn_.data(), a_.data(), &la, iw_.data(), &liw, ikeep_.data(), &nsteps_,
                   &maxfrt_, iw1.data(), icntl_, cntl_, info);
    if (info[0] == -3) {
      iw_.resize(static_cast<std::size_t>(info[1]));
      continue;
    }
    if (info[0] == -4) {
      a_.resize(static_cast<std::size_t>(info[1]));
      continue;
    }
    if (info[0] == 3) return LdlStatus::Singular;
    if (info[0] == -5) return LdlStatus::NonFinite;
    negative_ = info[14];
    return LdlStatus::Ok;
  }
}

void SparseLdl::solve(std::vector<double>& rhs) {
  if (rhs.size() != static_cast<std::size_t>(n_)) throw std::invalid_argument("SparseLdl: wrong right-hand side size");
  int la = static_cast<int>(a_.size()), liw = static_cast<int>(iw_.size());
  std::vector<double> w(static_cast<std::size_t>(std::max(maxfrt_, 1)));
  std::vector<int> iw1(static_cast<std::size_t>(std::max(nsteps_, 1)));
  symdock_ma27cd(&n_, a_.data(), &la, iw_.data(), &liw, w.data(), &maxfrt_, rhs.data(), iw1.data(), &nsteps_, icntl_,
                 cntl_);
}

int SparseLdl::remainderSize() const { return iw_.empty() ? 0 : iw_[kRemainder]; }

}  // namespace symdock::kkt
