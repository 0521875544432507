"""Criticality of a period doubling: super- or subcritical, two independent ways.

At a period doubling of a period-``n`` orbit ``x*`` the second iterate ``F = P^{2n}`` has the multiplier
``+1`` with eigenvector ``q`` (the ``-1`` eigenvector of ``P^n``, ``|q| = 1``) and left eigenvector ``p``
(``p . q = 1``). On its centre manifold ``F`` is ``s -> s + kappa s^3 + ...`` (no ``s^2`` term: ``P^n`` maps
``s`` to ``-s``). Its period-2 points (the period-``2n`` orbit) solve ``(mu_F(p) - 1) + kappa s^2 = 0``, so they
exist where ``mu_F > 1``, where the period-``n`` orbit is unstable, exactly when ``kappa < 0``:

* **normal-form coefficient** (:func:`normal_form_coefficient`): Kuznetsov's
  ``kappa = <p, C(q, q, q) + 3 B(q, h2)> / 6``, ``(A - I) h2 = <p, B(q, q)> q - B(q, q)``, ``<p, h2> = 0``, with
  ``A = DF`` the FMU's monodromy and ``B``, ``C`` its first and second central differences along ``q``;
* **check from map values only** (:func:`reduced_coefficient`): the Lyapunov-Schmidt reduction
  ``g(s) = p . (F(x) - x)``, ``x = x* + s q + t(s) r`` (``r`` perpendicular to ``q``, ``t`` solving
  ``r . (F(x) - x) = 0``), whose ``s^3`` coefficient is the same ``kappa``;
* **direction of the doubled branch** (:func:`branch_side`, from the continued branches): supercritical when
  the period-``2n`` branch born there lies on the side where the period-``n`` orbit is unstable.

``kappa < 0``: supercritical (the period-``2n`` orbit is born stable on the unstable side); ``kappa > 0``:
subcritical (it is born unstable on the side where the period-``n`` orbit is still stable).
"""

from __future__ import annotations

import math

import numpy as np

from pysim.dynamics.shooting import evaluate_map
from pysim.system import GearSystem

#: Criticalities as branch files show them.
CRITICALITIES = ("supercritical", "subcritical", "degenerate")
#: ``|kappa|`` below this (with ``|q| = 1``) is a degenerate period doubling: the cubic term does not decide.
DEGENERATE_KAPPA = 1e-6
#: Step along ``q`` of the central differences of the monodromy.
MONODROMY_FD_STEP = 1e-3
#: Smallest ``s`` of the reduction's fit (``s = +-h, +-2h``).
REDUCTION_STEP = 3e-5


def criticality_of(kappa: float) -> str:
    """``"supercritical"`` for ``kappa < 0``, ``"subcritical"`` for ``kappa > 0``, ``"degenerate"`` near 0 or NaN."""
    if not math.isfinite(kappa) or abs(kappa) <= DEGENERATE_KAPPA:
        return "degenerate"
    return "supercritical" if kappa < 0 else "subcritical"


def _centre_vectors(monodromy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Right eigenvector ``q`` (unit) and left eigenvector ``p`` (``p . q = 1``) of the multiplier nearest +1."""
    values, right = np.linalg.eig(monodromy)
    k = int(np.argmin(np.abs(values - 1.0)))
    q = np.real(right[:, k])
    q = q / np.linalg.norm(q)
    values_t, left = np.linalg.eig(monodromy.T)
    p = np.real(left[:, int(np.argmin(np.abs(values_t - 1.0)))])
    return q, p / (p @ q)


def normal_form_coefficient(system: GearSystem, x_star, n: int, method: str = "auto",
                            step: float = MONODROMY_FD_STEP) -> float:
    """``kappa`` of ``P^{2n}`` at a period doubling of the period-``n`` orbit through ``x_star`` (``system`` at
    the doubling), from the FMU's monodromy and its central differences along ``q``.

    Parameters
    ----------
    system : GearSystem
        The system at the period doubling.
    x_star : array_like
        A point of the period-``n`` orbit.
    n : int
        Its period.
    method : {"auto", "fmu", "fd"}
        Monodromy from the FMU's Jacobian outputs or central differences of the map.
    step : float
        Step along ``q``.
    """
    x = np.asarray(x_star, dtype=float)

    def jac(y: np.ndarray) -> np.ndarray:
        return evaluate_map(system, y, 2 * n, method).monodromy

    a = jac(x)
    q, p = _centre_vectors(a)
    plus, minus = jac(x + step * q), jac(x - step * q)
    b_q = (plus - minus) / (2 * step)  # B(q, .)
    bqq = b_q @ q
    cqqq = (plus - 2 * a + minus) @ q / step ** 2
    rhs = (p @ bqq) * q - bqq
    h2 = np.linalg.lstsq(np.vstack((a - np.eye(2), p)), np.concatenate((rhs, [0.0])), rcond=None)[0]
    return float(p @ (cqqq + 3 * b_q @ h2) / 6.0)


def reduced_coefficient(system: GearSystem, x_star, n: int, step: float = REDUCTION_STEP) -> float:
    """The same ``kappa`` from map values only: the ``s^3`` coefficient of the Lyapunov-Schmidt reduction.

    The eigenvectors come from central differences of the map (step 1e-6), the range equation is solved by
    a chord iteration, and ``kappa`` from the odd part of ``g`` at ``s = h, 2h``:
    ``kappa = (o(2h) - 2 o(h)) / (6 h^3)``.
    """
    x = np.asarray(x_star, dtype=float)

    def f(y: np.ndarray) -> np.ndarray:
        return evaluate_map(system, y, 2 * n, None).end - y

    h_fd = 1e-6
    a = np.column_stack([(f(x + h_fd * e) - f(x - h_fd * e)) / (2 * h_fd) for e in np.eye(2)]) + np.eye(2)
    q, p = _centre_vectors(a)
    r = np.array([-q[1], q[0]])
    slope = r @ (a - np.eye(2)) @ r

    def g(s: float) -> float:
        t = 0.0
        for _ in range(50):
            value = f(x + s * q + t * r)
            phi = r @ value
            if abs(phi) < 1e-15:
                break
            t -= phi / slope
        return float(p @ f(x + s * q + t * r))

    def odd(s: float) -> float:
        return 0.5 * (g(s) - g(-s))

    return (odd(2 * step) - 2 * odd(step)) / (6 * step ** 3)


def branch_side(unstable_side: float, doubled_side: float) -> str:
    """Criticality from the branches: the doubled branch on the side where the period-``n`` orbit is unstable
    (both given as the sign of ``value - value at the doubling``) is supercritical; 0 gives ``"degenerate"``."""
    if unstable_side == 0 or doubled_side == 0:
        return "degenerate"
    return "supercritical" if np.sign(unstable_side) == np.sign(doubled_side) else "subcritical"
