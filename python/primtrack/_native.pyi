"""Type stubs of primtrack's compiled bindings."""

import os
from typing import Any, Iterator, Sequence

__version__: str
CAMERA_PRESETS: list[str]

_Path = str | os.PathLike[str]

class PrimitiveSet:
    """A set of motion primitives, one per activity."""

    @staticmethod
    def load(dir: _Path) -> PrimitiveSet:
        """Loads a set that ``primtrack learn`` (or ``save``) wrote."""
    def save(self, dir: _Path, force: bool = False) -> None:
        """Writes the set to a new or empty folder (``force``: replace an earlier output)."""
    @property
    def activities(self) -> list[str]:
        """The activities, one per primitive."""
    @property
    def folder(self) -> str | None:
        """The folder the set was loaded from or saved to."""
    def info(self) -> list[dict[str, Any]]:
        """One dict per primitive, as ``primtrack primitives --json``."""
    def __len__(self) -> int: ...

class Camera:
    """A pinhole camera: a preset placed for the figure, or a camera file."""

    @staticmethod
    def preset(
        name: str,
        width: int,
        height: int,
        elevation: float | None = None,
        pitch: float | None = None,
        azimuth: float | None = None,
    ) -> Camera:
        """A preset (front, side, top, diag) with an image of width x height, raised to
        ``elevation`` and tilted to ``pitch`` (degrees) if given, and placed from ``azimuth``
        (degrees about the vertical from +z, counter-clockwise seen from above) instead of in
        front of the figure if given."""
    @staticmethod
    def from_json(path: _Path) -> Camera:
        """A camera JSON file, as ``primtrack synth`` writes it."""
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...

class Tracker:
    def __init__(
        self,
        primitives: PrimitiveSet,
        camera: Camera,
        particles: int = 100,
        seed: int = 0,
        threads: int | None = None,
        fps: float | None = None,
        **options: Any,
    ) -> None: ...
    def process(self, mask: bytes, width: int, height: int) -> str:
        """Tracks one mask (one byte per pixel); returns its frames.jsonl line."""
    def offline(self) -> list[str | None]: ...
    @property
    def activities(self) -> list[str]: ...
    @property
    def joint_names(self) -> list[str]: ...
    def camera_json(self) -> str: ...

class Silhouettes(Iterator[tuple[bytes, int, int]]):
    def __next__(self) -> tuple[bytes, int, int]: ...

def learn(
    files: Sequence[_Path], out: _Path | None = None, force: bool = False, **options: Any
) -> PrimitiveSet: ...
def track(
    primitives: PrimitiveSet | _Path,
    silhouettes: _Path | None = None,
    video: _Path | None = None,
    camera: Camera | _Path | None = None,
    out: _Path | None = None,
    force: bool = False,
    threads: int | None = None,
    fps: float | None = None,
    body: _Path | None = None,
    truth: _Path | None = None,
    overlay: bool = False,
    **options: Any,
) -> list[str]: ...
def silhouettes(video: _Path, background: _Path | None = None, **options: Any) -> Silhouettes: ...
def batch_plan(
    out: _Path, videos: Sequence[tuple[_Path, _Path | None, str | None]]
) -> list[tuple[str, bool]]: ...
def batch_track_one(
    out: _Path,
    video: tuple[_Path, _Path | None, str | None],
    name: str,
    primitives: _Path,
    camera: str,
    threads: int | None = None,
    fps: float | None = None,
    body: _Path | None = None,
    **options: Any,
) -> str | None: ...
def batch_write_summary(
    out: _Path,
    videos: Sequence[tuple[_Path, _Path | None, str | None]],
    failures: dict[str, str],
) -> dict[str, Any]: ...
def read_mask(path: _Path) -> tuple[bytes, int, int]: ...
