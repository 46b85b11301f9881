#pragma once
// Cholesky factorisation A = L L^T of a symmetric positive definite band
// matrix (entries only where |i - j| <= bandwidth), in row-band storage, and
// the solve with it. The gas pressure solver uses it as the exact solver of
// each rank's block of the 7-point operator on grids whose planes are small
// (bandwidth = nx ny for the i-fastest cell order): factor n bw^2 / 2
// multiply-adds, solve 2 n bw, no setup structures beyond the band.
#include <cstddef>
#include <vector>

namespace sqdem::gas {

class BandedCholesky {
 public:
  // Starts a factorisation of an n x n matrix of the given bandwidth: all
  // entries zero until add() sets them.
  void reset(std::size_t n, std::size_t bandwidth);
  // Sets A(i, j) for j <= i, i - j <= bandwidth (the lower triangle; the
  // upper one is its mirror). Entries outside the band are ignored and
  // reported by dropped_entries().
  void set_lower(std::size_t i, std::size_t j, double value);
  // Factorises in place. False (and the factor unusable) when a pivot is not
  // positive: the matrix is not positive definite.
  bool factor();
  // x <- A^{-1} x with the factor.
  void solve(double* x) const;

  std::size_t size() const { return n_; }
  std::size_t bandwidth() const { return bw_; }
  std::size_t dropped_entries() const { return dropped_; }

 private:
  // Row i holds L(i, i - bw .. i) at band_[i * (bw + 1) + (j - i + bw)].
  double& at(std::size_t i, std::size_t j) { return band_[i * (bw_ + 1) + (j + bw_ - i)]; }
  double at(std::size_t i, std::size_t j) const { return band_[i * (bw_ + 1) + (j + bw_ - i)]; }
  std::size_t n_ = 0, bw_ = 0, dropped_ = 0;
  std::vector<double> band_;
};

}  // namespace sqdem::gas
