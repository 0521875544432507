"""Figures: bifurcation diagrams, phase portraits, Poincaré maps, spectra, impact maps.

Every function takes computed data (never runs the FMU) and writes one file;
the format follows the file suffix (``.png`` by default, ``.pdf`` on request).
All quantities are dimensionless (``X = x / b_h``, ``tau = omega_n t``).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap, to_hex  # noqa: E402


LABEL_COLOURS = {
    "P1": "#1f77b4", "P2": "#2ca02c", "P3": "#d62728", "P4": "#9467bd", "P5": "#8c564b", "P6": "#e377c2",
    "P8": "#17becf", "chaos": "#000000", "quasi-periodic": "#ff7f0e", "unresolved": "#7f7f7f",
    "unbounded": "#ff00ff",
}
IMPACT_COLOURS = {"III": "#000000", "II": "#9a9a9a", "I": "#ffffff", "no-contact": "#f0c000", "unbounded": "#ff00ff"}
SYMBOL = {"Omega": r"$\Omega_h$", "zeta": r"$\zeta$", "Fm": r"$\bar F_m$", "Fah": r"$F_{ah}$", "a": "$a$",
          "b": "$b$", "eps": r"$\varepsilon$", "phi": r"$\phi_h$ (rad)"}


#: Motion labels other than periods, in the order a legend lists them after the periods.
OTHER_LABELS = ("quasi-periodic", "chaos", "unresolved", "unbounded")


def label_order(labels) -> list[str]:
    """The distinct labels as a legend lists them: periods by number (P2 before P10), then
    :data:`OTHER_LABELS`, then anything else alphabetically."""
    present = set(labels)
    periods = sorted((lab for lab in present if lab[:1] == "P" and lab[1:].isdigit()), key=lambda lab: int(lab[1:]))
    others = [lab for lab in OTHER_LABELS if lab in present]
    return periods + others + sorted(present - set(periods) - set(others))


#: Colours of cells not computed and of the figure background: no label or overlay may look like them.
BACKGROUND_COLOURS = ("#ffffff",)
#: Candidates for labels without a colour of their own and for overlays (qualitative maps, many hues).
_CANDIDATES = tuple(dict.fromkeys(to_hex(c) for name in ("tab20", "tab20b", "tab20c", "Set1", "Dark2", "Set3", "Accent")
                                  for c in plt.get_cmap(name).colors))


def lab(colours) -> np.ndarray:
    """CIELAB (D65) coordinates of sRGB colours: Euclidean distances there (CIE76 Delta E) are perceptual."""
    rgb = np.array([matplotlib.colors.to_rgb(c) for c in colours], dtype=float)
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = linear @ np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]).T
    xyz = xyz / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.column_stack((116 * f[:, 1] - 16, 500 * (f[:, 0] - f[:, 1]), 200 * (f[:, 1] - f[:, 2])))


def _farthest(taken: list[str], exclude=()) -> str:
    """The candidate colour farthest (CIE76) from every colour in ``taken``."""
    candidates = [c for c in _CANDIDATES if c not in taken and c not in exclude]
    if not taken:
        return candidates[0]
    distance = np.linalg.norm(lab(candidates)[:, None, :] - lab(taken)[None, :, :], axis=2).min(axis=1)
    return candidates[int(np.argmax(distance))]


def label_colours(names: list[str]) -> dict[str, str]:
    """A colour per name: the shared :data:`LABEL_COLOURS`, and for names without one (P9, P10, P16, ...) the
    candidate farthest in CIELAB from the colours of the other names present (and the background), chosen in
    the order given, so the periods that appear together are told apart."""
    out = {name: LABEL_COLOURS[name] for name in names if name in LABEL_COLOURS}
    for name in names:
        if name not in out:
            out[name] = _farthest([*out.values(), *BACKGROUND_COLOURS])
    return {name: out[name] for name in names}


def overlay_colours(used, n: int) -> list[str]:
    """``n`` colours for lines drawn over a map, each far (CIELAB) from every colour in ``used`` and from each
    other, so an overlay never looks like a label."""
    taken, out = [*used, *BACKGROUND_COLOURS], []
    for _ in range(n):
        colour = _farthest(taken)
        out.append(colour)
        taken.append(colour)
    return out


def axis_label(name: str) -> str:
    """The axis label of a model parameter (its symbol; the dimensionless ones say so)."""
    symbol = SYMBOL.get(name, name)
    return symbol if name == "phi" else f"{symbol} (dimensionless)"


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    return path


def bifurcation(values: np.ndarray, clouds: list[np.ndarray], labels: list[str], lle: np.ndarray, param: str,
                path: Path, title: str = "") -> Path:
    """Poincaré X against the swept parameter, coloured by label, with the LLE below.

    Parameters
    ----------
    values : array
        Parameter value per cloud.
    clouds : list of (n, 2) arrays
        Poincaré points ``(X, V)`` per value.
    labels : list of str
        Motion label per value.
    lle : array
        Largest Lyapunov exponent per value.
    param : str
        Parameter name (axis label).
    """
    fig, (ax, ax_lle) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    order = np.argsort(values)
    by_label: dict[str, tuple[list, list]] = {}
    for idx in order:
        xs, ys = by_label.setdefault(labels[idx], ([], []))
        xs.append(np.full(len(clouds[idx]), values[idx]))
        ys.append(clouds[idx][:, 0])
    # one artist per label rather than one per parameter value
    names = label_order(by_label)
    colours = label_colours(names)
    for lab, (xs, ys) in by_label.items():
        ax.plot(np.concatenate(xs), np.concatenate(ys), ".", color=colours[lab], ms=0.8, mew=0)
    handles = [plt.Line2D([], [], ls="", marker="s", color=colours[lab], label=lab) for lab in names]
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="label")
    ax.set_ylabel("Poincaré $X$ at $\\tau = nT$ (dimensionless)")
    ax.set_title(title)
    lle = np.asarray(lle, dtype=float)
    ax_lle.plot(np.asarray(values)[order], lle[order], "-", lw=0.7, color="k")
    if not np.isfinite(lle).any():
        ax_lle.text(0.5, 0.5, "no LLE in these results (e.g. fmpy's Model Exchange run has no tangent outputs)",
                    transform=ax_lle.transAxes, ha="center", va="center", fontsize=8)
    ax_lle.axhline(0.0, color="r", lw=0.5)
    ax_lle.set_ylabel("LLE (1/$\\tau$)")
    ax_lle.set_xlabel(f"{SYMBOL.get(param, param)} (dimensionless)" if param != "phi" else SYMBOL["phi"])
    return _save(fig, path)


def phase_portrait(x: np.ndarray, v: np.ndarray, poincare: np.ndarray, path: Path, title: str = "") -> Path:
    """Phase trajectory ``(X, V)`` with its Poincaré points."""
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    _phase_axes(ax, x, v, poincare, title)
    return _save(fig, path)


def _phase_axes(ax, x, v, poincare, title):
    ax.plot(x, v, lw=0.5, color="#1f77b4")
    ax.plot(poincare[:, 0], poincare[:, 1], "o", ms=3, color="#d62728", label="Poincaré points")
    for edge in (-1.0, 1.0):
        ax.axvline(edge, color="0.6", lw=0.6, ls="--")
    ax.set_xlabel("$X = x/b_h$")
    ax.set_ylabel("$\\dot X = dX/d\\tau$")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="upper left")


def poincare_map(poincare: np.ndarray, path: Path, title: str = "") -> Path:
    """Poincaré section ``(X_n, V_n)`` at ``tau = nT``."""
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    _poincare_axes(ax, poincare, title)
    return _save(fig, path)


def _poincare_axes(ax, poincare, title):
    ax.plot(poincare[:, 0], poincare[:, 1], ".", ms=2.5, color="k")
    ax.set_xlabel("$X_n$")
    ax.set_ylabel("$\\dot X_n$")
    ax.set_title(title)


def amplitude_spectrum(t: np.ndarray, x: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided FFT amplitude of ``X - mean`` with frequencies in units of ``Omega``.

    The window spans a whole number of excitation periods, so the lines at
    ``n Omega / m`` fall on FFT bins without leakage.
    """
    n = len(x) - 1  # the last sample closes the window
    dt = t[1] - t[0]
    amp = np.abs(np.fft.rfft(x[:n] - x[:n].mean())) * 2.0 / n
    freq = np.fft.rfftfreq(n, dt) * 2.0 * np.pi / omega
    return freq, amp


