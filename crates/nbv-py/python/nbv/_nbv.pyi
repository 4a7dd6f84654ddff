"""Type stubs of the extension module nbv._nbv (re-exported by ``nbv``).

Conventions: xi = [rho; phi] (translation first, metres; rotation vector,
radians); right perturbation T = T_bar @ Exp(xi); ``t_world_x`` maps X-frame
points to the world; OpenCV camera axes (x right, y down, z forward). Arrays
are float64 (C- or F-ordered); the shapes are in the docstrings.
"""

from os import PathLike
from types import ModuleType
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
ArrayIn = npt.NDArray[np.float64]

__version__: str

class Ranking:
    """Candidate views, best score first (ties: smaller id first); the numbers
    and order of ``nbv rank --format json``."""

    @property
    def ids(self) -> list[str]: ...
    @property
    def gain(self) -> F64:
        """(K,) expected information gain, nats."""
    @property
    def cost(self) -> F64:
        """(K,) motion cost from the current view."""
    @property
    def score(self) -> F64:
        """(K,) gain - lam * cost."""
    @property
    def seen(self) -> I64:
        """(K,) object points seen."""
    @property
    def hidden(self) -> I64:
        """(K,) object points that pass every test except occlusion."""
    @property
    def index(self) -> I64:
        """(K,) position of each view in the input."""
    @property
    def posterior_std(self) -> F64:
        """(K, 6) posterior std per axis [rho; phi] (m, rad)."""
    @property
    def hypothesis_mi(self) -> Optional[F64]:
        """(K, 2) [lower, upper] bounds on the information about which pose hypothesis is true (nats); None without hypotheses."""
    @property
    def t_world_camera(self) -> F64:
        """(K, 4, 4) camera poses."""
    @property
    def prior_entropy(self) -> float: ...
    @property
    def prior_std(self) -> F64:
        """(6,) prior std per axis."""
    @property
    def std_axes(self) -> list[Optional[str]]:
        """Name of each std column: rho_x ... phi_z, or a symmetry quotient's coordinates (None: padding)."""
    @property
    def lam(self) -> float: ...
    def to_json(self, top: Optional[int] = None) -> str:
        """The exact text of ``nbv rank --format json [--top N]``."""
    def __len__(self) -> int: ...

class Selection:
    """Views picked by (distorted) greedy; the numbers of ``nbv select --format json``."""

    @property
    def ids(self) -> list[str]: ...
    @property
    def marginal_gain(self) -> F64: ...
    @property
    def cost(self) -> F64: ...
    @property
    def score(self) -> F64: ...
    @property
    def total_gain(self) -> float: ...
    @property
    def total_cost(self) -> float: ...
    @property
    def total_score(self) -> float: ...
    @property
    def upper_bound(self) -> float: ...
    @property
    def posterior_std(self) -> F64: ...
    @property
    def std_axes(self) -> list[Optional[str]]: ...
    @property
    def visit_order(self) -> list[str]: ...
    @property
    def method(self) -> str: ...
    @property
    def lam(self) -> float: ...
    def to_json(self) -> str: ...
    def __len__(self) -> int: ...

class Camera:
    """Pinhole camera, OpenCV optical axes; distortion as OpenCV's (k1, k2, p1, p2, k3)."""

    def __init__(
        self,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        width: int,
        height: int,
        near: float = 0.05,
        distortion: Optional[Sequence[float]] = None,
    ) -> None: ...
    @property
    def fx(self) -> float: ...
    @property
    def fy(self) -> float: ...
    @property
    def cx(self) -> float: ...
    @property
    def cy(self) -> float: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def near(self) -> float: ...
    @property
    def distortion(self) -> Optional[tuple[float, float, float, float, float]]: ...

class PoseGaussian:
    """Belief over T_world_object: mean (4, 4), covariance (6, 6) over [rho; phi], right perturbation."""

    def __init__(self, t_world_object: ArrayIn, covariance: ArrayIn) -> None: ...
    @staticmethod
    def from_foundationpose(
        ob_in_cam: ArrayIn,
        translation_std: float,
        rotation_std: float,
        t_world_camera: Optional[ArrayIn] = None,
    ) -> PoseGaussian:
        """ob_in_cam (4, 4) or (3, 4) T_camera_object; mean t_world_camera @ ob_in_cam."""
    @property
    def t_world_object(self) -> F64: ...
    @property
    def covariance(self) -> F64: ...
    @property
    def std(self) -> F64: ...
    @property
    def entropy_nats(self) -> float: ...
    def in_frame(self, t_other_world: ArrayIn) -> PoseGaussian: ...
    def inverse(self) -> PoseGaussian: ...

