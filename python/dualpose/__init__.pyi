"""Type stub of dualpose (docs/python.md). Arrays are float64 numpy arrays with any leading batch
shape; each form's trailing shape is FORMS[form]:

  dual_quaternion (8,) real w x y z, dual w x y z; matrix (4, 4); position_quaternion (7,)
  position x y z, orientation w x y z; dual_tensor (2, 3, 3) primal, dual; rodrigues (6,) vector
  primal 3, dual 3; screw (12,) angle, displacement, axis primal 3, axis dual 3, point 3, pitch;
  exponential (6,) primal 3, dual 3. A JSON null is NaN.
"""

from typing import Any, Iterable, Iterator, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
FORMS: dict[str, Tuple[int, ...]]
METHODS: list[str]
HOLDS: list[str]
GAP_POLICIES: list[str]

Form = Literal["dual_quaternion", "dual_tensor", "matrix", "position_quaternion", "rodrigues", "screw", "exponential"]
Frame = Literal["space", "body"]
ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]
PoseTuple = Tuple[str, int, int, Array]

class InputError(ValueError):
    """A pose, sample or line the codecs refuse (a ValueError)."""

def convert(x: ArrayLike, src: Form, dst: Form, *, order: int = 2, branch: int = 0) -> Array:
    """(..., *FORMS[src]) -> (..., *FORMS[dst]); ValueError naming the row for an invalid pose."""

def cayley(v: ArrayLike, order: int, *, to: Form = "dual_quaternion") -> Array:
    """cay_n of Rodrigues dual vectors (..., 6) -> (..., *FORMS[to])."""

def cayley_inverse(pose: ArrayLike, order: int, branch: Union[int, Literal["all"]] = 0, *,
                   form: Form = "dual_quaternion") -> Array:
    """Rodrigues dual vectors v_k (..., 6), NaN where singular; branch="all": (..., n, 6)."""

def tangent(v: ArrayLike, order: int) -> Tuple[Array, Array]:
    """S and T (each (..., 2, 3, 3)) of Rodrigues dual vectors (..., 6); S NaN where singular."""

def integrate(samples: Iterable[Mapping[str, Any]], *, to: Union[Form, Sequence[Form]] = "dual_quaternion",
              errors: Literal["line", "raise"] = "line", method: str = ..., hold: str = ..., order: int = ...,
              initial: Union[Mapping[str, Any], str] = ..., max_step: float = ..., gap_policy: str = ...,
              max_gap_ns: int = ..., history_s: float = ..., reorder_window_s: float = ...) -> list[dict[str, Any]]:
    """The output lines of `dualpose integrate` with the same options, bit for bit."""

class Integrator:
    def __init__(self, *, method: str = ..., hold: str = ..., order: int = ...,
                 initial: Union[Mapping[str, Any], str] = ..., max_step: float = ..., gap_policy: str = ...,
                 max_gap_ns: int = ..., history_s: float = ..., reorder_window_s: float = ...) -> None: ...
    def push(self, body: str, stamp_ns: int, seq: int, frame: Frame, twist: ArrayLike) -> str: ...
    def push_many(self, bodies: Union[str, Sequence[str]], stamps: ArrayLike, seqs: ArrayLike,
                  frames: Union[Frame, Sequence[Frame], ArrayLike], twists: ArrayLike, *,
                  form: Form = "dual_quaternion") -> Array: ...
    def set_pose(self, body: str, stamp_ns: int, pose: ArrayLike, *, form: Form = "dual_quaternion") -> str: ...
    def pose(self, body: str, form: Form = "dual_quaternion", *, branch: int = 0) -> Array: ...
    def stamp_ns(self, body: str) -> int: ...
    def seq(self, body: str) -> int: ...
    @property
    def bodies(self) -> list[str]: ...
    def line(self, line: Mapping[str, Any]) -> Optional[dict[str, Any]]: ...

class PoseSubscriber:
    def __init__(self, form: Form = "dual_quaternion", *, order: int = 2, branch: int = 0,
                 domain: Optional[int] = None, prefix: str = "dualpose/", depth: int = 1000) -> None: ...
    def take(self, timeout: float = 1.0) -> list[PoseTuple]: ...
    def __iter__(self) -> Iterator[PoseTuple]: ...
    def __next__(self) -> PoseTuple: ...
    @property
    def matched_writers(self) -> int: ...
    def wait_for_writers(self, n: int = 1, timeout: float = 10.0) -> bool: ...
    def close(self) -> None: ...
    def __enter__(self) -> "PoseSubscriber": ...
    def __exit__(self, *args: Any) -> None: ...

class TwistPublisher:
    def __init__(self, *, domain: Optional[int] = None, prefix: str = "dualpose/", depth: int = 1000,
                 durability: Literal["transient-local", "volatile"] = "transient-local") -> None: ...
    def send(self, body: str, stamp_ns: int, seq: int, frame: Frame, twist: ArrayLike) -> None: ...
    @property
    def matched_readers(self) -> int: ...
    def wait_for_readers(self, n: int = 1, timeout: float = 10.0) -> bool: ...
    def wait_for_acks(self, timeout: float = 10.0) -> bool: ...
    def close(self) -> None: ...
    def __enter__(self) -> "TwistPublisher": ...
    def __exit__(self, *args: Any) -> None: ...

def set_pose(body: str, pose: ArrayLike, *, form: Form = "dual_quaternion", stamp_ns: Optional[int] = None,
             domain: Optional[int] = None, prefix: str = "dualpose/", timeout: float = 10.0) -> None: ...
