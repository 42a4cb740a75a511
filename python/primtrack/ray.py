"""A video collection on a Ray cluster: one task per video.

``track_videos`` writes the layout and summary of ``primtrack batch``
(``OUT/<video stem>/`` per video and ``OUT/summary.json``), through the same
library code, so that the two give the same files. Each video's folder is
written under a temporary name and renamed into place when complete: a task
whose worker dies is retried by Ray, and no folder is ever half-written. A
rerun skips the videos that are done.

Every path must be visible to every node under the same name (a shared
filesystem); relative paths are taken from the caller's working directory.
Install with ``pip install "./python[ray]"``.
"""

from __future__ import annotations

import os
from typing import Any, Sequence

from . import _native


def _track_one(
    out: str,
    item: tuple[str, str | None, str | None],
    name: str,
    primitives: str,
    camera: str,
    threads: int | None,
    options: dict[str, Any],
) -> str | None:
    return _native.batch_track_one(
        out, item, name, primitives, camera, threads=threads, **options
    )


def _per_video(value: Any, n: int, what: str) -> list[str | None]:
    """One value for every video, or a list with one value per video."""
    if isinstance(value, (list, tuple)):
        if len(value) != n:
            raise ValueError(f"{what}: {len(value)} values for {n} videos")
        return [None if v is None else _text(v, what) for v in value]
    return [None if value is None else _text(value, what)] * n


def _text(value: Any, what: str) -> str:
    if isinstance(value, (str, os.PathLike)):
        text = os.fspath(value)
        # A preset name stays a name; a file becomes absolute for the workers.
        if text in _native.CAMERA_PRESETS or not os.path.exists(text):
            return text
        return os.path.abspath(text)
    raise TypeError(
        f"{what}: expected a preset name or a path (or a list of them), got {type(value).__name__}"
    )


def track_videos(
    videos: Sequence[str | os.PathLike[str]],
    primitives: str | os.PathLike[str],
    out: str | os.PathLike[str],
    camera: Any = "front",
    background: Any = None,
    address: str | None = None,
    threads: int = 1,
    max_retries: int = 3,
    **options: Any,
) -> dict[str, Any]:
    """Tracks ``videos`` on a Ray cluster; returns the summary (``summary.json``).

    Args:
        videos: the videos (anything ffmpeg decodes).
        primitives: the primitive set's folder.
        out: the batch folder; an earlier batch's folder is resumed.
        camera: a preset name or camera file for every video, or a list of
            them, one per video.
        background: a background (image, clip or folder) for every video, or
            a list, one per video; None estimates it from each clip.
        address: the cluster to join (``ray.init(address=...)``); without,
            Ray's own default (a running local cluster, else a new one).
            Ignored when Ray is already initialized.
        threads: worker threads per task (each task asks Ray for as many CPUs).
        max_retries: how often a task whose worker died is run again.
        **options: every tracker and extraction option of ``primtrack batch``
            (``particles``, ``seed``, ``fps``, ``body``, ...).
    """
    import ray

    paths = [os.path.abspath(os.fspath(v)) for v in videos]
    n = len(paths)
    cameras = _per_video(camera, n, "camera")
    backgrounds = _per_video(background, n, "background")
    items = [(v, b, c) for v, b, c in zip(paths, backgrounds, cameras)]
    out = os.path.abspath(os.fspath(out))
    primitives = os.path.abspath(os.fspath(primitives))
    for key in ("body",):
        if options.get(key) is not None:
            options[key] = os.path.abspath(os.fspath(options[key]))
    plan = _native.batch_plan(out, items)
    if not ray.is_initialized():
        ray.init(address=address, log_to_driver=False)
    task = ray.remote(_track_one).options(num_cpus=threads, max_retries=max_retries)
    pending = {
        name: task.remote(out, item, name, primitives, "front", threads, options)
        for item, (name, done) in zip(items, plan)
        if not done
    }
    failures = {}
    for name, ref in pending.items():
        try:
            error = ray.get(ref)
        except Exception as e:  # a task that failed even after its retries
            error = f"{type(e).__name__}: {e}"
        if error is not None:
            failures[name] = error
    return _native.batch_write_summary(out, items, failures)
