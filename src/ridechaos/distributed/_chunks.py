"""Chunked, resumable sweeps, in-process or on a Dask cluster.

A sweep is cut into chunks of consecutive speeds. Each finished chunk is written at once, and
atomically, as one NetCDF file in the store (``DIR/chunks``), so a run killed at any moment
loses at most the chunks in flight; ``resume=True`` computes only the missing ones. The store
remembers the configuration it was made with and refuses to resume under another. Every speed
of a batched chunk is computed independently of its neighbours, so the merged result is bit for
bit the one an uninterrupted, unchunked run gives; a continuation (up / down) runs its chunks in
order, each starting from the previous chunk's final state.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import xarray as xr

from ridechaos.analysis import Thresholds, classify_sweep
from ridechaos.integrate import Numerics, configuration, strobe_sweep
from ridechaos.io import load_dataset, save_dataset
from ridechaos.io._files import write_text
from ridechaos.model import Vehicle
from ridechaos.road import HumpField


def run_chunk(speeds, vehicle, road, numerics, mode, y0=None) -> xr.Dataset:
    """One chunk: unclassified sections with Lyapunov stretches (what a worker computes)."""
    v = np.asarray(speeds, dtype=float)
    if mode == "independent":
        return strobe_sweep(v, vehicle, road, numerics, lyapunov=True)
    parts, state = [], np.zeros(8) if y0 is None else np.asarray(y0, dtype=float)
    for vi in v:
        part = strobe_sweep([vi], vehicle, road, numerics, y0=state, lyapunov=True)
        final = part["final_state"].values[0]
        state = final if np.all(np.isfinite(final)) else np.zeros(8)
        parts.append(part)
    return _concat(parts)


def _concat(parts):
    if len(parts) == 1:
        return parts[0]
    return xr.concat(parts, dim="speed", data_vars="all", coords="different", compat="equals",
                     join="outer", combine_attrs="override")  # fmt: skip


def _fingerprint(speeds, vehicle, road, numerics, mode, chunk) -> dict:
    cfg = configuration(vehicle, road, numerics, sweep_mode=mode, chunk=int(chunk))
    cfg.pop("ridechaos_version", None)
    cfg["speeds_sha256"] = hashlib.sha256(np.ascontiguousarray(speeds).tobytes()).hexdigest()
    cfg["n_speeds"] = int(len(speeds))
    return cfg


def chunked_sweep(speeds, vehicle: Vehicle = Vehicle(), road: HumpField = HumpField(),
                  numerics: Numerics = Numerics(), mode: str = "independent", *, store,
                  chunk: int = 512, resume: bool = False, client=None, progress=None,
                  thresholds: Thresholds = Thresholds()) -> xr.Dataset:  # fmt: skip
    """A classified constant-speed sweep computed chunk by chunk into ``store``.

    Parameters
    ----------
    speeds : array_like (m/s), in sweep order (sorted for ``up`` / ``down``).
    store : path
        Folder for the chunk files and ``store.json``.
    chunk : int
        Speeds per chunk (>= 1).
    resume : bool
        Keep the chunks already in ``store`` (which must have been made with the same
        configuration) and compute only the missing ones. Without it the store starts afresh.
    client : dask.distributed.Client, optional
        Send the chunks to this cluster (independent sweeps run them concurrently; a
        continuation runs them one after the other). Default: in this process.
    progress : callable ``progress(n_done, n_total)``, optional
    """
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    if mode not in ("independent", "up", "down"):
        raise ValueError(f"mode must be independent, up or down, got {mode!r}")
    if mode != "independent":
        v = np.sort(v) if mode == "up" else np.sort(v)[::-1]
    if not (isinstance(chunk, int) and chunk >= 1):
        raise ValueError(f"chunk must be a whole number >= 1, got {chunk!r}")
    store = Path(store)
    meta_path = store / "store.json"
    fp = _fingerprint(v, vehicle, road, numerics, mode, chunk)
    if resume and meta_path.is_file():
        old = json.loads(meta_path.read_text())
        if old != fp:
            changed = sorted(k for k in set(old) | set(fp) if old.get(k) != fp.get(k))
            raise ValueError(f"refusing to resume into {store}: it was made with another "
                             f"configuration ({', '.join(changed)} differ)")  # fmt: skip
    elif store.exists():
        shutil.rmtree(store)
    store.mkdir(parents=True, exist_ok=True)
    write_text(meta_path, json.dumps(fp, indent=1, sort_keys=True))
    bounds = [(i, min(i + chunk, v.size)) for i in range(0, v.size, chunk)]
    paths = [store / f"chunk_{k:05d}.nc" for k in range(len(bounds))]
    done = [p.is_file() for p in paths]
    n_done = sum(e - s for (s, e), d in zip(bounds, done, strict=True) if d)
    if progress:
        progress(n_done, v.size)

    def finish(k, ds):
        nonlocal n_done
        save_dataset(ds, paths[k])
        n_done += bounds[k][1] - bounds[k][0]
        if progress:
            progress(n_done, v.size)

    todo = [k for k, d in enumerate(done) if not d]
    if mode == "independent":
        if client is None:
            for k in todo:
                s, e = bounds[k]
                finish(k, run_chunk(v[s:e], vehicle, road, numerics, mode))
        else:
            from distributed import as_completed

            futures = {client.submit(run_chunk, v[bounds[k][0]:bounds[k][1]], vehicle, road,
                                     numerics, mode, key=f"ridechaos-chunk-{k}-{id(store)}",
                                     retries=3): k for k in todo}  # fmt: skip
            for fut in as_completed(futures):
                finish(futures[fut], fut.result())
    else:
        for k in todo:  # in order: each chunk starts from its predecessor's last state
            y0 = None
            if k > 0:
                prev = load_dataset(paths[k - 1])["final_state"].values[-1]
                y0 = prev if np.all(np.isfinite(prev)) else None
            s, e = bounds[k]
            if client is None:
                ds = run_chunk(v[s:e], vehicle, road, numerics, mode, y0)
            else:
                ds = client.submit(run_chunk, v[s:e], vehicle, road, numerics, mode, y0,
                                   retries=3).result()  # fmt: skip
            finish(k, ds)
    merged = _concat([load_dataset(p) for p in paths])
    merged.attrs["sweep_mode"] = mode
    cfg = json.loads(merged.attrs["configuration"])
    cfg["sweep_mode"] = mode
    merged.attrs["configuration"] = json.dumps(cfg, sort_keys=True)
    return classify_sweep(merged, vehicle, road, thresholds)


def make_client(scheduler: str | None = None, workers: int | None = None):
    """A Dask client: to an existing scheduler, or to a new local cluster of ``workers``
    processes (one thread each); ``None`` for neither (run in this process)."""
    if scheduler is None and not workers:
        return None
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover - dask is a dependency
        raise ValueError("dask.distributed is not installed") from exc
    if scheduler is not None:
        return Client(scheduler)
    cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                           dashboard_address=None)  # fmt: skip
    return Client(cluster)
