//! Object symmetries and the information a view gives about the pose modulo them.
//!
//! A rigid object may look the same after a rotation about an axis (a can, a bowl: a
//! *continuous* symmetry) or after one of a few rigid motions (a box turned by 180°: a
//! *discrete* symmetry). [`ObjectSymmetries`] holds both, in the object frame, in the shape of
//! BOP's `models_info.json` (axis and offset; `T_object_object'` transforms) but in metres.
//!
//! **The quotient.** A continuous symmetry about the unit axis $a$ through the point $o$ moves
//! the pose along the tangent direction $s = [o \times a;\ a]$ ($\rho$ part first, right
//! perturbation $T = \bar T \operatorname{Exp}(\xi)$). The pose modulo the symmetry is
//! $y = P\xi$, where the rows of $P$ span the annihilator of $s$. A view cannot tell where on
//! the orbit its points came from, so it carries its own nuisance coordinate along $s$, and what
//! it says about $y$ is the *efficient information*
//!
//! $$
//! I_v = (P J_v^{-1} P^\top)^{-1} = J_{yy} - J_{y\alpha} J_{\alpha\alpha}^{+} J_{\alpha y},
//! $$
//!
//! the Schur complement of $J_v$ (written in coordinates $\eta = W\xi = [y; \alpha]$) with
//! respect to the symmetry coordinates $\alpha$, which is also defined when $J_v$ is singular.
//! Views add their $I_v$; the belief over $y$ has covariance $P \Sigma P^\top$, and a view is
//! worth
//!
//! $$
//! g_{\text{sym}}(v) = \tfrac12 \log\det\left(I + P\Sigma P^\top I_v\right),
//! $$
//!
//! which depends neither on the basis chosen for $P$ nor on the prior's variance along $s$.
//! Several axes through one point (a sphere) leave the three rotations about that point
//! unobservable, and $y$ is the displacement of the point alone. Discrete symmetries do not
//! change a local Gaussian's information (their orbit points are isolated); they matter to the
//! success metrics (MSSD, ADD-S) and to multi-hypothesis beliefs. Derivation:
//! `docs/derivations/symmetry.md`.
//!
//! [`SymmetryQuotient`] computes these in a padded $6 \times 6$ form so that the ordinary 6×6
//! gain code ([`crate::GaussianPrior6`]) evaluates them unchanged:
//! $\Sigma' = \operatorname{blockdiag}(P\Sigma P^\top, I)$ and
//! $J' = \operatorname{blockdiag}(I_v, 0)$ give
//! $\tfrac12\log\det(I + \Sigma' J') = g_{\text{sym}}(v)$ exactly.
//!
//! ```
//! use approx::assert_relative_eq;
//! use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
//! use fisher::{GaussianPrior6, Information6};
//! use nalgebra::{Matrix6, Vector3, Vector6};
//!
//! // A can whose axis is the object's z axis through (0, 0, 0.05).
//! let axis = ContinuousSymmetry::try_new(Vector3::z(), Vector3::new(0.0, 0.0, 0.05))?;
//! let symmetries = ObjectSymmetries::try_new(vec![axis], vec![])?;
//! let quotient = symmetries.quotient()?.ok_or("a continuous symmetry gives a quotient")?;
//! assert_eq!(quotient.dim(), 5);
//!
//! // A view that measures the rotation about the axis well, and x weakly.
//! let mut j = Matrix6::zeros();
//! j[(5, 5)] = 1e6;
//! j[(0, 0)] = 1e2;
//! let sigma = Matrix6::identity() * 1e-2;
//! let prior = GaussianPrior6::try_new(&quotient.covariance(&sigma))?;
//! let gain = prior.gain_nats(&Information6::try_new(&quotient.efficient_information(&j)?)?)?;
//! // Only x counts: ½ ln(1 + 1e-2 · 1e2).
//! assert_relative_eq!(gain, 0.5 * 2f64.ln(), max_relative = 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nalgebra::{Matrix3, Matrix6, SymmetricEigen, Unit, Vector3, Vector6};

/// $\ln(2\pi e)$, the per-coordinate constant of a Gaussian's differential entropy.
const LN_2_PI_E: f64 = 2.837_877_066_409_345_3;
use pose_belief::Se3;
use pose_belief::so3::hat;

/// The error of this module's constructors (re-exported for crates that see this module
/// through `nbv::symmetry`).
pub use crate::FisherError;

/// Axes whose unit directions differ by less than this (‖a₁ × a₂‖, and the distance between
/// the lines in metres) are the same axis; two axes whose lines pass within this distance of
/// one point meet there. A micrometre: BOP gives offsets in millimetres to a few decimals.
pub const SYMMETRY_AXIS_TOLERANCE: f64 = 1e-6;

/// An eigenvalue of the symmetry block of $J_v$ at or below this fraction of $J_v$'s largest
/// diagonal entry (in $\eta$ coordinates) is treated as zero in the Schur complement's
/// pseudo-inverse: about a thousand ulps, the rounding noise of a sum of outer products, so a
/// genuinely small but informative entry is kept.
pub const SCHUR_PIVOT_REL_TOL: f64 = 1e-13;

/// A rotational symmetry about an axis: the object looks the same after any rotation about the
/// line through `offset_object` along `axis_object` (object frame; BOP's
/// `symmetries_continuous` entry, in metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousSymmetry {
    axis_object: Unit<Vector3<f64>>,
    offset_object: Vector3<f64>,
}

