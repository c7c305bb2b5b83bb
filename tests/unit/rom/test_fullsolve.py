"""The Newton solver of nansi.rom.fullsolve: prescribed DOFs without a load, and the
round-off floor of the element forces."""

import numpy as np

from nansi.rom.fullsolve import _newton, solve_prescribed
from nansi.rom.testing import table_1_1_beam


def test_unloaded_prescribed_equilibrium_converges_on_the_residual_alone():
    # A clamped-clamped SVK beam with its transverse DOFs prescribed to a mid-span bump
    # of 0.3 L (large rotations: the axial DOFs must stretch to balance). With no load
    # the free part of the internal force vanishes at equilibrium, so the residual test
    # is relative to all internal forces (the reactions); the increment test is switched
    # off here (dx_tol = 0): before, only it could end the iteration, and whether it did
    # depended on the round-off of the solve (notebook 01 failed with one BLAS thread).
    case = table_1_1_beam(20, boundary="clamped-clamped")
    sysm = case.system
    tdofs = np.asarray(case.transverse_dofs)
    s = np.linspace(0.0, 1.0, tdofs.size)
    x = np.zeros(sysm.n)
    x[tdofs] = 0.3 * case.length * np.sin(np.pi * s) ** 2
    free = np.setdiff1d(np.arange(sysm.n), tdofs)
    xn, its = _newton(sysm, np.zeros(sysm.n), x, 1e-11, 30, free=free, dx_tol=0.0)
    assert xn is not None and its <= 12
    f = sysm.internal_force(xn)
    assert np.linalg.norm(f[free]) <= 1e-11 * np.linalg.norm(f)
    # The axial DOFs moved (membrane stretching), the prescribed ones did not.
    assert np.abs(xn[free]).max() > 1e-3 * case.length
    np.testing.assert_array_equal(xn[tdofs], x[tdofs])
    # solve_prescribed reaches the same state.
    xp = solve_prescribed(sysm, tdofs, x[tdofs])
    np.testing.assert_allclose(xp, xn, atol=1e-9 * case.length)


class _RoundOffFloor:
    """An SVK beam whose internal forces carry a deterministic noise of 1e-9 of the
    load: the stand-in for the round-off of stiff element forces."""

    def __init__(self, system, level):
        self._s, self._level, self._calls = system, level, 0
        self.n = system.n

    def internal_force(self, x):
        self._calls += 1
        rng = np.random.default_rng(self._calls)
        return self._s.internal_force(x) + self._level * rng.standard_normal(self.n)

    def tangent_stiffness(self, x):
        return self._s.tangent_stiffness(x)


def test_newton_stops_at_the_round_off_floor_of_the_element_forces():
    # A cantilever under a tip load of 0.3 EI / L^2 (moderately nonlinear). With forces
    # noisy at 1e-9 of the load the residual cannot fall below the tolerance 1e-11, nor
    # the increments below 1e-11 of x: Newton accepts the floor once the residual stops
    # halving within 1e3 times the tolerance (before, it ran out of iterations), and the
    # state agrees with the noise-free solution to about the noise over the stiffness.
    case = table_1_1_beam(20)
    load = np.zeros(case.system.n)
    load[case.transverse_dofs[-1]] = 0.3 * case.EI / case.length**2
    clean, its0 = _newton(case.system, load, np.zeros(case.system.n), 1e-12, 30)
    assert clean is not None
    noisy = _RoundOffFloor(case.system, 1e-9 * np.linalg.norm(load))
    x, its = _newton(noisy, load, np.zeros(case.system.n), 1e-11, 30)
    assert x is not None and its <= its0 + 3
    np.testing.assert_allclose(x, clean, atol=1e-7 * np.abs(clean).max())
    # The floor is not accepted far above the tolerance: noise at 1e-6 of the load.
    loud = _RoundOffFloor(case.system, 1e-6 * np.linalg.norm(load))
    assert _newton(loud, load, np.zeros(case.system.n), 1e-11, 30)[0] is None
