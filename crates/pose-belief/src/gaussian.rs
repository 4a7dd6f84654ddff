//! Gaussian beliefs over SE(3) in the right-perturbation tangent of the mean.

use nalgebra::{DMatrix, Matrix3, Matrix6, SymmetricEigen, Vector3, Vector6};

use crate::linalg::{
    inverse_from_cholesky, sandwich, solve_lower, symmetrize, symmetrize_checked, try_spd_cholesky6,
};
use crate::{PoseError, Se3};

/// Gram–Schmidt drops a direction (as linearly dependent) when its component
/// orthogonal to the previous ones is below this fraction of its length.
const DIRECTION_RANK_TOLERANCE: f64 = 1e-9;

/// `ln(2πe)`, the per-dimension constant of Gaussian entropy.
const LN_2_PI_E: f64 = 2.837_877_066_409_345_5;

/// A Gaussian belief over a pose: $T = \mu \cdot \mathrm{Exp}(\xi)$,
/// $\xi \sim \mathcal{N}(0, \Sigma)$ with $\xi = [\rho; \phi]$, so the covariance
/// lives in the object's own (body) frame.
///
/// The covariance is validated (finite, symmetric within
/// [`crate::SYMMETRY_RELATIVE_TOLERANCE`], and positive definite by
/// [`crate::try_spd_cholesky6`]: positive variances and a correlation matrix whose Cholesky
/// pivots exceed [`crate::PD_PIVOT_RELATIVE_TOLERANCE`], a test free of units), stored
/// symmetrised, and its Cholesky factor is cached.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{Matrix6, PoseGaussian, Se3};
/// let g = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4).unwrap();
/// assert_relative_eq!(g.std_per_axis()[0], 1e-2, epsilon = 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(
    try_from = "crate::serde_types::PoseGaussianJson",
    into = "crate::serde_types::PoseGaussianJson"
)]
pub struct PoseGaussian {
    mean: Se3,
    covariance: Matrix6<f64>,
    cholesky_lower: Matrix6<f64>,
}

impl PoseGaussian {
    /// Validates and builds a belief. The covariance is accepted when it is finite,
    /// symmetric within [`crate::SYMMETRY_RELATIVE_TOLERANCE`], its variances are positive and
    /// its correlation matrix is positive definite to [`crate::PD_PIVOT_RELATIVE_TOLERANCE`]
    /// ([`crate::try_spd_cholesky6`]); so the verdict does not depend on units.
    ///
    /// # Errors
    /// [`PoseError::NonFinite`]; [`PoseError::NotSymmetric`] naming the entry;
    /// [`PoseError::InvalidVariance`] naming the diagonal entry and its axis;
    /// [`PoseError::NotPositiveDefinite`] naming the failing Cholesky pivot and its axis.
    ///
    /// ```
    /// use pose_belief::{Matrix6, PoseError, PoseGaussian, Se3, Vector6};
    /// // Translation std 1 µm, rotation std 1 rad: variances 12 decades apart are fine.
    /// let cov = Matrix6::from_diagonal(&Vector6::new(1e-12, 1e-12, 1e-12, 1.0, 1.0, 1.0));
    /// assert!(PoseGaussian::try_new(Se3::identity(), cov).is_ok());
    /// // ρy and φy perfectly correlated: pivot 4 fails.
    /// let mut singular = cov;
    /// singular[(4, 1)] = 1e-6;
    /// singular[(1, 4)] = 1e-6;
    /// let err = PoseGaussian::try_new(Se3::identity(), singular).unwrap_err();
    /// assert!(matches!(err, PoseError::NotPositiveDefinite { pivot: 4, axis: "phi_y", .. }));
    /// // A negative variance is named.
    /// let mut negative = cov;
    /// negative[(4, 4)] = -1.0;
    /// let err = PoseGaussian::try_new(Se3::identity(), negative).unwrap_err();
    /// assert!(matches!(err, PoseError::InvalidVariance { index: 4, axis: "phi_y", .. }));
    /// ```
    pub fn try_new(mean: Se3, covariance: Matrix6<f64>) -> Result<Self, PoseError> {
        let m = mean.to_homogeneous();
        if !m.iter().all(|v| v.is_finite()) {
            return Err(PoseError::NonFinite { what: "mean pose" });
        }
        let covariance = symmetrize_checked(&covariance, "covariance")?;
        Self::from_symmetric(mean, covariance, "covariance")
    }

