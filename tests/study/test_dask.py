"""A real local Dask cluster (2 worker processes) runs a sweep: same summary as serial."""

from __future__ import annotations

import pytest

from railwear.study.pipeline import run_study
from railwear.study.runners import DaskRunner, SerialRunner
from railwear.study.studyfile import loads_study

from .test_pipeline import stable
from .test_studyfile import MINIMAL

distributed = pytest.importorskip("distributed")

STUDY = MINIMAL.replace("levels = 3", "levels = 5") + """
[evaluator]
fail_cases = [{ superelevation_m = 0.12, gauge_m = 1.46 }]
"""


def test_dask_local_cluster_sweep(tmp_path):
    spec = loads_study(STUDY)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        runner = DaskRunner(spec.evaluator, cluster.scheduler_address)
        with distributed.Client(cluster) as client:
            s = run_study(spec, tmp_path / "dask", runner=runner, progress=False)
            # the work really ran on the two worker processes
            assert len(client.scheduler_info()["workers"]) == 2
    assert s["runner"]["runner"] == "dask"
    assert s["n_failed"] == 1  # a failing case on a Dask worker is recorded, the rest runs
    assert "analytic test failure requested" in s["failed_cases"][0]["error"]
    ref = run_study(spec, tmp_path / "serial", runner=SerialRunner(spec.evaluator),
                    progress=False)
    assert stable(s) == stable(ref)