impl ContinuousSymmetry {
    /// The symmetry about the axis through `offset_object` (metres) along `axis_object`
    /// (normalised here).
    ///
    /// Errors: [`FisherError::InvalidSymmetry`] naming `axis` (zero or not finite) or `offset`
    /// (not finite).
    ///
    /// ```
    /// use fisher::symmetry::ContinuousSymmetry;
    /// use nalgebra::Vector3;
    /// let s = ContinuousSymmetry::try_new(Vector3::new(0.0, 0.0, 2.0), Vector3::zeros())?;
    /// assert_eq!(s.axis_object().z, 1.0);
    /// let err = ContinuousSymmetry::try_new(Vector3::zeros(), Vector3::zeros()).unwrap_err();
    /// assert_eq!(err.to_string(), "symmetry axis: is zero (a rotation axis needs a direction)");
    /// # Ok::<(), fisher::FisherError>(())
    /// ```
    pub fn try_new(
        axis_object: Vector3<f64>,
        offset_object: Vector3<f64>,
    ) -> Result<Self, FisherError> {
        if let Some(v) = axis_object.iter().find(|v| !v.is_finite()) {
            return Err(invalid("axis", format!("has a non-finite entry ({v})")));
        }
        if let Some(v) = offset_object.iter().find(|v| !v.is_finite()) {
            return Err(invalid("offset", format!("has a non-finite entry ({v})")));
        }
        // Scale first so that tiny or huge (finite) axes normalise without under/overflow.
        let scale = axis_object.amax();
        if scale == 0.0 {
            return Err(invalid(
                "axis",
                "is zero (a rotation axis needs a direction)".to_owned(),
            ));
        }
        Ok(Self {
            axis_object: Unit::new_normalize(axis_object / scale),
            offset_object,
        })
    }

    /// The unit axis direction, object frame.
    ///
    /// ```
    /// # use fisher::symmetry::ContinuousSymmetry;
    /// # use nalgebra::Vector3;
    /// let s = ContinuousSymmetry::try_new(Vector3::new(3.0, 4.0, 0.0), Vector3::zeros())?;
    /// approx::assert_relative_eq!(s.axis_object().x, 0.6);
    /// # Ok::<(), fisher::FisherError>(())
    /// ```
    pub fn axis_object(&self) -> &Unit<Vector3<f64>> {
        &self.axis_object
    }

    /// A point on the axis, object frame, metres.
    ///
    /// ```
    /// # use fisher::symmetry::ContinuousSymmetry;
    /// # use nalgebra::Vector3;
    /// let s = ContinuousSymmetry::try_new(Vector3::z(), Vector3::new(0.01, 0.0, 0.0))?;
    /// assert_eq!(s.offset_object().x, 0.01);
    /// # Ok::<(), fisher::FisherError>(())
    /// ```
    pub fn offset_object(&self) -> &Vector3<f64> {
        &self.offset_object
    }

    /// The tangent direction the symmetry moves the pose along, $s = [o \times a;\ a]$
    /// (right perturbation: $T\operatorname{Exp}(\theta s)$ is $T$ followed by a rotation by
    /// $\theta$ about the axis, in the object frame).
    ///
    /// ```
    /// # use fisher::symmetry::ContinuousSymmetry;
    /// # use nalgebra::Vector3;
    /// use pose_belief::{Point3, Se3};
    /// let s = ContinuousSymmetry::try_new(Vector3::z(), Vector3::new(0.1, 0.0, 0.0))?;
    /// // A point on the axis does not move.
    /// let moved = Se3::exp(&(s.tangent() * 0.3)).transform_point(&Point3::new(0.1, 0.0, 0.7));
    /// approx::assert_relative_eq!(moved.coords, Vector3::new(0.1, 0.0, 0.7), epsilon = 1e-15);
    /// # Ok::<(), fisher::FisherError>(())
    /// ```
    pub fn tangent(&self) -> Vector6<f64> {
        let a = self.axis_object.into_inner();
        let rho = self.offset_object.cross(&a);
        Vector6::new(rho.x, rho.y, rho.z, a.x, a.y, a.z)
    }

    /// The rigid motion `T_object_object'` that turns the object by `angle_rad` about the
    /// axis.
    ///
    /// ```
    /// # use fisher::symmetry::ContinuousSymmetry;
    /// # use nalgebra::Vector3;
    /// use pose_belief::Point3;
    /// let s = ContinuousSymmetry::try_new(Vector3::z(), Vector3::new(0.1, 0.0, 0.0))?;
    /// let p = s.rotation_by(std::f64::consts::PI).transform_point(&Point3::origin());
    /// approx::assert_relative_eq!(p.coords, Vector3::new(0.2, 0.0, 0.0), epsilon = 1e-15);
    /// # Ok::<(), fisher::FisherError>(())
    /// ```
    pub fn rotation_by(&self, angle_rad: f64) -> Se3 {
        Se3::exp(&(self.tangent() * angle_rad))
    }
}

fn invalid(field: &'static str, reason: String) -> FisherError {
    FisherError::InvalidSymmetry {
        field,
        index: None,
        reason,
    }
}

/// The symmetries of an object: continuous (rotations about axes) and discrete
/// (`T_object_object'` rigid motions), object frame, metres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObjectSymmetries {
    continuous: Vec<ContinuousSymmetry>,
    discrete: Vec<Se3>,
}