    fn from_symmetric(
        mean: Se3,
        covariance: Matrix6<f64>,
        what: &'static str,
    ) -> Result<Self, PoseError> {
        let cholesky_lower = try_spd_cholesky6(&covariance, what)?;
        Ok(Self {
            mean,
            covariance,
            cholesky_lower,
        })
    }

    /// Builds a belief from its information matrix `Σ⁻¹` (finite, symmetric,
    /// positive definite by the same test as [`PoseGaussian::try_new`]), inverting through the
    /// Cholesky factor.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let g = PoseGaussian::try_from_information(Se3::identity(), Matrix6::identity() * 4.0).unwrap();
    /// assert_relative_eq!(g.covariance()[(1, 1)], 0.25, epsilon = 1e-15);
    /// ```
    pub fn try_from_information(mean: Se3, information: Matrix6<f64>) -> Result<Self, PoseError> {
        let information = symmetrize_checked(&information, "information")?;
        let l = try_spd_cholesky6(&information, "information")?;
        Self::try_new(mean, inverse_from_cholesky(&l))
    }

    /// The mean pose.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// let mean = Se3::from_translation(Vector3::new(0.0, 0.0, 1.0));
    /// let g = PoseGaussian::try_new(mean, Matrix6::identity()).unwrap();
    /// assert_relative_eq!(g.mean().translation().z, 1.0);
    /// ```
    #[inline]
    pub fn mean(&self) -> &Se3 {
        &self.mean
    }

    /// The covariance `Σ` of `ξ = [ρ; φ]` (m², m·rad, rad²), symmetric.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let g = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 2.0).unwrap();
    /// assert_relative_eq!(g.covariance()[(5, 5)], 2.0);
    /// ```
    #[inline]
    pub fn covariance(&self) -> &Matrix6<f64> {
        &self.covariance
    }

    /// The lower Cholesky factor `L` with `Σ = L Lᵀ`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let g = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 4.0).unwrap();
    /// assert_relative_eq!(g.cholesky_lower()[(2, 2)], 2.0);
    /// ```
    #[inline]
    pub fn cholesky_lower(&self) -> &Matrix6<f64> {
        &self.cholesky_lower
    }

    /// The information matrix `Σ⁻¹`, computed from the Cholesky factor.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let g = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 4.0).unwrap();
    /// assert_relative_eq!(g.information().as_slice(), (Matrix6::identity() * 0.25).as_slice(), epsilon = 1e-15);
    /// ```
    pub fn information(&self) -> Matrix6<f64> {
        inverse_from_cholesky(&self.cholesky_lower)
    }

    /// Draws a pose `mean · Exp(L z)`, `z ~ N(0, I)` (so `ξ ~ N(0, Σ)`).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// use rand::SeedableRng;
    /// let g = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-2).unwrap();
    /// let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
    /// let n = 4000;
    /// let mean_sq: f64 = (0..n).map(|_| g.sample(&mut rng).log()[0].powi(2)).sum::<f64>() / n as f64;
    /// // Standard error of a variance estimate: σ² √(2/n) ≈ 2.2e-4.
    /// assert_relative_eq!(mean_sq, 1e-2, epsilon = 1e-3);
    /// ```
    pub fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> Se3 {
        let xi = crate::sampling::tangent_sample(&self.cholesky_lower, rng);
        self.mean.compose(&Se3::exp(&xi))
    }

    /// The tangent offset `ξ = Log(mean⁻¹ · T)` of a pose from the mean.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
    /// let g = PoseGaussian::try_new(Se3::exp(&Vector6::new(1.0, 0.0, 0.0, 0.0, 0.3, 0.0)), Matrix6::identity()).unwrap();
    /// let xi = Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.2);
    /// assert_relative_eq!((g.tangent_of(&g.mean().compose(&Se3::exp(&xi)))).as_slice(), xi.as_slice(), epsilon = 1e-14);
    /// ```
    pub fn tangent_of(&self, t: &Se3) -> Vector6<f64> {
        self.mean.inverse().compose(t).log()
    }

    /// Squared Mahalanobis distance $\xi^\top \Sigma^{-1} \xi$ with
    /// $\xi = \mathrm{Log}(\mu^{-1} T)$ (one triangular solve, no inverse).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
    /// let g = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 0.04).unwrap();
    /// let t = Se3::exp(&Vector6::new(0.2, 0.0, 0.0, 0.0, 0.0, 0.0));
    /// assert_relative_eq!(g.mahalanobis_squared(&t), 1.0, epsilon = 1e-14);
    /// ```
    pub fn mahalanobis_squared(&self, t: &Se3) -> f64 {
        solve_lower(&self.cholesky_lower, &self.tangent_of(t)).norm_squared()
    }

