"""nbv: next-best-view planning for pose estimation, from Python.

A thin layer over the nbv Rust crates: every number comes from them. Rank a
robot camera's candidate views by the information each would give about an
object's pose (nats), traded against the cost of moving there.

Conventions (docs/conventions.md):

- a tangent vector is xi = [rho; phi]: translation first (metres), then the
  rotation vector (radians);
- poses are perturbed on the **right**, T = T_bar @ Exp(xi), so a pose
  covariance (6x6 over [rho; phi]) lives in the object's own frame;
- ``t_world_x`` (``T_world_X``) is a 4x4 rigid transform mapping X-frame
  points to the world: ``p_world = t_world_camera @ p_camera``;
- cameras use OpenCV's optical axes: x right, y down, z forward.

Arrays are float64 numpy arrays (C- or F-ordered); a wrong shape, dtype or a
NaN raises ``ValueError`` naming the argument. Rust errors become
``ValueError`` (bad input) or ``RuntimeError`` (numerical failure). Long calls
release the GIL.

Modules: :mod:`nbv.se3` (exp, log, adjoint), :mod:`nbv.covariance`
(conversions to GTSAM, ROS, left perturbation, change of frame),
:mod:`nbv.suite` (many scenes, serially or on Dask).
"""

from . import covariance, se3, suite
from ._nbv import (
    ActiveLoop,
    Camera,
    PoseGaussian,
    Ranking,
    Scene,
    Selection,
    __version__,
    gain_nats,
    rank,
    view_information,
)

__all__ = [
    "ActiveLoop",
    "Camera",
    "PoseGaussian",
    "Ranking",
    "Scene",
    "Selection",
    "__version__",
    "covariance",
    "gain_nats",
    "rank",
    "se3",
    "suite",
    "view_information",
]
