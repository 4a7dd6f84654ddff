//! Candidate viewpoint sets: look-at cameras on Fibonacci spheres and
//! hemispheres around a target.
//!
//! Every generated pose is `T_world_camera` with the OpenCV optical frame
//! (x right, y down, z forward) and looks straight at the target, so the
//! target projects to the principal point.
//!
//! # The look-at frame
//!
//! With eye $e$, target $c$ and up vector $u$ (world frame):
//!
//! $$
//! z = \frac{c - e}{\Vert c - e \Vert}, \quad
//! x = \frac{z \times u}{\Vert z \times u \Vert}, \quad
//! y = z \times x .
//! $$
//!
//! The columns $[x\ y\ z]$ form $R_{world,camera}$. Since $y = z \times x$ is
//! $-u$ minus its component along $z$ (normalised), image "down" is world
//! "down": a point displaced from the target along $u$ appears above the
//! principal point ($v < c_y$), and $x$ completes a right-handed frame
//! ($x \times y = z$), pointing to the right in the image.
//!
//! When the view direction is (anti)parallel to $u$ the frame is undefined;
//! [`look_at`] then returns [`NbvError::DegenerateLookAt`] rather than pick
//! an arbitrary roll. The sphere generators put the sphere's pole on the up
//! axis, and Fibonacci points never lie on the pole, so only jitter can push
//! a view into that error.
//!
//! ```
//! use nbv::viewpoints::{Coverage, ViewSphere};
//! use nalgebra::{Point3, Vector3};
//! use approx::assert_relative_eq;
//!
//! let views = ViewSphere::new(Point3::new(0.0, 0.0, 0.6), Vector3::z(), vec![0.5], 32)
//!     .with_coverage(Coverage::Hemisphere)
//!     .generate()?;
//! assert_eq!(views.len(), 32);
//! for t_world_camera in &views {
//!     let eye = t_world_camera.translation();
//!     assert_relative_eq!((eye - Vector3::new(0.0, 0.0, 0.6)).norm(), 0.5, epsilon = 1e-12);
//!     assert!(eye.z > 0.6); // above the target: upper hemisphere
//! }
//! # Ok::<(), nbv::NbvError>(())
//! ```

use nalgebra::{Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};
use pose_belief::{Se3, So3};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

use crate::NbvError;

/// `‖z × up‖` (both unit) below this means the view direction is parallel to
/// up: about 2e-4 degrees, where the roll of the camera becomes numerically
/// meaningless.
pub const DEGENERATE_UP_SIN: f64 = 1e-6;

/// An eye closer than this to its target (metres) has no view direction.
pub const MIN_EYE_TARGET_DISTANCE_M: f64 = 1e-9;

/// The golden angle π(3 − √5), radians: azimuth step of the Fibonacci lattice.
pub const GOLDEN_ANGLE_RAD: f64 = 2.399_963_229_728_653;

/// A camera at `eye` looking at `target`, with the image's "up" along `up`
/// (all world frame). Returns `T_world_camera` in the optical convention.
///
/// ```
/// use nbv::viewpoints::look_at;
/// use nalgebra::{Point3, Vector3};
/// use approx::assert_relative_eq;
///
/// // Standing on -x looking along +x with z up: image right is world -y.
/// let t_world_camera = look_at(&Point3::new(-1.0, 0.0, 0.0), &Point3::origin(), &Vector3::z())?;
/// let r = t_world_camera.rotation_matrix();
/// assert_relative_eq!(r.column(0).as_slice(), Vector3::new(0.0, -1.0, 0.0).as_slice(), epsilon = 1e-15);
/// assert_relative_eq!(r.column(1).as_slice(), Vector3::new(0.0, 0.0, -1.0).as_slice(), epsilon = 1e-15);
/// assert_relative_eq!(r.column(2).as_slice(), Vector3::new(1.0, 0.0, 0.0).as_slice(), epsilon = 1e-15);
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn look_at(
    eye: &Point3<f64>,
    target: &Point3<f64>,
    up: &Vector3<f64>,
) -> Result<Se3, NbvError> {
    let degenerate = |reason| NbvError::DegenerateLookAt {
        eye: [eye.x, eye.y, eye.z],
        target: [target.x, target.y, target.z],
        up: [up.x, up.y, up.z],
        reason,
    };
    if !(eye
        .coords
        .iter()
        .chain(target.coords.iter())
        .chain(up.iter()))
    .all(|v| v.is_finite())
    {
        return Err(degenerate("non-finite input"));
    }
    let forward = target - eye;
    let distance = forward.norm();
    if distance < MIN_EYE_TARGET_DISTANCE_M {
        return Err(degenerate("the eye coincides with the target"));
    }
    let up_norm = up.norm();
    if up_norm == 0.0 {
        return Err(degenerate("the up vector is zero"));
    }
    let z = forward / distance;
    let x_raw = z.cross(&(up / up_norm));
    let sin = x_raw.norm();
    if sin < DEGENERATE_UP_SIN {
        return Err(degenerate(
            "the view direction is parallel to up, so the image's roll is undefined",
        ));
    }
    let x = x_raw / sin;
    let y = z.cross(&x);
    let r_world_camera = Matrix3::from_columns(&[x, y, z]);
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r_world_camera));
    // q and −q are the same rotation; w ≥ 0 makes written files canonical.
    let q = if q.w < 0.0 {
        UnitQuaternion::new_unchecked(-q.into_inner())
    } else {
        q
    };
    Ok(Se3::from_parts(So3::from_unit_quaternion(q), eye.coords))
}

