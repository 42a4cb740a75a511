"""The Python API against the command line: same options, same frames, clear errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import primtrack
from conftest import REPO, run

WAVE = REPO / "tests" / "data" / "wave.bvh"


def lines(path: Path) -> list[dict]:
    return [json.loads(l) for l in path.read_text().splitlines()]


def test_learn_gives_what_the_command_gives(tmp_path):
    run("learn", "--out", str(tmp_path / "cli"), "--points", "40", f"wave={WAVE}")
    prims = primtrack.learn([f"wave={WAVE}"], out=tmp_path / "py", points=40)
    assert prims.activities == ["wave"]
    assert len(prims) == 1
    cli = json.loads(run("primitives", str(tmp_path / "cli"), "--json").stdout)
    assert prims.info() == cli["primitives"]
    for f in (tmp_path / "cli").iterdir():
        if f.name != ".primtrack.json":
            assert f.read_bytes() == (tmp_path / "py" / f.name).read_bytes(), f.name
    loaded = primtrack.PrimitiveSet.load(tmp_path / "py")
    assert loaded.info() == prims.info()
    loaded.save(tmp_path / "again")
    assert primtrack.PrimitiveSet.load(tmp_path / "again").info() == prims.info()


def test_track_equals_the_command_for_the_same_seed(demo, tmp_path):
    seq = demo / "sequence"
    run("track", "--primitives", str(demo / "primitives"), "--silhouettes", str(seq / "silhouettes"),
        "--camera", str(seq / "camera.json"), "--particles", "20", "--seed", "7",
        "--rhythm-gain", "1.5", "--out", str(tmp_path / "cli"))
    cli = lines(tmp_path / "cli" / "frames.jsonl")
    frames = primtrack.track(
        primtrack.PrimitiveSet.load(demo / "primitives"), silhouettes=seq / "silhouettes",
        camera=seq / "camera.json", particles=20, seed=7, rhythm_gain=1.5, out=tmp_path / "py",
    )
    assert len(frames) == len(cli)
    for f, c in zip(frames, cli):
        assert f.activity == c["activity"]
        assert f.activity_offline == c["activity_offline"]
        assert f.probabilities == c["probabilities"]
        if c.get("joints") is None:
            assert f.joints is None
        else:
            want = np.array([c["joints"][n] for n in f.joint_names])
            assert f.joints.dtype == np.float64 and f.joints.shape == (len(f.joint_names), 3)
            np.testing.assert_allclose(f.joints, want, rtol=0, atol=1e-9)
            smoothed = np.array([c["joints_offline"][n] for n in f.joint_names])
            np.testing.assert_allclose(f.joints_offline, smoothed, rtol=0, atol=1e-9)
    for name in ("frames.jsonl", "motion.bvh", "activity.png"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_a_tracker_fed_frame_by_frame_equals_the_command(demo, tmp_path):
    seq = demo / "sequence"
    run("track", "--primitives", str(demo / "primitives"), "--silhouettes", str(seq / "silhouettes"),
        "--camera", str(seq / "camera.json"), "--particles", "20", "--seed", "3",
        "--fps", "30", "--out", str(tmp_path / "cli"))
    cli = lines(tmp_path / "cli" / "frames.jsonl")
    tracker = primtrack.Tracker(
        primtrack.PrimitiveSet.load(demo / "primitives"),
        primtrack.Camera.from_json(seq / "camera.json"),
        particles=20, seed=3, threads=1, fps=30,
    )
    masks = sorted((seq / "silhouettes").glob("*.png"))
    for i, path in enumerate(masks):
        mask = primtrack.read_mask(path)
        f = tracker.process(mask if i % 2 else mask.astype(np.uint8) * 255)
        c = cli[i]
        assert (f.index, f.activity, f.probabilities, f.progress) == (
            c["frame"], c["activity"], c["probabilities"], c["progress"])
        assert (f.joints is None) == (c.get("joints") is None)
        assert f.joints_offline is None
        if f.joints is not None:
            np.testing.assert_array_equal(f.joints, [c["joints"][n] for n in f.joint_names])
            assert f.likelihood == c["likelihood"]
    assert tracker.offline() == [c["activity_offline"] for c in cli]
    for j, c in zip(tracker.offline_joints(), cli, strict=True):
        assert (j is None) == (c.get("joints_offline") is None)
        if j is not None:
            np.testing.assert_allclose(
                j, [c["joints_offline"][n] for n in tracker.joint_names], rtol=0, atol=1e-9)


def test_bad_input_raises_a_python_exception_that_names_it(demo):
    prims = primtrack.PrimitiveSet.load(demo / "primitives")
    cam = primtrack.Camera.from_json(demo / "sequence" / "camera.json")
    tracker = primtrack.Tracker(prims, cam, particles=5)
    h, w = cam.height, cam.width
    with pytest.raises(TypeError, match="dtype"):
        tracker.process(np.zeros((h, w), dtype=np.float32))
    with pytest.raises(ValueError, match="2-D"):
        tracker.process(np.zeros((h, w, 3), dtype=np.uint8))
    with pytest.raises(ValueError, match=f"{w + 1}x{h}"):
        tracker.process(np.zeros((h, w + 1), dtype=bool))
    with pytest.raises(TypeError, match="numpy"):
        tracker.process([[0, 1]])
    with pytest.raises(ValueError, match="particels"):
        primtrack.Tracker(prims, cam, particels=5)
    with pytest.raises(ValueError, match="switch-prob"):
        primtrack.Tracker(prims, cam, switch_prob=3)
    with pytest.raises(ValueError, match="particles"):
        primtrack.Tracker(prims, cam, particles=0)
    with pytest.raises(TypeError, match="rhythm_gain"):
        primtrack.Tracker(prims, cam, rhythm_gain=[1])
    with pytest.raises(FileNotFoundError, match="nowhere.bvh"):
        primtrack.learn(["nowhere.bvh"])
    with pytest.raises(ValueError, match="one of them"):
        primtrack.track(prims, silhouettes="a", video="b")
    with pytest.raises(ValueError, match="preset"):
        primtrack.Camera.preset("overhead", 320, 240)
    with pytest.raises(ValueError):
        primtrack.Camera.preset("front", 0, 240)
    # A preset is placed for the primitives' figure, at its size.
    placed = primtrack.Tracker(prims, primtrack.Camera.preset("front", 80, 60), particles=5)
    assert json.loads(placed.camera_json())["width"] == 80
    with pytest.raises(ValueError, match="pitch"):
        primtrack.Camera.preset("front", 80, 60, pitch=90)


def test_a_raised_preset_looks_down_at_its_pitch(demo):
    prims = primtrack.PrimitiveSet.load(demo / "primitives")
    for kwargs, want in (({"elevation": 25.0}, 25.0), ({"elevation": 25.0, "pitch": 10.0}, 10.0)):
        cam = json.loads(primtrack.Tracker(
            prims, primtrack.Camera.preset("front", 80, 60, **kwargs), particles=5).camera_json())
        axis = np.subtract(cam["look_at"], cam["position"])
        up = np.asarray(cam["up"]) / np.linalg.norm(cam["up"])
        pitch = np.degrees(np.arcsin(-axis @ up / np.linalg.norm(axis)))
        assert abs(pitch - want) < 1e-9, (kwargs, pitch)


def test_an_azimuth_places_the_preset_from_the_world(demo):
    prims = primtrack.PrimitiveSet.load(demo / "primitives")
    # Counter-clockwise about +y from +z: +z, +x, -x.
    for azimuth, want in ((0.0, (0, 0, 1)), (90.0, (1, 0, 0)), (-90.0, (-1, 0, 0))):
        cam = json.loads(primtrack.Tracker(
            prims, primtrack.Camera.preset("front", 80, 60, azimuth=azimuth), particles=5).camera_json())
        away = np.subtract(cam["position"], cam["look_at"])
        assert np.allclose(away / np.linalg.norm(away), want, atol=1e-9), (azimuth, away)
    with pytest.raises(ValueError, match="azimuth"):
        primtrack.Camera.preset("front", 80, 60, azimuth=float("inf"))


def test_an_estimated_camera_equals_the_command(demo, tmp_path):
    seq = demo / "sequence"
    run("track", "--primitives", str(demo / "primitives"), "--silhouettes", str(seq / "silhouettes"),
        "--particles", "5", "--estimate-camera", "--estimate-frames", "6",
        "--out", str(tmp_path / "cli"))
    primtrack.track(demo / "primitives", silhouettes=seq / "silhouettes", particles=5,
                    estimate_camera=True, estimate_frames=6, out=tmp_path / "py")
    for name in ("frames.jsonl", "camera.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    est = json.loads((tmp_path / "py" / "run.json").read_text())["camera_estimate"]
    assert est["frames"] == 6 and len(est["tried"]) >= 7
    with pytest.raises(ValueError, match="elevation"):
        primtrack.track(demo / "primitives", silhouettes=seq / "silhouettes", particles=5,
                        camera=primtrack.Camera.preset("front", 80, 60, elevation=10),
                        estimate_camera=True)


def test_silhouettes_equal_the_command(videos, tmp_path):
    clips, black = videos
    run("silhouette", "--video", str(clips[0]), "--background", str(black), "--out", str(tmp_path / "s"))
    want = sorted((tmp_path / "s").glob("*.png"))
    got = list(primtrack.silhouettes(clips[0], background=black))
    assert len(got) == len(want) > 0
    for g, w in zip(got, want):
        assert g.dtype == np.bool_
        np.testing.assert_array_equal(g, primtrack.read_mask(w))
    with pytest.raises(ValueError, match="tresh"):
        primtrack.silhouettes(clips[0], tresh=3)
