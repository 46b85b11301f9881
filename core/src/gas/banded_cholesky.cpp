#include <sqdem/gas/banded_cholesky.hpp>

#include <algorithm>
#include <cmath>

namespace sqdem::gas {

void BandedCholesky::reset(std::size_t n, std::size_t bandwidth) {
  n_ = n;
  bw_ = std::min(bandwidth, n > 0 ? n - 1 : 0);
  dropped_ = 0;
  band_.assign(n_ * (bw_ + 1), 0.0);
}

void BandedCholesky::set_lower(std::size_t i, std::size_t j, double value) {
  if (j > i || i - j > bw_) {
    ++dropped_;
    return;
  }
  at(i, j) = value;
}

bool BandedCholesky::factor() {
  for (std::size_t i = 0; i < n_; ++i) {
    const std::size_t first = i > bw_ ? i - bw_ : 0;
    double* li = &band_[i * (bw_ + 1)];
    for (std::size_t j = first; j <= i; ++j) {
      // L(i,j) = (A(i,j) - sum_k L(i,k) L(j,k)) / L(j,j), k over both rows' bands.
      const double* lj = &band_[j * (bw_ + 1)];
      const std::size_t k0 = std::max(first, j > bw_ ? j - bw_ : std::size_t(0));
      double s = li[j + bw_ - i];
      for (std::size_t k = k0; k < j; ++k) s -= li[k + bw_ - i] * lj[k + bw_ - j];
      if (j == i) {
        if (!(s > 0.0)) return false;
        li[bw_] = std::sqrt(s);
      } else {
        li[j + bw_ - i] = s / lj[bw_];
      }
    }
  }
  return true;
}

void BandedCholesky::solve(double* x) const {
  // L y = x (row by row), then L^T x = y (column by column, so that both
  // passes read the rows contiguously).
  for (std::size_t i = 0; i < n_; ++i) {
    const std::size_t first = i > bw_ ? i - bw_ : 0;
    const double* li = &band_[i * (bw_ + 1)];
    double s = x[i];
    for (std::size_t k = first; k < i; ++k) s -= li[k + bw_ - i] * x[k];
    x[i] = s / li[bw_];
  }
  for (std::size_t i = n_; i-- > 0;) {
    const std::size_t first = i > bw_ ? i - bw_ : 0;
    const double* li = &band_[i * (bw_ + 1)];
    x[i] /= li[bw_];
    const double xi = x[i];
    for (std::size_t k = first; k < i; ++k) x[k] -= li[k + bw_ - i] * xi;
  }
}

}  // namespace sqdem::gas
