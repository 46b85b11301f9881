#pragma once
// Small fixed-size vector, matrix and quaternion types usable inside Kokkos
// kernels. Trivially copyable, no allocation, no exceptions.
#include <Kokkos_Core.hpp>
#include <cmath>

namespace sqdem {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  KOKKOS_INLINE_FUNCTION constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  KOKKOS_INLINE_FUNCTION double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  KOKKOS_INLINE_FUNCTION Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  KOKKOS_INLINE_FUNCTION Vec3& operator-=(const Vec3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  KOKKOS_INLINE_FUNCTION Vec3& operator*=(double s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
};

KOKKOS_INLINE_FUNCTION constexpr Vec3 operator+(const Vec3& a, const Vec3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
KOKKOS_INLINE_FUNCTION constexpr Vec3 operator-(const Vec3& a, const Vec3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
KOKKOS_INLINE_FUNCTION constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
KOKKOS_INLINE_FUNCTION constexpr Vec3 operator*(double s, const Vec3& a) {
  return {s * a.x, s * a.y, s * a.z};
}
KOKKOS_INLINE_FUNCTION constexpr Vec3 operator*(const Vec3& a, double s) {
  return {s * a.x, s * a.y, s * a.z};
}
KOKKOS_INLINE_FUNCTION constexpr Vec3 operator/(const Vec3& a, double s) {
  return {a.x / s, a.y / s, a.z / s};
}
KOKKOS_INLINE_FUNCTION constexpr double dot(const Vec3& a, const Vec3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
KOKKOS_INLINE_FUNCTION constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
KOKKOS_INLINE_FUNCTION double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
KOKKOS_INLINE_FUNCTION constexpr double norm2(const Vec3& a) { return dot(a, a); }
KOKKOS_INLINE_FUNCTION Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  return n > 0.0 ? a / n : Vec3{0.0, 0.0, 0.0};
}

// Row-major 3x3 matrix.
struct Mat3 {
  double m[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};

  KOKKOS_INLINE_FUNCTION static Mat3 identity() {
    Mat3 r;
    r.m[0][0] = r.m[1][1] = r.m[2][2] = 1.0;
    return r;
  }
  KOKKOS_INLINE_FUNCTION double operator()(int i, int j) const { return m[i][j]; }
  KOKKOS_INLINE_FUNCTION double& operator()(int i, int j) { return m[i][j]; }
  KOKKOS_INLINE_FUNCTION Vec3 row(int i) const { return {m[i][0], m[i][1], m[i][2]}; }
  KOKKOS_INLINE_FUNCTION Vec3 col(int j) const { return {m[0][j], m[1][j], m[2][j]}; }
};

KOKKOS_INLINE_FUNCTION Vec3 operator*(const Mat3& A, const Vec3& v) {
  return {A.m[0][0] * v.x + A.m[0][1] * v.y + A.m[0][2] * v.z,
          A.m[1][0] * v.x + A.m[1][1] * v.y + A.m[1][2] * v.z,
          A.m[2][0] * v.x + A.m[2][1] * v.y + A.m[2][2] * v.z};
}
// A^T v, i.e. world-to-body for a rotation matrix.
KOKKOS_INLINE_FUNCTION Vec3 transpose_times(const Mat3& A, const Vec3& v) {
  return {A.m[0][0] * v.x + A.m[1][0] * v.y + A.m[2][0] * v.z,
          A.m[0][1] * v.x + A.m[1][1] * v.y + A.m[2][1] * v.z,
          A.m[0][2] * v.x + A.m[1][2] * v.y + A.m[2][2] * v.z};
}
KOKKOS_INLINE_FUNCTION Mat3 operator*(const Mat3& A, const Mat3& B) {
  Mat3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      C.m[i][j] = A.m[i][0] * B.m[0][j] + A.m[i][1] * B.m[1][j] + A.m[i][2] * B.m[2][j];
  return C;
}
KOKKOS_INLINE_FUNCTION Mat3 transpose(const Mat3& A) {
  Mat3 T;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) T.m[i][j] = A.m[j][i];
  return T;
}

// Unit quaternion q = [q0, q1, q2, q3], scalar first (DESIGN.md conventions).
struct Quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;

  // Rotation about a unit axis by an angle (radians).
  KOKKOS_INLINE_FUNCTION static Quat from_axis_angle(const Vec3& axis, double angle) {
    const Vec3 u = normalized(axis);
    const double s = std::sin(0.5 * angle);
    return {std::cos(0.5 * angle), s * u.x, s * u.y, s * u.z};
  }
};

KOKKOS_INLINE_FUNCTION Quat operator*(const Quat& p, const Quat& q) {
  return {p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z, p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y,
          p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x, p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w};
}
// 1/sqrt(1 + e) for |e| <= 1e-6 (a unit vector or quaternion after a small
// turn or a product, |v|^2 = 1 + e): 1 - e/2 + 3e^2/8, within 5|e|^3/16 <=
// 3e-19, with no square root or division on the dependency chain. Callers
// check the range and normalise exactly outside it.
inline constexpr double kInverseRootSeriesRange = 1e-6;
KOKKOS_INLINE_FUNCTION constexpr double inverse_root_series(double e) { return 1.0 - e * (0.5 - 0.375 * e); }
KOKKOS_INLINE_FUNCTION Quat conjugate(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }
KOKKOS_INLINE_FUNCTION Quat normalized(const Quat& q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

// M(q) of the paper's eq. 10: maps body-frame vectors to the world frame.
KOKKOS_INLINE_FUNCTION Mat3 rotation_matrix(const Quat& q) {
  Mat3 M;
  M.m[0][0] = 1.0 - 2.0 * (q.y * q.y + q.z * q.z);
  M.m[0][1] = 2.0 * (q.x * q.y - q.w * q.z);
  M.m[0][2] = 2.0 * (q.x * q.z + q.w * q.y);
  M.m[1][0] = 2.0 * (q.x * q.y + q.w * q.z);
  M.m[1][1] = 1.0 - 2.0 * (q.x * q.x + q.z * q.z);
  M.m[1][2] = 2.0 * (q.y * q.z - q.w * q.x);
  M.m[2][0] = 2.0 * (q.x * q.z - q.w * q.y);
  M.m[2][1] = 2.0 * (q.y * q.z + q.w * q.x);
  M.m[2][2] = 1.0 - 2.0 * (q.x * q.x + q.y * q.y);
  return M;
}

}  // namespace sqdem
