"""Benchmarks of the 3D Euler solver on thin wings (JSON lines: metric, value, unit,
reference, ratio).

1. Cost of one Runge-Kutta stage per cell (JST residual with dissipation on stages 1, 3,
   5, update, boundary conditions and the wing cut) on the Goland-wing grid, 1 and 2
   threads, against the issue's 30 ns/cell/stage (wall time; process CPU time as
   cpu_ns); the 2-thread speed-up uses the 1-thread time of the same run as baseline;
   also the original direction-by-direction residual kernels in the same run.
   The same on the folding-wing planform's grid (tapered and swept; the Goland grid is
   an exact extrusion). The face kernels read only the face-vector components that are
   not zero on every face of a family: on the Goland grid x of the i-faces, y of the
   j-faces and z of the k-faces; on the folding-wing grids (vertical j-lines, k-planes
   of constant z) z of the k-faces, x and z of the i-faces, and y of the j-faces (y and
   z at Gamma = 30 deg). (Until the face vectors came from a cross product with one
   rounding, the y of the i-faces and the x of the j-faces at 30 deg kept the rounding
   residue of a fused multiply-add, about 1e-18 of the face area, and were read.)
   Measured on the 2-core AMD EPYC (Zen 3, AVX2) machine, medians of 10 runs alternated
   with the previous build (in parentheses): 27.7 ns (32.4) on 1 thread, 14.7 ns (19.5)
   on 2 threads (speed-up 1.9 in the runs without other load), 45 ns (53) with implicit
   residual smoothing. A second session, 8 alternated pairs, idle machine: Goland 29.95
   (35.84), min 27.5; folding wing 34.0 (35.4), min 31.5, and at Gamma = 30 deg 34.4
   (37.6): the 30 ns target holds on the extruded grid only. After the per-family face
   metrics (later the same session, 2 helpers and the lead sharing the 2 cores, load 2:
   wall times unreliable, so process CPU time, best of 3 x 20 cycles, medians of 8
   alternated pairs with the previous build in parentheses): Goland 28.6 (32.8),
   folding wing 31.7 (37.1), at 30 deg 32.7 (37.1), with residual smoothing 50.2
   (54.5) and 57.9 (64.1); median pair ratios 0.89, 0.93, 0.91, 0.94, 0.90 (a second
   set of 10 pairs under heavier load: 0.92, 0.87, 0.99, 0.92, 0.89). About 290 bytes
   per cell and stage reach the core (36 arrays of doubles), 11 GB/s at 27 ns against
   75 GB/s streamed from L3 by one core there: the stage is bound by the face kernels'
   instructions, not by memory bandwidth.
   A later session's machine (2-core AMD EPYC with AVX-512, a noisy host), process CPU
   time, 30 rounds alternated with the previous build (in parentheses), minimum and
   median: Goland 21.6 / 26.5 (20.5 / 26.4), folding wing 21.1 / 27.7 (24.9 / 28.3), at
   30 deg 24.5 / 31.3 (26.2 / 31.0); in a quieter moment, minima 17.1, 17.9, 19.2. The
   exact zeros leave the cost unchanged within this noise. On that machine the 30 ns
   target holds on all three grids by the minima, and by the medians except at 30 deg
   (31.3 ns, the host loaded by other tenants: the medians varied by 5 ns between runs).
2. Steady lift slopes at M = 0.3 against nansi's DLM (lifting-surface theory) for the
   Goland wing and the folding-wing planform (Gamma = 0; NACA 0006, its mean surface
   alone, and the former root-chord first normal cell) on a sequence of grids, and the
   cycles to a 5-order residual drop (single grid); the mean surface at M = 0.15, 0.5.
   Also: work units and CPU time to 5/6/7/8 orders of residual drop, single grid vs
   3-level FAS V and W cycles, with and without implicit residual smoothing.
3. Pitching Goland wing, M = 0.7, alpha1 = 1 deg, k = 0.1: lift amplitude and phase
   against the DLM, pseudo-iterations per physical step.

Run: PYTHONPATH=python python benchmarks/bench_cfd_euler3d.py [--quick]
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
import warnings

import numpy as np

from nansi.cases.thin_wings import (
    dlm_lift_slope,
    dlm_pitch_lift,
    folding_thin_wing,
    goland_thin_wing,
)
from nansi.cfd import FlowConditions, SchemeSettings
from nansi.cfd.grid3d import ThinWing, wing_grid
from nansi.cfd.wing3d import ThinWingEuler

GOLAND = goland_thin_wing()


def folding() -> ThinWing:
    return folding_thin_wing(0.0)


def emit(metric, value, unit, reference=None, ratio=None, **extra):
    rec = {"metric": metric, "value": value, "unit": unit, "reference": reference, "ratio": ratio}
    rec.update(extra)
    print(json.dumps(rec), flush=True)


def dlm_slope(w: ThinWing, mach: float) -> float:
    return dlm_lift_slope(w, mach)


def stage_cost(
    wg, threads: int, cycles: int, reference: bool = False, irs: bool = False
) -> tuple[float, float]:
    """Best-of-3 (wall, process CPU) ns per cell per stage; ``reference`` runs the
    original direction-by-direction residual instead of the fused sweep; ``irs`` adds the
    implicit residual smoothing (CFL 7.5, CFL* 3)."""
    st = SchemeSettings(cfl=2.5, irs_cfl_star=0.0, num_threads=threads)
    if irs:
        st = st.with_(cfl=7.5, irs_cfl_star=3.0)
    s = ThinWingEuler(wg, FlowConditions(mach=0.7, alpha_deg=1.0), settings=st)
    s._c.set_reference_kernels(reference)
    s._c.iterate(3)
    best, best_cpu = np.inf, np.inf
    for _ in range(3):
        t0, c0 = time.perf_counter(), time.process_time()
        s._c.iterate(cycles)
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    scale = 1e9 / (cycles * 5 * int(np.prod(wg.grid.shape)))
    return best * scale, best_cpu * scale


def lift_slope_case(name, w, mach, nc, ns, root_dn, refs, k4=1 / 64) -> None:
    key = (name.removesuffix("_root_dn").removesuffix("_k4std"), mach)
    if key not in refs:
        refs[key] = dlm_slope(w, mach)
    ref = refs[key]
    wgi = wing_grid(w, n_chord=nc, n_span=ns, normal_spacing=0.5 / nc if root_dn else None)
    s = ThinWingEuler(
        wgi,
        FlowConditions(mach=mach, alpha_deg=1.0),
        settings=SchemeSettings(cfl=2.5, irs_cfl_star=0.0, k4=k4),
    )
    t0 = time.perf_counter()
    h = s.run_steady(6000, residual_drop=5.0)
    cla = s.loads().cl / math.radians(1.0)
    mtag = ("m0" + f"{mach:g}"[2:]) if 0.0 < mach < 1.0 else f"m{mach:g}"  # 0.3 -> m03
    emit(
        f"lift_slope_{mtag}_{name}_{nc}x{ns}",
        round(cla, 4),
        "1/rad",
        round(ref, 4),
        round(cla / ref, 4),
        cells=int(np.prod(wgi.grid.shape)),
        cycles=h.cycles,
        wall_s=round(time.perf_counter() - t0, 2),
        k4=k4,
        mach=mach,
        first_normal_cell=round(
            float(wgi.grid.y[0, wgi.j_wing + 1, 0] - wgi.grid.y[0, wgi.j_wing, 0]), 6
        ),
    )


def multigrid_work_units(quick: bool) -> None:
    """Work units (fine-grid-equivalent cycles: a fine-grid residual evaluation = 1 / 5 of
    a cycle, coarse levels by their cell ratio; the 50 single-grid start-up cycles
    included) and process CPU time to 5, 6, 7 and 8 orders of residual drop, Goland wing
    M = 0.5, alpha = 1 deg, single-threaded, on the 8192-cell grid of the unit test and a
    16384-cell grid with twice the normal cells: single grid, 3-level FAS V and W cycles,
    without residual smoothing (CFL 2.5) and with it (CFL 7.5, CFL* 3, far-field in/out
    blend 0.01, also single grid without the blend; and the SchemeSettings defaults CFL
    6, CFL* 2.5, where the 2- and 3-level V cycles diverged on the 8192-cell grid before
    the wall cells of the wing cut took 2 lam_j (4 on the coarse levels) in their time
    step: now 1e-8 in 594 (V) and 659 (W) work units against 970 single grid; 566 / 581
    against 1030 on the 16384-cell grid)."""
    grids = {"n8k": 8, "n16k": 16}
    if quick:
        grids = {"n8k": 8}
    base = SchemeSettings(cfl=2.5, irs_cfl_star=0.0, k4=1 / 64, num_threads=1)
    irs = base.with_(cfl=7.5, irs_cfl_star=3.0, far_field_blend=0.01)
    cases = [
        ("single_cfl2.5", 1, "V", base),
        ("V3_cfl2.5", 3, "V", base),
        ("W3_cfl2.5", 3, "W", base),
        ("single_irs_cfl7.5_no_far_field_blend", 1, "V", irs.with_(far_field_blend=0.0)),
        ("single_irs_cfl7.5", 1, "V", irs),
        ("V3_irs_cfl7.5", 3, "V", irs),
        ("W3_irs_cfl7.5", 3, "W", irs),
        ("single_irs_cfl6", 1, "V", irs.with_(cfl=6.0, irs_cfl_star=2.5)),
        ("V3_irs_cfl6", 3, "V", irs.with_(cfl=6.0, irs_cfl_star=2.5)),
        ("W3_irs_cfl6", 3, "W", irs.with_(cfl=6.0, irs_cfl_star=2.5)),
    ]
    for tag, n_normal in grids.items():
        grid = dict(n_chord=16, n_span=8, n_front=8, n_back=8, n_normal=n_normal, n_outboard=8)
        cap = 4000 if n_normal == 8 else 3000
        res = {}
        for name, levels, cycle, st in cases:
            s = ThinWingEuler(
                wing_grid(GOLAND, **grid), FlowConditions(mach=0.5, alpha_deg=1.0), settings=st
            )
            c = s.solver._cpp_object
            marks: dict[int, float] = {}
            cpu_marks: dict[int, float] = {}
            t0, w0 = time.process_time(), time.perf_counter()
            err = None
            try:
                h = list(c.iterate(50))
                if levels > 1:
                    c.set_multigrid(levels, 2 if cycle == "W" else 1)
                while c.work_units < cap and 8 not in marks:
                    h += list(c.iterate(10))
                    drop = math.log10(h[0] / h[-1])
                    for m in (5, 6, 7, 8):
                        if drop >= m and m not in marks:
                            marks[m] = round(c.work_units, 1)
                            cpu_marks[m] = round(time.process_time() - t0, 2)
            except RuntimeError as e:
                err = str(e)[:120]
            res[name] = marks
            emit(
                f"work_units_to_residual_drop_3d_goland_m05_{tag}_{name}",
                marks,
                "work units",
                None,
                None,
                cpu_s_to_drop=cpu_marks,
                final_drop=round(math.log10(h[0] / h[-1]), 2) if err is None else None,
                work_units_run=round(c.work_units, 1),
                wall_s=round(time.perf_counter() - w0, 2),
                cells=int(np.prod(s.wgrid.grid.shape)),
                error=err,
            )
        ref = res["single_irs_cfl7.5"]
        for name in (
            "V3_irs_cfl7.5",
            "W3_irs_cfl7.5",
            "V3_cfl2.5",
            "W3_cfl2.5",
            "V3_irs_cfl6",
            "W3_irs_cfl6",
        ):
            r = ref if "irs_cfl7.5" in name else res["single_cfl2.5"]
            if "irs_cfl6" in name:
                r = res["single_irs_cfl6"]
            if 8 in r and 8 in res[name]:
                emit(
                    f"multigrid_work_unit_ratio_3d_{tag}_{name}_drop8",
                    round(res[name][8] / r[8], 3),
                    "-",
                    1.0,
                    round(res[name][8] / r[8], 3),
                    note="multigrid over single grid with the same smoothing and CFL, same run",
                )


def main(quick: bool) -> None:
    warnings.simplefilter("ignore", RuntimeWarning)
    emit(
        "machine_load_average_1min",
        round(os.getloadavg()[0], 2),
        "-",
        os.cpu_count(),
        None,
        note="timings are inflated when the load exceeds the core count",
    )
    wg = wing_grid(GOLAND, n_chord=32, n_span=16, n_front=12, n_back=12, n_normal=16, n_outboard=10)
    cells = int(np.prod(wg.grid.shape))
    cyc = 5 if quick else 20
    (t1, c1), (t2, c2) = stage_cost(wg, 1, cyc), stage_cost(wg, 2, cyc)
    tr, cr = stage_cost(wg, 1, cyc, reference=True)
    ti, ci = stage_cost(wg, 1, cyc, irs=True)
    # The Goland grid is an exact extrusion in z (rectangular planform), for which the
    # face kernels read fewer metrics; the folding-wing planform (tapered, swept) has
    # general face vectors.
    fg = wing_grid(
        folding_thin_wing(0.0), n_chord=32, n_span=16, n_front=12, n_back=12, n_normal=16,
        n_outboard=10,
    )
    tf, cf = stage_cost(fg, 1, cyc)
    emit(
        "ns_per_cell_stage_3d_folding_wing_1thread",
        round(tf, 2),
        "ns",
        30.0,
        round(tf / 30.0, 3),
        cells=int(np.prod(fg.grid.shape)),
        cpu_ns=round(cf, 2),
        note="general (non-extruded) metrics",
    )
    emit(
        "ns_per_cell_stage_3d_wing_1thread",
        round(t1, 2),
        "ns",
        30.0,
        round(t1 / 30.0, 3),
        cells=cells,
        cpu_ns=round(c1, 2),
    )
    emit(
        "ns_per_cell_stage_3d_wing_2threads",
        round(t2, 2),
        "ns",
        round(t1, 2),
        round(t1 / t2, 3),
        note="ratio = speed-up over 1 thread (same run)",
        cpu_ns=round(c2, 2),
    )
    emit(
        "ns_per_cell_stage_3d_wing_1thread_reference_kernels",
        round(tr, 2),
        "ns",
        round(t1, 2),
        round(c1 / cr, 3),
        note="direction-by-direction residual (pre-fusion kernels); ratio = fused/reference "
        "process CPU time, same run",
        cpu_ns=round(cr, 2),
    )

    emit(
        "ns_per_cell_stage_3d_wing_1thread_with_irs",
        round(ti, 2),
        "ns",
        round(t1, 2),
        round(ci / c1, 3),
        note="implicit residual smoothing (3 directions, dt-weighted); ratio = with/without "
        "process CPU time, same run",
        cpu_ns=round(ci, 2),
    )

    multigrid_work_units(quick)

    # Lift slopes at M = 0.3 (Mach sweep of the folding mean surface on 16 x 10): the
    # folding planform with its NACA 0006 section, its mean surface alone (thickness 0,
    # what lifting-surface theory solves) and, for comparison, the NACA 0006 wing on
    # grids with the former first normal cell 0.5 c_root / n_chord ("root_dn").
    grids = [(12, 8), (16, 10)] if quick else [(12, 8), (16, 10), (24, 12), (32, 16)]
    mean_surface = folding_thin_wing(0.0, thickness_ratio=0.0)
    cases = [
        ("goland", GOLAND, False, 0.3),
        ("folding_gamma0", folding(), False, 0.3),
        ("folding_gamma0_mean_surface", mean_surface, False, 0.3),
        ("folding_gamma0_root_dn", folding(), True, 0.3),
    ]
    refs = {}
    for name, w, root_dn, mach in cases:
        for nc, ns in grids:
            lift_slope_case(name, w, mach, nc, ns, root_dn, refs)
    if not quick:
        for mach in (0.15, 0.5):
            lift_slope_case("folding_gamma0_mean_surface", mean_surface, mach, 16, 10, False, refs)
    # The standard fourth difference (k4 = 1/32), with which the NACA 0006 wing converges
    # to the thick-wing panel method (k4 = 1/64 leaves an odd-even mode at the leading
    # edge; test_wing3d_thin.py).
    for nc, ns in [(16, 10), (32, 16)] if quick else [(16, 10), (32, 16), (48, 24), (64, 32)]:
        for name, w in (("folding_gamma0", folding()), ("folding_gamma0_mean_surface",
                                                        mean_surface)):
            lift_slope_case(name + "_k4std", w, 0.3, nc, ns, False, refs, k4=1 / 32)

    # Pitching Goland wing.
    M, k, xp = 0.7, 0.1, 1.0 / 3.0
    ref = dlm_pitch_lift(GOLAND, M, k, xp)
    nc, ns = (12, 8) if quick else (16, 10)
    s = ThinWingEuler(
        wing_grid(GOLAND, n_chord=nc, n_span=ns),
        FlowConditions(mach=M, alpha_deg=0.0),
        settings=SchemeSettings(cfl=2.5, irs_cfl_star=0.0),
    )
    s.run_steady(3000, residual_drop=4.0)
    omega, n = 2.0 * k * M, 24
    dt = 2.0 * math.pi / omega / n
    t0 = time.perf_counter()
    tt, cl = [], []
    for m in range(2 * n):
        tm = (m + 1) * dt
        s.set_pitch(math.sin(omega * tm), omega * math.cos(omega * tm), pivot_x=xp)
        s.step(dt, pseudo_iterations=40, residual_drop=2.5)
        tt.append(tm)
        cl.append(s.loads().cl)
    tt, cl = np.array(tt[n:]), np.array(cl[n:])
    c = np.linalg.lstsq(
        np.c_[np.ones_like(tt), np.sin(omega * tt), np.cos(omega * tt)], cl, rcond=None
    )[0]
    cfd = (c[1] + 1j * c[2]) / math.radians(1.0)
    emit(
        "pitching_goland_m07_k01_lift_amplitude",
        round(abs(cfd), 4),
        "1/rad",
        round(abs(ref), 4),
        round(abs(cfd) / abs(ref), 4),
        grid=f"{nc}x{ns}",
        wall_s=round(time.perf_counter() - t0, 2),
        pseudo_iterations_mean=float(np.mean([r.cycles for r in s.step_reports])),
    )
    emit(
        "pitching_goland_m07_k01_lift_phase",
        round(math.degrees(np.angle(cfd)), 3),
        "deg",
        round(math.degrees(np.angle(ref)), 3),
        None,
    )


if __name__ == "__main__":
    main("--quick" in sys.argv)