    /// Mahalanobis distance `sqrt(ξᵀ Σ⁻¹ ξ)`, `ξ = Log(mean⁻¹ · T)`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
    /// let g = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 0.04).unwrap();
    /// let t = Se3::exp(&Vector6::new(0.0, 0.0, 0.0, 0.0, 0.6, 0.0));
    /// assert_relative_eq!(g.mahalanobis_distance(&t), 3.0, epsilon = 1e-14);
    /// ```
    pub fn mahalanobis_distance(&self, t: &Se3) -> f64 {
        self.mahalanobis_squared(t).sqrt()
    }

    /// Differential entropy of $\xi$ in nats,
    /// $\frac{1}{2} \ln((2 \pi e)^6 \det \Sigma)$, from the Cholesky diagonal.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let g = PoseGaussian::try_new(Se3::identity(), Matrix6::identity()).unwrap();
    /// let expected = 3.0 * (2.0 * std::f64::consts::PI * std::f64::consts::E).ln();
    /// assert_relative_eq!(g.entropy_nats(), expected, epsilon = 1e-14);
    /// ```
    pub fn entropy_nats(&self) -> f64 {
        3.0 * LN_2_PI_E
            + (0..6)
                .map(|i| self.cholesky_lower[(i, i)].ln())
                .sum::<f64>()
    }

    /// Standard deviation of each tangent axis, `sqrt(diag Σ)`
    /// (metres for `ρ`, radians for `φ`).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
    /// let cov = Matrix6::from_diagonal(&Vector6::new(1.0, 4.0, 9.0, 0.01, 0.04, 0.09));
    /// let g = PoseGaussian::try_new(Se3::identity(), cov).unwrap();
    /// assert_relative_eq!(g.std_per_axis().as_slice(), (Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3)).as_slice(), epsilon = 1e-15);
    /// ```
    pub fn std_per_axis(&self) -> Vector6<f64> {
        self.covariance.diagonal().map(f64::sqrt)
    }

    /// Standard deviation of `dᵀξ/‖d‖`, the tangent component along a
    /// direction: `sqrt(dᵀ Σ d / dᵀ d)`. Zero or non-finite directions are
    /// errors.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
    /// let cov = Matrix6::from_diagonal(&Vector6::new(1.0, 4.0, 1.0, 1.0, 1.0, 1.0));
    /// let g = PoseGaussian::try_new(Se3::identity(), cov).unwrap();
    /// let d = Vector6::new(1.0, 1.0, 0.0, 0.0, 0.0, 0.0);
    /// assert_relative_eq!(g.std_along(&d).unwrap(), (2.5f64).sqrt(), epsilon = 1e-15);
    /// ```
    pub fn std_along(&self, direction: &Vector6<f64>) -> Result<f64, PoseError> {
        let n2 = direction.norm_squared();
        if !n2.is_finite() || n2 == 0.0 {
            return Err(PoseError::InvalidDirections {
                reason: format!("direction {direction:?} is zero or not finite"),
            });
        }
        Ok((direction.dot(&(self.covariance * direction)) / n2).sqrt())
    }

    /// The largest of [`PoseGaussian::std_along`] over a set of directions.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
    /// let cov = Matrix6::from_diagonal(&Vector6::new(1.0, 4.0, 9.0, 1.0, 1.0, 1.0));
    /// let g = PoseGaussian::try_new(Se3::identity(), cov).unwrap();
    /// let dirs = [Vector6::x(), Vector6::y()];
    /// assert_relative_eq!(g.max_std_over_directions(&dirs).unwrap(), 2.0, epsilon = 1e-15);
    /// ```
    pub fn max_std_over_directions(&self, directions: &[Vector6<f64>]) -> Result<f64, PoseError> {
        if directions.is_empty() {
            return Err(PoseError::InvalidDirections {
                reason: "empty set of directions".to_string(),
            });
        }
        let mut best = 0.0_f64;
        for d in directions {
            best = best.max(self.std_along(d)?);
        }
        Ok(best)
    }

