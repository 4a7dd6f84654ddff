//! Version 2's geometry: the object's mesh (`object.mesh`), model points sampled from it
//! (`object.sample`), the occluders (`occluders`) and what is modelled (`visibility`);
//! from file form to validated values and back, and the [`OcclusionScene`] they make.

use std::path::PathBuf;
use std::sync::Arc;

use mesh::{
    Aabb, LoadReport, LoadedMesh, MeshError, OcclusionScene, Plane, TriangleMesh, Unit, load_mesh,
    tolerance_for_diagonal,
};
use nalgebra::Point3;
use pose_belief::Se3;

use super::Scene;
use super::check::{BaseDir, field, finite3, pose, resolve_reference, scaled_norm};
use super::file::{MeshFile, OccluderFile, PlaneFile, SampleFile, SampleMethodFile};
use super::pose_to_file;
use crate::SceneError;
use crate::sampling::{ModelSampling, SamplingMethod};

/// The most model points `object.sample.count` may ask for: far beyond what a ranking
/// needs (`docs/sampling.md`), and small enough that sampling cannot exhaust memory.
pub const MAX_SAMPLE_COUNT: usize = 1_000_000;

/// A triangle mesh of a scene (`object.mesh`, `occluders[i].mesh`): the mesh as read,
/// in metres, and where it came from, so that the scene writes back what it read.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneMesh {
    /// Where the mesh came from.
    pub source: MeshSource,
    /// The unit its coordinates were read in.
    pub unit: Unit,
    /// The mesh (metres, outward windings) and the reader's report (triangles kept,
    /// degenerate ones dropped, warnings).
    pub loaded: Arc<LoadedMesh>,
}

/// Where a [`SceneMesh`] came from.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshSource {
    /// A `.ply` or `.obj` file.
    File {
        /// The reference as the scene file writes it (relative to the scene's folder,
        /// or absolute).
        path: String,
        /// The file it resolved to.
        resolved: PathBuf,
    },
    /// Arrays written in the scene, in [`SceneMesh::unit`].
    Inline {
        /// Vertex coordinates as written.
        vertices: Vec<[f64; 3]>,
        /// Triangles as indices into `vertices`, as written.
        triangles: Vec<[u32; 3]>,
    },
}

impl SceneMesh {
    /// A mesh written inline (as `object.mesh` with `vertices` and `triangles`), checked
    /// by the mesh crate; `path` names it in errors (`object.mesh`).
    ///
    /// Errors: what the mesh crate rejects (an index out of range, a coordinate that is
    /// not finite, no triangles), at `path`.
    ///
    /// ```
    /// use nbv_scene::scene::SceneMesh;
    /// let tetra = SceneMesh::from_arrays(
    ///     vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]],
    ///     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    ///     mesh::Unit::Millimetre,
    ///     "object.mesh",
    /// )?;
    /// assert_eq!(tetra.report().triangles, 4);
    /// approx::assert_relative_eq!(tetra.mesh().bounding_box().diagonal(), 0.01 * 3f64.sqrt(), max_relative = 1e-12);
    /// let bad = SceneMesh::from_arrays(vec![[0.0; 3]], vec![[0, 1, 2]], mesh::Unit::Metre, "object.mesh");
    /// assert!(bad.unwrap_err().to_string().starts_with("object.mesh: "));
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn from_arrays(
        vertices: Vec<[f64; 3]>,
        triangles: Vec<[u32; 3]>,
        unit: Unit,
        path: &str,
    ) -> Result<SceneMesh, SceneError> {
        let loaded = TriangleMesh::try_from_arrays(&vertices, &triangles, unit, path)
            .map_err(|e| mesh_field(path, &e))?;
        Ok(SceneMesh {
            source: MeshSource::Inline {
                vertices,
                triangles,
            },
            unit,
            loaded: Arc::new(loaded),
        })
    }

    /// The mesh, metres, in its own frame.
    ///
    /// ```
    /// # use nbv_scene::scene::SceneMesh;
    /// let m = SceneMesh::from_arrays(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]], mesh::Unit::Metre, "m")?;
    /// assert_eq!(m.mesh().triangles().len(), 1);
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn mesh(&self) -> &TriangleMesh {
        &self.loaded.mesh
    }

    /// What reading the mesh found: triangles kept, degenerate triangles dropped,
    /// warnings.
    ///
    /// ```
    /// # use nbv_scene::scene::SceneMesh;
    /// // The second triangle repeats a vertex: dropped and counted.
    /// let m = SceneMesh::from_arrays(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2], [0, 0, 1]], mesh::Unit::Metre, "m")?;
    /// assert_eq!((m.report().triangles, m.report().degenerate_dropped), (1, 1));
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn report(&self) -> &LoadReport {
        &self.loaded.report
    }
}

