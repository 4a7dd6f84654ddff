//! The per-point pieces of the pinhole model as `#[inline(always)]` pure functions
//! on plain `f64`, for fused kernels that process points in SIMD lanes.
//!
//! [`ViewProjector`](crate::ViewProjector) is built from these same functions, so a
//! kernel that uses them (such as `fisher::accumulate`) projects exactly like the
//! rest of the project. Nothing here allocates or branches on data: conditions come
//! back as `bool`s for the caller to turn into lane masks.
//!
//! The reduced Jacobian: with $A = \partial (u, v) / \partial p_c$ (2x3) and
//! $q = R_{co} p_o$,
//!
//! $$
//! \frac{\partial (u, v)}{\partial \xi} = G \cdot \mathrm{blockdiag}(R_{co}, R_{co}), \quad
//! G = [A, -A \lbrack q \rbrack_\times], \quad \text{row } i \text{ of } G = [a_i^\top, (q \times a_i)^\top]
//! $$
//!
//! so a kernel can accumulate $\sum G^\top G$ per point and apply the rotation once per
//! view. Derivation: `docs/derivations/projection.md`.

/// $f \cdot x + c$: a pixel coordinate from a normalized one.
///
/// ```
/// approx::assert_relative_eq!(camera::kernel::pixel(500.0, 320.0, 0.1), 370.0);
/// ```
#[inline(always)]
pub fn pixel(focal_px: f64, centre_px: f64, normalized: f64) -> f64 {
    focal_px * normalized + centre_px
}

/// Whether a pixel lies in $[0, w) \times [0, h)$ (non-short-circuit, for masks).
///
/// ```
/// assert!(camera::kernel::in_image(0.0, 479.5, 640.0, 480.0));
/// assert!(!camera::kernel::in_image(-1e-9, 10.0, 640.0, 480.0));
/// ```
#[inline(always)]
pub fn in_image(u: f64, v: f64, width_px: f64, height_px: f64) -> bool {
    (u >= 0.0) & (u < width_px) & (v >= 0.0) & (v < height_px)
}

/// Whether a surface normal faces the camera: $n \cdot (c - p) > 0$, all three in
/// the same frame (here the object frame, $c$ the camera centre).
///
/// ```
/// use camera::kernel::faces_camera;
/// assert!(faces_camera([0.0, 0.0, -1.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]));
/// assert!(!faces_camera([0.0, 0.0, -1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]));
/// ```
#[inline(always)]
pub fn faces_camera(centre: [f64; 3], p: [f64; 3], n: [f64; 3]) -> bool {
    n[0] * (centre[0] - p[0]) + n[1] * (centre[1] - p[1]) + n[2] * (centre[2] - p[2]) > 0.0
}

/// Row $i$ of the reduced Jacobian $G$: $[a_i, q \times a_i]$ for a dense row $a_i$ of
/// $A = \partial (u, v) / \partial p_c$.
///
/// ```
/// let g = camera::kernel::reduced_row([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
/// assert_eq!(g, [1.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
/// ```
#[inline(always)]
pub fn reduced_row(a: [f64; 3], q: [f64; 3]) -> [f64; 6] {
    [
        a[0],
        a[1],
        a[2],
        q[1] * a[2] - q[2] * a[1],
        q[2] * a[0] - q[0] * a[2],
        q[0] * a[1] - q[1] * a[0],
    ]
}

/// Everything the pinhole kernel needs about one view, as plain `f64`s.
///
/// Built by [`ViewProjector::pinhole_view`](crate::ViewProjector::pinhole_view) from a
/// validated camera without distortion, so every field is finite and
/// `near_m > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeView {
    pub(crate) r_camera_object: [[f64; 3]; 3],
    pub(crate) t_camera_object: [f64; 3],
    pub(crate) centre_object: [f64; 3],
    pub(crate) fx: f64,
    pub(crate) fy: f64,
    pub(crate) cx: f64,
    pub(crate) cy: f64,
    pub(crate) width_px: f64,
    pub(crate) height_px: f64,
    pub(crate) near_m: f64,
}

/// One point through the pinhole model (see [`PinholeView::point`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholePoint {
    /// $q = R_{co} p_o$, the rotated point before translation.
    pub q: [f64; 3],
    /// Depth $z_c$ along the optical axis, metres.
    pub depth_m: f64,
    /// Whether `depth_m > near_m`.
    pub in_front: bool,
    /// $1 / z_c$ when in front, else 1 (a safe stand-in so masked lanes stay finite).
    pub inv_depth: f64,
    /// Normalized coordinates $x_c / z_c$, $y_c / z_c$ (with the stand-in depth when not in front).
    pub normalized: [f64; 2],
    /// The pixel $(u, v)$ (meaningful only when `in_front`).
    pub uv: [f64; 2],
}

