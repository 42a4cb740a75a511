"""`primtrack.ray.track_videos` on a real two-node Ray cluster on loopback,
against `primtrack batch` over the same videos; one worker killed mid-run."""

from __future__ import annotations

import json
import os
import secrets
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from conftest import run

ray = pytest.importorskip("ray") if os.environ.get("CI") != "true" else __import__("ray")

import primtrack.ray  # noqa: E402

FILES = ("frames.jsonl", "motion.bvh", "activity.png")
OPTIONS = ("--particles", "10", "--seed", "4")


def ray_cli(*args: str) -> None:
    exe = Path(sys.executable).with_name("ray")
    subprocess.run([str(exe), *args], check=True, capture_output=True, timeout=180)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A head node and a second node, one CPU each, on 127.0.0.1."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"127.0.0.1:{port}"
    # Ray's token authentication: one token for the nodes and this driver.
    token = tmp_path_factory.mktemp("ray") / "auth_token"
    token.write_text(secrets.token_hex(32))
    os.environ["RAY_AUTH_TOKEN_PATH"] = str(token)
    common = ["--num-cpus", "1", "--disable-usage-stats"]
    ray_cli("start", "--head", "--node-ip-address", "127.0.0.1", "--port", str(port),
            "--include-dashboard", "false", *common)
    try:
        ray_cli("start", "--address", address, "--node-ip-address", "127.0.0.1", *common)
        ray.init(address=address, log_to_driver=False)
        deadline = time.time() + 60
        while len([n for n in ray.nodes() if n["Alive"]]) < 2:
            assert time.time() < deadline, "the second node did not join"
            time.sleep(0.5)
        yield address
    finally:
        if ray.is_initialized():
            ray.shutdown()
        ray_cli("stop", "--force")


@pytest.fixture(scope="module")
def batch_out(demo, videos, tmp_path_factory):
    clips, black = videos
    out = tmp_path_factory.mktemp("batch") / "out"
    run("batch", "--primitives", str(demo / "primitives"), "--out", str(out),
        "--background", str(black), *OPTIONS, *map(str, clips))
    return out


def same_outputs(a: Path, b: Path, names: list[str]) -> None:
    for name in names:
        for f in FILES:
            assert (a / name / f).read_bytes() == (b / name / f).read_bytes(), f"{name}/{f}"
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    for va, vb in zip(sa["videos"], sb["videos"]):
        va.pop("fps"), vb.pop("fps")
        va.pop("video"), vb.pop("video")
    assert sa == sb


def test_track_videos_gives_what_batch_gives(cluster, demo, videos, batch_out, tmp_path):
    clips, black = videos
    out = tmp_path / "ray"
    summary = primtrack.ray.track_videos(
        clips, demo / "primitives", out, camera="front", background=black,
        particles=10, seed=4,
    )
    assert summary["done"] == 8 and summary["failed"] == 0, summary
    assert summary == json.loads((out / "summary.json").read_text())
    same_outputs(out, batch_out, [c.stem for c in clips])
    # Rerun: everything is done, nothing is tracked again.
    stamp = (out / clips[0].stem / ".primtrack.json").stat().st_mtime_ns
    again = primtrack.ray.track_videos(clips, demo / "primitives", out, background=[black] * 8,
                                       particles=10, seed=4)
    assert again["done"] == 8
    assert (out / clips[0].stem / ".primtrack.json").stat().st_mtime_ns == stamp


def task_workers() -> list[int]:
    """Processes running a video task (Ray titles them after the task)."""
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                cmd = (d / "cmdline").read_bytes().decode(errors="replace")
            except OSError:
                continue
            if cmd.startswith("ray::_track_one"):
                pids.append(int(d.name))
    return pids


def test_a_killed_worker_is_retried_and_nothing_is_half_written(
        cluster, demo, videos, batch_out, tmp_path):
    clips, black = videos
    out = tmp_path / "killed"
    killed = []

    def killer():
        deadline = time.time() + 120
        while time.time() < deadline and not killed:
            for pid in task_workers():
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
                break
            time.sleep(0.01)

    t = threading.Thread(target=killer)
    t.start()
    summary = primtrack.ray.track_videos(
        clips, demo / "primitives", out, camera=["front"] * 8, background=black,
        particles=10, seed=4,
    )
    t.join()
    assert killed, "no task worker was seen to kill"
    assert summary["done"] == 8 and summary["failed"] == 0, summary
    same_outputs(out, batch_out, [c.stem for c in clips])
    assert not [p for p in out.iterdir() if "primtrack-tmp" in p.name]


def test_per_video_values_must_match_the_videos(videos, demo, tmp_path):
    clips, black = videos
    with pytest.raises(ValueError, match="2 values for 8 videos"):
        primtrack.ray.track_videos(clips, demo / "primitives", tmp_path / "x", camera=["front"] * 2)
