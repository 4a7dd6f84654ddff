//! Motion cost of moving the camera to a candidate viewpoint.
//!
//! The score of a view is `gain_nats − lambda · cost`; this module supplies
//! the `cost` half. A cost is a property of one candidate alone (it does not
//! depend on which other views are selected), which is what makes it
//! *modular* in the set-selection sense and keeps lazy greedy exact; see
//! `docs/derivations/view-selection.md`.
//!
//! Two kinds of cost model exist:
//! - [`WeightedMotionCost`]: `translation_weight · ‖t_v − t_current‖ +
//!   rotation_weight · angle(R_currentᵀ R_v)` (metres and radians), zero when
//!   there is no current view;
//! - any closure `Fn(&Se3, Option<&Se3>) -> f64` taking the candidate's
//!   `t_world_camera` and the current view's `t_world_camera`.

use pose_belief::Se3;

use crate::NbvError;

/// Translation weight of [`WeightedMotionCost::default`] (cost per metre travelled);
/// also the scene format's `cost.translation_weight` when absent.
pub const DEFAULT_TRANSLATION_WEIGHT: f64 = 1.0;

/// Rotation weight of [`WeightedMotionCost::default`] (cost per radian turned); also
/// the scene format's `cost.rotation_weight` when absent.
pub const DEFAULT_ROTATION_WEIGHT: f64 = 0.0;

/// Rejects a `lambda` (nats per unit cost) that is negative or not finite.
///
/// ```
/// assert!(nbv::cost::validate_lambda(0.5).is_ok());
/// assert!(nbv::cost::validate_lambda(-1.0).is_err());
/// assert!(nbv::cost::validate_lambda(f64::NAN).is_err());
/// ```
pub fn validate_lambda(lambda: f64) -> Result<(), NbvError> {
    if !lambda.is_finite() || lambda < 0.0 {
        return Err(NbvError::InvalidLambda { lambda });
    }
    Ok(())
}

/// A cost of moving the camera from the current view to a candidate view.
///
/// Implementations must be pure functions of their arguments (the ranking
/// calls them once per candidate, possibly from several threads).
///
/// ```
/// use nbv::cost::{CostModel, WeightedMotionCost};
/// use pose_belief::{Se3, Vector3, So3};
/// let current = Se3::identity();
/// let candidate = Se3::from_parts(So3::identity(), Vector3::new(0.3, 0.0, 0.4));
/// let cost = WeightedMotionCost::new(2.0, 1.0).unwrap();
/// approx::assert_relative_eq!(cost.cost(&candidate, Some(&current)), 1.0);
/// ```
pub trait CostModel: Send + Sync {
    /// The cost of moving to `t_world_camera` from `current` (`None` when
    /// the camera's current pose is unknown or irrelevant).
    fn cost(&self, t_world_camera: &Se3, current: Option<&Se3>) -> f64;
}

impl<F> CostModel for F
where
    F: Fn(&Se3, Option<&Se3>) -> f64 + Send + Sync,
{
    fn cost(&self, t_world_camera: &Se3, current: Option<&Se3>) -> f64 {
        self(t_world_camera, current)
    }
}

/// Weighted translation-plus-rotation motion cost.
///
/// $$
/// c(v) = w_t \Vert t_v - t_c \Vert + w_r \angle(R_c^\top R_v)
/// $$
///
/// with the rotation angle in radians in $[0, \pi]$; the cost is 0 when no
/// current view is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightedMotionCost {
    translation_weight: f64,
    rotation_weight: f64,
}

impl Default for WeightedMotionCost {
    /// [`DEFAULT_TRANSLATION_WEIGHT`] per metre and [`DEFAULT_ROTATION_WEIGHT`] per
    /// radian, the scene format's defaults, so a problem built in code costs views
    /// exactly as a scene file without a `cost` object does.
    fn default() -> Self {
        Self {
            translation_weight: DEFAULT_TRANSLATION_WEIGHT,
            rotation_weight: DEFAULT_ROTATION_WEIGHT,
        }
    }
}

impl WeightedMotionCost {
    /// A weighted cost; both weights must be finite and non-negative
    /// (cost per metre and cost per radian).
    ///
    /// ```
    /// use nbv::cost::WeightedMotionCost;
    /// let cost = WeightedMotionCost::new(1.0, 0.5).unwrap();
    /// approx::assert_relative_eq!(cost.rotation_weight(), 0.5);
    /// assert!(WeightedMotionCost::new(-1.0, 0.5).is_err());
    /// ```
    pub fn new(translation_weight: f64, rotation_weight: f64) -> Result<Self, NbvError> {
        for (field, value) in [
            ("translation_weight", translation_weight),
            ("rotation_weight", rotation_weight),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(NbvError::InvalidCostWeight { field, value });
            }
        }
        Ok(Self {
            translation_weight,
            rotation_weight,
        })
    }

    /// Cost per metre of camera translation.
    ///
    /// ```
    /// use nbv::cost::WeightedMotionCost;
    /// approx::assert_relative_eq!(WeightedMotionCost::default().translation_weight(), 1.0);
    /// ```
    pub fn translation_weight(&self) -> f64 {
        self.translation_weight
    }

    /// Cost per radian of camera rotation.
    ///
    /// ```
    /// use nbv::cost::WeightedMotionCost;
    /// approx::assert_relative_eq!(WeightedMotionCost::default().rotation_weight(), 0.0);
    /// ```
    pub fn rotation_weight(&self) -> f64 {
        self.rotation_weight
    }
}