impl ObjectSymmetries {
    /// Symmetries from their parts. A discrete symmetry is an [`Se3`], rigid by construction
    /// (readers check matrices from files, to 1e-6, before they get here).
    ///
    /// Errors: continuous axes that no bounded object can have together
    /// ([`FisherError::IncompatibleSymmetries`]: two axes that neither coincide nor meet in a
    /// point, e.g. parallel distinct axes, whose rotations compose to translations).
    ///
    /// ```
    /// use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// use nalgebra::Vector3;
    /// let z = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?;
    /// let shifted = ContinuousSymmetry::try_new(Vector3::z(), Vector3::new(0.1, 0.0, 0.0))?;
    /// assert!(ObjectSymmetries::try_new(vec![z, shifted], vec![]).is_err());
    /// assert!(ObjectSymmetries::try_new(vec![z], vec![]).is_ok());
    /// # Ok::<(), fisher::FisherError>(())
    /// ```
    pub fn try_new(
        continuous: Vec<ContinuousSymmetry>,
        discrete: Vec<Se3>,
    ) -> Result<Self, FisherError> {
        let out = Self {
            continuous,
            discrete,
        };
        out.quotient()?;
        Ok(out)
    }

    /// No symmetry.
    ///
    /// ```
    /// assert!(fisher::symmetry::ObjectSymmetries::none().is_empty());
    /// ```
    pub fn none() -> Self {
        Self::default()
    }

    /// Whether there is no symmetry at all.
    ///
    /// ```
    /// # use fisher::symmetry::ObjectSymmetries;
    /// # use pose_belief::Se3;
    /// let flip = Se3::exp(&pose_belief::Vector6::new(0.0, 0.0, 0.0, std::f64::consts::PI, 0.0, 0.0));
    /// assert!(!ObjectSymmetries::try_new(vec![], vec![flip])?.is_empty());
    /// # Ok::<(), fisher::FisherError>(())
    /// ```
    pub fn is_empty(&self) -> bool {
        self.continuous.is_empty() && self.discrete.is_empty()
    }

    /// The continuous symmetries, as given.
    ///
    /// ```
    /// # use fisher::symmetry::ObjectSymmetries;
    /// assert!(ObjectSymmetries::none().continuous().is_empty());
    /// ```
    pub fn continuous(&self) -> &[ContinuousSymmetry] {
        &self.continuous
    }

    /// The discrete symmetries `T_object_object'`, as given.
    ///
    /// ```
    /// # use fisher::symmetry::ObjectSymmetries;
    /// assert!(ObjectSymmetries::none().discrete().is_empty());
    /// ```
    pub fn discrete(&self) -> &[Se3] {
        &self.discrete
    }

