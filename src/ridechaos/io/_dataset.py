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


def save_dataset(ds: xr.Dataset, path: str | os.PathLike,
                 groups: dict[str, xr.Dataset] | None = None) -> Path:  # fmt: skip
    """Write ``ds`` to ``path`` as NetCDF-4, with optional extra datasets as named groups.

    The file is written beside its target and renamed into place, so an interrupted write
    never leaves a truncated file nor destroys an existing one.
    """
    path = Path(path)
    ds = ds.copy()
    ds.attrs.update(provenance())
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="h5netcdf")
        for name, extra in (groups or {}).items():
            extra.to_netcdf(tmp, engine="h5netcdf", mode="a", group=name)
    return path


def load_dataset(path: str | os.PathLike, group: str | None = None) -> xr.Dataset:
    """Read a dataset (or one of its groups) written by :func:`save_dataset`, into memory."""
    with xr.open_dataset(path, engine="h5netcdf", group=group) as ds:
        return ds.load()
