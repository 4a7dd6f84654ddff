//! Streaming accumulation of the Fisher information of one view: the hot loop.
//!
//! For a view that sees points $i$ with pixel Jacobians $H_i = \partial (u, v)_i / \partial \xi$
//! (2x6, object-pose tangent $\xi = [\rho; \varphi]$, right perturbation) and pixel noise
//! covariances $R_i$, the Fisher information about the object pose is
//!
//! $$
//! J = \sum_i H_i^\top R_i^{-1} H_i
//! $$
//!
//! accumulated point by point, never stacking the $2M \times 6$ matrix.
//! [`InformationAccumulator`] is the general path (any $H_i$, any $R_i^{-1}$);
//! [`view_information`] is the fused path that projects, tests visibility, forms the
//! Jacobian and accumulates in one pass over an [`ObjectPoints`] set.
//!
//! The fused pinhole path uses the reduced Jacobian of [`camera::kernel`]:
//! $H_i = G_i D$ with $D = \mathrm{blockdiag}(R_{co}, R_{co})$, so
//!
//! $$
//! J = \frac{1}{\sigma^2} D^\top \Big( \sum_i G_i^\top G_i \Big) D
//! $$
//!
//! and the rotation is applied once per view. Points are processed a SIMD register at
//! a time (8 lanes with AVX-512, 4 with AVX2+FMA, chosen at run time through `pulp`;
//! portable scalar code elsewhere), with unseen lanes masked to zero weight rather
//! than branched on. The lane count changes the order of the sums, so results agree
//! across machines to rounding, not bit for bit.
//! The projection is `camera::kernel`'s, instantiated for SIMD lanes. Cameras with distortion take the
//! general per-point path; both give the same $J$ as the naive sum.
//! Derivation: `docs/derivations/projection.md`.
//!
//! ```
//! use approx::assert_relative_eq;
//! use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise, ViewProjector};
//! use fisher::accumulate::view_information;
//! use nalgebra::{Point3, Vector3};
//! use pose_belief::{Se3, So3};
//!
//! let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
//! let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
//! let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
//! let points = ObjectPoints::try_new(&[Point3::origin(), Point3::new(0.0, 0.0, -5.0)], None)?;
//! let info = view_information(&view, &points, PixelNoise::try_new(1.0)?);
//! assert_eq!(info.seen, 1);
//! assert_eq!(info.behind_near, 1);
//! // One point on the axis at 2 m: sliding the object sideways moves it f / z = 250 px.
//! assert_relative_eq!(info.information[(0, 0)], 250.0 * 250.0);
//! # Ok::<(), camera::CameraError>(())
//! ```

use camera::kernel::{Lanes, PinholeDepth, PinholeLanes, PinholeView, SimdLanes};
use camera::{ObjectPoints, PixelNoise, ViewProjector, Visibility};
use nalgebra::{Matrix2, Matrix2x6, Matrix6, Point3};
use std::sync::LazyLock;

/// Number of unique entries of a symmetric 6x6 matrix.
const UNIQUE: usize = 21;

/// `(row, column)` of the upper-triangle entries, row by row.
const UPPER: [(usize, usize); UNIQUE] = {
    let mut out = [(0, 0); UNIQUE];
    let mut n = 0;
    let mut j = 0;
    while j < 6 {
        let mut k = j;
        while k < 6 {
            out[n] = (j, k);
            n += 1;
            k += 1;
        }
        j += 1;
    }
    out
};

/// A running sum $\sum_i H_i^\top W_i H_i$ of 2x6 Jacobians with symmetric 2x2
/// weights, stored as its 21 unique entries.
///
/// ```
/// use approx::assert_relative_eq;
/// use fisher::accumulate::InformationAccumulator;
/// use nalgebra::{Matrix2, Matrix2x6};
/// let h = Matrix2x6::new(1.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 1.0);
/// let mut acc = InformationAccumulator::new();
/// acc.add_isotropic(&h, 0.5);
/// acc.add(&h, &Matrix2::new(4.0, 0.0, 0.0, 4.0));
/// let j = acc.finish();
/// // Both terms are Hᵀ H / 0.25: entry (0, 2) is 2 · (1 · 2) / 0.25.
/// assert_relative_eq!(j[(0, 2)], 16.0);
/// assert_relative_eq!(j[(2, 0)], 16.0);
/// assert_eq!(acc.count(), 2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InformationAccumulator {
    upper: [f64; UNIQUE],
    count: usize,
}

impl InformationAccumulator {
    /// An empty sum (zero information).
    ///
    /// ```
    /// let acc = fisher::accumulate::InformationAccumulator::new();
    /// approx::assert_relative_eq!(acc.finish().amax(), 0.0);
    /// ```
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds $H^\top R^{-1} H$ for one measurement. `r_inv` is the inverse noise
    /// covariance (square pixels⁻¹) and must be symmetric positive semi-definite;
    /// only its upper triangle is read.
    ///
    /// ```
    /// use nalgebra::{Matrix2, Matrix2x6};
    /// let mut acc = fisher::accumulate::InformationAccumulator::new();
    /// let h = Matrix2x6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    /// acc.add(&h, &Matrix2::new(2.0, 0.5, 0.5, 1.0));
    /// // (0, 0) = r11 + 2 r12 + r22 = 2 + 1 + 1.
    /// approx::assert_relative_eq!(acc.finish()[(0, 0)], 4.0);
    /// ```
    pub fn add(&mut self, d_uv_d_xi: &Matrix2x6<f64>, r_inv: &Matrix2<f64>) {
        let (a, b, c) = (r_inv[(0, 0)], r_inv[(0, 1)], r_inv[(1, 1)]);
        let h = d_uv_d_xi;
        // W = R⁻¹ H, then entry (j, k) = Σ_a H[a, j] W[a, k].
        let mut w = [[0.0; 6]; 2];
        for k in 0..6 {
            w[0][k] = a * h[(0, k)] + b * h[(1, k)];
            w[1][k] = b * h[(0, k)] + c * h[(1, k)];
        }
        for (n, &(j, k)) in UPPER.iter().enumerate() {
            self.upper[n] += h[(0, j)] * w[0][k] + h[(1, j)] * w[1][k];
        }
        self.count += 1;
    }

    /// Adds $H^\top H / \sigma^2$ for one measurement with isotropic noise of standard
    /// deviation `sigma_px` (pixels; positive, finite: see [`PixelNoise`] for a
    /// validated value).
    ///
    /// ```
    /// use nalgebra::Matrix2x6;
    /// let mut acc = fisher::accumulate::InformationAccumulator::new();
    /// let h = Matrix2x6::new(3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    /// acc.add_isotropic(&h, 2.0);
    /// approx::assert_relative_eq!(acc.finish()[(0, 0)], 9.0 / 4.0);
    /// ```
    pub fn add_isotropic(&mut self, d_uv_d_xi: &Matrix2x6<f64>, sigma_px: f64) {
        let w = 1.0 / (sigma_px * sigma_px);
        let h = d_uv_d_xi;
        for (n, &(j, k)) in UPPER.iter().enumerate() {
            self.upper[n] += w * (h[(0, j)] * h[(0, k)] + h[(1, j)] * h[(1, k)]);
        }
        self.count += 1;
    }

    /// Adds another accumulator's sum (for splitting a point set).
    ///
    /// ```
    /// use nalgebra::Matrix2x6;
    /// use fisher::accumulate::InformationAccumulator;
    /// let h = Matrix2x6::from_element(1.0);
    /// let (mut a, mut b) = (InformationAccumulator::new(), InformationAccumulator::new());
    /// a.add_isotropic(&h, 1.0);
    /// b.add_isotropic(&h, 1.0);
    /// a.merge(&b);
    /// approx::assert_relative_eq!(a.finish()[(3, 4)], 4.0);
    /// ```
    pub fn merge(&mut self, other: &Self) {
        for (s, o) in self.upper.iter_mut().zip(other.upper.iter()) {
            *s += o;
        }
        self.count += other.count;
    }