    /// Principal standard deviations of the subspace spanned by `directions`:
    /// the square roots of the eigenvalues of `Wᵀ Σ W`, where `W`'s columns
    /// are an orthonormal basis of the span (Gram–Schmidt of the input, so
    /// only the span matters), sorted largest first. The first entry is the
    /// largest standard deviation over all unit directions in the subspace.
    /// Empty, non-finite or linearly dependent inputs are errors.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
    /// let cov = Matrix6::from_diagonal(&Vector6::new(1.0, 4.0, 9.0, 1.0, 1.0, 1.0));
    /// let g = PoseGaussian::try_new(Se3::identity(), cov).unwrap();
    /// // The span of x and x + y is the xy plane: principal stds 2 and 1.
    /// let stds = g.subspace_std(&[Vector6::x(), Vector6::x() + Vector6::y()]).unwrap();
    /// assert_relative_eq!(stds[0], 2.0, epsilon = 1e-12);
    /// assert_relative_eq!(stds[1], 1.0, epsilon = 1e-12);
    /// ```
    pub fn subspace_std(&self, directions: &[Vector6<f64>]) -> Result<Vec<f64>, PoseError> {
        if directions.is_empty() || directions.len() > 6 {
            return Err(PoseError::InvalidDirections {
                reason: format!("need 1 to 6 directions, got {}", directions.len()),
            });
        }
        let mut basis: Vec<Vector6<f64>> = Vec::with_capacity(directions.len());
        for (i, d) in directions.iter().enumerate() {
            let norm = d.norm();
            if !norm.is_finite() || norm == 0.0 {
                return Err(PoseError::InvalidDirections {
                    reason: format!("direction {i} is zero or not finite"),
                });
            }
            let mut v = *d;
            for b in &basis {
                v -= b * b.dot(&v);
            }
            let rest = v.norm();
            if rest <= DIRECTION_RANK_TOLERANCE * norm {
                return Err(PoseError::InvalidDirections {
                    reason: format!("direction {i} is linearly dependent on the previous ones"),
                });
            }
            basis.push(v / rest);
        }
        let k = basis.len();
        let w = DMatrix::from_fn(6, k, |r, c| basis[c][r]);
        let cov = DMatrix::from_fn(6, 6, |r, c| self.covariance[(r, c)]);
        let m = w.transpose() * cov * &w;
        let m = (&m + m.transpose()) * 0.5;
        let eig = SymmetricEigen::new(m);
        let mut stds: Vec<f64> = eig.eigenvalues.iter().map(|e| e.max(0.0).sqrt()).collect();
        stds.sort_by(|a, b| b.total_cmp(a));
        Ok(stds)
    }

    /// Principal standard deviations (metres) of the translation part `ρ`,
    /// the square roots of the eigenvalues of `Σ_ρρ`, largest first.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3, Vector6};
    /// let cov = Matrix6::from_diagonal(&Vector6::new(1.0, 9.0, 4.0, 1.0, 1.0, 1.0));
    /// let g = PoseGaussian::try_new(Se3::identity(), cov).unwrap();
    /// assert_relative_eq!(g.translation_principal_std().as_slice(), (Vector3::new(3.0, 2.0, 1.0)).as_slice(), epsilon = 1e-12);
    /// ```
    pub fn translation_principal_std(&self) -> Vector3<f64> {
        principal_std3(&self.covariance.fixed_view::<3, 3>(0, 0).into_owned())
    }

    /// Principal standard deviations (radians) of the rotation part `φ`,
    /// the square roots of the eigenvalues of `Σ_φφ`, largest first.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3, Vector6};
    /// let cov = Matrix6::from_diagonal(&Vector6::new(1.0, 1.0, 1.0, 0.01, 0.04, 0.09));
    /// let g = PoseGaussian::try_new(Se3::identity(), cov).unwrap();
    /// assert_relative_eq!(g.rotation_principal_std().as_slice(), (Vector3::new(0.3, 0.2, 0.1)).as_slice(), epsilon = 1e-12);
    /// ```
    pub fn rotation_principal_std(&self) -> Vector3<f64> {
        principal_std3(&self.covariance.fixed_view::<3, 3>(3, 3).into_owned())
    }