def spectrum(t: np.ndarray, x: np.ndarray, omega: float, path: Path, title: str = "", max_harmonic: float = 4.0) -> Path:
    """FFT amplitude spectrum with the frequency axis in units of ``Omega``."""
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    _spectrum_axes(ax, t, x, omega, title, max_harmonic)
    return _save(fig, path)


def _spectrum_axes(ax, t, x, omega, title, max_harmonic):
    freq, amp = amplitude_spectrum(t, x, omega)
    keep = freq <= max_harmonic
    ax.semilogy(freq[keep], np.maximum(amp[keep], 1e-12), lw=0.7, color="k")
    ax.set_xlabel("frequency / $\\Omega_h$")
    ax.set_ylabel("amplitude of $X$")
    ax.set_ylim(bottom=max(1e-8, amp[keep].max() * 1e-8) if amp[keep].size else 1e-8)
    ax.set_title(title)


def time_history(t: np.ndarray, x: np.ndarray, path: Path, title: str = "") -> Path:
    """``X(tau)`` with the backlash edges marked."""
    fig, ax = plt.subplots(figsize=(8, 3.2))
    ax.plot(t, x, lw=0.6, color="k")
    for edge in (-1.0, 1.0):
        ax.axhline(edge, color="0.6", lw=0.6, ls="--")
    ax.set_xlabel("$\\tau = \\omega_n t$")
    ax.set_ylabel("$X$")
    ax.set_title(title)
    return _save(fig, path)