    /// Number of measurements added.
    ///
    /// ```
    /// assert_eq!(fisher::accumulate::InformationAccumulator::new().count(), 0);
    /// ```
    pub fn count(&self) -> usize {
        self.count
    }

    /// The symmetric 6x6 sum.
    ///
    /// ```
    /// use nalgebra::Matrix2x6;
    /// let mut acc = fisher::accumulate::InformationAccumulator::new();
    /// acc.add_isotropic(&Matrix2x6::from_element(1.0), 1.0);
    /// let j = acc.finish();
    /// approx::assert_relative_eq!(j[(5, 1)], 2.0);
    /// approx::assert_relative_eq!(j[(1, 5)], 2.0);
    /// ```
    pub fn finish(&self) -> Matrix6<f64> {
        symmetric_from_upper(&self.upper)
    }
}

#[inline(always)]
fn symmetric_from_upper(upper: &[f64; UNIQUE]) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    for (n, &(j, k)) in UPPER.iter().enumerate() {
        m[(j, k)] = upper[n];
        m[(k, j)] = upper[n];
    }
    m
}

/// The Fisher information of one view and how many points it saw.
///
/// The counts of each [`Visibility`] add up to the number of points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewInformation {
    /// $J = \sum_{i \text{ seen}} H_i^\top H_i / \sigma^2$, symmetric positive
    /// semi-definite, in the object-pose tangent $[\rho; \varphi]$
    /// (units: px² per unit tangent², divided by px²).
    pub information: Matrix6<f64>,
    /// Points seen ([`Visibility::Seen`]).
    pub seen: usize,
    /// Points not beyond the near plane ([`Visibility::BehindNear`]).
    pub behind_near: usize,
    /// Points outside the distortion's domain ([`Visibility::OutsideLensDomain`]).
    pub outside_lens_domain: usize,
    /// Points whose pixel is outside the image ([`Visibility::OutsideImage`]).
    pub outside_image: usize,
    /// Points whose normal faces away ([`Visibility::BackFacing`]).
    pub back_facing: usize,
    /// Points that pass every test above but that the caller's occlusion predicate
    /// hides ([`view_information_occluded`]); 0 from the occlusion-free paths.
    pub hidden: usize,
}

/// The Fisher information about the object pose from one view of `points` with
/// isotropic pixel noise: projection, visibility, Jacobian and accumulation in one
/// pass, allocation-free.
///
/// Zero seen points give zero information and `seen == 0`; deciding whether that is
/// an error is the caller's business. Undistorted cameras take the vectorised
/// kernel; cameras with distortion take the per-point path
/// ([`view_information_per_point`]).
///
/// ```
/// use approx::assert_relative_eq;
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise, ViewProjector};
/// use fisher::accumulate::{view_information, view_information_per_point};
/// use nalgebra::{Point3, Vector3};
/// use pose_belief::{Se3, So3};
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
/// let t_world_object = Se3::from_parts(So3::exp(&Vector3::new(0.1, 0.2, 0.3)), Vector3::new(0.1, 0.0, 2.0));
/// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
/// let pts: Vec<Point3<f64>> = (0..7).map(|i| Point3::new(0.05 * i as f64, -0.03 * i as f64, 0.02)).collect();
/// let points = ObjectPoints::try_new(&pts, None)?;
/// let noise = PixelNoise::try_new(0.7)?;
/// let fast = view_information(&view, &points, noise);
/// let slow = view_information_per_point(&view, &points, noise);
/// assert_eq!(fast.seen, 7);
/// assert_relative_eq!(fast.information.as_slice(), slow.information.as_slice(), max_relative = 1e-12);
/// # Ok::<(), camera::CameraError>(())
/// ```
pub fn view_information(
    projector: &ViewProjector,
    points: &ObjectPoints,
    noise: PixelNoise,
) -> ViewInformation {
    match projector.pinhole_view() {
        Some(view) => pinhole_information(view, points, noise),
        None => view_information_per_point(projector, points, noise),
    }
}

/// The same as [`view_information`] through the general per-point path: for each
/// point [`ViewProjector::project`], then [`ViewProjector::d_uv_d_xi_object`] and
/// [`InformationAccumulator::add_isotropic`]. Works for every camera; it is the
/// reference the fused kernel is tested against, and the path taken with distortion.
///
/// ```
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise, ViewProjector};
/// use fisher::accumulate::view_information_per_point;
/// use nalgebra::{Point3, Vector3};
/// use pose_belief::{Se3, So3};
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
/// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
/// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
/// let points = ObjectPoints::try_new(&[Point3::origin()], None)?;
/// let info = view_information_per_point(&view, &points, PixelNoise::try_new(2.0)?);
/// approx::assert_relative_eq!(info.information[(1, 1)], 250.0 * 250.0 / 4.0);
/// # Ok::<(), camera::CameraError>(())
/// ```
pub fn view_information_per_point(
    projector: &ViewProjector,
    points: &ObjectPoints,
    noise: PixelNoise,
) -> ViewInformation {
    per_point_information(projector, points, noise, |_, _| false)
}

/// The Fisher information of one view over the points that pass every test of
/// [`view_information`] (near plane, lens domain, image, facing) and that `hidden`
/// does not hide: the occlusion hook. `hidden` receives the point's index in `points`
/// and the object-frame point (so that a caller can keep per-point data, such as
/// `mesh::SupportedPoints`, beside the set) and is asked only for points that passed every other test, so an expensive predicate (a
/// ray cast) runs only where it can matter; points it hides are counted in
/// [`ViewInformation::hidden`] and add nothing.
///
/// Undistorted cameras take the fused kernel of [`view_information`] with the predicate
/// as its occlusion hook: the lanes of a register that pass every other test are asked
/// one by one, and the hidden ones get weight 0; cameras with distortion take the
/// per-point path. With a predicate that hides nothing the result equals
/// [`view_information`]'s bit for bit (and [`view_information_per_point`]'s to
/// rounding). [`view_information`] has no hook compiled into it at all.
///
/// ```
/// use approx::assert_relative_eq;
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise, ViewProjector};
/// use fisher::accumulate::{view_information, view_information_occluded};
/// use nalgebra::{Point3, Vector3};
/// use pose_belief::Se3;
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
/// let t_world_object = Se3::from_translation(Vector3::new(0.0, 0.0, 2.0));
/// let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_world_object)?;
/// let both = ObjectPoints::try_new(&[Point3::origin(), Point3::new(0.1, 0.0, 0.0)], None)?;
/// let noise = PixelNoise::try_new(1.0)?;
/// // Something hides the points with x > 0.05.
/// let info = view_information_occluded(&view, &both, noise, |_, p: &Point3<f64>| p.x > 0.05);
/// assert_eq!((info.seen, info.hidden), (1, 1));
/// let alone = view_information(&view, &ObjectPoints::try_new(&[Point3::origin()], None)?, noise);
/// assert_relative_eq!(info.information.as_slice(), alone.information.as_slice(), max_relative = 1e-12);
/// # Ok::<(), camera::CameraError>(())
/// ```
pub fn view_information_occluded(
    projector: &ViewProjector,
    points: &ObjectPoints,
    noise: PixelNoise,
    hidden: impl FnMut(usize, &Point3<f64>) -> bool,
) -> ViewInformation {
    match projector.pinhole_view() {
        Some(view) => pinhole_information_occluded(view, points, noise, hidden),
        None => per_point_information(projector, points, noise, hidden),
    }
}

