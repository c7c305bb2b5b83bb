"""Where the 3D thin-wing Euler thickness increment lives (folding planform, Gamma = 0,
NACA 0006, alpha = 1 deg): spanwise section lift slopes of the Euler solution with the
thickness transpiration, on the mean surface alone (zero thickness), without the
spanwise thickness-slope term and without any thickness slope on the first chordwise
face (the one holding the sqrt(xi) nose of the section), against nansi's thick-wing
panel method (6 % and 2 % sections; the 2 % solution extrapolated linearly in t/c gives
the thin limit).

JSON lines: one record per case (CL_alpha, the section lift slopes per span fraction
eta), then per Euler span station the increments thick - mean surface (Euler) and
thick - thin (panel, interpolated to the Euler stations), and the chordwise increment
of the lifting pressure (per radian) at mid-span.

Measured (CI grid 16 x 10 faces, panels 32 x 24; increments in CL_alpha over the DLM):
M = 0.3: Euler 5.1 points, without the spanwise slope term 3.4, without thickness slope
on the first chordwise face 2.4; panel 3.3. M = 0.15: Euler 3.5 / 2.4 / 2.2, panel 3.4.
At M = 0.3 the Euler section increment is 1.3-2.4 times the panel's
inboard of eta = 0.8 (0.9-1.1 outboard); at M = 0.15 1.3-2.5 times inboard of eta = 0.3
and 0.5-0.9 times outboard of eta = 0.5. At mid-span the lifting-pressure increment is
-13.8 / +7.1 per radian on the first / second chordwise face (odd-even at the nose).

Other forms of the thickness condition (--bc-variants), increments in points of the
DLM slope, panel 3.3 (M 0.3) / 3.4 (M 0.15):

| form | M 0.3, 16 x 10 | M 0.15, 16 x 10 | M 0.3, 24 x 12 |
|---|---|---|---|
| slope form u.(n0 - n') (the solver's) | 5.1 | 3.5 | 6.0 |
| linear, U_inf tau_x on each side | 1.7 | 2.5 | 0.6 |
| slope form, linear on the first face only | 1.4 | 0.7 | 2.2 |
| mass flux, rho w = div(rho u_t tau) | 17.5 | | |
| mass flux, chordwise part only | 9.1 | | |

The mass-flux form is the consistent second-order thin-wing condition (it adds the
transfer term tau du/dx to the slope form); in 2D (slit, NACA 0006, M 0.3, emulated
the same way) it raises thick - flat from -1.2 / -0.6 % to +3.3 / +4.7 % on 32 / 64
chord cells, towards the panel method's +5.0 %, but on the coarse 3D grid its nose face
(secant slope tau(x1)/x1 instead of the point slope) overshoots by a factor of five.
None of the forms gives the panel increment on both Mach numbers and both grids: the
thickness-lift interaction of a round nose is not resolved by a thin-wing condition on
these grids.

Resolved (later session): the excess came from the halved fourth difference (k4 = 1/64,
the default here, as in the CI-grid tests), which leaves a chordwise odd-even mode of the
loading at the leading edge of the cut (the -13.8 / +7.1 above). With the standard
k4 = 1/32 (--k4 0.03125) the Euler increment converges to the panel method's: 3.7 / 4.4
/ 4.2 / 3.6 points on 16 x 10 / 32 x 16 / 48 x 24 / 64 x 32 faces
(test_wing3d_thick_reference.py).

Run: PYTHONPATH=python python benchmarks/diag_wing3d_thickness.py [--mach M]
     [--grid NC NS] [--panels NC NS] [--k4 K4] [--bc-variants]
"""

from __future__ import annotations

import argparse
import json
import math
import warnings

import numpy as np

from nansi.aero.panel3d import solve_thick_wing
from nansi.cases.thin_wings import dlm_lift_slope, folding_thin_wing
from nansi.cfd import FlowConditions, SchemeSettings
from nansi.cfd.grid3d import section_half_thickness, wing_grid
from nansi.cfd.wing3d import ThinWingEuler

# The setup of tests/verification/cfd/test_wing3d_thin.py.
LOW_MACH = SchemeSettings(cfl=2.5, irs_cfl_star=0.0, k4=1.0 / 64.0)
ALPHA_DEG = 1.0


def emit(**rec):
    print(json.dumps(rec), flush=True)


