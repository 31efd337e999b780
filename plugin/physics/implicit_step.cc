#include "plugin/physics/implicit_step.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "plugin/geometry/double2.h"

namespace biomorph {
namespace {

using Row6 = RowSegment<6>;  // a row of a free body's 6 x 6 block

// row[0, Width) += s v[0, Width).
template <int Width>
void AddScaledRow(double s, const double* v, double* row) {
  RowSegment<Width> r = RowSegment<Width>::Load(row);
  r.AddScaled(s, RowSegment<Width>::Load(v));
  r.Store(row);
}

// out += u v^T for 6-vectors u, v into a row-major 6 x 6 block; of a diagonal block (lower) only
// the rows' leading columns that reach the diagonal in pairs (rows x, x + 1: columns 0..x + 1), so
// that a few entries above the diagonal are summed too (never read).
void AddOuterProduct6(const double* u, const double* v, bool lower, double* out) {
  if (lower) {
    AddScaledRow<2>(u[0], v, out);
    AddScaledRow<2>(u[1], v, out + 6);
    AddScaledRow<4>(u[2], v, out + 12);
    AddScaledRow<4>(u[3], v, out + 18);
    AddScaledRow<6>(u[4], v, out + 24);
    AddScaledRow<6>(u[5], v, out + 30);
    return;
  }
  for (int x = 0; x < 6; ++x) AddScaledRow<6>(u[x], v, out + 6 * x);
}

// out += A^T diag(w) B for 6 x 6 column groups A, B of row-major 6-row matrices of row stride
// `stride`, into row-major 6 x 6 out. A contact's rows 3..5 (angular) have zeros in a free body's
// columns 0..2 (translational, eq. of AddBodyJacobian): when both groups have them, the products
// with those zeros are skipped (R: the rows that reach each column block), which changes no sum.
void AddTransposedProduct6(const double* A, const double* B, const double* w, int stride, double* out) {
  bool angular_rows_zero = true;
  for (int r = 3; r < 6; ++r) {
    for (int c = 0; c < 3; ++c) angular_rows_zero = angular_rows_zero && A[r * stride + c] == 0.0 && B[r * stride + c] == 0.0;
  }
  double WB[6][6];
  for (int r = 0; r < 6; ++r) {
    for (int y = 0; y < 6; ++y) WB[r][y] = w[r] * B[r * stride + y];
  }
  for (int x = 0; x < 6; ++x) {
    double sum[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    for (int r = 0; r < 3; ++r) {
      const double a = A[r * stride + x];
      for (int y = 0; y < 6; ++y) sum[y] += a * WB[r][y];
    }
    if (!angular_rows_zero) {
      for (int r = 3; r < 6; ++r) {
        const double a = A[r * stride + x];
        for (int y = 0; y < 6; ++y) sum[y] += a * WB[r][y];
      }
    } else if (x >= 3) {
      for (int r = 3; r < 6; ++r) {
        const double a = A[r * stride + x];
        for (int y = 3; y < 6; ++y) sum[y] += a * WB[r][y];
      }
    }
    for (int y = 0; y < 6; ++y) out[x * 6 + y] += sum[y];
  }
}

// One free body's factors of a contact's block x (ImplicitFreeContact), with c_i the contact
// frame's axes in world (R_C's columns) and w the rows' weights W = diag(h D + h^2 K):
//   a_i = M^T c_i = R^T (c_i x r), M = [r]_x R: J_x's linear row i is s [c_i^T, -a_i^T];
//   b_i = R^T c_i:                             its angular row 3 + i is s [0, b_i^T];
//   P = sum_i w_i c_i a_i^T = T M, T = R_C W_t R_C^T (the linear rows' weights W_t, world);
// stored compactly over the active rows (w != 0: the rest add nothing), with wa_n = w_i a_i,
// wb_n = w_{3+i} b_i.
struct FreeBlock {
  double a[3][3], wa[3][3], b[3][3], wb[3][3], P[3][3];
};

struct FreeRows {
  double c[3][3];       // c[i]: the contact frame's axis i, world
  double T[3][3];       // R_C W_t R_C^T
  int linear[3], angular[3];  // the active linear rows i (row i), angular rows i (row 3 + i)
  int linear_count, angular_count;
};

void MakeFreeRows(const double* R_C, const double* w, FreeRows* f) {
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) f->c[i][k] = R_C[k * 3 + i];
  }
  f->linear_count = f->angular_count = 0;
  for (int i = 0; i < 3; ++i) {
    if (w[i] != 0.0) f->linear[f->linear_count++] = i;
    if (w[3 + i] != 0.0) f->angular[f->angular_count++] = i;
  }
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) f->T[k][j] = 0.0;
  }
  for (int n = 0; n < f->linear_count; ++n) {
    const double* c = f->c[f->linear[n]];
    const double wi = w[f->linear[n]];
    for (int k = 0; k < 3; ++k) {
      const double wc = wi * c[k];
      for (int j = 0; j < 3; ++j) f->T[k][j] += wc * c[j];
    }
  }
}

// v = R^T u for row-major R.
void TransposedRotate(const double* R, const double* u, double* v) {
  for (int j = 0; j < 3; ++j) v[j] = R[j] * u[0] + R[3 + j] * u[1] + R[6 + j] * u[2];
}

