"""Frames per second of `primtrack.track` against `primtrack track` on the same input.

Usage: python python/benchmarks/throughput.py PRIMITIVES SILHOUETTES CAMERA [--particles N] [--repeats R]

Runs the command and the Python call in turn, R times each, on the same
silhouette folder with the same options, and prints the frames per second
and CPU milliseconds per frame of each (the best of the runs), and their ratio.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import primtrack

REPO = Path(__file__).resolve().parents[2]


def cpu(who: int) -> float:
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("primitives")
    ap.add_argument("silhouettes")
    ap.add_argument("camera")
    ap.add_argument("--particles", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--bin", default=os.environ.get("PRIMTRACK_BIN", str(REPO / "target/release/primtrack")))
    a = ap.parse_args()
    frames = len(list(Path(a.silhouettes).glob("*.png")))
    prims = primtrack.PrimitiveSet.load(a.primitives)
    cli, py = [], []
    for _ in range(a.repeats):
        with tempfile.TemporaryDirectory() as d:
            c0, t0 = cpu(resource.RUSAGE_CHILDREN), time.perf_counter()
            subprocess.run([a.bin, "track", "--primitives", a.primitives, "--silhouettes", a.silhouettes,
                            "--camera", a.camera, "--particles", str(a.particles), "--out", f"{d}/cli"],
                           check=True, capture_output=True)
            cli.append((time.perf_counter() - t0, cpu(resource.RUSAGE_CHILDREN) - c0))
            c0, t0 = cpu(resource.RUSAGE_SELF), time.perf_counter()
            primtrack.track(prims, silhouettes=a.silhouettes, camera=a.camera,
                            particles=a.particles, out=f"{d}/py")
            py.append((time.perf_counter() - t0, cpu(resource.RUSAGE_SELF) - c0))
    best_cli, best_py = min(cli), min(py)
    for name, (wall, cpu_s) in (("cli", best_cli), ("python", best_py)):
        print(f"{name:<7} {frames / wall:8.1f} frames/s  {1000 * cpu_s / frames:7.2f} CPU ms/frame")
    print(f"python/cli frames/s: {best_cli[0] / best_py[0]:.3f}  (CPU per frame: {best_py[1] / best_cli[1]:.3f})")


if __name__ == "__main__":
    sys.exit(main())
