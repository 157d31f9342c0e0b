"""Datasets on disk: NetCDF through h5netcdf, written atomically; JSON helpers.

Loaded on first use, so that a command's ``--help`` does not import xarray.
"""

from ridechaos._lazy import lazy

__getattr__, __dir__, __all__ = lazy(__name__, {
    "save_dataset": "ridechaos.io._dataset",
    "load_dataset": "ridechaos.io._dataset",
    "check_writable": "ridechaos.io._files",
    "atomic_path": "ridechaos.io._files",
    "write_text": "ridechaos.io._files",
    "provenance": "ridechaos.io._dataset",
    "git_revision": "ridechaos.io._dataset",
    "jsonable": "ridechaos.io._json",
    "section_json": "ridechaos.io._json",
})  # fmt: skip