void MakeFreeBlock(const ImplicitFreeBody& body, const FreeRows& rows, const double* w, FreeBlock* f) {
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) f->P[k][j] = 0.0;
  }
  const double* r = body.r;
  for (int n = 0; n < rows.linear_count; ++n) {
    const int i = rows.linear[n];
    const double* c = rows.c[i];
    const double u[3] = {c[1] * r[2] - c[2] * r[1], c[2] * r[0] - c[0] * r[2], c[0] * r[1] - c[1] * r[0]};  // c x r
    TransposedRotate(body.R, u, f->a[n]);
    for (int j = 0; j < 3; ++j) f->wa[n][j] = w[i] * f->a[n][j];
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) f->P[k][j] += c[k] * f->wa[n][j];
    }
  }
  for (int n = 0; n < rows.angular_count; ++n) {
    const int i = rows.angular[n];
    TransposedRotate(body.R, rows.c[i], f->b[n]);
    for (int j = 0; j < 3; ++j) f->wb[n][j] = w[3 + i] * f->b[n][j];
  }
}

// rate += J_x v for a free block x (v: its 6 dofs), on the active rows:
//   row i: s (c_i . v_lin - a_i . omega), row 3 + i: s b_i . omega.
void AddFreeRowRates(const FreeRows& rows, const FreeBlock& x, double s, const double* v, double* rate) {
  const double* omega = v + 3;
  for (int n = 0; n < rows.linear_count; ++n) {
    const int i = rows.linear[n];
    const double* c = rows.c[i];
    const double* a = x.a[n];
    rate[i] += s * (c[0] * v[0] + c[1] * v[1] + c[2] * v[2] - a[0] * omega[0] - a[1] * omega[1] - a[2] * omega[2]);
  }
  for (int n = 0; n < rows.angular_count; ++n) {
    const double* b = x.b[n];
    rate[3 + rows.angular[n]] += s * (b[0] * omega[0] + b[1] * omega[1] + b[2] * omega[2]);
  }
}

// g += J_x^T f for a free block x, on the active rows:
//   g_lin += s sum_i f_i c_i,  g_omega += s (-sum_i f_i a_i + sum_i f_{3+i} b_i).
void AddFreeTransposed(const FreeRows& rows, const FreeBlock& x, double s, const double* f, double* g) {
  for (int n = 0; n < rows.linear_count; ++n) {
    const int i = rows.linear[n];
    const double sf = s * f[i];
    for (int k = 0; k < 3; ++k) {
      g[k] += sf * rows.c[i][k];
      g[3 + k] -= sf * x.a[n][k];
    }
  }
  for (int n = 0; n < rows.angular_count; ++n) {
    const double sf = s * f[3 + rows.angular[n]];
    for (int k = 0; k < 3; ++k) g[3 + k] += sf * x.b[n][k];
  }
}

// out += J_x^T W J_y for free blocks x, y of a contact (row-major 6 x 6, s = s_x s_y):
//   s [[T, -P_y], [-P_x^T, M_x^T T M_y + R_x^T Q R_y]],  Q = R_C W_r R_C^T,
// with M_x^T T M_y = sum_i w_i a_x,i a_y,i^T and R_x^T Q R_y = sum_i w_{3+i} b_x,i b_y,i^T.
void AddFreeProduct(const FreeRows& rows, const FreeBlock& x, const FreeBlock& y, double s, double* out) {
  double S[3][3] = {};
  for (int n = 0; n < rows.linear_count; ++n) {
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) S[k][j] += x.wa[n][k] * y.a[n][j];
    }
  }
  for (int n = 0; n < rows.angular_count; ++n) {
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) S[k][j] += x.wb[n][k] * y.b[n][j];
    }
  }
  for (int k = 0; k < 3; ++k) {
    double* top = out + k * 6;
    double* bottom = out + (3 + k) * 6;
    for (int j = 0; j < 3; ++j) {
      top[j] += s * rows.T[k][j];
      top[3 + j] -= s * y.P[k][j];
      bottom[j] -= s * x.P[j][k];
      bottom[3 + j] += s * S[k][j];
    }
  }
}

// out += J_x^T W J_x for a free block x of a contact, a diagonal block of which only the lower
// triangle is kept (AddFreeProduct with y = x, s = s_x^2 = 1): [[T, .], [-P_x^T, S]] with
// S = M_x^T T M_x + R_x^T Q R_x, T and S symmetric (their lower triangles).
void AddFreeDiagonal(const FreeRows& rows, const FreeBlock& x, double* out) {
  double S[3][3] = {};
  for (int n = 0; n < rows.linear_count; ++n) {
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j <= k; ++j) S[k][j] += x.wa[n][k] * x.a[n][j];
    }
  }
  for (int n = 0; n < rows.angular_count; ++n) {
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j <= k; ++j) S[k][j] += x.wb[n][k] * x.b[n][j];
    }
  }
  for (int k = 0; k < 3; ++k) {
    double* top = out + k * 6;
    double* bottom = out + (3 + k) * 6;
    for (int j = 0; j <= k; ++j) top[j] += rows.T[k][j];
    for (int j = 0; j < 3; ++j) bottom[j] -= x.P[j][k];
    for (int j = 0; j <= k; ++j) bottom[3 + j] += S[k][j];
  }
}