    /// The quotient by the continuous symmetries, or `None` when there is none (then the
    /// ordinary gain applies, bit for bit).
    ///
    /// Errors: as [`ObjectSymmetries::try_new`].
    ///
    /// ```
    /// use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// use nalgebra::Vector3;
    /// let x = ContinuousSymmetry::try_new(Vector3::x(), Vector3::zeros())?;
    /// let y = ContinuousSymmetry::try_new(Vector3::y(), Vector3::zeros())?;
    /// // Two axes through one point: a sphere, only its centre's position is left.
    /// let sphere = ObjectSymmetries::try_new(vec![x, y], vec![])?.quotient()?.ok_or("quotient")?;
    /// assert_eq!(sphere.coordinate_names(), ["centre_x", "centre_y", "centre_z"]);
    /// assert!(ObjectSymmetries::none().quotient()?.is_none());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn quotient(&self) -> Result<Option<SymmetryQuotient>, FisherError> {
        let Some(first) = self.continuous.first() else {
            return Ok(None);
        };
        let a0 = first.axis_object.into_inner();
        let o0 = first.offset_object;
        // Do all axes coincide with the first?
        let same_line = |s: &ContinuousSymmetry| {
            let a = s.axis_object.into_inner();
            a.cross(&a0).norm() <= SYMMETRY_AXIS_TOLERANCE
                && (s.offset_object - o0).cross(&a0).norm() <= SYMMETRY_AXIS_TOLERANCE
        };
        if self.continuous.iter().all(same_line) {
            return Ok(Some(SymmetryQuotient::axis(a0, o0)));
        }
        // Otherwise they must all pass through one point: the least-squares point closest to
        // every line, sum_i (I - a_i a_iᵀ) (x - o_i) = 0.
        let mut normal = Matrix3::zeros();
        let mut rhs = Vector3::zeros();
        for s in &self.continuous {
            let a = s.axis_object.into_inner();
            let m = Matrix3::identity() - a * a.transpose();
            normal += m;
            rhs += m * s.offset_object;
        }
        let centre = normal
            .try_inverse()
            .map(|inv| inv * rhs)
            .filter(|c| c.iter().all(|v| v.is_finite()));
        let meets = |c: &Vector3<f64>| {
            self.continuous.iter().all(|s| {
                (c - s.offset_object).cross(s.axis_object.as_ref()).norm()
                    <= SYMMETRY_AXIS_TOLERANCE
            })
        };
        match centre {
            Some(c) if meets(&c) => Ok(Some(SymmetryQuotient::point(c))),
            _ => {
                // Blame the first axis that is not axis 0 (one exists: not all coincide).
                let index = self
                    .continuous
                    .iter()
                    .position(|s| !same_line(s))
                    .unwrap_or(0);
                Err(FisherError::IncompatibleSymmetries {
                    index,
                    reason: format!(
                        "its axis neither coincides with axis 0 nor meets the other axes in one \
                         point (within {SYMMETRY_AXIS_TOLERANCE:e} m); rotations about such axes \
                         compose to translations, which no bounded object is symmetric under"
                    ),
                })
            }
        }
    }

    /// Every symmetry transform `T_object_object'` the BOP toolkit compares poses under, in its
    /// order (`bop_toolkit_lib/misc.py`, `get_symmetry_transformations`): for each of the
    /// identity and the discrete symmetries $D_j$, and for each rotation $C_i$ of each continuous
    /// axis by $2\pi i / n$, $i = 0, \dots, n - 1$, $n = \lceil \pi / \text{max\_sym\_disc\_step} \rceil$,
    /// the product $C_i D_j$; without a continuous axis, the $D_j$ alone.
    ///
    /// `max_sym_disc_step` is BOP's parameter: the largest fraction of the object's diameter
    /// that the point farthest from the axis travels between consecutive rotations (its
    /// evaluation uses 0.01, i.e. 315 rotations, 1.14° apart; [`BOP_MAX_SYM_DISC_STEP`]).
    ///
    /// Errors: [`FisherError::InvalidSymmetry`] for a step that is not finite and positive.
    ///
    /// ```
    /// use fisher::symmetry::{BOP_MAX_SYM_DISC_STEP, ContinuousSymmetry, ObjectSymmetries};
    /// use nalgebra::Vector3;
    /// let can = ObjectSymmetries::try_new(vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?], vec![])?;
    /// assert_eq!(can.transforms(BOP_MAX_SYM_DISC_STEP)?.len(), 315);
    /// assert_eq!(ObjectSymmetries::none().transforms(BOP_MAX_SYM_DISC_STEP)?.len(), 1);
    /// # Ok::<(), fisher::FisherError>(())
    /// ```
    pub fn transforms(&self, max_sym_disc_step: f64) -> Result<Vec<Se3>, FisherError> {
        if !(max_sym_disc_step.is_finite() && max_sym_disc_step > 0.0) {
            return Err(invalid(
                "max_sym_disc_step",
                format!("must be finite and positive, got {max_sym_disc_step}"),
            ));
        }
        let mut discrete = vec![Se3::identity()];
        discrete.extend(self.discrete.iter().copied());
        if self.continuous.is_empty() {
            return Ok(discrete);
        }
        let count = (std::f64::consts::PI / max_sym_disc_step).ceil().max(1.0);
        if count > MAX_ORBIT_STEPS as f64 {
            return Err(invalid(
                "max_sym_disc_step",
                format!(
                    "{max_sym_disc_step} asks for {count} rotations per axis, more than {MAX_ORBIT_STEPS}"
                ),
            ));
        }
        let count = count as usize;
        let step = std::f64::consts::TAU / count as f64;
        let mut turns = Vec::with_capacity(count * self.continuous.len());
        for axis in &self.continuous {
            for i in 0..count {
                turns.push(axis.rotation_by(step * i as f64));
            }
        }
        let mut out = Vec::with_capacity(turns.len() * discrete.len());
        for d in &discrete {
            for turn in &turns {
                // BOP: R = R_cont · R_disc, t = R_cont · t_disc + t_cont.
                out.push(turn.compose(d));
            }
        }
        Ok(out)
    }
}

/// BOP's `max_sym_disc_step` in its evaluation scripts (`eval_calc_errors.py`): 315 rotations
/// per continuous axis.
pub const BOP_MAX_SYM_DISC_STEP: f64 = 0.01;

/// At most this many rotations per continuous axis (a step of π/100 000): a guard against a
/// step so small that the orbit would not fit in memory.
pub const MAX_ORBIT_STEPS: usize = 100_000;

/// What the quotient forgets, and how its coordinates are named.
#[derive(Debug, Clone, Copy, PartialEq)]
enum QuotientKind {
    /// One axis: y = (displacement of the axis point, 3; tilt about `tilt_axes`, 2).
    Axis { tilt_axes: [Vector3<f64>; 2] },
    /// Several axes through one point: y = displacement of the point.
    Point,
}

/// The pose modulo continuous symmetries: the coordinates $\eta = W\xi = [y; \alpha]$ with $y$
/// the quotient ($5$ coordinates for one axis, $3$ for a point) and $\alpha$ the motion along
/// the symmetry orbit, and the efficient information about $y$.
///
/// For one axis $a$ through $o$ with unit $b, c \perp a$:
/// $y = (\rho + \phi \times o,\ b^\top\phi,\ c^\top\phi)$, the first-order displacement of the
/// point $o$ (object axes) and the tilts of the axis; $\alpha = a^\top\phi$. For a point $o$:
/// $y = \rho + \phi \times o$, $\alpha = \phi$.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymmetryQuotient {
    /// Rows: $P$ (the first `dim` rows) then the symmetry coordinates.
    w: Matrix6<f64>,
    dim: usize,
    kind: QuotientKind,
}