/// The general per-point path with an occlusion predicate (`|_, _| false`: none).
fn per_point_information(
    projector: &ViewProjector,
    points: &ObjectPoints,
    noise: PixelNoise,
    mut hidden: impl FnMut(usize, &Point3<f64>) -> bool,
) -> ViewInformation {
    let mut acc = InformationAccumulator::new();
    let mut counts = [0usize; 5];
    let mut n_hidden = 0;
    for i in 0..points.len() {
        let (Some(p), n) = (points.point(i), points.normal(i)) else {
            continue;
        };
        let visibility = projector.project(&p, n.as_ref()).visibility;
        if visibility == Visibility::Seen && hidden(i, &p) {
            n_hidden += 1;
            continue;
        }
        counts[visibility as usize] += 1;
        if visibility == Visibility::Seen
            && let Some(h) = projector.d_uv_d_xi_object(&p)
        {
            acc.add_isotropic(&h, noise.sigma_px());
        }
    }
    ViewInformation {
        information: acc.finish(),
        seen: counts[Visibility::Seen as usize],
        behind_near: counts[Visibility::BehindNear as usize],
        outside_lens_domain: counts[Visibility::OutsideLensDomain as usize],
        outside_image: counts[Visibility::OutsideImage as usize],
        back_facing: counts[Visibility::BackFacing as usize],
        hidden: n_hidden,
    }
}

/// The pinhole path of [`view_information_occluded`]: the bounding-sphere cull of
/// [`pinhole_information`], then the fused kernel with `hidden` as its occlusion hook,
/// asked about the lanes that pass every other test. With a predicate that hides nothing
/// the result is [`view_information`]'s bit for bit.
fn pinhole_information_occluded(
    view: &PinholeView,
    points: &ObjectPoints,
    noise: PixelNoise,
    hidden: impl FnMut(usize, &Point3<f64>) -> bool,
) -> ViewInformation {
    let m = points.len();
    let nothing = |behind_near, outside_image| ViewInformation {
        information: Matrix6::zeros(),
        seen: 0,
        behind_near,
        outside_lens_domain: 0,
        outside_image,
        back_facing: 0,
        hidden: 0,
    };
    match points.bounding_sphere().and_then(|s| view.cull(s)) {
        Some(Visibility::BehindNear) => return nothing(m, 0),
        Some(Visibility::OutsideImage) => return nothing(0, m),
        _ => {}
    }
    let totals = dispatch(PinholeKernel {
        view,
        points,
        hook: Predicate(hidden),
    });
    information_from_totals(view, points, noise, &totals)
}

/// The [`ViewInformation`] of the kernel's totals (inlined: its ~340-byte result is
/// then built in place rather than copied out).
#[inline]
/// A view's information and tallies from its kernel totals: the lane sums scaled by
/// $1/\sigma^2$, made symmetric and rotated into the object tangent ($D^\top S D$).
///
/// Run under `pulp`'s runtime dispatch like the kernel, so that this per-view 6×6
/// arithmetic is compiled with AVX2 where the CPU has it instead of two-lane SSE2; Rust
/// never contracts a multiply and an add into an FMA, so the same operations in the same
/// order give the same bits on every instruction set.
fn information_from_totals(
    view: &PinholeView,
    points: &ObjectPoints,
    noise: PixelNoise,
    totals: &KernelTotals,
) -> ViewInformation {
    static ARCH: LazyLock<pulp::Arch> = LazyLock::new(pulp::Arch::new);
    ARCH.dispatch(FromTotals {
        view,
        points,
        noise,
        totals,
    })
}

/// [`information_from_totals`] as a `pulp` operation.
struct FromTotals<'a> {
    view: &'a PinholeView,
    points: &'a ObjectPoints,
    noise: PixelNoise,
    totals: &'a KernelTotals,
}

impl pulp::WithSimd for FromTotals<'_> {
    type Output = ViewInformation;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> ViewInformation {
        information_from_totals_here(self.view, self.points, self.noise, self.totals)
    }
}

/// [`information_from_totals`]'s arithmetic, inlined into whichever instruction set runs it.
#[inline(always)]
fn information_from_totals_here(
    view: &PinholeView,
    points: &ObjectPoints,
    noise: PixelNoise,
    totals: &KernelTotals,
) -> ViewInformation {
    let upper = totals.upper.map(|u| u * noise.inverse_variance());
    // The counts are sums of 0/1 weights, exact integers in f64.
    let seen = totals.seen as usize;
    let behind_near = totals.behind as usize;
    let outside_image = totals.outside as usize;
    ViewInformation {
        information: rotate_congruence(&upper, &view.r_camera_object()),
        seen,
        behind_near,
        outside_lens_domain: 0,
        outside_image,
        back_facing: points.len() - seen - totals.hidden - behind_near - outside_image,
        hidden: totals.hidden,
    }
}

/// Per-lane running sums of the fused kernel: the 21 unique entries of
/// $\sum G^\top G$ and the visibility tallies (as `f64` sums of 0/1 lane weights,
/// exact below $2^{53}$ points per lane): points in front of the near plane, in
/// front and in the image, and seen (all tests passed).
///
/// Aligned to a cache line: there are more sums than registers, so some live on the
/// stack, and pulp's vector types are aligned only to their `f64` lanes (see
/// [`CacheAligned`]).
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct LaneSums<S: pulp::Simd> {
    s: [S::f64s; UNIQUE],
    seen: S::f64s,
    front: S::f64s,
    framed: S::f64s,
}

/// The kernel's per-view totals after the lanes are summed.
struct KernelTotals {
    upper: [f64; UNIQUE],
    seen: f64,
    behind: f64,
    outside: f64,
    /// Points the hook hid (0 without one).
    hidden: usize,
}

/// The fused kernel over one point set, dispatched on CPU features, with an occlusion
/// hook asked about each point that passed every other test ([`NoOcclusion`]: none, and
/// then the hook's code is compiled out).
struct PinholeKernel<'a, H> {
    view: &'a PinholeView,
    points: &'a ObjectPoints,
    hook: H,
}

/// The kernel's occlusion hook: `hidden(i, p)` for point `i` at `p`, asked only for
/// points that passed the projection and visibility tests.
trait OcclusionHook {
    /// `false` for the occlusion-free kernel, whose code then has no hook in it at all.
    const ACTIVE: bool;
    fn hidden(&mut self, index: usize, p_object: &Point3<f64>) -> bool;
}

/// No occlusion: the plain fused kernel.
struct NoOcclusion;

impl OcclusionHook for NoOcclusion {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn hidden(&mut self, _: usize, _: &Point3<f64>) -> bool {
        false
    }
}

/// A caller's predicate as the hook.
struct Predicate<F>(F);

impl<F: FnMut(usize, &Point3<f64>) -> bool> OcclusionHook for Predicate<F> {
    const ACTIVE: bool = true;
    #[inline(always)]
    fn hidden(&mut self, index: usize, p_object: &Point3<f64>) -> bool {
        (self.0)(index, p_object)
    }
}

/// Clears the seen weight of the lanes of the register starting at point `base` that
/// `hook` hides, counting them in `hidden`: one store, a scalar look at each seen lane
/// and one load per register, only on the occlusion path.
#[inline(always)]
fn apply_hook<S: pulp::Simd, H: OcclusionHook>(
    seen: SimdLanes<S>,
    base: usize,
    points: &ObjectPoints,
    hook: &mut H,
    hidden: &mut usize,
) -> SimdLanes<S> {
    if !H::ACTIVE {
        return seen;
    }
    let simd = seen.simd();
    let mut weights = [0.0; 8];
    let lanes = S::F64_LANES.min(weights.len());
    simd.partial_store_f64s(&mut weights[..lanes], seen.raw());
    let mut changed = false;
    for (lane, w) in weights[..lanes].iter_mut().enumerate() {
        if *w == 0.0 {
            continue;
        }
        let i = base + lane;
        let (Some(&x), Some(&y), Some(&z)) =
            (points.xs().get(i), points.ys().get(i), points.zs().get(i))
        else {
            continue;
        };
        if hook.hidden(i, &Point3::new(x, y, z)) {
            *w = 0.0;
            *hidden += 1;
            changed = true;
        }
    }
    if changed {
        SimdLanes::new(simd, simd.partial_load_f64s(&weights[..lanes]))
    } else {
        seen
    }
}

