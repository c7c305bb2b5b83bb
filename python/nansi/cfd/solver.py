"""Python front end of the 2D Euler solver (JST scheme, multistage Runge-Kutta,
local time stepping, implicit residual smoothing, dual time stepping).

Non-dimensional variables: free-stream density 1, speed of sound 1, pressure
1/gamma; lengths in airfoil chords (or grid units), so the free-stream speed is the
Mach number and one time unit is chord / a_inf.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields, replace

import h5py
import numpy as np

from nansi import _core
from nansi.cfd.grid import Grid

_c = _core.cfd

_BOUNDARY = {
    "periodic": _c.Boundary.periodic,
    "slip_wall": _c.Boundary.slip_wall,
    "wall": _c.Boundary.slip_wall,
    "far_field": _c.Boundary.far_field,
    "extrapolate": _c.Boundary.extrapolate,
}
_SIDES = ("imin", "imax", "jmin", "jmax")

JAMESON_5STAGE = ((0.25, 1.0 / 6.0, 0.375, 0.5, 1.0), (1.0, 0.0, 0.56, 0.0, 0.44))
"""Jameson's 5-stage scheme, dissipation on stages 1, 3, 5 (Martinelli blending)."""
RK4_TIME_ACCURATE = ((0.25, 1.0 / 3.0, 0.5, 1.0), (1.0, 1.0, 1.0, 1.0))
"""Four-stage scheme, 4th order for linear problems; dissipation on every stage."""


class ConvergenceError(RuntimeError):
    """The solver diverged (NaN, non-positive pressure/density, residual blow-up)."""


@dataclass(frozen=True)
class FlowConditions:
    """Free stream: Mach number, angle of attack (degrees) and ratio of specific heats."""

    mach: float
    alpha_deg: float = 0.0
    gamma: float = 1.4

    def __post_init__(self):
        if not self.mach > 0.0:
            raise ValueError(f"FlowConditions: mach must be positive, got {self.mach}")
        if not self.gamma > 1.0:
            raise ValueError(f"FlowConditions: gamma must exceed 1, got {self.gamma}")

    @property
    def alpha(self) -> float:
        return math.radians(self.alpha_deg)

    @property
    def dynamic_pressure(self) -> float:
        """0.5 rho U^2 in solver units."""
        return 0.5 * self.mach**2

    @property
    def pressure(self) -> float:
        return 1.0 / self.gamma

    def _cpp(self):
        return _c.Freestream(self.mach, self.alpha, self.gamma)


