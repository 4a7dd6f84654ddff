//! Occlusion scenes: the object's own mesh (object frame, posed at a given
//! `t_world_object`), other meshes with their poses, and infinite planes.

use nalgebra::{Matrix3, Point3, Vector3};
use pose_belief::Se3;

use crate::bvh::SELF_HIT_RELATIVE_TOLERANCE;
use crate::segment::OpenSegment;
use crate::{Bvh, MeshError, TriangleMesh};

/// An infinite plane occluder in world coordinates (a table): the normal points to the
/// free side. A point more than the scene's tolerance on the other side is hidden, and so
/// is every point when the camera centre is strictly on the other side (the segment
/// crosses the plane).
///
/// ```
/// use mesh::Plane;
/// use nalgebra::{Point3, Vector3};
/// let table = Plane::try_new(Point3::origin(), Vector3::new(0.0, 0.0, 2.0))?;
/// assert_eq!(table.normal(), &Vector3::z());
/// assert!(Plane::try_new(Point3::origin(), Vector3::zeros()).is_err());
/// # Ok::<(), mesh::MeshError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    point: Point3<f64>,
    normal: Vector3<f64>,
}

impl Plane {
    /// A plane through `point_world` with normal `normal_world` (any positive length,
    /// normalised here) pointing to the free side.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// let table = mesh::Plane::try_new(Point3::new(0.0, 0.0, -0.05), Vector3::z())?;
    /// assert_eq!(table.point().z, -0.05);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn try_new(
        point_world: Point3<f64>,
        normal_world: Vector3<f64>,
    ) -> Result<Plane, MeshError> {
        if !point_world.coords.iter().all(|x| x.is_finite()) {
            return Err(MeshError::InvalidPlane {
                problem: "the point is not finite",
            });
        }
        let norm = normal_world.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(MeshError::InvalidPlane {
                problem: "the normal must be finite and non-zero",
            });
        }
        Ok(Plane {
            point: point_world,
            normal: normal_world / norm,
        })
    }

    /// A point on the plane, world frame.
    ///
    /// ```
    /// let p = mesh::Plane::try_new(nalgebra::Point3::new(1.0, 2.0, 3.0), nalgebra::Vector3::x())?;
    /// assert_eq!(p.point().y, 2.0);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn point(&self) -> &Point3<f64> {
        &self.point
    }

    /// The unit normal toward the free side, world frame.
    ///
    /// ```
    /// let p = mesh::Plane::try_new(nalgebra::Point3::origin(), nalgebra::Vector3::new(0.0, -3.0, 0.0))?;
    /// assert_eq!(p.normal().y, -1.0);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn normal(&self) -> &Vector3<f64> {
        &self.normal
    }

    /// Signed distance of `p_world` from the plane, positive on the free side.
    fn signed_distance(&self, p_world: &Point3<f64>) -> f64 {
        self.normal.dot(&(p_world - self.point))
    }
}

/// What hid a point, in the order the scene checks: planes, then the object's own mesh,
/// then mesh occluders. When several would, the first in that order is named (not the
/// nearest).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blocker {
    /// Plane occluder `i`, in the order added.
    Plane(usize),
    /// The object's own mesh (self-occlusion).
    Object,
    /// Mesh occluder `i`, in the order added.
    Mesh(usize),
}

#[derive(Debug, Clone, PartialEq)]
struct MeshOccluder {
    bvh: Bvh,
    t_occluder_world: Se3,
}

/// The object's own mesh (optional: self-occlusion may be off) plus world occluders, for
/// the question "does anything cross the open segment from this surface point to this
/// camera centre?".
///
/// Tolerances: each mesh ignores its own hits within
/// [`SELF_HIT_RELATIVE_TOLERANCE`] × its bounding-box diagonal of the point end; planes
/// use the scene's [`OcclusionScene::tolerance_m`] for the side of the point.
///
/// ```
/// use mesh::{Blocker, OcclusionScene, Plane, TriangleMesh, Unit};
/// use nalgebra::{Point3, Vector3};
/// use pose_belief::Se3;
/// // The object: a unit square in its z = 0 plane, facing +z; a table 1 m below it.
/// let square = TriangleMesh::try_from_arrays(
///     &[[-0.5, -0.5, 0.0], [0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.5, 0.5, 0.0]],
///     &[[0, 1, 2], [0, 2, 3]],
///     Unit::Metre,
///     "square",
/// )?.mesh;
/// let mut scene = OcclusionScene::with_object_mesh(&square);
/// scene.add_plane(Plane::try_new(Point3::new(0.0, 0.0, -1.0), Vector3::z())?);
/// let t_world_object = Se3::identity();
/// let camera = Point3::new(0.0, 0.0, 2.0);
/// // A point above the square sees the camera; one below it is hidden by the square.
/// assert_eq!(scene.blocker(&t_world_object, &Point3::new(0.1, 0.0, 0.5), &camera), None);
/// assert_eq!(scene.blocker(&t_world_object, &Point3::new(0.1, 0.0, -0.5), &camera), Some(Blocker::Object));
/// // A point under the table is hidden by the table.
/// assert_eq!(scene.blocker(&t_world_object, &Point3::new(0.1, 0.0, -1.5), &camera), Some(Blocker::Plane(0)));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct OcclusionScene {
    object: Option<Bvh>,
    meshes: Vec<MeshOccluder>,
    planes: Vec<Plane>,
    tolerance_m: f64,
}