/// Lane indices `0, 1, 2, ...` for the remainder mask (enough for 8-lane registers).
const IOTA: [f64; 8] = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];

/// One register's staged row entries (see [`STAGED`]).
type Staged<S> = [<S as pulp::Simd>::f64s; STAGED];

impl<H: OcclusionHook> pulp::WithSimd for PinholeKernel<'_, H> {
    type Output = KernelTotals;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> KernelTotals {
        // Decided once per view, not per register: with the test inside the loop, each
        // register's normals were loaded in one branch and spilled to the stack for the
        // facing test in the next (three extra loads and stores per register).
        if self.points.normals().is_some() {
            self.run::<S, true>(simd)
        } else {
            self.run::<S, false>(simd)
        }
    }
}

impl<H: OcclusionHook> PinholeKernel<'_, H> {
    /// The kernel body for points with (`NORMALS`) or without normals.
    #[inline(always)]
    fn run<S: pulp::Simd, const NORMALS: bool>(self, simd: S) -> KernelTotals {
        let mut hook = self.hook;
        let mut hidden = 0usize;
        let mut base = 0usize;
        let step = S::F64_LANES;
        let zero = simd.splat_f64s(0.0);
        let mut sums = LaneSums::<S> {
            s: [zero; UNIQUE],
            seen: zero,
            front: zero,
            framed: zero,
        };
        // The sums' address escapes (the `black_box`es below are opaque to the
        // compiler), so they live in memory across each chunk's `black_box` and the
        // passes' rows, read through the pointer it returns, might alias them: each
        // pass's ten register sums are added to `sums` when the pass ends. Without
        // this the compiler kept some sums in registers across the chunk loop, spilled
        // them at every chunk, and sank pass 1's adds past pass 2, storing and
        // reloading its ten partial sums (about 15 loads and 14 stores a chunk more
        // than the 20 read-modify-writes). Same adds in the same order.
        core::hint::black_box(&mut sums);
        let p = self.points;
        let lanes = |v: S::f64s| SimdLanes::new(simd, v);
        let lanes3 = |[x, y, z]: [S::f64s; 3]| [lanes(x), lanes(y), lanes(z)];
        // The view's constants in registers (or as memory operands), once per view.
        let view = self.view.lanes(lanes(zero));
        let all = lanes(zero).splat(1.0);
        let (xs, x_tail) = S::as_simd_f64s(p.xs());
        let (ys, y_tail) = S::as_simd_f64s(p.ys());
        let (zs, z_tail) = S::as_simd_f64s(p.zs());
        // Without normals the normal columns are stand-ins (the coordinates, same
        // lengths, so the six columns zip without bounds checks) and never read.
        let (nxs, nys, nzs, n_tails) = match p.normals() {
            Some(n) => {
                let (nx, nx_tail) = S::as_simd_f64s(n.nx);
                let (ny, ny_tail) = S::as_simd_f64s(n.ny);
                let (nz, nz_tail) = S::as_simd_f64s(n.nz);
                (nx, ny, nz, Some([nx_tail, ny_tail, nz_tail]))
            }
            None => (xs, ys, zs, None),
        };
        // Whole chunks of CHUNK_BLOCKS registers: each register staged into a buffer in
        // memory, then the chunk accumulated with the sums in registers.
        let (xc, x_rest) = xs.as_chunks::<CHUNK_BLOCKS>();
        let (yc, y_rest) = ys.as_chunks::<CHUNK_BLOCKS>();
        let (zc, z_rest) = zs.as_chunks::<CHUNK_BLOCKS>();
        let (nxc, nx_rest) = nxs.as_chunks::<CHUNK_BLOCKS>();
        let (nyc, ny_rest) = nys.as_chunks::<CHUNK_BLOCKS>();
        let (nzc, nz_rest) = nzs.as_chunks::<CHUNK_BLOCKS>();
        if !xc.is_empty() {
            // Written once per view that has a whole chunk (80 stores), then reused: the
            // staging loop below overwrites every entry before `accumulate` reads it.
            let mut staged: CacheAligned<[Staged<S>; CHUNK_BLOCKS]> =
                CacheAligned([[zero; STAGED]; CHUNK_BLOCKS]);
            let mut depths = CacheAligned([view.depth(lanes3([zero; 3])); CHUNK_BLOCKS]);
            let chunks = xc.iter().zip(yc).zip(zc).zip(nxc).zip(nyc).zip(nzc);
            for (((((x, y), z), nx), ny), nz) in chunks {
                let mut occ = Occ {
                    points: p,
                    hook: &mut hook,
                    hidden: &mut hidden,
                };
                // A loop, not eight written-out calls: unrolled, the eight registers'
                // projections were scheduled into one another and the compiler ran out
                // of the 16 AVX2 registers (about 19 spill stores and 31 reloads per
                // register of points, which bound the loop on Zen 1's two load/store
                // units). Rolled, each register's staging is one block with its
                // constants as memory operands and its rows stored straight into
                // `staged`. Same operations in the same order, so the same bits.
                //
                // The chunk's depths (depth row, near test, 1/z) come first, in a loop of
                // their own: each register's projection was one dependency chain ending in
                // the divide, and with the divides done ahead the staging loop does not
                // wait on them. Zen 1, quiet, `nbv bench` 10 000 × 1000, 6 interleaved
                // rounds: 1.8 % less time on 1 thread (session 11), though 2.7 more
                // instructions per point (the depth buffer's stores and loads).
                for (i, d) in depths.0.iter_mut().enumerate() {
                    *d = view.depth(lanes3([x[i], y[i], z[i]]));
                }
                for (i, (slot, &d)) in staged.0.iter_mut().zip(&depths.0).enumerate() {
                    let block = Block {
                        p: [x[i], y[i], z[i]],
                        n: [nx[i], ny[i], nz[i]],
                    };
                    *slot = stage_block::<S, H, NORMALS>(
                        &view,
                        block,
                        d,
                        all,
                        &mut sums,
                        &mut occ,
                        base + i * step,
                    );
                }
                // Through `black_box`, so that the compiler does not see the chunk's
                // length: knowing it, it unrolled the two passes and then computed them
                // one sum at a time over all eight registers, holding each staged row in a
                // register and spilling it to a second stack slot (some 20 more stores
                // and loads per register). As a loop of unknown length each pass keeps
                // its ten sums in registers and reads the rows from `staged`. The same
                // operations in the same order.
                accumulate(simd, core::hint::black_box(&staged.0[..]), &mut sums);
                base += CHUNK_BLOCKS * step;
            }
        }
        // The remaining whole registers, one at a time.
        let rest = x_rest
            .iter()
            .zip(y_rest)
            .zip(z_rest)
            .zip(nx_rest)
            .zip(ny_rest)
            .zip(nz_rest);
        for (((((&x, &y), &z), &nx), &ny), &nz) in rest {
            let block = Block {
                p: [x, y, z],
                n: [nx, ny, nz],
            };
            let mut occ = Occ {
                points: p,
                hook: &mut hook,
                hidden: &mut hidden,
            };
            let depth = view.depth(lanes3(block.p));
            let staged = CacheAligned([stage_block::<S, H, NORMALS>(
                &view, block, depth, all, &mut sums, &mut occ, base,
            )]);
            accumulate(simd, &staged.0, &mut sums);
            base += step;
        }
        if !x_tail.is_empty() {
            let load = |t: &[f64]| lanes(simd.partial_load_f64s(t));
            let pts = [load(x_tail), load(y_tail), load(z_tail)];
            let n = n_tails.map(|t| [load(t[0]), load(t[1]), load(t[2])]);
            // 1 in the lanes holding real points, 0 in the zero padding.
            let iota = load(&IOTA);
            let valid =
                SimdLanes::select(iota.lt(iota.splat(x_tail.len() as f64)), all, lanes(zero));
            let mut occ = Occ {
                points: p,
                hook: &mut hook,
                hidden: &mut hidden,
            };
            let depth = view.depth(pts);
            let staged = CacheAligned([stage(
                &view, pts, depth, n, valid, &mut sums, &mut occ, base,
            )]);
            accumulate(simd, &staged.0, &mut sums);
        }
        let seen = simd.reduce_sum_f64s(sums.seen);
        let front = simd.reduce_sum_f64s(sums.front);
        let framed = simd.reduce_sum_f64s(sums.framed);
        // A loop, not `sums.s.map(..)`: the closure through `map` is not inlined here,
        // so it loses the target features and every reduction becomes calls (~690
        // instructions per view against ~130). Same reductions, same sums.
        let mut upper = [0.0; UNIQUE];
        for (total, &lanes) in upper.iter_mut().zip(&sums.s) {
            *total = simd.reduce_sum_f64s(lanes);
        }
        KernelTotals {
            upper,
            seen,
            behind: p.len() as f64 - front,
            outside: front - framed,
            hidden,
        }
    }
}

