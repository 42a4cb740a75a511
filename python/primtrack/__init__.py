"""primtrack: 3-D human pose tracking and activity recognition from one camera.

The package calls the same library code as the ``primtrack`` command, so a
call and the matching command give the same output for the same seed.

>>> import primtrack
>>> prims = primtrack.learn(["wave_001.bvh", "raise_001.bvh"])
>>> frames = primtrack.track(prims, video="clip.mp4", camera="front")
>>> [f.activity for f in frames][:3]
"""

from __future__ import annotations

import json
import os
from typing import Any, Iterator, Sequence

import numpy as np

from . import _native
from ._native import Camera, PrimitiveSet

__all__ = [
    "Camera",
    "Frame",
    "PrimitiveSet",
    "Tracker",
    "learn",
    "read_mask",
    "silhouettes",
    "track",
]

__version__ = _native.__version__


class Frame:
    """One tracked frame: what a line of ``frames.jsonl`` holds.

    Attributes:
        index: the frame's index, from 0.
        activity: the answer (online: from frames up to this one), or None.
        activity_offline: the answer from the whole sequence, when known.
        probabilities: activity -> probability (online).
        unknown: probability that the motion is none of the primitives.
        joints: float64 array (J, 3) of joint positions, or None with nobody.
        joint_names: the J joints' names.
        joints_offline: the joints averaged with the neighbouring frames',
            as the whole sequence gives them (``track`` only; a ``Tracker``
            fed frame by frame leaves it None), or None with nobody.
        progress: activity -> progress along its primitive (0 to 1).
        likelihood: the silhouette likelihood of the best pose, or None.
        record: the whole line as a dict.
    """

    __slots__ = (
        "index",
        "activity",
        "activity_offline",
        "probabilities",
        "unknown",
        "joints",
        "joint_names",
        "joints_offline",
        "progress",
        "likelihood",
        "record",
    )

    def __init__(self, record: dict[str, Any], joint_names: Sequence[str]):
        self.record = record
        self.index = record["frame"]
        self.activity = record.get("activity")
        self.activity_offline = record.get("activity_offline")
        self.probabilities = dict(record.get("probabilities") or {})
        self.unknown = record.get("unknown")
        self.progress = dict(record.get("progress") or {})
        self.likelihood = record.get("likelihood")
        joints = record.get("joints")
        if joints is None:
            self.joints = None
            self.joint_names = list(joint_names)
        else:
            self.joint_names = list(joints.keys())
            self.joints = np.array([joints[n] for n in self.joint_names], dtype=np.float64)
        smoothed = record.get("joints_offline")
        self.joints_offline = (
            None
            if smoothed is None
            else np.array([smoothed[n] for n in self.joint_names], dtype=np.float64)
        )

    @classmethod
    def _from_line(cls, line: str, joint_names: Sequence[str] = ()) -> "Frame":
        return cls(json.loads(line), joint_names)

    def __repr__(self) -> str:
        return f"Frame({self.index}, activity={self.activity!r})"


def _mask_bytes(mask: Any) -> tuple[bytes, int, int]:
    """A 2-D bool or uint8 array as (bytes, width, height)."""
    if not isinstance(mask, np.ndarray):
        raise TypeError(f"mask: expected a numpy array, got {type(mask).__name__}")
    if mask.ndim != 2:
        raise ValueError(f"mask: expected a 2-D array (height, width), got shape {mask.shape}")
    if mask.dtype != np.bool_ and mask.dtype != np.uint8:
        raise TypeError(f"mask: expected dtype bool or uint8, got {mask.dtype}")
    height, width = mask.shape
    return np.ascontiguousarray(mask, dtype=np.uint8).tobytes(), width, height