// Rows x, x + 1 of T -= P^T Q for row-major 6 x 6 blocks, their first Width columns: T_x -=
// sum_t P_tx Q_t (Q's rows t, contiguous), the sum accumulated over t in order before it is
// subtracted, the two rows sharing Q's loads.
template <int Width>
void SubtractTransposedProductRows6(int x, const double* P, const double* Q, double* T) {
  using Segment = RowSegment<Width>;
  Segment first = Segment::Zero(), second = Segment::Zero();
  for (int t = 0; t < 6; ++t) {
    const Segment q = Segment::Load(Q + t * 6);
    first.AddScaled(P[t * 6 + x], q);
    second.AddScaled(P[t * 6 + x + 1], q);
  }
  Segment row = Segment::Load(T + x * 6);
  row.Subtract(first);
  row.Store(T + x * 6);
  row = Segment::Load(T + (x + 1) * 6);
  row.Subtract(second);
  row.Store(T + (x + 1) * 6);
}

// T -= P^T Q for row-major P (I x R), Q (I x C), T (R x C) of compile-time sizes 6 (free bodies)
// or runtime sizes rows, cols, inner (Rows = Cols = Inner = 0). Lower: a diagonal block (P = Q),
// of which only the lower triangle is read and computed (at size 6: rows x, x + 1 to column
// x + 1, so a few entries above the diagonal are computed too).
template <int Rows, int Cols, int Inner, bool Lower>
void SubtractTransposedProducts(int rows, int cols, int inner, const double* P, const double* Q, double* T) {
  if constexpr (Rows > 0 && Cols > 0 && Inner > 0) {
    static_assert(Rows == 6 && Cols == 6 && Inner == 6, "free bodies' blocks");
    if constexpr (Lower) {
      SubtractTransposedProductRows6<2>(0, P, Q, T);
      SubtractTransposedProductRows6<4>(2, P, Q, T);
    } else {
      SubtractTransposedProductRows6<6>(0, P, Q, T);
      SubtractTransposedProductRows6<6>(2, P, Q, T);
    }
    SubtractTransposedProductRows6<6>(4, P, Q, T);
    return;
  }
  for (int x = 0; x < rows; ++x) {
    for (int y = 0; y < (Lower ? x + 1 : cols); ++y) {
      double sum = 0.0;
      for (int t = 0; t < inner; ++t) sum += P[t * rows + x] * Q[t * cols + y];
      T[x * cols + y] -= sum;
    }
  }
}

// Dense Cholesky of a diagonal block in place (its lower triangle, row-major s x s; S = s at
// compile time, or 0 for a runtime size), with the reciprocals of L's diagonal in inverse. False
// when the block is not positive definite (or not finite).
template <int S>
bool FactorDiagonal(int runtime_size, double* L, double* inverse) {
  if constexpr (S > 0) {
    // Compile-time size: right-looking, column c's entries scaled and then subtracted from the
    // trailing lower triangle at once, A_rt -= L_rc L_tc (each entry's products subtracted in the
    // same order as the left-looking loop below, and the loops unrolled).
#pragma GCC unroll 8
    for (int c = 0; c < S; ++c) {
      const double d = L[c * S + c];
      if (!(d > 0.0) || !std::isfinite(d)) return false;
      const double root = std::sqrt(d);
      L[c * S + c] = root;
      inverse[c] = 1.0 / root;
      double column[S];
      for (int r = c + 1; r < S; ++r) column[r] = L[r * S + c] *= inverse[c];
      for (int r = c + 1; r < S; ++r) {
        for (int t = c + 1; t <= r; ++t) L[r * S + t] -= column[r] * column[t];
      }
    }
    return true;
  }
  const int s = S > 0 ? S : runtime_size;
  for (int c = 0; c < s; ++c) {
    double d = L[c * s + c];
    for (int t = 0; t < c; ++t) d -= L[c * s + t] * L[c * s + t];
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double root = std::sqrt(d);
    L[c * s + c] = root;
    inverse[c] = 1.0 / root;
    for (int r = c + 1; r < s; ++r) {
      double v = L[r * s + c];
      for (int t = 0; t < c; ++t) v -= L[r * s + t] * L[c * s + t];
      L[r * s + c] = v * inverse[c];
    }
  }
  return true;
}

// B = L^-1 B in place for row-major B (s x cols) and the factored diagonal block L (s x s, its
// reciprocal diagonal in inverse): forward substitution on B's rows, B_c = (B_c - sum_{t<c} L_ct
// B_t) / L_cc (contiguous rows); compile-time sizes S, Cols (0: runtime).
template <int S, int Cols>
void ForwardSubstituteRows(int runtime_size, int runtime_cols, const double* L, const double* inverse, double* B) {
  if constexpr (S > 0 && Cols > 0) {
    static_assert(Cols == 6, "rows of a free body's block");
    for (int c = 0; c < S; ++c) {
      Row6 row = Row6::Load(B + c * Cols);
      for (int t = 0; t < c; ++t) row.SubtractScaled(L[c * S + t], Row6::Load(B + t * Cols));
      row.Scale(inverse[c]);
      row.Store(B + c * Cols);
    }
    return;
  }
  const int s = S > 0 ? S : runtime_size, cols = Cols > 0 ? Cols : runtime_cols;
  for (int c = 0; c < s; ++c) {
    double* row = B + c * cols;
    for (int t = 0; t < c; ++t) {
      const double l = L[c * s + t];
      const double* above = B + t * cols;
      for (int x = 0; x < cols; ++x) row[x] -= l * above[x];
    }
    for (int x = 0; x < cols; ++x) row[x] *= inverse[c];
  }
}

// x = L^-1 x for the factored diagonal block L (s x s, reciprocal diagonal in inverse).
template <int S>
void ForwardSubstitute(int runtime_size, const double* L, const double* inverse, double* x) {
  const int s = S > 0 ? S : runtime_size;
  for (int c = 0; c < s; ++c) {
    double v = x[c];
    for (int t = 0; t < c; ++t) v -= L[c * s + t] * x[t];
    x[c] = v * inverse[c];
  }
}