class Scene:
    """A validated scene file (docs/scene-format.md)."""

    @staticmethod
    def from_file(path: Union[str, PathLike[str]]) -> Scene: ...
    @staticmethod
    def from_json(text: str, base_dir: Optional[Union[str, PathLike[str]]] = None) -> Scene: ...
    def to_json(self) -> str: ...
    def rank(
        self, threads: Optional[int] = None, lam: Optional[float] = None, top: Optional[int] = None
    ) -> Ranking: ...
    def select(
        self,
        k: int,
        method: str = "greedy",
        path: bool = False,
        threads: Optional[int] = None,
        lam: Optional[float] = None,
    ) -> Selection: ...
    def check(self) -> None: ...
    @property
    def ids(self) -> list[str]: ...
    @property
    def candidates(self) -> F64:
        """(K, 4, 4) T_world_camera."""
    @property
    def camera(self) -> Camera: ...
    @property
    def sigma_px(self) -> float: ...
    @property
    def belief(self) -> PoseGaussian: ...
    @property
    def points(self) -> F64:
        """(N, 3) model points, object frame."""
    @property
    def normals(self) -> Optional[F64]: ...
    @property
    def current_view(self) -> Optional[F64]: ...
    @property
    def lam(self) -> float: ...
    @property
    def translation_weight(self) -> float: ...
    @property
    def rotation_weight(self) -> float: ...
    def __len__(self) -> int: ...

class ActiveLoop:
    """The sense -> update -> stop loop, one step at a time, on your own measurements."""

    def __init__(
        self,
        scene: Scene,
        stop: str = "std:0.001,0.01+views:10",
        huber_px: Optional[float] = None,
        allow_repeats: bool = False,
    ) -> None: ...
    def rank(self, threads: Optional[int] = None) -> Ranking: ...
    def next_view(self, threads: Optional[int] = None) -> Optional[str]: ...
    def update(self, view_id: str, point_indices: Sequence[int], uv: ArrayIn) -> dict[str, Any]: ...
    def stop_reason(self) -> Optional[dict[str, Any]]: ...
    @property
    def belief(self) -> PoseGaussian: ...
    @property
    def current_view(self) -> Optional[F64]: ...
    @property
    def taken(self) -> list[str]: ...
    @property
    def views_taken(self) -> int: ...
    @property
    def total_cost(self) -> float: ...

def rank(
    camera: Camera,
    belief: PoseGaussian,
    points: ArrayIn,
    candidates: ArrayIn,
    sigma_px: float = 1.0,
    normals: Optional[ArrayIn] = None,
    ids: Optional[Sequence[str]] = None,
    lam: float = 0.0,
    current_view: Optional[ArrayIn] = None,
    threads: Optional[int] = None,
    translation_weight: float = 1.0,
    rotation_weight: float = 0.0,
    top: Optional[int] = None,
) -> Ranking:
    """points (N, 3), candidates (K, 4, 4) T_world_camera, normals (N, 3)."""

def view_information(
    camera: Camera,
    t_world_object: ArrayIn,
    points: ArrayIn,
    t_world_camera: ArrayIn,
    sigma_px: float = 1.0,
    normals: Optional[ArrayIn] = None,
) -> F64:
    """The (6, 6) Fisher information J over [rho; phi]."""

def gain_nats(covariance: ArrayIn, information: ArrayIn) -> float:
    """1/2 logdet(I + covariance @ information), nats."""

def evaluate_scene(
    path: Union[str, PathLike[str]],
    label: str,
    scene_index: int,
    k: int,
    policies: Optional[Sequence[str]] = None,
    trials: int = 1,
    seed: int = 0,
    stop: Optional[str] = None,
) -> dict[str, Any]:
    """nbv-eval on one scene file: {"records": [...], "not_computed": [...]} (use nbv.suite)."""

se3: ModuleType
covariance: ModuleType