impl SymmetryQuotient {
    fn axis(a: Vector3<f64>, o: Vector3<f64>) -> Self {
        // b: a unit vector perpendicular to a, from the basis axis least aligned with a.
        let least = a.iamin();
        let b = a.cross(&Vector3::ith(least, 1.0)).normalize();
        let c = a.cross(&b);
        let mut w = Matrix6::zeros();
        w.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        w.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-hat(&o)));
        w.fixed_view_mut::<1, 3>(3, 3).copy_from(&b.transpose());
        w.fixed_view_mut::<1, 3>(4, 3).copy_from(&c.transpose());
        w.fixed_view_mut::<1, 3>(5, 3).copy_from(&a.transpose());
        Self {
            w,
            dim: 5,
            kind: QuotientKind::Axis { tilt_axes: [b, c] },
        }
    }

    fn point(o: Vector3<f64>) -> Self {
        let mut w = Matrix6::identity();
        w.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-hat(&o)));
        Self {
            w,
            dim: 3,
            kind: QuotientKind::Point,
        }
    }

    /// The quotient's dimension $m$: 5 for one axis, 3 for axes through a point.
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::Vector3;
    /// let can = ObjectSymmetries::try_new(vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?], vec![])?;
    /// assert_eq!(can.quotient()?.ok_or("quotient")?.dim(), 5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Names of the quotient coordinates, in order: for an axis
    /// `["axis_point_x", "axis_point_y", "axis_point_z", "tilt_b", "tilt_c"]` (the
    /// displacement of the axis point in object axes, metres; rotations about
    /// [`SymmetryQuotient::tilt_axes`], radians), for a point `["centre_x", "centre_y", "centre_z"]`.
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::Vector3;
    /// let can = ObjectSymmetries::try_new(vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?], vec![])?;
    /// assert_eq!(can.quotient()?.ok_or("quotient")?.coordinate_names()[3], "tilt_b");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn coordinate_names(&self) -> &'static [&'static str] {
        match self.kind {
            QuotientKind::Axis { .. } => &[
                "axis_point_x",
                "axis_point_y",
                "axis_point_z",
                "tilt_b",
                "tilt_c",
            ],
            QuotientKind::Point => &["centre_x", "centre_y", "centre_z"],
        }
    }

    /// The unit axes $b$, $c$ (object frame) of the tilt coordinates, `None` for a point.
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::Vector3;
    /// let can = ObjectSymmetries::try_new(vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?], vec![])?;
    /// let [b, c] = can.quotient()?.ok_or("quotient")?.tilt_axes().ok_or("an axis")?;
    /// approx::assert_relative_eq!(b.cross(&c), Vector3::z(), epsilon = 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn tilt_axes(&self) -> Option<[Vector3<f64>; 2]> {
        match self.kind {
            QuotientKind::Axis { tilt_axes } => Some(tilt_axes),
            QuotientKind::Point => None,
        }
    }

    /// $W$: rows $0..m$ are $P$ (the quotient $y = P\xi$), the rest the symmetry coordinates
    /// $\alpha$, with $W s_k = e_{m+k}$ for the symmetry directions $s_k$.
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::{Vector3, Vector6};
    /// let axis = ContinuousSymmetry::try_new(Vector3::new(1.0, 1.0, 0.0), Vector3::new(0.0, 0.0, 0.2))?;
    /// let q = ObjectSymmetries::try_new(vec![axis], vec![])?.quotient()?.ok_or("quotient")?;
    /// let ws = q.coordinates_from_tangent() * axis.tangent();
    /// approx::assert_relative_eq!(ws, Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0), epsilon = 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn coordinates_from_tangent(&self) -> Matrix6<f64> {
        self.w
    }

    /// The padded prior $\Sigma' = \operatorname{blockdiag}(P\Sigma P^\top, I_{6-m})$: the
    /// belief over the quotient, with a unit placeholder for the forgotten coordinates (they
    /// carry no information, so their prior never enters a gain).
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::{Matrix6, Vector3};
    /// let axis = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?;
    /// let q = ObjectSymmetries::try_new(vec![axis], vec![])?.quotient()?.ok_or("quotient")?;
    /// let mut sigma = Matrix6::identity() * 1e-4;
    /// sigma[(5, 5)] = 1e3; // the can's angle is unknown
    /// let padded = q.covariance(&sigma);
    /// assert_eq!(padded[(5, 5)], 1.0);
    /// approx::assert_relative_eq!(padded[(4, 4)], 1e-4);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn covariance(&self, sigma: &Matrix6<f64>) -> Matrix6<f64> {
        let m = self.dim;
        let mut out = Matrix6::identity();
        // Σ_y = P Σ Pᵀ, formed from P's rows only (P s = 0 exactly in exact arithmetic, so a
        // huge variance along s enters only through P's rounding).
        for i in 0..m {
            let ps = self.w.row(i) * sigma;
            for j in 0..=i {
                let v = ps.dot(&self.w.row(j));
                out[(i, j)] = v;
                out[(j, i)] = v;
            }
        }
        out
    }

    /// The padded efficient information $\operatorname{blockdiag}(I_v, 0)$ with
    /// $I_v = J_{yy} - J_{y\alpha} J_{\alpha\alpha}^{+} J_{\alpha y}$, $J_\eta = W^{-\top} J W^{-1}$
    /// (equal to $(P J^{-1} P^\top)^{-1}$ when $J$ is invertible). Eigenvalues of
    /// $J_{\alpha\alpha}$ at or below [`SCHUR_PIVOT_REL_TOL`] of $J_\eta$'s largest diagonal
    /// entry are taken as zero (then $J_{y\alpha}$ vanishes with them, by positive
    /// semidefiniteness).
    ///
    /// Errors: [`FisherError::NonFinite`] for a non-finite `j`.
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::{Matrix6, Vector3};
    /// let axis = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?;
    /// let q = ObjectSymmetries::try_new(vec![axis], vec![])?.quotient()?.ok_or("quotient")?;
    /// // ρx and the spin φz measured together: knowing their sum says nothing about ρx alone.
    /// let h = nalgebra::Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    /// let info = q.efficient_information(&(h * h.transpose()))?;
    /// approx::assert_relative_eq!(info.norm(), 0.0, epsilon = 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn efficient_information(&self, j: &Matrix6<f64>) -> Result<Matrix6<f64>, FisherError> {
        if let Some((index, value)) = j.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(FisherError::NonFinite {
                matrix: "information",
                row: index % 6,
                col: index / 6,
                value: *value,
            });
        }
        let w_inv = self.tangent_from_coordinates();
        let j_eta = w_inv.transpose() * j * w_inv;
        let m = self.dim;
        let scale = j_eta.diagonal().amax();
        // The symmetry block, padded to 6×6 (zero outside rows/cols m..6), pseudo-inverted.
        let mut block = Matrix6::zeros();
        for r in m..6 {
            for c in m..6 {
                block[(r, c)] = 0.5 * (j_eta[(r, c)] + j_eta[(c, r)]);
            }
        }
        let eigen = SymmetricEigen::new(block);
        let mut pinv = Matrix6::zeros();
        for (k, &lambda) in eigen.eigenvalues.iter().enumerate() {
            if lambda > SCHUR_PIVOT_REL_TOL * scale && lambda > 0.0 {
                let v = eigen.eigenvectors.column(k);
                pinv += v * v.transpose() / lambda;
            }
        }
        let schur = j_eta - j_eta * pinv * j_eta;
        let mut out = Matrix6::zeros();
        for r in 0..m {
            for c in 0..=r {
                let v = 0.5 * (schur[(r, c)] + schur[(c, r)]);
                out[(r, c)] = v;
                out[(c, r)] = v;
            }
        }
        Ok(out)
    }

    /// $W^{-1}$, in closed form: its last $6 - m$ columns are the symmetry directions $s_k$.
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::{Matrix6, Vector3};
    /// let axis = ContinuousSymmetry::try_new(Vector3::new(0.0, 1.0, 1.0), Vector3::new(0.1, 0.0, 0.0))?;
    /// let q = ObjectSymmetries::try_new(vec![axis], vec![])?.quotient()?.ok_or("quotient")?;
    /// let product = q.coordinates_from_tangent() * q.tangent_from_coordinates();
    /// approx::assert_relative_eq!(product, Matrix6::identity(), epsilon = 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn tangent_from_coordinates(&self) -> Matrix6<f64> {
        // W = [[I, -[o]x], [0, Rᵀ]] with R orthonormal (columns b, c, a, or I for a point):
        // W⁻¹ = [[I, [o]x R], [0, R]].
        let minus_hat_o: Matrix3<f64> = self.w.fixed_view::<3, 3>(0, 3).into_owned();
        let r_t: Matrix3<f64> = self.w.fixed_view::<3, 3>(3, 3).into_owned();
        let r = r_t.transpose();
        let mut inv = Matrix6::zeros();
        inv.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        inv.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-minus_hat_o * r));
        inv.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        inv
    }

    /// The belief over the quotient carried back into the tangent:
    /// $W^{-1} \operatorname{blockdiag}(P\Sigma P^\top, 0)\, W^{-\top}$, the covariance of
    /// $\xi$ with the spread along the symmetry directions removed (the pose error after
    /// the symmetry has been used to bring it as close as it goes). A rule that reads
    /// standard deviations along tangent directions reads this: for a can about $z$
    /// through the origin its spin variance is 0 and its tilts are kept; for a sphere every
    /// rotation variance is 0.
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::{Matrix6, Vector3};
    /// let axis = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?;
    /// let q = ObjectSymmetries::try_new(vec![axis], vec![])?.quotient()?.ok_or("quotient")?;
    /// let mut sigma = Matrix6::identity() * 1e-4;
    /// sigma[(5, 5)] = 1e3; // the can's angle is unknown
    /// let c = q.tangent_covariance(&sigma);
    /// approx::assert_relative_eq!(c[(5, 5)], 0.0, epsilon = 1e-18);
    /// approx::assert_relative_eq!(c[(3, 3)], 1e-4, max_relative = 1e-12);
    /// approx::assert_relative_eq!(c[(0, 0)], 1e-4, max_relative = 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn tangent_covariance(&self, sigma: &Matrix6<f64>) -> Matrix6<f64> {
        let mut c = self.covariance(sigma);
        for i in self.dim..6 {
            for j in 0..6 {
                c[(i, j)] = 0.0;
                c[(j, i)] = 0.0;
            }
        }
        let inv = self.tangent_from_coordinates();
        let out = inv * c * inv.transpose();
        (out + out.transpose()) * 0.5
    }

    /// The differential entropy of a Gaussian $\mathcal N(\bar\xi, \Sigma)$ over the
    /// quotient's $m$ coordinates $y = P\xi$, nats:
    ///
    /// $$
    /// H(y) = \tfrac12 \ln\det(2\pi e\, P \Sigma P^\top)
    ///      = \tfrac m2 \ln(2\pi e) + \sum_{i<m} \ln \ell_{ii},
    /// $$
    ///
    /// $\ell_{ii}$ the Cholesky diagonal of $P\Sigma P^\top$ (the leading block of
    /// [`SymmetryQuotient::covariance`]). This is the entropy that ranking, selection and
    /// the loop report with a continuous symmetry: the quotient's gains reduce it, and the
    /// variance along the symmetry (which no view can reduce) does not enter it.
    ///
    /// # Errors
    /// [`FisherError::NotPositiveDefinite`] (`matrix: "P Sigma P^T"`) when $P\Sigma P^\top$
    /// is not positive definite, e.g. for a `sigma` that is not.
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::{Matrix6, Vector3};
    /// let axis = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?;
    /// let q = ObjectSymmetries::try_new(vec![axis], vec![])?.quotient()?.ok_or("quotient")?;
    /// let mut sigma = Matrix6::identity() * 1e-4;
    /// sigma[(5, 5)] = 1e3; // the spin: no part of the quotient's entropy
    /// let ln_2pi_e = (2.0 * std::f64::consts::PI * std::f64::consts::E).ln();
    /// let expected = 0.5 * 5.0 * (ln_2pi_e + 1e-4f64.ln());
    /// approx::assert_relative_eq!(q.entropy_nats(&sigma)?, expected, max_relative = 1e-14);
    /// assert!(q.entropy_nats(&Matrix6::zeros()).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn entropy_nats(&self, sigma: &Matrix6<f64>) -> Result<f64, FisherError> {
        let factor = crate::fixed6::llt6(&self.covariance(sigma), "P Sigma P^T")?;
        let log_diagonal: f64 = (0..self.dim).map(|i| factor[(i, i)].ln()).sum();
        Ok(0.5 * self.dim as f64 * LN_2_PI_E + log_diagonal)
    }

    /// The quotient's standard deviations from a padded covariance (the first $m$ square
    /// roots of its diagonal), e.g. a posterior computed from [`SymmetryQuotient::covariance`]
    /// and [`SymmetryQuotient::efficient_information`]; named by
    /// [`SymmetryQuotient::coordinate_names`].
    ///
    /// ```
    /// # use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # use nalgebra::{Matrix6, Vector3};
    /// let axis = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?;
    /// let q = ObjectSymmetries::try_new(vec![axis], vec![])?.quotient()?.ok_or("quotient")?;
    /// let std = q.std(&q.covariance(&(Matrix6::identity() * 4e-4)));
    /// assert_eq!(std.len(), 5);
    /// approx::assert_relative_eq!(std[0], 0.02, max_relative = 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn std(&self, padded: &Matrix6<f64>) -> Vec<f64> {
        (0..self.dim)
            .map(|i| padded[(i, i)].max(0.0).sqrt())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GaussianPrior6, Information6};

    fn can() -> SymmetryQuotient {
        let axis = ContinuousSymmetry::try_new(
            Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(0.02, 0.05, 0.1),
        )
        .unwrap();
        ObjectSymmetries::try_new(vec![axis], vec![])
            .unwrap()
            .quotient()
            .unwrap()
            .unwrap()
    }

    fn random_spd(seed: u64) -> Matrix6<f64> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let a = Matrix6::from_fn(|_, _| rng.random_range(-1.0..1.0));
        a * a.transpose() + Matrix6::identity() * 0.1
    }

    /// The quotient's entropy against ½ ln det(2πe P Σ Pᵀ) with the 5×5 block formed and
    /// its determinant taken directly (LU), on random priors; and adding variance along the
    /// symmetry's tangent changes nothing (P s = 0).
    #[test]
    fn quotient_entropy_equals_the_determinant_of_p_sigma_p_t() {
        let q = can();
        let w = q.coordinates_from_tangent();
        let p = w.fixed_rows::<5>(0).into_owned();
        let s = ContinuousSymmetry::try_new(
            Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(0.02, 0.05, 0.1),
        )
        .unwrap()
        .tangent();
        for seed in 0..20 {
            let sigma = random_spd(seed) * 1e-3;
            let block = p * sigma * p.transpose();
            let expected = 0.5 * (5.0 * LN_2_PI_E + block.determinant().ln());
            let got = q.entropy_nats(&sigma).unwrap();
            approx::assert_relative_eq!(got, expected, max_relative = 1e-12);
            let spun = sigma + s * s.transpose() * 10.0;
            approx::assert_relative_eq!(q.entropy_nats(&spun).unwrap(), got, max_relative = 1e-9);
        }
        assert!(
            (LN_2_PI_E - (2.0 * std::f64::consts::PI * std::f64::consts::E).ln()).abs() < 1e-15
        );
        let mut indefinite = Matrix6::identity();
        indefinite[(0, 0)] = -1.0;
        assert!(matches!(
            q.entropy_nats(&indefinite),
            Err(FisherError::NotPositiveDefinite {
                matrix: "P Sigma P^T",
                ..
            })
        ));
    }

    #[test]
    fn schur_equals_marginal_inverse_when_invertible() {
        let q = can();
        let j = random_spd(1) * 1e4;
        let info = q.efficient_information(&j).unwrap();
        let w = q.coordinates_from_tangent();
        let p = w.fixed_rows::<5>(0).into_owned();
        let marginal = p * j.try_inverse().unwrap() * p.transpose();
        let expected = marginal.try_inverse().unwrap();
        let got = info.fixed_view::<5, 5>(0, 0).into_owned();
        approx::assert_relative_eq!(got, expected, max_relative = 1e-9);
    }

    #[test]
    fn gain_ignores_prior_along_symmetry_and_basis_of_p() {
        let q = can();
        let s = ContinuousSymmetry::try_new(
            Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(0.02, 0.05, 0.1),
        )
        .unwrap()
        .tangent();
        let sigma = random_spd(2) * 1e-3;
        let j = random_spd(3) * 1e5;
        let gain = |sigma: &Matrix6<f64>| {
            let prior = GaussianPrior6::try_new(&q.covariance(sigma)).unwrap();
            prior
                .gain_nats(&Information6::try_new(&q.efficient_information(&j).unwrap()).unwrap())
                .unwrap()
        };
        let g0 = gain(&sigma);
        let g1 = gain(&(sigma + s * s.transpose() * 1e3));
        approx::assert_relative_eq!(g0, g1, max_relative = 1e-9);
        // Another basis of the annihilator: y' = A y.
        let a = random_spd(4).fixed_view::<5, 5>(0, 0).into_owned();
        let p = q.coordinates_from_tangent().fixed_rows::<5>(0).into_owned();
        let sigma_y = a * p * sigma * p.transpose() * a.transpose();
        let info_y = q
            .efficient_information(&j)
            .unwrap()
            .fixed_view::<5, 5>(0, 0)
            .into_owned();
        let a_inv = a.try_inverse().unwrap();
        let info_y2 = a_inv.transpose() * info_y * a_inv;
        let m = nalgebra::Matrix5::identity() + sigma_y * info_y2;
        let g2 = 0.5 * m.determinant().ln();
        approx::assert_relative_eq!(g0, g2, max_relative = 1e-9);
    }

    #[test]
    fn singular_information_along_the_orbit_is_handled() {
        let q = can();
        // Information that is exactly blind to s: J = H^T H with H s = 0.
        let w_inv = q.tangent_from_coordinates();
        let mut h = nalgebra::Matrix2x6::<f64>::zeros();
        h[(0, 0)] = 1.0;
        h[(1, 3)] = 1.0;
        let h = h * q.coordinates_from_tangent();
        let j = h.transpose() * h;
        assert!((j * w_inv.column(5)).norm() < 1e-12);
        let info = q.efficient_information(&j).unwrap();
        approx::assert_relative_eq!(info[(0, 0)], 1.0, epsilon = 1e-12);
        approx::assert_relative_eq!(info[(3, 3)], 1.0, epsilon = 1e-12);
        assert!(info.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn incompatible_axes_name_the_axis_that_does_not_fit() {
        let z = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros()).unwrap();
        let shifted =
            ContinuousSymmetry::try_new(Vector3::z(), Vector3::new(0.1, 0.0, 0.0)).unwrap();
        let skew = ContinuousSymmetry::try_new(Vector3::x(), Vector3::new(0.0, 0.1, 0.0)).unwrap();
        for others in [vec![z, shifted], vec![z, z, skew]] {
            let want = others.len() - 1;
            match ObjectSymmetries::try_new(others, vec![]) {
                Err(FisherError::IncompatibleSymmetries { index, .. }) => assert_eq!(index, want),
                other => panic!("{other:?}"),
            }
        }
        // Three axes through (0, 0, 0.1): a sphere about that point.
        let x = ContinuousSymmetry::try_new(Vector3::x(), Vector3::new(0.0, 0.0, 0.1)).unwrap();
        let y = ContinuousSymmetry::try_new(Vector3::y(), Vector3::new(0.0, 0.0, 0.1)).unwrap();
        let z1 = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros()).unwrap();
        let q = ObjectSymmetries::try_new(vec![x, y, z1], vec![])
            .unwrap()
            .quotient()
            .unwrap()
            .unwrap();
        assert_eq!(q.dim(), 3);
        let w_inv = q.tangent_from_coordinates();
        // The symmetry columns are rotations about (0, 0, 0.1).
        approx::assert_relative_eq!(w_inv[(1, 3)], 0.1, epsilon = 1e-15);
    }

    #[test]
    fn transforms_follow_bop_order() {
        let axis = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros()).unwrap();
        let flip = Se3::exp(&Vector6::new(0.0, 0.0, 0.0, std::f64::consts::PI, 0.0, 0.0));
        let syms = ObjectSymmetries::try_new(vec![axis], vec![flip]).unwrap();
        // π / 2 → n = 2 rotations (0 and π) per axis, for each of identity and flip.
        let all = syms.transforms(std::f64::consts::FRAC_PI_2).unwrap();
        assert_eq!(all.len(), 4);
        // The half turn after the flip: (1, 0, 1) → (1, 0, -1) → (-1, 0, -1).
        let p = all[3].transform_point(&nalgebra::Point3::new(1.0, 0.0, 1.0));
        approx::assert_relative_eq!(p.coords, Vector3::new(-1.0, 0.0, -1.0), epsilon = 1e-12);
        assert!(syms.transforms(0.0).is_err());
    }
}
