use nalgebra::{Matrix2x3, Matrix2x6, Matrix3, Matrix3x6, Point3, Vector2, Vector3};
use pose_belief::{Se3, so3::hat};

use crate::kernel::{self, PinholeView};
use crate::{Camera, CameraError, Distortion};

/// Why a point is or is not seen. Checked in this order; the first failing test
/// is reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Visibility {
    /// In front of the near plane, in the lens domain, in the image, facing the camera.
    Seen,
    /// Depth $z_c \le$ `near_m` (includes points behind the camera).
    BehindNear,
    /// Outside the distortion model's domain (see
    /// [`BrownConrady::max_radius_squared`](crate::BrownConrady::max_radius_squared)).
    OutsideLensDomain,
    /// The pixel lies outside $[-\tfrac12, w - \tfrac12) \times [-\tfrac12, h - \tfrac12)$
    /// (integer pixels are centres: the convention on [`PinholeIntrinsics`](crate::PinholeIntrinsics)).
    OutsideImage,
    /// A normal was given and it faces away: $n \cdot (c - p) \le 0$.
    BackFacing,
}

impl Visibility {
    /// Whether this is [`Visibility::Seen`].
    ///
    /// ```
    /// assert!(camera::Visibility::Seen.is_seen());
    /// assert!(!camera::Visibility::BackFacing.is_seen());
    /// ```
    pub fn is_seen(self) -> bool {
        self == Visibility::Seen
    }
}

/// The result of projecting one object-frame point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointProjection {
    /// The pixel, when it is defined (beyond `near_m` and inside the lens domain);
    /// it may lie outside the image.
    pub uv: Option<Vector2<f64>>,
    /// Depth $z_c$ along the optical axis, metres (negative behind the camera).
    pub depth_m: f64,
    /// Whether and why not the point is seen.
    pub visibility: Visibility,
}

/// The pixel of one point and its Jacobians (see [`ViewProjector::jacobians`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointJacobians {
    /// The pixel $(u, v)$.
    pub uv: Vector2<f64>,
    /// $\partial (u, v) / \partial p_c$, the camera-frame point.
    pub d_uv_d_p_camera: Matrix2x3<f64>,
    /// $\partial (u, v) / \partial p_o$, the object-frame point.
    pub d_uv_d_p_object: Matrix2x3<f64>,
    /// $\partial (u, v) / \partial \xi$ for $T_{wo} \cdot \mathrm{Exp}(\xi)$.
    pub d_uv_d_xi_object: Matrix2x6<f64>,
    /// $\partial (u, v) / \partial \eta$ for $T_{wc} \cdot \mathrm{Exp}(\eta)$.
    pub d_uv_d_xi_camera: Matrix2x6<f64>,
}

/// One view of one object: a camera at `t_world_camera` looking at an object at
/// `t_world_object`, with everything per view precomputed so that each point costs
/// one rotation, one division and a few multiply-adds.
///
/// Jacobians use the project convention, $\xi = [\rho; \varphi]$ with right
/// perturbation. For $p_c = T_{co} p_o$, $T_{co} = T_{wc}^{-1} T_{wo}$:
///
/// $$
/// \frac{\partial p_c}{\partial \xi_{o}} = R_{co} [I, -\lbrack p_o \rbrack_\times], \quad
/// \frac{\partial p_c}{\partial \xi_{c}} = [-I, \lbrack p_c \rbrack_\times], \quad
/// \frac{\partial p_c}{\partial p_o} = R_{co}
/// $$
///
/// chained with $\partial (u, v) / \partial p_c$ from
/// [`Camera::project_with_d_uv_d_p_camera`]. Derivation: `docs/derivations/projection.md`.
///
/// ```
/// use approx::assert_relative_eq;
/// use camera::{Camera, PinholeIntrinsics, ViewProjector, Visibility};
/// use nalgebra::{Point3, Vector2, Vector3};
/// use pose_belief::{Se3, So3};
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
/// // Object 2 m in front of the camera.
/// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
/// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
/// let p = view.project(&Point3::new(0.2, -0.1, 0.0), Some(&Vector3::new(0.0, 0.0, -1.0)));
/// assert_eq!(p.visibility, Visibility::Seen);
/// assert_relative_eq!(p.uv.unwrap_or_default().as_slice(), Vector2::new(370.0, 215.0).as_slice());
/// # Ok::<(), camera::CameraError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewProjector {
    camera: Camera,
    r_camera_object: Matrix3<f64>,
    t_camera_object: Vector3<f64>,
    centre_object: Vector3<f64>,
    view: PinholeView,
}

