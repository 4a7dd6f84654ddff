//! The per-point pieces of the pinhole model as `#[inline(always)]` pure functions,
//! generic over [`Lanes`]: plain `f64` for one point, or [`SimdLanes`] for a SIMD
//! register of several points at once.
//!
//! [`ViewProjector`](crate::ViewProjector) is built from these same functions (with
//! `f64`), so a vectorised kernel that uses them (such as `fisher::accumulate`, with
//! [`SimdLanes`]) projects exactly like the rest of the project. Nothing here allocates
//! or branches on data: conditions come back as masks (`bool` for `f64`) and masked
//! lanes are computed with harmless stand-in values, then weighted out.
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

use core::fmt::Debug;

use crate::{BoundingSphere, Visibility};

/// Relative margin of [`PinholeView::cull`]: a sphere is culled only if it clears the
/// near plane or a side plane by this fraction of the view's scale (the norms of the
/// sphere's centre, the translation, the radius and the near distance), many orders
/// above the kernel's rounding (about 1e-15 relative) and far below any real margin.
pub const CULL_MARGIN: f64 = 1e-7;
use core::ops::{Add, BitAnd, Div, Mul, Neg, Not, Sub};

/// The arithmetic of the pinhole kernel, for one point (`f64`, masks are `bool`) or
/// for a register of points ([`SimdLanes`]).
///
/// `mul_add` may or may not be fused (it is fused in [`SimdLanes`] on CPUs with FMA,
/// and a plain multiply and add for `f64`), so results agree to rounding, not bit for
/// bit, between the two.
///
/// ```
/// use camera::kernel::Lanes;
/// let x = 2.0_f64;
/// assert_eq!(x.mul_add(3.0, 1.0), 7.0);
/// assert_eq!(f64::select(x.gt(1.0), 5.0, 6.0), 5.0);
/// assert_eq!(x.splat(4.0), 4.0);
/// ```
pub trait Lanes:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Per-lane truth values.
    type Mask: Copy + Debug + BitAnd<Output = Self::Mask> + Not<Output = Self::Mask>;
    /// A value with every lane equal to `x` (and the same SIMD token as `self`).
    fn splat(self, x: f64) -> Self;
    /// `self * a + b`.
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `self > other`, lane by lane (false where either is NaN).
    fn gt(self, other: Self) -> Self::Mask;
    /// `self >= other`, lane by lane.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self < other`, lane by lane.
    fn lt(self, other: Self) -> Self::Mask;
    /// `if_true` where `mask` holds, else `if_false`, lane by lane.
    fn select(mask: Self::Mask, if_true: Self, if_false: Self) -> Self;
}

impl Lanes for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(self, x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn select(mask: bool, if_true: Self, if_false: Self) -> Self {
        if mask { if_true } else { if_false }
    }
}

/// A SIMD register of `f64` lanes (`S::F64_LANES` points) with the token of the
/// instruction set it was made for, so the operators compile to that set's
/// instructions inside [`pulp::Simd::vectorize`].
///
/// ```
/// use camera::kernel::{Lanes, SimdLanes};
/// let simd = pulp::Scalar::new();
/// let x = SimdLanes::splat_in(simd, 2.0);
/// assert_eq!(x.mul_add(x, x).to_vec(), vec![6.0]);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct SimdLanes<S: pulp::Simd> {
    simd: S,
    v: S::f64s,
}

/// The mask of [`SimdLanes`].
///
/// ```
/// use camera::kernel::{Lanes, SimdLanes};
/// let simd = pulp::Scalar::new();
/// let x = SimdLanes::splat_in(simd, 2.0);
/// let m = !x.gt(x.splat(3.0));
/// assert_eq!(SimdLanes::select(m, x, x.splat(0.0)).to_vec(), vec![2.0]);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct SimdMask<S: pulp::Simd> {
    simd: S,
    m: S::m64s,
}

impl<S: pulp::Simd> SimdLanes<S> {
    /// Wraps a register.
    ///
    /// ```
    /// let simd = pulp::Scalar::new();
    /// assert_eq!(camera::kernel::SimdLanes::new(simd, 1.5).to_vec(), vec![1.5]);
    /// ```
    #[inline(always)]
    pub fn new(simd: S, v: S::f64s) -> Self {
        Self { simd, v }
    }

