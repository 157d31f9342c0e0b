"""Start-up and first-run costs, as a new user meets them. Prints:

- ``python -c pass`` against ``ridechaos --help`` and ``ridechaos simulate --help`` (best of 10);
- the floors under a one-speed command once compiled, in fresh processes (best of 5): importing
  numpy, and importing Numba and calling one trivial kernel loaded from Numba's cache (Numba
  sets up its typing and lowering tables on the first load, whatever the kernel's size);
- in a fresh virtual environment with ridechaos installed from this checkout (unless
  ``--no-venv``): the first ``ridechaos simulate --speed 54.2 --json --no-files`` (every kernel
  it needs compiled and cached), the second one (loaded from the cache), the same for
  ``analyze --json``, and, with an empty cache again, the first ``ridechaos reproduce --quick``:
  its first line, its first result (the second line: the first stage is done, its kernels
  compiled) and its whole run.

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


def line_times(cmd, env, cwd, n_lines=2):
    """Seconds until each of the first ``n_lines`` lines of output, then until the end."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=env, cwd=cwd)  # fmt: skip
    out = []
    for line in proc.stdout:
        if len(out) < n_lines:
            out.append((time.perf_counter() - t0, line.strip()[:60]))
    proc.wait()
    return out, time.perf_counter() - t0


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
    print(f"import numpy             : {best_of([sys.executable, '-c', 'import numpy'], 5):7.2f} s")
    with tempfile.TemporaryDirectory(prefix="ridechaos-numba-floor-") as tmp:
        script = Path(tmp) / "trivial.py"
        script.write_text("import numba\n\n@numba.njit(cache=True)\ndef f(x):\n    return x + 1.0\n\n"
                          "f(1.0)\n")  # fmt: skip
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "cache"))
        subprocess.run([sys.executable, str(script)], check=True, env=env)  # compile and cache
        floor = best_of([sys.executable, str(script)], 5, env=env)
    print(f"Numba, one cached kernel : {floor:7.2f} s  (the floor of any command that runs one)")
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
        for what in (["simulate"], ["analyze"]):
            cmd = [rc, *what, "--speed", "54.2", "--json", "--no-files"]
            for n in ("first", "second"):
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True, capture_output=True, env=env, cwd=tmp)
                label = f"{n} {what[0]} --json"
                print(f"{label:25s}: {time.perf_counter() - t0:7.1f} s")
        # a fresh cache again: the main job as a new user meets it
        env["XDG_CACHE_HOME"] = str(Path(tmp) / "cache2")
        lines, total = line_times([rc, "reproduce", "--quick", "--out", str(Path(tmp) / "r")],
                                  env, tmp)  # fmt: skip
        for (t, line), label in zip(lines, ("first output", "first result"), strict=False):
            print(f"reproduce, {label:14s}: {t:7.1f} s  ({line!r})")
        print(f"reproduce --quick, all   : {total:7.1f} s  (compiling every kernel it uses)")


if __name__ == "__main__":
    main()