// x = L^-T x.
template <int S>
void BackSubstitute(int runtime_size, const double* L, const double* inverse, double* x) {
  const int s = S > 0 ? S : runtime_size;
  for (int c = s - 1; c >= 0; --c) {
    double v = x[c];
    for (int t = c + 1; t < s; ++t) v -= L[t * s + c] * x[t];
    x[c] = v * inverse[c];
  }
}

// y -= B x for row-major B (rows x cols).
template <int Rows, int Cols>
void SubtractProduct(int runtime_rows, int runtime_cols, const double* B, const double* x, double* y) {
  const int rows = Rows > 0 ? Rows : runtime_rows, cols = Cols > 0 ? Cols : runtime_cols;
  for (int r = 0; r < rows; ++r) {
    double sum = 0.0;
    for (int c = 0; c < cols; ++c) sum += B[r * cols + c] * x[c];
    y[r] -= sum;
  }
}

// y -= B^T x for row-major B (rows x cols): the sums over B's rows (contiguous) in order.
template <int Rows, int Cols>
void SubtractTransposedProduct(int runtime_rows, int runtime_cols, const double* B, const double* x, double* y) {
  const int rows = Rows > 0 ? Rows : runtime_rows, cols = Cols > 0 ? Cols : runtime_cols;
  if constexpr (Rows > 0 && Cols > 0) {
    static_assert(Cols == 6, "rows of a free body's block");
    Row6 sum = Row6::Zero();
    for (int r = 0; r < Rows; ++r) sum.AddScaled(x[r], Row6::Load(B + r * Cols));
    Row6 out = Row6::Load(y);
    out.Subtract(sum);
    out.Store(y);
    return;
  }
  for (int c = 0; c < cols; ++c) {
    double sum = 0.0;
    for (int r = 0; r < rows; ++r) sum += B[r * cols + c] * x[r];
    y[c] -= sum;
  }
}

}  // namespace

