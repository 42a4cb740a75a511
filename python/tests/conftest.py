"""Fixtures: the `primtrack` program, a demo run to track, and videos made from it."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def binary() -> str:
    """The `primtrack` program: $PRIMTRACK_BIN, else the repository's release build."""
    path = os.environ.get("PRIMTRACK_BIN") or str(REPO / "target" / "release" / "primtrack")
    if not Path(path).is_file():
        pytest.fail(f"{path}: no primtrack program (cargo build --release, or set PRIMTRACK_BIN)")
    return path


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Runs `primtrack ARGS`, failing the test with its stderr if it fails."""
    p = subprocess.run([binary(), *args], cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        pytest.fail(f"primtrack {' '.join(args)} failed:\n{p.stderr}")
    return p


def need_ffmpeg() -> None:
    if shutil.which("ffmpeg") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("ffmpeg not found (apt-get install ffmpeg)")
        pytest.skip("ffmpeg not found")


@pytest.fixture(scope="session")
def demo(tmp_path_factory) -> Path:
    """`primtrack demo --quick`: primitives/ and sequence/ (silhouettes, camera.json, truth.jsonl)."""
    d = tmp_path_factory.mktemp("demo") / "out"
    run("demo", "--quick", "--particles", "10", "--out", str(d))
    return d


@pytest.fixture(scope="session")
def videos(demo, tmp_path_factory) -> tuple[list[Path], Path]:
    """Eight short lossless videos cut from the demo's silhouettes, and a black background."""
    need_ffmpeg()
    d = tmp_path_factory.mktemp("videos")
    masks = sorted((demo / "sequence" / "silhouettes").glob("*.png"))
    n = len(masks) // 8
    out = []
    for i in range(8):
        v = d / f"clip{i}.mkv"
        subprocess.run(
            ["ffmpeg", "-loglevel", "error", "-framerate", "30", "-start_number", str(i * n),
             "-i", str(demo / "sequence" / "silhouettes" / "%06d.png"),
             "-frames:v", str(n), "-c:v", "ffv1", str(v)],
            check=True,
        )
        out.append(v)
    import numpy as np
    import primtrack

    first = primtrack.read_mask(masks[0])
    black = d / "black.png"
    subprocess.run(
        ["ffmpeg", "-loglevel", "error", "-f", "lavfi", "-i",
         f"color=c=black:s={first.shape[1]}x{first.shape[0]}", "-frames:v", "1", str(black)],
        check=True,
    )
    assert not np.any(primtrack.read_mask(black))
    return out, black