impl OcclusionScene {
    /// A scene without the object's own mesh (self-occlusion off, or no mesh), whose
    /// plane tolerance is `tolerance_m` (use [`tolerance_for_diagonal`] of the model
    /// points' bounding box). A negative or NaN value is taken as 0.
    ///
    /// ```
    /// let scene = mesh::OcclusionScene::new(mesh::tolerance_for_diagonal(0.2));
    /// approx::assert_relative_eq!(scene.tolerance_m(), 2e-7);
    /// ```
    pub fn new(tolerance_m: f64) -> OcclusionScene {
        OcclusionScene {
            object: None,
            meshes: Vec::new(),
            planes: Vec::new(),
            tolerance_m: tolerance_m.max(0.0),
        }
    }

    /// A scene whose object occludes itself through `mesh` (object frame); the plane
    /// tolerance is the mesh's self-hit tolerance.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// approx::assert_relative_eq!(mesh::OcclusionScene::with_object_mesh(&m).tolerance_m(), 5e-6);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn with_object_mesh(mesh: &TriangleMesh) -> OcclusionScene {
        let bvh = Bvh::new(mesh);
        OcclusionScene {
            tolerance_m: bvh.tolerance_m(),
            object: Some(bvh),
            meshes: Vec::new(),
            planes: Vec::new(),
        }
    }

    /// Adds a plane occluder (world frame); it is [`Blocker::Plane`] with the next index.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// let mut scene = mesh::OcclusionScene::new(1e-9);
    /// scene.add_plane(mesh::Plane::try_new(Point3::origin(), Vector3::z())?);
    /// assert!(scene.is_blocked(&pose_belief::Se3::identity(), &Point3::new(0.0, 0.0, -1.0), &Point3::new(0.0, 0.0, 1.0)));
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn add_plane(&mut self, plane: Plane) {
        self.planes.push(plane);
    }

    /// Adds a mesh occluder given in its own frame, placed by `t_world_occluder`; it is
    /// [`Blocker::Mesh`] with the next index.
    ///
    /// ```
    /// use mesh::{Blocker, OcclusionScene, TriangleMesh, Unit};
    /// use nalgebra::{Point3, Vector3};
    /// use pose_belief::Se3;
    /// let wall = TriangleMesh::try_from_arrays(
    ///     &[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]],
    ///     &[[0, 1, 2], [0, 2, 3]], Unit::Metre, "wall",
    /// )?.mesh;
    /// let mut scene = OcclusionScene::new(1e-9);
    /// scene.add_mesh_occluder(&wall, Se3::from_translation(Vector3::new(0.0, 0.0, 1.0)));
    /// let hidden = scene.blocker(&Se3::identity(), &Point3::origin(), &Point3::new(0.0, 0.0, 2.0));
    /// assert_eq!(hidden, Some(Blocker::Mesh(0)));
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn add_mesh_occluder(&mut self, mesh: &TriangleMesh, t_world_occluder: Se3) {
        self.meshes.push(MeshOccluder {
            bvh: Bvh::new(mesh),
            t_occluder_world: t_world_occluder.inverse(),
        });
    }

    /// The tolerance for the side of a plane a point is on, metres.
    ///
    /// ```
    /// assert_eq!(mesh::OcclusionScene::new(1e-7).tolerance_m(), 1e-7);
    /// ```
    pub fn tolerance_m(&self) -> f64 {
        self.tolerance_m
    }

    /// Whether the scene can hide anything at all (an object mesh or an occluder).
    ///
    /// ```
    /// assert!(mesh::OcclusionScene::new(1e-7).is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.object.is_none() && self.meshes.is_empty() && self.planes.is_empty()
    }

    /// What hides object-frame point `p_object` of the object posed at `t_world_object`
    /// from the camera centre `c_world`, if anything. Allocates nothing; for many points
    /// per view, [`OcclusionScene::view`] does the per-view work once.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use pose_belief::Se3;
    /// let mut scene = mesh::OcclusionScene::new(1e-9);
    /// scene.add_plane(mesh::Plane::try_new(Point3::origin(), Vector3::z())?);
    /// let t_world_object = Se3::from_translation(Vector3::new(0.0, 0.0, -2.0));
    /// let camera = Point3::new(0.0, 0.0, 1.0);
    /// // Object point (0, 0, 1) is at world z = -1, below the table.
    /// assert_eq!(scene.blocker(&t_world_object, &Point3::new(0.0, 0.0, 1.0), &camera), Some(mesh::Blocker::Plane(0)));
    /// assert_eq!(scene.blocker(&t_world_object, &Point3::new(0.0, 0.0, 2.5), &camera), None);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn blocker(
        &self,
        t_world_object: &Se3,
        p_object: &Point3<f64>,
        c_world: &Point3<f64>,
    ) -> Option<Blocker> {
        let p_world = t_world_object.transform_point(p_object);
        for (i, plane) in self.planes.iter().enumerate() {
            if plane_blocks(
                plane.signed_distance(&p_world),
                plane.signed_distance(c_world),
                self.tolerance_m,
            ) {
                return Some(Blocker::Plane(i));
            }
        }
        if let Some(object) = &self.object {
            let c_object = t_world_object.inverse().transform_point(c_world);
            if object.segment_blocked(p_object, &c_object) {
                return Some(Blocker::Object);
            }
        }
        for (i, occluder) in self.meshes.iter().enumerate() {
            let p = occluder.t_occluder_world.transform_point(&p_world);
            let c = occluder.t_occluder_world.transform_point(c_world);
            if occluder.bvh.segment_blocked(&p, &c) {
                return Some(Blocker::Mesh(i));
            }
        }
        None
    }

    /// Whether anything hides `p_object` from `c_world` ([`OcclusionScene::blocker`]).
    ///
    /// ```
    /// let scene = mesh::OcclusionScene::new(1e-9);
    /// let origin = nalgebra::Point3::origin();
    /// assert!(!scene.is_blocked(&pose_belief::Se3::identity(), &origin, &nalgebra::Point3::new(0.0, 0.0, 1.0)));
    /// ```
    pub fn is_blocked(
        &self,
        t_world_object: &Se3,
        p_object: &Point3<f64>,
        c_world: &Point3<f64>,
    ) -> bool {
        self.blocker(t_world_object, p_object, c_world).is_some()
    }

    /// Precomputes one view (object pose and camera centre) for streaming its points
    /// through [`ViewOcclusion::blocker`]; allocates two small vectors (one entry per
    /// occluder), the per-point queries allocate nothing.
    ///
    /// ```
    /// use nalgebra::{Point3, Vector3};
    /// use pose_belief::Se3;
    /// let mut scene = mesh::OcclusionScene::new(1e-9);
    /// scene.add_plane(mesh::Plane::try_new(Point3::origin(), Vector3::z())?);
    /// let view = scene.view(&Se3::identity(), &Point3::new(0.0, 0.0, 1.0));
    /// let hidden = [Point3::new(0.0, 0.0, -1.0), Point3::new(0.0, 0.0, 0.5)]
    ///     .iter()
    ///     .filter(|p| view.is_blocked(p))
    ///     .count();
    /// assert_eq!(hidden, 1);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn view(&self, t_world_object: &Se3, c_world: &Point3<f64>) -> ViewOcclusion<'_> {
        let r_world_object = t_world_object.rotation_matrix();
        let t = *t_world_object.translation();
        let planes = self
            .planes
            .iter()
            .map(|plane| PosedPlane {
                // n·(R p + t - q) = (Rᵀ n)·p + n·(t - q)
                normal_object: r_world_object.transpose() * plane.normal,
                offset: plane.normal.dot(&(t - plane.point.coords)),
                camera_distance: plane.signed_distance(c_world),
            })
            .collect();
        let meshes = self
            .meshes
            .iter()
            .map(|occluder| {
                let t_occluder_object = occluder.t_occluder_world.compose(t_world_object);
                PosedMesh {
                    rotation: t_occluder_object.rotation_matrix(),
                    translation: *t_occluder_object.translation(),
                    c_occluder: occluder.t_occluder_world.transform_point(c_world),
                }
            })
            .collect();
        ViewOcclusion {
            scene: self,
            c_object: t_world_object.inverse().transform_point(c_world),
            planes,
            meshes,
        }
    }
}

