#include "nansi/cfd/euler3d.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace nansi::cfd {

namespace {
// Courant number of the coarse multigrid levels relative to the fine one: their
// first-order dissipation with the 5-stage scheme diverged at the fine CFL 2.5 without
// residual smoothing, and with it (CFL 7.5) 2-level V and 3-level W cycles stalled at
// the full CFL on the thin-wing grids (coarse cells stretched 4-5 times per cell). W
// cycles, which visit the coarse levels more often, drifted to a wrong state at half the
// CFL on the 16384-cell grid (from start-up residuals above about 1e-6): 0.35 of it with
// residual smoothing (1e-8 in 519 / 472 work units on the 8192- / 16384-cell grids; 0.3
// and 0.35 converge on both), 0.25 without (0.35 drifted on the 16384-cell grid).
double coarse_cfl_factor(bool irs, int cycle_index) {
  return cycle_index == 2 ? (irs ? 0.35 : 0.25) : 0.5;
}
struct V3 {
  double x, y, z;
};
inline V3 sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
/// p q - r s with one rounding (Kahan's difference of products): exactly zero where the
/// two products are equal, which a contracted fma(p, q, -r s) is not (it keeps the
/// rounding error of r s). The face vectors of grid lines that are exactly vertical then
/// have exactly zero components, and the kernels leave those out (see FaceMetric).
inline double diff_of_products(double p, double q, double r, double s) {
  const double rs = r * s;
  const double err = std::fma(-r, s, rs);
  return std::fma(p, q, -rs) + err;
}
inline V3 cross(V3 a, V3 b) {
  return {diff_of_products(a.y, b.z, a.z, b.y), diff_of_products(a.z, b.x, a.x, b.z),
          diff_of_products(a.x, b.y, a.y, b.x)};
}
const char* side3_name(int s) {
  static const char* n[6] = {"imin", "imax", "jmin", "jmax", "kmin", "kmax"};
  return n[s];
}
}  // namespace

Grid3D::Grid3D(int ni, int nj, int nk, std::vector<double> x, std::vector<double> y,
               std::vector<double> z)
    : ni_(ni), nj_(nj), nk_(nk), x_(std::move(x)), y_(std::move(y)), z_(std::move(z)) {
  if (ni < 1 || nj < 1 || nk < 1)
    throw std::invalid_argument("Grid3D: need at least one cell in each direction");
  const std::size_t nv = static_cast<std::size_t>(ni + 1) * (nj + 1) * (nk + 1);
  if (x_.size() != nv || y_.size() != nv || z_.size() != nv) {
    std::ostringstream os;
    os << "Grid3D: expected " << nv << " vertices, got " << x_.size() << ", " << y_.size() << ", "
       << z_.size();
    throw std::invalid_argument(os.str());
  }
  auto P = [&](int i, int j, int k) {
    const std::size_t v = vid(i, j, k);
    return V3{x_[v], y_[v], z_[v]};
  };
  auto face = [&](V3 a, V3 b, V3 c, V3 d, std::array<CellArray, 3>& s, std::size_t f) {
    const V3 n = cross(sub(c, a), sub(d, b));
    s[0][f] = 0.5 * n.x, s[1][f] = 0.5 * n.y, s[2][f] = 0.5 * n.z;
  };
  for (int q = 0; q < 3; ++q) {
    si_[q].assign(static_cast<std::size_t>(ni + 1) * nj * nk, 0.0);
    sj_[q].assign(static_cast<std::size_t>(ni) * (nj + 1) * nk, 0.0);
    sk_[q].assign(static_cast<std::size_t>(ni) * nj * (nk + 1), 0.0);
  }
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i <= ni; ++i)
        face(P(i, j, k), P(i, j + 1, k), P(i, j + 1, k + 1), P(i, j, k + 1), si_, fi(i, j, k));
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j <= nj; ++j)
      for (int i = 0; i < ni; ++i)
        face(P(i, j, k), P(i, j, k + 1), P(i + 1, j, k + 1), P(i + 1, j, k), sj_, fj(i, j, k));
  for (int k = 0; k <= nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i)
        face(P(i, j, k), P(i + 1, j, k), P(i + 1, j + 1, k), P(i, j + 1, k), sk_, fk(i, j, k));
  // Volumes by the divergence theorem with face centres = vertex averages.
  vol_.assign(static_cast<std::size_t>(ni) * nj * nk, 0.0);
  auto centre = [&](V3 a, V3 b, V3 c, V3 d) {
    return V3{0.25 * (a.x + b.x + c.x + d.x), 0.25 * (a.y + b.y + c.y + d.y),
              0.25 * (a.z + b.z + c.z + d.z)};
  };
  auto dot = [](V3 a, const std::array<CellArray, 3>& s, std::size_t f) {
    return a.x * s[0][f] + a.y * s[1][f] + a.z * s[2][f];
  };
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        double v = 0.0;
        for (int s = 0; s < 2; ++s) {
          const double sg = s ? 1.0 : -1.0;
          const int ii = i + s, jj = j + s, kk = k + s;
          v += sg * dot(centre(P(ii, j, k), P(ii, j + 1, k), P(ii, j + 1, k + 1), P(ii, j, k + 1)),
                        si_, fi(ii, j, k));
          v += sg * dot(centre(P(i, jj, k), P(i, jj, k + 1), P(i + 1, jj, k + 1), P(i + 1, jj, k)),
                        sj_, fj(i, jj, k));
          v += sg * dot(centre(P(i, j, kk), P(i + 1, j, kk), P(i + 1, j + 1, kk), P(i, j + 1, kk)),
                        sk_, fk(i, j, kk));
        }
        v /= 3.0;
        if (!(v > 0.0)) {
          std::ostringstream os;
          os << "Grid3D: cell (i=" << i << ", j=" << j << ", k=" << k
             << ") has non-positive volume " << v
             << " (inverted or degenerate; (i, j, k) must be right-handed)";
          throw std::invalid_argument(os.str());
        }
        vol_[(static_cast<std::size_t>(k) * nj + j) * ni + i] = v;
      }
}

EulerSolver3D::EulerSolver3D(const Grid3D& grid, std::array<Boundary, 6> bc, Freestream fs,
                             SchemeSettings settings, double sideslip)
    : g_(grid),
      ni_(grid.ni()),
      nj_(grid.nj()),
      nk_(grid.nk()),
      NI_(grid.ni() + 4),
      NJ_(grid.nj() + 4),
      NK_(grid.nk() + 4),
      bc_(bc),
      fs_(fs),
      s_(std::move(settings)) {
  if (ni_ < 2 || nj_ < 2 || nk_ < 2)
    throw std::invalid_argument("EulerSolver3D: need at least 2 cells in each direction");
  for (int d = 0; d < 3; ++d)
    if ((bc_[2 * d] == Boundary::Periodic) != (bc_[2 * d + 1] == Boundary::Periodic)) {
      std::ostringstream os;
      os << "EulerSolver3D: boundaries " << side3_name(2 * d) << " and " << side3_name(2 * d + 1)
         << " must both be periodic";
      throw std::invalid_argument(os.str());
    }
  if (s_.alpha.empty() || s_.alpha.size() != s_.beta.size() || s_.beta[0] != 1.0)
    throw std::invalid_argument("EulerSolver3D: invalid stage coefficients");
  if (!(fs.mach > 0.0) || !(fs.gamma > 1.0))
    throw std::invalid_argument("EulerSolver3D: need mach > 0 and gamma > 1");
  if (!(s_.far_field_blend >= 0.0) || !std::isfinite(s_.far_field_blend)) {
    std::ostringstream os;
    os << "EulerSolver3D: far_field_blend must be finite and >= 0, got " << s_.far_field_blend;
    throw std::invalid_argument(os.str());
  }
  if (!(s_.enthalpy_damping >= 0.0) || !std::isfinite(s_.enthalpy_damping)) {
    std::ostringstream os;
    os << "EulerSolver3D: enthalpy_damping must be finite and >= 0, got " << s_.enthalpy_damping;
    throw std::invalid_argument(os.str());
  }
  nthreads_ = s_.num_threads > 0 ? s_.num_threads : omp_get_max_threads();
  rinf_ = 1.0;
  pinf_ = 1.0 / fs.gamma;
  uinf_ = fs.mach * std::cos(fs.alpha) * std::cos(sideslip);
  vinf_ = fs.mach * std::sin(fs.alpha) * std::cos(sideslip);
  winf_ = fs.mach * std::sin(sideslip);
  const std::size_t np = static_cast<std::size_t>(NI_) * NJ_ * NK_;
  const std::size_t nc = static_cast<std::size_t>(ni_) * nj_ * nk_;
  for (int q = 0; q < 5; ++q) {
    w_[q].assign(np, 0.0);
    w0_[q].assign(np, 0.0);
    r_[q].assign(nc, 0.0);
    d_[q].assign(nc, 0.0);
  }
  p_.assign(np, 0.0);
  ir_.assign(np, 0.0);
  h_.assign(np, 0.0);
  for (int d = 0; d < 3; ++d) {
    lam_[d].assign(np, 0.0);
    nu_[d].assign(np, 0.0);
  }
  dtv_.assign(nc, 0.0);
  dn_.assign(5 * nc, 0.0);
  tbuf_.assign(nthreads_, std::vector<double>(static_cast<std::size_t>(20) * (ni_ + 2)));
  setup_metrics();
  set_uniform_state();
  w0_ = w_;  // the buffers swap roles every cycle (stage_loop); all values finite
}

void EulerSolver3D::setup_metrics() {
  const std::size_t np = static_cast<std::size_t>(NI_) * NJ_ * NK_;
  for (int d = 0; d < 3; ++d)
    for (int q = 0; q < 3; ++q) cs_[d][q].assign(np, 0.0);
  const auto &si = g_.si(), &sj = g_.sj(), &sk = g_.sk();
  for (int k = 0; k < nk_; ++k)
    for (int j = 0; j < nj_; ++j)
      for (int i = 0; i < ni_; ++i) {
        const std::size_t c = pid(i, j, k);
        for (int q = 0; q < 3; ++q) {
          cs_[0][q][c] = 0.5 * (si[q][g_.fi(i, j, k)] + si[q][g_.fi(i + 1, j, k)]);
          cs_[1][q][c] = 0.5 * (sj[q][g_.fj(i, j, k)] + sj[q][g_.fj(i, j + 1, k)]);
          cs_[2][q][c] = 0.5 * (sk[q][g_.fk(i, j, k)] + sk[q][g_.fk(i, j, k + 1)]);
        }
      }
  // Ghost metrics: periodic copies or mirrors, direction by direction (covers corners).
  const bool per[3] = {bc_[I0] == Boundary::Periodic, bc_[J0] == Boundary::Periodic,
                       bc_[K0] == Boundary::Periodic};
  for (int d = 0; d < 3; ++d)
    for (int q = 0; q < 3; ++q) {
      auto& a = cs_[d][q];
      for (int k = -2; k < nk_ + 2; ++k)
        for (int j = -2; j < nj_ + 2; ++j) {
          if (j < 0 || j >= nj_ || k < 0 || k >= nk_) continue;
          a[pid(-1, j, k)] = a[pid(per[0] ? ni_ - 1 : 0, j, k)];
          a[pid(-2, j, k)] = a[pid(per[0] ? ni_ - 2 : 1, j, k)];
          a[pid(ni_, j, k)] = a[pid(per[0] ? 0 : ni_ - 1, j, k)];
          a[pid(ni_ + 1, j, k)] = a[pid(per[0] ? 1 : ni_ - 2, j, k)];
        }
      for (int k = 0; k < nk_; ++k)
        for (int i = -2; i < ni_ + 2; ++i) {
          a[pid(i, -1, k)] = a[pid(i, per[1] ? nj_ - 1 : 0, k)];
          a[pid(i, -2, k)] = a[pid(i, per[1] ? nj_ - 2 : 1, k)];
          a[pid(i, nj_, k)] = a[pid(i, per[1] ? 0 : nj_ - 1, k)];
          a[pid(i, nj_ + 1, k)] = a[pid(i, per[1] ? 1 : nj_ - 2, k)];
        }
      for (int j = -2; j < nj_ + 2; ++j)
        for (int i = -2; i < ni_ + 2; ++i) {
          a[pid(i, j, -1)] = a[pid(i, j, per[2] ? nk_ - 1 : 0)];
          a[pid(i, j, -2)] = a[pid(i, j, per[2] ? nk_ - 2 : 1)];
          a[pid(i, j, nk_)] = a[pid(i, j, per[2] ? 0 : nk_ - 1)];
          a[pid(i, j, nk_ + 1)] = a[pid(i, j, per[2] ? 1 : nk_ - 2)];
        }
    }
  // Fill remaining zero metrics (corner ghosts never used) with a safe value.
  for (int d = 0; d < 3; ++d)
    for (std::size_t c = 0; c < np; ++c)
      if (cs_[d][0][c] == 0.0 && cs_[d][1][c] == 0.0 && cs_[d][2][c] == 0.0) cs_[d][d][c] = 1e-30;
  for (int d = 0; d < 3; ++d) {
    csn_[d].assign(np, 0.0);
    for (std::size_t c = 0; c < np; ++c) {
      const double sx = cs_[d][0][c], sy = cs_[d][1][c], sz = cs_[d][2][c];
      csn_[d][c] = std::sqrt(sx * sx + sy * sy + sz * sz);
    }
  }
  // Extruded along z: i- and j-faces without z components, k-faces with only theirs,
  // the same on every k-plane, and so the cell metrics (the fused residual and the
  // spectral radii then read less).
  extruded_ = true;
  for (std::size_t f = 0; f < si[2].size() && extruded_; ++f) extruded_ = si[2][f] == 0.0;
  for (std::size_t f = 0; f < sj[2].size() && extruded_; ++f) extruded_ = sj[2][f] == 0.0;
  const std::size_t nkf = static_cast<std::size_t>(ni_) * nj_;
  for (std::size_t f = 0; f < sk[2].size() && extruded_; ++f)
    extruded_ = sk[0][f] == 0.0 && sk[1][f] == 0.0 && sk[2][f] == sk[2][f % nkf];
  const std::size_t npl = static_cast<std::size_t>(NI_) * NJ_;
  for (std::size_t c = 0; c < np && extruded_; ++c)
    extruded_ = cs_[0][2][c] == 0.0 && cs_[1][2][c] == 0.0 && cs_[2][0][c] == 0.0 &&
                cs_[2][1][c] == 0.0 && cs_[2][2][c] == cs_[2][2][c % npl] &&
                csn_[2][c] == csn_[2][c % npl];
  // The face-vector components present in each family: a component is left out (by
  // the fused kernels and the spectral radii) where it is zero on every face and cell
  // metric of the family. On the wing grids (vertical j-lines: x, z independent of j,
  // y of i) the y components of the i- and k-faces cancel exactly (the cross product
  // rounds once: diff_of_products), and so do the x components of the j-faces.
  for (int d = 0; d < 3; ++d) {
    const auto& S = d == 0 ? si : d == 1 ? sj : sk;
    unsigned m = 0;
    for (int q = 0; q < 3; ++q) {
      bool zero = true;
      for (std::size_t f = 0; f < S[q].size() && zero; ++f) zero = S[q][f] == 0.0;
      for (std::size_t c = 0; c < np && zero; ++c) zero = cs_[d][q][c] == 0.0;
      if (!zero) m |= 1u << q;
    }
    metric_[d] = static_cast<FaceMetric>(m);
  }
  // Unit boundary normals into the fluid, per side, faces (b, a) with a fastest.
  for (int side = 0; side < 6; ++side) {
    const int d = side / 2;
    const bool hi = side % 2;
    const int na = d == 0 ? nj_ : ni_, nb = d == 2 ? nj_ : nk_;
    for (int q = 0; q < 3; ++q) bn_[side][q].assign(static_cast<std::size_t>(na) * nb, 0.0);
    for (int b = 0; b < nb; ++b)
      for (int a = 0; a < na; ++a) {
        double S[3];
        for (int q = 0; q < 3; ++q) {
          if (d == 0)
            S[q] = si[q][g_.fi(hi ? ni_ : 0, a, b)];
          else if (d == 1)
            S[q] = sj[q][g_.fj(a, hi ? nj_ : 0, b)];
          else
            S[q] = sk[q][g_.fk(a, b, hi ? nk_ : 0)];
          if (hi) S[q] = -S[q];
        }
        const double len = std::sqrt(S[0] * S[0] + S[1] * S[1] + S[2] * S[2]);
        const std::size_t f = static_cast<std::size_t>(b) * na + a;
        bn_[side][0][f] = S[0] / len, bn_[side][1][f] = S[1] / len, bn_[side][2][f] = S[2] / len;
      }
  }
}