ImplicitSystem::ImplicitSystem(std::vector<int> block_sizes, std::vector<ImplicitElementPattern> elements)
    : block_size_(std::move(block_sizes)), elements_(std::move(elements)) {
  const int n = static_cast<int>(block_size_.size());
  block_offset_.resize(n);
  mass_offset_.resize(n);
  int mass_size = 0;
  for (int b = 0; b < n; ++b) {
    if (block_size_[b] <= 0) throw std::invalid_argument("implicit system: block " + std::to_string(b) + " has no dofs");
    block_offset_[b] = dofs_;
    mass_offset_[b] = mass_size;
    dofs_ += block_size_[b];
    mass_size += block_size_[b] * block_size_[b];
  }

  // The block graph: an edge between two blocks that share an element.
  std::vector<std::set<int>> adjacent(n);
  for (size_t e = 0; e < elements_.size(); ++e) {
    const ImplicitElementPattern& p = elements_[e];
    if (p.rows < 1 || p.rows > 6) {
      throw std::invalid_argument("implicit system: element " + std::to_string(e) + " has " + std::to_string(p.rows) +
                                  " rows (1 to 6)");
    }
    for (size_t i = 0; i < p.blocks.size(); ++i) {
      if (p.blocks[i] < 0 || p.blocks[i] >= n) {
        throw std::invalid_argument("implicit system: element " + std::to_string(e) + " names block " +
                                    std::to_string(p.blocks[i]) + " of " + std::to_string(n));
      }
      for (size_t j = 0; j < i; ++j) {
        if (p.blocks[i] == p.blocks[j]) throw std::invalid_argument("implicit system: element " + std::to_string(e) + " repeats a block");
        adjacent[p.blocks[i]].insert(p.blocks[j]);
        adjacent[p.blocks[j]].insert(p.blocks[i]);
      }
    }
  }

  // Minimum fill (minimum deficiency): eliminate the block whose elimination adds the fewest new
  // edges (ties: the fewest remaining neighbours, then the lower index); its neighbours become a
  // clique (the fill) and its column of L. Init only: O(blocks^2 degree^2).
  std::vector<std::vector<int>> column(n);
  std::vector<char> eliminated(n, 0);
  order_.reserve(n);
  auto fill_of = [&](int b) {
    int missing = 0;
    for (auto i = adjacent[b].begin(); i != adjacent[b].end(); ++i) {
      for (auto j = std::next(i); j != adjacent[b].end(); ++j) missing += adjacent[*i].count(*j) ? 0 : 1;
    }
    return missing;
  };
  for (int step = 0; step < n; ++step) {
    int best = -1, best_fill = 0;
    for (int b = 0; b < n; ++b) {
      if (eliminated[b]) continue;
      const int fill = fill_of(b);
      if (best < 0 || fill < best_fill || (fill == best_fill && adjacent[b].size() < adjacent[best].size())) {
        best = b;
        best_fill = fill;
      }
    }
    order_.push_back(best);
    eliminated[best] = 1;
    column[best].assign(adjacent[best].begin(), adjacent[best].end());
    for (int i : column[best]) {
      adjacent[i].erase(best);
      for (int j : column[best]) {
        if (i != j && adjacent[i].insert(j).second) ++fill_blocks_;
      }
    }
  }
  fill_blocks_ /= 2;  // each new edge was counted from both ends
  position_.resize(n);
  for (int k = 0; k < n; ++k) position_[order_[k]] = k;

  // Slots: the diagonal blocks (slot b), then L's off-diagonal blocks (row block later than column;
  // each stored transposed, s_column x s_row).
  slot_offset_.resize(n);
  size_t size = 0;
  for (int b = 0; b < n; ++b) {
    slot_offset_[b] = static_cast<int>(size);
    size += block_size_[b] * block_size_[b];
  }
  std::map<std::pair<int, int>, int> slot_of;  // (row block, column block) -> slot
  auto slot = [&](int i, int j) { return i == j ? i : slot_of.at({i, j}); };
  column_begin_.push_back(0);
  for (int k = 0; k < n; ++k) {
    const int K = order_[k];
    std::vector<int>& rows = column[K];
    std::sort(rows.begin(), rows.end(), [&](int a, int b) { return position_[a] < position_[b]; });
    for (int j : rows) {
      const int s = static_cast<int>(slot_offset_.size());
      slot_offset_.push_back(static_cast<int>(size));
      size += block_size_[j] * block_size_[K];
      slot_of[{j, K}] = s;
      column_slot_.push_back(s);
      column_row_.push_back(j);
    }
    column_begin_.push_back(static_cast<int>(column_slot_.size()));
  }
  off_slot_count_ = slot_offset_.size() - n;
  update_begin_.push_back(0);
  for (int k = 0; k < n; ++k) {
    const int K = order_[k];
    const std::vector<int>& rows = column[K];
    for (size_t a = 0; a < rows.size(); ++a) {
      for (size_t b = 0; b <= a; ++b) {  // position(rows[a]) >= position(rows[b])
        const int i = rows[a], j = rows[b];
        updates_.push_back(Update{slot(i, j), slot(i, K), slot(j, K), block_size_[i], block_size_[j], block_size_[K]});
      }
    }
    update_begin_.push_back(static_cast<int>(updates_.size()));
  }
  element_begin_.push_back(0);
  size_t scratch = static_cast<size_t>(dofs_);
  for (const ImplicitElementPattern& p : elements_) {
    element_group_begin_.push_back(static_cast<int>(element_column_.size()));
    int columns = 0;
    for (size_t a = 0; a < p.blocks.size(); ++a) {
      element_column_.push_back(columns);
      columns += block_size_[p.blocks[a]];
      for (size_t b = 0; b <= a; ++b) {
        const int i = p.blocks[a], j = p.blocks[b];
        Target target{};
        target.a = static_cast<int>(a);
        target.b = static_cast<int>(b);
        if (i == j) {
          target.slot = i;
        } else if (position_[i] > position_[j]) {  // slot (i, j) holds A_ij^T = A_ji: block (b, a)
          target.slot = slot(i, j);
          target.transpose = true;
        } else {
          target.slot = slot(j, i);
        }
        const int first = target.transpose ? target.b : target.a, second = target.transpose ? target.a : target.b;
        target.rows = block_size_[p.blocks[first]];
        target.cols = block_size_[p.blocks[second]];
        target.first_column = element_column_[element_group_begin_.back() + first];
        target.second_column = element_column_[element_group_begin_.back() + second];
        target.offset = slot_offset_[target.slot];
        targets_.push_back(target);
      }
    }
    element_begin_.push_back(static_cast<int>(targets_.size()));
    element_columns_.push_back(columns);
    bool free = p.rows == 6 && !p.blocks.empty() && p.blocks.size() <= 2;
    for (int b : p.blocks) free = free && block_size_[b] == 6;
    element_free_.push_back(free ? 1 : 0);
    scratch = std::max(scratch, static_cast<size_t>(p.rows * columns));
  }
  values_.assign(size, 0.0);
  mass_.assign(mass_size, 0.0);
  constant_.assign(dofs_, 0.0);
  inverse_diagonal_.assign(dofs_, 0.0);
  scratch_.assign(scratch, 0.0);
}

ImplicitElementLinearization ImplicitSystem::MakeLinearization(int e) const {
  ImplicitElementLinearization lin;
  int columns = 0;
  for (int b : elements_[e].blocks) columns += block_size_[b];
  lin.J.assign(static_cast<size_t>(elements_[e].rows * columns), 0.0);
  return lin;
}

void ImplicitSystem::Begin() {
  std::fill(values_.begin(), values_.end(), 0.0);
  std::fill(constant_.begin(), constant_.end(), 0.0);
}