/// The self-hit tolerance of a mesh (or point set) whose bounding-box diagonal is
/// `diagonal_m`: [`SELF_HIT_RELATIVE_TOLERANCE`] × `diagonal_m`.
///
/// ```
/// approx::assert_relative_eq!(mesh::tolerance_for_diagonal(0.3), 3e-7);
/// ```
pub fn tolerance_for_diagonal(diagonal_m: f64) -> f64 {
    SELF_HIT_RELATIVE_TOLERANCE * diagonal_m
}

/// A point at signed distance `point` from the plane is hidden when it is beyond the
/// tolerance on the blocked side, or when the camera (at `camera`) is strictly on it.
#[inline]
fn plane_blocks(point: f64, camera: f64, tolerance_m: f64) -> bool {
    point < -tolerance_m || camera < 0.0
}

#[derive(Debug, Clone, Copy)]
struct PosedPlane {
    normal_object: Vector3<f64>,
    offset: f64,
    camera_distance: f64,
}

#[derive(Debug, Clone, Copy)]
struct PosedMesh {
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
    c_occluder: Point3<f64>,
}

/// One view of an [`OcclusionScene`]: the camera centre in the object's and each
/// occluder's frame, and the planes in the object's frame.
#[derive(Debug, Clone)]
pub struct ViewOcclusion<'a> {
    scene: &'a OcclusionScene,
    c_object: Point3<f64>,
    planes: Vec<PosedPlane>,
    meshes: Vec<PosedMesh>,
}

