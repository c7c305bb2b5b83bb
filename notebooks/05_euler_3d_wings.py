# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 3D Euler on thin wings with transpiration (SPEC S4, issue 3)
#
# A sheared H-H grid whose grid surface j = jw follows the wing mean surface (including
# the dihedral break at a fold line), the wing an internal cut of the grid with thin-wing
# (transpiration) conditions on the upper and lower sides separately. This notebook
#
# 1. shows the grids of the Goland wing and of the folding-wing planform at Gamma = 0
#    and 30 deg,
# 2. compares the lift slope at M = 0.3 with nansi's DLM (lifting-surface theory),
# 3. plots Cp at four span stations of the Goland wing at M = 0.8 and 0.95,
# 4. runs the pitching Goland wing (M = 0.7, alpha1 = 1 deg, k = 0.1) with BDF2 dual
#    time stepping against the DLM.
#
# `NANSI_FAST=1` runs coarse grids only (used by the test suite).

# %%
import math
import os
import warnings

import matplotlib.pyplot as plt
import numpy as np

from nansi.cases.thin_wings import (
    dlm_lift_slope,
    dlm_pitch_lift,
    folding_thin_wing,
    goland_thin_wing,
)
from nansi.cfd import (
    FlowConditions,
    SchemeSettings,
    ThinWingEuler,
    critical_pressure_coefficient,
    wing_grid,
)

FAST = os.environ.get("NANSI_FAST", "0") == "1"
OUT = os.environ.get("NANSI_OUT", ".")
warnings.simplefilter("ignore", RuntimeWarning)
LOW_MACH = SchemeSettings(cfl=2.5, irs_cfl_star=0.0, k4=1.0 / 64.0)
# The standard JST fourth difference (k4 = 1/32): with 1/64 the leading edge of the cut
# keeps a chordwise odd-even mode of the loading that the thickness slopes drive (the
# NACA 0006 folding wing was then 6-7 % above the DLM; test_wing3d_thin.py).
STANDARD = SchemeSettings(cfl=2.5, irs_cfl_star=0.0)
GOLAND = goland_thin_wing()
folding = folding_thin_wing


# %% [markdown]
# ## 1. Grids

# %%
fig, ax = plt.subplots(1, 3, figsize=(15, 4))
for a, w in zip(ax, (GOLAND, folding(0.0), folding(30.0)), strict=True):
    wg = wing_grid(w, n_chord=12, n_span=8)
    g = wg.grid
    i_mid = (wg.i0 + wg.i1) // 2
    for j in range(g.y.shape[1]):
        a.plot(g.z[:, j, i_mid], g.y[:, j, i_mid], "k-", lw=0.3)
    for k in range(g.z.shape[0]):
        a.plot(g.z[k, :, i_mid], g.y[k, :, i_mid], "k-", lw=0.3)
    a.plot(
        g.z[: wg.n_span + 1, wg.j_wing, i_mid], g.y[: wg.n_span + 1, wg.j_wing, i_mid], "r-", lw=2
    )
    a.set(
        title=f"{w.name}: x = const slice",
        xlabel="z",
        ylabel="y",
        aspect="equal",
        xlim=(0, 1.5 * w.semi_span),
        ylim=(-0.6 * w.semi_span, 0.9 * w.semi_span),
    )
    print(w.name, "cells", g.shape, {k: v for k, v in wg.quality.items() if "cell" not in k})
plt.tight_layout()
plt.savefig(os.path.join(OUT, "euler3d_grids.png"), dpi=80)

# %% [markdown]
# ## 2. Lift slope at M = 0.3 against the DLM
#
# DLM: 30 x 16 boxes (sine spacing to the tip), Prandtl-Glauert compressible kernel in the
# steady limit. The CFD lift slope is taken between 0 and 1 deg (the sheared Gamma = 30
# grid has a small zero-lift offset with thickness). Standard JST dissipation; the
# thick sections sit above the DLM by their thickness effect (the thick-wing panel
# method: +3.4 to +4 % for the NACA 0006 folding wing, about +1.2 % for Goland).


# %%
def dlm_slope(w, gamma_deg=0.0, mach=0.3):
    return dlm_lift_slope(w, mach, gamma_deg)


def cfd_cl(w, alpha_deg, nc, ns, mach=0.3, settings=STANDARD):
    s = ThinWingEuler(
        wing_grid(w, n_chord=nc, n_span=ns),
        FlowConditions(mach=mach, alpha_deg=alpha_deg),
        settings=settings,
    )
    h = s.run_steady(4000, residual_drop=5.0)
    return s.loads().cl, h.cycles, s


