"""Orbits of the gear pair through the FMU: Poincaré points, extremes, LLE.

One Co-Simulation step of one excitation period ``T = 2 pi / Omega`` gives
one Poincaré point; the FMU reports the exact extremes of ``X`` over the
step and the log growth of the flow's tangent vector, whose time average
over the sampled window is the largest Lyapunov exponent.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .params import GearParams
from .session import ME_SOLVER, FmuSession, SolverSettings, get_session

#: Output samples per period of the Model Exchange cross-check, for its extremes.
ME_SAMPLES_PER_PERIOD = 64


@dataclass(frozen=True)
class OrbitSettings:
    """How long to run.

    Attributes
    ----------
    n_transient : int
        Excitation periods discarded before sampling.
    n_sample : int
        Excitation periods sampled (Poincaré points, extremes, LLE).
    dense_per_period : int
        Samples per period of a dense time history (0: none).
    """

    n_transient: int = 1000
    n_sample: int = 512
    dense_per_period: int = 0

    def __post_init__(self) -> None:
        if not (isinstance(self.n_transient, int) and self.n_transient >= 0):
            raise ValueError(f"n_transient = {self.n_transient!r} is not allowed: a whole number >= 0")
        if not (isinstance(self.n_sample, int) and self.n_sample >= 1):
            raise ValueError(f"n_sample = {self.n_sample!r} is not allowed: a whole number >= 1")
        if not (isinstance(self.dense_per_period, int) and self.dense_per_period >= 0):
            raise ValueError(f"dense_per_period = {self.dense_per_period!r} is not allowed: a whole number >= 0")


@dataclass
class Orbit:
    """A sampled orbit.

    Attributes
    ----------
    params : GearParams
    x0, v0 : float
        Initial conditions at ``tau = 0``.
    poincare : numpy.ndarray
        ``(n_sample, 2)`` points ``(X, V)`` at ``tau = (n_transient + i) T``, ``i = 1..n_sample``.
    x_min, x_max : float
        Exact extremes of ``X`` over the sampled window.
    lle : float or None
        Largest Lyapunov exponent over the sampled window (per unit ``tau``);
        None for the Model Exchange cross-check, which has no tangent outputs.
    contact_changes : int or None
        Contact changes (crossings of ``X = +-1``) in the sampled window.
    grazings : int or None
        Grazing contacts in the sampled window (exact solver).
    t, x, v : numpy.ndarray or None
        Dense history over the sampled window when requested.
    """

    params: GearParams
    x0: float
    v0: float
    poincare: np.ndarray
    x_min: float
    x_max: float
    lle: float | None
    contact_changes: int | None
    grazings: int | None
    t: np.ndarray | None = field(default=None, repr=False)
    x: np.ndarray | None = field(default=None, repr=False)
    v: np.ndarray | None = field(default=None, repr=False)

    @property
    def final_state(self) -> tuple[float, float]:
        """``(X, V)`` at the end of the run, for continuation."""
        return float(self.poincare[-1, 0]), float(self.poincare[-1, 1])


def integrate_orbit(
    params: GearParams,
    x0: float = 0.0,
    v0: float = 0.0,
    orbit: OrbitSettings = OrbitSettings(),
    solver: SolverSettings = SolverSettings(),
    session: FmuSession | None = None,
) -> Orbit:
    """Run the FMU from ``(x0, v0)`` and sample the orbit.

    Parameters
    ----------
    params : GearParams
        Model parameters.
    x0, v0 : float
        Initial conditions.
    orbit : OrbitSettings
        Transient and sample lengths, dense output.
    solver : SolverSettings
        FMU integrator.
    session : FmuSession, optional
        Defaults to the per-process session.

    Returns
    -------
    Orbit
    """
    session = session or get_session()
    if solver.solver == ME_SOLVER:
        return _integrate_orbit_me(params, x0, v0, orbit, solver, session)
    period = params.period
    session.start(params, x0, v0, solver)
    if orbit.n_transient:
        session.step(orbit.n_transient * period)
    n_before = session.counters()
    dense = orbit.dense_per_period
    if dense:
        x_start, v_start = session.read(["X", "V"])
        steps = session.run_steps(orbit.n_sample * dense, period / dense)
        t = orbit.n_transient * period + np.arange(len(steps) + 1) * (period / dense)
        xs = np.concatenate(([x_start], steps[:, 0]))
        vs = np.concatenate(([v_start], steps[:, 1]))
        points = steps[dense - 1::dense, :2].copy()
    else:
        t = xs = vs = None
        steps = session.run_steps(orbit.n_sample, period)
        points = steps[:, :2].copy()
    x_lo, x_hi, log_growth = steps[:, 2].min(), steps[:, 3].max(), steps[:, 4].sum()
    n_after = session.counters()
    return Orbit(
        params=params,
        x0=x0,
        v0=v0,
        poincare=points,
        x_min=float(x_lo),
        x_max=float(x_hi),
        lle=log_growth / (orbit.n_sample * period),
        contact_changes=n_after[1] - n_before[1],
        grazings=n_after[2] - n_before[2],
        t=t,
        x=xs,
        v=vs,
    )


def _integrate_orbit_me(params: GearParams, x0: float, v0: float, orbit: OrbitSettings, solver: SolverSettings,
                        session: FmuSession) -> Orbit:
    """The same orbit through fmpy's Model Exchange driver (a cross-check, slow).

    The FMU's Model Exchange interface has no tangent outputs, so the LLE is
    None, and the extremes are taken over output samples (``T / 64`` apart, or
    the dense grid when requested) rather than located exactly.
    """
    period = params.period
    per_period = orbit.dense_per_period or ME_SAMPLES_PER_PERIOD
    n_total = orbit.n_transient + orbit.n_sample
    result = session.simulate_me(params, x0, v0, n_total * period, period / per_period, solver.rtol)
    # fmpy samples at start + i * interval; keep the last n_sample periods
    first = orbit.n_transient * per_period
    x, v = np.asarray(result["X"]), np.asarray(result["V"])
    if len(x) < n_total * per_period + 1:
        raise RuntimeError(f"fmpy returned {len(x)} samples, expected {n_total * per_period + 1}")
    window = slice(first, n_total * per_period + 1)
    points = np.column_stack((x[first + per_period::per_period], v[first + per_period::per_period]))
    dense = bool(orbit.dense_per_period)
    return Orbit(
        params=params, x0=x0, v0=v0, poincare=points[:orbit.n_sample],
        x_min=float(x[window].min()), x_max=float(x[window].max()),
        lle=None, contact_changes=None, grazings=None,
        t=np.asarray(result["time"])[window] if dense else None,
        x=x[window] if dense else None, v=v[window] if dense else None,
    )