/// A value aligned to a 64-byte cache line (and so to any SIMD register width here).
///
/// pulp's `f64x4`/`f64x8` are `#[repr(C)]` structs of `f64`s, aligned to 8 bytes, so a
/// stack array of them lands wherever the frame puts it: at 16 mod 32, every other
/// 32-byte load and store of the staged rows splits a cache line. Which case a run got
/// depended on the stack's ASLR offset; on a Zen 3 (AMD EPYC, family 25) the split case
/// ranked 10 000 × 1000 in 79.8 ms instead of 62.4 ms on one thread.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct CacheAligned<T>(T);

/// Blocks of lanes whose reduced rows are staged on the stack before accumulation.
/// Staging lets the accumulation loops keep their sums in registers (there are more
/// sums than SIMD registers), so each point costs a few stores instead of a
/// read-modify-write of every sum.
const CHUNK_BLOCKS: usize = 8;

/// Nonzero entries of the two reduced rows: `u[0], u[2..6], v[1..6]`.
const STAGED: usize = 10;

/// One register of points and of their normals (stand-ins without normals).
#[derive(Clone, Copy)]
struct Block<V> {
    p: [V; 3],
    n: [V; 3],
}

/// [`stage`] of a whole register, with (`NORMALS`) or without its normals, from the
/// register's [`PinholeLanes::depth`] (computed ahead, so that the divides are off the
/// staging loop's chain).
#[inline(always)]
fn stage_block<S: pulp::Simd, H: OcclusionHook, const NORMALS: bool>(
    view: &PinholeLanes<SimdLanes<S>>,
    block: Block<S::f64s>,
    depth: PinholeDepth<SimdLanes<S>>,
    all: SimdLanes<S>,
    sums: &mut LaneSums<S>,
    occ: &mut Occ<'_, '_, H>,
    base: usize,
) -> Staged<S> {
    let simd = all.simd();
    let lanes = |[x, y, z]: [S::f64s; 3]| {
        [
            SimdLanes::new(simd, x),
            SimdLanes::new(simd, y),
            SimdLanes::new(simd, z),
        ]
    };
    let n = if NORMALS { Some(lanes(block.n)) } else { None };
    stage(view, lanes(block.p), depth, n, all, sums, occ, base)
}

/// What [`stage`] needs for the occlusion hook: the point columns, the hook and the
/// count of points it hid.
struct Occ<'p, 'h, H> {
    points: &'p ObjectPoints,
    hook: &'h mut H,
    hidden: &'h mut usize,
}

/// Projects one register of points, tests visibility, tallies, and returns the
/// weighted nonzero reduced-row entries (weight 0 for unseen lanes). `valid` is 1
/// in lanes that hold a point and 0 in padding.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stage<S: pulp::Simd, H: OcclusionHook>(
    view: &PinholeLanes<SimdLanes<S>>,
    p: [SimdLanes<S>; 3],
    depth: PinholeDepth<SimdLanes<S>>,
    n: Option<[SimdLanes<S>; 3]>,
    valid: SimdLanes<S>,
    sums: &mut LaneSums<S>,
    occ: &mut Occ<'_, '_, H>,
    base: usize,
) -> Staged<S> {
    let pt = view.point_at(p, depth);
    let in_image = view.in_image(&pt);
    // `keep`: an `and` of the mask bits, the same bits as `select(mask, x, 0)`.
    let front = valid.keep(pt.in_front);
    let framed = front.keep(in_image);
    let seen = match n {
        Some(n) => framed.keep(view.faces_camera(p, n)),
        None => framed,
    };
    // The occlusion hook, for the lanes that passed every other test (compiled out
    // without one).
    let seen = apply_hook(seen, base, occ.points, occ.hook, occ.hidden);
    let rows = view.reduced_rows(&pt, seen);
    let (u, v) = (rows.u, rows.v);
    let simd = valid.simd();
    sums.seen = simd.add_f64s(sums.seen, seen.raw());
    sums.front = simd.add_f64s(sums.front, front.raw());
    sums.framed = simd.add_f64s(sums.framed, framed.raw());
    [
        u[0].raw(),
        u[2].raw(),
        u[3].raw(),
        u[4].raw(),
        u[5].raw(),
        v[1].raw(),
        v[2].raw(),
        v[3].raw(),
        v[4].raw(),
        v[5].raw(),
    ]
}

/// Adds $g_u^\top g_u + g_v^\top g_v$ of staged blocks to the lane sums, in two
/// passes of ten register-held sums each.
#[inline(always)]
fn accumulate<S: pulp::Simd>(simd: S, staged: &[[S::f64s; STAGED]], sums: &mut LaneSums<S>) {
    let fma = |acc: S::f64s, x: S::f64s, y: S::f64s| simd.mul_add_e_f64s(x, y, acc);
    let zero = simd.splat_f64s(0.0);
    // Pass 1: entries with one term, (0, 0), (0, 2..6), (1, 1), (1, 2..6).
    let mut a = [zero; 10];
    for g in staged {
        let [u0, u2, u3, u4, u5, v1, v2, v3, v4, v5] = *g;
        let terms = [
            (u0, u0),
            (u0, u2),
            (u0, u3),
            (u0, u4),
            (u0, u5),
            (v1, v1),
            (v1, v2),
            (v1, v3),
            (v1, v4),
            (v1, v5),
        ];
        for (acc, (x, y)) in a.iter_mut().zip(terms) {
            *acc = fma(*acc, x, y);
        }
    }
    // Upper-triangle indices (as in UPPER) of the two passes; entry 1, (0, 1), is 0.
    // Added before pass 2, so its ten sums are free registers there (see `run`).
    const PASS1: [usize; 10] = [0, 2, 3, 4, 5, 6, 7, 8, 9, 10];
    for (&n, acc) in PASS1.iter().zip(a) {
        sums.s[n] = simd.add_f64s(sums.s[n], acc);
    }
    // Pass 2: entries (j, k), 2 ≤ j ≤ k < 6, with a u and a v term.
    let mut b = [zero; 10];
    for g in staged {
        let [_, u2, u3, u4, u5, _, v2, v3, v4, v5] = *g;
        let terms = [
            (u2, u2, v2, v2),
            (u2, u3, v2, v3),
            (u2, u4, v2, v4),
            (u2, u5, v2, v5),
            (u3, u3, v3, v3),
            (u3, u4, v3, v4),
            (u3, u5, v3, v5),
            (u4, u4, v4, v4),
            (u4, u5, v4, v5),
            (u5, u5, v5, v5),
        ];
        for (acc, (x, y, z, w)) in b.iter_mut().zip(terms) {
            *acc = fma(fma(*acc, x, y), z, w);
        }
    }
    for (n, acc) in (11..UNIQUE).zip(b) {
        sums.s[n] = simd.add_f64s(sums.s[n], acc);
    }
}

