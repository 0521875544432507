"""The seed study draws its figures on its worker processes (pysim.studies.study._draw through the engine):
a figure drawn in a forked worker must be the one drawn in the client, byte for byte."""

from __future__ import annotations

import numpy as np

from pysim.plots import figures as plots
from pysim.runs.engines import ProcessEngine
from pysim.studies.study import _draw


def test_figures_drawn_on_workers_equal_those_drawn_here(tmp_path):
    rng = np.random.default_rng(2)
    x0, v0 = np.linspace(-3.0, 3.0, 12), np.linspace(-2.0, 2.0, 10)
    impact = rng.choice(["I", "II", "III"], size=(10, 12))
    tasks = [(plots.impact_state_map, x0, v0, impact, tmp_path / f"worker_{k}.png", f"map {k}") for k in range(3)]
    engine = ProcessEngine(2)
    try:
        done = [i for i, _ in engine.imap(_draw, enumerate(tasks), total=len(tasks), chunk=1)]
    finally:
        engine.close()
    assert sorted(done) == [0, 1, 2]
    for k in range(3):
        _draw(plots.impact_state_map, x0, v0, impact, tmp_path / f"here_{k}.png", f"map {k}")
        assert (tmp_path / f"worker_{k}.png").read_bytes() == (tmp_path / f"here_{k}.png").read_bytes()
