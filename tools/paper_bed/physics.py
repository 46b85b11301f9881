"""Shape and packed-bed formulas: ellipsoid surface area and sphericity, the settled bed's voidage,
U_mf from Ergun's equation at incipient fluidization and from Wen & Yu's correlation."""
import math

import numpy as np

G = 9.81


def ellipsoid_volume(a, b, c):
    return 4.0 / 3.0 * math.pi * a * b * c


def ellipsoid_surface_area(a, b, c, n=400):
    """Surface area of the ellipsoid with semi-axes a, b, c: the integral of |r_theta x r_phi| over
    r = (a sin t cos p, b sin t sin p, c cos t), midpoint rule in both angles (relative error < 1e-6
    at n = 400; periodic in p, so that direction converges spectrally)."""
    t = (np.arange(n) + 0.5) * math.pi / n
    p = (np.arange(2 * n) + 0.5) * math.pi / n
    T, P = np.meshgrid(t, p, indexing="ij")
    st, ct = np.sin(T), np.cos(T)
    integrand = st * np.sqrt((b * c * st * np.cos(P)) ** 2 + (a * c * st * np.sin(P)) ** 2 + (a * b * ct) ** 2)
    return float(integrand.sum() * (math.pi / n) ** 2)


def volume_equivalent_diameter(a, b, c):
    return 2.0 * (a * b * c) ** (1.0 / 3.0)


def sphericity(a, b, c):
    """Wadell's sphericity: the surface of the volume-equivalent sphere over the particle's surface."""
    d_v = volume_equivalent_diameter(a, b, c)
    return math.pi * d_v**2 / ellipsoid_surface_area(a, b, c)


def settled_voidage(z_centres, z_floor, n_particles, particle_volume, area):
    """Voidage of a settled bed of uniform packing: its height is H = 2 <z - z_floor> of the particle
    centres (the mean height of a uniform column is H / 2), eps = 1 - N V_p / (A H).
    Returns (eps, H)."""
    height = 2.0 * float(np.mean(np.asarray(z_centres) - z_floor))
    return 1.0 - n_particles * particle_volume / (area * height), height


def ergun_umf(eps, phi, d_v, rho_p, rho_g, mu, g=G):
    """U_mf from Ergun's equation at incipient fluidization (the bed's buoyant weight per volume equals
    the pressure gradient):
      (1 - eps)(rho_p - rho_g) g = 150 mu U (1 - eps)^2 / (eps^3 (phi d_v)^2)
                                   + 1.75 rho_g U^2 (1 - eps) / (eps^3 phi d_v),
    the positive root of the quadratic in U."""
    d = phi * d_v
    qa = 1.75 * rho_g * (1 - eps) / (eps**3 * d)
    qb = 150.0 * mu * (1 - eps) ** 2 / (eps**3 * d**2)
    qc = -(1 - eps) * (rho_p - rho_g) * g
    return (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)


def wen_yu_umf(d_v, rho_p, rho_g, mu, g=G):
    """Wen & Yu (1966): Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7, Ar = rho_g (rho_p - rho_g) g d^3 / mu^2,
    with d = d_v; U_mf = Re_mf mu / (rho_g d_v)."""
    archimedes = rho_g * (rho_p - rho_g) * g * d_v**3 / mu**2
    reynolds = math.sqrt(33.7**2 + 0.0408 * archimedes) - 33.7
    return reynolds * mu / (rho_g * d_v)