    /// Fuses two independent estimates of the same pose (first order).
    ///
    /// The second estimate is expressed in the first's tangent: with
    /// `δ = Log(μ₁⁻¹ μ₂)`, `μ₂ Exp(ξ₂) ≈ μ₁ Exp(δ + J_r⁻¹(δ) ξ₂)`, so it is
    /// `N(δ, J_r⁻¹(δ) Σ₂ J_r⁻ᵀ(δ))` there. The two are combined with
    /// information weights (Kalman gain `K = Σ₁ (Σ₁ + Σ₂')⁻¹`, Joseph form for
    /// the covariance), giving offset `m = K δ`; the fused mean is
    /// `μ₁ Exp(m)` and the covariance is moved to that mean with
    /// `J_r(m)`. Exact when the means coincide; otherwise a single
    /// Gauss–Newton step whose error grows with `‖δ‖²`. Calling
    /// `b.fuse(&a)` gives the same result to first order in `δ`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let a = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 2.0).unwrap();
    /// let b = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 2.0).unwrap();
    /// let f = a.fuse(&b).unwrap();
    /// assert_relative_eq!(f.covariance().as_slice(), (Matrix6::identity()).as_slice(), epsilon = 1e-14);
    /// ```
    pub fn fuse(&self, other: &Self) -> Result<Self, PoseError> {
        let delta = self.tangent_of(&other.mean);
        let jr_inv = Se3::right_jacobian_inverse(&delta);
        let sigma1 = &self.covariance;
        let sigma2 = sandwich(&jr_inv, &other.covariance);
        let s = symmetrize(&(sigma1 + sigma2));
        let ls = try_spd_cholesky6(&s, "sum of the two covariances")?;
        // K = Σ₁ S⁻¹ = (S⁻¹ Σ₁)ᵀ.
        let s_inv = inverse_from_cholesky(&ls);
        let gain = sigma1 * s_inv;
        let offset = gain * delta;
        let i_minus_k = Matrix6::identity() - gain;
        let cov = sandwich(&i_minus_k, sigma1) + sandwich(&gain, &sigma2);
        let jr = Se3::right_jacobian(&offset);
        let mean = self.mean.compose(&Se3::exp(&offset));
        Self::from_symmetric(mean, sandwich(&jr, &cov), "fused covariance")
    }

    /// The belief of the inverse pose $T^{-1}$: mean $\mu^{-1}$ and, under right
    /// perturbation, $\mathrm{Ad}(\mu) \Sigma \mathrm{Ad}(\mu)^\top$, because
    /// $(\mu \mathrm{Exp}(\xi))^{-1} = \mu^{-1} \mathrm{Exp}(-\mathrm{Ad}(\mu) \xi)$. See
    /// `docs/derivations/covariance-conversions.md`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
    /// let mean = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3));
    /// let g = PoseGaussian::try_new(mean, Matrix6::identity() * 1e-3).unwrap();
    /// let inv = g.inverse().unwrap();
    /// let ad = mean.adjoint();
    /// assert_relative_eq!(inv.covariance().as_slice(), (ad * Matrix6::identity() * 1e-3 * ad.transpose()).as_slice(), epsilon = 1e-15);
    /// ```
    pub fn inverse(&self) -> Result<Self, PoseError> {
        let cov = sandwich(&self.mean.adjoint(), &self.covariance);
        Self::from_symmetric(self.mean.inverse(), cov, "inverse-pose covariance")
    }

    /// Re-expresses the belief in another reference frame:
    /// `T_other_object = T_other_world · T_world_object`. Under right
    /// perturbation the covariance is unchanged (it lives in the object's own
    /// frame); only the mean moves.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// let g = PoseGaussian::try_new(Se3::identity(), Matrix6::identity()).unwrap();
    /// let t_other_world = Se3::from_translation(Vector3::new(0.0, 1.0, 0.0));
    /// let h = g.in_frame(&t_other_world);
    /// assert_relative_eq!(h.mean().translation().y, 1.0);
    /// assert_relative_eq!(h.covariance().as_slice(), g.covariance().as_slice());
    /// ```
    pub fn in_frame(&self, t_other_world: &Se3) -> Self {
        Self {
            mean: t_other_world.compose(&self.mean),
            ..*self
        }
    }
}

fn principal_std3(m: &Matrix3<f64>) -> Vector3<f64> {
    let eig = SymmetricEigen::new((m + m.transpose()) * 0.5).eigenvalues;
    let mut v = [eig[0], eig[1], eig[2]];
    v.sort_by(|a, b| b.total_cmp(a));
    Vector3::new(v[0], v[1], v[2]).map(|e| e.max(0.0).sqrt())
}
