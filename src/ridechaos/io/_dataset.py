"""Save and load result datasets as NetCDF (h5netcdf engine)."""

from __future__ import annotations

import datetime
import functools
import os
import subprocess
from pathlib import Path

import xarray as xr

from ridechaos._version import __version__
from ridechaos.io._files import atomic_path, check_writable  # noqa: F401  (re-exported)


@functools.cache
def git_revision() -> str | None:
    """The git revision of the ridechaos source in use, when it runs from a checkout."""
    here = Path(__file__).resolve().parent
    package = here.parent  # .../src/ridechaos in a checkout
    try:
        top = subprocess.run(["git", "-C", str(here), "rev-parse", "--show-toplevel"],
                             capture_output=True, text=True, timeout=5)  # fmt: skip
        # only our own checkout counts, not some other repository an install happens to sit in
        if top.returncode != 0 or Path(top.stdout.strip()) / "src" / "ridechaos" != package:
            return None
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=5)  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    rev = out.stdout.strip()
    if out.returncode != 0 or not rev:
        return None
    dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--", "."],
                           capture_output=True, text=True, timeout=5).stdout.strip()  # fmt: skip
    return rev + ("+dirty" if dirty else "")


def provenance() -> dict:
    """Package version, git revision (when there is one) and the time, for a file's attributes."""
    out = {"ridechaos_version": __version__,
           "created_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")}
    rev = git_revision()
    if rev:
        out["git_revision"] = rev
    return out


SECTION_DTYPES = ("float64", "float32")


def _encoding(ds: xr.Dataset, section_dtype: str) -> dict:
    """Per-variable NetCDF-4 encoding: numeric variables deflated (shuffle + zlib level 4, the
    filters every HDF5 / netCDF-4 reader has); with ``section_dtype="float32"`` the sections,
    time histories and per-period log stretches are stored in single precision (7 significant
    digits: enough for figures and classes, not for restarting a run; final states, times and
    the evidence stay float64)."""
    enc = {}
    for name, var in ds.variables.items():
        if var.dtype.kind not in "fiu" or var.ndim == 0:
            continue
        e = {"zlib": True, "complevel": 4, "shuffle": True}
        single = name in ("section", "state", "log_stretch") and var.dtype.kind == "f"
        if section_dtype == "float32" and single:
            e["dtype"] = "float32"
        enc[name] = e
    return enc


def save_dataset(ds: xr.Dataset, path: str | os.PathLike,
                 groups: dict[str, xr.Dataset] | None = None,
                 section_dtype: str = "float64") -> Path:  # fmt: skip
    """Write ``ds`` to ``path`` as compressed NetCDF-4, with optional extra datasets as named
    groups.

    Numeric variables are stored with the shuffle and zlib filters (lossless, bit for bit);
    ``section_dtype="float32"`` stores sections and histories in single precision. The file
    is written beside its target and renamed into place, so an interrupted write never leaves
    a truncated file nor destroys an existing one.
    """
    if section_dtype not in SECTION_DTYPES:
        raise ValueError(f"section_dtype must be one of {', '.join(SECTION_DTYPES)}, "
                         f"got {section_dtype!r}")  # fmt: skip
    path = Path(path)
    ds = ds.copy()
    ds.attrs.update(provenance())
    ds.attrs["section_dtype"] = section_dtype
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf", encoding=_encoding(ds, section_dtype))
        for name, extra in (groups or {}).items():
            extra.to_netcdf(tmp, engine="h5netcdf", mode="a", group=name,
                            encoding=_encoding(extra, section_dtype))  # fmt: skip
    return path


def load_dataset(path: str | os.PathLike, group: str | None = None) -> xr.Dataset:
    """Read a dataset (or one of its groups) written by :func:`save_dataset`, into memory."""
    with xr.open_dataset(path, engine="h5netcdf", group=group) as ds:
        return ds.load()
