"""The Newton solver of nansi.rom.fullsolve with prescribed DOFs and no load."""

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
