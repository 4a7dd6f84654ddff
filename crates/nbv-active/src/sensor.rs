//! Where the loop's measurements come from: the [`Sensor`] trait, and a seeded
//! simulated camera that measures the visible points at a known true pose.

use std::sync::Arc;

use camera::{Camera, ObjectPoints, ViewProjector};
use mesh::OcclusionScene;
use nalgebra::{Point3, Vector2};
use nbv::problem::Candidate;
use pose_belief::Se3;
use pose_belief::sampling::standard_normal;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::ActiveError;
use crate::estimate::PixelMeasurement;

/// Where measurements come from.
pub trait Sensor {
    /// The measured pixels of the object's points in `view`.
    fn observe(&mut self, view: &Candidate) -> Result<Vec<PixelMeasurement>, ActiveError>;
    /// The true object pose, when known (simulation); used only for logging errors.
    fn truth(&self) -> Option<Se3> {
        None
    }
}

/// A simulated camera: noisy pixels of the visible points at a known true pose (seeded).
#[derive(Debug)]
pub struct SimulatedSensor<'a> {
    camera: &'a Camera,
    points: &'a ObjectPoints,
    t_world_object_true: Se3,
    sigma_px: f64,
    rng: StdRng,
    occlusion: Option<Arc<OcclusionScene>>,
}

impl<'a> SimulatedSensor<'a> {
    /// A simulated sensor seeing `points` on an object at `t_world_object_true`.
    ///
    /// ```
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// use nalgebra::{Point3, Vector3};
    /// use nbv::problem::Candidate;
    /// use nbv_active::sensor::{Sensor, SimulatedSensor};
    /// use pose_belief::{Se3, So3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
    /// let points = ObjectPoints::try_new(&[Point3::origin(), Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let truth = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 1.0));
    /// let mut sensor = SimulatedSensor::new(&camera, &points, truth, 0.5, 42);
    /// let view = Candidate::new("front", Se3::identity());
    /// let z = sensor.observe(&view)?;
    /// assert_eq!(z.len(), 2);
    /// // Within 5σ of the true pixel (320, 240).
    /// approx::assert_abs_diff_eq!(z[0].uv.x, 320.0, epsilon = 2.5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        camera: &'a Camera,
        points: &'a ObjectPoints,
        t_world_object_true: Se3,
        sigma_px: f64,
        seed: u64,
    ) -> Self {
        Self {
            camera,
            points,
            t_world_object_true,
            sigma_px,
            rng: StdRng::seed_from_u64(seed),
            occlusion: None,
        }
    }

    /// The same sensor with occlusion: it measures only the points that nothing in
    /// `occlusion` hides at the true pose (`None`: every point the camera's tests pass).
    ///
    /// ```
    /// use std::sync::Arc;
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// use mesh::{OcclusionScene, Plane};
    /// use nalgebra::{Point3, Vector3};
    /// use nbv::problem::Candidate;
    /// use nbv_active::sensor::{Sensor, SimulatedSensor};
    /// use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
    /// let points = ObjectPoints::try_new(&[Point3::origin(), Point3::new(0.0, 0.0, 1.0)], None)?;
    /// // A wall between the two points (world z = 1.5), its free side towards the camera.
    /// let mut wall = OcclusionScene::new(1e-9);
    /// wall.add_plane(Plane::try_new(Point3::new(0.0, 0.0, 1.5), -Vector3::z())?);
    /// let truth = Se3::from_translation(Vector3::new(0.0, 0.0, 1.0));
    /// let mut sensor = SimulatedSensor::new(&camera, &points, truth, 0.5, 42).with_occlusion(Some(Arc::new(wall)));
    /// let z = sensor.observe(&Candidate::new("front", Se3::identity()))?;
    /// assert_eq!(z.len(), 1);
    /// assert_eq!(z[0].point_index, 0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_occlusion(mut self, occlusion: Option<Arc<OcclusionScene>>) -> Self {
        self.occlusion = occlusion;
        self
    }
}

impl Sensor for SimulatedSensor<'_> {
    fn observe(&mut self, view: &Candidate) -> Result<Vec<PixelMeasurement>, ActiveError> {
        simulate_pixels_occluded(
            self.camera,
            &view.t_world_camera,
            &self.t_world_object_true,
            self.points,
            self.occlusion.as_deref(),
            self.sigma_px,
            &mut self.rng,
        )
    }
    fn truth(&self) -> Option<Se3> {
        Some(self.t_world_object_true)
    }
}