std::array<std::string, 3> EulerSolver3D::face_metrics() const {
  std::array<std::string, 3> r;
  for (int d = 0; d < 3; ++d)
    for (int q = 0; q < 3; ++q)
      if (static_cast<unsigned>(metric_[d]) & (1u << q)) r[d] += "xyz"[q];
  return r;
}

void EulerSolver3D::set_uniform_state() {
  const double re =
      pinf_ / (fs_.gamma - 1.0) + 0.5 * (uinf_ * uinf_ + vinf_ * vinf_ + winf_ * winf_);
  const double v[5] = {rinf_, uinf_, vinf_, winf_, re};
  for (int q = 0; q < 5; ++q) std::fill(w_[q].begin(), w_[q].end(), v[q]);
  prim_ready_ = false;
  first_residual_ = -1.0;
}

void EulerSolver3D::set_state(const double* w, std::size_t n) {
  const std::size_t nc = static_cast<std::size_t>(ni_) * nj_ * nk_;
  if (n != 5 * nc) {
    std::ostringstream os;
    os << "EulerSolver3D::set_state: expected 5*nk*nj*ni = " << 5 * nc << " values, got " << n;
    throw std::invalid_argument(os.str());
  }
  for (int q = 0; q < 5; ++q)
    for (int k = 0; k < nk_; ++k)
      for (int j = 0; j < nj_; ++j)
        for (int i = 0; i < ni_; ++i) w_[q][pid(i, j, k)] = w[q * nc + cid(i, j, k)];
  prim_ready_ = false;
  first_residual_ = -1.0;
}

void EulerSolver3D::get_state(double* w) const {
  const std::size_t nc = static_cast<std::size_t>(ni_) * nj_ * nk_;
  for (int q = 0; q < 5; ++q)
    for (int k = 0; k < nk_; ++k)
      for (int j = 0; j < nj_; ++j)
        for (int i = 0; i < ni_; ++i) w[q * nc + cid(i, j, k)] = w_[q][pid(i, j, k)];
}

namespace {
/// Free-stream and boundary constants of the far-field condition (apply_bc).
struct FarFieldConsts {
  double g, gm1, cinf, ffb, rinf_, uinf_, vinf_, winf_, pinf_;
  bool int5;
  bool hconst;  ///< subsonic states of the upwind total enthalpy (enthalpy damping)
};
/// Far-field ghost states of one boundary row: interior cells rb + a sa, ghosts at
/// - sd and - 2 sd, unit normals (nx, ny, nz) into the fluid. In chunks: the interior
/// states are gathered into contiguous buffers so that the branchy formula vectorises.
template <bool INT5, bool HCONST>
void far_field_row(int na, const double* __restrict nx_, const double* __restrict ny_,
                   const double* __restrict nz_, double* const* Wq, double* const* Pq,
                   std::ptrdiff_t rb, std::ptrdiff_t sa_, std::ptrdiff_t sd_,
                   const FarFieldConsts& k) {
  double* __restrict P = Pq[0], * __restrict IR = Pq[1], * __restrict H = Pq[2];
  double* __restrict V0 = Wq[0], * __restrict V1 = Wq[1], * __restrict V2 = Wq[2], * __restrict V3 = Wq[3], * __restrict V4 = Wq[4];
  const double g = k.g, gm1 = k.gm1, cinf = k.cinf, ffb = k.ffb, rinf_ = k.rinf_, uinf_ = k.uinf_,
               vinf_ = k.vinf_, winf_ = k.winf_, pinf_ = k.pinf_;
  // Divisions by constants as products (round-off only); one 1 / rho per face.
  const double tgm1 = 2.0 / gm1, iffb = ffb > 0.0 ? 1.0 / ffb : 0.0, ig = 1.0 / g, igm1 = 1.0 / gm1;
  const bool blend = ffb > 0.0;
  [[maybe_unused]] const double hinf =
      cinf * cinf * igm1 + 0.5 * (uinf_ * uinf_ + vinf_ * vinf_ + winf_ * winf_);
  [[maybe_unused]] const double qa = 0.25 * gm1 + 0.5, iqa2 = 0.5 / qa;
  constexpr int CH = 32;
  alignas(64) double q0[CH], q1[CH], q2[CH], q3[CH], q4[CH];
  alignas(64) double o0[CH], o1[CH], o2[CH], o3[CH], o4[CH], op[CH], oi[CH], oh[CH];
  for (int a0 = 0; a0 < na; a0 += CH) {
    const int m = std::min(CH, na - a0);
    for (int a = 0; a < m; ++a) {
      const std::ptrdiff_t c0 = rb + (a0 + a) * sa_;
      q0[a] = V0[c0], q1[a] = V1[c0], q2[a] = V2[c0], q3[a] = V3[c0], q4[a] = V4[c0];
    }
#pragma omp simd
    for (int a = 0; a < m; ++a) {
      const double ox = -nx_[a0 + a], oy = -ny_[a0 + a], oz = -nz_[a0 + a];
      const double r = q0[a], ir = 1.0 / r, u = q1[a] * ir, v = q2[a] * ir, w = q3[a] * ir;
      const double pr = gm1 * (q4[a] - 0.5 * r * (u * u + v * v + w * w));
      const double ci = std::sqrt(g * pr * ir);
      const double uni = u * ox + v * oy + w * oz, unf = uinf_ * ox + vinf_ * oy + winf_ * oz;
      // The subsonic (characteristic) state for every face and a select between it,
      // the free stream (supersonic inflow) and the interior (supersonic outflow):
      // branch-free, so that the loop vectorises (same values as the branches).
      const double rp = uni + ci * tgm1, rm = unf - tgm1;
      const double unc = 0.5 * (rp + rm), cbc = 0.25 * gm1 * (rp - rm);
      // Isentropic from the upwind state (r_ref, c_ref): rho_b = r_ref (c_b /
      // c_ref)^(2 / (gamma - 1)), an integer power (5) for gamma = 1.4.
      // Upwind side: outflow (bw = 1) or inflow (bw = 0); with far_field_blend > 0
      // a linear blend over |un_b| < far_field_blend / 2 (faces parallel to the
      // flow otherwise flip between the two states and stall the residual).
      const double bwl = 0.5 + unc * iffb;
      const double bwb = bwl > 1.0 ? 1.0 : (bwl > 0.0 ? bwl : 0.0);  // min(1, max(0, .))
      const double bw = blend ? bwb : (unc > 0.0 ? 1.0 : 0.0);
      const double rref = bw * r + (1 - bw) * rinf_;
      const double cref = bw * ci + (1 - bw) * cinf;
      const double ut = bw * (u - uni * ox) + (1 - bw) * (uinf_ - unf * ox);
      const double vt = bw * (v - uni * oy) + (1 - bw) * (vinf_ - unf * oy);
      const double wt = bw * (w - uni * oz) + (1 - bw) * (winf_ - unf * oz);
      // With enthalpy damping: the upwind total enthalpy H (blended as the state) with
      // the incoming invariant (R- out, R+ in) and the tangential velocity. From
      // c = (gamma - 1)/2 |u_n - R| in c^2 / (gamma - 1) + (u_n^2 + u_t^2) / 2 = H: a
      // quadratic in u_n, the larger root at outflow and the smaller at inflow; u_n is
      // blended and c taken from H so that the ghost carries H exactly.
      double unb = unc, cb = cbc;
      if constexpr (HCONST) {
        const double qt2 = ut * ut + vt * vt + wt * wt;
        const double hup = bw * (ci * ci * igm1 + 0.5 * (u * u + v * v + w * w)) + (1 - bw) * hinf;
        const double hn = hup - 0.5 * qt2;
        const double dso = std::sqrt(
            std::max(0.0, 0.25 * gm1 * gm1 * rm * rm - 4.0 * qa * (0.25 * gm1 * rm * rm - hn)));
        const double dsi = std::sqrt(
            std::max(0.0, 0.25 * gm1 * gm1 * rp * rp - 4.0 * qa * (0.25 * gm1 * rp * rp - hn)));
        const double uno = (0.5 * gm1 * rm + dso) * iqa2, uin = (0.5 * gm1 * rp - dsi) * iqa2;
        unb = bw * uno + (1 - bw) * uin;
        cb = std::sqrt(std::max(1e-12, gm1 * (hn - 0.5 * unb * unb)));
      }
      const double ratio = cb / cref;
      double pw5;
      if constexpr (INT5) {
        const double r2 = ratio * ratio;
        pw5 = r2 * r2 * ratio;
      } else {
        pw5 = std::pow(ratio, 2.0 / gm1);
      }
      const double rs = rref * pw5;
      const double us = ut + unb * ox, vs = vt + unb * oy, ws = wt + unb * oz;
      const double ps = rs * cb * cb * ig;
      const bool sup_in = unf <= -1.0, sup_out = uni >= ci;
      const double rb_ = sup_in ? rinf_ : (sup_out ? r : rs);
      const double ub = sup_in ? uinf_ : (sup_out ? u : us);
      const double vb = sup_in ? vinf_ : (sup_out ? v : vs);
      const double wb = sup_in ? winf_ : (sup_out ? w : ws);
      const double pb = sup_in ? pinf_ : (sup_out ? pr : ps);
      const double e = pb * igm1 + 0.5 * rb_ * (ub * ub + vb * vb + wb * wb);
      o0[a] = rb_, o1[a] = rb_ * ub, o2[a] = rb_ * vb, o3[a] = rb_ * wb, o4[a] = e;
      // The ghosts' pressure, 1/rho and rho E + p (as primitive_span forms them).
      const double irc = 1.0 / o0[a];
      const double pc = gm1 * (o4[a] - 0.5 * (o1[a] * o1[a] + o2[a] * o2[a] + o3[a] * o3[a]) * irc);
      op[a] = pc, oi[a] = irc, oh[a] = o4[a] + pc;
    }
    for (int a = 0; a < m; ++a) {
      const std::ptrdiff_t c0 = rb + (a0 + a) * sa_, g1 = c0 - sd_, g2 = c0 - 2 * sd_;
      V0[g1] = V0[g2] = o0[a];
      V1[g1] = V1[g2] = o1[a];
      V2[g1] = V2[g2] = o2[a];
      V3[g1] = V3[g2] = o3[a];
      V4[g1] = V4[g2] = o4[a];
      P[g1] = P[g2] = op[a];
      IR[g1] = IR[g2] = oi[a];
      H[g1] = H[g2] = oh[a];
    }
  }
}
/// Slip-wall ghost layers of one boundary row (cells rb + a sa, layer m mirrored to
/// - (m + 1) sd): the interior state with the normal velocity reflected.
inline void slip_wall_row(int na, const double* __restrict nx_, const double* __restrict ny_,
                          const double* __restrict nz_, double* const* Wq, double* const* Pq,
                          std::ptrdiff_t rb, std::ptrdiff_t sa_, std::ptrdiff_t sd_, double gm1) {
  double* __restrict P = Pq[0], * __restrict IR = Pq[1], * __restrict H = Pq[2];
  double* __restrict V0 = Wq[0], * __restrict V1 = Wq[1], * __restrict V2 = Wq[2], * __restrict V3 = Wq[3], * __restrict V4 = Wq[4];
  const double igm1 = 1.0 / gm1;
  for (int m = 0; m < 2; ++m) {
#pragma omp simd
    for (int a = 0; a < na; ++a) {
      const double nx = nx_[a], ny = ny_[a], nz = nz_[a];
      const std::ptrdiff_t c0 = rb + a * sa_;
      const std::ptrdiff_t src = c0 + m * sd_, dst = c0 - (m + 1) * sd_;
      const double r = V0[src], ir = 1.0 / r, u = V1[src] * ir, v = V2[src] * ir, w = V3[src] * ir;
      const double pr = gm1 * (V4[src] - 0.5 * r * (u * u + v * v + w * w));
      const double un = u * nx + v * ny + w * nz;
      const double ub = u - 2 * un * nx, vb = v - 2 * un * ny, wb = w - 2 * un * nz;
      const double d0 = r, d1 = r * ub, d2 = r * vb, d3 = r * wb;
      const double d4 = pr * igm1 + 0.5 * r * (ub * ub + vb * vb + wb * wb);
      V0[dst] = d0, V1[dst] = d1, V2[dst] = d2, V3[dst] = d3, V4[dst] = d4;
      const double irc = 1.0 / d0;
      const double pc = gm1 * (d4 - 0.5 * (d1 * d1 + d2 * d2 + d3 * d3) * irc);
      P[dst] = pc, IR[dst] = irc, H[dst] = d4 + pc;
    }
  }
}
}  // namespace

void EulerSolver3D::apply_bc() {
  const double g = fs_.gamma, gm1 = g - 1.0;
  const double cinf = std::sqrt(g * pinf_ / rinf_);
  const bool int5 = std::abs(gm1 - 0.4) < 1e-14;
  const double ffb = s_.far_field_blend;
  const std::ptrdiff_t st[3] = {1, NI_, static_cast<std::ptrdiff_t>(NI_) * NJ_};
  double* __restrict W0 = w_[0].data();
  double* __restrict W1 = w_[1].data();
  double* __restrict W2 = w_[2].data();
  double* __restrict W3 = w_[3].data();
  double* __restrict W4 = w_[4].data();
  double* const Wq[5] = {W0, W1, W2, W3, W4};
  // The ghosts' pressure, 1/rho and rho E + p are formed here too (copied from the
  // interior cells for periodic and extrapolated sides: valid where they are, i.e.
  // when pressure_and_check finds prim_ready_; otherwise it recomputes all cells).
  const std::size_t np = p_.size();
  if (ir_.size() != np) ir_.assign(np, 0.0), h_.assign(np, 0.0), prim_ready_ = false;
  double* const Pq[3] = {p_.data(), ir_.data(), h_.data()};
  // Steady runs with enthalpy damping: far-field ghosts of the upwind total enthalpy, so
  // that H = H_inf is a discrete steady state.
  const bool hconst = !unsteady_ && s_.enthalpy_damping > 0.0;
  const FarFieldConsts ff{g, gm1, cinf, ffb, rinf_, uinf_, vinf_, winf_, pinf_, int5, hconst};
  // The six sides in one parallel region without barriers between them: each writes
  // only its own ghost layers and reads interior cells.
#pragma omp parallel num_threads(nthreads_)
  for (int side = 0; side < 6; ++side) {
    const int d = side / 2;
    const bool hi = side % 2;
    const int na = d == 0 ? nj_ : ni_, nb = d == 2 ? nj_ : nk_;
    const int n = d == 0 ? ni_ : (d == 1 ? nj_ : nk_);
    // Cell (layer, a, b) = origin + a sa + b sb + l sd, l = layer from this side's end.
    const std::ptrdiff_t sa = d == 0 ? st[1] : st[0], sb = d == 2 ? st[1] : st[2];
    const std::ptrdiff_t sd = hi ? -st[d] : st[d];
    const std::ptrdiff_t org =
        static_cast<std::ptrdiff_t>(pid(0, 0, 0)) + (hi ? (n - 1) * st[d] : 0);
    const std::ptrdiff_t opp = (hi ? -1 : 1) * static_cast<std::ptrdiff_t>(n) * st[d];
    const double *__restrict bnx = bn_[side][0].data(), *__restrict bny = bn_[side][1].data(),
                 *__restrict bnz = bn_[side][2].data();
    const Boundary bcs = bc_[side];
#pragma omp for schedule(static) nowait
    for (int b = 0; b < nb; ++b) {
      const std::ptrdiff_t rb = org + b * sb;
      switch (bcs) {
        case Boundary::Periodic:
          for (int a = 0; a < na; ++a) {
            const std::ptrdiff_t c0 = rb + a * sa;
            const std::ptrdiff_t g1 = c0 - sd, g2 = c0 - 2 * sd;
            // Opposite end: interior layers 0 and 1 there (n-1 and n-2 from here).
            const std::ptrdiff_t o0 = g1 + opp, o1 = g2 + opp;
            for (int q = 0; q < 5; ++q) {
              Wq[q][g1] = Wq[q][o0];
              Wq[q][g2] = Wq[q][o1];
            }
            for (int q = 0; q < 3; ++q) {
              Pq[q][g1] = Pq[q][o0];
              Pq[q][g2] = Pq[q][o1];
            }
          }
          break;
        case Boundary::Extrapolate:
          for (int a = 0; a < na; ++a) {
            const std::ptrdiff_t c0 = rb + a * sa;
            for (int q = 0; q < 5; ++q) Wq[q][c0 - sd] = Wq[q][c0 - 2 * sd] = Wq[q][c0];
            for (int q = 0; q < 3; ++q) Pq[q][c0 - sd] = Pq[q][c0 - 2 * sd] = Pq[q][c0];
          }
          break;
        case Boundary::SlipWall:
          slip_wall_row(na, bnx + static_cast<std::size_t>(b) * na,
                        bny + static_cast<std::size_t>(b) * na,
                        bnz + static_cast<std::size_t>(b) * na, Wq, Pq, rb, sa, sd, gm1);
          break;
        case Boundary::FarField:
          (int5 ? (ff.hconst ? far_field_row<true, true> : far_field_row<true, false>)
                : (ff.hconst ? far_field_row<false, true> : far_field_row<false, false>))(
              na, bnx + static_cast<std::size_t>(b) * na, bny + static_cast<std::size_t>(b) * na,
              bnz + static_cast<std::size_t>(b) * na, Wq, Pq, rb, sa, sd, ff);
          break;
      }
    }
  }
}