class Tracker:
    """The battery of particle filters, one per primitive, fed one mask at a time.

    Args:
        primitives: a PrimitiveSet.
        camera: a Camera (its image size is the masks' size).
        particles: particles per primitive.
        seed: seed of every random draw; the same seed gives the same frames.
        threads: worker threads (default all cores); frames do not depend on it.
        fps: frames per second of the input (default 30), for the motion model.
        **options: any tracker option of ``primtrack track`` by its name with
            ``_`` for ``-`` (``rhythm_gain=2.0``, ``no_alternate=True``).
    """

    def __init__(
        self,
        primitives: PrimitiveSet,
        camera: Camera,
        particles: int = 100,
        seed: int = 0,
        threads: int | None = None,
        fps: float | None = None,
        **options: Any,
    ):
        if not isinstance(primitives, PrimitiveSet):
            raise TypeError("primitives: expected a PrimitiveSet (PrimitiveSet.load(dir))")
        if not isinstance(camera, Camera):
            raise TypeError("camera: expected a Camera (Camera.preset or Camera.from_json)")
        self._native = _native.Tracker(
            primitives, camera, particles, seed, threads, fps, **options
        )
        self.activities: list[str] = self._native.activities
        self.joint_names: list[str] = self._native.joint_names

    def process(self, mask: np.ndarray) -> Frame:
        """Tracks one silhouette (2-D bool or uint8 array, non-zero the person)."""
        data, width, height = _mask_bytes(mask)
        return Frame._from_line(self._native.process(data, width, height), self.joint_names)

    def offline(self) -> list[str | None]:
        """The offline answer for every frame so far (forward-backward)."""
        return self._native.offline()

    def offline_joints(self) -> list[np.ndarray | None]:
        """The offline joints of every frame so far, as ``track`` gives them
        in ``Frame.joints_offline``: float64 arrays (J, 3), None with nobody."""
        return [
            None if j is None else np.array(j, dtype=np.float64)
            for j in self._native.offline_joints()
        ]

    def camera_json(self) -> str:
        """The camera in use, in the JSON schema that ``synth`` writes."""
        return self._native.camera_json()


def learn(
    files: Sequence[str | os.PathLike[str]],
    out: str | os.PathLike[str] | None = None,
    force: bool = False,
    **options: Any,
) -> PrimitiveSet:
    """Learns one primitive per activity from BVH takes, as ``primtrack learn``.

    A take is ``FILE.bvh`` (activity: the file name up to the first ``_``) or
    ``"NAME=FILE.bvh"``. With ``out`` the set is also written there.
    Options: ``segment``, ``variance``, ``dims``, ``min_dims``, ``points``, ``up``,
    ``skeleton`` (the set's skeleton, from a BVH file) and ``joint_map`` (a
    JSON map for takes on another rig, which are retargeted onto it).
    """
    return _native.learn([os.fspath(f) for f in files], out, force, **options)


def track(
    primitives: PrimitiveSet | str | os.PathLike[str],
    silhouettes: str | os.PathLike[str] | None = None,
    video: str | os.PathLike[str] | None = None,
    camera: Camera | str | os.PathLike[str] = "front",
    out: str | os.PathLike[str] | None = None,
    **options: Any,
) -> list[Frame]:
    """Tracks a silhouette folder or a video, as ``primtrack track``.

    Returns every frame, the offline answer included. With ``out``, writes
    what ``primtrack track`` writes there (``frames.jsonl``, ``motion.bvh``,
    ``activity.png``, ``run.json``). Options: ``force``, ``threads``,
    ``fps``, ``body``, ``truth``, ``overlay``, and every tracker and
    extraction option of ``primtrack track`` (``particles``, ``seed``,
    ``background``, ``threshold``, ...).
    """
    if (silhouettes is None) == (video is None):
        raise ValueError("give silhouettes=DIR or video=PATH (one of them)")
    if isinstance(camera, os.PathLike):
        camera = os.fspath(camera)
    lines = _native.track(
        primitives, silhouettes=silhouettes, video=video, camera=camera, out=out, **options
    )
    return [Frame._from_line(line) for line in lines]


def silhouettes(
    video: str | os.PathLike[str],
    background: str | os.PathLike[str] | None = None,
    **options: Any,
) -> Iterator[np.ndarray]:
    """Silhouettes of a video as 2-D bool arrays, as ``primtrack silhouette``.

    ``background`` is an image, a background-only clip or a folder of
    images; without it the background is estimated from the clip. Options
    are those of ``primtrack silhouette`` (``threshold``, ``median``,
    ``size``, ``start``, ``step``, ...).
    """
    # Opened now, so that a bad option or file fails at the call.
    source = _native.silhouettes(video, background, **options)
    return _masks(source)


def _masks(source: Any) -> Iterator[np.ndarray]:
    for data, width, height in source:
        yield np.frombuffer(data, dtype=np.uint8).reshape(height, width).astype(bool)


def read_mask(path: str | os.PathLike[str]) -> np.ndarray:
    """A mask image (white person on black, as ``silhouette`` and ``synth`` write) as a 2-D bool array."""
    data, width, height = _native.read_mask(path)
    return np.frombuffer(data, dtype=np.uint8).reshape(height, width).astype(bool)
