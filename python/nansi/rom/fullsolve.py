"""Newton solvers on a full :class:`nansi.models.StructuralSystem`.

Used by the ROM builders (condensed STEP, dual modes) when no solver of the FE engine
is plugged in, and by the tests as the full-model reference.  They need only
``internal_force`` and ``tangent_stiffness`` (dense or scipy sparse).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


class NewtonError(RuntimeError):
    def __init__(self, message, last_factor, path):
        super().__init__(message)
        self.last_converged_factor = last_factor
        self.path = path


def _solve(K, r):
    if sp.issparse(K):
        return spla.spsolve(K.tocsc(), r)
    return np.linalg.solve(K, r)


# A residual within this factor of the tolerance that no longer falls (by half per
# iteration) is the round-off floor of the element forces: converged.
_FLOOR_FACTOR = 1e3


def _newton(system, load, x, tol, max_iter, free=None, dx_tol=1e-11):
    ref = max(np.linalg.norm(load), 1e-300)
    # Relative to the load or the internal forces of the free DOFs; without a load, to
    # all internal forces (the reactions of prescribed DOFs included): there the free
    # part of f vanishes at equilibrium, and then only the increment test could end the
    # iteration (whether it did depended on the round-off of the solve, e.g. on the
    # number of BLAS threads).
    all_forces = free is None or not np.any(load)
    r_prev = np.inf
    for it in range(max_iter + 1):
        f = system.internal_force(x)
        r = load - f
        if free is not None:
            r = r[free]
        scale = max(ref, np.linalg.norm(f if all_forces else f[free]), 1e-300)
        rn = np.linalg.norm(r)
        if it > 0 and rn <= tol * scale:
            return x, it
        # The round-off floor: a stiff membrane's free-DOF residual stalls near 1e-10 of
        # the load (element forces far larger than their sum), and the increments then
        # jitter around 1e-10 of x, so neither test above is met however long Newton
        # runs (seen in continued_condensed_rom: 5e-10 against a tolerance of 4e-11).
        if it > 1 and rn <= _FLOOR_FACTOR * tol * scale and rn > 0.5 * r_prev:
            return x, it
        r_prev = rn
        K = system.tangent_stiffness(x)
        if free is not None:
            K = K[free][:, free] if sp.issparse(K) else K[np.ix_(free, free)]
        dx = _solve(K, r)
        if not np.all(np.isfinite(dx)):
            return None, it
        x = x.copy()
        if free is None:
            x += dx
        else:
            x[free] += dx
        # the residual of stiff membrane/bending structures stalls at round-off of the
        # element forces, so a converged increment also ends the iteration
        if it > 0 and np.linalg.norm(dx) <= dx_tol * max(np.linalg.norm(x), 1e-300):
            return x, it + 1
    return None, max_iter


def solve_static(system, load, load_factors=(1.0,), *, x0=None, tol=1e-10, max_iter=30,
                 max_halvings=10):
    """Nonlinear static path f_int(x) = lambda * load (Newton, load stepping with step
    halving).  Returns (load_factors, X (n_steps, n)); raises NewtonError with the
    converged part of the path."""
    load = np.asarray(load, dtype=float)
    x = np.zeros(system.n) if x0 is None else np.asarray(x0, dtype=float).copy()
    lam_done, out_l, out_x = 0.0, [], []
    for target in np.atleast_1d(load_factors):
        step, halvings = target - lam_done, 0
        while lam_done != target:
            nxt = lam_done + step
            if (step > 0 and nxt > target) or (step < 0 and nxt < target):
                nxt = target
            xn, _ = _newton(system, nxt * load, x, tol, max_iter)
            if xn is None:
                halvings += 1
                if halvings > max_halvings:
                    raise NewtonError(f"Newton did not converge beyond load factor "
                                      f"{lam_done:.6g} (target {target:.6g})", lam_done,
                                      (np.array(out_l), np.array(out_x)))
                step *= 0.5
                continue
            x, lam_done = xn, nxt
        out_l.append(target)
        out_x.append(x.copy())
    return np.array(out_l), np.array(out_x)


def solve_prescribed(system, prescribed_dofs, prescribed_values, *, x0=None, load=None,
                     tol=1e-10, max_iter=30, n_substeps_max=64):
    """Static equilibrium with the DOFs ``prescribed_dofs`` set to ``prescribed_values``
    (enforced displacements, Nastran SPCD) and the other DOFs free under ``load``
    (default zero).  Returns x.  Prescribed values are ramped in sub-steps if Newton
    fails at once."""
    n = system.n
    pres = np.asarray(prescribed_dofs, dtype=np.intp)
    free = np.setdiff1d(np.arange(n), pres)
    vals = np.asarray(prescribed_values, dtype=float)
    load = np.zeros(n) if load is None else np.asarray(load, dtype=float)
    x_start = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float).copy()
    start_vals = x_start[pres].copy()
    nsub = 1
    while nsub <= n_substeps_max:
        x = x_start.copy()
        ok = True
        for k in range(1, nsub + 1):
            s = k / nsub
            x[pres] = (1 - s) * start_vals + s * vals
            xn, _ = _newton(system, s * load, x, tol, max_iter, free=free)
            if xn is None:
                ok = False
                break
            x = xn
        if ok:
            return x
        nsub *= 2
    raise NewtonError(f"equilibrium with prescribed DOFs not found in {n_substeps_max} "
                      "sub-steps", 0.0, None)