@dataclass(frozen=True)
class SchemeSettings:
    """JST dissipation, time stepping and convergence acceleration.

    irs_cfl_star: implicit residual smoothing with variable coefficients (Martinelli),
    built for an unsmoothed stability limit irs_cfl_star (0 = no smoothing; the 5-stage
    scheme is stable to about CFL 3 without smoothing); irs_psi: anisotropy exponent;
    irs_weighted: smooth the local-time-step-weighted residual dt R rather than R (the
    converged steady solution is the same); None = the solver's default: on in 3D
    (False gives the original 3D smoothing, unstable at CFL >= 4 on thin-wing grids), off
    in 2D (not faster on the NACA 0012 O-grids); coarse_cfl_factor (2D
    multigrid): CFL of the coarse levels relative to the fine one; mg_post_smoothing (2D
    multigrid, on by default): one more multistage cycle on each coarse level after its
    correction; coarse_dissipation: first-order dissipation coefficient of the multigrid
    coarse levels, None = each solver's default (3D 0.25; 2D 0.125, with which the 2D W
    cycle converges across CFL 5-7.5 x CFL* 2-3 where 0.25 diverged at the trailing edge);
    far_field_blend (3D): width in normal Mach number of a linear blend between the
    inflow and outflow far-field states around u.n = 0 (0 = sign switch, which stalls
    the residual near 1e-7 on far-field faces parallel to the flow; 0.01 removes it);
    enthalpy_damping (steady runs, 2D and 3D): Jameson's source -ed (H - H_inf) / H_inf
    (rho, rho u, ..., rho H) in each stage update, on the finest level only. With it the
    subsonic far-field ghost states take the upwind total enthalpy (H_inf at inflow,
    with the extrapolated R+; the cell's at outflow, with the free-stream R-), so that
    H = H_inf is a discrete steady state and the source vanishes there. NACA 0012 64x32,
    M 0.5, ed 0.05: one grid, 10 orders in 1400 cycles instead of 2500; 4-level
    multigrid, 11.8 orders, as fast as undamped. That far field moves cl by 9e-5 at
    64x32 (2e-5 at 128x64) against the standard one; in 3D, without a vortex term and
    closer far fields, the lift by 0.2-0.5 % on the test wing grids. 3D: use
    far_field_blend > 0 (0.01) with it, else the residual stalls near 8 orders on grids
    with far-field faces parallel to the flow; the 3D update is then not fused.
    """

    k2: float = 0.5
    k4: float = 1.0 / 32.0
    cfl: float = 6.0
    irs_cfl_star: float = 2.5
    irs_psi: float = 0.25
    irs_weighted: bool | None = None
    coarse_cfl_factor: float = 1.0
    mg_post_smoothing: bool = True
    far_field_blend: float = 0.0
    enthalpy_damping: float = 0.0
    alpha: Sequence[float] = JAMESON_5STAGE[0]
    beta: Sequence[float] = JAMESON_5STAGE[1]
    num_threads: int = 1
    blowup_factor: float = 1e8
    far_field_vortex: bool = True
    vortex_point: tuple[float, float] = (0.25, 0.0)
    coarse_dissipation: float | None = None
    smooth_corrections: bool = True

    def with_(self, **kw) -> SchemeSettings:
        return replace(self, **kw)

    def _cpp(self):
        s = _c.SchemeSettings()
        s.k2, s.k4, s.cfl = self.k2, self.k4, self.cfl
        s.irs_cfl_star, s.irs_psi = self.irs_cfl_star, self.irs_psi
        # one setting, each solver's own default (the C++ struct has one field per solver)
        s.irs_weighted = True if self.irs_weighted is None else bool(self.irs_weighted)
        s.irs_weighted_2d = False if self.irs_weighted is None else bool(self.irs_weighted)
        s.far_field_blend = self.far_field_blend
        s.enthalpy_damping = self.enthalpy_damping
        s.alpha, s.beta = list(self.alpha), list(self.beta)
        s.num_threads, s.blowup_factor = self.num_threads, self.blowup_factor
        s.far_field_vortex = self.far_field_vortex
        # None: each solver's default (3D 0.25, 2D 0.125)
        cd = self.coarse_dissipation
        s.coarse_dissipation = 0.25 if cd is None else float(cd)
        s.coarse_dissipation_2d = 0.125 if cd is None else float(cd)
        s.coarse_cfl_factor = self.coarse_cfl_factor
        s.mg_post_smoothing = self.mg_post_smoothing
        s.smooth_corrections = self.smooth_corrections
        s.vortex_x, s.vortex_y = self.vortex_point
        return s


@dataclass
class ConvergenceHistory:
    """Density residual RMS per cycle (first stage), with the cycle count and drop."""

    residuals: list[float] = field(default_factory=list)
    converged: bool = False
    work_units: float = 0.0

    @property
    def cycles(self) -> int:
        return len(self.residuals)

    @property
    def drop(self) -> float:
        """Orders of magnitude of residual reduction."""
        if len(self.residuals) < 2 or self.residuals[-1] <= 0.0:
            return 0.0
        return math.log10(self.residuals[0] / min(self.residuals))


@dataclass(frozen=True)
class AeroCoefficients:
    """Force and moment coefficients; cm positive nose-up about the reference point."""

    cl: float
    cd: float
    cm: float
    cx: float
    cy: float


