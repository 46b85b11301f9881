#pragma once
// Carlson symmetric elliptic integrals (host side), by the duplication
// algorithm of B. C. Carlson, "Numerical computation of real or complex
// elliptic integrals", Numer. Algorithms 10 (1995) 13-26; definitions and
// the R_G reduction from DLMF sec. 19.16 and eq. 19.21.10. Relative accuracy
// ~1e-15 for the argument ranges used here.

namespace sqdem::geometry {

// R_F(x,y,z) = 1/2 int_0^inf dt / sqrt((t+x)(t+y)(t+z)); x, y, z >= 0, at most one 0.
double carlson_rf(double x, double y, double z);
// R_D(x,y,z) = 3/2 int_0^inf dt / ((t+z) sqrt((t+x)(t+y)(t+z))); x, y >= 0 (not both 0), z > 0.
double carlson_rd(double x, double y, double z);
// R_G(x,y,z) = 1/(4 pi) int over the unit sphere of sqrt(x s1^2 + y s2^2 + z s3^2); x, y, z >= 0.
double carlson_rg(double x, double y, double z);

}  // namespace sqdem::geometry