/// The pinhole path: a view whose bounding-sphere test ([`PinholeView::cull`]) shows
/// that every point fails the same test costs no per-point work and reports them all
/// under that reason, exactly as the kernel would; other views run the kernel.
fn pinhole_information(
    view: &PinholeView,
    points: &ObjectPoints,
    noise: PixelNoise,
) -> ViewInformation {
    let culled = points.bounding_sphere().and_then(|s| view.cull(s));
    let m = points.len();
    let nothing = |behind_near, outside_image| ViewInformation {
        information: Matrix6::zeros(),
        seen: 0,
        behind_near,
        outside_lens_domain: 0,
        outside_image,
        back_facing: 0,
        hidden: 0,
    };
    match culled {
        Some(Visibility::BehindNear) => nothing(m, 0),
        Some(Visibility::OutsideImage) => nothing(0, m),
        _ => pinhole_information_unculled(view, points, noise),
    }
}

/// The fused kernel on every point (no culling).
fn pinhole_information_unculled(
    view: &PinholeView,
    points: &ObjectPoints,
    noise: PixelNoise,
) -> ViewInformation {
    let totals = dispatch(PinholeKernel {
        view,
        points,
        hook: NoOcclusion,
    });
    information_from_totals(view, points, noise, &totals)
}

/// Runs the kernel with the widest instruction set this CPU has (runtime detection
/// through `pulp`; portable scalar code where there is no SIMD support), except that
/// views of fewer than [`WIDE_MIN_POINTS`] points use AVX2 where the CPU has AVX-512.
///
/// The detection runs once per process: `pulp::Arch::new` queries a dozen CPU
/// features, which costs more than a small view's whole kernel.
#[inline(always)]
fn dispatch<H: OcclusionHook>(kernel: PinholeKernel<'_, H>) -> KernelTotals {
    static ARCH: LazyLock<pulp::Arch> = LazyLock::new(pulp::Arch::new);
    #[cfg(target_arch = "x86_64")]
    {
        static V3: LazyLock<Option<pulp::x86::V3>> = LazyLock::new(pulp::x86::V3::try_new);
        if kernel.points.len() < WIDE_MIN_POINTS
            && let Some(simd) = *V3
        {
            return pulp::Simd::vectorize(simd, kernel);
        }
    }
    ARCH.dispatch(kernel)
}

/// Below this many points per view the 4-lane AVX2 kernel beats the 8-lane AVX-512
/// one. Measured on this project's 2-core Xeon (CPU time per view, `M` points):
/// AVX-512 about 600 ns + 3.0 ns·M, AVX2 about 140 ns + 4.1 ns·M, crossing near
/// M = 420. Where the AVX-512 fixed cost comes from is not known (it is not the
/// dispatch, which costs ~20 ns, nor the zeroing of the staging buffer). Both paths
/// give the same information to rounding.
const WIDE_MIN_POINTS: usize = 400;

/// $R^\top S_{ij} R$ for the 3×3 block $(i, j)$ of the symmetric `s` (rows of the
/// matrix), as `[row][column]`: $P = R^\top S_{ij}$, then $P R$, each entry summed
/// left to right over the inner index (the order of nalgebra's `Matrix3` product, which
/// this replaced: the same bits, without its generic column loops and copies).
#[inline(always)]
fn congruence_block(upper: &[f64; UNIQUE], r: &[[f64; 3]; 3], i: usize, j: usize) -> [[f64; 3]; 3] {
    let s_ij = |b: usize, c: usize| upper[UPPER_INDEX[3 * i + b][3 * j + c]];
    let mut p = [[0.0; 3]; 3];
    for (a, row) in p.iter_mut().enumerate() {
        for (c, out) in row.iter_mut().enumerate() {
            *out = r[0][a] * s_ij(0, c) + r[1][a] * s_ij(1, c) + r[2][a] * s_ij(2, c);
        }
    }
    let mut n = [[0.0; 3]; 3];
    for (out_row, p_row) in n.iter_mut().zip(&p) {
        for (d, out) in out_row.iter_mut().enumerate() {
            *out = p_row[0] * r[0][d] + p_row[1] * r[1][d] + p_row[2] * r[2][d];
        }
    }
    n
}

/// Where entry $(j, k)$ of a symmetric 6×6 matrix is in its `UPPER`-ordered unique
/// entries (read straight from them: filling a 6×6 first cost ~300 instructions a view).
const UPPER_INDEX: [[usize; 6]; 6] = {
    let mut out = [[0; 6]; 6];
    let mut n = 0;
    while n < UNIQUE {
        let (j, k) = UPPER[n];
        out[j][k] = n;
        out[k][j] = n;
        n += 1;
    }
    out
};