namespace {
// Pressure, 1/rho and rho E + p of cells [c0, c0 + n); returns the number of cells with
// non-positive density or pressure (or overflow).
inline int primitive_span(const std::array<PaddedArray, 5>& w, double* pp, double* irp, double* hp,
                          std::size_t c0, std::size_t n, double gm1) {
  const double* __restrict r = w[0].data() + c0, * __restrict ru = w[1].data() + c0, * __restrict rv = w[2].data() + c0, * __restrict rw = w[3].data() + c0, * __restrict re = w[4].data() + c0;
  double* __restrict p = pp + c0, * __restrict ir = irp + c0, * __restrict h = hp + c0;
  int bad = 0;
#pragma omp simd reduction(+ : bad)
  for (std::size_t c = 0; c < n; ++c) {
    const double irc = 1.0 / r[c];
    const double pc = gm1 * (re[c] - 0.5 * (ru[c] * ru[c] + rv[c] * rv[c] + rw[c] * rw[c]) * irc);
    p[c] = pc;
    ir[c] = irc;
    h[c] = re[c] + pc;
    bad += !((pc > 0.0) & (r[c] > 0.0) & (pc < 1e300));
  }
  return bad;
}
}  // namespace

void EulerSolver3D::pressure_and_check() {
  const double gm1 = fs_.gamma - 1.0;
  const std::size_t np = p_.size();
  if (ir_.size() != np) ir_.assign(np, 0.0), h_.assign(np, 0.0), prim_ready_ = false;
  double *P = p_.data(), *IR = ir_.data(), *H = h_.data();
  if (prim_ready_) {
    // Interior cells were done (and checked) by the stage update and the state has not
    // changed since; apply_bc formed the ghosts' (the edge ghosts are never read).
    return;
  }
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int kk = 0; kk < NK_; ++kk)
    primitive_span(w_, P, IR, H, static_cast<std::size_t>(kk) * NI_ * NJ_,
                   static_cast<std::size_t>(NI_) * NJ_, gm1);
  int bad = 0;
#pragma omp parallel for num_threads(nthreads_) reduction(+ : bad) schedule(static)
  for (int k = 0; k < nk_; ++k)
    for (int j = 0; j < nj_; ++j) {
      const std::size_t c = pid(0, j, k);
      const double* __restrict p = P + c, * __restrict r = w_[0].data() + c;
#pragma omp simd reduction(+ : bad)
      for (int i = 0; i < ni_; ++i) bad += !((p[i] > 0.0) & (r[i] > 0.0) & (p[i] < 1e300));
    }
  if (bad) fail();
}

void EulerSolver3D::fail() const {
  const double gm1 = fs_.gamma - 1.0;
  for (int k = 0; k < nk_; ++k)
    for (int j = 0; j < nj_; ++j)
      for (int i = 0; i < ni_; ++i) {
        const std::size_t c = pid(i, j, k);
        const double r = w_[0][c];
        const double pr =
            gm1 * (w_[4][c] -
                   0.5 * (w_[1][c] * w_[1][c] + w_[2][c] * w_[2][c] + w_[3][c] * w_[3][c]) / r);
        if (!(r > 0.0 && pr > 0.0 && std::isfinite(pr))) {
          std::ostringstream os;
          os << "EulerSolver3D: solution diverged at cycle " << cycle_count_ << ": cell (i=" << i
             << ", j=" << j << ", k=" << k << ") has density " << r << ", pressure " << pr
             << "; reduce the CFL number or check the grid and boundary conditions";
          throw std::runtime_error(os.str());
        }
      }
  throw std::runtime_error("EulerSolver3D: solution diverged");
}

namespace {
constexpr bool has(FaceMetric m, FaceMetric c) {
  return (static_cast<unsigned>(m) & static_cast<unsigned>(c)) != 0;
}
/// Whether a kernel for the components m reads all those of c.
constexpr bool covers(FaceMetric m, FaceMetric c) {
  return (static_cast<unsigned>(m) & static_cast<unsigned>(c)) == static_cast<unsigned>(c);
}

/// f(std::integral_constant<FaceMetric, M>) with M the first of Ms (the instances
/// compiled; the last XYZ) that covers m.
template <FaceMetric... Ms, class F>
void with_metric(FaceMetric m, F&& f) {
  static_assert(sizeof...(Ms) > 0, "no face metric");
  bool done = false;
  ((!done && covers(Ms, m) ? (f(std::integral_constant<FaceMetric, Ms>{}), done = true) : false),
   ...);
}

/// u a + v b + w c with the components MET lacks (zero) left out, the same value as the
/// full sum: a zero product added to another term leaves it (up to the sign of a zero
/// sum). A missing term before two present ones is kept as a product with the
/// constant 0 (a multiplication, no read): with floating-point contraction the full sum
/// may become fma(w, c, fma(u, a, v b)), whose rounding a two-term sum contracted as
/// fma(u, a, w c) need not reproduce.
template <FaceMetric MET>
inline double metric_dot(double u, double v, double w, double a, double b, double c) {
  using FM = FaceMetric;
  if constexpr (MET == FM::XYZ)
    return u * a + v * b + w * c;
  else if constexpr (MET == FM::XZ)
    return u * a + v * 0.0 + w * c;
  else if constexpr (MET == FM::YZ)
    return u * 0.0 + v * b + w * c;
  else if constexpr (MET == FM::XY)
    return u * a + v * b;
  else if constexpr (MET == FM::X)
    return u * a;
  else if constexpr (MET == FM::Y)
    return v * b;
  else {
    static_assert(MET == FM::Z, "no face-vector component");
    return w * c;
  }
}

/// q[c], or 0 where the component is absent (not read).
template <bool ON>
inline double load_if(const double* __restrict q, std::size_t c) {
  if constexpr (ON)
    return q[c];
  else
    return 0.0;
}
}  // namespace

void EulerSolver3D::spectral_radii(bool dt) {
  const double g = fs_.gamma;
  const std::size_t n = static_cast<std::size_t>(NI_) * NJ_;
  // One k-plane per iteration, vectorised along the plane; only the cells the faces
  // read (interior and the first ghost layer: k = -1 .. nk, the span of rows j = -1 ..
  // nj from i = -1 to ni).
  const std::size_t c_lo = pid(-1, -1, 0) - pid(-2, -2, 0),
                    c_hi = pid(ni_, nj_, 0) - pid(-2, -2, 0) + 1;
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int kk = 1; kk < NK_ - 1; ++kk) {
    const std::size_t o = static_cast<std::size_t>(kk) * n;
    const double* __restrict irp = ir_.data() + o, * __restrict pp = p_.data() + o;
    const double *__restrict w1 = w_[1].data() + o, *__restrict w2 = w_[2].data() + o,
                 *__restrict w3 = w_[3].data() + o;
    const std::size_t o2 = extruded_ ? 0 : o;  // extruded: the k-metrics of one plane
    const double *__restrict c0x = cs_[0][0].data() + o, *__restrict c0y = cs_[0][1].data() + o,
                 *__restrict c0z = cs_[0][2].data() + o, *__restrict c1x = cs_[1][0].data() + o,
                 *__restrict c1y = cs_[1][1].data() + o, *__restrict c1z = cs_[1][2].data() + o,
                 *__restrict c2x = cs_[2][0].data() + o, *__restrict c2y = cs_[2][1].data() + o,
                 *__restrict c2z = cs_[2][2].data() + o2;
    const double *__restrict n0 = csn_[0].data() + o, *__restrict n1 = csn_[1].data() + o,
                 *__restrict n2 = csn_[2].data() + o2;
    double *__restrict l0 = lam_[0].data() + o, *__restrict l1 = lam_[1].data() + o,
                       *__restrict l2 = lam_[2].data() + o;
    // The zero cell-metric components (extruded and column grids, as the face vectors:
    // see FaceMetric) are not read (metric_dot: the same values).
    auto radii = [&](auto m0, auto m1, auto m2) {
      constexpr FaceMetric M0 = decltype(m0)::value, M1 = decltype(m1)::value,
                           M2 = decltype(m2)::value;
#pragma omp simd
      for (std::size_t c = c_lo; c < c_hi; ++c) {
        const double ir = irp[c];
        const double u = w1[c] * ir, v = w2[c] * ir, w = w3[c] * ir;
        const double a = std::sqrt(std::abs(g * pp[c] * ir));
        l0[c] = std::abs(metric_dot<M0>(u, v, w, load_if<has(M0, FaceMetric::X)>(c0x, c),
                                        load_if<has(M0, FaceMetric::Y)>(c0y, c),
                                        load_if<has(M0, FaceMetric::Z)>(c0z, c))) +
                a * n0[c];
        l1[c] = std::abs(metric_dot<M1>(u, v, w, load_if<has(M1, FaceMetric::X)>(c1x, c),
                                        load_if<has(M1, FaceMetric::Y)>(c1y, c),
                                        load_if<has(M1, FaceMetric::Z)>(c1z, c))) +
                a * n1[c];
        l2[c] = std::abs(metric_dot<M2>(u, v, w, load_if<has(M2, FaceMetric::X)>(c2x, c),
                                        load_if<has(M2, FaceMetric::Y)>(c2y, c),
                                        load_if<has(M2, FaceMetric::Z)>(c2z, c))) +
                a * n2[c];
      }
    };
    using FM = FaceMetric;
    with_metric<FM::X, FM::XY, FM::XZ, FM::XYZ>(metric_[0], [&](auto m0) {
      with_metric<FM::Y, FM::XY, FM::XYZ>(metric_[1], [&](auto m1) {
        with_metric<FM::Z, FM::XZ, FM::XYZ>(metric_[2], [&](auto m2) { radii(m0, m1, m2); });
      });
    });
    // The local time steps of the plane's interior cells while it is in cache.
    const int k = kk - 2;
    if (dt && k >= 0 && k < nk_)
      for (int j = 0; j < nj_; ++j) {
        const std::size_t c = pid(0, j, k) - o;
        double* __restrict dtv = dtv_.data() + cid(0, j, k);
#pragma omp simd
        for (int i = 0; i < ni_; ++i) dtv[i] = s_.cfl / (l0[c + i] + l1[c + i] + l2[c + i]);
      }
  }
  // The cells on both sides of the wing cut: their wall pressure is extrapolated,
  // 1.5 p0 - 0.5 p1, so their own pressure enters the wall face with weight 1.5 instead
  // of the 0.5 of a central face, and their j-direction (acoustic) coupling is
  // (0.5 + 1.5) / (0.5 + 0.5) = 2 times the face-average estimate lam_j. Their time step
  // takes 2 lam_j on the fine grid and 4 lam_j on the coarse multigrid levels (lam_
  // itself, which scales the dissipation, is left as it is: the steady solution does not
  // change). With lam_j a mode at the wing surface (the normal velocity in the wall cells
  // with a pressure jump across the wing, smooth along chord and span, largest at the
  // root) was barely damped by the 5-stage scheme, and the coarse-grid correction
  // over-corrected it (by 3.5 times the restricted error): -1.03 per 2-level V cycle, and
  // 2-level V cycles diverged at CFL 5-6 with CFL* 2.5-3 on the 8192-cell Goland grid.
  // With 2 lam_j on every level the 2-level V cycle converged throughout CFL 5-7.5 x CFL*
  // 2-3, 3-level V and W cycles still diverged at CFL* 3 (CFL 5-7.5) from the mode on the
  // coarse levels; with 4 lam_j there (3 left the W cycle at CFL 6 / CFL* 3 diverging)
  // all of them converge to 1e-8. Only with the (default) smoothing of dt R: without
  // residual smoothing (CFL <= 2.5) multigrid converged with lam_j, and 2 lam_j slowed
  // the single-grid dual time steps (3 orders no longer in 80 pseudo-iterations); the
  // smoothing of R itself (irs_weighted off) is unstable at these CFL numbers anyway.
  if (dt && cut_.active && s_.irs_cfl_star > 0.0 && s_.irs_weighted) {
    const double fw = has_forcing_ ? 4.0 : 2.0;
    for (int k = cut_.k0; k < cut_.k1; ++k)
      for (int j = cut_.j - 1; j <= cut_.j; ++j)
        for (int i = cut_.i0; i < cut_.i1; ++i) {
          const std::size_t c = pid(i, j, k);
          dtv_[cid(i, j, k)] = s_.cfl / (lam_[0][c] + fw * lam_[1][c] + lam_[2][c]);
        }
  }
}

void EulerSolver3D::sensor_plane(int d, int k, double* nu, std::size_t o) const {
  const double* p = p_.data();
  const bool per = bc_[2 * d] == Boundary::Periodic;
  if (d == 0) {
    // Lines along i through every interior row of the plane.
    const int nd = ni_;
    for (int a = 0; a < nj_; ++a) {
      const std::size_t base = pid(0, a, k);
      double* __restrict nl = nu + (base - o);
      const double* __restrict pl = p + base;
#pragma omp simd
      for (int m = -1; m <= nd; ++m) {
        const double pm = pl[m - 1], pc = pl[m], pp = pl[m + 1];
        nl[m] = std::abs(pp - 2.0 * pc + pm) / (pp + 2.0 * pc + pm);
      }
      if (per) {
        nl[-1] = nl[nd - 1];
        nl[-2] = nl[nd - 2];
        nl[nd] = nl[0];
        nl[nd + 1] = nl[1];
      } else {
        nl[-2] = nl[-1];
        nl[nd + 1] = nl[nd];
      }
    }
    return;
  }
  // Lines along j, vectorised across i.
  const std::ptrdiff_t s = NI_;
  const int nd = nj_, na = ni_;
  const std::size_t base = pid(0, 0, k);
  double* const nb = nu + (base - o);
  const double* const pb = p + base;
  for (int m = -1; m <= nd; ++m) {
    double* __restrict ol = nb + m * s;
    const double *pm = pb + (m - 1) * s, *pc = pb + m * s, *pp = pb + (m + 1) * s;
#pragma omp simd
    for (int a = 0; a < na; ++a)
      ol[a] = std::abs(pp[a] - 2.0 * pc[a] + pm[a]) / (pp[a] + 2.0 * pc[a] + pm[a]);
  }
  auto cp = [&](int dst, int src) {
    double* __restrict ol = nb + dst * s;
    const double* __restrict q = nb + src * s;
    for (int a = 0; a < na; ++a) ol[a] = q[a];
  };
  if (per) {
    cp(-1, nd - 1), cp(-2, nd - 2), cp(nd, 0), cp(nd + 1, 1);
  } else {
    cp(-2, -1), cp(nd + 1, nd);
  }
  if (cut_.active && k >= cut_.k0 && k < cut_.k1)
    for (int a = cut_.i0; a < cut_.i1; ++a) {
      // The cut is a wall: mirror the pressure across it on both sides.
      const std::ptrdiff_t cu = a + cut_.j * s, cl = cu - s;
      nb[cu] = std::abs(pb[cu + s] - pb[cu]) / (pb[cu + s] + 3.0 * pb[cu]);
      nb[cl] = std::abs(pb[cl - s] - pb[cl]) / (pb[cl - s] + 3.0 * pb[cl]);
    }
}

void EulerSolver3D::sensor(int d0) {
  const bool per = bc_[K0] == Boundary::Periodic;
  const std::ptrdiff_t s = static_cast<std::ptrdiff_t>(NI_) * NJ_;
  // The directions in one parallel region (each writes its own nu_[d] only).
#pragma omp parallel num_threads(nthreads_)
  {
    for (int d = d0; d < 2; ++d) {
#pragma omp for schedule(static) nowait
      for (int b = 0; b < nk_; ++b) sensor_plane(d, b, nu_[d].data(), 0);
    }
    // k: lines along k, vectorised across i.
    const int nd = nk_, na = ni_;
    double* nu = nu_[2].data();
    const double* p = p_.data();
#pragma omp for schedule(static) nowait
    for (int b = 0; b < nj_; ++b) {
      const std::size_t base = pid(0, b, 0);
      for (int m = -1; m <= nd; ++m) {
        double* __restrict o = nu + base + m * s;
        const double *pm = p + base + (m - 1) * s, *pc = p + base + m * s,
                     *pp = p + base + (m + 1) * s;
#pragma omp simd
        for (int a = 0; a < na; ++a)
          o[a] = std::abs(pp[a] - 2.0 * pc[a] + pm[a]) / (pp[a] + 2.0 * pc[a] + pm[a]);
      }
      auto cp = [&](int dst, int src) {
        double* __restrict o = nu + base + dst * s;
        const double* __restrict q = nu + base + src * s;
        for (int a = 0; a < na; ++a) o[a] = q[a];
      };
      if (per) {
        cp(-1, nd - 1), cp(-2, nd - 2), cp(nd, 0), cp(nd + 1, 1);
      } else {
        cp(-2, -1), cp(nd + 1, nd);
      }
    }
  }
}

