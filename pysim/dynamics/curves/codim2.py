"""Codimension-two test functions along a curve, and where each changes sign.

Each test function is continuous along the curve and changes sign at one kind of codimension-two point:

* on a fold curve: **cusp**, where the curve turns back in the parameter plane (the component of its
  parameter tangent along the previous point's changes sign: at a cusp ``(dq1, dq2)/ds`` vanishes, the
  normal form's quadratic coefficient is zero); **fold-flip**, a second multiplier at -1 (``det(M + I)``);
  **1:1 resonance**, both multipliers at +1 (``det M - 1``);
* on a period-doubling curve: **fold-flip** (``det(M - I)``); **1:2 resonance**, both at -1 (``det M - 1``);
  **degenerate period doubling**, the flip normal-form coefficient (:func:`flip_coefficient`) through zero,
  where the doubling changes from super- to subcritical;
* on a fold or period-doubling curve: **grazing**, the orbit's extreme of ``X`` touching ``+-1``
  (:data:`pysim.dynamics.curves.problem.GRAZING_CONDITIONS`): the curve meets a grazing curve there;
* on any curve: a change of the number of contact crossings per orbit, a **grazing of a local extreme**
  (located by bisection on the count, :data:`LOCAL_GRAZING`);
* on a grazing curve: **fold** and **period doubling** (``det(M -+ I)``): the same meetings seen from the
  grazing curve.

The divergence of the vector field is ``-2 zeta``, so ``det M = exp(-2 zeta n T) < 1`` for ``zeta > 0``:
fold-flip (``det M = -1``) and both resonances (``det M = 1``) can only occur at ``zeta = 0`` in this model.
Their test functions are kept all the same, so a curve that reaches ``zeta = 0`` finds them.
"""

from __future__ import annotations

import numpy as np

from pysim.dynamics.continuation.events import grazing_functions
from pysim.dynamics.curves.problem import CurveProblem, Solution, monodromy_tests

#: Step along the critical eigenvector for the normal-form differences (the map's second and third
#: derivatives come from central differences of the FMU's monodromy at this distance).
NORMAL_FORM_STEP = 1e-3

CUSP = "cusp"
FOLD_FLIP = "fold-flip"
RESONANCE_1_1 = "1:1 resonance"
RESONANCE_1_2 = "1:2 resonance"
DEGENERATE_PD = "degenerate period doubling"
#: Not a test function: a change of the crossing count between two curve points (a local extreme of X
#: touches +-1), located by bisection on the count: the curve meets a grazing curve of a local extreme.
LOCAL_GRAZING = "grazing of a local extreme"


def flip_coefficient(problem: CurveProblem, solution: Solution, h: float = NORMAL_FORM_STEP) -> float:
    """The period-doubling normal-form coefficient, Richardson-extrapolated from steps ``h`` and ``h / 2``.

    The central differences of :func:`flip_coefficient_at` have an error ``O(h^2)``; ``(4 c(h/2) - c(h)) / 3``
    removes its leading term (measured near the degenerate doubling of the P2 curve: ``c(1e-3)`` and
    ``c(3e-4)`` differ by about 10 where ``c`` changes by 67 per 1e-4 of zeta).
    """
    return (4.0 * flip_coefficient_at(problem, solution, 0.5 * h) - flip_coefficient_at(problem, solution, h)) / 3.0


def flip_coefficient_at(problem: CurveProblem, solution: Solution, h: float) -> float:
    """The period-doubling normal-form coefficient ``c`` of ``P^n`` at a point with a multiplier -1.

    ``c = <p, C(q, q, q) + 3 B(q, (I - A)^-1 B(q, q))> / 6`` (Kuznetsov, Elements of Applied Bifurcation
    Theory, 3rd ed., eq. 5.44 for maps), ``A = M``, ``A q = -q``, ``A^T p = -p``, ``<p, q> = 1``, ``|q| = 1``;
    ``B`` and ``C`` from central differences of the monodromy along ``q`` and ``w``. ``c > 0``: supercritical
    (a stable period-2n orbit is born beside the one that loses stability), ``c < 0``: subcritical.
    """
    a = solution.ev.monodromy
    values, vectors = np.linalg.eig(a)
    q = np.real(vectors[:, int(np.argmin(np.abs(values + 1.0)))])
    q = q / np.linalg.norm(q)
    values_t, vectors_t = np.linalg.eig(a.T)
    p = np.real(vectors_t[:, int(np.argmin(np.abs(values_t + 1.0)))])
    if p @ q == 0:
        return float("nan")  # no left eigenvector pairs with q (a Jordan block): no coefficient
    p = p / (p @ q)
    x, q_params = solution.u[:2], solution.u[2:]

    def monodromy_at(y: np.ndarray) -> np.ndarray:
        return problem.map(np.array([*y, *q_params])).monodromy

    def along(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return monodromy_at(x + h * direction), monodromy_at(x - h * direction)

    plus_q, minus_q = along(q)
    b_qq = (plus_q - minus_q) @ q / (2 * h)
    c_qqq = (plus_q - 2 * a + minus_q) @ q / h ** 2
    w = np.linalg.solve(np.eye(2) - a, b_qq)
    norm_w = float(np.linalg.norm(w))
    if norm_w > 0:
        plus_w, minus_w = along(w / norm_w)
        b_qw = norm_w * (plus_w - minus_w) @ q / (2 * h)
    else:
        b_qw = np.zeros(2)
    return float(p @ (c_qqq + 3.0 * b_qw)) / 6.0


def test_values(problem: CurveProblem, solution: Solution, reference_tangent: np.ndarray | None) -> dict[str, float]:
    """Every codimension-two test function of the curve's kind at one curve point.

    ``reference_tangent`` is the parameter part of the tangent at the previous point (the cusp test's
    direction); None at a curve's first point (no cusp test there).
    """
    kind = problem.spec.kind
    fold, flip = monodromy_tests(solution.ev.monodromy)
    det_minus_one = float(np.linalg.det(solution.ev.monodromy)) - 1.0
    tests: dict[str, float] = {}
    if kind == "fold":
        if reference_tangent is not None:
            tests[CUSP] = float(solution.tangent[2:] @ reference_tangent)
        tests[FOLD_FLIP] = flip
        tests[RESONANCE_1_1] = det_minus_one
    elif kind == "period-doubling":
        tests[FOLD_FLIP] = fold
        tests[RESONANCE_1_2] = det_minus_one
        tests[DEGENERATE_PD] = flip_coefficient(problem, solution)
    else:
        tests["fold"] = fold
        tests["period-doubling"] = flip
    if kind != "grazing":
        for name, value in grazing_functions(solution.ev.x_min, solution.ev.x_max).items():
            tests[f"grazing ({name})"] = value
    return tests