impl ViewOcclusion<'_> {
    /// What hides object-frame point `p_object` in this view, if anything; the same
    /// answer as [`OcclusionScene::blocker`] for this view. Allocates nothing.
    ///
    /// ```
    /// use mesh::{Blocker, OcclusionScene, TriangleMesh, Unit};
    /// use nalgebra::Point3;
    /// use pose_belief::Se3;
    /// let square = TriangleMesh::try_from_arrays(
    ///     &[[-0.5, -0.5, 0.0], [0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.5, 0.5, 0.0]],
    ///     &[[0, 1, 2], [0, 2, 3]], Unit::Metre, "square",
    /// )?.mesh;
    /// let scene = OcclusionScene::with_object_mesh(&square);
    /// let view = scene.view(&Se3::identity(), &Point3::new(0.0, 0.0, 2.0));
    /// assert_eq!(view.blocker(&Point3::new(0.0, 0.0, -0.5)), Some(Blocker::Object));
    /// assert_eq!(view.blocker(&Point3::new(0.0, 0.0, 0.0)), None); // on the square
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    #[inline]
    pub fn blocker(&self, p_object: &Point3<f64>) -> Option<Blocker> {
        let scene = self.scene;
        for (i, plane) in self.planes.iter().enumerate() {
            let point = plane.normal_object.dot(&p_object.coords) + plane.offset;
            if plane_blocks(point, plane.camera_distance, scene.tolerance_m) {
                return Some(Blocker::Plane(i));
            }
        }
        if let Some(object) = &scene.object
            && let Some(segment) = OpenSegment::new(p_object, &self.c_object, object.tolerance_m())
            && object.any_hit(&segment)
        {
            return Some(Blocker::Object);
        }
        for (i, (posed, occluder)) in self.meshes.iter().zip(&scene.meshes).enumerate() {
            let p = Point3::from(posed.rotation * p_object.coords + posed.translation);
            if occluder.bvh.segment_blocked(&p, &posed.c_occluder) {
                return Some(Blocker::Mesh(i));
            }
        }
        None
    }

    /// Whether anything hides `p_object` in this view.
    ///
    /// ```
    /// let scene = mesh::OcclusionScene::new(1e-9);
    /// let view = scene.view(&pose_belief::Se3::identity(), &nalgebra::Point3::new(0.0, 0.0, 1.0));
    /// assert!(!view.is_blocked(&nalgebra::Point3::origin()));
    /// ```
    #[inline]
    pub fn is_blocked(&self, p_object: &Point3<f64>) -> bool {
        self.blocker(p_object).is_some()
    }
}
