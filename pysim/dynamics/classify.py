"""Evidence-based motion classification from Poincaré sequences.

A label is only given when the evidence supports it; everything else is
``'unresolved'`` with a reason.  The rules are:

``'P<n>'``
    The smallest period ``n`` (Poincaré points repeat after ``n`` excitation
    periods within ``rel_tol * scale``) is the same in both halves of the
    sampled window, holds across the whole window, and the largest Lyapunov
    exponent (LLE), if supplied, is not clearly positive (``<= lle_tol``).
    Each half must hold ``min_repeats`` repetitions of a period for it to be
    tested, so with ``N`` points only periods up to
    ``N // (2 * min_repeats)`` can be recognised (``N >= 4 * max_period`` for
    the default ``min_repeats = 2``); the reason says when this caps
    ``max_period``.
``'chaos'``
    No period, ``LLE > lle_tol`` and 0-1 test ``K > k_chaos`` (0.8).
``'quasi-periodic'``
    No period, ``|LLE| <= lle_tol`` and ``K < k_regular`` (0.2).
``'unbounded'``
    Not a verdict on Poincaré points: the run itself left the FMU's state range
    (:func:`unbounded`); see :mod:`pysim.dynamics.analysis`.

Aperiodic labels additionally require a stationary window: the centroids and
RMS sizes of the two halves may differ by at most ``drift_tol`` (10 %) of the
window's RMS size for quasi-periodic motion, and ``chaos_drift_tol`` (50 %)
for chaos.  A slowly converging transient has an LLE estimate close to zero
and a small ``K`` (the drift anti-correlates ``D_c`` with the lag), so
without the check it would pass for quasi-periodic motion.  Chaos gets the
looser bound because its halves differ by sampling alone: over 20 windows of
512 points within one long chaotic run of the gear model, the drift had a
median of about 0.1 and a 90th percentile of 0.12-0.38 (Omega = 0.85, 1.22,
1.5, 1.6), while a slow transient cannot show a clearly positive LLE.

The LLE is per unit dimensionless time of the flow.  ``lle_tol`` (default
1e-3) must exceed the finite-time error of the caller's LLE estimate (roughly
``1 / total integration time``) and stay well below the damping ratio, since
a stable periodic orbit of the damped gear has ``LLE ~ -zeta``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

#: Smallest attractor size used to scale the period tolerance, so that a
#: fixed point (zero spread) still gets a finite, non-zero tolerance.
SCALE_FLOOR = 1e-3

#: Fewest points the 0-1 test accepts: its correlation uses N // 10 lags.
MIN_01_POINTS = 30

#: Label of a run whose response grew out of the FMU's state range (no attractor to classify).
UNBOUNDED = "unbounded"
#: Motion categories by code, as charts store them (a period is stored beside ``periodic``).
MOTION_TYPES = ("periodic", "quasi-periodic", "chaos", "unresolved", UNBOUNDED)


@dataclass(frozen=True)
class Classification:
    """Outcome of :func:`classify`.

    Attributes
    ----------
    label : str
        ``'P1'``, ``'P2'``, ..., ``'quasi-periodic'``, ``'chaos'``,
        ``'unresolved'`` or ``'unbounded'``.
    period : int or None
        Detected period (in excitation periods), when both halves agree.
    lle : float or None
        Largest Lyapunov exponent supplied by the caller.
    k01 : float or None
        0-1 test statistic ``K``; only computed when no period was found.
    reason : str
        Short statement of the evidence behind the label.
    """

    label: str
    period: int | None
    lle: float | None
    k01: float | None
    reason: str


def _as_points(points: np.ndarray) -> np.ndarray:
    """Validate a Poincaré sequence as a finite ``(N, d)`` float array."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim == 1:
        pts = pts[:, None]
    if pts.ndim != 2 or pts.shape[0] < 2:
        raise ValueError(f"points must have shape (N, d) with N >= 2, got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ValueError("points contain non-finite values")
    return pts


def _spread(pts: np.ndarray) -> float:
    """Attractor size: the largest coordinate range of the points."""
    # each coordinate's range along a contiguous row: reducing the (N, d) array over N costs four times
    # as much (its rows of d values taken one by one); maxima and minima are exact either way
    coordinates = np.ascontiguousarray(pts.T)
    return float((coordinates.max(axis=1) - coordinates.min(axis=1)).max())


def _tolerance(pts: np.ndarray, rel_tol: float, scale: float | None, abs_tol: float | None = None) -> float:
    """Absolute distance under which two Poincaré points count as equal."""
    return abs_tol if abs_tol is not None else rel_tol * max(_spread(pts), scale or 0.0, SCALE_FLOOR)


def _repeats_with(pts: np.ndarray, n: int, tol: float) -> bool:
    """Whether every point matches the point ``n`` samples later within ``tol``."""
    return bool(np.all(np.linalg.norm(pts[n:] - pts[:-n], axis=1) <= tol))


def detect_period(points: np.ndarray, *, rel_tol: float = 1e-6, max_period: int = 64,
                  scale: float | None = None, abs_tol: float | None = None) -> int | None:
    """Smallest period of a Poincaré sequence.

    Parameters
    ----------
    points : numpy.ndarray
        Shape ``(N, d)``, consecutive Poincaré points.
    rel_tol : float
        Points are equal when closer (Euclidean) than ``rel_tol * s`` with
        ``s = max(spread of the points, scale, SCALE_FLOOR)``.
    max_period : int
        Largest period tried.  Periods that do not repeat at least twice in
        the window (``n > N // 2``) are never tried.
    scale : float, optional
        Size of the attractor known to the caller (e.g. the orbit's X range),
        so that a period-1 orbit, whose Poincaré points have no spread, is
        judged on the orbit's scale rather than on ``SCALE_FLOOR``.
    abs_tol : float, optional
        An absolute tolerance to use instead of ``rel_tol * s``.

    Returns
    -------
    int or None
        The smallest ``n <= max_period`` with ``|p[i + n] - p[i]| <= tol``
        for all ``i``, or ``None``.
    """
    pts = _as_points(points)
    return _smallest_period(pts, _tolerance(pts, rel_tol, scale, abs_tol), max_period)


def _smallest_period(pts: np.ndarray, tol: float, max_period: int) -> int | None:
    """:func:`detect_period` of validated points with the tolerance given."""
    n_max = min(max_period, len(pts) // 2)
    # a period must first of all bring the first point back: one vectorised distance per n rules out
    # almost every n before the whole sequence is compared (the same distances the full check takes)
    returns = np.linalg.norm(pts[1:n_max + 1] - pts[0], axis=1) <= tol
    for n in np.flatnonzero(returns) + 1:
        if _repeats_with(pts, int(n), tol):
            return int(n)
    return None


@dataclass(frozen=True)
class _Layout:
    """What the 0-1 test's sums take of a series of ``N`` values but its values: the positions summed and
    the lags' constants for ``n_cut`` lags. Formed once per ``(N, n_cut)`` (:func:`_layout`), since every
    cell of a chart has the same ``N`` and forming them costs as much as the sums.

    Attributes
    ----------
    k : numpy.ndarray
        ``0 .. N - 1`` (float): the weights of the products' second sums.
    k_tail : numpy.ndarray
        ``N - 1, N - 2, .., N - n_cut``: ``k`` of the last ``n_cut`` products, last first.
    remaining : numpy.ndarray
        ``N - j`` for ``j = 0 .. n_cut`` (float, one row).
    lag_at, head_at, end_at : numpy.ndarray
        Flat positions of ``D[N - m + 1]``, ``D[n - m + 1]`` and ``D[N - n + 1]`` (:func:`_lag_sums`) in the
        arrays of the ends and of the starts, for every ``0 <= m < n <= n_cut``.
    sums_at : numpy.ndarray
        Flat positions of those ``(n, m)`` in the ``(n_cut, n_cut)`` lag sums.
    window_end, window_start, windows_at : numpy.ndarray
        The prefix sums whose difference is each window's sum (:func:`_displacement_less_oscillation`),
        and the flat positions of the windows ``r < n`` in their ``(n_cut, n_cut)`` array.
    counts : numpy.ndarray
        ``N - n``, ``n = 1 .. n_cut``: the windows of ``n`` samples (float).
    lag_c : numpy.ndarray
        The lags ``1 .. n_cut`` less their mean.
    lag_norm : numpy.float64
        The norm of ``lag_c``.
    """

    k: np.ndarray
    k_tail: np.ndarray
    remaining: np.ndarray
    lag_at: np.ndarray
    head_at: np.ndarray
    end_at: np.ndarray
    sums_at: np.ndarray
    window_end: np.ndarray
    window_start: np.ndarray
    windows_at: np.ndarray
    counts: np.ndarray
    lag_c: np.ndarray
    lag_norm: np.float64


@functools.lru_cache(maxsize=16)
def _layout(n_pts: int, n_cut: int) -> _Layout:
    """The :class:`_Layout` of ``n_pts`` values and ``n_cut`` lags (its arrays read-only: they are shared)."""
    k = np.arange(n_pts, dtype=float)
    n, m = np.nonzero(np.arange(n_cut)[None, :] < np.arange(1, n_cut + 1)[:, None])  # row n - 1, column m
    n += 1
    lags = np.arange(1, n_cut + 1, dtype=float)
    lag_c = lags - lags.mean()
    layout = _Layout(
        k=k, k_tail=k[n_pts - n_cut:][::-1].copy(), remaining=(n_pts - np.arange(n_cut + 1.0))[None, :],
        lag_at=m * (n_cut + 1) + m, head_at=m * (n_cut + 2) + n - m + 1, end_at=m * (n_cut + 1) + n,
        sums_at=(n - 1) * n_cut + m, window_end=np.minimum(n_pts - n + 1 + m, n_pts), window_start=1 + m,
        windows_at=(n - 1) * n_cut + m, counts=n_pts - lags, lag_c=lag_c, lag_norm=np.sqrt((lag_c**2).sum()))
    for value in vars(layout).values():
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    return layout


def _row_correlation(layout: _Layout, d: np.ndarray) -> np.ndarray:
    """Correlation of each row of ``d`` with the lags ``1 .. n_cut``; 0 for (numerically) flat rows."""
    d_c = d - d.mean(axis=1, keepdims=True)
    norm = layout.lag_norm * np.sqrt((d_c**2).sum(axis=1))
    # A flat D_c (e.g. a constant input, where D_c = 0 up to round-off) is
    # bounded motion; correlating round-off with the lags would be noise.
    # (each row's range and largest |D| from its maximum and minimum: two passes, not four)
    high, low = d.max(axis=1), d.min(axis=1)
    flat = high - low <= 1e-9 * np.maximum(np.maximum(np.abs(high), np.abs(low)), 1.0)
    corr = np.where(flat, 0.0, (d_c @ layout.lag_c) / np.where(norm > 0.0, norm, 1.0))
    return corr


def _lag_sums(phi: np.ndarray, n_cut: int) -> np.ndarray:
    """``S[n - 1, m] = sum_t sum_k phi[k] phi[k + m]`` over the windows of ``n`` samples, ``0 <= m < n <= n_cut``.

    The translation variables' increment over the window ``t + 1 .. t + n`` is
    ``sum_k phi[k] e^{i k c}``, so its squared modulus is
    ``sum_m (2 - [m = 0]) cos(m c) sum_k phi[k] phi[k + m]`` with both ``k`` and
    ``k + m`` in the window: the sums over the windows do not depend on ``c``.
    With ``q[k] = phi[k] phi[k + m]`` and ``D[i] = sum_{k <= i - 2} (i - 1 - k) q[k]`` (the
    prefix sum of the prefix sums), ``S = D[N - m + 1] - D[n - m + 1] - D[N - n + 1]``.
    Only ``D`` near both ends is needed: its first ``n_cut + 2`` values from the first
    ``q``, and ``D[N - j + 1] = (N - j) sum_{k < N - j} q[k] - sum_{k < N - j} k q[k]``
    from the whole sums less the last ``j`` terms, so the cost is two passes over the
    lagged products (no prefix sum along them).
    """
    n_pts = phi.size
    layout = _layout(n_pts, n_cut)
    padded = np.zeros(n_pts + n_cut)
    padded[:n_pts] = phi
    # row m of the view is padded[m : m + N]: a strided view, no copy
    lagged = np.ndarray((n_cut, n_pts), buffer=padded, strides=(padded.itemsize, padded.itemsize))
    products = phi[None, :] * lagged  # row m: phi[k] phi[k + m], zero where k + m >= N
    # D[i] for i = 0 .. n_cut + 1 (the windows' starts)
    head = np.zeros((n_cut, n_cut + 2))
    np.cumsum(np.cumsum(products[:, :n_cut], axis=1), axis=1, out=head[:, 2:])
    # D[N - j + 1] for j = 0 .. n_cut (the windows' ends), from the sums without the last j terms
    tail = products[:, n_pts - n_cut:][:, ::-1]  # q[N - 1], q[N - 2], ...
    dropped = np.zeros((2, n_cut, n_cut + 1))  # the last j terms of both sums
    np.cumsum(tail, axis=1, out=dropped[0, :, 1:])
    np.cumsum(tail * layout.k_tail, axis=1, out=dropped[1, :, 1:])
    below0 = products.sum(axis=1)[:, None] - dropped[0]
    below1 = (products @ layout.k)[:, None] - dropped[1]
    end = (layout.remaining * below0 - below1).ravel()
    sums = np.zeros(n_cut * n_cut)
    sums[layout.sums_at] = end[layout.lag_at] - head.ravel()[layout.head_at] - end[layout.end_at]
    return sums.reshape(n_cut, n_cut)


@dataclass(frozen=True)
class _Waves:
    """``e^{i m c}`` for the lags ``m < n_cut``, one row per frequency ``c``, and what the 0-1 test's sums
    take of it: functions of the frequencies alone, formed once for a seed's (:func:`_seeded_waves`).

    Attributes
    ----------
    cos, sin : numpy.ndarray
        ``cos(m c)``, ``sin(m c)``, shape ``(n_c, n_cut)``.
    weighted_cos : numpy.ndarray
        ``(2 - [m = 0]) cos(m c)``: the lag sums' factors (:func:`_lag_sums`).
    g_re, g_im : numpy.ndarray
        ``G_n = sum_{s < n} e^{i s c}`` for ``n = 1 .. n_cut``.
    """

    cos: np.ndarray
    sin: np.ndarray
    weighted_cos: np.ndarray
    g_re: np.ndarray
    g_im: np.ndarray

    @classmethod
    def of(cls, c: np.ndarray, n_cut: int) -> _Waves:
        m = np.arange(n_cut)
        angle = np.outer(c, m)
        cos, sin = np.cos(angle), np.sin(angle)
        return cls(cos, sin, cos * np.where(m == 0, 1.0, 2.0), np.cumsum(cos, axis=1), np.cumsum(sin, axis=1))

    @property
    def n_cut(self) -> int:
        return self.cos.shape[1]


@functools.lru_cache(maxsize=16)
def _seeded_waves(seed: int, n_c: int, n_cut: int) -> _Waves:
    """The :class:`_Waves` of the 0-1 test's frequencies ``c`` for a seed (drawn once: a generator and the
    cosines cost more than the test's sums); its arrays read-only, since they are shared."""
    c = np.random.default_rng(seed).uniform(np.pi / 5.0, 4.0 * np.pi / 5.0, n_c)
    waves = _Waves.of(c, n_cut)
    for value in vars(waves).values():
        value.flags.writeable = False
    return waves


def _displacement_less_oscillation(phi: np.ndarray, waves: _Waves) -> np.ndarray:
    """``D_c(n) = M_c(n) - mean(phi)^2 (1 - cos n c) / (1 - cos c)`` for ``n = 1 .. n_cut`` and each ``c``
    (one row per ``c``, the frequencies of ``waves``), ``M_c(n) = mean_t |z_c[t + n] - z_c[t]|^2`` with
    ``z_c = cumsum(phi_j e^{i j c})``.

    With ``phi = mu + psi`` the increment of ``z_c`` is ``mu E + Z``, ``E`` that of ``cumsum(e^{i j c})``
    and ``Z`` that of ``cumsum(psi_j e^{i j c})``. ``|E|^2 = (1 - cos n c) / (1 - cos c)`` for every
    window, so the oscillation term is ``mu^2 |E|^2`` exactly and ``D = mean |Z|^2 + 2 mu mean Re(E* Z)``:
    the first from the lag sums of ``psi`` (:func:`_lag_sums`), the second from ``E* Z = conj(G_n)
    sum_{r < n} psi[t + 1 + r] e^{i r c}`` (``G_n = sum_{s < n} e^{i s c}``), whose sum over the windows
    needs only prefix sums of ``psi``. Nothing of size ``mu^2`` is formed, so a regular orbit far from
    ``X = 0``, where ``D`` is a small remainder of ``M``, keeps its digits.
    """
    n_pts, n_cut = phi.size, waves.n_cut
    layout = _layout(n_pts, n_cut)
    mu = phi.mean()
    psi = phi - mu
    squares = waves.weighted_cos @ _lag_sums(psi, n_cut).T
    prefix = np.zeros(n_pts + 1)
    np.cumsum(psi, out=prefix[1:])
    # windows[n - 1, r]: the sum of psi[t + 1 + r] over the windows, r < n (0 beyond)
    windows = np.zeros(n_cut * n_cut)
    windows[layout.windows_at] = prefix[layout.window_end] - prefix[layout.window_start]
    windows = windows.reshape(n_cut, n_cut)
    # Re(conj(G_n) F) with G_n = sum_{s < n} e^{i s c} and F = sum_{r < n} e^{i r c} windows[n, r]
    cross = 2.0 * mu * (waves.g_re * (waves.cos @ windows.T) + waves.g_im * (waves.sin @ windows.T))
    return (squares + cross) / layout.counts


def zero_one_test(x: np.ndarray, *, seed: int = 0, n_c: int = 100) -> float:
    """Gottwald–Melbourne 0-1 test for chaos (correlation method).

    Parameters
    ----------
    x : numpy.ndarray
        1-D observable sampled once per excitation period (at least 30 values).
    seed : int
        Seed of ``numpy.random.default_rng`` drawing the frequencies ``c``.
    n_c : int
        Number of frequencies ``c``, uniform in ``(pi/5, 4 pi/5)``.

    Returns
    -------
    float
        Median over ``c`` of ``K_c``: near 1 for chaos, near 0 for regular
        (periodic or quasi-periodic) motion.

    Notes
    -----
    For each ``c`` the translation variables ``p + i q = cumsum(x_j e^{i j c})``
    give the mean-square displacement ``M_c(n)``, ``n <= N / 10``; the
    oscillatory term ``mean(x)^2 (1 - cos nc) / (1 - cos c)`` is subtracted and
    ``K_c`` is the correlation of the result with ``n`` (Gottwald & Melbourne,
    SIAM J. Appl. Dyn. Syst. 8, 2009).
    """
    phi = np.asarray(x, dtype=float).ravel()
    if phi.size < MIN_01_POINTS or not np.isfinite(phi).all():
        raise ValueError(f"zero_one_test needs >= {MIN_01_POINTS} finite values, got {phi.size}")
    n_cut = phi.size // 10
    d = _displacement_less_oscillation(phi, _seeded_waves(seed, n_c, n_cut))
    return float(np.median(_row_correlation(_layout(phi.size, n_cut), d)))


def _halves(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The window of two consecutive equal halves and the halves (views); an odd leading point (most
    transient) is dropped."""
    half = len(pts) // 2
    tail = pts[len(pts) - 2 * half:]
    return tail, tail[:half], tail[half:]


def unbounded(reason: str) -> Classification:
    """The label of a run that left the FMU's state range, with the FMU's account of where."""
    return Classification(UNBOUNDED, None, None, None, reason)


def _unresolved(reason: str, lle: float | None, k01: float | None = None, period: int | None = None) -> Classification:
    """An ``'unresolved'`` result carrying whatever evidence was gathered."""
    return Classification("unresolved", period, lle, k01, reason)


def _periodic(n: int, pts: np.ndarray, tol: float, lle: float | None, lle_tol: float, note: str) -> Classification:
    """Label for a period found in both halves, after the remaining consistency checks."""
    if not _repeats_with(pts, n, tol):
        return _unresolved(f"period {n} in each half but not across them (orbit drifts){note}", lle)
    if lle is not None and lle > lle_tol:
        return _unresolved(f"points repeat with period {n} but LLE = {lle:.3g} > {lle_tol:g}: conflicting evidence{note}",
                           lle, period=n)
    lle_text = "LLE not supplied" if lle is None else f"LLE = {lle:.3g} consistent"
    return Classification(f"P{n}", n, lle, None,
                          f"period {n} in both halves of {len(pts)} points (tol {tol:.2g}); {lle_text}{note}")


def _drift(first: np.ndarray, second: np.ndarray, whole: np.ndarray) -> float:
    """Non-stationarity of a window ``whole`` (``first`` and ``second`` one after the other): shift of
    centroid or RMS size between halves.

    Both are relative to the RMS size of the whole window.  A converging
    transient changes at least one of them (a spiral its size, a monotone
    approach its centroid), while recurrent motion leaves both unchanged up to
    sampling noise.
    """
    def rms(p: np.ndarray, centroid: np.ndarray) -> float:
        return float(np.sqrt(((p - centroid) ** 2).sum(axis=1).mean()))

    # each centroid once (a mean over the rows of an (N, 2) array costs as much as the rest)
    centre1, centre2 = first.mean(axis=0), second.mean(axis=0)
    shift = float(np.linalg.norm(centre1 - centre2))
    size_change = abs(rms(first, centre1) - rms(second, centre2))
    return max(shift, size_change) / max(rms(whole, whole.mean(axis=0)), np.finfo(float).tiny)


def _aperiodic(halves: tuple[np.ndarray, np.ndarray, np.ndarray], lle: float | None, lle_tol: float,
               thresholds: tuple[float, float, float], seed: int, note: str) -> Classification:
    """Label for a window without a period (the window and its halves, :func:`_halves`): needs a stationary
    window, the LLE and the 0-1 test."""
    k_chaos, k_regular, drift_tol, chaos_drift_tol = thresholds
    tail, first, second = halves
    k = zero_one_test(tail[:, 0], seed=seed)
    head = f"no period found; K = {k:.3f}"
    drift = _drift(first, second, tail)
    chaotic = lle is not None and lle > lle_tol and k > k_chaos
    allowed = chaos_drift_tol if chaotic else drift_tol
    if drift > allowed:
        return _unresolved(f"{head}; the halves' centroid or size differ by {100 * drift:.0f} % of the size "
                           f"(> {100 * allowed:.0f} %): transient or non-stationary motion{note}", lle, k)
    if lle is None:
        return _unresolved(f"{head}; LLE not supplied, so chaos or quasi-periodicity cannot be declared{note}", None, k)
    if chaotic:
        return Classification("chaos", None, lle, k, f"{head} > {k_chaos}; LLE = {lle:.3g} > {lle_tol:g}; "
                                                     f"halves differ by {100 * drift:.0f} %{note}")
    if abs(lle) <= lle_tol and k < k_regular:
        return Classification("quasi-periodic", None, lle, k, f"{head} < {k_regular}; |LLE| = {abs(lle):.3g} <= {lle_tol:g}{note}")
    if lle < -lle_tol:
        why = "LLE < 0: stable motion, so a transient not yet died out or a period beyond the tested range"
    else:
        why = "LLE and K do not agree on chaos or quasi-periodicity"
    return _unresolved(f"{head}; LLE = {lle:.3g}; {why}{note}", lle, k)


def classify(points: np.ndarray, lle: float | None, *, rel_tol: float = 1e-6, max_period: int = 64,
             lle_tol: float = 1e-3, seed: int = 0, scale: float | None = None, k_chaos: float = 0.8,
             k_regular: float = 0.2, drift_tol: float = 0.1, chaos_drift_tol: float = 0.5,
             min_repeats: int = 2) -> Classification:
    """Classify the motion behind a Poincaré sequence (see the module docstring).

    Parameters
    ----------
    points : numpy.ndarray
        Shape ``(N, d)``: the sampled (post-transient) Poincaré points, e.g.
        ``(X, V)`` at ``tau = n T``.  The 0-1 test uses column 0.
    lle : float or None
        Largest Lyapunov exponent per unit dimensionless time, or ``None``.
    rel_tol, scale : float
        Period tolerance, as in :func:`detect_period` (the scale is taken over
        the whole window so that both halves are judged alike).
    max_period : int
        Largest period recognised.
    lle_tol : float
        ``|LLE| <= lle_tol`` counts as zero, ``LLE > lle_tol`` as positive.
    seed : int
        Seed of the 0-1 test.
    k_chaos, k_regular : float
        0-1 test thresholds for chaos and for regular motion.
    drift_tol, chaos_drift_tol : float
        Largest relative change of centroid or RMS size between the halves
        for which an aperiodic window counts as stationary (quasi-periodic,
        chaotic).
    min_repeats : int
        Repetitions of a period each half must contain for it to be tested.

    Returns
    -------
    Classification
        Label, period, evidence and reason.
    """
    pts = _as_points(points)
    tail, first, second = halves = _halves(pts)
    testable = min(max_period, len(first) // min_repeats)
    if testable < 1:
        raise ValueError(f"{len(pts)} points are too few: each half needs {min_repeats} repetitions of a period")
    note = "" if testable == max_period else (
        f" (only periods <= {testable} testable with {len(pts)} points; "
        f"{2 * min_repeats * max_period} needed for {max_period})")
    # each half judged on the whole window's scale: as detect_period(half, scale=max(spread of the
    # window, scale)) would, whose own spread never exceeds the window's
    tol = _tolerance(tail, rel_tol, scale)
    p1 = _smallest_period(first, tol, testable)
    p2 = _smallest_period(second, tol, testable)
    if p1 is not None and p1 == p2:
        return _periodic(p1, tail, tol, lle, lle_tol, note)
    if p1 != p2:
        return _unresolved(f"halves disagree (first: {_describe(p1)}, second: {_describe(p2)}): "
                           f"transient not died out or tolerance too tight{note}", lle)
    return _aperiodic(halves, lle, lle_tol, (k_chaos, k_regular, drift_tol, chaos_drift_tol), seed, note)


def _describe(period: int | None) -> str:
    """Human-readable period of one half."""
    return "no period" if period is None else f"P{period}"
