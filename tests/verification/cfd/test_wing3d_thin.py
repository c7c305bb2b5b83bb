"""3D thin wings with transpiration against lifting-surface theory (issue 3).

Reference: nansi's doublet-lattice method (steady limit = vortex lattice, Prandtl-Glauert
compressible, verified separately to 0.05 % on published lift slopes) on the same
planforms: the Goland wing (rectangular, semi-span 20 ft, chord 6 ft, AR 6.67, 4 %
parabolic arc) and the folding-wing planform (taper 0.131, LE sweep 48.39 deg, NACA 0006,
fold line at one third of the semi-span). Grids are CI-sized (about 10^4 cells); the
notebook 05_euler_3d_wings.py repeats the comparison on finer grids.

The first normal cell of wing_grid is half a chordwise face of the tip chord; with the
root chord instead (the former default) the folding planform's lift slope was 10-11 %
high on these grids (tests below).

Low-Mach note: the JST scalar dissipation scales with the acoustic spectral radius, so at
M = 0.3 the lift of these coarse grids depends on k4 (Goland 16 x 10 faces: CL_alpha 4.85,
4.66, 4.60, 4.34 for k4 = 1/32, 1/64, 1/128, 1/256); the CI-grid tests use k4 = 1/64. The
lift slopes against the 5 % target are also taken with the standard k4 = 1/32 on finer
grids: with 1/64 the leading edge of the cut keeps a chordwise odd-even mode of the
loading, which the NACA 0006 thickness slopes drive (test_folding_planform_lift_slope_at_m03).
"""

import math
import warnings

import numpy as np
import pytest

from nansi.aero.dlm import DoubletLattice
from nansi.aero.mesh import AeroMesh, LiftingSurface
from nansi.cases.thin_wings import (
    dlm_lift_slope,
    dlm_pitch_lift,
    folding_thin_wing,
    goland_thin_wing,
)
from nansi.cfd import FlowConditions, SchemeSettings
from nansi.cfd.exact import panel_lift
from nansi.cfd.grid import naca4_surface
from nansi.cfd.grid3d import wing_grid
from nansi.cfd.wing3d import ThinWingEuler

LOW_MACH = SchemeSettings(cfl=2.5, irs_cfl_star=0.0, k4=1.0 / 64.0)
STANDARD = SchemeSettings(cfl=2.5, irs_cfl_star=0.0)  # k4 = 1/32
GOLAND_SPAN = 20.0 / 6.0  # semi-span over chord


_folding = folding_thin_wing
_goland = goland_thin_wing
_dlm_slope = dlm_lift_slope