void ImplicitSystem::AddElement(int e, const ImplicitElementLinearization& lin, double h, const double* v_n) {
  if (!lin.active) return;
  const ImplicitElementPattern& p = elements_[e];
  const int rows = p.rows;
  if (lin.free.set && element_free_[e]) {
    AddFreeContact(e, lin, h, v_n);
    return;
  }
  // The element's column groups: block p.blocks[a] at columns element_column_[base + a].
  const int base = element_group_begin_[e], columns = element_columns_[e];
  // W = diag(h D + h^2 K) per row (rows with W = 0, the free components, add nothing), and the
  // stiffness's K J v_n per row.
  double w[6], kjv[6];
  int active[6], count = 0;
  for (int r = 0; r < rows; ++r) {
    w[r] = h * lin.damping[r] + h * h * lin.stiffness[r];
    if (w[r] != 0.0) active[count++] = r;
    double jv = 0.0;
    for (size_t a = 0; v_n && !lin.rate_set && a < p.blocks.size(); ++a) {
      const int block = p.blocks[a], c0 = element_column_[base + a];
      const double* v = v_n + block_offset_[block];
      for (int c = 0; c < block_size_[block]; ++c) jv += lin.J[r * columns + c0 + c] * v[c];
    }
    kjv[r] = lin.stiffness[r] * (lin.rate_set ? lin.rate[r] : jv);
  }
  // h^2 J^T K J v_n (the right-hand side's constant part, I.1).
  for (size_t a = 0; v_n && a < p.blocks.size(); ++a) {
    const int block = p.blocks[a], c0 = element_column_[base + a];
    double* g = constant_.data() + block_offset_[block];
    for (int c = 0; c < block_size_[block]; ++c) {
      double sum = 0.0;
      for (int r = 0; r < rows; ++r) sum += lin.J[r * columns + c0 + c] * kjv[r];
      g[c] += h * h * sum;
    }
  }
  // J_a^T W J_b into the slots.
  if (rows == 6) {  // a contact: 6 x 6 products at fixed sizes (W J_b's inactive rows are zeros)
    for (int t = element_begin_[e]; t < element_begin_[e + 1]; ++t) {
      const Target& target = targets_[t];
      const int sa = block_size_[p.blocks[target.a]], sb = block_size_[p.blocks[target.b]];
      if (sa != 6 || sb != 6) {
        AddRankOneTarget(lin, target, base, columns, w, active, count, sa, sb);
        continue;
      }
      const double* Ja = lin.J.data() + element_column_[base + target.a];
      const double* Jb = lin.J.data() + element_column_[base + target.b];
      double* out = values_.data() + slot_offset_[target.slot];
      if (target.transpose) {  // the slot holds (b, a)
        AddTransposedProduct6(Jb, Ja, w, columns, out);
      } else {
        AddTransposedProduct6(Ja, Jb, w, columns, out);
      }
    }
    return;
  }
  if (rows == 1) {
    if (count == 1) AddRowElement(e, lin, w[0]);
    return;
  }
  for (int t = element_begin_[e]; t < element_begin_[e + 1]; ++t) {
    const Target& target = targets_[t];
    AddRankOneTarget(lin, target, base, columns, w, active, count, block_size_[p.blocks[target.a]],
                     block_size_[p.blocks[target.b]]);
  }
}

// A one-row element (a tendon): w J_a^T J_b into each target's slot, with w J (its row weighted
// once, in scratch_) and, for two free bodies, the 6 x 6 outer product of AddOuterProduct6.
void ImplicitSystem::AddRowElement(int e, const ImplicitElementLinearization& lin, double w) {
  const int columns = element_columns_[e];
  const double* J = lin.J.data();
  double* wJ = scratch_.data();
  for (int c = 0; c < columns; ++c) wJ[c] = w * J[c];
  for (int t = element_begin_[e]; t < element_begin_[e + 1]; ++t) {
    const Target& target = targets_[t];
    const int rows = target.rows, cols = target.cols;
    const double* u = wJ + target.first_column;
    const double* v = J + target.second_column;
    double* out = values_.data() + target.offset;
    if (rows == 6 && cols == 6) {
      // A diagonal block: its lower triangle is all that is kept.
      AddOuterProduct6(u, v, target.a == target.b, out);
      continue;
    }
    for (int x = 0; x < rows; ++x) {
      for (int y = 0; y < cols; ++y) out[x * cols + y] += u[x] * v[y];
    }
  }
}

void ImplicitSystem::AddElementConstant(int e, const ImplicitElementLinearization& lin, double h, const double* rate) {
  if (!lin.active) return;
  const ImplicitElementPattern& p = elements_[e];
  const int rows = p.rows;
  double krate[6];
  for (int r = 0; r < rows; ++r) krate[r] = h * h * lin.stiffness[r] * rate[r];
  if (lin.free.set && element_free_[e]) {
    double w[6];
    for (int r = 0; r < 6; ++r) w[r] = h * lin.damping[r] + h * h * lin.stiffness[r];
    FreeRows free_rows;
    MakeFreeRows(lin.free.R_C, w, &free_rows);
    for (size_t x = 0; x < p.blocks.size(); ++x) {
      FreeBlock block;
      MakeFreeBlock(lin.free.body[x], free_rows, w, &block);
      AddFreeTransposed(free_rows, block, lin.free.body[x].sign, krate, constant_.data() + block_offset_[p.blocks[x]]);
    }
    return;
  }
  const int base = element_group_begin_[e], columns = element_columns_[e];
  for (size_t a = 0; a < p.blocks.size(); ++a) {
    const int block = p.blocks[a], c0 = element_column_[base + a];
    double* g = constant_.data() + block_offset_[block];
    for (int c = 0; c < block_size_[block]; ++c) {
      double sum = 0.0;
      for (int r = 0; r < rows; ++r) sum += lin.J[r * columns + c0 + c] * krate[r];
      g[c] += sum;
    }
  }
}