/// One entry of `occluders`.
#[derive(Debug, Clone, PartialEq)]
pub enum SceneOccluder {
    /// A mesh in its own frame, placed in the world.
    Mesh {
        /// The occluder's mesh.
        mesh: SceneMesh,
        /// Its pose: maps occluder-frame coordinates to world.
        t_world_occluder: Se3,
    },
    /// An infinite plane (a table), world frame, its normal towards the free side.
    Plane(Plane),
}

/// A mesh error as a scene error at `path`, without the mesh crate's own label when it is
/// the path (inline meshes are labelled with their path).
fn mesh_field(path: &str, err: &MeshError) -> SceneError {
    let text = err.to_string();
    let reason = text
        .strip_prefix(&format!("{path}: "))
        .map_or(text.clone(), str::to_owned);
    field(path, reason)
}

/// `object.mesh` or `occluders[i].mesh` at `path`.
pub(crate) fn mesh_of(
    file: &MeshFile,
    path: &str,
    base_dir: BaseDir<'_>,
) -> Result<SceneMesh, SceneError> {
    match (&file.path, &file.vertices, &file.triangles) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => Err(field(
            path,
            "give either `path` or `vertices` and `triangles`, not both",
        )),
        (Some(name), None, None) => {
            let at = format!("{path}.path");
            let resolved = resolve_reference(name, base_dir, &at)?;
            let loaded = load_mesh(&resolved, file.unit).map_err(|e| field(&at, e.to_string()))?;
            Ok(SceneMesh {
                source: MeshSource::File {
                    path: name.clone(),
                    resolved,
                },
                unit: file.unit,
                loaded: Arc::new(loaded),
            })
        }
        (None, Some(vertices), Some(triangles)) => {
            SceneMesh::from_arrays(vertices.clone(), triangles.clone(), file.unit, path)
        }
        (None, None, None) => Err(field(
            path,
            "missing field `path` (or `vertices` and `triangles`)",
        )),
        (None, Some(_), None) => Err(field(path, "missing field `triangles`")),
        (None, None, Some(_)) => Err(field(path, "missing field `vertices`")),
    }
}

/// The file form of a mesh: its reference as written (`resolved`: the path it resolved
/// to), or its arrays.
pub(crate) fn mesh_to_file(m: &SceneMesh, resolved: bool) -> MeshFile {
    match &m.source {
        MeshSource::File { path, resolved: at } => MeshFile {
            path: Some(if resolved {
                at.display().to_string()
            } else {
                path.clone()
            }),
            vertices: None,
            triangles: None,
            unit: m.unit,
        },
        MeshSource::Inline {
            vertices,
            triangles,
        } => MeshFile {
            path: None,
            vertices: Some(vertices.clone()),
            triangles: Some(triangles.clone()),
            unit: m.unit,
        },
    }
}

/// `object.sample`.
pub(crate) fn sample_of(file: &SampleFile, path: &str) -> Result<ModelSampling, SceneError> {
    if file.count == 0 {
        return Err(field(
            format!("{path}.count"),
            "at least one model point is needed, got 0",
        ));
    }
    if file.count > MAX_SAMPLE_COUNT {
        return Err(field(
            format!("{path}.count"),
            format!(
                "{} points is more than the {MAX_SAMPLE_COUNT} this build samples",
                file.count
            ),
        ));
    }
    Ok(ModelSampling {
        count: file.count,
        seed: file.seed,
        method: match file.method {
            SampleMethodFile::Area => SamplingMethod::Area,
            SampleMethodFile::Even => SamplingMethod::Even,
        },
    })
}

/// The file form of a sampling.
pub(crate) fn sample_to_file(sampling: &ModelSampling) -> SampleFile {
    SampleFile {
        count: sampling.count,
        seed: sampling.seed,
        method: match sampling.method {
            SamplingMethod::Area => SampleMethodFile::Area,
            SamplingMethod::Even => SampleMethodFile::Even,
        },
    }
}

/// `occluders`.
pub(crate) fn occluders(
    files: &[OccluderFile],
    base_dir: BaseDir<'_>,
) -> Result<Vec<SceneOccluder>, SceneError> {
    let mut out = Vec::with_capacity(files.len());
    for (i, file) in files.iter().enumerate() {
        let at = format!("occluders[{i}]");
        out.push(match (&file.mesh, &file.pose, &file.plane) {
            (Some(_), _, Some(_)) => {
                return Err(field(at, "give either `mesh` or `plane`, not both"));
            }
            (Some(m), Some(p), None) => SceneOccluder::Mesh {
                mesh: mesh_of(m, &format!("{at}.mesh"), base_dir)?,
                t_world_occluder: pose(p, &format!("{at}.pose"))?,
            },
            (Some(_), None, None) => {
                return Err(field(
                    at,
                    "missing field `pose` (T_world_occluder of the mesh)",
                ));
            }
            (None, Some(_), Some(_)) => {
                return Err(field(
                    format!("{at}.pose"),
                    "a plane is given in world coordinates and takes no pose",
                ));
            }
            (None, _, Some(plane)) => {
                SceneOccluder::Plane(plane_of(plane, &format!("{at}.plane"))?)
            }
            (None, _, None) => {
                return Err(field(at, "missing field `mesh` (or `plane`)"));
            }
        });
    }
    Ok(out)
}

