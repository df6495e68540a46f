"""Type stubs of tumble's extension module (python/src/lib.rs)."""
from os import PathLike
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike]
_Vectors = npt.NDArray[np.float64]  # shape (N, 3), float64, in the order of Simulation.ids

class TumbleError(Exception):
    """tumble refused a case, an array or a step; the message names the file, key and fix."""

class Simulation:
    """A DEM simulation built from a case file. Every array is in ascending particle id."""

    @staticmethod
    def from_case(path: _Path) -> "Simulation": ...
    @staticmethod
    def from_toml(text: str, base_dir: Optional[_Path] = None) -> "Simulation": ...
    def step(self, n: int = 1) -> None:
        """Advance n DEM steps, releasing the GIL."""
    def step_with_external_forces(
        self, forces: _Vectors, dt: float, torques: Optional[_Vectors] = None
    ) -> dict[str, Any]:
        """Advance dt (a whole number of DEM steps) with the loads held; the coupling report."""
    def add_particles(
        self,
        positions: _Vectors,
        radii: Sequence[float],
        velocities: Optional[_Vectors] = None,
        angular_velocities: Optional[_Vectors] = None,
        material: int = 0,
        tag: int = 0,
    ) -> list[int]: ...
    def remove_particles(self, ids: Sequence[int]) -> None: ...
    def solid_fraction(
        self, origin: Sequence[float], cell: Sequence[float], dims: Sequence[int]
    ) -> npt.NDArray[np.float64]:
        """Solid fraction per cell, shape dims, index [i, j, k]; volumes split exactly."""
    def write_state(self, path: _Path) -> None:
        """The particles' state as final.csv (a [[particles]] file group starts from it)."""
    def open_timeseries(self, dir: _Path) -> None:
        """Creates dir/timeseries.csv (and its columns file), as a tumble run's, for rows."""
    def write_timeseries(self) -> None:
        """Appends the current state's row (time, contacts, loads) to the open series."""
    def write_vtp(self, path: _Path) -> None:
        """A VTK PolyData snapshot of the particles, as the run's vtk/ series."""
    def set_threads(self, threads: int) -> None: ...
    @property
    def threads(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def steps(self) -> int: ...
    def __len__(self) -> int: ...
    @property
    def ids(self) -> npt.NDArray[np.uint64]: ...
    @property
    def positions(self) -> _Vectors: ...
    @property
    def velocities(self) -> _Vectors: ...
    @property
    def angular_velocities(self) -> _Vectors: ...
    @property
    def radii(self) -> npt.NDArray[np.float64]: ...
    @property
    def masses(self) -> npt.NDArray[np.float64]: ...
    @property
    def materials(self) -> npt.NDArray[np.uint16]: ...

def run(case: _Path, out: _Path, threads: int = 0, overwrite: bool = False) -> dict[str, Any]:
    """Run a case file to its end in a folder, as `tumble run`; the GIL is released."""

def analyze(run_dir: _Path) -> dict[str, Any]:
    """The summary of a run folder (what `tumble analyze` writes as summary.json)."""