    /// Every lane equal to `x`.
    ///
    /// ```
    /// let simd = pulp::Scalar::new();
    /// assert_eq!(camera::kernel::SimdLanes::splat_in(simd, -1.0).to_vec(), vec![-1.0]);
    /// ```
    #[inline(always)]
    pub fn splat_in(simd: S, x: f64) -> Self {
        Self {
            simd,
            v: simd.splat_f64s(x),
        }
    }

    /// The instruction-set token.
    ///
    /// ```
    /// let simd = pulp::Scalar::new();
    /// let _same: pulp::Scalar = camera::kernel::SimdLanes::splat_in(simd, 3.0).simd();
    /// ```
    #[inline(always)]
    pub fn simd(self) -> S {
        self.simd
    }

    /// The register.
    ///
    /// ```
    /// let simd = pulp::Scalar::new();
    /// assert_eq!(camera::kernel::SimdLanes::splat_in(simd, 3.0).raw(), 3.0);
    /// ```
    #[inline(always)]
    pub fn raw(self) -> S::f64s {
        self.v
    }

    /// `select(mask, self, 0)` as an `and` of the mask's bits with the lanes: each
    /// mask lane is all ones or all zeros, so every lane is `self`'s or `+0.0`, the
    /// same bits as [`Lanes::select`] with zero. On AVX2 the select compiled to a
    /// `vpcmpgtq` (the mask's sign spread over its lane), a broadcast and a `vpand`;
    /// this is one `vandpd`.
    ///
    /// ```
    /// use camera::kernel::{Lanes, SimdLanes};
    /// let simd = pulp::Scalar::new();
    /// let x = SimdLanes::splat_in(simd, -2.5);
    /// assert_eq!(x.keep(x.lt(x.splat(0.0))).raw(), -2.5);
    /// assert_eq!(x.keep(x.gt(x.splat(0.0))).raw().to_bits(), 0.0_f64.to_bits());
    /// ```
    #[inline(always)]
    pub fn keep(self, mask: SimdMask<S>) -> Self {
        let simd = self.simd;
        // A mask the size of a register of `u64`s is a register of pulp's lane masks
        // (`m64`: 0 or all ones; AVX2's `m64x4`); the others (the scalar `bool`,
        // AVX-512's bit mask `b8`) keep the select. The size test is decided at
        // compile time.
        match bytemuck::try_pod_read_unaligned::<S::u64s>(bytemuck::bytes_of(&mask.m)) {
            Ok(bits) => {
                let v = simd.and_u64s(bits, simd.transmute_u64s_f64s(self.v));
                Self::new(simd, simd.transmute_f64s_u64s(v))
            }
            Err(_) => Self::select(mask, self, self.splat(0.0)),
        }
    }

    /// The lanes, in order (for tests and diagnostics; allocates).
    ///
    /// ```
    /// let simd = pulp::Scalar::new();
    /// assert_eq!(camera::kernel::SimdLanes::splat_in(simd, 3.0).to_vec().len(), 1);
    /// ```
    pub fn to_vec(self) -> Vec<f64> {
        lanes_to_vec::<S>(&self.v)
    }
}

/// The lanes of a register, in order, copied out through `as_mut_simd_f64s`.
fn lanes_to_vec<S: pulp::Simd>(v: &S::f64s) -> Vec<f64> {
    let mut out = vec![0.0; S::F64_LANES];
    let (head, _) = S::as_mut_simd_f64s(&mut out);
    if let Some(dst) = head.first_mut() {
        *dst = *v;
    }
    out
}

impl<S: pulp::Simd> Add for SimdLanes<S> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.simd, self.simd.add_f64s(self.v, o.v))
    }
}

impl<S: pulp::Simd> Sub for SimdLanes<S> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.simd, self.simd.sub_f64s(self.v, o.v))
    }
}

impl<S: pulp::Simd> Mul for SimdLanes<S> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self::new(self.simd, self.simd.mul_f64s(self.v, o.v))
    }
}

impl<S: pulp::Simd> Div for SimdLanes<S> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Self::new(self.simd, self.simd.div_f64s(self.v, o.v))
    }
}

impl<S: pulp::Simd> Neg for SimdLanes<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(self.simd, self.simd.neg_f64s(self.v))
    }
}

impl<S: pulp::Simd> BitAnd for SimdMask<S> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        Self {
            simd: self.simd,
            m: self.simd.and_m64s(self.m, o.m),
        }
    }
}

impl<S: pulp::Simd> Not for SimdMask<S> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self {
            simd: self.simd,
            m: self.simd.not_m64s(self.m),
        }
    }
}