void EulerSolver3D::set_wing_cut(int jw, int i0, int i1, int k0, int k1) {
  if (jw < 2 || jw > nj_ - 2) {
    std::ostringstream os;
    os << "set_wing_cut: j = " << jw << " must lie in [2, nj - 2] = [2, " << nj_ - 2 << "]";
    throw std::invalid_argument(os.str());
  }
  if (i0 < 0 || i1 > ni_ || i0 >= i1 || k0 < 0 || k1 > nk_ || k0 >= k1) {
    std::ostringstream os;
    os << "set_wing_cut: face range i in [" << i0 << ", " << i1 << "), k in [" << k0 << ", " << k1
       << ") is empty or outside the grid (ni = " << ni_ << ", nk = " << nk_ << ")";
    throw std::invalid_argument(os.str());
  }
  cut_ = Cut{};
  cut_.active = true;
  cut_.j = jw, cut_.i0 = i0, cut_.i1 = i1, cut_.k0 = k0, cut_.k1 = k1;
  const std::size_t nf = static_cast<std::size_t>(i1 - i0) * (k1 - k0);
  for (int sd = 0; sd < 2; ++sd)
    for (int q = 0; q < 3; ++q) {
      cut_.n[sd][q].assign(nf, 0.0);
      cut_.vb[sd][q].assign(nf, 0.0);
    }
  const auto& sj = g_.sj();
  for (int k = k0; k < k1; ++k)
    for (int i = i0; i < i1; ++i) {
      const std::size_t fg = g_.fj(i, jw, k), f = cut_face(i, k);
      const double len =
          std::sqrt(sj[0][fg] * sj[0][fg] + sj[1][fg] * sj[1][fg] + sj[2][fg] * sj[2][fg]);
      for (int q = 0; q < 3; ++q) {
        cut_.n[1][q][f] = sj[q][fg] / len;
        cut_.n[0][q][f] = -sj[q][fg] / len;
      }
    }
  if (!coarse_.empty()) propagate_cut();
}

void EulerSolver3D::set_wing_transpiration(const std::vector<double>& slope_c_lower,
                                           const std::vector<double>& slope_s_lower,
                                           const std::vector<double>& hdot_lower,
                                           const std::vector<double>& slope_c_upper,
                                           const std::vector<double>& slope_s_upper,
                                           const std::vector<double>& hdot_upper) {
  if (!cut_.active) throw std::invalid_argument("set_wing_transpiration: no wing cut is set");
  const std::size_t nf = wing_faces();
  const std::vector<double>* arr[6] = {&slope_c_lower, &slope_s_lower, &hdot_lower,
                                       &slope_c_upper, &slope_s_upper, &hdot_upper};
  static const char* names[6] = {"slope_c_lower", "slope_s_lower", "hdot_lower",
                                 "slope_c_upper", "slope_s_upper", "hdot_upper"};
  for (int m = 0; m < 6; ++m) {
    if (arr[m]->size() != nf) {
      std::ostringstream os;
      os << "set_wing_transpiration: " << names[m] << " has " << arr[m]->size()
         << " values; the wing cut has " << nf << " faces";
      throw std::invalid_argument(os.str());
    }
    for (std::size_t f = 0; f < nf; ++f)
      if (!std::isfinite((*arr[m])[f])) {
        std::ostringstream os;
        os << "set_wing_transpiration: " << names[m] << "[" << f << "] is not finite";
        throw std::invalid_argument(os.str());
      }
  }
  const auto& sj = g_.sj();
  for (int k = cut_.k0; k < cut_.k1; ++k)
    for (int i = cut_.i0; i < cut_.i1; ++i) {
      const std::size_t fg = g_.fj(i, cut_.j, k), f = cut_face(i, k);
      double n0[3] = {sj[0][fg], sj[1][fg], sj[2][fg]};
      const double len = std::sqrt(n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2]);
      for (double& v : n0) v /= len;
      // t_c: x projected on the face; t_s = t_c x n0.
      double tc[3] = {1.0 - n0[0] * n0[0], -n0[0] * n0[1], -n0[0] * n0[2]};
      const double lc = std::sqrt(tc[0] * tc[0] + tc[1] * tc[1] + tc[2] * tc[2]);
      for (double& v : tc) v /= lc;
      const double ts[3] = {tc[1] * n0[2] - tc[2] * n0[1], tc[2] * n0[0] - tc[0] * n0[2],
                            tc[0] * n0[1] - tc[1] * n0[0]};
      for (int sd = 0; sd < 2; ++sd) {
        const double hc = sd ? slope_c_upper[f] : slope_c_lower[f];
        const double hs = sd ? slope_s_upper[f] : slope_s_lower[f];
        const double hd = sd ? hdot_upper[f] : hdot_lower[f];
        double nn[3];
        for (int q = 0; q < 3; ++q) nn[q] = n0[q] - hc * tc[q] - hs * ts[q];
        const double ln = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
        const double sg = sd ? 1.0 : -1.0;
        for (int q = 0; q < 3; ++q) {
          cut_.n[sd][q][f] = sg * nn[q] / ln;
          cut_.vb[sd][q][f] = hd * n0[q];
        }
      }
    }
  if (!coarse_.empty()) propagate_cut();
}

void EulerSolver3D::cut_flux(int side, int i, int k, const double* S, double* out) const {
  const int jw = cut_.j;
  const std::size_t c0 = side ? pid(i, jw, k) : pid(i, jw - 1, k);
  const std::size_t c1 = side ? pid(i, jw + 1, k) : pid(i, jw - 2, k);
  const double sgn = side ? 1.0 : -1.0;
  const double pw0 = 1.5 * p_[c0] - 0.5 * p_[c1];
  const double pw = pw0 > 0.0 ? pw0 : p_[c0];
  const double len = std::sqrt(S[0] * S[0] + S[1] * S[1] + S[2] * S[2]);
  const double n0[3] = {sgn * S[0] / len, sgn * S[1] / len, sgn * S[2] / len};
  const double r = w_[0][c0];
  const double u[3] = {w_[1][c0] / r, w_[2][c0] / r, w_[3][c0] / r};
  const std::size_t f = cut_face(i, k);
  double vt = 0.0;
  for (int q = 0; q < 3; ++q) {
    const double nq = cut_.n[side][q][f];
    vt += u[q] * (n0[q] - nq) + cut_.vb[side][q][f] * nq;
  }
  const double un = u[0] * n0[0] + u[1] * n0[1] + u[2] * n0[2];
  const double mflux = r * vt * len * sgn;
  const double h = (w_[4][c0] + p_[c0]) / r;
  out[0] = mflux;
  for (int q = 0; q < 3; ++q) out[1 + q] = mflux * (u[q] - (un - vt) * n0[q]) + pw * S[q];
  out[4] = mflux * h;
}

void EulerSolver3D::cut_dissipation(int f, int i, int k, double* fd, const double* nu,
                                    std::size_t o) const {
  // j-face row f next to the cut: the stencil cell across the cut is replaced by its
  // neighbour on this side (zero gradient at the wall).
  const std::size_t L = pid(i, f - 1, k), R = pid(i, f, k);
  std::size_t LL = pid(i, f - 2, k), RR = pid(i, f + 1, k);
  if (f == cut_.j + 1) LL = L;
  if (f == cut_.j - 1) RR = R;
  const double lf = 0.5 * (lam_[1][L] + lam_[1][R]);
  const double nmax = std::max(std::max(nu[LL - o], nu[L - o]), std::max(nu[R - o], nu[RR - o]));
  const double e2n = std::max(s_.k2 * nmax, s_.e2_floor);
  const double e2 = e2n * lf, e4 = std::max(0.0, s_.k4 - e2n) * lf;
  for (int q = 0; q < 4; ++q) {
    const double* x = w_[q].data();
    fd[q] = e2 * (x[R] - x[L]) - e4 * (x[RR] - 3.0 * x[R] + 3.0 * x[L] - x[LL]);
  }
  const double* re = w_[4].data();
  const double hL = re[L] + p_[L], hR = re[R] + p_[R], hLL = re[LL] + p_[LL], hRR = re[RR] + p_[RR];
  fd[4] = e2 * (hR - hL) - e4 * (hRR - 3.0 * hR + 3.0 * hL - hLL);
}

void EulerSolver3D::cut_flux_row(int side, int f, int k, const FaceVectors& S, double* const fc[5],
                                 double* const fd[5]) const {
  double out[5];
  for (int i = cut_.i0; i < cut_.i1; ++i) {
    const std::size_t fo = g_.fj(i, f, k);
    const double Sv[3] = {S[0][fo], S[1][fo], S[2][fo]};
    cut_flux(side, i, k, Sv, out);
    for (int q = 0; q < 5; ++q) fc[q][i] = out[q];
    if (fd)
      for (int q = 0; q < 5; ++q) fd[q][i] = 0.0;
  }
}

void EulerSolver3D::cut_dissipation_row(int f, int k, double* const fd[5], const double* nu,
                                        std::size_t o) const {
  double out[5];
  for (int i = cut_.i0; i < cut_.i1; ++i) {
    cut_dissipation(f, i, k, out, nu, o);
    for (int q = 0; q < 5; ++q) fd[q][i] = out[q];
  }
}

WingSurface3D EulerSolver3D::wing_surface() const {
  if (!cut_.active) throw std::invalid_argument("wing_surface: no wing cut is set");
  WingSurface3D ws;
  ws.i0 = cut_.i0, ws.i1 = cut_.i1, ws.k0 = cut_.k0, ws.k1 = cut_.k1, ws.j = cut_.j;
  const double gm1 = fs_.gamma - 1.0;
  auto pc = [&](std::size_t c) {
    return gm1 *
           (w_[4][c] -
            0.5 * (w_[1][c] * w_[1][c] + w_[2][c] * w_[2][c] + w_[3][c] * w_[3][c]) / w_[0][c]);
  };
  auto pwall = [&](std::size_t c0, std::size_t c1) {
    const double v = 1.5 * pc(c0) - 0.5 * pc(c1);
    return v > 0.0 ? v : pc(c0);
  };
  const int jw = cut_.j;
  const auto& sj = g_.sj();
  for (int k = cut_.k0; k < cut_.k1; ++k)
    for (int i = cut_.i0; i < cut_.i1; ++i) {
      const std::size_t fg = g_.fj(i, jw, k);
      double xm = 0, ym = 0, zm = 0;
      const int ii[4] = {i, i + 1, i + 1, i}, kk[4] = {k, k, k + 1, k + 1};
      for (int m = 0; m < 4; ++m) {
        xm += 0.25 * g_.xv(ii[m], jw, kk[m]);
        ym += 0.25 * g_.yv(ii[m], jw, kk[m]);
        zm += 0.25 * g_.zv(ii[m], jw, kk[m]);
      }
      ws.x.push_back(xm), ws.y.push_back(ym), ws.z.push_back(zm);
      ws.sx.push_back(sj[0][fg]), ws.sy.push_back(sj[1][fg]), ws.sz.push_back(sj[2][fg]);
      ws.p_lower.push_back(pwall(pid(i, jw - 1, k), pid(i, jw - 2, k)));
      ws.p_upper.push_back(pwall(pid(i, jw, k), pid(i, jw + 1, k)));
    }
  return ws;
}

namespace {
template <bool DISS>
inline void face_line3(int nf, const double* const* W, const double* __restrict p,
                       const double* __restrict lam, const double* __restrict nu, std::ptrdiff_t ss,
                       const double* __restrict sx, const double* __restrict sy,
                       const double* __restrict sz, double k2, double k4, double e2min,
                       double* const* fc, double* const* fd) {
  const double* __restrict r = W[0], * __restrict ru = W[1], * __restrict rv = W[2], * __restrict rw = W[3], * __restrict re = W[4];
  double* __restrict f0 = fc[0], * __restrict f1 = fc[1], * __restrict f2 = fc[2], * __restrict f3 = fc[3], * __restrict f4 = fc[4];
#pragma omp simd
  for (int k = 0; k < nf; ++k) {
    const std::ptrdiff_t R = k, L = R - ss, LL = L - ss, RR = R + ss;
    const double a = sx[k], b = sy[k], c = sz[k];
    const double unL = (ru[L] * a + rv[L] * b + rw[L] * c) / r[L];
    const double unR = (ru[R] * a + rv[R] * b + rw[R] * c) / r[R];
    const double ps = p[L] + p[R];
    f0[k] = 0.5 * (r[L] * unL + r[R] * unR);
    f1[k] = 0.5 * (ru[L] * unL + ru[R] * unR + ps * a);
    f2[k] = 0.5 * (rv[L] * unL + rv[R] * unR + ps * b);
    f3[k] = 0.5 * (rw[L] * unL + rw[R] * unR + ps * c);
    f4[k] = 0.5 * ((re[L] + p[L]) * unL + (re[R] + p[R]) * unR);
    if constexpr (DISS) {
      const double lf = 0.5 * (lam[L] + lam[R]);
      const double nmax = std::max(std::max(nu[LL], nu[L]), std::max(nu[R], nu[RR]));
      const double e2n = std::max(k2 * nmax, e2min);
      const double e2 = e2n * lf, e4 = std::max(0.0, k4 - e2n) * lf;
      for (int q = 0; q < 4; ++q) {
        const double* x = W[q];
        fd[q][k] = e2 * (x[R] - x[L]) - e4 * (x[RR] - 3.0 * x[R] + 3.0 * x[L] - x[LL]);
      }
      const double hL = re[L] + p[L], hR = re[R] + p[R], hLL = re[LL] + p[LL], hRR = re[RR] + p[RR];
      fd[4][k] = e2 * (hR - hL) - e4 * (hRR - 3.0 * hR + 3.0 * hL - hLL);
    }
  }
}

// Face kernel of the fused residual: as face_line3 with the inverse density and the
// total enthalpy per volume (rho E + p) precomputed once per stage (one division per
// cell instead of six). MET: the face-vector components that are not zero; those that
// are are not read (see metric_dot), and the pressure terms they would multiply (the
// last terms of the momentum fluxes) are left out.
template <bool DISS, FaceMetric MET = FaceMetric::XYZ>
inline void face_line3f(int nf, const double* const* W, const double* __restrict p,
                        const double* __restrict ir, const double* __restrict h,
                        const double* __restrict lam, const double* __restrict nu,
                        std::ptrdiff_t ss, const double* __restrict sx, const double* __restrict sy,
                        const double* __restrict sz, double k2, double k4, double e2min,
                        double* const* fc, double* const* fd) {
  constexpr bool HX = has(MET, FaceMetric::X), HY = has(MET, FaceMetric::Y),
                 HZ = has(MET, FaceMetric::Z);
  const double* __restrict r = W[0], * __restrict ru = W[1], * __restrict rv = W[2], * __restrict rw = W[3];
  double* __restrict f0 = fc[0], * __restrict f1 = fc[1], * __restrict f2 = fc[2], * __restrict f3 = fc[3], * __restrict f4 = fc[4];
  double* __restrict d0 = fd[0], * __restrict d1 = fd[1], * __restrict d2 = fd[2], * __restrict d3 = fd[3], * __restrict d4 = fd[4];
#pragma omp simd
  for (int k = 0; k < nf; ++k) {
    const std::ptrdiff_t R = k, L = R - ss, LL = L - ss, RR = R + ss;
    const double ps = p[L] + p[R];
    double a = 0.0, b = 0.0, c = 0.0;
    if constexpr (HX) a = sx[k];
    if constexpr (HY) b = sy[k];
    if constexpr (HZ) c = sz[k];
    const double unL = metric_dot<MET>(ru[L], rv[L], rw[L], a, b, c) * ir[L];
    const double unR = metric_dot<MET>(ru[R], rv[R], rw[R], a, b, c) * ir[R];
    if constexpr (HX)
      f1[k] = 0.5 * (ru[L] * unL + ru[R] * unR + ps * a);
    else
      f1[k] = 0.5 * (ru[L] * unL + ru[R] * unR);
    if constexpr (HY)
      f2[k] = 0.5 * (rv[L] * unL + rv[R] * unR + ps * b);
    else
      f2[k] = 0.5 * (rv[L] * unL + rv[R] * unR);
    if constexpr (HZ)
      f3[k] = 0.5 * (rw[L] * unL + rw[R] * unR + ps * c);
    else
      f3[k] = 0.5 * (rw[L] * unL + rw[R] * unR);
    f0[k] = 0.5 * (r[L] * unL + r[R] * unR);
    f4[k] = 0.5 * (h[L] * unL + h[R] * unR);
    if constexpr (DISS) {
      const double lf = 0.5 * (lam[L] + lam[R]);
      const double nmax = std::max(std::max(nu[LL], nu[L]), std::max(nu[R], nu[RR]));
      const double e2n = std::max(k2 * nmax, e2min);
      const double e2 = e2n * lf, e4 = std::max(0.0, k4 - e2n) * lf;
      d0[k] = e2 * (r[R] - r[L]) - e4 * (r[RR] - 3.0 * r[R] + 3.0 * r[L] - r[LL]);
      d1[k] = e2 * (ru[R] - ru[L]) - e4 * (ru[RR] - 3.0 * ru[R] + 3.0 * ru[L] - ru[LL]);
      d2[k] = e2 * (rv[R] - rv[L]) - e4 * (rv[RR] - 3.0 * rv[R] + 3.0 * rv[L] - rv[LL]);
      d3[k] = e2 * (rw[R] - rw[L]) - e4 * (rw[RR] - 3.0 * rw[R] + 3.0 * rw[L] - rw[LL]);
      d4[k] = e2 * (h[R] - h[L]) - e4 * (h[RR] - 3.0 * h[R] + 3.0 * h[L] - h[LL]);
    }
  }
}
}  // namespace