fn plane_of(file: &PlaneFile, path: &str) -> Result<Plane, SceneError> {
    let point = finite3(|| format!("{path}.point"), &file.point)?;
    let normal = finite3(|| format!("{path}.normal"), &file.normal)?;
    let norm = scaled_norm(&normal);
    if norm < super::MIN_NORMAL_NORM {
        return Err(field(
            format!("{path}.normal"),
            format!("zero-length normal (norm {norm:e}): give the direction towards the free side"),
        ));
    }
    // Scaled first, so that a normal of 1e300 does not overflow its norm.
    Plane::try_new(Point3::from(point), normal / normal.amax())
        .map_err(|e| field(path, e.to_string()))
}

/// The file form of the occluders.
pub(crate) fn occluders_to_file(occluders: &[SceneOccluder], resolved: bool) -> Vec<OccluderFile> {
    occluders
        .iter()
        .map(|o| match o {
            SceneOccluder::Mesh {
                mesh,
                t_world_occluder,
            } => OccluderFile {
                mesh: Some(mesh_to_file(mesh, resolved)),
                pose: Some(pose_to_file(t_world_occluder)),
                plane: None,
            },
            SceneOccluder::Plane(plane) => OccluderFile {
                mesh: None,
                pose: None,
                plane: Some(PlaneFile {
                    point: plane.point().coords.into(),
                    normal: (*plane.normal()).into(),
                }),
            },
        })
        .collect()
}

impl Scene {
    /// Whether the object hides itself through its mesh: `visibility.self_occlusion`,
    /// which defaults to true when `object.mesh` is given (false without a mesh).
    ///
    /// ```
    /// let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../../examples/scenes/demo.json"))?;
    /// assert!(!scene.self_occlusion()); // no mesh
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn self_occlusion(&self) -> bool {
        self.object.mesh.is_some() && self.self_occlusion.unwrap_or(true)
    }

    /// What can hide the object's points: its own mesh when [`Scene::self_occlusion`],
    /// each mesh occluder at its pose, each plane. `None` when nothing can (the
    /// occlusion-free ranking). Without the object's mesh, plane tolerances scale with
    /// the model points' bounding box (`mesh::tolerance_for_diagonal`).
    ///
    /// ```
    /// let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../../examples/scenes/demo.json"))?;
    /// assert!(scene.occlusion_scene().is_none());
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn occlusion_scene(&self) -> Option<OcclusionScene> {
        let mut scene = match (&self.object.mesh, self.self_occlusion()) {
            (Some(m), true) => OcclusionScene::with_object_mesh(m.mesh()),
            _ => {
                let diagonal =
                    Aabb::from_points(&self.object.points_object).map_or(0.0, |b| b.diagonal());
                OcclusionScene::new(tolerance_for_diagonal(diagonal))
            }
        };
        for occluder in &self.occluders {
            match occluder {
                SceneOccluder::Mesh {
                    mesh,
                    t_world_occluder,
                } => scene.add_mesh_occluder(mesh.mesh(), *t_world_occluder),
                SceneOccluder::Plane(plane) => scene.add_plane(*plane),
            }
        }
        (!scene.is_empty()).then_some(scene)
    }

    /// What reading the scene's meshes noticed but accepted (a size that suggests a mm/m
    /// slip), each prefixed with the mesh's field: `object.mesh: the mesh's bounding-box
    /// diagonal is ...`. Front ends print these as warnings.
    ///
    /// ```
    /// let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../../examples/scenes/demo.json"))?;
    /// assert!(scene.warnings().is_empty());
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn warnings(&self) -> Vec<String> {
        let object = self
            .object
            .mesh
            .iter()
            .map(|m| ("object.mesh".to_owned(), m));
        let occluders = self
            .occluders
            .iter()
            .enumerate()
            .filter_map(|(i, o)| match o {
                SceneOccluder::Mesh { mesh, .. } => Some((format!("occluders[{i}].mesh"), mesh)),
                SceneOccluder::Plane(_) => None,
            });
        object
            .chain(occluders)
            .flat_map(|(at, m)| {
                m.report()
                    .warnings
                    .iter()
                    .map(move |w| format!("{at}: {w}"))
                    .collect::<Vec<_>>()
            })
            .collect()
    }
}