// A contact between free bodies from its factored form: the factors once per contact (T) and per
// body (a_i, b_i, P), the backward-Euler constant from them (FreeConstant), then each slot's
// product (AddFreeProduct).
void ImplicitSystem::AddFreeContact(int e, const ImplicitElementLinearization& lin, double h, const double* v_n) {
  const ImplicitFreeContact& free = lin.free;
  double w[6];
  for (int r = 0; r < 6; ++r) w[r] = h * lin.damping[r] + h * h * lin.stiffness[r];
  FreeRows rows;
  MakeFreeRows(free.R_C, w, &rows);
  FreeBlock block[2];
  const ImplicitElementPattern& p = elements_[e];
  const int count = static_cast<int>(p.blocks.size());
  for (int x = 0; x < count; ++x) MakeFreeBlock(free.body[x], rows, w, &block[x]);
  if (v_n) {
    // K J v_n per active row (a row of W = 0 has K = 0), then h^2 J^T K J v_n.
    double kjv[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    if (lin.rate_set) {
      for (int r = 0; r < 6; ++r) kjv[r] = lin.rate[r];
    } else {
      for (int x = 0; x < count; ++x) {
        AddFreeRowRates(rows, block[x], free.body[x].sign, v_n + block_offset_[p.blocks[x]], kjv);
      }
    }
    for (int r = 0; r < 6; ++r) kjv[r] *= h * h * lin.stiffness[r];
    for (int x = 0; x < count; ++x) {
      AddFreeTransposed(rows, block[x], free.body[x].sign, kjv, constant_.data() + block_offset_[p.blocks[x]]);
    }
  }
  for (int t = element_begin_[e]; t < element_begin_[e + 1]; ++t) {
    const Target& target = targets_[t];
    const int x = target.transpose ? target.b : target.a, y = target.transpose ? target.a : target.b;
    if (x == y) {
      AddFreeDiagonal(rows, block[x], values_.data() + target.offset);
      continue;
    }
    AddFreeProduct(rows, block[x], block[y], free.body[x].sign * free.body[y].sign,
                   values_.data() + slot_offset_[target.slot]);
  }
}

// J_a^T W J_b into the target's slot, one rank-1 update per active row.
void ImplicitSystem::AddRankOneTarget(const ImplicitElementLinearization& lin, const Target& target, int base,
                                      int columns, const double* w, const int* active, int count, int sa,
                                      int sb) {
  const int ca = element_column_[base + target.a], cb = element_column_[base + target.b];
  double* out = values_.data() + slot_offset_[target.slot];
  for (int i = 0; i < count; ++i) {
    const int r = active[i];
    const double* Ja = lin.J.data() + r * columns + ca;
    const double* Jb = lin.J.data() + r * columns + cb;
    if (sa == 6 && sb == 6) {  // free bodies: fixed sizes, rows in registers
      const double* first = target.transpose ? Jb : Ja;
      const double* second = target.transpose ? Ja : Jb;
      double wu[6];
      for (int x = 0; x < 6; ++x) wu[x] = w[r] * first[x];
      // A diagonal block: its lower triangle is all that is kept.
      AddOuterProduct6(wu, second, target.a == target.b, out);
      continue;
    }
    if (target.transpose) {  // the slot holds (b, a): sb x sa
      for (int y = 0; y < sb; ++y) {
        const double wy = w[r] * Jb[y];
        double* row = out + y * sa;
        for (int x = 0; x < sa; ++x) row[x] += wy * Ja[x];
      }
    } else {
      for (int x = 0; x < sa; ++x) {
        const double wx = w[r] * Ja[x];
        double* row = out + x * sb;
        for (int y = 0; y < sb; ++y) row[y] += wx * Jb[y];
      }
    }
  }
}

bool ImplicitSystem::Factor() {
  const int n = blocks();
  for (int b = 0; b < n; ++b) {
    double* a = values_.data() + slot_offset_[b];
    const double* m = mass_.data() + mass_offset_[b];
    const int size = block_size_[b] * block_size_[b];
    if (size == 36) {  // free bodies: rows in registers
      for (int i = 0; i < 36; i += 6) {
        Row6 row = Row6::Load(a + i);
        row.Add(Row6::Load(m + i));
        row.Store(a + i);
      }
      continue;
    }
    for (int i = 0; i < size; ++i) a[i] += m[i];
  }
  for (int k = 0; k < n; ++k) {
    const int K = order_[k];
    const int s = block_size_[K];
    double* L = values_.data() + slot_offset_[K];
    double* inverse = inverse_diagonal_.data() + block_offset_[K];
    if (!(s == 6 ? FactorDiagonal<6>(s, L, inverse) : FactorDiagonal<0>(s, L, inverse))) return false;
    // L_jk^T = L_kk^-1 A_kj (the slot holds A_kj = A_jk^T, s x rows).
    for (int q = column_begin_[k]; q < column_begin_[k + 1]; ++q) {
      const int cols = block_size_[column_row_[q]];
      double* B = values_.data() + slot_offset_[column_slot_[q]];
      if (cols == 6 && s == 6) {
        ForwardSubstituteRows<6, 6>(s, cols, L, inverse, B);  // free bodies: fixed sizes, unrolled
      } else {
        ForwardSubstituteRows<0, 0>(s, cols, L, inverse, B);
      }
    }
    // Schur complement: A_ij -= L_ik L_jk^T, from the stored L_ik^T, L_jk^T: a diagonal target
    // A_ii -= (L_ik^T)^T L_ik^T (its lower triangle is all that is read); an off-diagonal one is
    // stored as A_ij^T = A_ji -= (L_jk^T)^T L_ik^T.
    for (int u = update_begin_[k]; u < update_begin_[k + 1]; ++u) {
      const Update& up = updates_[u];
      double* T = values_.data() + slot_offset_[up.target];
      const double* left = values_.data() + slot_offset_[up.left];
      const double* right = values_.data() + slot_offset_[up.right];
      const bool diagonal = up.left == up.right;
      if (up.rows == 6 && up.cols == 6 && up.inner == 6) {  // free bodies: fixed sizes, unrolled
        if (diagonal) {
          SubtractTransposedProducts<6, 6, 6, true>(6, 6, 6, left, left, T);
        } else {
          SubtractTransposedProducts<6, 6, 6, false>(6, 6, 6, right, left, T);
        }
      } else if (diagonal) {
        SubtractTransposedProducts<0, 0, 0, true>(up.rows, up.rows, up.inner, left, left, T);
      } else {
        SubtractTransposedProducts<0, 0, 0, false>(up.cols, up.rows, up.inner, right, left, T);
      }
    }
  }
  return true;
}

void ImplicitSystem::MultiplyMass(const double* x, double* y) const {
  for (int b = 0; b < blocks(); ++b) {
    const int s = block_size_[b], o = block_offset_[b];
    const double* m = mass_.data() + mass_offset_[b];
    if (s == 6) {
      // A free body: M symmetric, y = sum_j x_j M_j (M's rows, contiguous; each y_i the row form's
      // sum in the same order).
      Row6 sum = Row6::Zero();
      for (int j = 0; j < 6; ++j) sum.AddScaled(x[o + j], Row6::Load(m + j * 6));
      sum.Store(y + o);
      continue;
    }
    for (int i = 0; i < s; ++i) {
      double sum = 0.0;
      for (int j = 0; j < s; ++j) sum += m[i * s + j] * x[o + j];
      y[o + i] = sum;
    }
  }
}

void ImplicitSystem::DenseMatrix(double* A) const {
  std::fill(A, A + static_cast<size_t>(dofs_) * dofs_, 0.0);
  // Diagonal blocks: their lower triangles (the upper ones are not kept), mirrored.
  for (int b = 0; b < blocks(); ++b) {
    const int s = block_size_[b], o = block_offset_[b];
    const double* v = values_.data() + slot_offset_[b];
    const double* m = mass_.data() + mass_offset_[b];
    for (int i = 0; i < s; ++i) {
      for (int j = 0; j <= i; ++j) {
        A[(o + i) * dofs_ + o + j] = v[i * s + j] + m[i * s + j];
        A[(o + j) * dofs_ + o + i] = v[i * s + j] + m[i * s + j];
      }
    }
  }
  // Off-diagonal slots: the slot of (row j, column K) holds A_Kj = A_jK^T (s x rows).
  for (int k = 0; k < blocks(); ++k) {
    const int K = order_[k], s = block_size_[K], oK = block_offset_[K];
    for (int q = column_begin_[k]; q < column_begin_[k + 1]; ++q) {
      const int j = column_row_[q], rows = block_size_[j], oj = block_offset_[j];
      const double* v = values_.data() + slot_offset_[column_slot_[q]];
      for (int y = 0; y < s; ++y) {
        for (int x = 0; x < rows; ++x) {
          A[(oj + x) * dofs_ + oK + y] = v[y * rows + x];
          A[(oK + y) * dofs_ + oj + x] = v[y * rows + x];
        }
      }
    }
  }
}

void ImplicitSystem::Solve(const double* dv_exp, double* dv) {
  double* x = scratch_.data();
  // Right-hand side of (I.1) / (I.2): M dv_exp - h^2 K_q v_n (zero constant for I.2).
  MultiplyMass(dv_exp, x);
  for (int i = 0; i < dofs_; ++i) x[i] -= constant_[i];
  const int n = blocks();
  // L y = x.
  for (int k = 0; k < n; ++k) {
    const int K = order_[k], s = block_size_[K];
    const double* L = values_.data() + slot_offset_[K];
    const double* inverse = inverse_diagonal_.data() + block_offset_[K];
    double* xk = x + block_offset_[K];
    if (s == 6) {
      ForwardSubstitute<6>(s, L, inverse, xk);
    } else {
      ForwardSubstitute<0>(s, L, inverse, xk);
    }
    // x_j -= L_jk x_k (the slot holds L_jk^T, s x cols).
    for (int q = column_begin_[k]; q < column_begin_[k + 1]; ++q) {
      const int j = column_row_[q], cols = block_size_[j];
      const double* B = values_.data() + slot_offset_[column_slot_[q]];
      if (cols == 6 && s == 6) {
        SubtractTransposedProduct<6, 6>(s, cols, B, xk, x + block_offset_[j]);
      } else {
        SubtractTransposedProduct<0, 0>(s, cols, B, xk, x + block_offset_[j]);
      }
    }
  }
  // L^T x = y.
  for (int k = n - 1; k >= 0; --k) {
    const int K = order_[k], s = block_size_[K];
    const double* L = values_.data() + slot_offset_[K];
    const double* inverse = inverse_diagonal_.data() + block_offset_[K];
    double* xk = x + block_offset_[K];
    // x_k -= L_jk^T x_j.
    for (int q = column_begin_[k]; q < column_begin_[k + 1]; ++q) {
      const int j = column_row_[q], cols = block_size_[j];
      const double* B = values_.data() + slot_offset_[column_slot_[q]];
      if (cols == 6 && s == 6) {
        SubtractProduct<6, 6>(s, cols, B, x + block_offset_[j], xk);
      } else {
        SubtractProduct<0, 0>(s, cols, B, x + block_offset_[j], xk);
      }
    }
    if (s == 6) {
      BackSubstitute<6>(s, L, inverse, xk);
    } else {
      BackSubstitute<0>(s, L, inverse, xk);
    }
  }
  std::copy(x, x + dofs_, dv);
}

}  // namespace biomorph
