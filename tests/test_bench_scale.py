"""The scale-out benchmark's client-intake measurement (pysim.studies.bench_scale.client_rate) runs on the
chart's own writer: a change of that writer's signature once broke `make bench` while every test passed.

Oracle: the cells it wrote, read back through xarray, hold the one record it wrote into each of them.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from pysim.studies.bench_scale import client_rate


def test_client_rate_fills_every_cell_of_a_chart_file(tmp_path):
    rate = client_rate(tmp_path, cells=300)
    assert rate > 0
    with xr.open_dataset(tmp_path / "rate.nc") as ds:
        assert ds["Omega"].size == 100 and ds["zeta"].size == 3
        assert np.all(ds["period"].values == 1)
        np.testing.assert_array_equal(ds["lle"].values, np.full((3, 100), -0.01))
