"""The 3D thin-wing Euler lift slopes (transpiration on a mean surface) against an
independent thick-wing reference: nansi's 3D potential-flow panel method
(nansi.aero.panel3d: Morino/Dirichlet, constant source and doublet panels on the true
thick surface, Goethert's rule for M = 0.3), which includes the section-thickness
effect that flat lifting-surface theory (the DLM) leaves out.

Panel convergence of the folding planform with NACA 0006 at M 0.3 (CL_alpha; per side
chordwise panels x spanwise strips): 24 x 16: 3.615, 32 x 24: 3.613, 48 x 32: 3.621,
64 x 40: 3.623 (+3.8 % over the DLM's 3.490); the same with a 2 % thick section: 3.567,
3.536, 3.525, 3.522 (+0.9 %). The low-order method converges to first order in each
direction, the two errors of opposite sign: chordwise at 32 strips 3.586 / 3.621 /
3.639 for 24 / 48 / 96 panels per side (Richardson, order 1: 3.657), spanwise at 48
panels per side 3.652 / 3.621 / 3.602 for 16 / 32 / 64 strips (observed order 0.8:
3.576-3.584). Adding both corrections to 48 x 32 gives 3.61-3.62, so the converged
thick-wing slope is 3.62 +- 0.01, +3.4 to +4 % over the flat DLM: the thickness effect
in 3D (DATCOM/Helmbold with the 2D NACA 0006 section slope: +3.2 %).

With the standard JST dissipation (k4 = 1/32) the Euler's thickness increment (thick
minus mean-surface Euler on the same grid) converges to the panel method's: 3.72 / 4.44 /
4.20 / 3.63 points on 16 x 10 / 32 x 16 / 48 x 24 / 64 x 32 faces, and the thick Euler
slope is +4.14 % over the DLM on 48 x 24 (+0.4 % over the panel method's 3.621). With
k4 = 1/64 (the low-Mach choice of the CI-grid tests) the increment was 5.1 / 6.35 points
on 16 x 10 / 32 x 16 and super-linear in the thickness: a chordwise odd-even mode of the
wall loading at the leading edge of the cut, too little damped (test_wing3d_thin.py).
"""

import math
import warnings

import pytest

from nansi.aero.panel3d import thick_wing_lift_slope
from nansi.cases.thin_wings import dlm_lift_slope, folding_thin_wing, goland_thin_wing
from nansi.cfd import FlowConditions, SchemeSettings
from nansi.cfd.grid3d import ThinWing, wing_grid
from nansi.cfd.wing3d import ThinWingEuler

# The setup of test_wing3d_thin.py (CI grid 16 x 10 faces, k4 = 1/64 at low Mach).
LOW_MACH = SchemeSettings(cfl=2.5, irs_cfl_star=0.0, k4=1.0 / 64.0)


# The standard JST dissipation, for the thick folding wing on the finer grids.
STANDARD = SchemeSettings(cfl=2.5, irs_cfl_star=0.0)


