"""diffeolab: learning diffeomorphism models of robotic sensorimotor cascades
(A. Censi, ICRA 2012) from NumPy arrays.

Conventions: phi is a pull-back (after command j, y1[i] ~ y0[phi[j, i]]);
gamma is uncertainty (larger = less certain). Errors are DiffeolabError
(a ValueError) with the messages of the `diffeolab` CLI.
"""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Command = Union[int, Sequence[float], npt.NDArray[np.float64]]
Window = Union[int, Tuple[int, int], None]

class DiffeolabError(ValueError):
    """Bad input or a damaged file; the message is the CLI's."""

def fit(
    frames: ArrayLike,
    commands: ArrayLike,
    *,
    window: Window = None,
    interval: int = 1,
    wrap: str = "none",
    aggregation: str = "none",
    aggregation_radius: Tuple[int, int] = (1, 1),
    images: Optional[str] = None,
    min_tuples: int = 10,
    method: str = "paper",
    contrast: float = 4.0,
    source: Optional[Dict[str, Any]] = None,
) -> "Model":
    """Learn one map per distinct command, as `diffeolab fit` does.

    frames: (T, H, W) or (T, N) (a 1D domain of N cells), float32 (read in
        place when C-contiguous), float64 or uint8.
    commands: (T, d) or (T - 1, d) for any d >= 1 (or (T,)); row k is the
        command applied between frames k and k + 1.
    window: the search radius R or (R, C) in cells (a (2R+1) x (2C+1)
        window); default 7 on each axis longer than one cell.
    interval: frames per tuple (y_k, u_k, y_{k+K}), the command held on
        rows k ... k+K-1.
    wrap: which axes wrap around: "rows", "cols", "both" or "none".
    aggregation: "none", "box" or "gaussian" pooling of costs over
        `aggregation_radius` (rows, cols) neighbouring cells.
    images: "f32" or "u8" (the exact 8-bit learner on values 0..255);
        default "u8" for uint8 frames, else "f32".
    min_tuples: fewest tuples a command needs.
    method, contrast: recorded in the model (the structure rule `fit`
        reports); checked as the CLI checks them.
    source: where the data came from, recorded in the model's meta
        (default: {"frames": "(Python array)", "commands": "(Python array)"};
        pass {"frames": PATH, "commands": PATH} to get the bytes of
        `diffeolab fit --frames PATH --commands PATH`).

    The GIL is released while learning.
    """

class Model:
    """A learned model: one map phi_j with its uncertainty per command."""

    @staticmethod
    def load(path: Union[str, PathLike]) -> "Model":
        """Read a model.npz written by diffeolab or Model.save."""
    def save(self, path: Union[str, PathLike]) -> None:
        """Write model.npz (the bytes diffeolab writes)."""
    @property
    def commands(self) -> npt.NDArray[np.float64]:
        """(n, d) command values, in alphabet order."""
    @property
    def domain_shape(self) -> Tuple[int, int]:
        """(H, W); H = 1 for a 1D domain."""
    @property
    def phi(self) -> npt.NDArray[np.int32]:
        """(n, H, W, 2) source cell (row, column) of each cell."""
    @property
    def gamma(self) -> npt.NDArray[np.float32]:
        """(n, H, W) uncertainty, larger = less certain."""
    @property
    def certainty(self) -> npt.NDArray[np.float32]:
        """(n, H, W) argmin margin, larger = more certain."""
    @property
    def inverse(self) -> Optional[Dict[str, npt.NDArray[Any]]]:
        """The learned inverses: {"phi", "gamma", "certainty"}, or None."""
    @property
    def flow(self) -> Optional[npt.NDArray[np.float32]]:
        """(n, H, W, 2) sub-cell pull-back displacement, or None."""
    @property
    def counts(self) -> npt.NDArray[np.uint64]:
        """(n,) tuples learned from, per command."""
    @property
    def meta(self) -> Dict[str, Any]:
        """The model's metadata."""
    def structure(self, method: str = "paper", contrast: float = 4.0) -> Dict[str, Any]:
        """Null commands, redundant groups and reversible pairs (as command
        values and as indices), the tables and the detection explanation,
        as `diffeolab analyse` finds them."""
    def predict(
        self, y: ArrayLike, sequence: Sequence[Command]
    ) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        """(values, gamma), each (k, ...) with y's shape: the observation
        after each prefix of `sequence`, and its uncertainty."""
    def apply(self, y: ArrayLike, command: Command) -> npt.NDArray[np.float32]:
        """The observation after `command`: y1[i] = y[phi(i)]."""

class Learner:
    """An incremental learner of one map per command."""

    def __init__(
        self,
        shape: Union[int, Tuple[int, int]],
        commands: ArrayLike,
        *,
        window: Window = None,
        wrap: str = "none",
        aggregation: str = "none",
        aggregation_radius: Tuple[int, int] = (1, 1),
        images: str = "f32",
    ) -> None:
        """A learner on observations of `shape` ((H, W) or N) for the
        distinct rows of `commands` ((n, d))."""
    def update(self, command: Command, y0: ArrayLike, y1: ArrayLike) -> None:
        """Learn from one tuple: `command` (index or value) took y0 to y1."""
    @property
    def counts(self) -> List[int]:
        """Tuples learned so far, per command."""
    def state(self) -> bytes:
        """The sufficient statistics as the bytes of a state file (.npz)."""
    def merge(self, other: "Learner") -> None:
        """Add the statistics of `other` (same shape, commands, settings)."""
    def finish(self) -> Model:
        """The model learned so far (the learner can go on learning)."""