template <bool DISS>
void EulerSolver3D::residual_reference(double beta, bool init_d) {
  const int ni = ni_, nj = nj_, nk = nk_;
  const double k2 = s_.k2, k4 = s_.k4, e2min = s_.e2_floor;
  const auto &si = g_.si(), &sj = g_.sj(), &sk = g_.sk();
  const std::ptrdiff_t sst[3] = {1, NI_, static_cast<std::ptrdiff_t>(NI_) * NJ_};
  std::array<CellArray, 5>& Q = r_;
  // The new dissipation accumulates in dn_, then blends into d_.
  const std::size_t nc = static_cast<std::size_t>(ni) * nj * nk;
  double* DN = dn_.data();
  auto wall_fix = [&](int side, std::size_t c0, std::size_t c1, const double* S, double* const* fc,
                      double* const* fd, int k) {
    const double pw0 = 1.5 * p_[c0] - 0.5 * p_[c1];
    const double pw = pw0 > 0.0 ? pw0 : p_[c0];
    fc[0][k] = 0.0, fc[1][k] = pw * S[0], fc[2][k] = pw * S[1], fc[3][k] = pw * S[2];
    fc[4][k] = 0.0;
    for (int q = 0; q < 5; ++q) fd[q][k] = 0.0;
    (void)side;
  };
  const double* W[5] = {w_[0].data(), w_[1].data(), w_[2].data(), w_[3].data(), w_[4].data()};
  // i direction: rows (j, k).
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int jk = 0; jk < nj * nk; ++jk) {
    const int j = jk % nj, k = jk / nj;
    double* buf = tbuf_[omp_get_thread_num()].data();
    const std::size_t L = ni + 2;
    double* fc[5];
    double* fd[5];
    for (int q = 0; q < 5; ++q) fc[q] = buf + q * L, fd[q] = buf + (5 + q) * L;
    const std::size_t c = pid(0, j, k), fo = g_.fi(0, j, k);
    const double* Wc[5] = {W[0] + c, W[1] + c, W[2] + c, W[3] + c, W[4] + c};
    face_line3<DISS>(ni + 1, Wc, p_.data() + c, lam_[0].data() + c, nu_[0].data() + c, 1,
                     si[0].data() + fo, si[1].data() + fo, si[2].data() + fo, k2, k4, e2min, fc,
                     fd);
    for (int side = 0; side < 2; ++side)
      if (bc_[side] == Boundary::SlipWall) {
        const int f = side ? ni : 0;
        const double S[3] = {si[0][fo + f], si[1][fo + f], si[2][fo + f]};
        wall_fix(side, side ? pid(ni - 1, j, k) : pid(0, j, k),
                 side ? pid(ni - 2, j, k) : pid(1, j, k), S, fc, fd, f);
      }
    const std::size_t o = cid(0, j, k);
    for (int q = 0; q < 5; ++q)
      for (int i = 0; i < ni; ++i) {
        Q[q][o + i] = fc[q][i + 1] - fc[q][i];
        if (DISS) DN[q * nc + o + i] = fd[q][i + 1] - fd[q][i];
      }
  }
  // j and k directions: face lines along i; two face-row buffers give each cell row its
  // net flux in one update.
  for (int d = 1; d < 3; ++d) {
    const int nouter = d == 1 ? nk : nj, nfaces = d == 1 ? nj : nk;
    const auto& S = d == 1 ? sj : sk;
#pragma omp parallel for num_threads(nthreads_) schedule(static)
    for (int ou = 0; ou < nouter; ++ou) {
      double* buf = tbuf_[omp_get_thread_num()].data();
      const std::size_t L = ni + 2;
      double *fcA[5], *fdA[5], *fcB[5], *fdB[5];
      for (int q = 0; q < 5; ++q) {
        fcA[q] = buf + q * L, fdA[q] = buf + (5 + q) * L;
        fcB[q] = buf + (10 + q) * L, fdB[q] = buf + (15 + q) * L;
      }
      auto face_row = [&](int f, double* const* fc, double* const* fd) {
        const int j = d == 1 ? f : ou, k = d == 1 ? ou : f;
        const std::size_t c = pid(0, j, k);
        const std::size_t fo = d == 1 ? g_.fj(0, j, k) : g_.fk(0, j, k);
        const double* Wc[5] = {W[0] + c, W[1] + c, W[2] + c, W[3] + c, W[4] + c};
        face_line3<DISS>(ni, Wc, p_.data() + c, lam_[d].data() + c, nu_[d].data() + c, sst[d],
                         S[0].data() + fo, S[1].data() + fo, S[2].data() + fo, k2, k4, e2min, fc,
                         fd);
        const int side = 2 * d + (f == nfaces ? 1 : 0);
        if ((f == 0 || f == nfaces) && bc_[side] == Boundary::SlipWall) {
          for (int i = 0; i < ni; ++i) {
            const double Sv[3] = {S[0][fo + i], S[1][fo + i], S[2][fo + i]};
            std::size_t c0, c1;
            if (d == 1) {
              c0 = f ? pid(i, nj - 1, k) : pid(i, 0, k);
              c1 = f ? pid(i, nj - 2, k) : pid(i, 1, k);
            } else {
              c0 = f ? pid(i, j, nk - 1) : pid(i, j, 0);
              c1 = f ? pid(i, j, nk - 2) : pid(i, j, 1);
            }
            wall_fix(side, c0, c1, Sv, fc, fd, i);
          }
        }
      };
      const bool cutrow = d == 1 && cut_.active && ou >= cut_.k0 && ou < cut_.k1;
      face_row(0, fcA, fdA);
      for (int f = 1; f <= nfaces; ++f) {
        face_row(f, fcB, fdB);
        if (cutrow && f == cut_.j) {
          // The cut face as seen from below; the upper value replaces it after the update.
          cut_flux_row(0, f, ou, S, fcB, fdB);
        } else if (DISS && cutrow && (f == cut_.j - 1 || f == cut_.j + 1)) {
          cut_dissipation_row(f, ou, fdB, nu_[1].data(), 0);
        }
        const std::size_t o = d == 1 ? cid(0, f - 1, ou) : cid(0, ou, f - 1);
        for (int q = 0; q < 5; ++q) {
          double* __restrict qq = Q[q].data() + o;
          const double* __restrict a = fcA[q], * __restrict bb = fcB[q];
#pragma omp simd
          for (int i = 0; i < ni; ++i) qq[i] += bb[i] - a[i];
          if (DISS) {
            double* __restrict dd = DN + q * nc + o;
            const double* __restrict da = fdA[q], * __restrict db = fdB[q];
#pragma omp simd
            for (int i = 0; i < ni; ++i) dd[i] += db[i] - da[i];
          }
        }
        if (cutrow && f == cut_.j) cut_flux_row(1, f, ou, S, fcB, nullptr);
        for (int q = 0; q < 5; ++q) std::swap(fcA[q], fcB[q]), std::swap(fdA[q], fdB[q]);
      }
    }
  }
  // Blend the dissipation and form R = Q - D.
  for (int q = 0; q < 5; ++q) {
    double* __restrict rq = Q[q].data();
    double* __restrict dq = d_[q].data();
    const double* __restrict dn = DN + q * nc;
    if (DISS) {
      const double bm = init_d ? 0.0 : 1.0 - beta, bb = init_d ? 1.0 : beta;
#pragma omp parallel for simd num_threads(nthreads_) schedule(static)
      for (std::size_t c = 0; c < nc; ++c) {
        dq[c] = bb * dn[c] + bm * dq[c];
        rq[c] -= dq[c];
      }
    } else {
#pragma omp parallel for simd num_threads(nthreads_) schedule(static)
      for (std::size_t c = 0; c < nc; ++c) rq[c] -= dq[c];
    }
  }
}

void EulerSolver3D::set_reference_kernels(bool on) {
  reference_kernels_ = on;
  for (auto& c : coarse_) c->set_reference_kernels(on);
}

