#include "controller/distribution/banded_null_basis.h"

#include "controller/linalg/axpy.h"
#include "controller/linalg/small_cholesky.h"

#include <algorithm>
#include <cmath>

namespace biomorph::internal {
namespace {

using Index = Eigen::Index;

// Rank decisions against a matrix's scale: kept above kKeep, dropped at or below kDrop, and no
// decision in between (the caller falls back to the orthonormal basis).
constexpr double kKeep = 1e-8;
constexpr double kDrop = 1e-12;
// Smallest pivot of a tendon direction's projection (N_b's Gram matrix), against its unit length:
// the orthonormal fast path's 1e-5 on the motors' projections.
constexpr double kTendonPivot = 1e-5;
// Residual of a grasp force's balance in the hub, against the group's loads.
constexpr double kBalance = 1e-8;
// Smallest pivot ratio of the window's and of U's Gram factors (condition numbers up to 1e8, 1e12).
constexpr double kWindowPivotRatio = 1e-7;
constexpr double kGramPivotRatio = 1e-6;

double Dot(const double* a, const double* b, Index n) {
  double sum = 0.0;
  for (Index k = 0; k < n; ++k) sum += a[k] * b[k];
  return sum;
}

// q <- q - Q Q^T q twice (classical Gram-Schmidt, reorthogonalised; Q: n x k, leading dimension
// ldq, orthonormal columns); returns |q|.
double ProjectOut(const double* Q, Index ldq, Index k, double* q, Index n) {
  for (int pass = 0; pass < 2 && k > 0; ++pass) {
    for (Index c = 0; c < k; ++c) SubtractScaled(Dot(Q + c * ldq, q, n), Q + c * ldq, q, n);
  }
  return std::sqrt(Dot(q, q, n));
}
double ProjectOut(const Eigen::Ref<const Eigen::MatrixXd>& Q, Eigen::Ref<Eigen::VectorXd> q) {
  return ProjectOut(Q.data(), Q.outerStride(), Q.cols(), q.data(), q.size());
}

// V (n x n, contiguous) orthogonal, its first *rank columns an orthonormal basis of the row space
// of C (p x n), the others of null(C): the column-pivoted Householder QR of C^T, its rank the
// number of remaining column norms above kKeep * scale (false when one lies in (kDrop, kKeep]
// times scale), V its orthogonal factor. work: at least n (p + 2) doubles.
bool SplitRowSpace(const Eigen::Ref<const Eigen::MatrixXd>& C, double scale, double* V, Index* rank, double* work) {
  const Index p = C.rows(), n = C.cols();
  double* A = work;              // n x p: C^T, reduced in place (reflector k in column k, rows k..)
  double* beta = work + n * p;   // the reflectors' 2 / |v|^2
  for (Index c = 0; c < p; ++c) {
    for (Index a = 0; a < n; ++a) A[c * n + a] = C(c, a);
  }
  Index k = 0;
  for (; k < std::min(n, p); ++k) {
    Index j = k;
    double best = -1.0;
    for (Index c = k; c < p; ++c) {
      const double norm2 = Dot(A + c * n + k, A + c * n + k, n - k);
      if (norm2 > best) {
        best = norm2;
        j = c;
      }
    }
    best = std::sqrt(best);
    if (best <= kDrop * scale) break;
    if (best <= kKeep * scale) return false;
    if (j != k) std::swap_ranges(A + j * n, A + (j + 1) * n, A + k * n);
    double* v = A + k * n + k;  // v = x - alpha e_1, alpha = -sign(x_1) |x|
    const double alpha = v[0] > 0.0 ? -best : best;
    v[0] -= alpha;
    beta[k] = 2.0 / Dot(v, v, n - k);
    for (Index c = k + 1; c < p; ++c) {
      double* x = A + c * n + k;
      SubtractScaled(beta[k] * Dot(v, x, n - k), v, x, n - k);
    }
  }
  *rank = k;
  // V = H_0 ... H_{k-1} I, the reflectors applied from the last.
  std::fill(V, V + n * n, 0.0);
  for (Index c = 0; c < n; ++c) V[c * n + c] = 1.0;
  for (Index r = k - 1; r >= 0; --r) {
    const double* v = A + r * n + r;
    for (Index c = 0; c < n; ++c) {
      double* x = V + c * n + r;
      SubtractScaled(beta[r] * Dot(v, x, n - r), v, x, n - r);
    }
  }
  return true;
}

}  // namespace

BandedNullBasis::BandedNullBasis(Index m, Index nv)
    : m_(m),
      nv_(nv),
      h_(std::max<Index>(m - nv, 0)),
      group_of_row_(m),
      rows_of_group_(m),
      tendon_row_(m),
      n_store_(m * m),
      v_store_(m * m),
      w_store_(m * m),
      D_(nv, m),
      Y_(m, nv),
      C_(nv, m),
      Qc_(nv, nv),
      Qw_(nv, nv),
      M_(nv, m),
      Mq_(nv, m),
      Gm_(nv, nv),
      A_(m, m),
      X_(m, m),
      product_(m, m),
      split_(m, std::max(m, nv)),
      U_(m, h_),
      column_begin_(m),
      column_end_(m),
      gram_(h_, h_),
      gram_llt_(h_) {
  groups_.reserve(static_cast<size_t>(nv + 1));
}

bool BandedNullBasis::BuildGroups(const PermutedRows& rows, Index block_count) {
  // Group of each row: its block's, or block_count for the rows on the hub alone.
  groups_.assign(static_cast<size_t>(block_count + 1), Group{});
  for (Index i = 0; i < m_; ++i) {
    const bool on_block = rows.segment_end[i] > rows.segment_begin[i];
    const int g = on_block ? rows.block_of_position[rows.segment_begin[i]] : static_cast<int>(block_count);
    if (!on_block && i < rows.first_tendon) return false;  // a contact on the hub alone (e.g. the object on a static body)
    group_of_row_(i) = g;
    ++groups_[g].row_count;
    if (i >= rows.first_tendon) ++groups_[g].tendons;
  }
  Index begin = 0, n_offset = 0, v_offset = 0;
  for (Group& g : groups_) {
    g.row_begin = begin;
    begin += g.row_count;
    g.n_offset = n_offset;
    n_offset += g.row_count * g.tendons;
    g.v_offset = v_offset;
    v_offset += g.tendons * g.tendons;
    g.row_count = 0;  // refilled below as the rows are placed
  }
  for (Group& g : groups_) g.tendons = 0;  // likewise
  for (Index i = 0; i < m_; ++i) {
    Group& g = groups_[group_of_row_(i)];
    if (i >= rows.first_tendon) tendon_row_(g.row_begin + g.tendons++) = static_cast<int>(g.row_count);
    rows_of_group_(g.row_begin + g.row_count++) = static_cast<int>(i);
  }
  return true;
}

bool BandedNullBasis::BlockNullSpace(const PermutedRows& rows, const BlockArrowCholesky& arrow, Index begin,
                                     Index end, Group& group) {
  const Index d = end - begin, nt = group.tendons, nr = group.row_count;
  if (nr - d != nt) return false;  // the tendons do not parametrise null(B_b^T)
  if (nt == 0) return true;
  const Eigen::MatrixXd& B = *rows.rows;
  // Y = S_b^-1 B_b^T X_b (the tendon rows of B_b, through chol(S_b)), held transposed (Yt: nt x d,
  // column p the right-hand sides' entries at coordinate p), so each step of the substitutions is
  // one axpy across every right-hand side.
  auto Yt = Y_.topLeftCorner(nt, d);
  Yt.setZero();
  for (Index t = 0; t < nt; ++t) {
    const int i = rows_of_group_(group.row_begin + tendon_row_(group.row_begin + t));
    for (int p = rows.segment_begin[i]; p < rows.segment_end[i]; ++p) Yt(t, p - begin) = B(p, i);
  }
  const Eigen::MatrixXd& L = arrow.matrixL();  // chol(S_b) at (begin, begin)
  const Index ld = L.outerStride(), ldy = Y_.outerStride();
  double* y = Yt.data();
  for (Index k = 0; k < d; ++k) {  // L Z = Y, row k of L: z_k = (y_k - sum_{j<k} L_kj z_j) / L_kk
    const double* l = L.data() + begin * ld + begin + k;
    double* yk = y + k * ldy;
    SubtractCombination(l, ld, y, ldy, k, yk, nt);
    for (Index t = 0; t < nt; ++t) yk[t] /= l[k * ld];
  }
  for (Index k = d - 1; k >= 0; --k) {  // L^T Y = Z, column k of L
    const double* l = L.data() + (begin + k) * ld + begin;
    double* yk = y + k * ldy;
    SubtractCombination(l + k + 1, 1, y + (k + 1) * ldy, ldy, d - k - 1, yk, nt);
    for (Index t = 0; t < nt; ++t) yk[t] /= l[k];
  }
  // N = X_b - B_b Y, row by row over each row's block segment.
  auto Ng = N(group);
  Ng.setZero();
  for (Index r = 0; r < nr; ++r) {
    const int i = rows_of_group_(group.row_begin + r);
    double* n = Ng.row(r).data();
    const int lo = rows.segment_begin[i];
    SubtractCombination(&B(lo, i), 1, y + (lo - begin) * ldy, ldy, rows.segment_end[i] - lo, n, nt);
  }
  for (Index t = 0; t < nt; ++t) Ng(tendon_row_(group.row_begin + t), t) += 1.0;
  // Every tendon direction keeps a projection: N's Gram matrix (the tendon rows of N) is
  // positive definite.
  auto gram = split_.topLeftCorner(nt, nt);
  gram.noalias() = Ng.transpose().lazyProduct(Ng);
  return SmallCholeskyInPlace(gram, kTendonPivot);
}

void BandedNullBasis::AddDrives(const Group& g, const Eigen::Ref<const Eigen::MatrixXd>& A, Index column) {
  const Index count = A.cols();
  auto P = product_.topLeftCorner(g.row_count, count);
  P.noalias() = W(g).leftCols(g.drives).lazyProduct(A);
  for (Index r = 0; r < g.row_count; ++r) U_.row(rows_of_group_(g.row_begin + r)).segment(column, count) += P.row(r);
}

bool BandedNullBasis::Compute(const PermutedRows& rows, const BlockArrowCholesky& arrow, const Index* block_ends,
                              Index block_count) {
  const Index hub0 = block_count > 0 ? block_ends[block_count - 1] : 0;
  nh_ = nv_ - hub0;
  if (!BuildGroups(rows, block_count)) return false;
  const Eigen::MatrixXd& B = *rows.rows;
  // Each group's null space N and its split into drives and local forces by C = H N: W = N V.
  Index d_offset = 0;
  for (Index b = 0; b <= block_count; ++b) {
    Group& g = groups_[b];
    if (b < block_count) {
      if (!BlockNullSpace(rows, arrow, b > 0 ? block_ends[b - 1] : 0, block_ends[b], g)) return false;
    } else {
      N(g).setIdentity();  // tendons on the hub alone: each is free of every block
    }
    const Index nt = g.tendons, nr = g.row_count;
    // C = H_b^T N over the rows on the hub (H_b: the group's rows' hub segments).
    auto C = C_.topLeftCorner(nh_, nt);
    C.setZero();
    const auto Ng = N(g);
    for (Index r = 0; r < nr && nt > 0; ++r) {
      const int i = rows_of_group_(g.row_begin + r);
      for (int p = rows.hub_begin[i]; p < rows.hub_end[i]; ++p) C.row(p - hub0) += B(p, i) * Ng.row(r);
    }
    double scale = 0.0;
    for (Index k = 0; k < nh_; ++k) scale = std::max(scale, C.row(k).norm());
    Index rank = 0;
    if (!SplitRowSpace(C, scale, V(g).data(), &rank, split_.data())) return false;
    g.drives = rank;
    g.d_offset = d_offset;
    if (nt > 0) {
      D_.middleCols(d_offset, rank).topRows(nh_).noalias() = C.lazyProduct(V(g).leftCols(rank));
      W(g).noalias() = N(g).lazyProduct(V(g));
    }
    d_offset += rank;
  }
  if (!GraspForces()) return false;
  // Each row's columns: its group's own, and the grasp forces of the later groups it balances.
  const Index count = static_cast<Index>(groups_.size());
  for (Index gi = 0; gi < count; ++gi) {
    const Group& g = groups_[gi];
    const Index own_end = g.local_begin + g.tendons - g.drives;
    Index begin = own_end > g.grasp_begin ? g.grasp_begin : m_, end = own_end > g.grasp_begin ? own_end : 0;
    for (Index later = gi + 1; later < count; ++later) {
      const Group& l = groups_[later];
      if (l.grasp_count == 0 || l.window_first > gi) continue;
      begin = std::min(begin, l.grasp_begin);
      end = std::max(end, l.grasp_begin + l.grasp_count);
    }
    if (end <= begin) begin = end = 0;
    for (Index r = 0; r < g.row_count; ++r) {
      const int i = rows_of_group_(g.row_begin + r);
      column_begin_(i) = static_cast<int>(begin);
      column_end_(i) = static_cast<int>(end);
    }
  }
  // U's Gram matrix (lower triangle), group by group over the group's columns: its rows gathered
  // (row-major, contiguous), each column of the triangle one combination of them.
  gram_.setZero();
  for (const Group& g : groups_) {
    if (g.row_count == 0) continue;
    const int b = column_begin_(rows_of_group_(g.row_begin)), w = column_end_(rows_of_group_(g.row_begin)) - b;
    if (w <= 0) continue;
    double* rows_g = split_.data();  // row_count x w, row-major
    for (Index r = 0; r < g.row_count; ++r) {
      const double* u = U_.row(rows_of_group_(g.row_begin + r)).data() + b;
      std::copy(u, u + w, rows_g + r * w);
    }
    for (int c = 0; c < w; ++c) AddCombination(rows_g + c, w, rows_g + c, w, g.row_count, &gram_(b + c, b + c), w - c);
  }
  for (Index c = 0; c < h_; ++c) {  // the upper triangle from the lower
    for (Index r = c + 1; r < h_; ++r) gram_(c, r) = gram_(r, c);
  }
  if (h_ == 0) return true;
  gram_llt_.compute(gram_);
  if (gram_llt_.info() != Eigen::Success) return false;
  const auto diagonal = gram_llt_.matrixLLT().diagonal();
  return diagonal.minCoeff() > kGramPivotRatio * diagonal.maxCoeff();
}

bool BandedNullBasis::GraspForces() {
  U_.setZero();
  Index column = 0, rc = 0;  // U's next column; the span of the hub loads so far (Qc's columns)
  const Index count = static_cast<Index>(groups_.size());
  for (Index gi = 0; gi < count; ++gi) {
    Group& g = groups_[gi];
    const Index r = g.drives;
    g.grasp_begin = column;
    g.grasp_count = 0;
    g.window_first = gi;
    if (r > 0) {
      const auto Dg = D_.middleCols(g.d_offset, r).topRows(nh_);
      double scale = 0.0;
      for (Index k = 0; k < r; ++k) scale = std::max(scale, Dg.col(k).norm());
      // The drives' combinations a whose load lies in the span so far (A's columns rank..r-1);
      // the others widen the span.
      auto Vp = Eigen::Map<Eigen::MatrixXd>(A_.data(), r, r);
      Index rank = 0;
      auto Dp = C_.topLeftCorner(nh_, r);
      Dp = Dg;
      for (Index k = 0; k < r; ++k) ProjectOut(Qc_.leftCols(rc).topRows(nh_), Dp.col(k));
      if (!SplitRowSpace(Dp, scale, Vp.data(), &rank, split_.data())) return false;
      const Index fresh = r - rank;
      const Index rc_before = rc;
      for (Index k = 0; k < rank; ++k) {  // widen the span by Dp's range
        auto q = Qc_.col(rc);
        q.head(nh_).noalias() = Dp * Vp.col(k);
        const double norm = ProjectOut(Qc_.leftCols(rc).topRows(nh_), q.head(nh_));
        if (!(norm > kDrop * scale)) return false;
        q.head(nh_) /= norm;
        ++rc;
      }
      if (fresh > 0) {
        // The window: the nearest earlier groups whose loads span what all earlier ones span, and
        // span it well (the least-norm balance's Gram matrix within kWindowPivotRatio): one more
        // group while it does not.
        Index qw = 0, cw = 0, w = gi - 1;
        auto add_group = [&](const Group& l) {
          for (Index k = 0; k < l.drives; ++k) {
            const auto d = D_.col(l.d_offset + k).head(nh_);
            M_.col(cw++).head(nh_) = d;
            if (qw == rc_before) continue;  // the span is reached: the rest only join M
            auto q = Qw_.col(qw).head(nh_);
            q = d;
            const double norm = ProjectOut(Qw_.leftCols(qw).topRows(nh_), q);
            if (norm > kKeep * d.norm()) {
              q /= norm;
              ++qw;
            }
          }
        };
        auto Gm = Gm_.topLeftCorner(rc_before, rc_before);
        for (;;) {
          for (; qw < rc_before; --w) {
            if (w < 0) return false;
            add_group(groups_[w]);
          }
          // Least-norm balance x = -M^T (M M^T)^-1 D_g a within the span (M = Qw Mq).
          Mq_.topLeftCorner(qw, cw).noalias() = Qw_.topLeftCorner(nh_, qw).transpose().lazyProduct(M_.topLeftCorner(nh_, cw));
          const auto Mq = Mq_.topLeftCorner(qw, cw);
          Gm.noalias() = Mq.lazyProduct(Mq.transpose());
          double largest = 0.0;
          for (Index k = 0; k < qw; ++k) largest = std::max(largest, Gm(k, k));
          if (SmallCholeskyInPlace(Gm, kWindowPivotRatio * std::sqrt(largest))) break;
          if (w < 0) return false;
          add_group(groups_[w--]);
        }
        g.window_first = w + 1;
        const auto M = M_.topLeftCorner(nh_, cw);
        const auto Qw = Qw_.topLeftCorner(nh_, qw);
        const auto Mq = Mq_.topLeftCorner(qw, cw);
        // All the fresh combinations at once: loads D_g A, z = (Mq Mq^T)^-1 Qw^T loads, x = -Mq^T z.
        const auto fresh_a = Vp.rightCols(fresh);
        auto loads = C_.topLeftCorner(nh_, fresh);
        loads.noalias() = Dg.lazyProduct(fresh_a);
        auto Z = Y_.topLeftCorner(qw, fresh);
        Z.noalias() = Qw.transpose().lazyProduct(loads);
        for (Index a = 0; a < fresh; ++a) SmallCholeskySolve(Gm, Z.col(a));
        auto X = X_.topLeftCorner(cw, fresh);
        X.noalias() = -Mq.transpose().lazyProduct(Z);
        loads.noalias() += M.lazyProduct(X);
        for (Index a = 0; a < fresh; ++a) {
          if (!(loads.col(a).norm() <= kBalance * scale)) return false;
        }
        AddDrives(g, fresh_a, column);
        Index offset = 0;  // X's rows: the window's groups from the nearest back
        for (Index l = gi - 1; l >= g.window_first; --l) {
          const Group& wg = groups_[l];
          if (wg.drives > 0) AddDrives(wg, X.middleRows(offset, wg.drives), column);
          offset += wg.drives;
        }
        column += fresh;
        g.grasp_count = fresh;
      }
    }
    // The local forces N V_n: no load on the hub.
    g.local_begin = column;
    const Index local = g.tendons - r;
    if (local > 0) {
      const auto forces = W(g).rightCols(local);
      for (Index k = 0; k < g.row_count; ++k) {
        const Index i = rows_of_group_(g.row_begin + k);
        for (Index c = 0; c < local; ++c) U_(i, column + c) = forces(k, c);
      }
    }
    column += local;
  }
  return column == h_ && rc == nh_;
}

void BandedNullBasis::Coordinates(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> y) const {
  y.setZero();
  for (Index i = 0; i < m_; ++i) {
    const int b = column_begin_(i), w = column_end_(i) - b;
    if (w > 0) y.segment(b, w) += v(i) * U_.row(i).segment(b, w).transpose();
  }
  if (h_ > 0) gram_llt_.solveInPlace(y);
}

}  // namespace biomorph::internal