def _mass_flux_normal_velocity(s, t_c, upper):
    """Normal velocity (up) of the second-order mass-flux form of the thickness condition
    on one side, rho w = div(rho u_t h) over each face with h = +-tau, from the current
    state of the cells next to the cut (edge values: means of the adjacent faces; no
    flux through the tip edge, no spanwise flux at the root)."""
    wg, wing = s.wgrid, s.wgrid.wing
    jw, i0, i1, n = wg.j_wing, wg.i0, wg.i1, wg.n_span
    X = np.asarray(wg.grid.x)[: n + 1, jw, i0 : i1 + 1]
    Z = np.asarray(wg.grid.z)[: n + 1, jw, i0 : i1 + 1]

    def tau(x, z):
        le, c = wing.le(z), wing.te(z) - wing.le(z)
        return c * section_half_thickness(wing.section, t_c, (x - le) / c)

    mid = lambda a, ax: 0.5 * (a[1:] + a[:-1]) if ax == 0 else 0.5 * (a[:, 1:] + a[:, :-1])  # noqa: E731
    W = s.solver.state[:, :n, jw if upper else jw - 1, i0:i1]
    rho, ru, rw = W[0], W[1], W[3]
    # Edges of constant i (normal ~ +x) and of constant k (normal ~ +z).
    ex, ez = np.diff(X, axis=0), np.diff(Z, axis=0)
    ti = tau(mid(X, 0), mid(Z, 0))
    pad_i = lambda a: np.concatenate([a[:, :1], mid(a, 1), a[:, -1:]], axis=1)  # noqa: E731
    fi = (pad_i(ru) * ez - pad_i(rw) * ex) * ti
    fx, fz = np.diff(X, axis=1), np.diff(Z, axis=1)
    tk = tau(mid(X, 1), mid(Z, 1))
    ruk = np.concatenate([ru[:1], mid(ru, 0), ru[-1:]], axis=0)
    rwk = np.concatenate([0.0 * rw[:1], mid(rw, 0), rw[-1:]], axis=0)
    fk = (-ruk * fz + rwk * fx) * tk
    fk[-1] = 0.0
    div = np.diff(fi, axis=1) + np.diff(fk, axis=0)
    area = np.linalg.norm(s.face_vectors, axis=-1)
    return (1.0 if upper else -1.0) * div / (area * rho)


def euler_case(t_c, mach, n_chord, n_span, spanwise_slope=True, bare_le_faces=0,
               thickness_bc="slope", settings=LOW_MACH):
    """thickness_bc: "slope" (the solver's, u.(n0 - n')), "linear" (U_inf tau_x on each
    side) or "mass_flux" (div(rho u_t h) / rho, lagged: updated every 100 cycles)."""
    wing = folding_thin_wing(0.0, t_c)
    s = ThinWingEuler(
        wing_grid(wing, n_chord=n_chord, n_span=n_span),
        FlowConditions(mach=mach, alpha_deg=ALPHA_DEG),
        settings=settings,
    )
    flat = lambda a: np.ascontiguousarray(a, dtype=float).ravel()  # noqa: E731
    zero = flat(np.zeros(s.shape))
    if thickness_bc == "linear":
        hd = mach * math.cos(math.radians(ALPHA_DEG)) * s._tau_slopes[0]
        s._c.set_wing_transpiration(zero, zero, flat(-hd), zero, zero, flat(hd))
    elif thickness_bc == "mass_flux":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            s.run_steady(1500, residual_drop=3.0)
            for _ in range(40):
                lo, up = (flat(_mass_flux_normal_velocity(s, t_c, u)) for u in (False, True))
                s._c.set_wing_transpiration(zero, zero, lo, zero, zero, up)
                s.run_steady(100, residual_drop=12.0)
        a = math.radians(ALPHA_DEG)
        return {"cla": s.loads().cl / a, "converged": True}
    if not spanwise_slope or bare_le_faces:
        tx, ts = (a.copy() for a in s._tau_slopes)
        if not spanwise_slope:
            ts[:] = 0.0
        tx[:, :bare_le_faces] = 0.0  # no thickness slope on the first chordwise faces
        ts[:, :bare_le_faces] = 0.0
        s._tau_slopes = (tx, ts)
        s.set_motion()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        hist = s.run_steady(3000, residual_drop=5.0)
    a = math.radians(ALPHA_DEG)
    ld = s.loads()
    area = np.linalg.norm(s.face_vectors, axis=-1)
    ds = np.diff(s.wgrid.s_vertices[: n_span + 1])
    sec = (ld.dcp * area).sum(axis=1) / (s.chord[:, 0] * ds) / a
    return {
        "cla": ld.cl / a,
        "converged": bool(hist.converged),
        "eta": s.s[:, 0] / wing.semi_span,
        "section_cla": sec,
        "xi": s.xi,
        "dcp_per_rad": ld.dcp / a,
    }