def study_panel(t: np.ndarray, x: np.ndarray, v: np.ndarray, poincare: np.ndarray, omega: float, path: Path,
                title: str) -> Path:
    """Phase portrait with Poincaré points, Poincaré map and spectrum side by side."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.3))
    _phase_axes(axes[0], x, v, poincare, "phase portrait")
    _poincare_axes(axes[1], poincare, "Poincaré map")
    _spectrum_axes(axes[2], t, x, omega, "FFT spectrum", 4.0)
    fig.suptitle(title)
    return _save(fig, path)


def impact_state_map(x0: np.ndarray, v0: np.ndarray, impact: np.ndarray, path: Path, title: str = "") -> Path:
    """Impact type per initial condition (seed Fig. 7 colours: black III, grey II, white I)."""
    types = ["III", "II", "I", "no-contact"]
    codes = np.full(impact.shape, np.nan)
    for k, t in enumerate(types):
        codes[impact == t] = k
    fig, ax = plt.subplots(figsize=(6, 5))
    cmap = ListedColormap([IMPACT_COLOURS[t] for t in types])
    ax.pcolormesh(x0, v0, codes, cmap=cmap, vmin=-0.5, vmax=len(types) - 0.5, shading="nearest")
    handles = [plt.Rectangle((0, 0), 1, 1, facecolor=IMPACT_COLOURS[t], edgecolor="k",
                             label=f"Type {t}" if t != "no-contact" else t) for t in types]
    ax.legend(handles=handles, fontsize=7, loc="upper right")
    ax.set_xlabel("initial $X_0$")
    ax.set_ylabel("initial $\\dot X_0$")
    ax.set_title(title)
    return _save(fig, path)


def attractor_map(x0: np.ndarray, v0: np.ndarray, attractor: np.ndarray, names: list[str], path: Path,
                  title: str = "") -> Path:
    """Basins: which attractor each initial condition lands on."""
    fig, ax = plt.subplots(figsize=(6, 5))
    n = max(1, len(names))
    cmap = plt.get_cmap("tab10", n)
    data = np.where(attractor >= 0, attractor, np.nan)
    ax.pcolormesh(x0, v0, data, cmap=cmap, vmin=-0.5, vmax=n - 0.5, shading="nearest")
    handles = [plt.Rectangle((0, 0), 1, 1, facecolor=cmap(k), label=name) for k, name in enumerate(names)]
    ax.legend(handles=handles, fontsize=7, loc="upper right")
    ax.set_xlabel("initial $X_0$")
    ax.set_ylabel("initial $\\dot X_0$")
    ax.set_title(title)
    return _save(fig, path)
