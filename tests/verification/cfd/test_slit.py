"""Thin wing as a zero-thickness slit on the mean line of a stretched Cartesian grid (the
CartEuler model of report Att. A): thickness and incidence by transpiration on the upper
and lower slit faces separately, against thin-airfoil / panel theory and the body-fitted
NACA 0006 solution."""

import math
import warnings

import numpy as np
import pytest

from nansi.cfd import (
    EulerSolver,
    FlowConditions,
    SchemeSettings,
    cartesian_slit_grid,
    naca4_ogrid,
    naca4_surface,
    panel_lift,
)

FAR = {k: "far_field" for k in ("imin", "imax", "jmin", "jmax")}
SLIT = SchemeSettings(cfl=4.0)


def _slit(flow, n_chord=64, code="0006", drop=6.0):
    grid, (jf, i0, i1) = cartesian_slit_grid(n_chord, 3 * n_chord // 8, n_chord // 2)
    s = EulerSolver(grid, flow, boundaries=FAR, settings=SLIT)
    s.set_slit(jf, i0, i1)
    if code is not None:
        s.set_thin_airfoil(code)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s.run_steady(8000, residual_drop=drop)
    return s


def test_panel_method_reproduces_the_thick_airfoil_lift_slope():
    # Independent reference: Hess-Smith lift of NACA 0012 converges with the panel count
    # to the known potential-flow slope ~ 2 pi (1 + 0.77 t/c) (Abbott & von Doenhoff).
    cls = [panel_lift(*naca4_surface("0012", n, closed_te="extend"), 1.25) for n in (200, 800)]
    assert cls[1] == pytest.approx(cls[0], rel=2e-3)
    slope = cls[1] / math.radians(1.25)
    assert slope == pytest.approx(2 * math.pi * (1 + 0.77 * 0.12), rel=0.015)


def test_symmetric_section_on_the_slit_at_zero_incidence():
    s = _slit(FlowConditions(0.5, 0.0), n_chord=32)
    c = s.forces()
    assert abs(c.cl) < 1e-8 and abs(c.cm) < 1e-8
    up, lo = s.surface_pressure("slit_upper"), s.surface_pressure("slit_lower")
    np.testing.assert_allclose(up.cp, lo.cp, atol=1e-8)
    # Thickness by transpiration: suction over the section, |Cp| ~ 2 t/c x slope scale.
    assert up.cp[(up.x > 0.2) & (up.x < 0.6)].max() < -0.05


@pytest.mark.parametrize("n_chord", [32, 64])
def test_slit_lift_at_low_mach_against_panel_theory(n_chord):
    # NACA 0006 at M = 0.3, alpha = 1 deg: incompressible panel lift (1600 panels per
    # side) times the Prandtl-Glauert factor. Measured +0.66 % / +1.70 % on 32 / 64 chord
    # cells. (Within 0.1 % on both before the pressure acted over the displaced length
    # of each face, see EulerSolver.forces: the lift of the first faces, where the
    # thickness slope reaches 0.7, was up to 20 % low, and that deficit happened to
    # cancel the flat slit's sharp-leading-edge excess below.) The thickness increment
    # itself (thick minus flat slit, same grid) is far below the panel method's +5.0
    # points: measured +1.15 points at 64 cells, +0.4 / +3.4 for NACA 0004 / 0009; the
    # slit model resolves the leading-edge region of a round nose poorly.
    mach = 0.3
    ref = panel_lift(*naca4_surface("0006", 1600, closed_te="extend"), 1.0)
    ref /= math.sqrt(1 - mach**2)
    c = _slit(FlowConditions(mach, 1.0), n_chord=n_chord).forces()
    assert c.cl == pytest.approx(ref, rel=0.025)
    assert c.cl > ref


def test_flat_plate_slit_against_thin_airfoil_theory():
    # The slit without thickness. The sharp leading edge of a zero-thickness plate
    # produces spurious entropy, so its lift is about 5.6 % above 2 pi alpha / beta on
    # every grid (measured 0.1213 / 0.1214 on 32 / 64 chord cells); a documented bound.
    mach = 0.3
    flat = _slit(FlowConditions(mach, 1.0), n_chord=32, code=None).forces()
    thin = 2 * math.pi * math.radians(1.0) / math.sqrt(1 - mach**2)
    assert thin < flat.cl < 1.07 * thin
    # Pressure force normal to the plate only (no leading-edge suction on a slit).
    assert flat.cd == pytest.approx(flat.cl * math.tan(math.radians(1.0)), rel=0.05)


def test_slit_against_body_fitted_naca0006_transonic():
    # Issue check: NACA 0006, M = 0.8, alpha = 1 deg; slit (Cartesian grid, 96 chord
    # cells) vs the body-fitted 128x64 O-grid. Measured cl 0.2223 vs 0.2270 (-2.0 %), cm
    # 0.0013 vs 0.0021, cd 0.0013 vs 0.0008 (before the displaced lengths in
    # EulerSolver.forces: cl 0.2202, -3.0 %, cm 0.0008, cd -0.0003).
    flow = FlowConditions(0.8, 1.0)
    slit = _slit(flow, n_chord=96, drop=5.0)
    fitted = EulerSolver(naca4_ogrid("0006", 128, 64, radius=50.0), flow)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fitted.run_steady(4000, residual_drop=5.0, multigrid=4)
    a, b = fitted.forces(), slit.forces()
    assert b.cl == pytest.approx(a.cl, rel=0.03)
    assert b.cm == pytest.approx(a.cm, abs=0.002)
    assert 0.0 < b.cd < 3.0 * a.cd
    # Lower-surface Cp (no shock there) at matching chord stations.
    sp = fitted.surface_pressure()
    lo = (sp.ny < 0) & (sp.x > 0.1) & (sp.x < 0.9)
    sl = slit.surface_pressure("slit_lower")
    cp_slit = np.interp(sp.x[lo], sl.x, sl.cp)
    assert np.abs(cp_slit - sp.cp[lo]).max() < 0.05


def test_slit_input_errors():
    grid, (jf, i0, i1) = cartesian_slit_grid(16, 6, 8)
    s = EulerSolver(grid, FlowConditions(0.5), boundaries=FAR, settings=SLIT)
    with pytest.raises(ValueError, match="set_slit"):
        s.set_slit(1, i0, i1)
    s.set_slit(jf, i0, i1)
    with pytest.raises(ValueError, match="16 faces"):
        s.set_transpiration(np.ones(3), np.zeros(3), np.zeros(3), np.zeros(3), "slit_upper")
    with pytest.raises(ValueError, match="one grid level"):
        s._cpp_object.set_multigrid(2, 1)
