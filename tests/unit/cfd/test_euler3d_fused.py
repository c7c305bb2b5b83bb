"""The fused 3D residual sweep (one pass over k-planes, each face once, per-stage
1/rho and enthalpy) and the restructured boundary conditions reproduce the original
direction-by-direction implementation to round-off: residual history and lift of a
short run with the wing cut, transpiration (slopes and surface velocity), implicit
residual smoothing, FAS multigrid and dual time."""

import numpy as np
import pytest

from nansi.cfd import FlowConditions, SchemeSettings
from nansi.cfd.grid3d import ThinWing, wing_grid
from nansi.cfd.wing3d import ThinWingEuler

# The same run with the pre-fusion implementation (main at 7b35efa, 1 thread): residual
# history (single grid 12 cycles, 2-level V cycles 4, dual-time pseudo-iterations 4)
# and the lift coefficient. A regression reference, not a physical one.
PRE_FUSION_HISTORY = [
    0.21277710673281244, 0.14621567902977578, 0.05313414385286451, 0.1035458399370695,
    0.13773806842815806, 0.11540823095585183, 0.07651275765125774, 0.07444464875586355,
    0.08196380249774406, 0.07522482965234786, 0.06437976154876536, 0.057693572943477246,
    0.0596732015205587, 0.06868704936439453, 0.06505594769350576, 0.053801862241108875,
    0.04889022900221275, 0.03471763690442446, 0.023971830093803808, 0.015741230311262785,
]  # fmt: skip
PRE_FUSION_CL = 0.26896452270114907


def _run(threads, reference=None, irs_weighted=True):
    w = ThinWing.trapezoidal(2.0, 1.0, 0.6, 20.0, section="parabolic_arc", thickness_ratio=0.04)
    # normal_spacing: the grid of the frozen reference (wing_grid's default before it
    # followed the smallest chord).
    wg = wing_grid(
        w,
        n_chord=8,
        n_span=4,
        n_front=4,
        n_back=4,
        n_normal=4,
        n_outboard=4,
        normal_spacing=0.5 / 8,
    )
    s = ThinWingEuler(
        wg,
        FlowConditions(mach=0.7, alpha_deg=0.5),
        settings=SchemeSettings(
            cfl=2.5, irs_cfl_star=1.5, irs_weighted=irs_weighted, num_threads=threads
        ),
    )
    c = s._c
    if reference is not None:
        c.set_reference_kernels(reference)
        assert c.reference_kernels == reference
    s.set_pitch(1.0, rate_deg=2.0, pivot_x=0.25)
    h = list(c.iterate(12))
    c.set_multigrid(2, 1)
    h += list(c.iterate(4))
    c.begin_physical_step(0.2)
    h += list(c.pseudo_iterate(4))
    return np.array(h), s.loads().cl, np.array(c.get_state())


@pytest.mark.parametrize("threads", [1, 2])
def test_fused_residual_matches_the_reference_kernels(threads):
    h_ref, cl_ref, w_ref = _run(threads, reference=True)
    h, cl, w = _run(threads, reference=False)
    np.testing.assert_allclose(h, h_ref, rtol=1e-12, atol=0.0)
    assert cl == pytest.approx(cl_ref, rel=1e-12, abs=0.0)
    np.testing.assert_allclose(w, w_ref, rtol=0.0, atol=1e-12)
    # A real run: the residual falls and the wing lifts.
    assert h[-1] < 0.2 * h[0] and cl > 0.1


def test_fused_solver_matches_the_pre_fusion_implementation():
    # The pre-fusion solver smoothed R itself (irs_weighted=False).
    h, cl, _ = _run(1, irs_weighted=False)
    np.testing.assert_allclose(h, PRE_FUSION_HISTORY, rtol=1e-11, atol=0.0)
    assert cl == pytest.approx(PRE_FUSION_CL, rel=1e-11, abs=0.0)