impl<S: pulp::Simd> Lanes for SimdLanes<S> {
    type Mask = SimdMask<S>;
    #[inline(always)]
    fn splat(self, x: f64) -> Self {
        Self::splat_in(self.simd, x)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Self::new(self.simd, self.simd.mul_add_e_f64s(self.v, a.v, b.v))
    }
    #[inline(always)]
    fn gt(self, other: Self) -> SimdMask<S> {
        SimdMask {
            simd: self.simd,
            m: self.simd.greater_than_f64s(self.v, other.v),
        }
    }
    #[inline(always)]
    fn ge(self, other: Self) -> SimdMask<S> {
        SimdMask {
            simd: self.simd,
            m: self.simd.greater_than_or_equal_f64s(self.v, other.v),
        }
    }
    #[inline(always)]
    fn lt(self, other: Self) -> SimdMask<S> {
        SimdMask {
            simd: self.simd,
            m: self.simd.less_than_f64s(self.v, other.v),
        }
    }
    #[inline(always)]
    fn select(mask: SimdMask<S>, if_true: Self, if_false: Self) -> Self {
        Self::new(
            mask.simd,
            mask.simd.select_f64s(mask.m, if_true.v, if_false.v),
        )
    }
}

/// $f \cdot x + c$: a pixel coordinate from a normalized one.
///
/// ```
/// approx::assert_relative_eq!(camera::kernel::pixel(500.0, 320.0, 0.1), 370.0);
/// ```
#[inline(always)]
pub fn pixel<T: Lanes>(focal_px: f64, centre_px: f64, normalized: T) -> T {
    normalized.mul_add(normalized.splat(focal_px), normalized.splat(centre_px))
}

/// Whether a pixel lies in the image of `width_px` $w$ by `height_px` $h$,
/// $[-\tfrac12, w - \tfrac12) \times [-\tfrac12, h - \tfrac12)$ (integer pixels are
/// centres; see [`PinholeIntrinsics`](crate::PinholeIntrinsics) for the convention).
/// Non-short-circuit, a mask; false for a NaN pixel.
///
/// ```
/// assert!(camera::kernel::in_image(-0.5, 479.0, 640.0, 480.0));
/// assert!(!camera::kernel::in_image(-0.5 - 1e-9, 10.0, 640.0, 480.0));
/// assert!(!camera::kernel::in_image(10.0, 479.5, 640.0, 480.0));
/// ```
#[inline(always)]
pub fn in_image<T: Lanes>(u: T, v: T, width_px: f64, height_px: f64) -> T::Mask {
    let [lo, u_end, v_end] = image_bounds(width_px, height_px);
    in_image_lanes(u, v, u.splat(lo), u.splat(u_end), u.splat(v_end))
}

/// The pixel-coordinate bounds of a $w \times h$ image, `[lo, u_end, v_end]`: a pixel is
/// in the image when `lo <= u < u_end` and `lo <= v < v_end`. Exact in `f64` (the sizes
/// are integers below $2^{32}$), so the edges are where the convention puts them.
#[inline(always)]
fn image_bounds(width_px: f64, height_px: f64) -> [f64; 3] {
    [-0.5, width_px - 0.5, height_px - 0.5]
}

