"""examples/dask_dataset.py: a LocalCluster gives exactly the serial result."""

import pathlib
import runpy

import numpy as np
from conftest import require_module

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "dask_dataset.py"


def test_local_cluster_matches_serial():
    distributed_mod = require_module("dask.distributed")
    example = runpy.run_path(str(EXAMPLE))
    pipeline = example["rf"].Pipeline(example["CAMERA"], example["rf"].DepthMap("median"))
    cluster = distributed_mod.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with cluster, distributed_mod.Client(cluster) as client:
        distributed = example["run_distributed"](pipeline, 12, client)
    serial = example["run_serial"](pipeline, 12)
    assert distributed.shape == (12 * 8, 5)
    np.testing.assert_array_equal(distributed, serial)
    # Most people are unoccluded, so the median depth recovers their true z-depth.
    truth = np.vstack([example["make_frame"](i)[2] for i in range(12)])
    assert np.nanmedian(np.abs(serial[:, 1] - truth[:, 0]) / truth[:, 0]) < 1e-6  # float32 map
