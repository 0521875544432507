"""Tests of the Poincaré-sequence motion classifier."""

from __future__ import annotations

import numpy as np
import pytest

from pysim.dynamics.classify import _displacement_less_oscillation, _Waves, classify, detect_period, zero_one_test

N_POINTS = 512


def _periodic_points(period: int, n_points: int = N_POINTS, noise: float = 0.0, seed: int = 1) -> np.ndarray:
    """``period`` distinct random points repeated, optionally with Gaussian noise."""
    rng = np.random.default_rng(seed)
    cycle = rng.uniform(-2.0, 2.0, size=(period, 2))
    pts = np.tile(cycle, (n_points // period + 1, 1))[:n_points]
    return pts + noise * rng.standard_normal(pts.shape)


def _logistic_points(n_points: int = N_POINTS, x0: float = 0.3) -> np.ndarray:
    """Delay pairs (x_n, x_{n+1}) of the fully chaotic logistic map."""
    x = np.empty(n_points + 1)
    x[0] = x0
    for i in range(n_points):
        x[i + 1] = 4.0 * x[i] * (1.0 - x[i])
    return np.column_stack((x[:-1], x[1:]))


def _rotation_points(n_points: int = N_POINTS) -> np.ndarray:
    """Irrational rotation by sqrt(2) turns: quasi-periodic."""
    angle = 2.0 * np.pi * np.arange(n_points) * np.sqrt(2.0)
    return np.column_stack((np.cos(angle), np.sin(angle)))


def _transient_points(n_points: int = N_POINTS, ratio: float = 0.999) -> np.ndarray:
    """Spiral converging geometrically to the fixed point (1, 0)."""
    n = np.arange(n_points)
    radius = ratio**n
    return np.column_stack((1.0 + radius * np.cos(0.3 * n), radius * np.sin(0.3 * n)))


@pytest.mark.parametrize("period", range(1, 9))
def test_exact_periodic_orbits(period: int) -> None:
    pts = _periodic_points(period)
    assert detect_period(pts) == period
    result = classify(pts, lle=-0.02)
    assert result.label == f"P{period}"
    assert result.period == period


@pytest.mark.parametrize("period", range(1, 9))
def test_noisy_periodic_orbits(period: int) -> None:
    # 1e-9 noise against the tolerance 1e-6 * scale: scale = orbit X range 4
    # (needed for P1, whose Poincaré points have no spread).
    pts = _periodic_points(period, noise=1e-9)
    result = classify(pts, lle=-0.02, scale=4.0)
    assert result.label == f"P{period}", result.reason


def test_noisy_fixed_point_needs_the_orbit_scale() -> None:
    pts = _periodic_points(1, noise=1e-9)
    # Spread ~1e-8 falls under SCALE_FLOOR: tolerance 1e-9 is below the noise.
    assert detect_period(pts) is None
    assert detect_period(pts, scale=4.0) == 1


def test_period_not_a_multiple_is_rejected() -> None:
    pts = _periodic_points(4)
    pts[300] += 1e-3
    assert detect_period(pts) is None


def test_long_period_beyond_max_period_is_not_detected() -> None:
    assert detect_period(_periodic_points(9), max_period=8) is None


def test_logistic_map_is_chaos() -> None:
    pts = _logistic_points()
    k = zero_one_test(pts[:, 0])
    assert k > 0.95
    result = classify(pts, lle=np.log(2.0))
    assert result.label == "chaos", result.reason
    assert result.k01 == pytest.approx(k)


def test_logistic_map_without_lle_is_unresolved() -> None:
    result = classify(_logistic_points(), lle=None)
    assert result.label == "unresolved"
    assert "LLE not supplied" in result.reason


def test_irrational_rotation_is_quasi_periodic() -> None:
    pts = _rotation_points()
    assert abs(zero_one_test(pts[:, 0])) < 0.1
    result = classify(pts, lle=0.0)
    assert result.label == "quasi-periodic", result.reason
    assert result.period is None


def test_chaotic_k_with_zero_lle_is_unresolved() -> None:
    result = classify(_logistic_points(), lle=0.0)
    assert result.label == "unresolved"


@pytest.mark.parametrize("lle", [None, -1e-4, 0.0, -0.02])
def test_slow_transient_is_unresolved(lle: float | None) -> None:
    pts = _transient_points()
    assert detect_period(pts) is None
    result = classify(pts, lle=lle)
    assert result.label == "unresolved", result.reason


def test_transient_that_settles_in_the_second_half_is_unresolved() -> None:
    pts = _transient_points(ratio=0.9)
    result = classify(pts, lle=-0.02, scale=2.0)
    # Converged below tolerance only late: the halves disagree.
    assert result.label == "unresolved"
    assert "halves disagree" in result.reason


def test_periodic_points_with_positive_lle_is_unresolved() -> None:
    result = classify(_periodic_points(3), lle=0.05)
    assert result.label == "unresolved"
    assert result.period == 3
    assert "conflicting" in result.reason


def test_periodic_without_lle_is_labelled_and_says_so() -> None:
    result = classify(_periodic_points(2), lle=None)
    assert result.label == "P2"
    assert "LLE not supplied" in result.reason


def test_short_window_caps_the_testable_period() -> None:
    result = classify(_periodic_points(4, n_points=64), lle=-0.02)
    assert result.label == "P4"
    assert "only periods <= 16 testable" in result.reason


def test_halves_with_different_periods_are_unresolved() -> None:
    pts = np.vstack((_periodic_points(2, 256), _periodic_points(4, 256, seed=2)))
    result = classify(pts, lle=-0.02)
    assert result.label == "unresolved"
    assert "first: P2, second: P4" in result.reason


def test_zero_one_test_is_deterministic_for_a_seed() -> None:
    x = _logistic_points()[:, 0]
    assert zero_one_test(x, seed=7) == zero_one_test(x, seed=7)
    assert zero_one_test(x, seed=7) != zero_one_test(x, seed=8)


def test_zero_one_test_of_constant_is_zero() -> None:
    assert zero_one_test(np.full(200, 0.7)) == 0.0


def test_zero_one_test_rejects_short_input() -> None:
    with pytest.raises(ValueError):
        zero_one_test(np.arange(10.0))


def _stretched_second_half(pts: np.ndarray, factor: float) -> np.ndarray:
    """Scale the second half about the window's centroid: a size change between halves."""
    out = pts.copy()
    centre = pts.mean(axis=0)
    half = len(pts) // 2
    out[half:] = centre + factor * (pts[half:] - centre)
    return out


def test_chaos_tolerates_sampling_drift_between_halves() -> None:
    # halves of a genuinely chaotic window differ by ~10-40 % by sampling alone
    pts = _stretched_second_half(_logistic_points(), 1.3)
    assert classify(pts, lle=np.log(2.0)).label == "chaos"


def test_large_drift_is_unresolved_even_with_chaotic_evidence() -> None:
    pts = _stretched_second_half(_logistic_points(), 3.0)
    result = classify(pts, lle=np.log(2.0))
    assert result.label == "unresolved"
    assert "differ by" in result.reason


def test_quasi_periodic_keeps_the_strict_drift_bound() -> None:
    pts = _stretched_second_half(_rotation_points(), 1.3)
    result = classify(pts, lle=0.0)
    assert result.label == "unresolved", result.reason


def _displacement_by_definition(x: np.ndarray, c: float, n_cut: int) -> np.ndarray:
    """Gottwald & Melbourne's D_c(n) = M_c(n) - mean(x)^2 (1 - cos nc) / (1 - cos c), n = 1 .. n_cut, straight
    from the translation variables p + i q = cumsum(x_j e^{i j c}) and M_c(n) = mean over j of
    |(p + i q)[j + n] - (p + i q)[j]|^2, in long double (the oracle of the classifier's closed form)."""
    x, c = x.astype(np.longdouble), np.longdouble(c)
    j = np.arange(1, x.size + 1, dtype=np.longdouble)
    p, q = np.cumsum(x * np.cos(j * c)), np.cumsum(x * np.sin(j * c))
    lags = np.arange(1, n_cut + 1, dtype=np.longdouble)
    m = np.array([np.mean((p[n:] - p[:-n]) ** 2 + (q[n:] - q[:-n]) ** 2) for n in range(1, n_cut + 1)])
    return m - x.mean() ** 2 * (1 - np.cos(lags * c)) / (1 - np.cos(c))


def _zero_one_by_definition(x: np.ndarray, seed: int = 0, n_c: int = 100) -> float:
    """The 0-1 test's K from the definition (same frequencies c as zero_one_test's seed)."""
    c = np.random.default_rng(seed).uniform(np.pi / 5.0, 4.0 * np.pi / 5.0, n_c)
    lags = np.arange(1, x.size // 10 + 1, dtype=np.longdouble)
    k = []
    for ci in c:
        d = _displacement_by_definition(x, ci, x.size // 10)
        lc, dc = lags - lags.mean(), d - d.mean()
        k.append(float((lc * dc).sum() / np.sqrt((lc ** 2).sum() * (dc ** 2).sum())))
    return float(np.median(k))


def _series(kind: str, n: int, rng: np.random.Generator) -> np.ndarray:
    j = np.arange(n)
    if kind == "noise":
        return rng.normal(size=n) + rng.uniform(-3.0, 3.0)
    if kind == "quasi-periodic":
        return 2.5 + np.sin(0.7 * j) + 0.3 * np.sin(np.sqrt(2.0) * j)
    if kind == "regular far from 0":  # D is a remainder of M a million times smaller
        return 3.0 + 1e-3 * np.sin(0.7 * j) + 1e-4 * np.sin(np.sqrt(2.0) * j)
    return _logistic_points(n, x0=rng.uniform(0.1, 0.9))[:, 0] + 1.5


KINDS = ["noise", "quasi-periodic", "regular far from 0", "logistic"]


@pytest.mark.parametrize("kind", KINDS)
def test_displacement_matches_its_definition(kind: str) -> None:
    rng = np.random.default_rng(5)
    for n in (30, 97, 512, 1031):
        x = _series(kind, n, rng)
        c = rng.uniform(np.pi / 5.0, 4.0 * np.pi / 5.0, 7)
        got = _displacement_less_oscillation(x, _Waves.of(c, n // 10))
        want = np.array([_displacement_by_definition(x, ci, n // 10) for ci in c], dtype=float)
        # 1e-10 of D: measured up to 2.5e-11 on the regular series far from 0 (the FFT of the paths, which the
        # classifier used before, 2.4e-10 there) and 1e-13 on the others
        assert np.abs(got - want).max() <= 1e-10 * np.abs(want).max(), kind


@pytest.mark.parametrize("kind, verdict", [("noise", 1.0), ("quasi-periodic", 0.0), ("regular far from 0", 0.0),
                                           ("logistic", 1.0)])
def test_zero_one_test_matches_its_definition(kind: str, verdict: float) -> None:
    x = _series(kind, 512, np.random.default_rng(11))
    k = zero_one_test(x)
    assert k == pytest.approx(_zero_one_by_definition(x), abs=1e-10)
    assert abs(k - verdict) < 0.1


def _smallest_period_by_definition(pts: np.ndarray, tol: float, max_period: int) -> int | None:
    for n in range(1, min(max_period, len(pts) // 2) + 1):
        if all(np.linalg.norm(pts[i + n] - pts[i]) <= tol for i in range(len(pts) - n)):
            return n
    return None


def test_detect_period_is_the_smallest_period_by_definition() -> None:
    # sequences that return to their first point at several n without being periodic there (the first-point
    # filter must not decide alone), periods hidden behind noise at the tolerance, and aperiodic ones
    rng = np.random.default_rng(3)
    found = set()
    for trial in range(60):
        period = int(rng.integers(1, 9))
        pts = _periodic_points(period, 80, seed=trial)
        if trial % 3 == 1:
            pts[int(rng.integers(period + 1, 80))] += 1e-3  # breaks the period somewhere after the start
        if trial % 3 == 2:
            pts += 6e-7 * rng.standard_normal(pts.shape)  # pair distances up to about the tolerance
        tol = 1e-6 * 4.0
        got = detect_period(pts, abs_tol=tol, max_period=20)
        assert got == _smallest_period_by_definition(pts, tol, 20)
        found.add(got)
    assert None in found and len(found) > 4