/// $D^\top S D$ with $D = \mathrm{blockdiag}(R, R)$, block by block, from the 21 unique
/// entries of the symmetric $S$ (`UPPER` order); `r` is $R$'s rows.
#[inline(always)]
fn rotate_congruence(upper: &[f64; UNIQUE], r: &[[f64; 3]; 3]) -> Matrix6<f64> {
    let (tt, tr, rr) = (
        congruence_block(upper, r, 0, 0),
        congruence_block(upper, r, 0, 1),
        congruence_block(upper, r, 1, 1),
    );
    // The assembled D^T S D: its lower-left block is tr's transpose.
    let j = |x: usize, y: usize| match (x < 3, y < 3) {
        (true, true) => tt[x][y],
        (true, false) => tr[x][y - 3],
        (false, true) => tr[y][x - 3],
        (false, false) => rr[x - 3][y - 3],
    };
    // Exact symmetry (the diagonal blocks are symmetric up to rounding): the midpoint of
    // each entry and its mirror, which leaves the off-diagonal blocks as they are.
    Matrix6::from_fn(|x, y| (j(x, y) + j(y, x)) * 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use camera::{BrownConrady, Camera, Distortion, PinholeIntrinsics};
    use nalgebra::{Point3, Vector3, Vector6};
    use pose_belief::{Se3, So3};
    use rand::rngs::StdRng;
    use rand::{RngExt, SeedableRng};

    /// Relative tolerance of the fused path against the naive sum.
    const REL_TOL: f64 = 1e-12;

    fn intrinsics() -> PinholeIntrinsics {
        PinholeIntrinsics::try_new(525.0, 520.0, 319.5, 239.5, 640, 480).unwrap()
    }

    fn cameras() -> Vec<Camera> {
        vec![
            Camera::pinhole(intrinsics(), 0.2).unwrap(),
            Camera::try_new(
                intrinsics(),
                Distortion::BrownConrady(
                    BrownConrady::try_new(-0.35, 0.02, 1e-3, -2e-3, 0.0).unwrap(),
                ),
                0.2,
            )
            .unwrap(),
        ]
    }

    /// A random view in which points fail for every reason: some behind the near
    /// plane, some outside the image (and for strong distortion outside its domain),
    /// random normals so about half face away.
    fn scene(rng: &mut StdRng, m: usize, normals: bool) -> (Se3, Se3, ObjectPoints) {
        let mut v6 = || Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let t_wc = Se3::exp(&v6());
        let phi = v6();
        let t_co = Se3::from_parts(
            So3::exp(&(Vector3::new(phi[3], phi[4], phi[5]) * 2.0)),
            Vector3::new(0.2 * phi[0], 0.2 * phi[1], 1.5),
        );
        let t_wo = t_wc.compose(&t_co);
        let pts: Vec<Point3<f64>> = (0..m)
            .map(|_| {
                Point3::new(
                    rng.random_range(-1.2..1.2),
                    rng.random_range(-1.2..1.2),
                    rng.random_range(-1.6..1.6),
                )
            })
            .collect();
        let ns: Vec<Vector3<f64>> = (0..m)
            .map(|_| {
                Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
                .normalize()
            })
            .collect();
        let points = ObjectPoints::try_new(&pts, normals.then_some(&ns[..])).unwrap();
        (t_wc, t_wo, points)
    }

    /// The naive reference: camera per-point Jacobian and a plain nalgebra sum.
    fn naive(
        view: &ViewProjector,
        points: &ObjectPoints,
        sigma_px: f64,
    ) -> (Matrix6<f64>, [usize; 5]) {
        let mut j = Matrix6::zeros();
        let mut counts = [0; 5];
        for i in 0..points.len() {
            let p = points.point(i).unwrap();
            let vis = view.project(&p, points.normal(i).as_ref()).visibility;
            counts[vis as usize] += 1;
            if vis.is_seen() {
                let h = view.d_uv_d_xi_object(&p).unwrap();
                j += h.transpose() * h / (sigma_px * sigma_px);
            }
        }
        (j, counts)
    }

    fn assert_close(a: &Matrix6<f64>, b: &Matrix6<f64>) {
        let scale = b.amax();
        let err = (a - b).amax();
        assert!(
            err <= REL_TOL * scale,
            "error {err} vs scale {scale}\n{a}\n{b}"
        );
    }

    fn counts_of(info: &ViewInformation) -> [usize; 5] {
        let mut c = [0; 5];
        c[Visibility::Seen as usize] = info.seen;
        c[Visibility::BehindNear as usize] = info.behind_near;
        c[Visibility::OutsideLensDomain as usize] = info.outside_lens_domain;
        c[Visibility::OutsideImage as usize] = info.outside_image;
        c[Visibility::BackFacing as usize] = info.back_facing;
        c
    }

    #[test]
    fn fused_matches_naive_on_random_scenes() {
        let mut rng = StdRng::seed_from_u64(0xf15e);
        let noise = PixelNoise::try_new(0.8).unwrap();
        let mut reasons_seen = [0usize; 5];
        for trial in 0..60 {
            // Sizes around the lane count exercise every remainder.
            let m = [0, 1, 3, 4, 5, 7, 8, 9, 63, 64, 65, 250][trial % 12];
            for camera in cameras() {
                for normals in [false, true] {
                    let (t_wc, t_wo, points) = scene(&mut rng, m, normals);
                    let view = ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap();
                    let info = view_information(&view, &points, noise);
                    let (j_ref, counts) = naive(&view, &points, noise.sigma_px());
                    assert_eq!(counts_of(&info), counts, "m = {m}");
                    assert_close(&info.information, &j_ref);
                    let slow = view_information_per_point(&view, &points, noise);
                    assert_eq!(counts_of(&slow), counts);
                    assert_close(&slow.information, &j_ref);
                    for (r, c) in reasons_seen.iter_mut().zip(counts) {
                        *r += c;
                    }
                }
            }
        }
        // The scenes really exercise every reason.
        assert!(reasons_seen.iter().all(|&c| c > 50), "{reasons_seen:?}");
    }

    #[test]
    fn every_instruction_set_gives_the_same_information() {
        let mut rng = StdRng::seed_from_u64(7);
        let camera = Camera::pinhole(intrinsics(), 0.2).unwrap();
        // 37, 5 and 403 points leave remainders for 4- and 8-lane registers; 3 has no
        // full block; 403 is past WIDE_MIN_POINTS, so `dispatch` takes the widest set.
        for (m, normals) in [(37, false), (37, true), (5, true), (3, false), (403, true)] {
            let (t_wc, t_wo, points) = scene(&mut rng, m, normals);
            let view = ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap();
            let pv = view.pinhole_view().unwrap();
            let kernel = || PinholeKernel {
                view: pv,
                points: &points,
                hook: NoOcclusion,
            };
            let mut results = vec![
                pulp::Simd::vectorize(pulp::Scalar::new(), kernel()),
                dispatch(kernel()),
            ];
            #[cfg(target_arch = "x86_64")]
            {
                if let Some(simd) = pulp::x86::V3::try_new() {
                    results.push(pulp::Simd::vectorize(simd, kernel()));
                }
                if let Some(simd) = pulp::x86::V4::try_new() {
                    results.push(pulp::Simd::vectorize(simd, kernel()));
                }
            }
            let naive =
                view_information_per_point(&view, &points, PixelNoise::try_new(1.0).unwrap());
            for r in &results {
                assert_eq!(r.seen as usize, naive.seen);
                assert_eq!(r.behind as usize, naive.behind_near);
                assert_eq!(r.outside as usize, naive.outside_image);
                for (x, y) in r.upper.iter().zip(&results[0].upper) {
                    assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
                }
            }
        }
    }

    #[test]
    fn zero_seen_points_give_zero_information() {
        let noise = PixelNoise::try_new(1.0).unwrap();
        for camera in cameras() {
            // Every point behind the camera.
            let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, -1.0); 9], None).unwrap();
            let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity()).unwrap();
            let info = view_information(&view, &points, noise);
            assert_eq!(info.seen, 0);
            assert_eq!(info.behind_near, 9);
            assert_eq!(info.information, Matrix6::zeros());
            let empty = view_information(&view, &ObjectPoints::default(), noise);
            assert_eq!(empty.seen, 0);
            assert_eq!(empty.information, Matrix6::zeros());
        }
    }

    #[test]
    fn accumulator_matches_naive_sum_with_full_covariances() {
        let mut rng = StdRng::seed_from_u64(11);
        let mut acc = InformationAccumulator::new();
        let mut reference = Matrix6::zeros();
        for _ in 0..40 {
            let h = Matrix2x6::from_fn(|_, _| rng.random_range(-50.0..50.0));
            let l = Matrix2::from_fn(|_, _| rng.random_range(-1.0..1.0));
            let r_inv = l * l.transpose() + Matrix2::identity() * 0.1;
            acc.add(&h, &r_inv);
            reference += h.transpose() * r_inv * h;
        }
        assert_eq!(acc.count(), 40);
        assert_close(&acc.finish(), &reference);
        let j = acc.finish();
        assert_eq!(j, j.transpose());
    }

    #[test]
    fn reduced_rows_agree_with_dense_formula() {
        let camera = Camera::pinhole(intrinsics(), 0.2).unwrap();
        let t_wo = Se3::from_parts(
            So3::exp(&Vector3::new(0.3, -0.2, 0.5)),
            Vector3::new(0.1, 0.2, 2.0),
        );
        let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_wo).unwrap();
        let pv = view.pinhole_view().unwrap();
        let p = Point3::new(0.3, -0.1, 0.2);
        let (a, q) = view.d_uv_d_p_camera_and_q(&p).unwrap();
        let rows = pv.reduced_rows(&pv.point([p.x, p.y, p.z]), 1.0);
        let gu = camera::kernel::reduced_row([a[(0, 0)], a[(0, 1)], a[(0, 2)]], [q.x, q.y, q.z]);
        let gv = camera::kernel::reduced_row([a[(1, 0)], a[(1, 1)], a[(1, 2)]], [q.x, q.y, q.z]);
        for k in 0..6 {
            assert!((rows.u[k] - gu[k]).abs() <= 1e-12 * gu[k].abs().max(1.0));
            assert!((rows.v[k] - gv[k]).abs() <= 1e-12 * gv[k].abs().max(1.0));
        }
        assert_eq!(rows.u[1], 0.0);
        assert_eq!(rows.v[0], 0.0);
    }

    /// A random object (a cluster of points, with or without normals, some near the
    /// camera) seen from a random camera anywhere around it, often behind it or
    /// looking away, so that many views are culled.
    fn cull_scene(
        t: [f64; 3],
        phi: [f64; 3],
        pts: &[[f64; 3]],
        normals: bool,
    ) -> (ViewProjector, ObjectPoints) {
        let camera = Camera::pinhole(intrinsics(), 0.2).unwrap();
        let t_wo = Se3::from_parts(
            So3::exp(&Vector3::new(phi[0], phi[1], phi[2])),
            Vector3::new(t[0], t[1], t[2]),
        );
        let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_wo).unwrap();
        let p: Vec<Point3<f64>> = pts.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect();
        let n: Vec<Vector3<f64>> = pts
            .iter()
            .map(|p| Vector3::new(p[0], p[1], p[2] + 0.01).normalize())
            .collect();
        let points = ObjectPoints::try_new(&p, normals.then_some(&n[..])).unwrap();
        (view, points)
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 512,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0xc011),
            failure_persistence: None,
            ..proptest::test_runner::Config::default()
        })]

        /// Culling never changes a result: the culled path gives exactly (bit for bit)
        /// the kernel's information and counts.
        #[test]
        fn culling_never_changes_a_result(
            t in proptest::array::uniform3(-3.0..3.0f64),
            phi in proptest::array::uniform3(-3.2..3.2f64),
            pts in proptest::collection::vec(proptest::array::uniform3(-0.3..0.3f64), 1..40),
            normals in proptest::bool::ANY,
        ) {
            let (view, points) = cull_scene(t, phi, &pts, normals);
            let pv = view.pinhole_view().unwrap();
            let noise = PixelNoise::try_new(0.9).unwrap();
            let culled = pinhole_information(pv, &points, noise);
            let unculled = pinhole_information_unculled(pv, &points, noise);
            proptest::prop_assert_eq!(culled, unculled);
        }
    }

    /// The random scenes of `culling_never_changes_a_result` really cull both ways
    /// (and the sphere test is not vacuous: some views are not culled).
    #[test]
    fn cull_scenes_cull_for_both_reasons() {
        let mut rng = StdRng::seed_from_u64(0xc011);
        let mut tally = [0usize; 3];
        for _ in 0..400 {
            let mut r3 = |a: f64| std::array::from_fn(|_| rng.random_range(-a..a));
            let (t, phi) = (r3(3.0), r3(3.2));
            let pts: Vec<[f64; 3]> = (0..20).map(|_| r3(0.3)).collect();
            let (view, points) = cull_scene(t, phi, &pts, true);
            let sphere = points.bounding_sphere().unwrap();
            match view.pinhole_view().unwrap().cull(sphere) {
                Some(Visibility::BehindNear) => tally[0] += 1,
                Some(Visibility::OutsideImage) => tally[1] += 1,
                _ => tally[2] += 1,
            }
        }
        assert!(tally.iter().all(|&c| c > 40), "{tally:?}");
    }

    /// Information is additive over disjoint point sets and independent of order.
    #[test]
    fn information_is_additive_and_order_free() {
        let mut rng = StdRng::seed_from_u64(3);
        let camera = Camera::pinhole(intrinsics(), 0.2).unwrap();
        let (t_wc, t_wo, points) = scene(&mut rng, 101, true);
        let view = ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap();
        let noise = PixelNoise::try_new(1.3).unwrap();
        let all = view_information(&view, &points, noise);
        let split = |range: std::ops::Range<usize>, rev: bool| {
            let mut idx: Vec<usize> = range.collect();
            if rev {
                idx.reverse();
            }
            let pts: Vec<Point3<f64>> = idx.iter().map(|&i| points.point(i).unwrap()).collect();
            let ns: Vec<Vector3<f64>> = idx.iter().map(|&i| points.normal(i).unwrap()).collect();
            ObjectPoints::try_new(&pts, Some(&ns)).unwrap()
        };
        let a = view_information(&view, &split(0..50, true), noise);
        let b = view_information(&view, &split(50..101, false), noise);
        assert_eq!(a.seen + b.seen, all.seen);
        assert_close(&(a.information + b.information), &all.information);
    }

    /// The points of `points` that `keep` keeps, with their normals (if any).
    fn subset(points: &ObjectPoints, keep: impl Fn(&Point3<f64>) -> bool) -> ObjectPoints {
        let idx: Vec<usize> = (0..points.len())
            .filter(|&i| keep(&points.point(i).unwrap()))
            .collect();
        let pts: Vec<Point3<f64>> = idx.iter().map(|&i| points.point(i).unwrap()).collect();
        let ns: Option<Vec<Vector3<f64>>> = points
            .normals()
            .map(|_| idx.iter().map(|&i| points.normal(i).unwrap()).collect());
        ObjectPoints::try_new(&pts, ns.as_deref()).unwrap()
    }

    /// A predicate that hides nothing gives the per-point path's numbers, on both the
    /// pinhole and the distortion path.
    #[test]
    fn occluded_path_hiding_nothing_matches_per_point() {
        let mut rng = StdRng::seed_from_u64(0x0cc1);
        let noise = PixelNoise::try_new(0.9).unwrap();
        for camera in cameras() {
            for trial in 0..30 {
                let (t_wc, t_wo, points) = scene(&mut rng, 37 + trial, trial % 2 == 0);
                let view = ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap();
                let reference = view_information_per_point(&view, &points, noise);
                let mut asked = 0;
                let got = view_information_occluded(&view, &points, noise, |i, p| {
                    // The index names the point asked about.
                    assert_eq!(points.point(i), Some(*p));
                    asked += 1;
                    false
                });
                assert_eq!(counts_of(&got), counts_of(&reference));
                assert_eq!(got.hidden, 0);
                // Asked only about points that passed every other test.
                assert_eq!(asked, reference.seen);
                assert_close(&got.information, &reference.information);
                // And the fused kernel's numbers bit for bit: the same kernel with a
                // hook that clears nothing.
                let fast = view_information(&view, &points, noise);
                assert_eq!(got.information, fast.information);
                assert_eq!(counts_of(&got), counts_of(&fast));
            }
        }
    }

    /// Hiding a known subset gives what the occlusion-free path gives on the points
    /// left, and the hidden ones are exactly those the full set would have seen.
    #[test]
    fn occluded_path_matches_removing_the_hidden_points() {
        let mut rng = StdRng::seed_from_u64(0x0cc2);
        let noise = PixelNoise::try_new(1.1).unwrap();
        let hide = |p: &Point3<f64>| p.x + 0.5 * p.y > 0.1;
        for camera in cameras() {
            for trial in 0..30 {
                let (t_wc, t_wo, points) = scene(&mut rng, 60 + trial, trial % 3 != 0);
                let view = ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap();
                let got = view_information_occluded(&view, &points, noise, |_, p| hide(p));
                let full = view_information(&view, &points, noise);
                let kept = view_information(&view, &subset(&points, |p| !hide(p)), noise);
                let seen_and_hidden = view_information(&view, &subset(&points, hide), noise).seen;
                assert_eq!(got.seen, kept.seen);
                assert_eq!(got.hidden, seen_and_hidden);
                assert_eq!(got.seen + got.hidden, full.seen);
                assert_eq!(got.behind_near, full.behind_near);
                assert_eq!(got.outside_image, full.outside_image);
                assert_eq!(got.outside_lens_domain, full.outside_lens_domain);
                assert_eq!(got.back_facing, full.back_facing);
                assert_eq!(
                    got.seen
                        + got.hidden
                        + got.behind_near
                        + got.outside_image
                        + got.outside_lens_domain
                        + got.back_facing,
                    points.len()
                );
                if kept.seen == 0 {
                    assert_eq!(got.information, Matrix6::zeros());
                } else {
                    assert_close(&got.information, &kept.information);
                }
            }
        }
    }

    /// A culled view asks the predicate nothing.
    #[test]
    fn occluded_path_culls_before_asking() {
        let camera = Camera::pinhole(intrinsics(), 0.2).unwrap();
        let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, -1.0); 5], None).unwrap();
        let view = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity()).unwrap();
        let noise = PixelNoise::try_new(1.0).unwrap();
        let info = view_information_occluded(&view, &points, noise, |_, _| panic!("asked"));
        assert_eq!((info.behind_near, info.seen, info.hidden), (5, 0, 0));
    }
}