def _cfd_slope(wing, mach=0.3, alpha_deg=1.0, grid=(16, 10), settings=LOW_MACH):
    s = ThinWingEuler(
        wing_grid(wing, n_chord=grid[0], n_span=grid[1]),
        FlowConditions(mach=mach, alpha_deg=alpha_deg),
        settings=settings,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        hist = s.run_steady(3000, residual_drop=5.0)
    assert hist.converged
    return s.loads().cl / math.radians(alpha_deg)


def _panel_slope(wing, n_chord=48, n_span=32, mach=0.3):
    return thick_wing_lift_slope(wing, mach, n_chord=n_chord, n_span=n_span)


def test_folding_planform_euler_lift_slope_against_thick_wing_panel_method():
    w = folding_thin_wing(0.0)
    flat = dlm_lift_slope(w, 0.3)
    assert flat == pytest.approx(3.490, rel=2e-3)
    thick = _panel_slope(w)
    # The thickness effect in 3D: thick panel slope over the flat DLM slope, measured
    # 1.037 (3.621) on 48 x 32 panels, 1.038 on 64 x 40 (module docstring).
    assert 1.02 < thick / flat < 1.05
    # The thin-section limit (2 % thick section, 32 x 24 panels): measured 1.013.
    thin = _panel_slope(folding_thin_wing(0.0, 0.02), 32, 24)
    assert thin / flat == pytest.approx(1.0, abs=0.015)
    # The Euler slope (standard k4 = 1/32, 48 x 24 faces; measured 3.634) against the
    # thick-wing reference: +0.4 % (+4.14 % against the flat DLM).
    cla = _cfd_slope(w, grid=(48, 24), settings=STANDARD)
    assert cla == pytest.approx(thick, rel=0.02)


def test_goland_thick_versus_flat():
    """Goland wing (AR 6.67, 4 % parabolic arc) at M 0.3: the thick panel slope over the
    flat DLM (4.544) measured 1.011 on 32 x 24 panels (4.595; 24 x 16: 4.619, 48 x 32:
    4.588); a 1 % arc on the same panels gives 1.003 (the thin limit; 0.999 on 48 x 32).
    Thick over 1 % arc on equal panels: 1.006 / 1.008 / 1.011 (24 x 16 / 32 x 24 /
    48 x 32), so the thickness effect of the sharp-nosed 4 % arc in 3D is about +1.2 %
    and the thick reference about 4.60; the Euler's +2.5 % on the CI grid (4.66,
    test_wing3d_thin.py) is +1.4 % above the 32 x 24 value."""
    g = goland_thin_wing()
    flat = dlm_lift_slope(g, 0.3)
    assert flat == pytest.approx(4.544, rel=2e-3)
    thick = _panel_slope(g, 32, 24)
    assert thick / flat == pytest.approx(1.011, abs=0.01)
    thin = ThinWing.trapezoidal(
        g.semi_span, 1.0, 1.0, 0.0, section="parabolic_arc", thickness_ratio=0.01
    )
    assert _panel_slope(thin, 32, 24) / flat == pytest.approx(1.0, abs=0.01)
    cla = _cfd_slope(g)
    assert cla == pytest.approx(thick, rel=0.05)


def test_folding_planform_thickness_increment_against_the_panel_method():
    """The Euler's thickness effect (standard k4, 48 x 24 faces, M 0.3) over its own
    mean-surface slope, thickness ratio 0.02 / 0.04 / 0.06: +1.16 / +2.74 / +4.20 points,
    nearly linear (0.58 / 0.69 / 0.70 points per percent); the panel method (48 x 32,
    over the DLM, its thin limit +0.3 above it): +0.99 at 2 %, +3.75 at 6 %. The Euler's
    increment grows with Mach (3.92 / 4.20 / 5.97 points at M 0.15 / 0.3 / 0.5 for 6 %),
    Goethert's rule in the panel method does not (a second-order compressibility effect
    it leaves out). With k4 = 1/64 on the CI grid the same series was +0.78 / +2.40 /
    +5.07: super-linear, from the leading-edge odd-even mode (test_wing3d_thin.py)."""
    inc = {}
    base = _cfd_slope(folding_thin_wing(0.0, 0.0), grid=(48, 24), settings=STANDARD)
    for t in (0.02, 0.06):
        w = folding_thin_wing(0.0, t)
        inc[t] = _cfd_slope(w, grid=(48, 24), settings=STANDARD) / base - 1.0
    flat = dlm_lift_slope(folding_thin_wing(0.0), 0.3)
    panel = {t: _panel_slope(folding_thin_wing(0.0, t)) / flat - 1.0 for t in (0.02, 0.06)}
    assert panel[0.02] == pytest.approx(0.0099, abs=0.002)
    assert panel[0.06] == pytest.approx(0.0375, abs=0.003)
    assert inc[0.02] == pytest.approx(panel[0.02], abs=0.004)
    assert inc[0.06] == pytest.approx(panel[0.06], abs=0.008)
    assert 3.0 < inc[0.06] / inc[0.02] < 4.0
