"""abbsim on a Dask cluster: stability maps, ensembles and basin maps split into chunks.

Needs the optional extra ``pip install 'abbsim[dask]'`` (``dask[distributed]``; ``xarray`` for
``to_xarray``). Each chunk is one call of the Rust batch kernel (``abbsim.stability_map``,
``abbsim.ensemble``, ``abbsim.basin_map``) in a Dask task, with ``n_threads=1`` by default so
that a worker runs one task per thread and nothing is oversubscribed; the chunks are gathered
and assembled into the same result object as the local call, **bit for bit**, whatever the
chunking and the number of workers (every member and every cell is computed independently of
its neighbours). A worker lost in the middle of a call is rescheduled by Dask and the call
still returns the identical result.

Any ``distributed.Client`` works; ``client=None`` takes the default client of the session
(``distributed.get_client()``) and raises ``RuntimeError`` if there is none.

On one machine (a LocalCluster of processes, one thread each)::

    from distributed import Client, LocalCluster
    import abbsim, abbsim.dask
    with LocalCluster(n_workers=8, threads_per_worker=1, processes=True) as cluster, Client(cluster):
        p = abbsim.Params.paper().replace(omega_ratio=3.0)
        b = abbsim.dask.basin_map(p, x=("phi_1", xs), y=("phi_2", ys), t_end=5.0, chunk=512)

On a batch cluster with dask-jobqueue (SLURM here; PBS, SGE, LSF alike), every job one worker
process with one thread per core and ``n_threads=1`` per task::

    from dask_jobqueue import SLURMCluster
    cluster = SLURMCluster(cores=32, processes=32, memory="64GB", walltime="02:00:00")
    cluster.scale(jobs=10)                       # 320 workers
    client = Client(cluster)
    m = abbsim.dask.stability_map(p, x=("omega_ratio", ws), y=("mass_ratio", ms), chunks=(128, 128))

(abbsim must be installed in the workers' environment.) Memory: the client holds only the
assembled summaries; each task holds one chunk. Chunks below about 32 members of a 2 s run
(a few tens of milliseconds of work) are dominated by Dask's per-task overhead (see
``benches/python/ensemble_baseline.py``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Optional, Union

import numpy as _np
import numpy.typing as npt

from . import _abbsim, _checks
from . import _ensemble as _ens
from . import _maps
from ._abbsim import ParameterError, Params, System

__all__ = ["stability_map", "ensemble", "basin_map"]


def _client_type(client: Any) -> None:
    """TypeError unless ``client`` is None or a Dask client (anything with ``submit`` and
    ``gather``, as ``distributed.Client``), before any other check."""
    if client is None:
        return
    if not (callable(getattr(client, "submit", None)) and callable(getattr(client, "gather", None))):
        raise TypeError(
            f"invalid option `client` = {client!r}: must be a distributed.Client (or None for the "
            "session's default client)"
        )


def _client(client: Any) -> Any:
    try:
        import distributed
    except ImportError as exc:  # pragma: no cover - the extra is missing
        raise ImportError("abbsim.dask needs the optional extra: pip install 'abbsim[dask]'") from exc
    _client_type(client)
    if client is not None:
        return client
    try:
        return distributed.get_client()
    except ValueError:
        raise RuntimeError(
            "abbsim.dask: no Dask client; start one (distributed.Client(...)) or pass client="
        ) from None


def _size(name: str, v: object) -> int:
    i = _checks.integer(name, v)
    if i < 1:
        raise ParameterError(f"invalid option `{name}` = {v!r}: must be an integer >= 1")
    return i


def _gather(client: Any, futures: list[Any]) -> list[Any]:
    return list(client.gather(futures))


def ensemble(
    p: Optional[Union[Params, System]] = None,
    y0: Optional[npt.ArrayLike] = None,
    *,
    params: Optional[Sequence[Union[Params, System]]] = None,
    t_end: float,
    chunk: int = 256,
    client: Any = None,
    n_threads: int = 1,
    **options: Any,
) -> _ens.Ensemble:
    """``abbsim.ensemble`` split into tasks of ``chunk`` members (== the local call bit for bit).

    Parameters
    ----------
    p, y0, params, t_end, **options
        As for ``abbsim.ensemble`` (a Params or a System; method, tolerances, thresholds,
        ``samples``, ``store_times``).
    chunk : int
        Members per task.
    client : distributed.Client, optional
        Default: the session's default client.
    n_threads : int
        Threads of the kernel in each task (default 1: one task per worker thread).

    Returns
    -------
    Ensemble

    Raises
    ------
    TypeError
        ``client`` not a Dask client (``client`` is named), or an unknown keyword option.
    ParameterError
        Whatever the local call refuses (options, shapes, the memory cap of 1 GiB for all members), refused here on the client before any task is
        submitted.
    """
    _client_type(client)
    size = _size("chunk", chunk)
    plist, arr, k = _ens._members(p, y0, params)
    # every option and the memory of the whole ensemble checked here, on the client, as the
    # local call checks them: a bad request fails before any task is submitted
    checked = _ens._checked_options(_ens.ensemble, p, y0, params=params, t_end=t_end, n_threads=n_threads, **options)
    _ens._check_members(plist[0].ndof, k, checked["options"], checked["store"])
    c = _client(client)
    futures = []
    for a in range(0, k, size):
        b = min(a + size, k)
        ys = None if arr is None else arr[a:b]
        if params is None:
            f = c.submit(_ens.ensemble, plist[0], ys, t_end=t_end, n_threads=n_threads, pure=False, **options)
        else:
            ps = plist[a:b] if len(plist) == k else plist
            f = c.submit(_ens.ensemble, None, ys, params=ps, t_end=t_end, n_threads=n_threads, pure=False, **options)
        futures.append(f)
    if not futures:  # k = 0 cannot happen (_members needs a row), kept for clarity
        raise ParameterError("invalid option `y0`: no members")
    return _ens._concat(_gather(c, futures))


def basin_map(
    p: Union[Params, System],
    x: tuple[str, npt.ArrayLike],
    y: tuple[str, npt.ArrayLike],
    *,
    t_end: float,
    chunk: int = 256,
    client: Any = None,
    n_threads: int = 1,
    **options: Any,
) -> _ens.BasinMap:
    """``abbsim.basin_map`` split into tasks of ``chunk`` cells in row-major order (== the local
    call bit for bit). Each task generates its own starts; only the grid axes travel.

    Parameters
    ----------
    p, x, y, t_end, **options
        As for ``abbsim.basin_map`` (a Params or a System, with its coordinate names;
        ``y0``, method, tolerances, thresholds).
    chunk, client, n_threads
        As for ``abbsim.dask.ensemble``.

    Returns
    -------
    BasinMap

    Raises
    ------
    TypeError
        ``client`` not a Dask client (``client`` is named), or an unknown keyword option.
    ParameterError
        Whatever the local call refuses (axes, options, the memory cap of 1 GiB for the whole grid), refused here on the client before any task is
        submitted.
    """
    _client_type(client)
    size = _size("chunk", chunk)
    # the grid, every option and the memory of the whole map checked on the client first
    a = _ens._checked_options(_ens.basin_map, p, x, y, t_end=t_end, n_threads=n_threads, **options)
    xn, xs, yn, ys, _base = _ens._check_basin(_checks.system_or_params(p), a)
    c = _client(client)
    k = len(xs) * len(ys)
    futures = [
        c.submit(
            _ens.basin_map,
            p,
            (xn, xs),
            (yn, ys),
            t_end=t_end,
            n_threads=n_threads,
            _range=(a, min(a + size, k)),
            pure=False,
            **options,
        )
        for a in range(0, k, size)
    ]
    parts: list[_ens.BasinMap] = _gather(c, futures)
    first = parts[0]
    return _ens.BasinMap(
        x_name=first.x_name,
        y_name=first.y_name,
        x=first.x,
        y=first.y,
        y0=first.y0,
        ensemble=_ens._concat([b.ensemble for b in parts]),
    )


def _tile(
    p: Union[Params, System], xn: str, xs: _np.ndarray, yn: str, ys: _np.ndarray, method: str, n_threads: int
) -> _maps.StabilityMap:
    return _maps.stability_map(p, (xn, xs), (yn, ys), method, n_threads, boundary=False)


def stability_map(
    p: Union[Params, System],
    x: tuple[str, npt.ArrayLike],
    y: tuple[str, npt.ArrayLike],
    method: str = "fast",
    *,
    chunks: tuple[int, int] = (64, 64),
    client: Any = None,
    n_threads: int = 1,
    boundary: bool = True,
    rel_tol: float = 1e-6,
) -> _maps.StabilityMap:
    """``abbsim.stability_map`` filled in tiles of ``chunks = (rows, columns)`` cells on the
    cluster (== the local call bit for bit). The boundary is then traced on the client from the
    assembled map (bisection evaluations, with ``n_threads`` local threads).

    ``p`` is a ``Params`` (axes named by its fields and ratios) or a ``System`` (axes named by
    its quantities, ``"omega"`` in rad/s, ``"balancers[0].ball_mass"`` in kg, ``"rotor.K"``,
    ...: as ``abbsim.stability_map``); a System travels to the workers pickled.

    Returns
    -------
    StabilityMap

    Raises
    ------
    TypeError
        ``client`` not a Dask client (``client`` is named), or an unknown keyword option.
    ParameterError
        Whatever the local call refuses (names, non-monotonic or coupled axes, more than 50 million cells, method, threads), refused here on the client before any task is
        submitted.
    """
    _client_type(client)
    if not isinstance(chunks, (tuple, list)) or len(chunks) != 2:
        raise ParameterError(f"invalid option `chunks` = {chunks!r}: must be a pair (rows, columns)")
    cy, cx = _size("chunks[0]", chunks[0]), _size("chunks[1]", chunks[1])
    if not isinstance(p, (Params, System)):
        raise ParameterError(
            f"invalid option `p` of type {type(p).__name__}: must be abbsim.Params or abbsim.System"
        )
    xn, xs = _maps._axis("x", x)
    yn, ys = _maps._axis("y", y)
    if not isinstance(method, str):
        raise ParameterError(f"invalid option `method` = {method!r}: must be `fast` or `full`")
    threads = _size("n_threads", n_threads)
    tol = _checks.real("rel_tol", rel_tol)
    # the whole grid checked on the client as the local map checks it (names, monotonic axes,
    # coupled axes, the cell cap, method, threads) before any tile is submitted
    _abbsim._map_check(p, xn, xs, yn, ys, method, threads)
    c = _client(client)
    tiles = []
    for a in range(0, len(ys), cy):
        for b in range(0, len(xs), cx):
            f = c.submit(_tile, p, xn, xs[b : b + cx], yn, ys[a : a + cy], method, threads, pure=False)
            tiles.append((a, b, f))
    got = _gather(c, [f for _, _, f in tiles])
    ny, nx = len(ys), len(xs)
    codes = _np.zeros((ny, nx), dtype=_np.uint8)
    absc = _np.zeros((ny, nx))
    failures = fallbacks = 0
    first: Optional[tuple[int, int, str]] = None
    for (a, b, _), m in zip(tiles, got):
        h, w = m.codes.shape
        codes[a : a + h, b : b + w] = m.codes
        absc[a : a + h, b : b + w] = m.abscissa
        failures += m.failures
        fallbacks += m.fallbacks
        if m.first_failure is not None:
            head, _, msg = m.first_failure.partition("): ")
            iy, ix = (int(t.split()[-1]) for t in head.removeprefix("cell (").split(", "))
            cand = (a + iy, b + ix, msg)
            if first is None or cand[:2] < first[:2]:
                first = cand
    curves: tuple[_maps.BoundaryCurve, ...] = ()
    evaluations = 0
    if boundary:
        r = _abbsim._trace_map(p, xn, xs, yn, ys, codes.reshape(-1), absc.reshape(-1), method, threads, tol)
        curves = _maps._curves(r)
        evaluations = r.evaluations
    return _maps.StabilityMap(
        x_name=xn,
        y_name=yn,
        x=_maps._frozen(xs),
        y=_maps._frozen(ys),
        codes=_maps._frozen(codes),
        abscissa=_maps._frozen(absc),
        method=got[0].method,
        failures=failures,
        first_failure=None if first is None else f"cell (iy {first[0]}, ix {first[1]}): {first[2]}",
        fallbacks=fallbacks,
        boundary=curves,
        evaluations=evaluations,
    )