def panel_case(t_c, mach, n_chord, n_span):
    wing = folding_thin_wing(0.0, t_c)
    r = solve_thick_wing(wing, mach, ALPHA_DEG, n_chord=n_chord, n_span=n_span)
    a = math.radians(ALPHA_DEG)
    return {"cla": r.cl / a, "eta": r.y_span / wing.semi_span, "section_cla": r.cl_span / a}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mach", type=float, default=0.3)
    ap.add_argument("--grid", type=int, nargs=2, default=(16, 10), metavar=("NC", "NS"))
    ap.add_argument("--panels", type=int, nargs=2, default=(32, 24), metavar=("NC", "NS"))
    ap.add_argument("--k4", type=float, default=1.0 / 64.0,
                    help="fourth-difference coefficient (default 1/64; standard 1/32)")
    ap.add_argument("--bc-variants", action="store_true",
                    help="also the linear and the mass-flux forms of the thickness condition")
    args = ap.parse_args()
    st = LOW_MACH.with_(k4=args.k4)
    m, (nc, ns), (pc, ps) = args.mach, args.grid, args.panels
    dlm = dlm_lift_slope(folding_thin_wing(0.0), m)
    cases = {
        "euler_thick": euler_case(0.06, m, nc, ns, settings=st),
        "euler_mean_surface": euler_case(0.0, m, nc, ns, settings=st),
        "euler_thick_no_spanwise_slope": euler_case(0.06, m, nc, ns, spanwise_slope=False,
                                                    settings=st),
        "euler_thick_bare_le_face": euler_case(0.06, m, nc, ns, bare_le_faces=1, settings=st),
        "panel_t006": panel_case(0.06, m, pc, ps),
        "panel_t002": panel_case(0.02, m, pc, ps),
    }
    if args.bc_variants:
        for bc in ("linear", "mass_flux"):
            c = euler_case(0.06, m, nc, ns, thickness_bc=bc, settings=st)
            emit(case=f"euler_thick_{bc}", mach=m, cla_over_dlm=c["cla"] / dlm,
                 thickness_increment=(c["cla"] - cases["euler_mean_surface"]["cla"]) / dlm)
    for name, c in cases.items():
        emit(
            case=name,
            mach=m,
            cla=c["cla"],
            cla_over_dlm=c["cla"] / dlm,
            converged=c.get("converged", True),
            eta=np.round(c["eta"], 4).tolist(),
            section_cla=np.round(c["section_cla"], 4).tolist(),
        )
    et, ef, en = (
        cases[k] for k in ("euler_thick", "euler_mean_surface", "euler_thick_no_spanwise_slope")
    )
    p6, p2 = cases["panel_t006"], cases["panel_t002"]
    p0 = p2["section_cla"] - 0.5 * (p6["section_cla"] - p2["section_cla"])  # t/c -> 0
    eta = et["eta"]
    emit(
        metric="thickness_increment_cla_over_dlm",
        euler=(et["cla"] - ef["cla"]) / dlm,
        euler_no_spanwise_slope=(en["cla"] - ef["cla"]) / dlm,
        euler_bare_le_face=(cases["euler_thick_bare_le_face"]["cla"] - ef["cla"]) / dlm,
        panel=(p6["cla"] - (p2["cla"] - 0.5 * (p6["cla"] - p2["cla"]))) / dlm,
        dlm=dlm,
    )
    emit(
        metric="section_thickness_increment",
        eta=np.round(eta, 4).tolist(),
        euler=np.round(et["section_cla"] - ef["section_cla"], 4).tolist(),
        euler_no_spanwise_slope=np.round(en["section_cla"] - ef["section_cla"], 4).tolist(),
        panel=np.round(
            np.interp(eta, p6["eta"], p6["section_cla"]) - np.interp(eta, p6["eta"], p0), 4
        ).tolist(),
    )
    k = ns // 2
    emit(
        metric="chordwise_dcp_increment_mid_span",
        eta=float(eta[k]),
        xi=np.round(et["xi"][k], 4).tolist(),
        euler=np.round(et["dcp_per_rad"][k] - ef["dcp_per_rad"][k], 3).tolist(),
        euler_mean_surface=np.round(ef["dcp_per_rad"][k], 3).tolist(),
    )


if __name__ == "__main__":
    main()
