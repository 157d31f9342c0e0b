"""Start-up and first-run costs, as a new user meets them. Prints:

- ``python -c pass`` against ``ridechaos --help`` and ``ridechaos simulate --help`` (best of 10);
- in a fresh virtual environment with ridechaos installed from this checkout (unless
  ``--no-venv``): the first ``ridechaos simulate --speed 54.2 --json --no-files`` (every kernel
  it needs compiled and cached), the second one (loaded from the cache), and the first
  ``ridechaos reproduce --quick`` up to its first line of output.

Run:  python benchmarks/startup.py [--no-venv]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def best_of(cmd, n=10, env=None):
    best = float("inf")
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, env=env)
        best = min(best, time.perf_counter() - t0)
    return best


def first_line_time(cmd, env, cwd):
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=env, cwd=cwd)  # fmt: skip
    line = proc.stdout.readline()
    t_first = time.perf_counter() - t0
    proc.kill()
    proc.wait()
    return t_first, line.strip()[:70]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-venv", action="store_true", help="skip the fresh-environment part")
    args = ap.parse_args()
    exe = Path(sys.executable).parent / "ridechaos"
    bare = best_of([sys.executable, "-c", "pass"])
    top = best_of([str(exe), "--help"])
    sub = best_of([str(exe), "simulate", "--help"])
    print(f"python -c pass           : {bare * 1e3:7.1f} ms")
    print(f"ridechaos --help         : {top * 1e3:7.1f} ms  (+{(top - bare) * 1e3:.0f} ms)")
    print(f"ridechaos simulate --help: {sub * 1e3:7.1f} ms  (+{(sub - bare) * 1e3:.0f} ms)")
    if args.no_venv:
        return
    with tempfile.TemporaryDirectory(prefix="ridechaos-first-run-") as tmp:
        venv = Path(tmp) / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        py = venv / "bin" / "python"
        t0 = time.perf_counter()
        subprocess.run([str(py), "-m", "pip", "install", "--quiet", str(ROOT)], check=True)
        print(f"pip install .            : {time.perf_counter() - t0:7.1f} s")
        env = dict(os.environ, PATH=f"{venv / 'bin'}:{os.environ['PATH']}")
        env.pop("NUMBA_CACHE_DIR", None)
        env["XDG_CACHE_HOME"] = str(Path(tmp) / "cache")  # an empty kernel cache: a first run
        rc = str(venv / "bin" / "ridechaos")
        cmd = [rc, "simulate", "--speed", "54.2", "--json", "--no-files"]
        for label in ("first simulate --json", "second simulate --json"):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True, env=env, cwd=tmp)
            print(f"{label:25s}: {time.perf_counter() - t0:7.1f} s")
        t, line = first_line_time([rc, "reproduce", "--quick", "--out", str(Path(tmp) / "r")],
                                  env, tmp)  # fmt: skip
        print(f"reproduce, first output  : {t:7.1f} s  ({line!r})")


if __name__ == "__main__":
    main()