/// Which part of the sphere the views cover.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Coverage {
    /// The whole sphere.
    #[default]
    Sphere,
    /// The half on the `up` side of the target (strictly above its equator).
    Hemisphere,
}

/// `count` unit directions of a Fibonacci lattice with its pole on +z.
///
/// Point `i` has height $h_i = 1 - (2i + 1)/n$ on the sphere (or
/// $1 - (i + 1/2)/n$ on the upper hemisphere) and azimuth $i$ times the golden
/// angle: equal-area bands, so the points are evenly spread, and no point
/// lies on the pole.
///
/// ```
/// use nbv::viewpoints::{fibonacci_directions, Coverage};
/// use approx::assert_relative_eq;
/// let dirs = fibonacci_directions(100, Coverage::Hemisphere);
/// assert_eq!(dirs.len(), 100);
/// assert_relative_eq!(dirs[0].z, 0.995, epsilon = 1e-12);
/// assert!(dirs.iter().all(|d| d.z > 0.0));
/// ```
pub fn fibonacci_directions(count: usize, coverage: Coverage) -> Vec<Vector3<f64>> {
    let n = count as f64;
    (0..count)
        .map(|i| {
            let k = i as f64;
            let h = match coverage {
                Coverage::Sphere => 1.0 - (2.0 * k + 1.0) / n,
                Coverage::Hemisphere => 1.0 - (k + 0.5) / n,
            };
            let r = (1.0 - h * h).max(0.0).sqrt();
            let azimuth = k * GOLDEN_ANGLE_RAD;
            Vector3::new(r * azimuth.cos(), r * azimuth.sin(), h)
        })
        .collect()
}

/// Seeded random tilt of each view direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jitter {
    /// Each direction is tilted by an angle uniform in `[0, max_angle_rad]`
    /// about a uniformly random axis perpendicular to it.
    pub max_angle_rad: f64,
    /// Seed of the generator (Xoshiro256++), so sets are reproducible.
    pub seed: u64,
}

/// A set of look-at views on spheres around a target.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewSphere {
    /// The point every camera looks at, world frame.
    pub target: Point3<f64>,
    /// World "up": pole of the sphere and "up" of every image.
    pub up: Vector3<f64>,
    /// One shell of `count` views per radius, metres.
    pub radii_m: Vec<f64>,
    /// Views per shell.
    pub count: usize,
    /// Whole sphere or the upper hemisphere.
    pub coverage: Coverage,
    /// Optional seeded jitter of the directions.
    pub jitter: Option<Jitter>,
}

impl ViewSphere {
    /// Full-sphere, unjittered views; change with the `with_*` methods.
    ///
    /// ```
    /// use nbv::viewpoints::ViewSphere;
    /// use nalgebra::{Point3, Vector3};
    /// let set = ViewSphere::new(Point3::origin(), Vector3::z(), vec![0.4, 0.6], 10);
    /// assert_eq!(set.generate()?.len(), 20);
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn new(target: Point3<f64>, up: Vector3<f64>, radii_m: Vec<f64>, count: usize) -> Self {
        Self {
            target,
            up,
            radii_m,
            count,
            coverage: Coverage::Sphere,
            jitter: None,
        }
    }

    /// Sets the coverage.
    ///
    /// ```
    /// use nbv::viewpoints::{Coverage, ViewSphere};
    /// use nalgebra::{Point3, Vector3};
    /// let set = ViewSphere::new(Point3::origin(), Vector3::z(), vec![1.0], 8)
    ///     .with_coverage(Coverage::Hemisphere);
    /// assert!(set.generate()?.iter().all(|t| t.translation().z > 0.0));
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn with_coverage(mut self, coverage: Coverage) -> Self {
        self.coverage = coverage;
        self
    }