@dataclass(frozen=True)
class SurfacePressure:
    """Wall face midpoints, unit normals into the fluid, face lengths, p and Cp."""

    x: np.ndarray
    y: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    length: np.ndarray
    p: np.ndarray
    cp: np.ndarray


class EulerSolver:
    """2D Euler solver on a structured grid.

    boundaries: ``{"imin": ..., "imax": ..., "jmin": ..., "jmax": ...}`` with values
    "periodic", "slip_wall", "far_field" or "extrapolate". For an O-grid the default is
    periodic in i, wall at j = 0, far field at j = nj. For a C-grid (``grid.n_wake > 0``,
    from ``naca4_cgrid``) the default is far field on imin, imax and jmax and the wall on
    jmin, whose wake part becomes the conservative wake cut (``set_wake_cut`` of the
    compiled solver, also on the multigrid levels); forces, Cp and transpiration see only
    the airfoil faces.
    """

    def __init__(self, grid: Grid, flow: FlowConditions, *,
                 boundaries: dict[str, str] | None = None,
                 settings: SchemeSettings | None = None, wall_side: str = "jmin"):
        n_wake = getattr(grid, "n_wake", 0)
        if boundaries is None and n_wake:
            boundaries = {"imin": "far_field", "imax": "far_field", "jmin": "slip_wall",
                          "jmax": "far_field"}
        elif boundaries is None:
            boundaries = {"imin": "periodic", "imax": "periodic", "jmin": "slip_wall",
                          "jmax": "far_field"}
        for k in boundaries:
            if k not in _SIDES:
                raise ValueError(f"EulerSolver: unknown side {k!r} (use {_SIDES})")
        bcs = []
        for side in _SIDES:
            name = boundaries.get(side)
            if name not in _BOUNDARY:
                raise ValueError(f"EulerSolver: boundary {side}={name!r} is not one of "
                                 f"{sorted(_BOUNDARY)}")
            bcs.append(_BOUNDARY[name])
        self.grid = grid
        self.flow = flow
        self.boundaries = dict(boundaries)
        self.settings = settings or SchemeSettings()
        self.wall_side = wall_side
        self._cpp_object = _c.EulerSolver2D(grid._cpp_object, bcs, flow._cpp(),
                                            self.settings._cpp())
        if n_wake:
            if self.boundaries.get("jmin") not in ("slip_wall", "wall"):
                raise ValueError(f"EulerSolver: a C-grid (n_wake={n_wake}) needs the wall "
                                 f"on jmin, got jmin={self.boundaries.get('jmin')!r}")
            self._cpp_object.set_wake_cut(n_wake)
        self.history = ConvergenceHistory()
        self.time = 0.0
        self._transpiration: dict[str, tuple[np.ndarray, np.ndarray]] = {}

    # -- state ---------------------------------------------------------------------
    @property
    def state(self) -> np.ndarray:
        """Conservative variables (4, nj, ni): rho, rho u, rho v, rho E (a copy)."""
        return self._cpp_object.get_state()

    def set_state(self, w: np.ndarray) -> None:
        self._cpp_object.set_state(np.ascontiguousarray(w, dtype=float))

    def save_state(self) -> dict:
        """Snapshot for predictor-corrector coupling (restore with restore_state)."""
        return {"w": self.state, "time": self.time, "flow": self.flow}

    def restore_state(self, snap: dict) -> None:
        self.set_flow(snap["flow"])
        self.set_state(snap["w"])
        self.time = snap["time"]

    def set_flow(self, flow: FlowConditions) -> None:
        """Change the free stream (angle of attack, Mach) keeping the current state."""
        self.flow = flow
        self._cpp_object.set_freestream(flow._cpp())

    def set_settings(self, settings: SchemeSettings) -> None:
        self.settings = settings
        self._cpp_object.set_settings(settings._cpp())

    def primitive(self) -> dict[str, np.ndarray]:
        w = self.state
        rho = w[0]
        u, v = w[1] / rho, w[2] / rho
        p = (self.flow.gamma - 1.0) * (w[3] - 0.5 * rho * (u * u + v * v))
        mach = np.hypot(u, v) / np.sqrt(self.flow.gamma * p / rho)
        return {"rho": rho, "u": u, "v": v, "p": p, "mach": mach}

    # -- steady --------------------------------------------------------------------
    def run_steady(self, max_cycles: int = 2000, *, residual_drop: float = 8.0,
                   chunk: int = 50, progress: bool = False, multigrid: int = 1,
                   cycle: str = "V", startup_cycles: int = 100,
                   callback: Callable[[int, float], None] | None = None) -> ConvergenceHistory:
        """Multistage cycles with local time stepping until the density residual has
        dropped by ``residual_drop`` orders or ``max_cycles`` is reached.

        multigrid: number of FAS multigrid levels (1 = single grid); cycle "V" or "W"
        (saw-tooth: one multistage cycle per level on the way down). Multigrid runs start
        with ``startup_cycles`` single-grid cycles to pass the impulsive start.
        Work units to 1e-8 at the default settings (CFL 6 / CFL* 2.5, coarse-level
        post-smoothing; NACA 0012 O-grid, alpha 1.25 deg), 4 levels: 128x64, M 0.8: W 490,
        V 573 (single grid 3620); M 0.5: W 370 (4920); M 0.85: W 700 (3470); 256x128,
        M 0.8: W 640, V 848 (5-level V 738); C-grid (naca4_cgrid 128 / 32 / 64, 192x64
        cells), M 0.8: 4-level W 490 (3-level 850, single grid 3450), M 0.5: W 400
        (3250). The W cycle converges for CFL 5-7.5 x CFL* 2-3
        (400-1000 work units at 128x64, M 0.8) except CFL 7.5 / CFL* 2, where the
        single-grid start-up cycles diverge; CFL 7.5 / CFL* 3 gives W 430, V 494.
        Raises ConvergenceError on divergence (the state before the failing chunk is
        restored); warns if the requested drop is not reached.
        """
        if cycle not in ("V", "W"):
            raise ValueError(f"run_steady: cycle must be 'V' or 'W', got {cycle!r}")
        if self._cpp_object.moving_grid:
            raise ValueError("run_steady: the grid has been moved by grid_motion; steady "
                             "runs need a grid at rest (start a new solver on the moved grid)")
        hist = ConvergenceHistory()
        w_start = self._cpp_object.work_units
        self._cpp_object.set_multigrid(1, 1)
        switched = multigrid == 1
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=max_cycles, desc="Euler", disable=None)
        try:
            while hist.cycles < max_cycles:
                n = min(chunk, max_cycles - hist.cycles)
                if not switched:
                    if hist.cycles >= startup_cycles:
                        self._cpp_object.set_multigrid(multigrid, 2 if cycle == "W" else 1)
                        switched = True
                    else:
                        n = min(n, startup_cycles - hist.cycles)
                good = self.state
                try:
                    res = self._cpp_object.iterate(n)
                except RuntimeError as err:
                    self.set_state(good)
                    raise ConvergenceError(str(err)) from None
                hist.residuals.extend(res)
                if bar is not None:
                    bar.update(n)
                    bar.set_postfix(drop=f"{hist.drop:.2f}")
                if callback is not None:
                    callback(hist.cycles, hist.residuals[-1])
                if hist.drop >= residual_drop:
                    hist.converged = True
                    break
        finally:
            if bar is not None:
                bar.close()
            hist.work_units = self._cpp_object.work_units - w_start
        if not hist.converged:
            warnings.warn(f"EulerSolver.run_steady: residual dropped {hist.drop:.2f} orders in "
                          f"{hist.cycles} cycles, {residual_drop} requested", RuntimeWarning,
                          stacklevel=2)
        self.history = hist
        return hist

    # -- unsteady ------------------------------------------------------------------
    def explicit_step(self, dt: float) -> None:
        """Time-accurate multistage step with a global time step (settings' stages)."""
        self._cpp_object.explicit_step(dt)
        self.time += dt

    def stable_time_step(self, cfl: float) -> float:
        return self._cpp_object.stable_time_step(cfl)

    def step(self, dt: float, *, pseudo_iterations: int = 50, residual_drop: float = 3.0,
             hook: Callable[[EulerSolver, int], None] | None = None,
             hook_every: int = 0, multigrid: int = 1,
             grid_motion: tuple | None = None) -> ConvergenceHistory:
        """Advance one physical time step by dual time stepping (BDF2, report Sec. 4.6).

        Pseudo-time cycles run until the residual of the unsteady equations falls by
        ``residual_drop`` orders or ``pseudo_iterations`` is reached (then a warning
        reports the unconverged step). ``hook(solver, k)`` is called every
        ``hook_every`` pseudo-iterations (sub-iteration coupling hook). ``multigrid``
        levels (V cycles) accelerate the pseudo-time iterations.

        ``grid_motion = (x, y, vx, vy)``: vertex positions at the new time level and vertex
        velocities, each of the grid's vertex shape (nj + 1, ni + 1), for a moving
        (rigid or deforming) grid in ALE form; the cell volumes of the time derivative
        follow the discrete geometric conservation law (see ``rigid_motion``). Moving
        grids run on one grid level.
        """
        if grid_motion is None and self._cpp_object.moving_grid:
            raise ValueError("EulerSolver.step: this grid moves; pass grid_motion at every "
                             "step (zero velocities for a grid at rest)")
        if self._cpp_object.multigrid_levels != multigrid:
            self._cpp_object.set_multigrid(multigrid, 1)
        self._cpp_object.begin_physical_step(dt)
        if grid_motion is not None:
            shape = self.grid.x.shape
            arrays = []
            for name, a in zip(("x", "y", "vx", "vy"), grid_motion, strict=True):
                a = np.ascontiguousarray(a, dtype=float)
                if a.shape != shape:
                    raise ValueError(f"EulerSolver.step: grid_motion {name} has shape {a.shape}, "
                                     f"the grid's vertices {shape}")
                arrays.append(a)
            try:
                self._cpp_object.set_grid_motion(*arrays)
            except ValueError as err:
                raise ValueError(str(err)) from None
            self.grid = Grid(arrays[0], arrays[1], kind=self.grid.kind,
                             n_wake=getattr(self.grid, "n_wake", 0))
        hist = ConvergenceHistory()
        every = hook_every if hook_every > 0 else 10
        while hist.cycles < pseudo_iterations:
            n = min(every, pseudo_iterations - hist.cycles)
            try:
                hist.residuals.extend(self._cpp_object.pseudo_iterate(n))
            except RuntimeError as err:
                raise ConvergenceError(str(err)) from None
            if hist.drop >= residual_drop:
                hist.converged = True
                break
            if hook is not None and hist.cycles < pseudo_iterations:
                hook(self, hist.cycles)
        self.time += dt
        if not hist.converged:
            warnings.warn(f"EulerSolver.step: pseudo-time residual dropped {hist.drop:.2f} "
                          f"orders in {hist.cycles} iterations at t={self.time:.6g} "
                          f"({residual_drop} requested)", RuntimeWarning, stacklevel=2)
        return hist

    @property
    def wake_cut(self) -> int:
        """Cells on each side of the C-grid wake cut on jmin (0: none)."""
        return self._cpp_object.wake_cut

    @property
    def volumes(self) -> np.ndarray:
        """Cell volumes the solver uses (nj, ni): the areas on a fixed grid, the volumes of
        the discrete geometric conservation law on a moving one."""
        return self._cpp_object.volumes

    def restart_unsteady(self) -> None:
        """Forget the time history (the next step is first-order backward Euler)."""
        self._cpp_object.start_unsteady()

    # -- slit (thin wing on a Cartesian grid) ------------------------------------------
    def set_slit(self, jf: int, i0: int, i1: int) -> None:
        """Zero-thickness wall on the j-face row ``jf`` for faces ``i0 <= i < i1`` (see
        ``cartesian_slit_grid``). Its sides are "slit_upper" and "slit_lower" (each a
        wall with its own transpiration); forces default to both sides ("slit")."""
        try:
            self._cpp_object.set_slit(int(jf), int(i0), int(i1))
        except ValueError as err:
            raise ValueError(str(err)) from None
        self.wall_side = "slit"

    def set_thin_airfoil(self, code: str, *, angle_deg: float = 0.0, rate_deg: float = 0.0,
                         pivot=(0.25, 0.0)) -> None:
        """Transpiration on both sides of the slit for a symmetric NACA 00xx section (its
        surface slopes, upper and lower separately) rotated nose-up by ``angle_deg``
        about ``pivot`` with the rate ``rate_deg`` (degrees per time unit)."""
        from nansi.cfd.grid import naca4_normals

        for side, upper in (("slit_upper", True), ("slit_lower", False)):
            sp = self.surface_pressure(side)
            base = naca4_normals(code, sp.x, np.full(sp.x.shape, upper))
            self.set_rigid_motion(angle_deg, rate_deg, pivot=pivot, side=side, base_normals=base)

    # -- transpiration ---------------------------------------------------------------
    def set_transpiration(self, normal_x, normal_y, velocity_x, velocity_y,
                          side: str | None = None) -> None:
        """Thin-airfoil transpiration on the wall: unit normal of the displaced surface and
        the surface velocity at each wall face (grid frame, into the fluid). ``side`` may
        be "slit_upper" or "slit_lower" on a grid with a slit."""
        side = side or self.wall_side
        arrays = [np.ascontiguousarray(a, dtype=float) for a in
                  (normal_x, normal_y, velocity_x, velocity_y)]
        if side in ("slit_upper", "slit_lower"):
            try:
                self._cpp_object.set_slit_transpiration(side == "slit_upper", *arrays)
            except ValueError as err:
                raise ValueError(str(err)) from None
        elif side in _SIDES:
            self._cpp_object.set_transpiration(getattr(_c.Side, side), *arrays)
        else:
            raise ValueError(f"set_transpiration: unknown side {side!r}")
        self._transpiration[side] = (arrays[0], arrays[1])

    def clear_transpiration(self, side: str | None = None) -> None:
        side = side or self.wall_side
        self._cpp_object.clear_transpiration(getattr(_c.Side, side))
        self._transpiration.pop(side, None)

    def set_rigid_motion(self, angle_deg: float, rate_deg: float, pivot=(0.25, 0.0),
                         side: str | None = None, base_normals=None) -> None:
        """Transpiration for a rigid rotation of the wall by ``angle_deg`` (nose up) about
        ``pivot`` with angular rate ``rate_deg`` (degrees per time unit).

        ``base_normals`` (nx, ny) per wall face are the normals of the undeflected
        surface the transpiration represents (default: the grid's wall normals; e.g.
        ``naca4_normals`` for a thicker section on a thin mean-surface grid).
        """
        surf = self.surface_pressure(side)
        bx, by = (surf.nx, surf.ny) if base_normals is None else (
            np.asarray(base_normals[0], dtype=float), np.asarray(base_normals[1], dtype=float))
        th, om = -math.radians(angle_deg), -math.radians(rate_deg)  # nose up = clockwise
        c, s = math.cos(th), math.sin(th)
        nx = c * bx - s * by
        ny = s * bx + c * by
        rx, ry = surf.x - pivot[0], surf.y - pivot[1]
        self.set_transpiration(nx, ny, -om * ry, om * rx, side)

    # -- outputs -----------------------------------------------------------------------
    def surface_pressure(self, side: str | None = None) -> SurfacePressure:
        """Wall pressure of ``side`` (a grid side, "slit_upper", "slit_lower", or "slit"
        for both slit sides, upper first)."""
        side = side or self.wall_side
        if side == "slit":
            a, b = self.surface_pressure("slit_upper"), self.surface_pressure("slit_lower")
            return SurfacePressure(*(np.concatenate([getattr(a, f.name), getattr(b, f.name)])
                                     for f in fields(SurfacePressure)))
        if side in ("slit_upper", "slit_lower"):
            ws = self._cpp_object.slit_surface(side == "slit_upper")
        else:
            ws = self._cpp_object.wall_surface(getattr(_c.Side, side))
        sx, sy = np.asarray(ws.sx), np.asarray(ws.sy)
        ln = np.hypot(sx, sy)
        p = np.asarray(ws.p)
        cp = (p - self.flow.pressure) / self.flow.dynamic_pressure
        return SurfacePressure(np.asarray(ws.x), np.asarray(ws.y), sx / ln, sy / ln, ln, p, cp)

    def forces(self, reference_point=(0.25, 0.0), chord: float = 1.0,
               side: str | None = None) -> AeroCoefficients:
        """Pressure force and moment coefficients on the wall (per unit span).

        cl, cd in wind axes (alpha of the flow conditions), cx, cy in grid axes, cm
        about ``reference_point``, positive nose-up. With transpiration the pressure acts
        on the displaced surface (thin-airfoil approximation: the geometry itself is not
        moved): on each face, along the displaced unit normal n' and over the displaced
        length, the face length divided by n'.n0 (n0 the face's own normal), so that the
        force normal to the face is the pressure times the face length whatever the
        slope (before, the displaced length was the face length: near a round leading
        edge, where the thickness slope reaches 0.7 on the first faces, the lift there
        was 20 % low).
        """
        side = side or self.wall_side
        sp = self.surface_pressure(side)
        if side == "slit":
            parts = [self._transpiration.get(k) for k in ("slit_upper", "slit_lower")]
            if all(t is not None for t in parts):
                tn = (np.concatenate([parts[0][0], parts[1][0]]),
                      np.concatenate([parts[0][1], parts[1][1]]))
            else:
                tn = None
        else:
            tn = self._transpiration.get(side)
        if tn is not None:
            k = 1.0 / (tn[0] * sp.nx + tn[1] * sp.ny)
            sp = replace(sp, nx=tn[0] * k, ny=tn[1] * k)
        q = self.flow.dynamic_pressure
        fx = -np.sum(sp.cp * sp.nx * sp.length) / chord
        fy = -np.sum(sp.cp * sp.ny * sp.length) / chord
        a = self.flow.alpha
        cl = -fx * math.sin(a) + fy * math.cos(a)
        cd = fx * math.cos(a) + fy * math.sin(a)
        mz = np.sum((sp.x - reference_point[0]) * (-sp.cp * sp.ny * sp.length)
                    - (sp.y - reference_point[1]) * (-sp.cp * sp.nx * sp.length))
        del q
        return AeroCoefficients(float(cl), float(cd), float(-mz / chord**2), float(fx), float(fy))

    def generalized_forces(self, mode_normal_displacements: np.ndarray,
                           side: str | None = None) -> np.ndarray:
        """Generalized aerodynamic forces Q_k = -sum (p - p_inf) (phi_k . n) dA, normalised
        by the dynamic pressure, for mode shapes given as the displacement of each wall
        face along its unit normal (modes x faces)."""
        sp = self.surface_pressure(side)
        phi = np.atleast_2d(np.asarray(mode_normal_displacements, dtype=float))
        if phi.shape[1] != sp.cp.size:
            raise ValueError(f"generalized_forces: modes have {phi.shape[1]} entries, the wall "
                             f"has {sp.cp.size} faces")
        return -(phi * (sp.cp * sp.length)[None, :]).sum(axis=1)

    # -- files -----------------------------------------------------------------------
    def write_vtk(self, path) -> None:
        """Legacy-VTK structured grid (ASCII) with cell density, velocity, pressure, Mach
        and Cp, for ParaView."""
        x, y = self.grid.x, self.grid.y
        nj1, ni1 = x.shape
        prim = self.primitive()
        cp = (prim["p"] - self.flow.pressure) / self.flow.dynamic_pressure
        lines = ["# vtk DataFile Version 3.0", f"nansi Euler M={self.flow.mach} "
                 f"alpha={self.flow.alpha_deg} t={self.time}", "ASCII",
                 "DATASET STRUCTURED_GRID", f"DIMENSIONS {ni1} {nj1} 1",
                 f"POINTS {ni1 * nj1} double"]
        lines += [f"{a:.15g} {b:.15g} 0" for a, b in zip(x.ravel(), y.ravel(), strict=True)]
        lines.append(f"CELL_DATA {(ni1 - 1) * (nj1 - 1)}")
        for name, arr in (("density", prim["rho"]), ("pressure", prim["p"]),
                          ("mach", prim["mach"]), ("cp", cp)):
            lines += [f"SCALARS {name} double 1", "LOOKUP_TABLE default"]
            lines += [f"{v:.15g}" for v in arr.ravel()]
        lines.append("VECTORS velocity double")
        lines += [f"{a:.15g} {b:.15g} 0" for a, b in zip(prim["u"].ravel(), prim["v"].ravel(),
                                                          strict=True)]
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")

    def save_checkpoint(self, path) -> None:
        """HDF5 checkpoint: grid, state, flow conditions, scheme settings, time."""
        with h5py.File(path, "w") as f:
            f.attrs["format"] = "nansi.cfd.EulerSolver checkpoint"
            f.attrs["version"] = _core.__version__
            f.attrs["units"] = "rho_inf = 1, a_inf = 1, p_inf = 1/gamma, length = chord"
            f.attrs["time"] = self.time
            f.attrs["mach"] = self.flow.mach
            f.attrs["alpha_deg"] = self.flow.alpha_deg
            f.attrs["gamma"] = self.flow.gamma
            for k, v in self.boundaries.items():
                f.attrs[f"boundary_{k}"] = v
            f.attrs["grid_kind"] = self.grid.kind
            f.attrs["grid_n_wake"] = getattr(self.grid, "n_wake", 0)
            f.create_dataset("grid/x", data=self.grid.x)
            f.create_dataset("grid/y", data=self.grid.y)
            f.create_dataset("state", data=self.state)
            g = f.create_group("settings")
            for fld in fields(SchemeSettings):
                v = getattr(self.settings, fld.name)
                if v is None:  # "the solver's default": left out, read back as the default
                    continue
                g.attrs[fld.name] = np.asarray(v) if isinstance(v, (tuple, list)) else v
            f.create_dataset("history", data=np.asarray(self.history.residuals))

    @classmethod
    def load_checkpoint(cls, path, *, settings: SchemeSettings | None = None) -> EulerSolver:
        with h5py.File(path, "r") as f:
            grid = Grid(f["grid/x"][()], f["grid/y"][()],
                        kind=str(f.attrs.get("grid_kind", "structured")),
                        n_wake=int(f.attrs.get("grid_n_wake", 0)))
            flow = FlowConditions(float(f.attrs["mach"]), float(f.attrs["alpha_deg"]),
                                  float(f.attrs["gamma"]))
            bcs = {k: str(f.attrs[f"boundary_{k}"]) for k in _SIDES}
            if settings is None:
                g = f["settings"]
                kw = {}
                for fld in fields(SchemeSettings):
                    if fld.name in g.attrs:
                        v = g.attrs[fld.name]
                        kw[fld.name] = (tuple(float(x) for x in v) if np.ndim(v) == 1
                                        else v.item() if hasattr(v, "item") else v)
                settings = SchemeSettings(**kw)
            solver = cls(grid, flow, boundaries=bcs, settings=settings)
            solver.set_state(f["state"][()])
            solver.time = float(f.attrs["time"])
            solver.history = ConvergenceHistory(list(f["history"][()]))
        return solver