impl CostModel for WeightedMotionCost {
    fn cost(&self, t_world_camera: &Se3, current: Option<&Se3>) -> f64 {
        let Some(current) = current else {
            return 0.0;
        };
        let distance_m = (t_world_camera.translation() - current.translation()).norm();
        // With no weight on rotation (the default) the angle, an atan2 and a quaternion
        // product (~230 instructions of a 6-point view's fixed cost), is not needed: for two
        // finite rotations it is finite and in [0, π], so 0 · angle is +0 and the cost is
        // the same bits without it. Non-finite rotations still take the full formula (NaN).
        let finite = |t: &Se3| t.rotation().quaternion_wxyz().iter().all(|q| q.is_finite());
        if self.rotation_weight == 0.0 && finite(t_world_camera) && finite(current) {
            return self.translation_weight * distance_m + 0.0;
        }
        let angle_rad = rotation_angle_rad(current, t_world_camera);
        self.translation_weight * distance_m + self.rotation_weight * angle_rad
    }
}

/// The angle in $[0, \pi]$ of $R_a^\top R_b$, in radians: [`pose_belief::So3::angle_to`]
/// of the two poses' rotations (`2·atan2(‖v‖, |w|)` of the relative unit quaternion,
/// accurate for small angles and folding the double cover).
///
/// ```
/// use nbv::cost::rotation_angle_rad;
/// use pose_belief::{Se3, So3, Vector3};
/// let a = Se3::identity();
/// let b = Se3::from_parts(So3::exp(&Vector3::new(0.0, 0.0, 0.25)), Vector3::zeros());
/// approx::assert_relative_eq!(rotation_angle_rad(&a, &b), 0.25, epsilon = 1e-14);
/// ```
pub fn rotation_angle_rad(a: &Se3, b: &Se3) -> f64 {
    a.rotation().angle_to(b.rotation())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use pose_belief::{So3, Vector3};

    #[test]
    fn absent_current_view_costs_nothing() {
        let cost = WeightedMotionCost::new(3.0, 7.0).unwrap();
        let v = Se3::from_parts(
            So3::exp(&Vector3::new(0.1, 0.2, 0.3)),
            Vector3::new(1.0, 2.0, 3.0),
        );
        assert_eq!(cost.cost(&v, None), 0.0);
    }

    #[test]
    fn weighted_cost_matches_hand_computation() {
        let cost = WeightedMotionCost::new(2.0, 0.5).unwrap();
        let axis = Vector3::new(1.0, 2.0, -2.0).normalize();
        let r_c = So3::exp(&Vector3::new(0.3, -0.1, 0.2));
        let current = Se3::from_parts(r_c, Vector3::new(0.0, 1.0, 0.0));
        // R_v = R_c · Exp(1.2 · axis), so the relative angle is exactly 1.2.
        let r_v = r_c.compose(&So3::exp(&(axis * 1.2)));
        let view = Se3::from_parts(r_v, Vector3::new(3.0, 5.0, 0.0));
        assert_relative_eq!(
            cost.cost(&view, Some(&current)),
            2.0 * 5.0 + 0.5 * 1.2,
            max_relative = 1e-13
        );
    }

    #[test]
    fn angle_is_folded_into_zero_pi() {
        let a = Se3::identity();
        // A rotation by 1.5π about z is a rotation by 0.5π the other way.
        let b = Se3::from_parts(
            So3::exp(&Vector3::new(0.0, 0.0, 1.5 * std::f64::consts::PI)),
            Vector3::zeros(),
        );
        assert_relative_eq!(
            rotation_angle_rad(&a, &b),
            0.5 * std::f64::consts::PI,
            max_relative = 1e-13
        );
        let tiny = Se3::from_parts(So3::exp(&Vector3::new(1e-9, 0.0, 0.0)), Vector3::zeros());
        assert_relative_eq!(rotation_angle_rad(&a, &tiny), 1e-9, max_relative = 1e-9);
    }

    /// A zero rotation weight skips the angle; the cost keeps the full formula's bits, and a
    /// non-finite rotation still gives NaN.
    #[test]
    fn zero_rotation_weight_skips_the_angle_with_the_same_bits() {
        let cost = WeightedMotionCost::new(1.7, 0.0).unwrap();
        let current = Se3::from_parts(
            So3::exp(&Vector3::new(0.3, -0.1, 0.2)),
            Vector3::new(0.0, 1.0, 0.0),
        );
        for k in 0..50 {
            let x = f64::from(k) * 0.37;
            let view = Se3::from_parts(
                So3::exp(&Vector3::new(x.sin(), x.cos(), 0.5 * x)),
                Vector3::new(x, -x * 0.5, 2.0 - x),
            );
            let full = 1.7 * (view.translation() - current.translation()).norm()
                + 0.0 * rotation_angle_rad(&current, &view);
            assert_eq!(cost.cost(&view, Some(&current)).to_bits(), full.to_bits());
        }
        assert_eq!(
            cost.cost(&current, Some(&current)).to_bits(),
            0f64.to_bits()
        );
    }

    #[test]
    fn closures_are_cost_models() {
        let by_height = |v: &Se3, _current: Option<&Se3>| v.translation().z.abs();
        let v = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, -4.0));
        assert_eq!(CostModel::cost(&by_height, &v, None), 4.0);
    }

    #[test]
    fn invalid_weights_are_rejected() {
        assert!(WeightedMotionCost::new(f64::NAN, 1.0).is_err());
        assert!(WeightedMotionCost::new(1.0, f64::INFINITY).is_err());
        assert!(WeightedMotionCost::new(1.0, -0.1).is_err());
        assert!(WeightedMotionCost::new(0.0, 0.0).is_ok());
    }
}