    /// Sets the jitter.
    ///
    /// ```
    /// use nbv::viewpoints::{Jitter, ViewSphere};
    /// use nalgebra::{Point3, Vector3};
    /// let jitter = Jitter { max_angle_rad: 0.05, seed: 7 };
    /// let set = ViewSphere::new(Point3::origin(), Vector3::z(), vec![1.0], 8).with_jitter(jitter);
    /// assert_eq!(set.generate()?, set.generate()?); // same seed, same views
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn with_jitter(mut self, jitter: Jitter) -> Self {
        self.jitter = Some(jitter);
        self
    }

    /// The views, shell by shell (radii in the given order), `T_world_camera`.
    ///
    /// Errors: no radii, a radius that is not positive and finite, `count`
    /// zero, a zero or non-finite `up`, a bad jitter angle, or a jittered
    /// direction that ends up parallel to `up`.
    ///
    /// ```
    /// use nbv::viewpoints::ViewSphere;
    /// use nalgebra::{Point3, Vector3};
    /// let err = ViewSphere::new(Point3::origin(), Vector3::z(), vec![-1.0], 4).generate();
    /// assert_eq!(err.unwrap_err().to_string(), "invalid radius: must be positive and finite, got -1");
    /// ```
    pub fn generate(&self) -> Result<Vec<Se3>, NbvError> {
        let invalid = |parameter, reason: String| NbvError::InvalidParameter { parameter, reason };
        if self.count == 0 {
            return Err(invalid("view count", "must be at least 1".into()));
        }
        if self.radii_m.is_empty() {
            return Err(invalid("radius", "give at least one radius".into()));
        }
        for &r in &self.radii_m {
            if !(r.is_finite() && r > 0.0) {
                return Err(invalid(
                    "radius",
                    format!("must be positive and finite, got {r}"),
                ));
            }
        }
        let up_norm = self.up.norm();
        if !(up_norm.is_finite() && up_norm > 0.0) {
            return Err(invalid(
                "up",
                format!("must be a non-zero finite vector, got {:?}", self.up),
            ));
        }
        if !self.target.coords.iter().all(|v| v.is_finite()) {
            return Err(invalid("target", "must be finite".into()));
        }
        let pole = self.up / up_norm;
        let r_world_lattice = Matrix3::from_columns(&[
            perpendicular_unit(&pole),
            pole.cross(&perpendicular_unit(&pole)),
            pole,
        ]);
        let mut directions: Vec<Vector3<f64>> = fibonacci_directions(self.count, self.coverage)
            .into_iter()
            .map(|d| r_world_lattice * d)
            .collect();
        if let Some(jitter) = self.jitter {
            if !(jitter.max_angle_rad.is_finite() && jitter.max_angle_rad >= 0.0) {
                return Err(invalid(
                    "jitter",
                    format!(
                        "angle must be non-negative and finite, got {}",
                        jitter.max_angle_rad
                    ),
                ));
            }
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(jitter.seed);
            for d in &mut directions {
                let e1 = perpendicular_unit(d);
                let e2 = d.cross(&e1);
                let spin = rng.random::<f64>() * std::f64::consts::TAU;
                let tilt = rng.random::<f64>() * jitter.max_angle_rad;
                let axis = e1 * spin.cos() + e2 * spin.sin();
                *d = So3::exp(&(axis * tilt)).act(d);
            }
        }
        let mut views = Vec::with_capacity(self.count * self.radii_m.len());
        for &radius in &self.radii_m {
            for d in &directions {
                let eye = self.target + d * radius;
                views.push(look_at(&eye, &self.target, &self.up)?);
            }
        }
        Ok(views)
    }
}

/// A unit vector perpendicular to the unit vector `v`, chosen from the world
/// axis least aligned with it (deterministic and well conditioned).
fn perpendicular_unit(v: &Vector3<f64>) -> Vector3<f64> {
    let a = v.abs();
    let axis = if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let p = axis - v * v.dot(&axis);
    p / p.norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn perpendicular_is_unit_and_orthogonal() {
        for v in [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let p = perpendicular_unit(&v);
            assert_relative_eq!(p.norm(), 1.0, epsilon = 1e-15);
            assert!(p.dot(&v).abs() < 1e-15);
        }
    }
}
