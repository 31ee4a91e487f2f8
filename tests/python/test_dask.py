"""abbsim.dask on a real LocalCluster of 2 worker processes (issue 15).

Cross-method: the distributed results equal the local ones bit for bit for several
chunkings. Faults: a worker process killed while a map runs is rescheduled and the call still
returns the identical result.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

import abbsim

distributed = pytest.importorskip("distributed")
import abbsim.dask  # noqa: E402  (needs distributed)

P3 = abbsim.Params.paper().replace(omega_ratio=3.0)
PHI = np.radians(np.arange(0.0, 360.0, 60.0))


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    )
    c = distributed.Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()


def _starts(k: int) -> np.ndarray:
    rng = np.random.default_rng(5)
    return np.array([abbsim.state_from_paper(P3, phi=rng.uniform(0, 2 * np.pi, 2)) for _ in range(k)])


@pytest.mark.parametrize("chunk", [1, 4, 7, 64])
def test_cross_method_dask_ensemble_equals_local(client: Any, chunk: int) -> None:
    y0 = _starts(10)
    local = abbsim.ensemble(P3, y0, t_end=0.1, store_times=[0.05])
    assert abbsim.dask.ensemble(P3, y0, t_end=0.1, store_times=[0.05], chunk=chunk, client=client) == local


def test_cross_method_dask_ensemble_of_params_equals_local(client: Any) -> None:
    ps = [P3.replace(mass_ratio=m) for m in (0.008, 0.01, 0.012)]
    local = abbsim.ensemble(params=ps, t_end=0.05)
    assert abbsim.dask.ensemble(params=ps, t_end=0.05, chunk=2, client=client) == local


@pytest.mark.parametrize("chunk", [1, 5, 36])
def test_cross_method_dask_basin_equals_local(client: Any, chunk: int) -> None:
    kw: dict[str, Any] = dict(x=("phi_1", PHI), y=("phi_2", PHI), t_end=0.1)
    local = abbsim.basin_map(P3, **kw)
    assert abbsim.dask.basin_map(P3, chunk=chunk, client=client, **kw) == local


def test_cross_method_dask_friction_run_ups_equal_local(client: Any) -> None:
    # ball friction (issue 24) and a run-up travel to the workers with the other options
    p = P3.replace(mu_static=0.01, mu_kinetic=0.008)
    spin = abbsim.Spin.ramp(2.0 * p.omega0, 3.0 * p.omega0, 0.05)
    y0 = _starts(5)
    local = abbsim.ensemble(p, y0, t_end=0.1, spin=spin)
    assert abbsim.dask.ensemble(p, y0, t_end=0.1, spin=spin, chunk=2, client=client) == local
    kw: dict[str, Any] = dict(x=("phi_1", PHI[:3]), y=("phi_2", PHI[:2]), t_end=0.1, spin=spin)
    assert abbsim.dask.basin_map(p, chunk=4, client=client, **kw) == abbsim.basin_map(p, **kw)


@pytest.mark.parametrize("chunks", [(1, 1), (3, 4), (64, 64)])
def test_cross_method_dask_stability_map_equals_local(client: Any, chunks: tuple[int, int]) -> None:
    x = ("omega_ratio", np.linspace(0.5, 4.0, 15))
    y = ("mass_ratio", np.linspace(-0.002, 0.03, 7))  # the first row is out of domain: failed cells
    local = abbsim.stability_map(abbsim.Params.paper(), x, y)
    assert local.failures > 0 and local.boundary
    got = abbsim.dask.stability_map(abbsim.Params.paper(), x, y, chunks=chunks, client=client)
    assert got == local


def test_faults_a_killed_worker_does_not_change_the_result(client: Any) -> None:
    kw: dict[str, Any] = dict(x=("phi_1", PHI), y=("phi_2", PHI[:4]), t_end=1.0)
    local = abbsim.basin_map(P3, **kw)
    futures: list[Any] = []
    box: dict[str, Any] = {}

    def submit_and_kill() -> None:
        # wait until a task runs on some worker, then kill that worker's process
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline:
            busy = [w for w, keys in client.processing().items() if keys]
            if busy and any(f.status == "pending" for f in futures):
                box["killed"] = busy[0]
                try:
                    client.run(os._exit, 1, workers=[busy[0]])
                except Exception as exc:  # the worker dies before it can answer
                    box["run"] = exc
                return
            time.sleep(0.01)

    import threading

    original = client.submit

    def recording_submit(*a: Any, **k: Any) -> Any:
        f = original(*a, **k)
        futures.append(f)
        if len(futures) == 1:
            threading.Thread(target=submit_and_kill, daemon=True).start()
        return f

    client.submit = recording_submit  # type: ignore[method-assign]
    try:
        got = abbsim.dask.basin_map(P3, chunk=2, client=client, **kw)
    finally:
        client.submit = original  # type: ignore[method-assign]
    assert "killed" in box, "no worker was killed while the map ran"
    assert got == local
    client.wait_for_workers(2, timeout=60)


def test_no_client_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    def none() -> Any:
        raise ValueError("No clients found")

    monkeypatch.setattr(distributed, "get_client", none)
    with pytest.raises(RuntimeError, match="no Dask client"):
        abbsim.dask.ensemble(P3, _starts(1), t_end=0.01)


def test_stability_map_to_xarray_has_labelled_axes() -> None:
    xr = pytest.importorskip("xarray")
    m = abbsim.stability_map(abbsim.Params.paper(), ("omega_ratio", [1.0, 3.0]), ("mass_ratio", [0.01, 0.02]))
    ds = m.to_xarray()
    assert isinstance(ds, xr.Dataset) and ds["verdict"].dims == ("mass_ratio", "omega_ratio")
    assert ds["verdict"].sel(omega_ratio=3.0, mass_ratio=0.01).item() == "stable"