def _cfd_slope(wing, mach=0.3, alpha_deg=1.0, settings=None, **grid):
    """CL / alpha and the solver (CL0 = 0 is assumed; see the Gamma = 30 test)."""
    args = dict(n_chord=16, n_span=10)
    args.update(grid)
    s = ThinWingEuler(
        wing_grid(wing, **args),
        FlowConditions(mach=mach, alpha_deg=alpha_deg),
        settings=settings or LOW_MACH,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        hist = s.run_steady(3000, residual_drop=5.0)
    assert hist.converged
    return s.loads().cl / math.radians(alpha_deg or 1.0), s


def test_goland_lift_slope_at_m03_within_5_percent_of_lifting_surface_theory():
    ref = _dlm_slope(_goland(), 0.3)
    assert ref == pytest.approx(4.544, rel=2e-3)  # DLM 30 x 16 boxes
    cla, _ = _cfd_slope(_goland())
    assert cla == pytest.approx(ref, rel=0.05)  # measured +2.5 % (4.66); +0.9 % on 32 x 16 faces
    assert cla > ref
    # The standard fourth difference (k4 = 1/32) on 32 x 16 faces: measured +1.7 % (16 x 10:
    # +4.0 %, 48 x 24: +0.7 %; the thick-wing panel method: about +1.2 %).
    cla_std, _ = _cfd_slope(_goland(), n_chord=32, n_span=16, settings=STANDARD)
    assert cla_std == pytest.approx(ref, rel=0.05)
    assert cla_std / ref - 1.0 == pytest.approx(0.017, abs=0.004)


def _vortex_lattice_slope(wing, mach, n_span=40, n_chord=12):
    """An independent steady lift slope: horseshoe vortex lattice (bound vortex at the
    box quarter chord, control point at three quarters, trailing legs to x = 1e4, the
    image half wing), Prandtl-Glauert by Goethert's rule (x stretched by 1/beta; the
    lift of the stretched wing over the true area is then the compressible CL_alpha).
    Span boxes follow a sine, finer at the tip. Axes: x aft, y span, z up."""
    beta = math.sqrt(1.0 - mach**2)
    ys = wing.semi_span * np.sin(0.5 * np.pi * np.linspace(0.0, 1.0, n_span + 1))
    f = np.arange(n_chord) / n_chord
    A, B, P, area = [], [], [], 0.0
    for y0, y1 in zip(ys[:-1], ys[1:], strict=True):
        ym = 0.5 * (y0 + y1)
        c0, c1, cm = (float(wing.te(y) - wing.le(y)) for y in (y0, y1, ym))
        for fi in f:
            A.append((float(wing.le(y0)) + c0 * (fi + 0.25 / n_chord), y0))
            B.append((float(wing.le(y1)) + c1 * (fi + 0.25 / n_chord), y1))
            P.append((float(wing.le(ym)) + cm * (fi + 0.75 / n_chord), ym))
        area += 0.5 * (c0 + c1) * (y1 - y0)
    A, B, P = (np.c_[np.array(a) / [beta, 1.0], np.zeros(len(a))] for a in (A, B, P))

    def segment(a, b):  # induced velocity of unit vortex segments a -> b at P
        r1, r2 = P[:, None] - a[None], P[:, None] - b[None]
        cr = np.cross(r1, r2)
        n1, n2 = np.linalg.norm(r1, axis=-1), np.linalg.norm(r2, axis=-1)
        r0 = (b - a)[None]
        k = (np.sum(r0 * r1, -1) / n1 - np.sum(r0 * r2, -1) / n2) / (
            4.0 * math.pi * np.maximum(np.sum(cr * cr, -1), 1e-300)
        )
        return cr[..., 2] * k

    def horseshoe(a, b):
        far = np.array([1e4, 0.0, 0.0])
        return segment(a + far, a) + segment(a, b) + segment(b, b + far)

    mirror = np.array([1.0, -1.0, 1.0])
    aic = horseshoe(A, B) + horseshoe(B * mirror, A * mirror)
    gamma = np.linalg.solve(aic, -np.ones(len(P)))  # downwash -U alpha, U = alpha = 1
    return float(2.0 * np.sum(gamma * (B[:, 1] - A[:, 1])) / area)


def test_folding_planform_reference_is_converged_and_agrees_with_datcom():
    """The lift-slope reference of the folding-planform test: nansi's DLM is converged in
    box density (30 x 16 cosine-tip boxes 3.500, 100 x 24 boxes 3.484, 80 x 16 uniform
    3.483) and within 3 % of the DATCOM / Helmbold-Diederich swept-wing formula
    (2 pi A / (2 + sqrt(A^2 beta^2 (1 + tan^2 L_c/2 / beta^2) + 4)) = 3.558; A = 4.40,
    half-chord sweep 37.8 deg). So the Euler excess below is not the reference's."""
    w = _folding(0.0)
    b = w.semi_span
    fine = LiftingSurface(
        (0, 0, 0),
        1.0,
        (float(w.le(b)), b, 0),
        float(w.te(b) - w.le(b)),
        100,
        24,
        span_spacing="cosine_tip",
    )
    d_fine = DoubletLattice(AeroMesh.from_surfaces([fine]), "symmetric")
    fine_slope = d_fine.lift_coefficient_slope(0.3)
    assert _dlm_slope(w, 0.3) == pytest.approx(fine_slope, rel=0.01)
    A = 2.0 * b * b / w.area
    tan_c2 = (float(w.le(b)) + 0.5 * float(w.te(b) - w.le(b)) - 0.5) / b
    beta = math.sqrt(1.0 - 0.3**2)
    datcom = 2 * math.pi * A / (2 + math.sqrt(A**2 * beta**2 * (1 + tan_c2**2 / beta**2) + 4))
    assert A == pytest.approx(4.40, abs=0.01)
    assert fine_slope == pytest.approx(datcom, rel=0.03)
    # An independent vortex lattice (measured 3.494 on 40 x 12 boxes, 3.485 on 80 x 16).
    assert _vortex_lattice_slope(w, 0.3) == pytest.approx(fine_slope, rel=5e-3)


def test_folding_planform_mean_surface_lift_slope_at_m03_within_2_percent():
    """The mean surface alone (zero thickness), which is what lifting-surface theory
    solves: measured +1.3 % on this grid (3.535 vs 3.490), +0.8 / +0.5 % on 24 x 12 /
    32 x 16 faces (benchmarks/bench_cfd_euler3d.py); an independent horseshoe vortex
    lattice (Goethert-stretched, 80 x 16) gives 3.485. Before the first normal cell
    followed the tip chord (wing_grid's normal_spacing) this was +10.3 %: the cell
    height, 24 % of the tip chord, smeared the pressure jump at the trailing edge (the
    loading there did not fall to zero) and the linearly extrapolated wall pressure."""
    w = _folding(0.0, thickness_ratio=0.0)
    ref = _dlm_slope(w, 0.3)
    assert ref == pytest.approx(3.49, rel=5e-3)
    cla, s = _cfd_slope(w)
    assert cla == pytest.approx(ref, rel=0.02)
    assert cla > ref
    # The Kutta condition: the loading of the last chordwise face is a small fraction
    # of the first one at every span station (measured at most 0.032; it was up to
    # 0.143 with the tall cells).
    dcp = s.loads().dcp
    assert np.all(dcp[:, -1] < 0.05 * dcp[:, 0])


def test_folding_planform_lift_slope_at_m03():
    """NACA 0006 section, with the standard JST dissipation (k4 = 1/32) on the grids
    16 x 10, 32 x 16 and 48 x 24 faces: measured +5.38 / +4.84 / +4.14 % over the DLM
    (3.490), converging towards the thick wing (64 x 32: +3.35 %; the thick-wing panel
    method +3.4 to +4 %, test_wing3d_thick_reference.py); the 5 % target holds from
    32 x 16 on. The thickness increment over the mean surface alone (the same grids:
    +1.66 / +0.40 / -0.06 %) is 3.72 / 4.44 / 4.20 points (64 x 32: 3.63).

    With k4 = 1/64, the low-Mach choice of the CI-grid tests, the increment was 5.1
    points on 16 x 10 and 6.35 on 32 x 16 (+6.4 / +6.9 % over the DLM), and 48 x 24
    diverged: the leading edge of the cut excites a chordwise odd-even mode of the wall
    loading (dcp sqrt(x / (1 - x)) on the first faces of the mean surface at mid-span,
    16 x 10: 0.086, 0.015, 0.069, 0.035, 0.058 with k4 = 1/64; 0.085, 0.023, 0.053, 0.047,
    0.049 with 1/32; about 0.05 further aft), which the thickness slopes (0.29 chordwise,
    0.33 spanwise on the first face) drive; the halved fourth difference left it too
    little damped. The deficit of the second face remains with 1/32 (and in 2D on the
    slit)."""
    w = _folding(0.0)
    ref = _dlm_slope(w, 0.3)
    assert ref == pytest.approx(3.50, rel=5e-3)
    assert STANDARD.k4 == 1.0 / 32.0
    cla = {}
    for nc, ns in ((16, 10), (32, 16), (48, 24)):
        s = ThinWingEuler(
            wing_grid(w, n_chord=nc, n_span=ns),
            FlowConditions(mach=0.3, alpha_deg=1.0),
            settings=STANDARD,
        )
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            assert s.run_steady(4000, residual_drop=5.0).converged
        cla[nc] = s.loads().cl / math.radians(1.0)
    assert cla[48] == pytest.approx(ref, rel=0.05)
    assert cla[48] / ref - 1.0 == pytest.approx(0.0414, abs=0.004)
    assert cla[16] > cla[32] > cla[48] > ref
    # Lifting-surface theory with the section's own lift slope, as DATCOM corrects it:
    # the Helmbold-Diederich slope with kappa = (section slope) / (2 pi), kappa from the
    # Hess-Smith panel lift of NACA 0006 (Prandtl-Glauert cancels in kappa), applied as
    # a ratio to the DLM. Measured kappa 1.050, ratio 1.032, Euler (48 x 24) +0.9 %.
    x, y = naca4_surface("0006", 800, closed_te="extend")
    kappa = panel_lift(x, y, 1.0) / math.radians(1.0) / (2.0 * math.pi)
    assert kappa == pytest.approx(1.0 + 0.77 * 0.06, rel=0.01)
    A = 2.0 * w.semi_span**2 / w.area
    b = w.semi_span
    tan_c2 = (float(w.le(b)) + 0.5 * float(w.te(b) - w.le(b)) - 0.5) / b
    beta = math.sqrt(1.0 - 0.3**2)

    def helmbold(k):
        return A / (2 + math.sqrt(A**2 * beta**2 / k**2 * (1 + tan_c2**2 / beta**2) + 4))

    thick_ref = ref * helmbold(kappa) / helmbold(1.0)
    assert thick_ref / ref == pytest.approx(1.032, abs=0.003)
    assert cla[48] == pytest.approx(thick_ref, rel=0.02)


def test_sheared_grid_with_inboard_panel_at_30_deg_runs_and_loses_the_right_lift():
    """Gamma = 30 deg on the sheared grid: converges, and the lift slope lost against
    Gamma = 0 matches the DLM of the folded geometry (ratio within 2 %). With thickness
    the sheared cells (vertical grid lines, not mirror images about the tilted panel)
    leave a small zero-lift offset (measured CL0 = 0.006, about 0.1 deg of incidence), so
    the slope is taken between 0 and 1 deg."""
    c0, _ = _cfd_slope(_folding(0.0))
    _, s0 = _cfd_slope(_folding(30.0), alpha_deg=0.0)
    _, s1 = _cfd_slope(_folding(30.0), alpha_deg=1.0)
    cl0 = s0.loads().cl
    c30 = (s1.loads().cl - cl0) / math.radians(1.0)
    r_cfd = c30 / c0
    r_dlm = _dlm_slope(_folding(30.0), 0.3, 30.0) / _dlm_slope(_folding(0.0), 0.3)
    assert 0.85 < r_dlm < 0.97
    assert r_cfd == pytest.approx(r_dlm, rel=0.02)
    assert abs(cl0) < 0.15 * c30 * math.radians(1.0)
    # The inboard panel's force is tilted by the dihedral: a side force appears.
    ld = s1.loads()
    assert ld.force[2] < -0.01 * ld.force[1]


def test_pitching_goland_wing_m07_k01_against_dlm():
    """Goland wing pitching about its elastic axis (33 % chord), M = 0.7, alpha1 = 1 deg,
    k = omega b / U = 0.1 (b the semichord); BDF2 dual time stepping, 24 steps per cycle,
    second cycle fitted. Reference: DLM lift per alpha at k = 0.1."""
    M, k, xp = 0.7, 0.1, 1.0 / 3.0
    w = _goland()
    ref = dlm_pitch_lift(w, M, k, xp)
    wg = wing_grid(w, n_chord=12, n_span=8)
    s = ThinWingEuler(
        wg,
        FlowConditions(mach=M, alpha_deg=0.0),
        settings=SchemeSettings(cfl=2.5, irs_cfl_star=0.0),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        s.run_steady(2000, residual_drop=4.0)
    omega = 2.0 * k * M  # chord 1, U = M
    n = 24
    dt = 2.0 * math.pi / omega / n
    t, cl = [], []
    for m in range(2 * n):
        tm = (m + 1) * dt
        s.set_pitch(math.sin(omega * tm), omega * math.cos(omega * tm), pivot_x=xp)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            s.step(dt, pseudo_iterations=40, residual_drop=2.5)
        t.append(tm)
        cl.append(s.loads().cl)
    t, cl = np.array(t[n:]), np.array(cl[n:])
    A = np.c_[np.ones_like(t), np.sin(omega * t), np.cos(omega * t)]
    c = np.linalg.lstsq(A, cl, rcond=None)[0]
    cfd = (c[1] + 1j * c[2]) / math.radians(1.0)
    assert abs(cfd) == pytest.approx(abs(ref), rel=0.05)  # measured +1.4 %
    assert math.degrees(np.angle(cfd)) == pytest.approx(math.degrees(np.angle(ref)), abs=2.0)
    assert np.angle(cfd) < 0  # lift lags the motion
    assert all(r.cycles <= 40 for r in s.step_reports)