@pytest.mark.parametrize("threads", [1, 2])
def test_fused_residual_matches_the_reference_kernels_on_a_general_grid(threads):
    # A curved (not extruded) grid: the fused kernels read all face-vector components
    # there (extruded grids skip the zero ones). Slip walls on two sides, a perturbed
    # state with sideslip, so that every flux and dissipation term is exercised.
    from nansi.cfd import EulerSolver3D, Grid3D

    n, amp = 8, 0.05
    s1 = np.linspace(0.0, 1.0, n + 1)
    k, j, i = np.meshgrid(s1, s1, s1, indexing="ij")
    x = i + amp * np.sin(2 * np.pi * j) * np.sin(np.pi * k)
    y = j + amp * np.sin(2 * np.pi * k) * np.sin(np.pi * i)
    z = k + amp * np.sin(2 * np.pi * i) * np.sin(np.pi * j)
    bc = {s: "far_field" for s in ("imin", "imax", "jmin", "jmax", "kmax")}
    bc["kmin"] = "slip_wall"

    def run(reference):
        s = EulerSolver3D(
            Grid3D(x, y, z),
            FlowConditions(0.6, 4.0),
            bc,
            settings=SchemeSettings(cfl=2.0, irs_cfl_star=0.0, num_threads=threads),
            sideslip_deg=3.0,
        )
        w = s.state
        cc = np.linspace(0.0, 1.0, n)
        kk, jj, ii = np.meshgrid(cc, cc, cc, indexing="ij")
        w[0] *= 1.0 + 0.05 * np.sin(3 * ii) * np.cos(2 * jj + kk)
        w[4] *= 1.0 + 0.03 * np.cos(2 * ii + 3 * kk)
        s.set_state(w)
        s._cpp_object.set_reference_kernels(reference)
        h = np.array(s._cpp_object.iterate(15))
        return h, s.state

    h_ref, w_ref = run(True)
    h, w = run(False)
    # Measured: states within 1.6e-15, residuals within 1.1e-15 (relative).
    np.testing.assert_allclose(h, h_ref, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(w, w_ref, rtol=0.0, atol=1e-12)
    assert h[-1] < 0.5 * h[0]  # a real run: measured 0.287 -> 0.081 in 15 cycles


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("fold_deg", [0.0, 30.0])
def test_fused_residual_matches_the_reference_kernels_on_folding_wing_grids(threads, fold_deg):
    # Wing grids have vertical j-lines (x, z independent of j, y independent of i) and
    # k-planes of constant z: their k-faces have only z components, their i-faces no y
    # component (exactly: the face vectors are cross products with one rounding), and
    # the j-faces only y (fold 0) or y and z (fold 30); the fused kernels then read only
    # those. Wing cut, multigrid and implicit residual smoothing as in the production
    # runs.
    from nansi.cases.thin_wings import folding_thin_wing

    wg = wing_grid(
        folding_thin_wing(fold_deg),
        n_chord=8,
        n_span=4,
        n_front=4,
        n_back=4,
        n_normal=4,
        n_outboard=4,
    )

    def run(reference):
        s = ThinWingEuler(
            wg,
            FlowConditions(mach=0.7, alpha_deg=2.0),
            settings=SchemeSettings(cfl=2.5, irs_cfl_star=1.5, num_threads=threads),
        )
        c = s._c
        fm = c.face_metrics
        assert fm[0] == "xz" and fm[1] == ("y" if fold_deg == 0.0 else "yz")
        assert fm[2] == "z"
        c.set_reference_kernels(reference)
        h = list(c.iterate(10))
        c.set_multigrid(2, 1)
        h += list(c.iterate(3))
        return np.array(h), s.loads().cl, np.array(c.get_state())

    h_ref, cl_ref, w_ref = run(True)
    h, cl, w = run(False)
    # Measured (1 thread): residuals within 3.9e-15 (relative), lift within 9.2e-15,
    # states within 3.1e-15.
    np.testing.assert_allclose(h, h_ref, rtol=1e-12, atol=0.0)
    assert cl == pytest.approx(cl_ref, rel=1e-12, abs=0.0)
    np.testing.assert_allclose(w, w_ref, rtol=0.0, atol=1e-12)
    # A real run: measured residual 1.75 -> 0.358 (fold 0) and 1.80 -> 0.358 (30 deg),
    # lift 0.076 and 0.085.
    assert h[-1] < 0.25 * h[0] and cl > 0.05