// Fused residual: one sweep over k-planes (OpenMP: contiguous k-ranges per thread). For
// each cell row (j, k) along i the i-, j- and k-face fluxes and dissipation are formed
// by the vectorised face kernel into small row buffers; the j-faces above the row and
// the k-faces behind it are kept for the next row / plane, so every face is evaluated
// once (plus one k-face plane per thread); R and the blended D are written once per
// cell. Wall and cut faces are corrected in separate passes over the row buffers. The
// arithmetic (and its order) is that of residual_reference.
template <bool DISS>
void EulerSolver3D::residual(double beta, bool init_d, FusedUpdate* fu, bool keep_d) {
  const int ni = ni_, nj = nj_, nk = nk_;
  const double k2 = s_.k2, k4 = s_.k4, e2min = s_.e2_floor;
  const auto &si = g_.si(), &sj = g_.sj(), &sk = g_.sk();
  const std::ptrdiff_t stj = NI_, stk = static_cast<std::ptrdiff_t>(NI_) * NJ_;
  const double bm = init_d ? 0.0 : 1.0 - beta, bb = init_d ? 1.0 : beta;
  const double* W[5] = {w_[0].data(), w_[1].data(), w_[2].data(), w_[3].data(), w_[4].data()};
  const double* P = p_.data();
  const double *IR = ir_.data(), *H = h_.data();
  // Row buffer lengths rounded to 4 (32 bytes: aligned SIMD stores and loads).
  const std::size_t rowI = (static_cast<std::size_t>(ni) + 4) & ~std::size_t{3},
                    row = (static_cast<std::size_t>(ni) + 3) & ~std::size_t{3};
  // Row buffers: i faces, j faces below and above, k faces (nj rows and a spare).
  const std::size_t nbuf = 10 * rowI + 20 * row + 10 * row * (nj + 1);
  if (fbuf_.size() != static_cast<std::size_t>(nthreads_) || fbuf_[0].size() != nbuf)
    fbuf_.assign(nthreads_, CellArray(nbuf, 0.0));
  const std::size_t npp = static_cast<std::size_t>(NI_) * NJ_;
  if (DISS && (nubuf_.size() != static_cast<std::size_t>(nthreads_) || nubuf_[0][0].size() != npp))
    nubuf_.assign(nthreads_, {PaddedArray(npp, 0.0), PaddedArray(npp, 0.0)});
  const bool wall[6] = {bc_[0] == Boundary::SlipWall, bc_[1] == Boundary::SlipWall,
                        bc_[2] == Boundary::SlipWall, bc_[3] == Boundary::SlipWall,
                        bc_[4] == Boundary::SlipWall, bc_[5] == Boundary::SlipWall};
  // Wall face: pressure extrapolated from c0, c1; no mass/energy flux, no dissipation.
  auto wall_fix = [&](std::size_t c0, std::size_t c1, double a, double b, double c,
                      double* const* fc, double* const* fd, int m) {
    const double pw0 = 1.5 * P[c0] - 0.5 * P[c1];
    const double pw = pw0 > 0.0 ? pw0 : P[c0];
    fc[0][m] = 0.0, fc[1][m] = pw * a, fc[2][m] = pw * b, fc[3][m] = pw * c, fc[4][m] = 0.0;
    for (int q = 0; q < 5; ++q) fd[q][m] = 0.0;
  };
  // nf faces of direction d from cell c (face vectors S from fo), with the metric MET;
  // nu: the sensor of direction d at cell c.
  auto faces = [&](auto met, int d, int nf, std::size_t c, std::ptrdiff_t ss, const FaceVectors& S,
                   std::size_t fo, const double* nu, double* const* fc, double* const* fd) {
    const double* Wc[5] = {W[0] + c, W[1] + c, W[2] + c, W[3] + c, W[4] + c};
    face_line3f<DISS, decltype(met)::value>(nf, Wc, P + c, IR + c, H + c, lam_[d].data() + c, nu,
                                            ss, S[0].data() + fo, S[1].data() + fo,
                                            S[2].data() + fo, k2, k4, e2min, fc, fd);
  };
  // The i and j sensors come from per-thread k-plane buffers (nup: plane k, indexed from
  // pid(-2, -2, k)), the k sensor from nu_[2].
  auto plane_nu = [&](const double* nup, std::size_t c, int k) {
    return DISS ? nup + (c - pid(-2, -2, k)) : nullptr;
  };
  // The face-vector components of each family (see FaceMetric), dispatched to the
  // kernel instance that reads only those (instances for the general, extruded and
  // wing grids).
  const bool ext = extruded_;
  using FM = FaceMetric;
  // j-face row jf (faces between cells (., jf-1, k) and (., jf, k)).
  auto jrow = [&](int jf, int k, double* const* fc, double* const* fd, const double* nup) {
    const std::size_t c = pid(0, jf, k), fo = g_.fj(0, jf, k);
    const double* nu = plane_nu(nup, c, k);
    with_metric<FM::Y, FM::XY, FM::XYZ>(
        metric_[1], [&](auto met) { faces(met, 1, ni, c, stj, sj, fo, nu, fc, fd); });
    if ((jf == 0 && wall[J0]) || (jf == nj && wall[J1]))
      for (int i = 0; i < ni; ++i)
        wall_fix(jf ? pid(i, nj - 1, k) : pid(i, 0, k), jf ? pid(i, nj - 2, k) : pid(i, 1, k),
                 sj[0][fo + i], sj[1][fo + i], sj[2][fo + i], fc, fd, i);
  };
  auto krow = [&](int j, int kf, double* const* fc, double* const* fd) {
    const std::size_t c = pid(0, j, kf), fo = g_.fk(0, j, kf);
    // Extruded: the k-face vectors of plane 0 (the same on every plane, kept in cache).
    const double* nu = DISS ? nu_[2].data() + c : nullptr;
    const std::size_t fm = ext ? g_.fk(0, j, 0) : fo;
    with_metric<FM::Z, FM::XZ, FM::XYZ>(
        metric_[2], [&](auto met) { faces(met, 2, ni, c, stk, sk, fm, nu, fc, fd); });
    if ((kf == 0 && wall[K0]) || (kf == nk && wall[K1]))
      for (int i = 0; i < ni; ++i)
        wall_fix(kf ? pid(i, j, nk - 1) : pid(i, j, 0), kf ? pid(i, j, nk - 2) : pid(i, j, 1),
                 sk[0][fo + i], sk[1][fo + i], sk[2][fo + i], fc, fd, i);
  };
  auto irow = [&](int j, int k, double* const* fc, double* const* fd, const double* nup) {
    const std::size_t c = pid(0, j, k), fo = g_.fi(0, j, k);
    const double* nu = plane_nu(nup, c, k);
    with_metric<FM::X, FM::XY, FM::XZ, FM::XYZ>(
        metric_[0], [&](auto met) { faces(met, 0, ni + 1, c, 1, si, fo, nu, fc, fd); });
    for (int side = 0; side < 2; ++side)
      if (wall[side]) {
        const int f = side ? ni : 0;
        wall_fix(side ? pid(ni - 1, j, k) : pid(0, j, k), side ? pid(ni - 2, j, k) : pid(1, j, k),
                 si[0][fo + f], si[1][fo + f], si[2][fo + f], fc, fd, f);
      }
  };
  // Fused stage update (see FusedUpdate): the sweep reads the planes k - 1 .. k + 2 of
  // the state in iteration k, row j of plane k - 1 last for the k-faces of row j, so
  // that row is updated right after them (in place from W0, or from W into the W0
  // buffer on the first stage). On several threads the two first and two last planes of
  // a k-range are also read by the neighbouring ranges: they are updated after a
  // barrier. R of the cells not yet updated is kept in per-thread plane slots (not in
  // r_): the two first and two last planes of the range, and a rolling one whose row j
  // takes R of plane k once that of plane k - 1 is used; the first stage sums the
  // density residual RMS there (plane by plane in cell order).
  const bool first = fu && fu->first;
  const std::size_t npl = static_cast<std::size_t>(ni) * nj;
  if (fu && (rbuf_.size() != static_cast<std::size_t>(nthreads_) || rbuf_[0].size() != 25 * npl))
    rbuf_.assign(nthreads_, CellArray(25 * npl, 0.0));
  const double* vol = g_.volume().data();
  const auto& usrc = first ? w_ : w0_;
  auto& udst = first ? w0_ : w_;
  const double ua = fu ? fu->a : 0.0, gm1 = fs_.gamma - 1.0;
  auto update_row = [&](int k, int j, const double* rs, double& norm) {
    double *Pw = p_.data(), *IRw = ir_.data(), *Hw = h_.data();
    const std::size_t b = pid(0, j, k), o = cid(0, j, k);
    if (first) {
      // R_rho / V vectorised in chunks, summed in cell order as before.
      const double* __restrict r0 = rs + static_cast<std::size_t>(j) * ni;
      const double* __restrict vo = vol + o;
      constexpr int CH = 64;
      alignas(64) double v[CH];
      for (int i0 = 0; i0 < ni; i0 += CH) {
        const int m = std::min(CH, ni - i0);
#pragma omp simd
        for (int i = 0; i < m; ++i) v[i] = r0[i0 + i] / vo[i0 + i];
        for (int i = 0; i < m; ++i) norm += v[i] * v[i];
      }
    }
    for (int q = 0; q < 5; ++q) {
      double* __restrict w = udst[q].data() + b;
      const double* __restrict w0 = usrc[q].data() + b;
      const double* __restrict r = rs + (static_cast<std::size_t>(q) * nj + j) * ni;
      const double* __restrict dt = dtv_.data() + o;
#pragma omp simd
      for (int i = 0; i < ni; ++i) w[i] = w0[i] - ua * dt[i] * r[i];
    }
    return primitive_span(udst, Pw, IRw, Hw, b, ni, gm1);
  };
  auto update_plane = [&](int k, const double* rs, double& norm) {
    int bad = 0;
    for (int j = 0; j < nj; ++j) bad += update_row(k, j, rs, norm);
    return bad;
  };
  int ubad = 0;
  double unorm = 0.0;
#pragma omp parallel num_threads(nthreads_) reduction(+ : ubad, unorm)
  {
    const int nt = omp_get_num_threads(), t = omp_get_thread_num();
    const int kb = static_cast<int>(static_cast<long long>(nk) * t / nt);
    const int ke = static_cast<int>(static_cast<long long>(nk) * (t + 1) / nt);
    auto deferred = [&](int k) { return nt > 1 && (k < kb + 2 || k >= ke - 2); };
    double* rb = fu ? rbuf_[t].data() : nullptr;
    auto rslot = [&](int k) {
      const int sl = !deferred(k) ? 4 : (k < kb + 2 ? k - kb : 2 + k - (ke - 2));
      return rb + static_cast<std::size_t>(sl) * 5 * npl;
    };
    double norm = 0.0;
    double* buf = fbuf_[t].data();
    double* nub[2] = {nullptr, nullptr};
    if (DISS) nub[0] = nubuf_[t][0].data(), nub[1] = nubuf_[t][1].data();
    double *fi[5], *di[5], *fa[5], *da[5], *fb[5], *db[5];
    for (int q = 0; q < 5; ++q) {
      fi[q] = buf + q * rowI, di[q] = buf + (5 + q) * rowI;
      double* o = buf + 10 * rowI;
      fa[q] = o + q * row, da[q] = o + (5 + q) * row;
      fb[q] = o + (10 + q) * row, db[q] = o + (15 + q) * row;
    }
    // k-face rows: slot j holds the faces behind cell row j (k), the spare receives
    // those ahead of it (k + 1) and then takes the slot's place.
    double* const kbase = buf + 10 * rowI + 20 * row;
    std::vector<double*> kslot(nj);
    for (int j = 0; j < nj; ++j) kslot[j] = kbase + static_cast<std::size_t>(j) * 10 * row;
    double* kspare = kbase + static_cast<std::size_t>(nj) * 10 * row;
    auto kptr = [&](double* o, double** fc, double** fd) {
      for (int q = 0; q < 5; ++q) fc[q] = o + q * row, fd[q] = o + (5 + q) * row;
    };
    if (kb < ke)
      for (int j = 0; j < nj; ++j) {
        double *fc[5], *fd[5];
        kptr(kslot[j], fc, fd);
        krow(j, kb, fc, fd);
      }
    for (int k = kb; k < ke; ++k) {
      const bool cutrow = cut_.active && k >= cut_.k0 && k < cut_.k1;
      const std::size_t ko = pid(-2, -2, k);
      if (DISS) sensor_plane(0, k, nub[0], ko), sensor_plane(1, k, nub[1], ko);
      jrow(0, k, fa, da, nub[1]);
      for (int j = 0; j < nj; ++j) {
        const int f = j + 1;
        jrow(f, k, fb, db, nub[1]);
        if (cutrow && f == cut_.j) {
          // The cut face as seen from below; the upper value replaces it after the update.
          cut_flux_row(0, f, k, sj, fb, db);
        } else if (DISS && cutrow && (f == cut_.j - 1 || f == cut_.j + 1)) {
          cut_dissipation_row(f, k, db, nub[1], ko);
        }
        double *kcl[5], *kdl[5], *kch[5], *kdh[5];
        kptr(kslot[j], kcl, kdl);
        kptr(kspare, kch, kdh);
        krow(j, k + 1, kch, kdh);
        irow(j, k, fi, di, nub[0]);
        if (fu && k - 1 >= kb && !deferred(k - 1)) ubad += update_row(k - 1, j, rslot(k - 1), norm);
        const std::size_t o = cid(0, j, k);
        for (int q = 0; q < 5; ++q) {
          double* __restrict rq =
              fu ? rslot(k) + (static_cast<std::size_t>(q) * nj + j) * ni : r_[q].data() + o;
          double* __restrict dq = d_[q].data() + o;
          const double* __restrict ci = fi[q], * __restrict ca = fa[q], * __restrict cb = fb[q], * __restrict cl = kcl[q], * __restrict ch = kch[q];
          if (DISS) {
            const double* __restrict ei = di[q], * __restrict ea = da[q], * __restrict eb = db[q], * __restrict el = kdl[q], * __restrict eh = kdh[q];
            // The first stage (init_d: D = the new dissipation, bb = 1) reads no old D;
            // the last dissipative one (!keep_d) stores none.
            auto acc = [&](auto init, auto keep) {
#pragma omp simd
              for (int i = 0; i < ni; ++i) {
                double qv = ci[i + 1] - ci[i];
                qv += cb[i] - ca[i];
                qv += ch[i] - cl[i];
                double dv = ei[i + 1] - ei[i];
                dv += eb[i] - ea[i];
                dv += eh[i] - el[i];
                double dnew;
                if constexpr (decltype(init)::value)
                  dnew = dv;
                else
                  dnew = bb * dv + bm * dq[i];
                if constexpr (decltype(keep)::value) dq[i] = dnew;
                rq[i] = qv - dnew;
              }
            };
            using T = std::true_type;
            using F = std::false_type;
            if (init_d)
              keep_d ? acc(T{}, T{}) : acc(T{}, F{});
            else
              keep_d ? acc(F{}, T{}) : acc(F{}, F{});
          } else {
#pragma omp simd
            for (int i = 0; i < ni; ++i) {
              double qv = ci[i + 1] - ci[i];
              qv += cb[i] - ca[i];
              qv += ch[i] - cl[i];
              rq[i] = qv - dq[i];
            }
          }
        }
        if (cutrow && f == cut_.j) cut_flux_row(1, f, k, sj, fb, nullptr);
        for (int q = 0; q < 5; ++q) std::swap(fa[q], fb[q]), std::swap(da[q], db[q]);
        std::swap(kslot[j], kspare);
      }
    }
    if (fu) {
      if (nt > 1) {
#pragma omp barrier
      }
      for (int k = kb; k < ke; ++k)
        if (deferred(k) || k == ke - 1) ubad += update_plane(k, rslot(k), norm);
    }
    unorm += norm;
  }
  if (fu) fu->bad = ubad, fu->norm = unorm;
}

// Variable-coefficient implicit residual smoothing (Martinelli & Jameson; Blazek Eq.
// 9.13 in 3D): eps_I = max(0, ((CFL / CFL*) / (1 + psi (lam_J + lam_K) / lam_I))^2 - 1) / 4,
// (1 - eps_I d_II)(1 - eps_J d_JJ)(1 - eps_K d_KK) R' = R, Neumann line ends, j lines
// broken at the wing cut.
void EulerSolver3D::compute_irs_factors(double ratio) {
  if (ratio <= 0.0) ratio = s_.cfl / s_.irs_cfl_star;
  const double psi = s_.irs_psi;
  const int ni = ni_, nj = nj_, nk = nk_;
  const std::size_t nc = static_cast<std::size_t>(ni) * nj * nk;
  for (int d = 0; d < 3; ++d) {
    if (eps_[d].size() != nc) eps_[d].assign(nc, 0.0);
    if (irs_cp_[d].size() != nc) irs_cp_[d].assign(nc, 0.0), irs_inv_[d].assign(nc, 0.0);
  }
  for (int d = 1; d < 3; ++d)
    if (irs_am_[d].size() != nc) irs_am_[d].assign(nc, 0.0);
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const std::size_t c = pid(i, j, k), o = cid(i, j, k);
        const double l[3] = {lam_[0][c], lam_[1][c], lam_[2][c]};
        for (int d = 0; d < 3; ++d) {
          const double f = ratio / (1.0 + psi * (l[(d + 1) % 3] + l[(d + 2) % 3]) / l[d]);
          eps_[d][o] = std::max(0.0, 0.25 * (f * f - 1.0));
        }
      }
      // Thomas factors (they depend on eps only: built once per cycle, used by every stage
      // and variable). i lines (stride 1):
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int jk = 0; jk < nj * nk; ++jk) {
    const std::size_t o = static_cast<std::size_t>(jk) * ni;
    const double* e = eps_[0].data() + o;
    double* cp = irs_cp_[0].data() + o;
    double* inv = irs_inv_[0].data() + o;
    double cprev = 0.0;
    for (int m = 0; m < ni; ++m) {
      const double b = 1.0 + e[m] * ((m > 0) + (m < ni - 1));
      const double a = m > 0 ? -e[m] : 0.0, cc = m < ni - 1 ? -e[m] : 0.0;
      const double den = b - a * cprev;
      inv[m] = 1.0 / den;
      cp[m] = cprev = cc / den;
    }
  }
  // j lines (for each k) and k lines (for each j), stored line-major as (m, i).
  for (int d = 1; d < 3; ++d) {
    const int n = d == 1 ? nj : nk, nouter = d == 1 ? nk : nj;
    const std::ptrdiff_t st = d == 1 ? ni : static_cast<std::ptrdiff_t>(ni) * nj;
#pragma omp parallel for num_threads(nthreads_) schedule(static)
    for (int ou = 0; ou < nouter; ++ou) {
      const std::size_t base = d == 1 ? cid(0, 0, ou) : cid(0, ou, 0);
      const std::size_t fo = static_cast<std::size_t>(ou) * n * ni;
      const double* e = eps_[d].data() + base;
      double* cp = irs_cp_[d].data() + fo;
      double* inv = irs_inv_[d].data() + fo;
      double* am = irs_am_[d].data() + fo;
      const bool cutk = d == 1 && cut_.active && ou >= cut_.k0 && ou < cut_.k1;
      // link(m, i): between cells m-1 and m along the line.
      auto link = [&](int m, int i) {
        if (m <= 0 || m >= n) return false;
        if (cutk && m == cut_.j && i >= cut_.i0 && i < cut_.i1) return false;
        return true;
      };
      for (int m = 0; m < n; ++m)
        for (int i = 0; i < ni; ++i) {
          const std::size_t c = static_cast<std::size_t>(m) * ni + i;
          const double em = e[m * st + i];
          const bool lo = link(m, i), hi = link(m + 1, i);
          const double a = lo ? -em : 0.0, cc = hi ? -em : 0.0;
          const double b = 1.0 + em * (lo + hi);
          const double cprev = m > 0 ? cp[c - ni] : 0.0;
          const double den = b - a * cprev;
          inv[c] = 1.0 / den;
          cp[c] = cc / den;
          am[c] = a;
        }
    }
  }
}

void EulerSolver3D::scale_residual(const double* f, bool divide) {
  const std::size_t nc = static_cast<std::size_t>(ni_) * nj_ * nk_;
  for (int q = 0; q < 5; ++q) {
    double* __restrict r = r_[q].data();
    if (divide) {
#pragma omp parallel for simd num_threads(nthreads_) schedule(static)
      for (std::size_t c = 0; c < nc; ++c) r[c] /= f[c];
    } else {
#pragma omp parallel for simd num_threads(nthreads_) schedule(static)
      for (std::size_t c = 0; c < nc; ++c) r[c] *= f[c];
    }
  }
}

// (1 - eps_I d_II)(1 - eps_J d_JJ)(1 - eps_K d_KK) R' = R with the factors of
// compute_irs_factors.
void EulerSolver3D::smooth_residual() {
  const int ni = ni_, nj = nj_, nk = nk_;
  // i lines (stride 1): the nj lines of a k plane advance together (independent
  // recurrences, so the sweep is not bound by the latency of one line's chain).
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int k = 0; k < nk; ++k) {
    const std::size_t o = static_cast<std::size_t>(k) * nj * ni;
    const double* __restrict e = eps_[0].data() + o;
    const double* __restrict cp = irs_cp_[0].data() + o;
    const double* __restrict inv = irs_inv_[0].data() + o;
    // The five variables together: the factors are loaded once per cell.
    double *__restrict x0 = r_[0].data() + o, *__restrict x1 = r_[1].data() + o,
                       *__restrict x2 = r_[2].data() + o, *__restrict x3 = r_[3].data() + o,
                       *__restrict x4 = r_[4].data() + o;
    for (int j = 0; j < nj; ++j) {
      const std::size_t c = static_cast<std::size_t>(j) * ni;
      const double iv = inv[c];
      x0[c] *= iv, x1[c] *= iv, x2[c] *= iv, x3[c] *= iv, x4[c] *= iv;
    }
    for (int m = 1; m < ni; ++m)
      for (int j = 0; j < nj; ++j) {
        const std::size_t c = static_cast<std::size_t>(j) * ni + m;
        const double ec = e[c], iv = inv[c];
        x0[c] = (x0[c] + ec * x0[c - 1]) * iv;
        x1[c] = (x1[c] + ec * x1[c - 1]) * iv;
        x2[c] = (x2[c] + ec * x2[c - 1]) * iv;
        x3[c] = (x3[c] + ec * x3[c - 1]) * iv;
        x4[c] = (x4[c] + ec * x4[c - 1]) * iv;
      }
    for (int m = ni - 2; m >= 0; --m)
      for (int j = 0; j < nj; ++j) {
        const std::size_t c = static_cast<std::size_t>(j) * ni + m;
        const double cc = cp[c];
        x0[c] -= cc * x0[c + 1];
        x1[c] -= cc * x1[c + 1];
        x2[c] -= cc * x2[c + 1];
        x3[c] -= cc * x3[c + 1];
        x4[c] -= cc * x4[c + 1];
      }
  }
  // j lines (for each k) and k lines (for each j), vectorised across i.
  for (int d = 1; d < 3; ++d) {
    const int n = d == 1 ? nj : nk, nouter = d == 1 ? nk : nj;
    const std::ptrdiff_t st = d == 1 ? ni : static_cast<std::ptrdiff_t>(ni) * nj;
#pragma omp parallel for num_threads(nthreads_) schedule(static)
    for (int ou = 0; ou < nouter; ++ou) {
      const std::size_t base = d == 1 ? cid(0, 0, ou) : cid(0, ou, 0);
      const std::size_t fo = static_cast<std::size_t>(ou) * n * ni;
      const double* cp = irs_cp_[d].data() + fo;
      const double* inv = irs_inv_[d].data() + fo;
      const double* am = irs_am_[d].data() + fo;
      // The five variables together (the factors are loaded once per cell).
      double* x[5];
      for (int q = 0; q < 5; ++q) x[q] = r_[q].data() + base;
      for (int q = 0; q < 5; ++q)
        for (int i = 0; i < ni; ++i) x[q][i] *= inv[i];
      for (int m = 1; m < n; ++m) {
        const std::ptrdiff_t om = m * st, op = (m - 1) * st;
        double* __restrict m0 = x[0] + om, * __restrict m1 = x[1] + om, * __restrict m2 = x[2] + om, * __restrict m3 = x[3] + om, * __restrict m4 = x[4] + om;
        const double* __restrict p0 = x[0] + op, * __restrict p1 = x[1] + op, * __restrict p2 = x[2] + op, * __restrict p3 = x[3] + op, * __restrict p4 = x[4] + op;
        const double* __restrict a = am + static_cast<std::size_t>(m) * ni;
        const double* __restrict iv = inv + static_cast<std::size_t>(m) * ni;
#pragma omp simd
        for (int i = 0; i < ni; ++i) {
          const double ai = a[i], vi = iv[i];
          m0[i] = (m0[i] - ai * p0[i]) * vi;
          m1[i] = (m1[i] - ai * p1[i]) * vi;
          m2[i] = (m2[i] - ai * p2[i]) * vi;
          m3[i] = (m3[i] - ai * p3[i]) * vi;
          m4[i] = (m4[i] - ai * p4[i]) * vi;
        }
      }
      for (int m = n - 2; m >= 0; --m) {
        const std::ptrdiff_t om = m * st, on = (m + 1) * st;
        double* __restrict m0 = x[0] + om, * __restrict m1 = x[1] + om, * __restrict m2 = x[2] + om, * __restrict m3 = x[3] + om, * __restrict m4 = x[4] + om;
        const double* __restrict n0 = x[0] + on, * __restrict n1 = x[1] + on, * __restrict n2 = x[2] + on, * __restrict n3 = x[3] + on, * __restrict n4 = x[4] + on;
        const double* __restrict c = cp + static_cast<std::size_t>(m) * ni;
#pragma omp simd
        for (int i = 0; i < ni; ++i) {
          const double ci = c[i];
          m0[i] -= ci * n0[i];
          m1[i] -= ci * n1[i];
          m2[i] -= ci * n2[i];
          m3[i] -= ci * n3[i];
          m4[i] -= ci * n4[i];
        }
      }
    }
  }
}

