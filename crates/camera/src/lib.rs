//! The one linearized camera model of the project: pixels, Jacobians and visibility.
//!
//! Nothing else in the workspace projects points. The camera frame is OpenCV
//! optical (x right, y down, z forward); a camera-frame point $p_c = (x, y, z)$ in
//! front of the near plane maps to normalized $(x / z, y / z)$, through optional
//! Brown–Conrady distortion ([`BrownConrady`]), to the pixel
//! $(f_x x_d + c_x, f_y y_d + c_y)$ ([`PinholeIntrinsics`]).
//!
//! Poses follow the project convention: `t_world_camera` maps camera coordinates to
//! world coordinates, tangent $\xi = [\rho; \varphi]$, right perturbation
//! $T = \bar T \cdot \mathrm{Exp}(\xi)$. [`ViewProjector`] precomputes one view
//! (camera pose, object pose) and then projects object-frame points with
//! $\partial (u, v) / \partial \xi$ for the object pose, the camera pose and the point.
//! Visibility is data ([`Visibility`]), never an error. [`kernel`] holds the same model
//! as `#[inline(always)]` pieces for fused, vectorised kernels.
//!
//! Derivations: `docs/derivations/projection.md`.
//!
//! ```
//! use approx::assert_relative_eq;
//! use camera::{Camera, PinholeIntrinsics, ViewProjector, Visibility};
//! use nalgebra::{Point3, Vector3};
//! use pose_belief::{Se3, So3};
//!
//! let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.1)?;
//! let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 3.0));
//! let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
//! let p_object = Point3::new(0.3, 0.0, 0.0);
//! assert_eq!(view.project(&p_object, None).visibility, Visibility::Seen);
//! let h = view.d_uv_d_xi_object(&p_object).ok_or("not projectable")?;
//! // Sliding the object 1 m sideways at 3 m depth moves the pixel by f / z = 200 px.
//! assert_relative_eq!(h[(0, 0)], 200.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod distortion;
mod error;
mod intrinsics;
pub mod json;
pub mod kernel;
mod model;
mod noise;
mod points;
mod projector;

pub use distortion::{BrownConrady, Distortion, MAX_NORMALIZED_RADIUS};
pub use error::CameraError;
pub use intrinsics::PinholeIntrinsics;
pub use model::Camera;
pub use noise::PixelNoise;
pub use points::{
    BOUND_RADIUS_MARGIN, BoundingSphere, NORMAL_UNIT_TOLERANCE, NormalColumns, ObjectPoints,
};
pub use projector::{PointJacobians, PointProjection, ViewProjector, Visibility};