/// [`in_image`] with the bounds ([`image_bounds`]) already in lanes.
#[inline(always)]
fn in_image_lanes<T: Lanes>(u: T, v: T, lo: T, u_end: T, v_end: T) -> T::Mask {
    u.ge(lo) & u.lt(u_end) & v.ge(lo) & v.lt(v_end)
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
pub fn faces_camera<T: Lanes>(centre: [f64; 3], p: [T; 3], n: [T; 3]) -> T::Mask {
    faces_camera_lanes(centre.map(|c| p[0].splat(c)), p, n)
}

/// [`faces_camera`] with the centre already in lanes.
#[inline(always)]
fn faces_camera_lanes<T: Lanes>(centre: [T; 3], p: [T; 3], n: [T; 3]) -> T::Mask {
    let d = |i: usize| centre[i] - p[i];
    let dot = n[2].mul_add(d(2), n[1].mul_add(d(1), n[0] * d(0)));
    dot.gt(dot.splat(0.0))
}

/// Row $i$ of the reduced Jacobian $G$: $[a_i, q \times a_i]$ for a dense row $a_i$ of
/// $A = \partial (u, v) / \partial p_c$.
///
/// ```
/// let g = camera::kernel::reduced_row([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
/// assert_eq!(g, [1.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
/// ```
#[inline(always)]
pub fn reduced_row<T: Lanes>(a: [T; 3], q: [T; 3]) -> [T; 6] {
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

/// One point (or one register of points) through the pinhole model (see
/// [`PinholeView::point`]).
#[derive(Debug, Clone, Copy)]
pub struct PinholePoint<T: Lanes = f64> {
    /// $q = R_{co} p_o$, the rotated point before translation.
    pub q: [T; 3],
    /// Depth $z_c$ along the optical axis, metres.
    pub depth_m: T,
    /// Whether `depth_m > near_m`.
    pub in_front: T::Mask,
    /// $1 / z_c$ when in front, else 1 (a safe stand-in so masked lanes stay finite).
    pub inv_depth: T,
    /// Normalized coordinates $x_c / z_c$, $y_c / z_c$ (with the stand-in depth when not in front).
    pub normalized: [T; 2],
    /// The pixel $(u, v)$ (meaningful only when `in_front`).
    pub uv: [T; 2],
}

/// The depth half of a [`PinholePoint`] ([`PinholeLanes::depth`]).
#[derive(Debug, Clone, Copy)]
pub struct PinholeDepth<T: Lanes = f64> {
    /// $q_z$, the third entry of $q = R_{co} p_o$.
    pub q_z: T,
    /// Whether the depth $z_c = q_z + t_z$ is beyond `near_m`.
    pub in_front: T::Mask,
    /// $1 / z_c$ when in front, else 1.
    pub inv_depth: T,
}

/// The two rows of the reduced Jacobian $G$ of one pinhole point, scaled by a weight.
///
/// Structural zeros: `u[1] == 0` and `v[0] == 0` always (the pinhole
/// $A$ has $\partial u / \partial y_c = \partial v / \partial x_c = 0$); kernels may skip them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeRows<T = f64> {
    /// Row of $u$: $w [a_u, q \times a_u]$.
    pub u: [T; 6],
    /// Row of $v$: $w [a_v, q \times a_v]$.
    pub v: [T; 6],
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

    /// Whether every point inside `sphere` (object frame) fails the same visibility
    /// test at this view, and which: [`Visibility::BehindNear`] when the whole sphere
    /// is at or behind the near plane, [`Visibility::OutsideImage`] when it is wholly
    /// in front of the near plane and wholly outside one side of the image's frustum;
    /// otherwise `None` (the points must be tested one by one). Conservative: a
    /// sphere within [`CULL_MARGIN`] (relative to the view's scale) of a plane is not
    /// culled, so a culled view's points would all have failed that test in the kernel
    /// too. Derivation: `docs/derivations/projection.md`, section "Culling".
    ///
    /// ```
    /// # use camera::{BoundingSphere, Camera, PinholeIntrinsics, ViewProjector, Visibility};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// let cull = |centre, radius_m| view.pinhole_view().and_then(|v| v.cull(&BoundingSphere { centre, radius_m }));
    /// assert_eq!(cull([0.0, 0.0, -1.0], 0.5), Some(Visibility::BehindNear));
    /// assert_eq!(cull([5.0, 0.0, 2.0], 0.5), Some(Visibility::OutsideImage)); // u ≥ 1190 at best
    /// assert_eq!(cull([0.0, 0.0, 2.0], 0.5), None);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn cull(&self, sphere: &BoundingSphere) -> Option<Visibility> {
        let r = &self.r_camera_object;
        let t = &self.t_camera_object;
        let c = sphere.centre;
        let centre: [f64; 3] =
            core::array::from_fn(|i| r[i][0] * c[0] + r[i][1] * c[1] + r[i][2] * c[2] + t[i]);
        let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        // Everything the kernel's rounding can move a depth or a plane side by is far
        // below this (scale: the sizes of the numbers involved).
        let margin =
            CULL_MARGIN * (norm(c) + norm(*t) + sphere.radius_m + self.near_m + norm(centre));
        let radius = sphere.radius_m + margin;
        if centre[2] + radius < self.near_m {
            return Some(Visibility::BehindNear);
        }
        if centre[2] - radius <= self.near_m {
            return None;
        }
        // The image's four side planes through the camera centre, n · p_c < 0 outside
        // (for z_c > 0): u < -1/2, u ≥ w - 1/2, v < -1/2, v ≥ h - 1/2 (the bounds of
        // `in_image`).
        let (fx, fy, cx, cy) = (self.fx, self.fy, self.cx, self.cy);
        let [lo, u_end, v_end] = image_bounds(self.width_px, self.height_px);
        let planes = [
            [fx, 0.0, cx - lo],
            [-fx, 0.0, u_end - cx],
            [0.0, fy, cy - lo],
            [0.0, -fy, v_end - cy],
        ];
        let outside = planes.iter().any(|n| {
            let side = n[0] * centre[0] + n[1] * centre[1] + n[2] * centre[2];
            side + radius * norm(*n) < 0.0
        });
        outside.then_some(Visibility::OutsideImage)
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
    pub fn point<T: Lanes>(&self, p_object: [T; 3]) -> PinholePoint<T> {
        self.lanes(p_object[0]).point(p_object)
    }

    /// The view's constants splatted into lanes like `like` (once per view, so that a
    /// kernel's loop does not broadcast them per register); every method of
    /// [`PinholeLanes`] computes exactly what the method of the same name here does.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// if let Some(v) = view.pinhole_view() {
    ///     let lanes = v.lanes(0.0_f64);
    ///     approx::assert_relative_eq!(lanes.point([0.2, -0.1, 2.0]).uv[0], 370.0);
    /// }
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn lanes<T: Lanes>(&self, like: T) -> PinholeLanes<T> {
        let c = |v: f64| like.splat(v);
        let [lo, u_end, v_end] = image_bounds(self.width_px, self.height_px);
        PinholeLanes {
            r: self.r_camera_object.map(|row| row.map(c)),
            t: self.t_camera_object.map(c),
            centre: self.centre_object.map(c),
            fx: c(self.fx),
            fy: c(self.fy),
            cx: c(self.cx),
            cy: c(self.cy),
            pixel_lo: c(lo),
            u_end: c(u_end),
            v_end: c(v_end),
            near_m: c(self.near_m),
            zero: c(0.0),
            one: c(1.0),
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
    pub fn faces_camera<T: Lanes>(&self, p_object: [T; 3], n_object: [T; 3]) -> T::Mask {
        self.lanes(p_object[0]).faces_camera(p_object, n_object)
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
    pub fn in_image<T: Lanes>(&self, p: &PinholePoint<T>) -> T::Mask {
        self.lanes(p.depth_m).in_image(p)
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
    pub fn reduced_rows<T: Lanes>(&self, p: &PinholePoint<T>, weight: T) -> PinholeRows<T> {
        self.lanes(weight).reduced_rows(p, weight)
    }
}

/// A [`PinholeView`]'s constants in lanes ([`PinholeView::lanes`]): the same
/// projection, visibility and reduced rows, with nothing broadcast per call.
#[derive(Debug, Clone, Copy)]
pub struct PinholeLanes<T: Lanes> {
    r: [[T; 3]; 3],
    t: [T; 3],
    centre: [T; 3],
    fx: T,
    fy: T,
    cx: T,
    cy: T,
    pixel_lo: T,
    u_end: T,
    v_end: T,
    near_m: T,
    zero: T,
    one: T,
}

impl<T: Lanes> PinholeLanes<T> {
    /// As [`PinholeView::point`].
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// if let Some(v) = view.pinhole_view() {
    ///     let p = v.lanes(0.0_f64).point([0.2, -0.1, 2.0]);
    ///     approx::assert_relative_eq!(p.uv[1], 215.0);
    /// }
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn point(&self, p_object: [T; 3]) -> PinholePoint<T> {
        self.point_at(p_object, self.depth(p_object))
    }

    /// The first half of [`point`](Self::point): the depth row $q_z$, the depth, the
    /// near-plane test and $1 / z_c$, the long-latency part (it ends in a divide). A
    /// kernel can start the next point's depth before it finishes this one's
    /// [`point_at`](Self::point_at); `point_at(p, depth(p))` is exactly `point(p)`.
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// if let Some(v) = view.pinhole_view() {
    ///     let lanes = v.lanes(0.0_f64);
    ///     let d = lanes.depth([0.2, -0.1, 2.0]);
    ///     assert!(d.in_front);
    ///     assert_eq!(d.inv_depth, 0.5);
    ///     assert_eq!(lanes.point_at([0.2, -0.1, 2.0], d).uv, lanes.point([0.2, -0.1, 2.0]).uv);
    /// }
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn depth(&self, p_object: [T; 3]) -> PinholeDepth<T> {
        let r = &self.r;
        let [x, y, z] = p_object;
        let q_z = z.mul_add(r[2][2], y.mul_add(r[2][1], x * r[2][0]));
        let depth_m = q_z + self.t[2];
        let in_front = depth_m.gt(self.near_m);
        // A select, not a branch: lanes behind `near` get a harmless depth of 1.
        let inv_depth = self.one / T::select(in_front, depth_m, self.one);
        PinholeDepth {
            q_z,
            in_front,
            inv_depth,
        }
    }

    /// The rest of [`point`](Self::point) from its [`depth`](Self::depth) `d`
    /// (which must be `self.depth(p_object)`).
    #[inline(always)]
    pub fn point_at(&self, p_object: [T; 3], d: PinholeDepth<T>) -> PinholePoint<T> {
        let r = &self.r;
        let [x, y, z] = p_object;
        let row = |i: usize| z.mul_add(r[i][2], y.mul_add(r[i][1], x * r[i][0]));
        let q = [row(0), row(1), d.q_z];
        let t = &self.t;
        let PinholeDepth {
            in_front,
            inv_depth,
            ..
        } = d;
        // The same add as in `depth` (for the field; a kernel that does not read it
        // does not compute it).
        let depth_m = d.q_z + t[2];
        let normalized = [(q[0] + t[0]) * inv_depth, (q[1] + t[1]) * inv_depth];
        let uv = [
            normalized[0].mul_add(self.fx, self.cx),
            normalized[1].mul_add(self.fy, self.cy),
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

    /// As [`PinholeView::faces_camera`].
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// let faces = view.pinhole_view().is_some_and(|v| v.lanes(0.0_f64).faces_camera([0.0, 0.0, 2.0], [0.0, 0.0, 1.0]));
    /// assert!(!faces);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn faces_camera(&self, p_object: [T; 3], n_object: [T; 3]) -> T::Mask {
        faces_camera_lanes(self.centre, p_object, n_object)
    }

    /// As [`PinholeView::in_image`].
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// let seen = view.pinhole_view().is_some_and(|v| {
    ///     let lanes = v.lanes(0.0_f64);
    ///     lanes.in_image(&lanes.point([0.5, 0.0, 2.0]))
    /// });
    /// assert!(seen); // u = 445
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn in_image(&self, p: &PinholePoint<T>) -> T::Mask {
        in_image_lanes(p.uv[0], p.uv[1], self.pixel_lo, self.u_end, self.v_end)
    }

    /// As [`PinholeView::reduced_rows`]: with $\alpha = w f_x / z$, $\beta = w f_y / z$
    /// and the normalized $(x, y)$, rows $\alpha [1, 0, -x, -x q_y, q_z + x q_x, -q_y]$
    /// and $\beta [0, 1, -y, -(q_z + y q_y), y q_x, q_x]$
    /// (`docs/derivations/projection.md`).
    ///
    /// ```
    /// # use camera::{Camera, PinholeIntrinsics, ViewProjector};
    /// # use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity())?;
    /// if let Some(v) = view.pinhole_view() {
    ///     let lanes = v.lanes(0.0_f64);
    ///     let g = lanes.reduced_rows(&lanes.point([0.0, 0.0, 2.0]), 1.0);
    ///     approx::assert_relative_eq!(g.v[3], -500.0); // -(q_z + y q_y) f / z
    /// }
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline(always)]
    pub fn reduced_rows(&self, p: &PinholePoint<T>, weight: T) -> PinholeRows<T> {
        let [qx, qy, qz] = p.q;
        let [x, y] = p.normalized;
        let alpha = weight * (self.fx * p.inv_depth);
        let beta = weight * (self.fy * p.inv_depth);
        let neg_alpha_x = -alpha * x;
        let neg_beta = -beta;
        let zero = self.zero;
        PinholeRows {
            // alpha [1, 0, -x, -x q_y, q_z + x q_x, -q_y]
            u: [
                alpha,
                zero,
                neg_alpha_x,
                neg_alpha_x * qy,
                alpha * x.mul_add(qx, qz),
                -alpha * qy,
            ],
            // beta [0, 1, -y, -(q_z + y q_y), y q_x, q_x]
            v: [
                zero,
                beta,
                neg_beta * y,
                neg_beta * y.mul_add(qy, qz),
                beta * (y * qx),
                beta * qx,
            ],
        }
    }
}
