"""The drivetrain figure: speeds, mesh force, contact, dynamic transmission error and its spectrum."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pysim.drivetrain.engines import RunResult  # noqa: E402
from pysim.drivetrain.parameters import DrivetrainParameters  # noqa: E402


def mesh_order_spectrum(x: np.ndarray, step: float, mesh_frequency: float) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of ``x`` (mean removed, Hann window) against mesh orders f / f_mesh.

    Parameters
    ----------
    x : numpy.ndarray
        Uniform samples.
    step : float
        Sample spacing (s).
    mesh_frequency : float
        Mesh frequency omega_h / (2 pi) (Hz).
    """
    window = np.hanning(len(x))
    amplitude = 2.0 * np.abs(np.fft.rfft((x - x.mean()) * window)) / window.sum()
    orders = np.fft.rfftfreq(len(x), step) / mesh_frequency
    return orders, amplitude


def drivetrain_figure(result: RunResult, params: DrivetrainParameters, path: Path, title: str) -> Path:
    """Write the five-panel figure of a run to ``path`` (PNG)."""
    g = params.gear
    t_ms = result.time * 1e3
    fig, ax = plt.subplots(5, 1, figsize=(9, 12), constrained_layout=True)
    ax[0].plot(t_ms, result["gear.w1"], label="gear 1, w1")
    ax[0].plot(t_ms, result["gear.w2"] * g.rb2 / g.rb1, label="gear 2, w2 rb2/rb1")
    ax[0].plot(t_ms, result["shaft.wL"] * g.rb2 / g.rb1, label="load, wL rb2/rb1")
    ax[0].set_ylabel("speed (rad/s)")
    ax[0].legend(loc="best", fontsize="small")
    ax[1].plot(t_ms, result["gear.Fmesh"] * 1e-3)
    ax[1].set_ylabel("mesh force Fmesh (kN)")
    ax[2].step(t_ms, result["gear.contact"], where="post")
    ax[2].set_yticks([-1, 0, 1], ["back", "separated", "drive"])
    ax[2].set_ylabel("contact")
    ax[3].plot(t_ms, result["gear.x"] * 1e6)
    for level in (g.bh, -g.bh):
        ax[3].axhline(level * 1e6, color="grey", lw=0.8, ls="--")
    ax[3].set_ylabel("DTE x (um)")
    ax[3].set_xlabel("time (ms)")
    step = float(np.median(np.diff(result.time)))
    orders, amp = mesh_order_spectrum(result["gear.x"], step, g.omega_h / (2 * np.pi))
    keep = orders <= 6
    ax[4].semilogy(orders[keep], np.maximum(amp[keep], 1e-16) * 1e6)
    ax[4].set_xlabel("mesh order f / f_mesh")
    ax[4].set_ylabel("DTE amplitude (um)")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