/// The two rows of the reduced Jacobian $G$ of one pinhole point, scaled by a weight.
///
/// Structural zeros: `u[1] == 0` and `v[0] == 0` always (the pinhole
/// $A$ has $\partial u / \partial y_c = \partial v / \partial x_c = 0$); kernels may skip them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeRows {
    /// Row of $u$: $w [a_u, q \times a_u]$.
    pub u: [f64; 6],
    /// Row of $v$: $w [a_v, q \times a_v]$.
    pub v: [f64; 6],
}

impl PinholeView {
    /// Width of the image, pixels.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// approx::assert_relative_eq!(view.pinhole_view().map_or(0.0, |v| v.width_px()), 640.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn width_px(&self) -> f64 {
        self.width_px
    }

    /// Height of the image, pixels.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// approx::assert_relative_eq!(view.pinhole_view().map_or(0.0, |v| v.height_px()), 480.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn height_px(&self) -> f64 {
        self.height_px
    }

    /// The rotation $R_{co}$ (row-major), for applying the per-view congruence.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// let r = view.pinhole_view().map_or([[0.0; 3]; 3], |v| v.r_camera_object());
    /// approx::assert_relative_eq!(r[1][1], 1.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn r_camera_object(&self) -> [[f64; 3]; 3] {
        self.r_camera_object
    }

    /// Projects an object-frame point: rotation, translation, depth test, pixel.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// if let Some(v) = view.pinhole_view() {
    ///     let p = v.point([0.2, -0.1, 2.0]);
    ///     assert!(p.in_front);
    ///     approx::assert_relative_eq!(p.uv[0], 370.0);
    ///     approx::assert_relative_eq!(p.uv[1], 215.0);
    /// }
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn point(&self, p_object: [f64; 3]) -> PinholePoint {
        let r = &self.r_camera_object;
        let [x, y, z] = p_object;
        let q = [
            r[0][0] * x + r[0][1] * y + r[0][2] * z,
            r[1][0] * x + r[1][1] * y + r[1][2] * z,
            r[2][0] * x + r[2][1] * y + r[2][2] * z,
        ];
        let t = &self.t_camera_object;
        let depth_m = q[2] + t[2];
        let in_front = depth_m > self.near_m;
        // A select, not a branch: lanes behind `near` get a harmless depth of 1.
        let inv_depth = 1.0 / if in_front { depth_m } else { 1.0 };
        let normalized = [(q[0] + t[0]) * inv_depth, (q[1] + t[1]) * inv_depth];
        let uv = [
            pixel(self.fx, self.cx, normalized[0]),
            pixel(self.fy, self.cy, normalized[1]),
        ];
        PinholePoint {
            q,
            depth_m,
            in_front,
            inv_depth,
            normalized,
            uv,
        }
    }

    /// Whether an object-frame normal at an object-frame point faces the camera.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// let faces = view.pinhole_view().is_some_and(|v| v.faces_camera([0.0, 0.0, 2.0], [0.0, 0.0, -1.0]));
    /// assert!(faces);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn faces_camera(&self, p_object: [f64; 3], n_object: [f64; 3]) -> bool {
        faces_camera(self.centre_object, p_object, n_object)
    }

    /// Whether a projected point lies in the image.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// let seen = view.pinhole_view().is_some_and(|v| v.in_image(&v.point([2.0, 0.0, 2.0])));
    /// assert!(!seen); // u = 820 > 640
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn in_image(&self, p: &PinholePoint) -> bool {
        in_image(p.uv[0], p.uv[1], self.width_px, self.height_px)
    }

    /// The reduced Jacobian rows $w G$ of a projected point: with
    /// $a_u = (f_x / z, 0, -f_x x_n / z)$ and $a_v = (0, f_y / z, -f_y y_n / z)$,
    /// rows $w [a_u, q \times a_u]$ and $w [a_v, q \times a_v]$.
    /// A weight of 0 gives exact zeros (every input is finite).
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// if let Some(v) = view.pinhole_view() {
    ///     let g = v.reduced_rows(&v.point([0.0, 0.0, 2.0]), 1.0);
    ///     // On the optical axis: du/dx_c = f / z = 250, du/dφ_y = q_z · 250 = 500.
    ///     approx::assert_relative_eq!(g.u[0], 250.0);
    ///     approx::assert_relative_eq!(g.u[4], 500.0);
    /// }
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn reduced_rows(&self, p: &PinholePoint, weight: f64) -> PinholeRows {
        let a_uu = weight * self.fx * p.inv_depth;
        let a_uz = -a_uu * p.normalized[0];
        let a_vv = weight * self.fy * p.inv_depth;
        let a_vz = -a_vv * p.normalized[1];
        let [qx, qy, qz] = p.q;
        PinholeRows {
            // [a_u, q × a_u] with a_u = (a_uu, 0, a_uz).
            u: [
                a_uu,
                0.0,
                a_uz,
                qy * a_uz,
                qz * a_uu - qx * a_uz,
                -qy * a_uu,
            ],
            // [a_v, q × a_v] with a_v = (0, a_vv, a_vz).
            v: [
                0.0,
                a_vv,
                a_vz,
                qy * a_vz - qz * a_vv,
                -qx * a_vz,
                qx * a_vv,
            ],
        }
    }
}
