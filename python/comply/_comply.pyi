"""Type stubs of the compiled module `comply._comply` (re-exported by `comply`)."""

import pathlib
from os import PathLike
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, PathLike[str]]
_Backend = Literal["auto", "gpu", "cpu"]

class Error(Exception):
    """A comply call failed; the message is the library's sentence saying what and where."""

class BadInput(Error):
    """The input is at fault: the message names the file, line and key."""

class Task:
    """A validated task file."""

    @staticmethod
    def load(path: _Path) -> "Task":
        """Reads and validates the task file at `path`; mesh paths are relative to its folder."""
    @staticmethod
    def from_toml(text: str, base_dir: _Path = ...) -> "Task":
        """Validates task-file text; mesh paths are relative to `base_dir`."""
    @property
    def name(self) -> str: ...
    @property
    def fingerprint(self) -> str: ...
    @property
    def notes(self) -> List[str]:
        """What loading repaired or noted, one sentence each (the CLI's `note:` lines)."""
    @property
    def file(self) -> "pathlib.Path": ...
    def sample(
        self, samples: Optional[int] = None, seed: Optional[int] = None, backend: _Backend = "auto"
    ) -> Dict[str, Any]:
        """Samples the task (GIL released); the report `comply sample --report` writes."""
    def build(
        self,
        samples: Optional[int] = None,
        seed: Optional[int] = None,
        backend: _Backend = "auto",
        cell: Optional[float] = None,
        margin: Optional[float] = None,
        rollouts: Optional[int] = None,
        rollout_states: Optional[int] = None,
    ) -> "Map":
        """Samples, solves and builds the compliance map (GIL released). `rollouts`: closed-loop
        rollouts per state and action, `rollout_states`: the most model states they explore
        (defaults: the task's `[build]`)."""
    def simulate(
        self,
        map: Optional["Map"] = None,
        trials: int = 100,
        seed: Optional[int] = None,
        baseline: Literal["push", "spiral", "tilt"] = "push",
    ) -> Dict[str, Any]:
        """Closed-loop campaign under `map`, or without one the `baseline`, on the same seeds
        (GIL released); the report `comply simulate --report` writes."""
    def draw_states(
        self, report: Dict[str, Any], top: int = 12, format: Literal["png", "svg"] = "png"
    ) -> bytes:
        """The `top` most frequent states of `report` (a run of this task) drawn on the parts,
        contacts highlighted (GIL released); the bytes `comply plot --states` writes."""
    def animate(
        self,
        map: Optional["Map"] = None,
        trial: int = 0,
        seed: Optional[int] = None,
        baseline: Literal["push", "spiral", "tilt"] = "push",
        format: Literal["gif", "svg"] = "gif",
    ) -> bytes:
        """Trial `trial` of the campaign `simulate` runs with these arguments, animated (GIL
        released); the bytes `comply simulate --animate` writes."""
    def features(self) -> List[Dict[str, Any]]:
        """Every vertex, edge, face and curved surface of the parts by their contact labels (`comply features --json`)."""

class Hit:
    """The answer to `Map.query`."""

    state: int
    key: str
    twist: Optional[List[float]]
    distance: float
    signature: List[float]
    inside: bool
    cone: bool
    ambiguous: bool
    resolution: Optional[Literal["joint", "majority", "simplest"]]
    command: Literal["transition", "track", "hold", "unrecoverable"]
    next: Optional[int]
    candidates: List[Tuple[int, float]]

class Map:
    """A compliance map: sensed wrench -> corrective twist."""

    @staticmethod
    def read(path: _Path) -> "Map":
        """Reads a `.cmap` file; a missing, foreign or damaged file raises `BadInput`."""
    def write(self, path: _Path) -> None: ...
    @property
    def report(self) -> Optional[Dict[str, Any]]:
        """The build report for a map from `Task.build`; None for a map read from a file."""
    @property
    def task(self) -> str: ...
    @property
    def entries(self) -> int: ...
    @property
    def cell(self) -> float:
        """The side of the map's cells in the scaled wrench space [f; m/L] (N)."""
    @property
    def length_scale(self) -> float:
        """The length scale L (m)."""
    @property
    def sensor_radius(self) -> float:
        """The force-sensor error bound (scaled N)."""
    def points(self) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
        """The representative contact wrenches (M, 6) (N, N·m) and their states (M,)."""
    def query(self, w: Sequence[float]) -> Optional[Hit]:
        """The command for one sensed wrench, or None when no state's region reaches it."""
    def query_batch(self, w: npt.NDArray[np.float64]) -> Dict[str, npt.NDArray[Any]]:
        """`query` for each row of an (N, 6) float64 array: state, twist, distance, inside,
        ambiguous, candidates, weights."""
    def states(self) -> List[Dict[str, Any]]: ...
