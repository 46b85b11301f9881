// detail::solve4 (the 4x4 midway / warm polish solve of
// superquadric_contact.hpp) against an independent reference: the same
// system solved in long double by Gaussian elimination with complete
// pivoting. Systems are built as M = U diag(s) V^T with random orthogonal
// U, V (Householder products), so the 2-norm condition number is known,
// plus the bordered form the midway system has (symmetric 3x3 block,
// gradient border, M[3][3] = 0).
// Bound: partial pivoting is backward stable with growth <= 2^(n-1) = 8 for
// n = 4 (Golub & Van Loan, Matrix Computations, 3.4.6), so the forward error
// is <= cond * n^2 * 8 * eps ~ 128 cond eps; the test uses 256 cond eps.
#include <gtest/gtest.h>
#include <sqdem/contact/superquadric_contact.hpp>

#include <cmath>
#include <random>

namespace sqdem::contact {
namespace {

// Random orthogonal 4x4: product of three Householder reflections.
void random_orthogonal(std::mt19937_64& rng, double Q[4][4]) {
  std::normal_distribution<double> N(0.0, 1.0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) Q[i][j] = i == j ? 1.0 : 0.0;
  for (int k = 0; k < 3; ++k) {
    double v[4], vv = 0.0;
    for (double& x : v) {
      x = N(rng);
      vv += x * x;
    }
    for (int i = 0; i < 4; ++i) {  // Q <- Q (I - 2 v v^T / v.v)
      double qv = 0.0;
      for (int j = 0; j < 4; ++j) qv += Q[i][j] * v[j];
      for (int j = 0; j < 4; ++j) Q[i][j] -= 2.0 * qv * v[j] / vv;
    }
  }
}

// Long double Gaussian elimination with complete pivoting (the reference).
void reference_solve(const double M[4][4], const double r[4], long double y[4]) {
  long double A[4][4], b[4];
  int col[4] = {0, 1, 2, 3};
  for (int i = 0; i < 4; ++i) {
    b[i] = r[i];
    for (int j = 0; j < 4; ++j) A[i][j] = M[i][j];
  }
  for (int c = 0; c < 4; ++c) {
    int pi = c, pj = c;
    for (int i = c; i < 4; ++i)
      for (int j = c; j < 4; ++j)
        if (std::fabs(A[i][j]) > std::fabs(A[pi][pj])) {
          pi = i;
          pj = j;
        }
    for (int j = 0; j < 4; ++j) std::swap(A[c][j], A[pi][j]);
    std::swap(b[c], b[pi]);
    for (int i = 0; i < 4; ++i) std::swap(A[i][c], A[i][pj]);
    std::swap(col[c], col[pj]);
    for (int i = c + 1; i < 4; ++i) {
      const long double f = A[i][c] / A[c][c];
      for (int j = c; j < 4; ++j) A[i][j] -= f * A[c][j];
      b[i] -= f * b[c];
    }
  }
  long double z[4];
  for (int c = 3; c >= 0; --c) {
    long double s = b[c];
    for (int j = c + 1; j < 4; ++j) s -= A[c][j] * z[j];
    z[c] = s / A[c][c];
  }
  for (int c = 0; c < 4; ++c) y[col[c]] = z[c];
}

double relative_error(const double y[4], const long double ref[4]) {
  long double e = 0.0L, n = 0.0L;
  for (int i = 0; i < 4; ++i) {
    e += (y[i] - ref[i]) * (y[i] - ref[i]);
    n += ref[i] * ref[i];
  }
  return static_cast<double>(std::sqrt(e / n));
}

TEST(Solve4, MatchesLongDoubleReferenceOverConditionNumbers) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  constexpr double eps = 2.220446049250313e-16;
  for (double cond : {1.0, 1e2, 1e5, 1e8, 1e11}) {
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
      double P[4][4], Q[4][4], M[4][4], r[4];
      random_orthogonal(rng, P);
      random_orthogonal(rng, Q);
      // Singular values log-spaced from 1 to 1/cond, at a random overall scale.
      const double scale = std::pow(10.0, 6.0 * U(rng));
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          double s = 0.0;
          for (int m = 0; m < 4; ++m) s += P[i][m] * std::pow(cond, -m / 3.0) * Q[j][m];
          M[i][j] = scale * s;
        }
      for (double& x : r) x = U(rng);
      long double ref[4];
      reference_solve(M, r, ref);
      ASSERT_TRUE(detail::solve4(M, r)) << "cond " << cond;
      const double e = relative_error(r, ref);
      worst = std::max(worst, e);
      ASSERT_LE(e, 256.0 * cond * eps) << "cond " << cond << " system " << k;
    }
    std::printf("cond %.0e: worst relative error %.2e (bound %.2e)\n", cond, worst, 256.0 * cond * eps);
  }
}