std::vector<double> EulerSolver3D::iterate(int ncycles) { return run_cycles(ncycles, false); }

void EulerSolver3D::start_unsteady() {
  const std::size_t nc = static_cast<std::size_t>(ni_) * nj_ * nk_;
  for (int q = 0; q < 5; ++q) wn_[q].assign(nc, 0.0), wnm1_[q].assign(nc, 0.0);
  unsteady_ = true;
  nsteps_ = 0;
  dt_phys_ = 0.0;
}

void EulerSolver3D::begin_physical_step(double dt) {
  if (!unsteady_) start_unsteady();
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    std::ostringstream os;
    os << "begin_physical_step: time step must be positive, got " << dt;
    throw std::invalid_argument(os.str());
  }
  if (nsteps_ > 0 && std::abs(dt - dt_phys_) > 1e-12 * dt) {
    std::ostringstream os;
    os << "begin_physical_step: the BDF2 scheme needs a constant time step; got " << dt << " after "
       << dt_phys_ << " (call start_unsteady() to restart)";
    throw std::invalid_argument(os.str());
  }
  for (int q = 0; q < 5; ++q) {
    std::swap(wnm1_[q], wn_[q]);
    for (int k = 0; k < nk_; ++k)
      for (int j = 0; j < nj_; ++j)
        for (int i = 0; i < ni_; ++i) wn_[q][cid(i, j, k)] = w_[q][pid(i, j, k)];
  }
  if (nsteps_ == 0)
    bdf_a0_ = 1.0, bdf_a1_ = -1.0, bdf_a2_ = 0.0;
  else
    bdf_a0_ = 1.5, bdf_a1_ = -2.0, bdf_a2_ = 0.5;
  dt_phys_ = dt;
  ++nsteps_;
  first_residual_ = -1.0;
}

std::vector<double> EulerSolver3D::pseudo_iterate(int ncycles) {
  if (!unsteady_ || nsteps_ == 0)
    throw std::logic_error("pseudo_iterate: call begin_physical_step(dt) first");
  return run_cycles(ncycles, true);
}

void EulerSolver3D::get_time_levels(double* out) const {
  const std::size_t nc = static_cast<std::size_t>(ni_) * nj_ * nk_;
  for (int q = 0; q < 5; ++q)
    for (std::size_t c = 0; c < nc; ++c) {
      out[q * nc + c] = unsteady_ ? wn_[q][c] : 0.0;
      out[(5 + q) * nc + c] = unsteady_ ? wnm1_[q][c] : 0.0;
    }
}

void EulerSolver3D::set_time_levels(const double* in, std::size_t n, int nsteps, double dt) {
  const std::size_t nc = static_cast<std::size_t>(ni_) * nj_ * nk_;
  if (n != 10 * nc) {
    std::ostringstream os;
    os << "set_time_levels: expected 2*5*nk*nj*ni = " << 10 * nc << " values, got " << n;
    throw std::invalid_argument(os.str());
  }
  if (nsteps < 0 || (nsteps > 0 && !(dt > 0.0)))
    throw std::invalid_argument("set_time_levels: need nsteps >= 0 and dt > 0 when nsteps > 0");
  start_unsteady();
  for (int q = 0; q < 5; ++q)
    for (std::size_t c = 0; c < nc; ++c)
      wn_[q][c] = in[q * nc + c], wnm1_[q][c] = in[(5 + q) * nc + c];
  nsteps_ = nsteps;
  dt_phys_ = dt;
  if (nsteps_ == 1)
    bdf_a0_ = 1.0, bdf_a1_ = -1.0, bdf_a2_ = 0.0;
  else if (nsteps_ > 1)
    bdf_a0_ = 1.5, bdf_a1_ = -2.0, bdf_a2_ = 0.5;
  first_residual_ = -1.0;
}

void EulerSolver3D::add_time_source() {
  // R* = R + V (a0 W + a1 W^n + a2 W^{n-1}) / dt
  const double a0 = bdf_a0_, a1 = bdf_a1_, a2 = bdf_a2_, idt = 1.0 / dt_phys_;
  const double* vol = g_.volume().data();
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int k = 0; k < nk_; ++k)
    for (int j = 0; j < nj_; ++j) {
      const std::size_t b = pid(0, j, k), o = cid(0, j, k);
      for (int q = 0; q < 5; ++q)
        for (int i = 0; i < ni_; ++i) {
          const std::size_t c = o + i;
          r_[q][c] += vol[c] * idt * (a0 * w_[q][b + i] + a1 * wn_[q][c] + a2 * wnm1_[q][c]);
        }
    }
}

void EulerSolver3D::add_forcing() {
  for (int q = 0; q < 5; ++q) {
    double* __restrict r = r_[q].data();
    const double* __restrict f = forcing_[q].data();
    const std::size_t n = r_[q].size();
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) r[k] += f[k];
  }
}

double EulerSolver3D::stage_loop(bool dual) {
  const int ns = static_cast<int>(s_.alpha.size());
  const std::size_t nc = static_cast<std::size_t>(ni_) * nj_ * nk_;
  double res0 = 0.0;
  for (int st = 0; st < ns; ++st) {
    apply_bc();
    pressure_and_check();
    if (st == 0) {
      spectral_radii(true);
      if (s_.irs_cfl_star > 0.0) compute_irs_factors();
    }
    // Steady single-grid stages without smoothing update the state inside the sweep.
    // Enthalpy damping (steady, finest level): in the separate update below.
    const double ed = dual || unsteady_ ? 0.0 : s_.enthalpy_damping;
    const bool fused =
        !reference_kernels_ && !dual && !has_forcing_ && !(s_.irs_cfl_star > 0.0) && !(ed > 0.0);
    FusedUpdate fu;
    fu.a = s_.alpha[st];
    fu.first = st == 0;
    if (fused) prim_ready_ = false;
    if (st == 0 || s_.beta[st] > 0.0) {
      sensor(reference_kernels_ ? 0 : 2);
      if (reference_kernels_)
        residual_reference<true>(s_.beta[st], st == 0);
      else
        residual<true>(s_.beta[st], st == 0, fused ? &fu : nullptr, st + 1 < ns);
    } else if (reference_kernels_) {
      residual_reference<false>(0.0, false);
    } else {
      residual<false>(0.0, false, fused ? &fu : nullptr);
    }
    if (has_forcing_) add_forcing();
    if (dual) add_time_source();
    if (st == 0 && fused) {
      res0 = std::sqrt(fu.norm / static_cast<double>(nc));
    } else if (st == 0) {
      double sum = 0.0;
#pragma omp parallel for num_threads(nthreads_) reduction(+ : sum) schedule(static)
      for (std::size_t c = 0; c < nc; ++c) {
        const double v = r_[0][c] / g_.volume()[c];
        sum += v * v;
      }
      res0 = std::sqrt(sum / static_cast<double>(nc));
    }
    if (s_.irs_cfl_star > 0.0 && !s_.irs_weighted) {
      smooth_residual();
    } else if (s_.irs_cfl_star > 0.0) {
      // Smooth the local-time-step-scaled residual dt R (the update), not R: R is a
      // flux sum (extensive), and smoothing it hands the residual of a large cell to its
      // small neighbour with its own (larger) dt, amplifying by the cell-size ratio on
      // strongly stretched grids (wing grids, ratio ~2 per cell: CFL >= 4 diverged).
      // The update below then takes r_ = smoothed dt R as it is (dt factor 1).
      scale_residual(dtv_.data(), false);
      smooth_residual();
    }
    const bool rdt = s_.irs_cfl_star > 0.0 && s_.irs_weighted;
    if (rdt && ones_.size() != nc) ones_.assign(nc, 1.0);
    const double a = s_.alpha[st];
    // The update also forms the interior pressure, 1/rho and enthalpy (and checks
    // positivity) while the row is in cache: for the next stage and, after the last
    // one, for the first stage of the next cycle unless the state is changed between
    // (set_state, multigrid transfers: prim_ready_ = false).
    prim_ready_ = false;
    const double gm1 = fs_.gamma - 1.0;
    double *P = p_.data(), *IR = ir_.data(), *H = h_.data();
    int bad = 0;
    // W0 = W on the first stage by swapping the buffers (no copy): the update writes
    // every interior cell of the other buffer, apply_bc its ghosts before they are read.
    const bool first = st == 0;
    if (first)
      for (int q = 0; q < 5; ++q) std::swap(w_[q], w0_[q]);
    if (fused) {
      bad = fu.bad;
    } else if (ed > 0.0) {
      // Jameson's enthalpy damping: W = W0 - a dt R - a ed (H - H_inf)/H_inf (rho, rho u,
      // rho v, rho w, rho H) of the current state (W0 on the first stage), whose p, 1/rho
      // and rho H are those of pressure_and_check (replaced row by row after the update).
      const double ihinf = 1.0 / (fs_.gamma * pinf_ / rinf_ / gm1 +
                                  0.5 * (uinf_ * uinf_ + vinf_ * vinf_ + winf_ * winf_));
      const double aed = a * ed;
#pragma omp parallel for num_threads(nthreads_) reduction(+ : bad) schedule(static)
      for (int k = 0; k < nk_; ++k)
        for (int j = 0; j < nj_; ++j) {
          const std::size_t b = pid(0, j, k), o = cid(0, j, k);
          const double* __restrict hr = H + b;
          const double* __restrict ir = IR + b;
          const double* __restrict dt = dtv_.data() + o;
          for (int q = 0; q < 5; ++q) {
            double* w = w_[q].data() + b;
            const double* w0 = w0_[q].data() + b;
            const double* wc = first ? w0 : w;
            const double* __restrict r = r_[q].data() + o;
            for (int i = 0; i < ni_; ++i) {
              const double damp = aed * (hr[i] * ir[i] * ihinf - 1.0);
              const double f = rdt ? a : a * dt[i];
              w[i] = w0[i] - f * r[i] - damp * (q == 4 ? hr[i] : wc[i]);
            }
          }
          bad += primitive_span(w_, P, IR, H, b, ni_, gm1);
        }
    } else if (!dual) {
#pragma omp parallel for num_threads(nthreads_) reduction(+ : bad) schedule(static)
      for (int k = 0; k < nk_; ++k)
        for (int j = 0; j < nj_; ++j) {
          const std::size_t b = pid(0, j, k), o = cid(0, j, k);
          for (int q = 0; q < 5; ++q) {
            double* __restrict w = w_[q].data() + b;
            const double* __restrict w0 = w0_[q].data() + b;
            const double* __restrict r = r_[q].data() + o;
            const double* __restrict dt = dtv_.data() + o;
            if (rdt) {
              // dt factor 1: (a * 1) * r = a * r exactly, without reading a field of ones.
#pragma omp simd
              for (int i = 0; i < ni_; ++i) w[i] = w0[i] - a * r[i];
            } else {
#pragma omp simd
              for (int i = 0; i < ni_; ++i) w[i] = w0[i] - a * dt[i] * r[i];
            }
          }
          bad += primitive_span(w_, P, IR, H, b, ni_, gm1);
        }
    } else {
      // Point-implicit a0 term: W (1 + a dtau a0/dt) = W0 - a dtau/V R* + a dtau a0 W_cur/dt.
      const double* vol = g_.volume().data();
      const double ca = a * bdf_a0_ / dt_phys_;
#pragma omp parallel for num_threads(nthreads_) reduction(+ : bad) schedule(static)
      for (int k = 0; k < nk_; ++k)
        for (int j = 0; j < nj_; ++j) {
          const std::size_t b = pid(0, j, k), o = cid(0, j, k);
          for (int q = 0; q < 5; ++q) {
            double* w = w_[q].data() + b;
            const double* w0 = w0_[q].data() + b;
            // The current state: W, or W0 on the first stage (W holds none then).
            const double* wc = first ? w0 : w;
            const double* __restrict r = r_[q].data() + o;
            const double* __restrict dt = dtv_.data() + o;
            const double* __restrict dr = (rdt ? ones_.data() : dtv_.data()) + o;
            const double* __restrict v = vol + o;
            for (int i = 0; i < ni_; ++i) {
              const double dtau = dt[i] * v[i];
              w[i] = (w0[i] - a * dr[i] * r[i] + ca * dtau * wc[i]) / (1.0 + ca * dtau);
            }
          }
          bad += primitive_span(w_, P, IR, H, b, ni_, gm1);
        }
    }
    if (bad) fail();
    prim_ready_ = true;
    ++stage_count_;
  }
  last_residual_ = res0;
  return res0;
}

std::vector<double> EulerSolver3D::run_cycles(int ncycles, bool dual) {
  std::vector<double> hist;
  for (int n = 0; n < ncycles; ++n) {
    double res0;
    if (coarse_.empty()) {
      res0 = stage_loop(dual);
    } else {
      mg_cycle(0, dual);
      res0 = last_residual_;
    }
    ++cycle_count_;
    if (!std::isfinite(res0)) {
      pressure_and_check();
      throw std::runtime_error("EulerSolver3D: residual is not finite");
    }
    if (first_residual_ < 0.0) first_residual_ = res0;
    if (first_residual_ > 0.0 && res0 > s_.blowup_factor * first_residual_) {
      std::ostringstream os;
      os << "EulerSolver3D: residual blow-up at cycle " << cycle_count_
         << "; reduce the CFL number";
      throw std::runtime_error(os.str());
    }
    hist.push_back(res0);
  }
  apply_bc();
  pressure_and_check();
  return hist;
}

WallSurface3D EulerSolver3D::wall_surface(Side3 side) const {
  if (bc_[side] != Boundary::SlipWall) {
    std::ostringstream os;
    os << "wall_surface: side " << side3_name(side) << " is not a slip wall";
    throw std::invalid_argument(os.str());
  }
  const double gm1 = fs_.gamma - 1.0;
  auto pc = [&](std::size_t c) {
    return gm1 *
           (w_[4][c] -
            0.5 * (w_[1][c] * w_[1][c] + w_[2][c] * w_[2][c] + w_[3][c] * w_[3][c]) / w_[0][c]);
  };
  const int d = side / 2;
  const bool hi = side % 2;
  const int na = d == 0 ? nj_ : ni_, nb = d == 2 ? nj_ : nk_;
  const int n = d == 0 ? ni_ : (d == 1 ? nj_ : nk_);
  WallSurface3D ws;
  for (int b = 0; b < nb; ++b)
    for (int a = 0; a < na; ++a) {
      const int l0 = hi ? n - 1 : 0, l1 = hi ? n - 2 : 1, fidx = hi ? n : 0;
      std::size_t c0, c1, f;
      const std::array<CellArray, 3>* S;
      int vi[4], vj[4], vk[4];
      if (d == 0) {
        c0 = pid(l0, a, b), c1 = pid(l1, a, b), f = g_.fi(fidx, a, b), S = &g_.si();
        const int ii[4] = {fidx, fidx, fidx, fidx}, jj[4] = {a, a + 1, a + 1, a},
                  kk[4] = {b, b, b + 1, b + 1};
        std::copy(ii, ii + 4, vi), std::copy(jj, jj + 4, vj), std::copy(kk, kk + 4, vk);
      } else if (d == 1) {
        c0 = pid(a, l0, b), c1 = pid(a, l1, b), f = g_.fj(a, fidx, b), S = &g_.sj();
        const int ii[4] = {a, a, a + 1, a + 1}, jj[4] = {fidx, fidx, fidx, fidx},
                  kk[4] = {b, b + 1, b + 1, b};
        std::copy(ii, ii + 4, vi), std::copy(jj, jj + 4, vj), std::copy(kk, kk + 4, vk);
      } else {
        c0 = pid(a, b, l0), c1 = pid(a, b, l1), f = g_.fk(a, b, fidx), S = &g_.sk();
        const int ii[4] = {a, a + 1, a + 1, a}, jj[4] = {b, b, b + 1, b + 1},
                  kk[4] = {fidx, fidx, fidx, fidx};
        std::copy(ii, ii + 4, vi), std::copy(jj, jj + 4, vj), std::copy(kk, kk + 4, vk);
      }
      const double sg = hi ? -1.0 : 1.0;
      double xm = 0, ym = 0, zm = 0;
      for (int m = 0; m < 4; ++m) {
        xm += 0.25 * g_.xv(vi[m], vj[m], vk[m]);
        ym += 0.25 * g_.yv(vi[m], vj[m], vk[m]);
        zm += 0.25 * g_.zv(vi[m], vj[m], vk[m]);
      }
      const double pw0 = 1.5 * pc(c0) - 0.5 * pc(c1);
      ws.x.push_back(xm), ws.y.push_back(ym), ws.z.push_back(zm);
      ws.sx.push_back(sg * (*S)[0][f]), ws.sy.push_back(sg * (*S)[1][f]);
      ws.sz.push_back(sg * (*S)[2][f]);
      ws.p.push_back(pw0 > 0.0 ? pw0 : pc(c0));
    }
  return ws;
}

