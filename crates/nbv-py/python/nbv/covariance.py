"""Covariance conversions from pose-belief (docs/conventions.md).

nbv's covariances are over xi = [rho; phi] with the right perturbation
T = T_bar @ Exp(xi). Each function applies a linear map A of the tangent as
A @ cov @ A.T:

- ``left_from_right(t, cov)`` / ``right_from_left(t, cov)``: world-frame
  (left) perturbation, Ad_T cov Ad_T^T;
- ``gtsam_from_right(cov)`` / ``right_from_gtsam(cov)``: GTSAM Pose3
  (rotation first), bit-exact block swap;
- ``ros_parent_frame_from_right(t, cov)`` / ``right_from_ros_parent_frame``:
  ROS PoseWithCovariance read in the parent frame; ``ros_child_frame_*``:
  the child-frame reading (the identity); ``from_row_major`` /
  ``to_row_major``: ROS's float64[36];
- ``right_in_frame(t_other_world, cov)`` (unchanged) and
  ``left_in_frame(t_other_world, cov)``: a change of reference frame;
- ``right_of_inverse(t, cov)``: the covariance of the inverse pose.
"""

from ._nbv import covariance as _cov

left_from_right = _cov.left_from_right
right_from_left = _cov.right_from_left
gtsam_from_right = _cov.gtsam_from_right
right_from_gtsam = _cov.right_from_gtsam
ros_parent_frame_from_right = _cov.ros_parent_frame_from_right
right_from_ros_parent_frame = _cov.right_from_ros_parent_frame
ros_child_frame_from_right = _cov.ros_child_frame_from_right
right_from_ros_child_frame = _cov.right_from_ros_child_frame
right_in_frame = _cov.right_in_frame
left_in_frame = _cov.left_in_frame
right_of_inverse = _cov.right_of_inverse
from_row_major = _cov.from_row_major
to_row_major = _cov.to_row_major

__all__ = [
    "from_row_major",
    "gtsam_from_right",
    "left_from_right",
    "left_in_frame",
    "right_from_gtsam",
    "right_from_left",
    "right_from_ros_child_frame",
    "right_from_ros_parent_frame",
    "right_in_frame",
    "right_of_inverse",
    "ros_child_frame_from_right",
    "ros_parent_frame_from_right",
    "to_row_major",
]
