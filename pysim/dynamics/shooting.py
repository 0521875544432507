"""Periodic orbits as objects: Newton shooting on the stroboscopic map, Floquet multipliers.

The gear pair is ``T``-periodic in time (``T = 2 pi / Omega``), so a period-``n``
orbit is a fixed point of the ``n``-th power of the stroboscopic map
``P: (X, V)(0) -> (X, V)(T)``. One Co-Simulation run of ``n`` steps of ``T``
from ``tau = 0`` evaluates ``P^n``; its Jacobian (the monodromy matrix, whose
eigenvalues are the Floquet multipliers) comes either

* from the FMU's outputs ``dX_dX0, dX_dV0, dV_dX0, dV_dV0``, the Jacobian of
  the state over the last ``doStep`` (the product of the piece flow matrices
  in the exact solver, the variational equations in CVODE), multiplied over
  the ``n`` steps, or
* from central differences of the map (two extra runs per state component),
  which needs nothing but the FMU's states and is the independent check.

Two facts of this model make good checks. The divergence of the vector field
is the constant ``-2 zeta``, so ``det(dP^n/dx) = exp(-2 zeta n T)`` exactly
(Liouville), whatever the contacts; in particular a complex pair of
multipliers has modulus ``exp(-zeta n T) < 1`` for ``zeta > 0``, so no
Neimark-Sacker bifurcation can happen. And the dead-zone force is continuous
in ``X``, so no saltation matrix appears at a contact crossing: the map is
``C^1`` away from grazing, where its Jacobian stays continuous but has a
square-root singularity in the parameter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pysim.dynamics.analysis import analyse_point
from pysim.dynamics.orbit import integrate_orbit
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.fmu.contract import FmuError
from pysim.fmu.session import FmuSession, get_session
from pysim.system import GearSystem, OrbitSettings

#: FMU outputs holding the Jacobian of ``(X, V)`` over the last ``doStep``, row-major.
JACOBIAN_OUTPUTS = ("dX_dX0", "dX_dV0", "dV_dX0", "dV_dV0")
#: Where the monodromy matrix comes from.
JACOBIAN_METHODS = ("auto", "fmu", "fd")
#: Step of the central differences of the map, in units of the state (X is O(1)).
FD_STEP = 1e-6
#: Newton stops when the residual of ``P^n(x) = x`` is this many ulps of the state.
MACHINE_RESIDUAL = 16 * np.finfo(float).eps
#: Default acceptance: a residual below this is a converged orbit.
DEFAULT_TOLERANCE = 1e-10
#: Largest period handled (the classifier's limit too).
MAX_PERIOD = 64


class ShootingError(RuntimeError):
    """Newton shooting did not converge (the message says where and how far)."""


@dataclass(frozen=True)
class MapEvaluation:
    """``P^n`` evaluated at one point by one FMU run.

    Attributes
    ----------
    points : numpy.ndarray
        ``(n + 1, 2)``: ``x, P(x), ..., P^n(x)``.
    monodromy : numpy.ndarray or None
        ``d P^n / d x`` (2 x 2) when requested.
    x_min, x_max : float
        Exact extremes of ``X`` over the ``n`` periods.
    contact_changes, grazings : int
        Crossings of ``X = +-1`` and grazing contacts over the ``n`` periods.
    """

    points: np.ndarray
    monodromy: np.ndarray | None
    x_min: float
    x_max: float
    contact_changes: int
    grazings: int

    @property
    def end(self) -> np.ndarray:
        return self.points[-1]


def _has_jacobian(session: FmuSession) -> bool:
    return all(session.has(name) for name in JACOBIAN_OUTPUTS)


def resolve_jacobian(system: GearSystem, method: str) -> str:
    """``"fmu"`` or ``"fd"`` for a requested :data:`JACOBIAN_METHODS` entry.

    Raises
    ------
    ValueError
        For an unknown method, or ``"fmu"`` with an FMU that has no Jacobian outputs.
    """
    if method not in JACOBIAN_METHODS:
        raise ValueError(f"jacobian = {method!r} is not allowed; choose one of {', '.join(JACOBIAN_METHODS)}")
    session = get_session(system.fmu_path)
    if method == "auto":
        return "fmu" if _has_jacobian(session) else "fd"
    if method == "fmu" and not _has_jacobian(session):
        raise ValueError(f"jacobian = 'fmu' needs the FMU outputs {', '.join(JACOBIAN_OUTPUTS)}, which "
                         f"{session.fmu_path} does not have (rebuild it with `make fmu`)")
    return method


def _run(system: GearSystem, x: np.ndarray, n: int, with_jacobian: bool) -> MapEvaluation:
    run = get_session(system.fmu_path).run(system.params, float(x[0]), float(x[1]), system.solver, n_steps=n,
                                           read_each_step=JACOBIAN_OUTPUTS if with_jacobian else (),
                                           stiffness=system.stiffness)
    rows = run.rows
    monodromy = None
    if with_jacobian:
        jacobians = run.extra.reshape(n, 2, 2)  # each period's step, multiplied over the n periods
        monodromy = jacobians[0].copy() if n else np.eye(2)
        for jacobian in jacobians[1:]:
            monodromy = jacobian @ monodromy
    points = np.concatenate((np.asarray(x, float)[None, :], rows[:, :2]))
    return MapEvaluation(points, monodromy, float(rows[:, 2].min()), float(rows[:, 3].max()),
                         run.contact_changes, run.grazings)


def evaluate_map(system: GearSystem, x: np.ndarray, n: int, method: str | None) -> MapEvaluation:
    """:func:`stroboscopic_map` with a resolved method (``"fmu"``, ``"fd"`` or None)."""
    if method is None:
        return _run(system, x, n, False)
    if method == "fmu":
        return _run(system, x, n, True)
    centre = _run(system, x, n, False)
    columns = []
    for j in range(2):
        step = np.zeros(2)
        step[j] = FD_STEP
        plus = _run(system, x + step, n, False).end
        minus = _run(system, x - step, n, False).end
        columns.append((plus - minus) / (2 * FD_STEP))
    return MapEvaluation(centre.points, np.column_stack(columns), centre.x_min, centre.x_max,
                         centre.contact_changes, centre.grazings)


def stroboscopic_map(system: GearSystem, x: np.ndarray, n: int = 1, jacobian: str | None = "auto") -> MapEvaluation:
    """Evaluate ``P^n(x)`` from ``tau = 0``, optionally with its Jacobian.

    Parameters
    ----------
    system : GearSystem
        Parameters, integrator and FMU.
    x : array_like
        ``(X, V)`` at ``tau = 0``.
    n : int
        Number of excitation periods.
    jacobian : {"auto", "fmu", "fd"} or None
        ``"fmu"``: product of the FMU's per-step Jacobian outputs; ``"fd"``:
        central differences of the map; ``"auto"``: the FMU's when it has
        them; None: no Jacobian.

    Returns
    -------
    MapEvaluation
    """
    _check_period(n)
    x = np.asarray(x, dtype=float)
    if x.shape != (2,) or not np.all(np.isfinite(x)):
        raise ValueError(f"state {x!r} is not allowed: two finite numbers (X, V)")
    method = None if jacobian is None else resolve_jacobian(system, jacobian)
    return evaluate_map(system, x, n, method)


def _check_period(n: int) -> None:
    if not (isinstance(n, (int, np.integer)) and 1 <= n <= MAX_PERIOD):
        raise ValueError(f"period = {n!r} is not allowed: a whole number from 1 to {MAX_PERIOD}")


def orbit_at(system: GearSystem, evaluation: MapEvaluation, period: int, residuals: tuple[float, ...],
             method: str) -> PeriodicOrbit:
    """A :class:`PeriodicOrbit` from the map evaluation at its fixed point."""
    return PeriodicOrbit(system.params, period, evaluation.points[:-1].copy(), evaluation.monodromy,
                         evaluation.x_min, evaluation.x_max, evaluation.contact_changes, evaluation.grazings,
                         tuple(residuals), method)


def refine_orbit(system: GearSystem, guess, period: int, *, tol: float = DEFAULT_TOLERANCE, max_iter: int = 40,
                 jacobian: str = "auto") -> PeriodicOrbit:
    """Newton shooting on ``P^n(x) = x`` to machine precision.

    Each iteration solves ``(M - I) dx = -(P^n(x) - x)`` with the monodromy
    ``M``; a step that does not reduce the residual is halved (up to 30
    times), which keeps Newton from jumping to another orbit when started
    from a rough guess. Iteration stops when the residual is a few ulps of
    the state or no longer decreases.

    Parameters
    ----------
    system : GearSystem
    guess : array_like
        Starting ``(X, V)`` at ``tau = 0``, e.g. the last Poincaré point of a run.
    period : int
        ``n``.
    tol : float
        The orbit is accepted when the final residual is below ``tol * (1 + |x|)``.
    max_iter : int
    jacobian : {"auto", "fmu", "fd"}

    Returns
    -------
    PeriodicOrbit
        With the residual sequence of the iterates in :attr:`PeriodicOrbit.residuals`.

    Raises
    ------
    ShootingError
        When the residual stays above ``tol``.
    """
    _check_period(period)
    method = resolve_jacobian(system, jacobian)
    x = np.asarray(guess, dtype=float)
    if x.shape != (2,) or not np.all(np.isfinite(x)):
        raise ValueError(f"guess {guess!r} is not allowed: two finite numbers (X, V)")
    evaluation = evaluate_map(system, x, period, method)
    residual = float(np.linalg.norm(evaluation.end - x))
    residuals = [residual]
    for _ in range(max_iter):
        if residual <= MACHINE_RESIDUAL * (1.0 + np.linalg.norm(x)):
            break
        try:
            dx = -np.linalg.solve(evaluation.monodromy - np.eye(2), evaluation.end - x)
        except np.linalg.LinAlgError:
            break  # a multiplier is exactly 1: not an isolated orbit
        accepted = False
        for _ in range(30):
            trial_x = x + dx
            try:
                trial = evaluate_map(system, trial_x, period, method)
            except FmuError:
                # a full Newton step can leave the FMU's state range (|X|, |V| <= 1e6) or start a
                # response that escapes it: not a better iterate, so the step is halved
                dx = 0.5 * dx
                continue
            trial_residual = float(np.linalg.norm(trial.end - trial_x))
            if trial_residual < residual:
                accepted = True
                break
            dx = 0.5 * dx
        if not accepted:
            break
        x, evaluation, residual = trial_x, trial, trial_residual
        residuals.append(residual)
    if not residual <= tol * (1.0 + np.linalg.norm(x)):
        raise ShootingError(f"Newton shooting for a period-{period} orbit did not converge: residual "
                            f"{residual:.3g} at (X, V) = ({x[0]:.6g}, {x[1]:.6g}) after {len(residuals) - 1} "
                            f"iterations (tolerance {tol:g})")
    return orbit_at(system, evaluation, period, tuple(residuals), method)


def orbit_from_run(system: GearSystem, lengths: OrbitSettings, x0: float = 0.0, v0: float = 0.0,
                   period: int | None = None, jacobian: str = "auto") -> PeriodicOrbit:
    """Refine the periodic orbit a brute-force run from ``(x0, v0)`` lands on.

    The run lasts ``lengths`` (transient and sampled periods) and Newton
    starts from its last Poincaré point. Without ``period`` the run is
    classified and its period used; with ``period`` and no transient
    (``lengths.n_transient = 0``) Newton starts from ``(x0, v0)`` itself, e.g. to
    refine an unstable orbit that a run would leave.

    Raises
    ------
    ShootingError
        When the run is not periodic, or Newton does not converge from its last Poincaré point.
    """
    if period is not None:
        _check_period(period)
        if lengths.n_transient == 0:
            return refine_orbit(system, (x0, v0), period, jacobian=jacobian)
        # the sampled window ends at tau = (n_transient + n_sample) T, a whole number of periods
        return refine_orbit(system, integrate_orbit(system, lengths, x0, v0).poincare[-1], period,
                            jacobian=jacobian)
    point = analyse_point(system, lengths, x0, v0)
    if not point.motion.period:
        raise ShootingError(f"the run from (X, V) = ({x0:g}, {v0:g}) is labelled {point.label}, not periodic: "
                            "give a period to refine anyway")
    return refine_orbit(system, point.orbit.poincare[-1], point.motion.period, jacobian=jacobian)