grids = [(16, 10)] if FAST else [(16, 10), (32, 16), (48, 24)]
rows = []
for w, gam in ((GOLAND, 0.0), (folding(0.0), 0.0), (folding(30.0), 30.0)):
    ref = dlm_slope(w, gam)
    for nc, ns in grids:
        cl1, cyc, _ = cfd_cl(w, 1.0, nc, ns)
        cl0 = cfd_cl(w, 0.0, nc, ns)[0] if gam else 0.0
        cla = (cl1 - cl0) / math.radians(1.0)
        rows.append((w.name, nc, ns, cla, ref, cla / ref - 1, cl0))
        print(
            f"{w.name:22s} {nc}x{ns}: CL_alpha = {cla:.3f} (DLM {ref:.3f}, "
            f"{100 * (cla / ref - 1):+.1f} %), CL0 = {cl0:.4f}, {cyc} cycles"
        )
goland = [r for r in rows if r[0].startswith("Goland")]
assert abs(goland[-1][5]) < 0.05
if not FAST:  # 48 x 24 faces: +4.1 % (test_wing3d_thin.py)
    assert abs(rows[len(grids) * 2 - 1][5]) < 0.05
# The Gamma = 30 deg loss of lift slope against Gamma = 0, CFD and DLM.
r_cfd = rows[-1][3] / rows[len(grids) * 2 - 1][3]
r_dlm = rows[-1][4] / rows[len(grids) * 2 - 1][4]
print(f"Gamma 30 / Gamma 0 lift-slope ratio: CFD {r_cfd:.3f}, DLM {r_dlm:.3f}")
assert abs(r_cfd / r_dlm - 1) < 0.03

# %% [markdown]
# The folding planform's mean surface alone (zero thickness: the problem lifting-surface
# theory solves) against the same DLM (k4 = 1/64 here, as in the CI-grid tests). The
# NACA 0006 section adds 3.6-4.4 points over it (its thickness effect, which linear
# theory leaves out; test_wing3d_thick_reference.py). The first normal cell of wing_grid is
# half a chordwise face of the tip chord; with the root chord (the former default, second
# column) the cut's pressure jump is smeared at the trailing edge and the lift is 6-13 %
# high.

# %%
mean_surface = folding(0.0, thickness_ratio=0.0)
ref = dlm_slope(mean_surface)
for nc, ns in grids:
    s = ThinWingEuler(
        wing_grid(mean_surface, n_chord=nc, n_span=ns),
        FlowConditions(mach=0.3, alpha_deg=1.0),
        settings=LOW_MACH,
    )
    s.run_steady(4000, residual_drop=5.0)
    cla = s.loads().cl / math.radians(1.0)
    s_old = ThinWingEuler(
        wing_grid(mean_surface, n_chord=nc, n_span=ns, normal_spacing=0.5 / nc),
        FlowConditions(mach=0.3, alpha_deg=1.0),
        settings=LOW_MACH,
    )
    s_old.run_steady(4000, residual_drop=5.0)
    cla_old = s_old.loads().cl / math.radians(1.0)
    print(
        f"mean surface {nc}x{ns}: CL_alpha = {cla:.3f} (DLM {ref:.3f}, "
        f"{100 * (cla / ref - 1):+.1f} %); root-chord first cell {cla_old:.3f} "
        f"({100 * (cla_old / ref - 1):+.1f} %)"
    )
assert abs(cla / ref - 1) < 0.05

# %% [markdown]
# ## 3. Goland wing: Cp at four span stations, M = 0.8 and 0.95 (alpha = 1 deg)