void EulerSolver3D::set_multigrid(int levels, int cycle_index) {
  if (levels < 1 || levels > 8) {
    std::ostringstream os;
    os << "set_multigrid: levels must be in [1, 8], got " << levels;
    throw std::invalid_argument(os.str());
  }
  if (cycle_index != 1 && cycle_index != 2) {
    std::ostringstream os;
    os << "set_multigrid: cycle_index must be 1 (V) or 2 (W), got " << cycle_index;
    throw std::invalid_argument(os.str());
  }
  const int m = 1 << (levels - 1);
  if (cut_.active && (cut_.j % m || cut_.i0 % m || cut_.i1 % m || cut_.k0 % m || cut_.k1 % m ||
                      cut_.j / m < 2 || cut_.j / m > nj_ / m - 2)) {
    std::ostringstream os;
    os << "set_multigrid: the wing cut (j = " << cut_.j << ", i in [" << cut_.i0 << ", " << cut_.i1
       << "), k in [" << cut_.k0 << ", " << cut_.k1 << ")) cannot be carried to " << levels
       << " levels: its indices must be divisible by " << m
       << " and the coarsest cut must lie in [2, nj - 2]";
    throw std::invalid_argument(os.str());
  }
  std::vector<std::unique_ptr<EulerSolver3D>> built;
  const Grid3D* g = &g_;
  for (int l = 1; l < levels; ++l) {
    const int ni = g->ni(), nj = g->nj(), nk = g->nk();
    if (ni % 2 || nj % 2 || nk % 2 || ni / 2 < 2 || nj / 2 < 2 || nk / 2 < 2) {
      std::ostringstream os;
      os << "set_multigrid: level " << l - 1 << " grid (" << ni << " x " << nj << " x " << nk
         << " cells) cannot be coarsened for level " << l
         << " (needs even counts and at least 4 cells per direction)";
      throw std::invalid_argument(os.str());
    }
    const int nic = ni / 2, njc = nj / 2, nkc = nk / 2;
    const std::size_t nv = static_cast<std::size_t>(nic + 1) * (njc + 1) * (nkc + 1);
    std::vector<double> x(nv), y(nv), z(nv);
    for (int k = 0; k <= nkc; ++k)
      for (int j = 0; j <= njc; ++j)
        for (int i = 0; i <= nic; ++i) {
          const std::size_t v = (static_cast<std::size_t>(k) * (njc + 1) + j) * (nic + 1) + i;
          x[v] = g->xv(2 * i, 2 * j, 2 * k);
          y[v] = g->yv(2 * i, 2 * j, 2 * k);
          z[v] = g->zv(2 * i, 2 * j, 2 * k);
        }
    SchemeSettings sc = s_;
    // No enthalpy damping on the coarse levels (it is not part of the FAS forcing, and
    // restricted states do not have H = H_inf exactly).
    sc.enthalpy_damping = 0.0;
    sc.k4 = 0.0;
    sc.e2_floor = s_.coarse_dissipation;
    sc.cfl = coarse_cfl_factor(s_.irs_cfl_star > 0.0, cycle_index) * s_.cfl;
    const double sideslip = std::asin(std::max(-1.0, std::min(1.0, winf_ / fs_.mach)));
    auto c =
        std::make_unique<EulerSolver3D>(Grid3D(nic, njc, nkc, x, y, z), bc_, fs_, sc, sideslip);
    const std::size_t nc = static_cast<std::size_t>(nic) * njc * nkc;
    for (int q = 0; q < 5; ++q) {
      c->forcing_[q].assign(nc, 0.0);
      c->wmg0_[q].assign(nc, 0.0);
    }
    c->has_forcing_ = true;
    c->reference_kernels_ = reference_kernels_;
    built.push_back(std::move(c));
    g = &built.back()->g_;
  }
  for (const auto& c : coarse_)
    retired_work_ += static_cast<double>(c->stage_count_) * c->ni_ * c->nj_ * c->nk_ /
                     (static_cast<double>(ni_) * nj_ * nk_);
  coarse_ = std::move(built);
  mg_gamma_ = cycle_index;
  if (!coarse_.empty()) propagate_cut();
}

double EulerSolver3D::work_units() const {
  const double ns = static_cast<double>(s_.alpha.size());
  double w = static_cast<double>(stage_count_) + retired_work_;
  for (const auto& c : coarse_)
    w += static_cast<double>(c->stage_count_) * c->ni_ * c->nj_ * c->nk_ /
         (static_cast<double>(ni_) * nj_ * nk_);
  return w / ns;
}

// The wing cut on every coarse level: coarse face (I, K) covers the fine faces
// (2I..2I+1, 2K..2K+1); its displaced normal is the normalised area-weighted mean of
// theirs and its surface velocity the area-weighted mean.
void EulerSolver3D::propagate_cut() {
  for (std::size_t l = 0; l < coarse_.size(); ++l) {
    const EulerSolver3D& f = l == 0 ? *this : *coarse_[l - 1];
    EulerSolver3D& c = *coarse_[l];
    if (!f.cut_.active) {
      c.cut_ = Cut{};
      continue;
    }
    const Cut& fc = f.cut_;
    if (fc.j % 2 || fc.i0 % 2 || fc.i1 % 2 || fc.k0 % 2 || fc.k1 % 2) {
      std::ostringstream os;
      os << "multigrid: the wing cut of level " << l << " (j = " << fc.j << ", i in [" << fc.i0
         << ", " << fc.i1 << "), k in [" << fc.k0 << ", " << fc.k1
         << ")) has odd indices and cannot be coarsened; reduce the multigrid levels";
      throw std::invalid_argument(os.str());
    }
    c.set_wing_cut(fc.j / 2, fc.i0 / 2, fc.i1 / 2, fc.k0 / 2, fc.k1 / 2);
    const auto& sjf = f.g_.sj();
    for (int K = c.cut_.k0; K < c.cut_.k1; ++K)
      for (int I = c.cut_.i0; I < c.cut_.i1; ++I) {
        const std::size_t fcf = c.cut_face(I, K);
        for (int sd = 0; sd < 2; ++sd) {
          double n[3] = {0, 0, 0}, vb[3] = {0, 0, 0}, at = 0.0;
          for (int dk = 0; dk < 2; ++dk)
            for (int di = 0; di < 2; ++di) {
              const int i = 2 * I + di, k = 2 * K + dk;
              const std::size_t fg = f.g_.fj(i, fc.j, k), ff = f.cut_face(i, k);
              const double a = std::sqrt(sjf[0][fg] * sjf[0][fg] + sjf[1][fg] * sjf[1][fg] +
                                         sjf[2][fg] * sjf[2][fg]);
              at += a;
              for (int q = 0; q < 3; ++q) {
                n[q] += a * fc.n[sd][q][ff];
                vb[q] += a * fc.vb[sd][q][ff];
              }
            }
          const double ln = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
          for (int q = 0; q < 3; ++q) {
            c.cut_.n[sd][q][fcf] = n[q] / ln;
            c.cut_.vb[sd][q][fcf] = vb[q] / at;
          }
        }
      }
  }
}

void EulerSolver3D::full_residual(bool dual) {
  apply_bc();
  pressure_and_check();
  spectral_radii();
  sensor(reference_kernels_ ? 0 : 2);
  if (reference_kernels_)
    residual_reference<true>(1.0, true);
  else
    residual<true>(1.0, true);
  if (has_forcing_) add_forcing();
  if (dual) add_time_source();
  ++stage_count_;
}

// One FAS cycle from level l down (Jameson's saw-tooth cycle as in 2D: smoothing on the
// way down only, mg_gamma_ visits of each coarser level). In dual time the coarse
// levels carry the implicit part V a0 W / dt (their W^n, W^{n-1} are zero; the
// constant part enters the forcing).
void EulerSolver3D::mg_cycle(int l, bool dual) {
  EulerSolver3D& f = level(l);
  auto prep_dual = [&](EulerSolver3D& e) {
    const std::size_t nc = static_cast<std::size_t>(e.ni_) * e.nj_ * e.nk_;
    for (int q = 0; q < 5; ++q)
      if (e.wn_[q].size() != nc) e.wn_[q].assign(nc, 0.0), e.wnm1_[q].assign(nc, 0.0);
    e.dt_phys_ = dt_phys_, e.bdf_a0_ = bdf_a0_, e.bdf_a1_ = 0.0, e.bdf_a2_ = 0.0;
    e.unsteady_ = true;
  };
  if (l > 0 && dual) prep_dual(f);
  f.stage_loop(dual);
  if (l + 1 >= multigrid_levels()) return;
  EulerSolver3D& c = level(l + 1);
  f.full_residual(dual);
  const int nic = c.ni_, njc = c.nj_, nkc = c.nk_, nif = f.ni_, njf = f.nj_, nkf = f.nk_;
  const double* vol = f.g_.volume().data();
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int K = 0; K < nkc; ++K)
    for (int J = 0; J < njc; ++J)
      for (int I = 0; I < nic; ++I) {
        const std::size_t cc = c.cid(I, J, K);
        double vs = 0.0, ws[5] = {0, 0, 0, 0, 0}, rs[5] = {0, 0, 0, 0, 0};
        for (int dk = 0; dk < 2; ++dk)
          for (int dj = 0; dj < 2; ++dj)
            for (int di = 0; di < 2; ++di) {
              const int i = 2 * I + di, j = 2 * J + dj, k = 2 * K + dk;
              const std::size_t o = f.cid(i, j, k), pp = f.pid(i, j, k);
              vs += vol[o];
              for (int q = 0; q < 5; ++q) {
                ws[q] += vol[o] * f.w_[q][pp];
                rs[q] += f.r_[q][o];
              }
            }
        for (int q = 0; q < 5; ++q) {
          const double wc = ws[q] / vs;
          c.w_[q][c.pid(I, J, K)] = wc;
          c.wmg0_[q][cc] = wc;
          c.forcing_[q][cc] = rs[q];
        }
      }
  c.prim_ready_ = false;
  if (dual) prep_dual(c);
  c.has_forcing_ = false;
  c.full_residual(dual);
  c.has_forcing_ = true;
  for (int q = 0; q < 5; ++q)
    for (std::size_t k = 0; k < c.forcing_[q].size(); ++k) c.forcing_[q][k] -= c.r_[q][k];
  const int visits = (l + 2 < multigrid_levels()) ? mg_gamma_ : 1;
  for (int v = 0; v < visits; ++v) mg_cycle(l + 1, dual);
  // Trilinear prolongation of the coarse-grid correction; no interpolation across the
  // wing cut (the j neighbour on the other side is replaced by the cell itself).
  const bool per[3] = {bc_[I0] == Boundary::Periodic, bc_[J0] == Boundary::Periodic,
                       bc_[K0] == Boundary::Periodic};
  auto wrap = [&](int a, int n, bool p) {
    return a < 0 ? (p ? a + n : 0) : (a >= n ? (p ? a - n : n - 1) : a);
  };
  // Corrections on the coarse cells with one layer of (clamped or periodic) ghosts,
  // and which coarse columns (I, K) carry the cut.
  const int PI = nic + 2, PJ = njc + 2, PK = nkc + 2;
  const std::size_t NB = static_cast<std::size_t>(PI) * PJ * PK;
  std::vector<double>& cb = c.mg_buf_;
  cb.resize(5 * NB);
  std::vector<char> cutcol(static_cast<std::size_t>(PI) * PK, 0);
  auto bid = [&](int I, int J, int K) {
    return (static_cast<std::size_t>(K + 1) * PJ + (J + 1)) * PI + (I + 1);
  };
  for (int K = -1; K <= nkc; ++K)
    for (int I = -1; I <= nic; ++I) {
      const int Is = wrap(I, nic, per[0]), Ks = wrap(K, nkc, per[2]);
      cutcol[static_cast<std::size_t>(K + 1) * PI + (I + 1)] = c.in_cut(Is, Ks);
      for (int J = -1; J <= njc; ++J) {
        const int Js = wrap(J, njc, per[1]);
        const std::size_t src = c.pid(Is, Js, Ks), cc = c.cid(Is, Js, Ks), dst = bid(I, J, K);
        for (int q = 0; q < 5; ++q) cb[q * NB + dst] = c.w_[q][src] - c.wmg0_[q][cc];
      }
    }
  const int jc = c.cut_.active ? c.cut_.j : -1000;
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int k = 0; k < nkf; ++k)
    for (int j = 0; j < njf; ++j)
      for (int i = 0; i < nif; ++i) {
        const int I = i / 2, J = j / 2, K = k / 2;
        const int In = (i % 2) ? I + 1 : I - 1, Jn = (j % 2) ? J + 1 : J - 1,
                  Kn = (k % 2) ? K + 1 : K - 1;
        const bool cross = (J < jc) != (Jn < jc);
        auto jn = [&](int Ic, int Kc) {
          return cross && cutcol[static_cast<std::size_t>(Kc + 1) * PI + (Ic + 1)] ? J : Jn;
        };
        const std::size_t b000 = bid(I, J, K), b100 = bid(In, J, K), b001 = bid(I, J, Kn),
                          b101 = bid(In, J, Kn), b010 = bid(I, jn(I, K), K),
                          b110 = bid(In, jn(In, K), K), b011 = bid(I, jn(I, Kn), Kn),
                          b111 = bid(In, jn(In, Kn), Kn);
        const std::size_t o = f.cid(i, j, k);
        for (int q = 0; q < 5; ++q) {
          const double* B = cb.data() + q * NB;
          f.r_[q][o] = (27.0 * B[b000] + 9.0 * (B[b100] + B[b010] + B[b001]) +
                        3.0 * (B[b110] + B[b101] + B[b011]) + B[b111]) *
                       (1.0 / 64.0);
        }
      }
  // Without residual smoothing the corrections are smoothed as by a CFL / CFL* = 2
  // residual smoothing (unsmoothed corrections destabilise the saw-tooth cycle).
  if (s_.smooth_corrections) {
    if (f.s_.irs_cfl_star <= 0.0) f.compute_irs_factors(2.0);
    f.smooth_residual();
  }
  // Without residual smoothing the cells next to far-field boundaries keep their state
  // (corrections there diverged at far-field corners); with the weighted smoothing they
  // are corrected too.
  const bool ffedge = s_.irs_cfl_star > 0.0 && s_.irs_weighted;
#pragma omp parallel for num_threads(nthreads_) schedule(static)
  for (int k = 0; k < nkf; ++k)
    for (int j = 0; j < njf; ++j)
      for (int i = 0; i < nif; ++i) {
        const std::size_t o = f.cid(i, j, k), pp = f.pid(i, j, k);
        const bool edge = (i == 0 && bc_[I0] == Boundary::FarField) ||
                          (i == nif - 1 && bc_[I1] == Boundary::FarField) ||
                          (j == 0 && bc_[J0] == Boundary::FarField) ||
                          (j == njf - 1 && bc_[J1] == Boundary::FarField) ||
                          (k == 0 && bc_[K0] == Boundary::FarField) ||
                          (k == nkf - 1 && bc_[K1] == Boundary::FarField);
        if (edge && !ffedge) continue;
        for (int q = 0; q < 5; ++q) f.w_[q][pp] += f.r_[q][o];
      }
  f.prim_ready_ = false;
}

}  // namespace nansi::cfd