// The midway system's shape: [[H, g_B], [(g_A - g_B)^T, 0]], H symmetric
// positive semi-definite (sum of two gauge Hessians), the border O(1).
// Its zero diagonal entry forces a row exchange, which is what the pivoting
// must get right; and its conditioning spans the flat-face cases (one
// curvature eigenvalue down to 1e-8 of the others).
TEST(Solve4, BorderedMidwaySystem) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> U(-1.0, 1.0), E(-8.0, 0.0);
  double worst_scaled = 0.0;
  for (int k = 0; k < 20000; ++k) {
    double P[4][4], M[4][4], r[4];
    random_orthogonal(rng, P);  // random directions for the curvature frame below
    double l[3] = {1.0, std::pow(10.0, E(rng)), std::pow(10.0, E(rng))};
    // H = V diag(l) V^T with V an orthonormal 3x3 frame (Gram-Schmidt of P's first three columns).
    double V[3][3];
    for (int c = 0; c < 3; ++c) {
      double v[3] = {P[0][c], P[1][c], P[2][c]};
      for (int d = 0; d < c; ++d) {
        const double p = v[0] * V[0][d] + v[1] * V[1][d] + v[2] * V[2][d];
        for (int i = 0; i < 3; ++i) v[i] -= p * V[i][d];
      }
      const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      for (int i = 0; i < 3; ++i) V[i][c] = v[i] / n;
    }
    const double ga[3] = {U(rng), U(rng), U(rng)}, gb[3] = {U(rng), U(rng), U(rng)};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        M[i][j] = l[0] * V[i][0] * V[j][0] + l[1] * V[i][1] * V[j][1] + l[2] * V[i][2] * V[j][2];
      M[i][3] = gb[i];
      M[3][i] = ga[i] - gb[i];
      r[i] = U(rng);
    }
    M[3][3] = 0.0;
    r[3] = U(rng);
    // Condition number from the reference: cond_inf = |M|_inf |M^-1|_inf,
    // with M^-1 from four reference solves.
    long double inv_norm = 0.0L;
    long double col[4][4];
    for (int c = 0; c < 4; ++c) {
      const double e[4] = {c == 0 ? 1.0 : 0.0, c == 1 ? 1.0 : 0.0, c == 2 ? 1.0 : 0.0, c == 3 ? 1.0 : 0.0};
      reference_solve(M, e, col[c]);
    }
    double m_norm = 0.0;
    for (int i = 0; i < 4; ++i) {
      long double row = 0.0L;
      double mrow = 0.0;
      for (int c = 0; c < 4; ++c) {
        row += std::fabs(col[c][i]);
        mrow += std::fabs(M[i][c]);
      }
      inv_norm = std::max(inv_norm, row);
      m_norm = std::max(m_norm, mrow);
    }
    const double cond = m_norm * static_cast<double>(inv_norm);
    long double ref[4];
    reference_solve(M, r, ref);
    ASSERT_TRUE(detail::solve4(M, r)) << "system " << k;
    const double e = relative_error(r, ref);
    worst_scaled = std::max(worst_scaled, e / (cond * 2.220446049250313e-16));
    ASSERT_LE(e, 256.0 * cond * 2.220446049250313e-16) << "system " << k << " cond " << cond;
  }
  std::printf("bordered: worst error / (cond eps) = %.2f (bound 256)\n", worst_scaled);
}

// Singular systems are reported, not solved: a zero column, and a rank-2
// matrix (two equal rows) whose elimination leaves an exact zero pivot.
TEST(Solve4, ReportsSingularSystems) {
  double Z[4][4] = {{1, 0, 2, 3}, {4, 0, 5, 6}, {7, 0, 8, 9}, {1, 0, 1, 1}};
  double rz[4] = {1, 2, 3, 4};
  EXPECT_FALSE(detail::solve4(Z, rz));
  double R[4][4] = {{1, 2, 3, 4}, {2, 4, 6, 8}, {1, 2, 3, 4}, {0, 1, 0, 1}};
  double rr[4] = {1, 2, 3, 4};
  EXPECT_FALSE(detail::solve4(R, rr));
  // And a regular system with every pivot exchange needed: exact solution (1, 2, 3, 4).
  double A[4][4] = {{0, 0, 0, 1}, {0, 0, 1, 0}, {0, 1, 0, 0}, {1, 0, 0, 0}};
  double ra[4] = {4, 3, 2, 1};
  ASSERT_TRUE(detail::solve4(A, ra));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(ra[i], i + 1.0);
}

}  // namespace
}  // namespace sqdem::contact