fn check_pose(which: &'static str, t: &Se3) -> Result<(), CameraError> {
    let finite = t.translation().iter().all(|v| v.is_finite())
        && t.rotation_matrix().iter().all(|v| v.is_finite());
    if finite {
        Ok(())
    } else {
        Err(CameraError::NonFinitePose { which })
    }
}

impl ViewProjector {
    /// Precomputes $R_{co}$, $t_{co}$ and the camera centre in the object frame.
    /// Allocation-free. Fails if either pose is not finite.
    ///
    /// ```
    /// use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// use nalgebra::Vector3;
    /// use pose_belief::{Se3, So3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let t_world_camera = Se3::from_parts(So3::identity(), Vector3::new(1.0, 0.0, 0.0));
    /// let view = ViewProjector::try_new(&camera, &t_world_camera, &Se3::identity())?;
    /// approx::assert_relative_eq!(view.camera_centre_object().as_slice(), Vector3::new(1.0, 0.0, 0.0).as_slice());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn try_new(
        camera: &Camera,
        t_world_camera: &Se3,
        t_world_object: &Se3,
    ) -> Result<Self, CameraError> {
        let t_camera_object = t_world_camera.inverse().compose(t_world_object);
        let r = t_camera_object.rotation_matrix();
        let t = *t_camera_object.translation();
        let centre_object = -(r.transpose() * t);
        // A NaN or infinity in either pose reaches every entry of R_co or of t_co (each
        // is a sum of products that takes in every input entry), so checking the 15
        // derived values, branch-free, catches what checking both poses (and building
        // both rotation matrices) did; the input poses are named only on failure.
        // As plain arrays (R's columns, t, the centre): nalgebra's element iterators
        // are not unrolled.
        let [r0, r1, r2] = r.data.0;
        let derived = [r0, r1, r2, t.data.0[0], centre_object.data.0[0]];
        let mut finite = true;
        for v in derived.as_flattened() {
            finite &= v.is_finite();
        }
        if !finite {
            check_pose("t_world_camera", t_world_camera)?;
            check_pose("t_world_object", t_world_object)?;
            // Finite poses whose composition overflows: as before, not an error (such
            // a view sees nothing; the cull reports its points).
        }
        let k = camera.intrinsics();
        let view = PinholeView {
            r_camera_object: [
                [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
                [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
                [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
            ],
            t_camera_object: [t.x, t.y, t.z],
            centre_object: [centre_object.x, centre_object.y, centre_object.z],
            fx: k.fx(),
            fy: k.fy(),
            cx: k.cx(),
            cy: k.cy(),
            width_px: f64::from(k.width()),
            height_px: f64::from(k.height()),
            near_m: camera.near_m(),
        };
        Ok(Self {
            camera: *camera,
            r_camera_object: r,
            t_camera_object: t,
            centre_object,
            view,
        })
    }

    /// The camera.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// approx::assert_relative_eq!(view.camera().near_m(), 0.1);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// $R_{co}$, the rotation of $T_{co} = T_{wc}^{-1} T_{wo}$.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// # use nalgebra::Matrix3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// approx::assert_relative_eq!((*view.r_camera_object()).as_slice(), Matrix3::identity().as_slice());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn r_camera_object(&self) -> &Matrix3<f64> {
        &self.r_camera_object
    }

    /// $t_{co}$, the translation of $T_{co}$ (object origin in camera coordinates), metres.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::{Se3, So3};
    /// # use nalgebra::Vector3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
    /// approx::assert_relative_eq!((*view.t_camera_object()).as_slice(), Vector3::new(0.0, 0.0, 2.0).as_slice());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn t_camera_object(&self) -> &Vector3<f64> {
        &self.t_camera_object
    }

    /// The camera centre in object coordinates, $c_o = -R_{co}^\top t_{co}$, metres.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::{Se3, So3};
    /// # use nalgebra::Vector3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
    /// approx::assert_relative_eq!(view.camera_centre_object().as_slice(), Vector3::new(0.0, 0.0, -2.0).as_slice());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn camera_centre_object(&self) -> Vector3<f64> {
        self.centre_object
    }

    /// The per-view constants for the fused pinhole kernel, or `None` when the camera
    /// has distortion (kernels then use the general per-point path).
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// approx::assert_relative_eq!(view.pinhole_view().map_or(0.0, |v| v.width_px()), 640.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn pinhole_view(&self) -> Option<&PinholeView> {
        match self.camera.distortion() {
            Distortion::None => Some(&self.view),
            Distortion::BrownConrady(_) => None,
        }
    }

    /// The camera-frame point $p_c = R_{co} p_o + t_{co}$.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::{Se3, So3};
    /// # use nalgebra::{Point3, Vector3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
    /// approx::assert_relative_eq!(view.p_camera(&Point3::new(1.0, 0.0, 0.0)).coords.as_slice(), Point3::new(1.0, 0.0, 2.0).coords.as_slice());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn p_camera(&self, p_object: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.r_camera_object * p_object.coords + self.t_camera_object)
    }

    /// Projects an object-frame point with an optional object-frame normal and says
    /// whether it is seen (see [`Visibility`] for the order of the tests).
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector, Visibility};
    /// # use pose_belief::{Se3, So3};
    /// # use nalgebra::{Point3, Vector3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
    /// let away = Vector3::new(0.0, 0.0, 1.0);
    /// assert_eq!(view.project(&Point3::origin(), Some(&away)).visibility, Visibility::BackFacing);
    /// assert_eq!(view.project(&Point3::new(0.0, 0.0, -3.0), None).visibility, Visibility::BehindNear);
    /// approx::assert_relative_eq!(view.project(&Point3::origin(), None).depth_m, 2.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn project(
        &self,
        p_object: &Point3<f64>,
        normal_object: Option<&Vector3<f64>>,
    ) -> PointProjection {
        let p_o = [p_object.x, p_object.y, p_object.z];
        let p = self.view.point(p_o);
        if !p.in_front {
            return PointProjection {
                uv: None,
                depth_m: p.depth_m,
                visibility: Visibility::BehindNear,
            };
        }
        let uv = match self.camera.distortion() {
            Distortion::None => Vector2::new(p.uv[0], p.uv[1]),
            Distortion::BrownConrady(b) => {
                let xy = Vector2::new(p.normalized[0], p.normalized[1]);
                if !b.in_domain(&xy) {
                    return PointProjection {
                        uv: None,
                        depth_m: p.depth_m,
                        visibility: Visibility::OutsideLensDomain,
                    };
                }
                self.camera
                    .intrinsics()
                    .pixel_from_normalized(&b.distort(&xy))
            }
        };
        let visibility = if !kernel::in_image(uv.x, uv.y, self.view.width_px, self.view.height_px) {
            Visibility::OutsideImage
        } else if normal_object.is_some_and(|n| !self.view.faces_camera(p_o, [n.x, n.y, n.z])) {
            Visibility::BackFacing
        } else {
            Visibility::Seen
        };
        PointProjection {
            uv: Some(uv),
            depth_m: p.depth_m,
            visibility,
        }
    }

    /// The pixel and all Jacobians of an object-frame point, or `None` when the pixel
    /// is undefined (not beyond `near_m`, or outside the lens domain). Visibility in the
    /// image and facing are not checked: use [`ViewProjector::project`] for that.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::{Se3, So3};
    /// # use nalgebra::{Point3, Vector3, Matrix2x6};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
    /// let j = view.jacobians(&Point3::origin()).ok_or("not projectable")?;
    /// // Moving the object moves the point; moving the camera the same way undoes it.
    /// let sum = j.d_uv_d_xi_object.columns(0, 3) + j.d_uv_d_xi_camera.columns(0, 3);
    /// approx::assert_relative_eq!(sum.amax(), 0.0, epsilon = 1e-12);
    /// approx::assert_relative_eq!(j.d_uv_d_xi_object[(0, 0)], 250.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn jacobians(&self, p_object: &Point3<f64>) -> Option<PointJacobians> {
        let p_camera = self.p_camera(p_object);
        let (uv, a) = self.camera.project_with_d_uv_d_p_camera(&p_camera)?;
        let d_uv_d_p_object = a * self.r_camera_object;
        Some(PointJacobians {
            uv,
            d_uv_d_p_camera: a,
            d_uv_d_p_object,
            d_uv_d_xi_object: d_uv_d_p_object * d_point_d_xi(&p_object.coords, 1.0),
            d_uv_d_xi_camera: a * d_point_d_xi(&p_camera.coords, -1.0),
        })
    }

    /// $\partial (u, v) / \partial \xi$ for the object pose $T_{wo} \cdot \mathrm{Exp}(\xi)$, or
    /// `None` as for [`ViewProjector::jacobians`].
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::{Se3, So3};
    /// # use nalgebra::{Point3, Vector3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
    /// let h = view.d_uv_d_xi_object(&Point3::new(0.0, 0.0, 0.0)).ok_or("not projectable")?;
    /// // At the object origin, turning the object does not move the point (du/dφ = 0);
    /// // sliding it along x does: du/dρ_x = f / z = 250.
    /// approx::assert_relative_eq!(h[(0, 0)], 250.0);
    /// approx::assert_relative_eq!(h[(0, 4)], 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn d_uv_d_xi_object(&self, p_object: &Point3<f64>) -> Option<Matrix2x6<f64>> {
        let p_camera = self.p_camera(p_object);
        let (_, a) = self.camera.project_with_d_uv_d_p_camera(&p_camera)?;
        Some(a * self.r_camera_object * d_point_d_xi(&p_object.coords, 1.0))
    }

    /// $\partial (u, v) / \partial p_c$ (2x3) and $q = R_{co} p_o$ of an object-frame
    /// point, the inputs of the reduced Jacobian $G = [A, -A \lbrack q \rbrack_\times]$ (see
    /// [`kernel`](crate::kernel)); `None` as for [`ViewProjector::jacobians`].
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::{Se3, So3};
    /// # use nalgebra::{Point3, Vector3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
    /// let (a, q) = view.d_uv_d_p_camera_and_q(&Point3::new(0.5, 0.0, 0.0)).ok_or("not projectable")?;
    /// approx::assert_relative_eq!(q.as_slice(), Vector3::new(0.5, 0.0, 0.0).as_slice());
    /// approx::assert_relative_eq!(a[(0, 2)], -250.0 * 0.25);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn d_uv_d_p_camera_and_q(
        &self,
        p_object: &Point3<f64>,
    ) -> Option<(Matrix2x3<f64>, Vector3<f64>)> {
        let q = self.r_camera_object * p_object.coords;
        let p_camera = Point3::from(q + self.t_camera_object);
        let (_, a) = self.camera.project_with_d_uv_d_p_camera(&p_camera)?;
        Some((a, q))
    }
}

/// $\partial (\mathrm{Exp}(\xi)^{\pm 1} p) / \partial \xi$ at $\xi = 0$: $\pm [I, -\lbrack p \rbrack_\times]$.
fn d_point_d_xi(p: &Vector3<f64>, sign: f64) -> Matrix3x6<f64> {
    let mut d = Matrix3x6::zeros();
    d.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * sign));
    d.fixed_view_mut::<3, 3>(0, 3).copy_from(&(hat(p) * -sign));
    d
}