/// Noisy pixels of the points a view sees on an object at its true pose (seeded).
///
/// Each point that the camera's visibility test accepts at `t_world_object_true` (beyond the
/// near plane, inside the lens domain and the image, facing the camera when normals are
/// given) gets $z_i = \pi(T_{wc}^{-1} T^\ast p_i) + \varepsilon_i$ with
/// $\varepsilon_i \sim \mathcal N(0, \sigma^2 I_2)$.
///
/// ```
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
/// use nalgebra::{Point3, Vector3};
/// use pose_belief::{Se3, So3};
/// use rand::SeedableRng;
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
/// // The second point is behind the camera.
/// let points = ObjectPoints::try_new(&[Point3::origin(), Point3::new(0.0, 0.0, -2.0)], None)?;
/// let truth = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 1.0));
/// let mut rng = rand::rngs::StdRng::seed_from_u64(1);
/// let z = nbv_active::sensor::simulate_pixels(&camera, &Se3::identity(), &truth, &points, 0.0, &mut rng)?;
/// assert_eq!(z.len(), 1);
/// approx::assert_relative_eq!(z[0].uv.x, 320.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate_pixels<R: Rng + ?Sized>(
    camera: &Camera,
    t_world_camera: &Se3,
    t_world_object_true: &Se3,
    points: &ObjectPoints,
    sigma_px: f64,
    rng: &mut R,
) -> Result<Vec<PixelMeasurement>, ActiveError> {
    simulate_pixels_occluded(
        camera,
        t_world_camera,
        t_world_object_true,
        points,
        None,
        sigma_px,
        rng,
    )
}

/// [`simulate_pixels`] with occlusion: a point the camera's tests accept is measured only
/// when nothing in `occlusion` crosses the segment from it to the camera centre, with the
/// object at its true pose. A hidden point draws no noise, so the measurements of the
/// others are those [`simulate_pixels`] would draw without the hidden ones.
///
/// ```
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
/// use mesh::{OcclusionScene, Plane};
/// use nalgebra::{Point3, Vector3};
/// use pose_belief::Se3;
/// use rand::SeedableRng;
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
/// let points = ObjectPoints::try_new(&[Point3::origin(), Point3::new(0.0, 0.0, -0.2)], None)?;
/// // A table at world z = 0.9: the object point at z = -0.2 (world 0.8) is under it.
/// let mut table = OcclusionScene::new(1e-9);
/// table.add_plane(Plane::try_new(Point3::new(0.0, 0.0, 0.9), -Vector3::z())?);
/// let truth = Se3::from_translation(Vector3::new(0.0, 0.0, 1.0));
/// let mut rng = rand::rngs::StdRng::seed_from_u64(1);
/// let z = nbv_active::sensor::simulate_pixels_occluded(&camera, &Se3::identity(), &truth, &points, Some(&table), 0.0, &mut rng)?;
/// // The camera (world z = 0) is on the table's free side (z < 0.9), and so is the point
/// // at world z = 0.8; the point at z = 1.0 is behind the table top.
/// assert_eq!(z.len(), 1);
/// assert_eq!(z[0].point_index, 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate_pixels_occluded<R: Rng + ?Sized>(
    camera: &Camera,
    t_world_camera: &Se3,
    t_world_object_true: &Se3,
    points: &ObjectPoints,
    occlusion: Option<&OcclusionScene>,
    sigma_px: f64,
    rng: &mut R,
) -> Result<Vec<PixelMeasurement>, ActiveError> {
    if !(sigma_px.is_finite() && sigma_px >= 0.0) {
        return Err(ActiveError::InvalidThreshold {
            field: "sigma_px",
            value: sigma_px,
        });
    }
    let view =
        ViewProjector::try_new(camera, t_world_camera, t_world_object_true).map_err(|source| {
            ActiveError::Camera {
                context: "simulating pixels",
                source,
            }
        })?;
    let c_world = Point3::from(*t_world_camera.translation());
    let hidden = occlusion
        .filter(|o| !o.is_empty())
        .map(|o| o.view(t_world_object_true, &c_world));
    let mut out = Vec::new();
    for i in 0..points.len() {
        let Some(p) = points.point(i) else { continue };
        let normal = points.normal(i);
        let proj = view.project(&p, normal.as_ref());
        if !proj.visibility.is_seen() || hidden.as_ref().is_some_and(|h| h.is_blocked(&p)) {
            continue;
        }
        let Some(uv) = proj.uv else { continue };
        let noise = Vector2::new(standard_normal(rng), standard_normal(rng)) * sigma_px;
        out.push(PixelMeasurement {
            point_index: i,
            uv: uv + noise,
        });
    }
    Ok(out)
}