# %%
# Default settings (CFL 6, CFL* 2.5) with 3-level V multigrid; the grid counts are
# divisible by 4 for the coarse levels (bench_cfd_multigrid_scaling.py: 8192 cells reach
# 1e-8 in 621 / 1360 work units at M 0.8 / 0.95; on the 32x16-face grid M 0.95 reaches
# 7.4 orders in 1500 cycles).
nc, ns = (16, 8) if FAST else (32, 16)
fig, ax = plt.subplots(2, 4, figsize=(16, 7), sharey=True)
cp_min = {}
for r, mach in enumerate((0.8, 0.95)):
    s = ThinWingEuler(
        wing_grid(GOLAND, n_chord=nc, n_span=ns, n_front=nc // 2, n_back=nc // 2,
                  n_normal=nc // 2, n_outboard=8),
        FlowConditions(mach=mach, alpha_deg=1.0),
        settings=SchemeSettings(),
    )
    h = s.run_steady(1500, residual_drop=8.0 if FAST else 7.0, chunk=10, multigrid=3)
    ld = s.loads()
    eta = s.s[:, 0] / GOLAND.semi_span
    cp_min[mach] = float(ld.cp_upper.min())
    print(
        f"M = {mach}: {h.cycles} cycles, residual drop {h.drop:.2f}, CL = {ld.cl:.4f}, "
        f"min Cp = {cp_min[mach]:.3f}"
    )
    for c, e in enumerate((0.2, 0.4, 0.6, 0.8)):
        k = int(np.argmin(abs(eta - e)))
        a = ax[r, c]
        a.plot(s.xi[k], ld.cp_upper[k], "o-", label="upper")
        a.plot(s.xi[k], ld.cp_lower[k], "s-", label="lower")
        a.set(title=f"M = {mach}, eta = {eta[k]:.2f}", xlabel="x/c")
    ax[r, 0].set_ylabel("Cp")
ax[0, 0].invert_yaxis()  # once: the axes share y (inverting per row undid it)
ax[0, 0].legend()
plt.tight_layout()
plt.savefig(os.path.join(OUT, "euler3d_goland_cp.png"), dpi=80)
# Critical Cp at M = 0.8 is -0.435: the 4 % arc at 1 deg stays subcritical (min Cp
# -0.24 on 8192 cells); at M = 0.95 (critical -0.088) a supersonic region covers the
# upper surface (min Cp -0.54).
assert cp_min[0.95] < critical_pressure_coefficient(0.95)
assert critical_pressure_coefficient(0.8) < cp_min[0.8] < 0.0

# %% [markdown]
# ## 4. Pitching Goland wing, M = 0.7, alpha1 = 1 deg, k = 0.1
#
# Pitch about the elastic axis (33 % chord) by transpiration on the fixed grid; BDF2 dual
# time stepping with up to 40 pseudo-iterations per step. The lift of the last cycle is
# fitted with a sine and compared with the DLM (k = omega b / U, b the semichord).

# %%
M, kred, xp = 0.7, 0.1, 1.0 / 3.0
ref = dlm_pitch_lift(GOLAND, M, kred, xp)
nc, ns = (12, 8) if FAST else (16, 10)
s = ThinWingEuler(
    wing_grid(GOLAND, n_chord=nc, n_span=ns),
    FlowConditions(mach=M, alpha_deg=0.0),
    settings=SchemeSettings(cfl=2.5, irs_cfl_star=0.0),
)
s.run_steady(3000, residual_drop=4.0)
omega, n = 2.0 * kred * M, (16 if FAST else 32)
dt = 2.0 * math.pi / omega / n
tt, cl, al = [], [], []
for m in range(2 * n):
    tm = (m + 1) * dt
    s.set_pitch(math.sin(omega * tm), omega * math.cos(omega * tm), pivot_x=xp)
    s.step(dt, pseudo_iterations=40, residual_drop=2.5)
    tt.append(tm)
    cl.append(s.loads().cl)
    al.append(math.sin(omega * tm))
tt, cl, al = np.array(tt), np.array(cl), np.array(al)
last = slice(n, 2 * n)
c = np.linalg.lstsq(
    np.c_[np.ones(n), np.sin(omega * tt[last]), np.cos(omega * tt[last])], cl[last], rcond=None
)[0]
cfd = (c[1] + 1j * c[2]) / math.radians(1.0)
print(
    f"CL/alpha at k = {kred}: CFD |C| = {abs(cfd):.3f}, phase {math.degrees(np.angle(cfd)):.2f}"
    f" deg; DLM |C| = {abs(ref):.3f}, phase {math.degrees(np.angle(ref)):.2f} deg"
)
fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(al[last], cl[last], "o-", label="Euler (transpiration)")
ph = np.linspace(0, 2 * np.pi, 100)
ax.plot(np.sin(ph), (abs(ref) * math.radians(1.0)) * np.sin(ph + np.angle(ref)), "--", label="DLM")
ax.set(xlabel="alpha [deg]", ylabel="CL", title="Goland wing pitching, M = 0.7, k = 0.1")
ax.legend()
plt.savefig(os.path.join(OUT, "euler3d_goland_pitch.png"), dpi=80)
assert abs(abs(cfd) / abs(ref) - 1) < 0.06
assert abs(math.degrees(np.angle(cfd) - np.angle(ref))) < 2.5

# %% [markdown]
# ## 5. FAS multigrid
#
# Three-level V cycle (the wing cut and its transpiration on every level) against single
# grid, Goland wing at M = 0.5, alpha = 1 deg, CFL 2.5: residual history per work unit
# (fine-grid-equivalent cycles).

# %%
mg_grid = dict(n_chord=16, n_span=8, n_front=8, n_back=8, n_normal=8, n_outboard=8)
fig, ax = plt.subplots(figsize=(6, 4))
wu = {}
for levels in (1, 3):
    s = ThinWingEuler(
        wing_grid(GOLAND, **mg_grid),
        FlowConditions(mach=0.5, alpha_deg=1.0),
        settings=SchemeSettings(cfl=2.5, irs_cfl_star=0.0, k4=1 / 64),
    )
    h = s.run_steady(4000, residual_drop=4.0 if FAST else 8.0, multigrid=levels)
    wu[levels] = h.work_units
    r = np.array(h.residuals)
    ax.semilogy(np.linspace(0, h.work_units, r.size), r / r[0], label=f"{levels} level(s)")
ax.set(xlabel="work units", ylabel="density residual / first", title="3D multigrid")
ax.legend()
plt.savefig(os.path.join(OUT, "euler3d_multigrid.png"), dpi=80)
print(f"work units: single grid {wu[1]:.0f}, 3-level V cycle {wu[3]:.0f}")
assert wu[3] < 0.9 * wu[1]
