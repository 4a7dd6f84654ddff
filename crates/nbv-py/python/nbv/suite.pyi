"""Stubs of nbv.suite (nbv-eval's runner, serially or on Dask)."""

from os import PathLike
from typing import Any, Iterable, Optional, Sequence, Union

Path_ = Union[str, PathLike[str]]
POLICIES: tuple[str, ...]

def evaluate(
    path: Path_,
    scene_index: int = 0,
    *,
    k: int = 3,
    policies: Optional[Sequence[str]] = None,
    trials: int = 1,
    seed: int = 0,
    stop: Optional[str] = None,
    label: Optional[str] = None,
) -> dict[str, Any]: ...
def run(
    scenes: Iterable[Path_],
    *,
    k: int = 3,
    policies: Optional[Sequence[str]] = None,
    trials: int = 1,
    seed: int = 0,
    stop: Optional[str] = None,
    labels: Optional[Sequence[str]] = None,
    client: Any = None,
    dataframe: Optional[bool] = None,
) -> Any:
    """A list of dicts, or a pandas DataFrame (one row per scene and policy)."""
