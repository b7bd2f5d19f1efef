/* -*- c++ -*- ----------------------------------------------------------
   fracnet: pure kernels of the pore-network fluid model.

   Each function implements one law of the reference paper (Sections
   2.2-2.4; equation numbers are the paper's) in SI units per metre of
   out-of-plane thickness: "volumes" are areas (m^2), flow rates m^2/s,
   forces N/m.  No LAMMPS dependency: these are unit-tested by
   tests/cpp/test_pore_flow_laws.cpp and called by fix pore/network.
------------------------------------------------------------------------- */

#ifndef FRACNET_PORE_FLOW_LAWS_H
#define FRACNET_PORE_FLOW_LAWS_H

#include <cmath>

namespace PoreFlowLaws {

constexpr double PI = 3.14159265358979323846;
constexpr double TWO_PI = 2.0 * PI;

// Eq. 4: distance-based adjacency criterion of the network generator.
inline bool adjacent(double x1, double y1, double R1, double x2, double y2, double R2, double c)
{
  const double dx = x1 - x2, dy = y1 - y2;
  return std::sqrt(dx * dx + dy * dy) <= c * (R1 + R2);
}

// Hydraulic conductance of a parallel-plate channel: q = C dP (Eq. 5).
inline double conductance(double a, double mu, double L)
{
  return a * a * a / (12.0 * mu * L);
}

// Eq. 5: cubic law, flow rate (m^2/s) driven by the pressure difference dP over length L.
inline double cubic_law_flow(double a, double dP, double mu, double L)
{
  return conductance(a, mu, L) * dP;
}

// Eq. 8 (F >= 0, compressive) and Eq. 9 (F < 0, tensile): aperture of an intact bonded
// contact.  Both branches meet at (0, a0), are point-symmetric about it, and
// a -> 0 for F -> +inf, a -> 2 a0 for F -> -inf.
inline double aperture_intact(double F, double a0, double F0)
{
  if (F >= 0.0) return a0 * F0 / (F + F0);
  return 2.0 * a0 - a0 * F0 / (F0 - F);
}

// Eq. 11: normal distance between the two particle surfaces (negative when they overlap).
inline double surface_gap(double d, double R1, double R2)
{
  return d - R1 - R2;
}

// Eq. 10: aperture of a broken (or never bonded) contact.  Overlapping particles
// (w < 0) keep the residual crack aperture ac0: the gap is clamped at zero.
inline double aperture_open(double w, double ac0, double lambda)
{
  return ac0 + lambda * (w > 0.0 ? w : 0.0);
}

// Angle on the pore side at a ring particle, in (0, 2 pi]: measured counter-clockwise
// from the direction (ux, uy) towards the next walk particle to the direction (vx, vy)
// towards the previous one.  For a counter-clockwise walk (pore on the left) this is the
// interior angle; a dangling tip (next == previous) gives 2 pi.
inline double pore_side_angle(double ux, double uy, double vx, double vy)
{
  double theta = std::atan2(ux * vy - uy * vx, ux * vx + uy * vy);
  if (theta <= 0.0) theta += TWO_PI;
  return theta;
}

// Eq. 13 without the crack factor, S_g = S_p - S_o, for a closed counter-clockwise walk of
// ring centres: shoelace area of the walk minus, at every visit, the sector theta R^2 / 2 of
// that particle on the pore side.  `pos(k, x, y, R)` gives visit k (0 <= k < n).
template <class Positions> double pore_area(int n, const Positions &pos)
{
  if (n < 3) return 0.0;
  double xp, yp, rp, xc, yc, rc, xn, yn, rn;
  pos(n - 1, xp, yp, rp);    // rp unused: only the previous position matters
  pos(0, xc, yc, rc);
  double twice_area = 0.0, sectors = 0.0;
  for (int k = 0; k < n; k++) {
    pos((k + 1) % n, xn, yn, rn);
    twice_area += xc * yn - xn * yc;
    const double theta = pore_side_angle(xn - xc, yn - yc, xp - xc, yp - yc);
    sectors += 0.5 * theta * rc * rc;
    xp = xc;
    yp = yc;
    xc = xn; yc = yn; rc = rn;
  }
  return 0.5 * twice_area - sectors;
}

// Same, for plain coordinate and radius arrays.
inline double pore_area(int n, const double *x, const double *y, const double *R)
{
  return pore_area(n, [&](int k, double &xk, double &yk, double &rk) {
    xk = x[k];
    yk = y[k];
    rk = R[k];
  });
}

// Eq. 13: crack expansion factor m^n for n new cracks around a pore.
inline double expansion_factor(double m, int n)
{
  double f = 1.0;    // n is a small count: repeated multiplication, not pow()
  for (int k = 0; k < n; k++) f *= m;
  return f;
}

// Eq. 12: pressure increment of a pore of area Vd receiving the net fluid volume dV
// (sum q dt, plus injection, minus the mechanical volume change when that term is used).
inline double pressure_increment(double Kf, double dV, double Vd)
{
  return Kf * dV / Vd;
}

// Eq. 19: critical fluid time step of a pore with N identical channels.
inline double critical_dt(double mu, double L, double Vd, int N, double a, double Kf)
{
  return 12.0 * mu * L * Vd / (N * a * a * a * Kf);
}

// Eq. 19 for channels of different aperture and length: sum_conductance = sum a^3/(12 mu L)
// over the pore's channels; equal to critical_dt() when the N channels are identical.
inline double critical_dt_pore(double Vd, double Kf, double sum_conductance)
{
  return Vd / (Kf * sum_conductance);
}

// Eq. 21: common final pressure of two pores exchanging fluid through one channel.
inline double equilibrium_pressure(double P1, double V1, double P2, double V2)
{
  return (P1 * V1 + P2 * V2) / (V1 + V2);
}

// Eq. 23-24: safety factor alpha times the fluid volume that brings the two pores to the
// common pressure of Eq. 21 (magnitude, >= 0).  A fixed-pressure pore acts as a reservoir:
// pass V = INFINITY for it; the limit is then alpha V_other |P1 - P2| / Kf.
inline double ultimate_volume_increment(double alpha, double V1, double V2, double P1, double P2,
                                        double Kf)
{
  const double dP = std::fabs(P1 - P2);
  if (std::isinf(V1) && std::isinf(V2)) return INFINITY;
  if (std::isinf(V1)) return alpha * V2 * dP / Kf;
  if (std::isinf(V2)) return alpha * V1 * dP / Kf;
  return alpha * V1 * V2 * dP / (Kf * (V1 + V2));
}

// Eq. 20-24 limiter: the volume moved through a channel in one fluid step, q dt, is capped
// at the ultimate increment dVu (sign of dV kept).
inline double limited_volume_increment(double dV, double dVu)
{
  if (dV > dVu) return dVu;
  if (dV < -dVu) return -dVu;
  return dV;
}

// Pressure force (N/m) of a pore at pressure P on the arc of a ring particle of radius R
// that faces the pore: the arc runs counter-clockwise from the direction (ux, uy) to the next
// walk particle to the direction (vx, vy) to the previous one (the pore-side angle theta), so
// it reaches the centre lines of both neighbours (the contact points) and includes the
// pressure in the contact gap.  The integral of -P n ds over the arc is
//   P R (u_hat - v_hat) turned clockwise by 90 degrees,
// of magnitude 2 P R sin(theta/2), directed from the arc's midpoint towards the particle
// centre; zero for theta = 2 pi (a dangling tip).  No trigonometry needed.
inline void arc_pressure_force(double P, double R, double ux, double uy, double vx, double vy,
                               double &fx, double &fy)
{
  const double lu = std::sqrt(ux * ux + uy * uy), lv = std::sqrt(vx * vx + vy * vy);
  if (lu == 0.0 || lv == 0.0) {
    fx = fy = 0.0;
    return;
  }
  const double dx = ux / lu - vx / lv, dy = uy / lu - vy / lv;
  fx = P * R * dy;
  fy = -P * R * dx;
}

// Eq. 14-15: viscous shear force f_s = a dP / 2 (N/m) exerted by the channel flow on each of
// its two particles (a = aperture).  (tx, ty) is the unit vector across the contact pointing
// from pore 1 to pore 2 and dP = P1 - P2, so the force on each particle points in the flow
// direction; the two particles together carry a dP, the pressure drop over the aperture.
inline void viscous_shear_force(double a, double dP, double tx, double ty, double &fx, double &fy)
{
  const double fs = 0.5 * a * dP;
  fx = fs * tx;
  fy = fs * ty;
}

}    // namespace PoreFlowLaws

#endif
