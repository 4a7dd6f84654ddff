//! Semantic validation: [`SceneFile`] (anything serde accepted) to a
//! validated [`Scene`], reporting the first problem with its path.

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::path::{Path, PathBuf};

use nalgebra::{Point3, Vector3};
use pose_belief::serde_types::matrix6_from_json;
use pose_belief::{PoseError, PoseGaussian, Se3};

use super::file::{
    CameraFile, CandidateFile, CostFile, HypothesisFile, ObjectFile, PoseFile, SceneFile,
    SymmetriesFile, ViewpointSetFile,
};
use super::geometry;
use super::{
    DEFAULT_ROTATION_WEIGHT, DEFAULT_TRANSLATION_WEIGHT, NEWEST_SCENE_FORMAT_VERSION, Scene,
    SceneCamera, SceneCandidate, SceneCost, SceneObject,
};
use super::{VIEWPOINT_SET_FORMAT_VERSION, ViewpointSet};
use crate::SceneError;
use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
use nbv::symmetry::{ContinuousSymmetry, FisherError, ObjectSymmetries};
use pose_belief::{FILE_ROTATION_MATRIX_TOLERANCE, So3};

/// A normal whose norm is within this of 1 is stored as given (a few ulps:
/// renormalising would only move its last bits).
const UNIT_KEEP_TOL: f64 = 1e-14;

pub(crate) fn field(path: impl Into<String>, reason: impl Into<String>) -> SceneError {
    SceneError::Field {
        path: path.into(),
        reason: reason.into(),
    }
}

/// Checks the `version` value found by the probe and returns it.
pub(crate) fn check_version(version: Option<&serde_json::Value>) -> Result<u32, SceneError> {
    let Some(value) = version else {
        return Err(field(
            "version",
            format!("missing (this build reads scene format versions {READS})"),
        ));
    };
    match value.as_u64() {
        Some(v) if (1..=u64::from(NEWEST_SCENE_FORMAT_VERSION)).contains(&v) => {
            Ok(u32::try_from(v).unwrap_or(NEWEST_SCENE_FORMAT_VERSION))
        }
        Some(v) => Err(field(
            "version",
            format!("unsupported version {v} (this build reads scene format versions {READS})"),
        )),
        None => Err(field(
            "version",
            format!("expected the integer 1 or 2, got {value}"),
        )),
    }
}

/// Why a quaternion or a pose is not read from an array (the format's rule, for scenes
/// and for the pose files of `rules`).
pub(crate) const ARRAY_QUATERNION_WHY: &str = "an array is ambiguous: ROS orders a quaternion \
     x, y, z, w and this format w, x, y, z";

/// The versions this build reads, as error messages say it.
const READS: &str = "1 and 2";

/// The JSON kind of a value, in serde's words.
pub(crate) fn kind(value: &serde_json::Value) -> &'static str {
    match value {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "boolean",
        serde_json::Value::Number(_) => "number",
        serde_json::Value::String(_) => "string",
        serde_json::Value::Array(_) => "sequence",
        serde_json::Value::Object(_) => "map",
    }
}

pub(crate) fn object_at(value: Option<&serde_json::Value>, path: &str) -> Result<(), SceneError> {
    match value {
        Some(serde_json::Value::Array(_)) => Err(field(
            path,
            "invalid type: sequence, expected an object with named fields",
        )),
        _ => Ok(()),
    }
}

pub(crate) fn pose_at(value: Option<&serde_json::Value>, path: &str) -> Result<(), SceneError> {
    object_at(value, path)?;
    match value.and_then(|v| v.get("quaternion")) {
        Some(serde_json::Value::Array(_)) => Err(field(
            format!("{path}.quaternion"),
            format!(
                "invalid type: sequence, expected an object with named fields w, x, y, z; {}",
                ARRAY_QUATERNION_WHY
            ),
        )),
        _ => Ok(()),
    }
}

fn camera_shapes(camera: Option<&serde_json::Value>, path: &str) -> Result<(), SceneError> {
    object_at(camera, path)?;
    object_at(
        camera.and_then(|c| c.get("intrinsics")),
        &format!("{path}.intrinsics"),
    )?;
    object_at(
        camera.and_then(|c| c.get("distortion")),
        &format!("{path}.distortion"),
    )
}

fn candidate_shapes(candidates: Option<&serde_json::Value>, path: &str) -> Result<(), SceneError> {
    if let Some(candidates) = candidates.and_then(|c| c.as_array()) {
        for (i, c) in candidates.iter().enumerate() {
            // The paths are built only for a candidate that fails (10 000 candidates
            // would otherwise cost 20 000 formatted strings).
            let pose = c.get("pose");
            let array = |v: Option<&serde_json::Value>| v.is_some_and(serde_json::Value::is_array);
            if c.is_array() || array(pose) || array(pose.and_then(|p| p.get("quaternion"))) {
                object_at(Some(c), &format!("{path}[{i}]"))?;
                pose_at(pose, &format!("{path}[{i}].pose"))?;
            }
        }
    }
    Ok(())
}

/// [`object_shapes`] for a viewpoint-set document, its paths prefixed with `prefix`.
pub(crate) fn viewpoint_set_shapes(
    doc: &serde_json::Value,
    prefix: &str,
) -> Result<(), SceneError> {
    camera_shapes(doc.get("camera"), &format!("{prefix}camera"))?;
    candidate_shapes(doc.get("candidates"), &format!("{prefix}candidates"))
}

/// serde's derived structs also accept a JSON array (fields by position);
/// the format does not, so every place that holds an object must hold one.
pub(crate) fn object_shapes(doc: &serde_json::Value) -> Result<(), SceneError> {
    camera_shapes(doc.get("camera"), "camera")?;
    let object = doc.get("object");
    object_at(object, "object")?;
    pose_at(object.and_then(|o| o.get("pose")), "object.pose")?;
    if let Some(hypotheses) = object
        .and_then(|o| o.get("hypotheses"))
        .and_then(|h| h.as_array())
    {
        for (i, h) in hypotheses.iter().enumerate() {
            object_at(Some(h), &format!("object.hypotheses[{i}]"))?;
            pose_at(h.get("pose"), &format!("object.hypotheses[{i}].pose"))?;
        }
    }
    let symmetries = object.and_then(|o| o.get("symmetries"));
    object_at(symmetries, "object.symmetries")?;
    if let Some(continuous) = symmetries
        .and_then(|s| s.get("continuous"))
        .and_then(|c| c.as_array())
    {
        for (i, c) in continuous.iter().enumerate() {
            object_at(Some(c), &format!("object.symmetries.continuous[{i}]"))?;
        }
    }
    let mesh = object.and_then(|o| o.get("mesh"));
    object_at(mesh, "object.mesh")?;
    object_at(object.and_then(|o| o.get("sample")), "object.sample")?;
    if let Some(occluders) = doc.get("occluders").and_then(|o| o.as_array()) {
        for (i, o) in occluders.iter().enumerate() {
            object_at(Some(o), &format!("occluders[{i}]"))?;
            object_at(o.get("mesh"), &format!("occluders[{i}].mesh"))?;
            object_at(o.get("plane"), &format!("occluders[{i}].plane"))?;
            pose_at(o.get("pose"), &format!("occluders[{i}].pose"))?;
        }
    }
    object_at(doc.get("visibility"), "visibility")?;
    pose_at(doc.get("current_view"), "current_view")?;
    candidate_shapes(doc.get("candidates"), "candidates")?;
    if let Some(inline) = doc.get("viewpoints").filter(|v| v.is_object()) {
        viewpoint_set_shapes(inline, "viewpoints.")?;
    }
    object_at(doc.get("cost"), "cost")
}

/// Whether [`check_version`] and [`object_shapes`] accept the document that read as `file`
/// with every struct from a JSON object (`crate::strict`): the version is one this build
/// reads, and an inline `viewpoints`, kept as a JSON value, has objects where its structs go.
pub(crate) fn object_shapes_pass(file: &SceneFile) -> bool {
    (1..=NEWEST_SCENE_FORMAT_VERSION).contains(&file.version)
        && file
            .viewpoints
            .as_ref()
            .filter(|v| v.is_object())
            .is_none_or(|inline| viewpoint_set_shapes(inline, "viewpoints.").is_ok())
}

fn finite(path: &str, value: f64) -> Result<f64, SceneError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(field(path, format!("not finite ({value})")))
    }
}

fn non_negative(path: &str, value: f64) -> Result<f64, SceneError> {
    finite(path, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(field(path, format!("must be non-negative, got {value}")))
    }
}

/// Three finite numbers; `path` (built only on error: a scene has tens of thousands
/// of these) names the array.
pub(crate) fn finite3(path: impl Fn() -> String, v: &[f64; 3]) -> Result<Vector3<f64>, SceneError> {
    for (i, &x) in v.iter().enumerate() {
        if !x.is_finite() {
            finite(&format!("{}[{i}]", path()), x)?;
        }
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// Where a version-2 scene's `viewpoints` file reference resolves: the scene
/// file's folder, or nowhere (a scene given as text).
pub(crate) type BaseDir<'a> = Option<&'a Path>;

pub(crate) fn scene(file: SceneFile, base_dir: BaseDir<'_>) -> Result<Scene, SceneError> {
    let version = check_version(Some(&serde_json::Value::from(file.version)))?;
    let (camera, candidates) = match (version, &file.viewpoints) {
        (1, Some(_)) => {
            return Err(field(
                "viewpoints",
                "needs scene format version 2 (this file says version 1)",
            ));
        }
        (_, None) => {
            // Version 1 reports these in field order, as serde did; version 2 first
            // says that the candidate half is missing.
            let missing_candidates = || {
                field(
                    ".",
                    if version == 1 {
                        "missing field `candidates`"
                    } else {
                        "missing field `candidates` (or `viewpoints`)"
                    },
                )
            };
            if version > 1 && file.candidates.is_none() {
                return Err(missing_candidates());
            }
            let camera = file
                .camera
                .as_ref()
                .ok_or_else(|| field(".", "missing field `camera`"))?;
            let candidates = file.candidates.ok_or_else(missing_candidates)?;
            (
                self::camera(camera)?,
                self::candidates(candidates, "candidates")?,
            )
        }
        (_, Some(viewpoints)) => {
            if file.candidates.is_some() {
                return Err(field(
                    "viewpoints",
                    "give either `candidates` or `viewpoints`, not both",
                ));
            }
            let set = viewpoints_of(viewpoints, base_dir)?;
            if let Some(own) = &file.camera
                && self::camera(own)? != set.camera
            {
                return Err(field(
                    "camera",
                    "differs from the viewpoint set's camera; give the camera once",
                ));
            }
            (set.camera, set.candidates)
        }
    };
    if version == 1 {
        let version_2_fields = [
            ("object.hypotheses", file.object.hypotheses.is_some()),
            ("object.symmetries", file.object.symmetries.is_some()),
            ("object.mesh", file.object.mesh.is_some()),
            ("object.sample", file.object.sample.is_some()),
            ("occluders", file.occluders.is_some()),
            ("visibility", file.visibility.is_some()),
        ];
        if let Some((name, _)) = version_2_fields.iter().find(|(_, given)| *given) {
            return Err(field(
                *name,
                "needs scene format version 2 (this file says version 1)",
            ));
        }
    }
    let object = object(&file.object, base_dir)?;
    let occluders = match &file.occluders {
        Some(files) => geometry::occluders(files, base_dir)?,
        None => Vec::new(),
    };
    let self_occlusion = file.visibility.and_then(|v| v.self_occlusion);
    let current_view = file
        .current_view
        .as_ref()
        .map(|p| pose(p, "current_view"))
        .transpose()?;
    let lambda = match file.lambda {
        Some(l) => non_negative("lambda", l)?,
        None => 0.0,
    };
    let cost = cost(file.cost.as_ref())?;
    Ok(Scene {
        camera,
        object,
        current_view,
        candidates,
        lambda,
        cost,
        occluders,
        self_occlusion,
    })
}

/// Where a file reference `name` at field `path` resolves: itself when absolute, else
/// against the scene file's folder; a scene given as text has none, and says so.
pub(crate) fn resolve_reference(
    name: &str,
    base_dir: BaseDir<'_>,
    path: &str,
) -> Result<PathBuf, SceneError> {
    let reference = Path::new(name);
    match base_dir {
        _ if reference.is_absolute() => Ok(reference.to_path_buf()),
        Some(dir) => Ok(dir.join(reference)),
        None => Err(field(
            path,
            format!(
                "{name:?} is a file reference, which resolves against the scene file's \
                 folder; read the scene from its file (Scene::from_path)"
            ),
        )),
    }
}

/// A version-2 scene's `viewpoints`: a file name (resolved against `base_dir`)
/// or an inline viewpoint set. Errors inside an inline set have paths under
/// `viewpoints.`; errors in a referenced file name the file.
fn viewpoints_of(
    value: &serde_json::Value,
    base_dir: BaseDir<'_>,
) -> Result<ViewpointSet, SceneError> {
    match value {
        serde_json::Value::String(name) => {
            let path = resolve_reference(name, base_dir, "viewpoints")?;
            let text = std::fs::read_to_string(&path)
                .map_err(|e| field("viewpoints", format!("cannot read {}: {e}", path.display())))?;
            ViewpointSet::from_json_str(&text)
                .map_err(|e| field("viewpoints", format!("in {}: {e}", path.display())))
        }
        serde_json::Value::Object(_) => {
            let file: ViewpointSetFile = serde_path_to_error::deserialize(value).map_err(|e| {
                let path = e.path().to_string();
                field(format!("viewpoints.{path}"), e.into_inner().to_string())
            })?;
            viewpoint_set(file, "viewpoints.")
        }
        other => Err(field(
            "viewpoints",
            format!(
                "invalid type: {}, expected a viewpoint-set file name or object",
                kind(other)
            ),
        )),
    }
}

/// Validates a viewpoint-set document; paths are prefixed with `prefix`.
pub(crate) fn viewpoint_set(
    file: ViewpointSetFile,
    prefix: &str,
) -> Result<ViewpointSet, SceneError> {
    if file.version != VIEWPOINT_SET_FORMAT_VERSION {
        return Err(field(
            format!("{prefix}version"),
            format!(
                "unsupported version {} (this build reads viewpoint-set format version {VIEWPOINT_SET_FORMAT_VERSION})",
                file.version
            ),
        ));
    }
    let camera = self::camera(&file.camera).map_err(|e| prefixed(e, prefix))?;
    let candidates = candidates(file.candidates, &format!("{prefix}candidates"))?;
    Ok(ViewpointSet { camera, candidates })
}

/// The same error with `prefix` before its path.
fn prefixed(err: SceneError, prefix: &str) -> SceneError {
    match err {
        SceneError::Field { path, reason } => field(format!("{prefix}{path}"), reason),
        other => other,
    }
}

fn camera(file: &CameraFile) -> Result<SceneCamera, SceneError> {
    let (model, noise) = file.to_camera().map_err(camera_error)?;
    Ok(SceneCamera { model, noise })
}

/// A camera-crate error as a scene error at `camera.<its path>`.
pub(crate) fn camera_error(err: camera::CameraError) -> SceneError {
    match err {
        camera::CameraError::InvalidField { path, reason } => {
            field(format!("camera.{path}"), reason)
        }
        other => field("camera", other.to_string()),
    }
}

fn object(file: &ObjectFile, base_dir: BaseDir<'_>) -> Result<SceneObject, SceneError> {
    let (belief, hypotheses) = object_belief(file)?;
    let mesh = file
        .mesh
        .as_ref()
        .map(|m| geometry::mesh_of(m, "object.mesh", base_dir))
        .transpose()?;
    let sample = file
        .sample
        .as_ref()
        .map(|s| geometry::sample_of(s, "object.sample"))
        .transpose()?;
    let points = match (&file.points, &sample, &mesh) {
        (Some(_), Some(_), _) => {
            return Err(field(
                "object.sample",
                "give either `points` or `sample`, not both",
            ));
        }
        (None, Some(_), None) => {
            return Err(field(
                "object.sample",
                "needs `object.mesh` to sample the points from",
            ));
        }
        (None, None, Some(_)) => {
            return Err(field(
                "object",
                "missing field `points` (with `mesh`, give `points` or `sample`)",
            ));
        }
        (None, None, None) => return Err(field("object", "missing field `points`")),
        (Some(points), None, _) => points,
        (None, Some(sampling), Some(m)) => {
            if file.normals.is_some() {
                return Err(field(
                    "object.normals",
                    "sampled points bring their own outward normals: give `normals` only with `points`",
                ));
            }
            let (points_object, normals_object) = sampling.sample(m.mesh());
            return Ok(SceneObject {
                belief,
                hypotheses,
                points_object,
                normals_object: Some(normals_object),
                symmetries: object_symmetries(file)?,
                mesh,
                sample,
            });
        }
    };
    if points.is_empty() {
        return Err(field(
            "object.points",
            "no points: at least one object point is needed",
        ));
    }
    let mut points_object = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        points_object.push(Point3::from(finite3(|| format!("object.points[{i}]"), p)?));
    }
    let normals_object = match &file.normals {
        None => None,
        Some(normals) => {
            if normals.len() != points.len() {
                return Err(field(
                    "object.normals",
                    format!(
                        "{} normals for {} points (give one normal per point, or none)",
                        normals.len(),
                        points.len()
                    ),
                ));
            }
            let mut out = Vec::with_capacity(normals.len());
            for (i, n) in normals.iter().enumerate() {
                let path = || format!("object.normals[{i}]");
                let n = finite3(path, n)?;
                let norm = scaled_norm(&n);
                if norm < super::MIN_NORMAL_NORM {
                    return Err(field(path(), format!("zero-length normal (norm {norm:e})")));
                }
                // Already-unit normals are kept bit-exact so files round-trip.
                out.push(if (norm - 1.0).abs() <= UNIT_KEEP_TOL {
                    n
                } else {
                    unit(&n)
                });
            }
            Some(out)
        }
    };
    Ok(SceneObject {
        belief,
        hypotheses,
        points_object,
        normals_object,
        symmetries: object_symmetries(file)?,
        mesh,
        sample,
    })
}

/// `object.pose` and `object.covariance`, or version 2's `object.hypotheses` in their
/// place: the belief (the heaviest hypothesis's) and the hypotheses, weights normalised.
fn object_belief(file: &ObjectFile) -> Result<(PoseGaussian, Option<PoseHypotheses>), SceneError> {
    belief_or_hypotheses(
        file.pose.as_ref(),
        file.covariance.as_ref(),
        file.hypotheses.as_deref(),
        "object",
    )
}

/// A `pose` and `covariance`, or `hypotheses` in their place (a scene's object, `at` =
/// `"object"`, or a belief file, `at` = `"."`): the belief (the heaviest hypothesis's) and
/// the hypotheses, weights normalised. Paths are `{at}.pose`, `{at}.hypotheses[i].weight`...
pub(crate) fn belief_or_hypotheses(
    pose_file: Option<&PoseFile>,
    covariance: Option<&[[f64; 6]; 6]>,
    hypotheses: Option<&[HypothesisFile]>,
    at: &str,
) -> Result<(PoseGaussian, Option<PoseHypotheses>), SceneError> {
    let path = |name: &str| {
        if at == "." {
            name.to_owned()
        } else {
            format!("{at}.{name}")
        }
    };
    match (pose_file, covariance, hypotheses) {
        (Some(p), Some(c), None) => {
            let t_world_object = pose(p, &path("pose"))?;
            Ok((belief(t_world_object, c, &path("covariance"))?, None))
        }
        (None, None, Some(entries)) => {
            if entries.is_empty() {
                return Err(field(
                    path("hypotheses"),
                    "is empty: give at least one hypothesis",
                ));
            }
            let mut list = Vec::with_capacity(entries.len());
            for (i, h) in entries.iter().enumerate() {
                let entry = |name: &str| path(&format!("hypotheses[{i}].{name}"));
                if !(h.weight.is_finite() && h.weight >= 0.0) {
                    return Err(field(
                        entry("weight"),
                        format!("must be finite and non-negative, got {}", h.weight),
                    ));
                }
                let t_world_object = pose(&h.pose, &entry("pose"))?;
                list.push(PoseHypothesis {
                    weight: h.weight,
                    belief: belief(t_world_object, &h.covariance, &entry("covariance"))?,
                });
            }
            let set = PoseHypotheses::try_new(list)
                .map_err(|e| field(path("hypotheses"), e.to_string()))?;
            let dominant = set.hypotheses()[set.dominant()].belief;
            Ok((dominant, Some(set)))
        }
        (_, _, Some(_)) => Err(field(
            path("hypotheses"),
            "give either `pose` and `covariance` or `hypotheses`, not both",
        )),
        (None, _, None) => Err(field(at, "missing field `pose`")),
        (Some(_), None, None) => Err(field(at, "missing field `covariance`")),
    }
}

fn object_symmetries(file: &ObjectFile) -> Result<ObjectSymmetries, SceneError> {
    match &file.symmetries {
        None => Ok(ObjectSymmetries::none()),
        Some(s) => symmetries(s, "object.symmetries"),
    }
}

/// Largest deviation of a discrete symmetry's bottom row from `[0, 0, 0, 1]` (the rigidity
/// tolerance of the rotation block, `FILE_ROTATION_MATRIX_TOLERANCE`, is the same 1e-6).
const HOMOGENEOUS_ROW_TOL: f64 = 1e-6;

/// `object.symmetries` (also BOP's `models_info.json` entries, converted to metres, with
/// their own `path`): axes finite and non-zero, discrete symmetries rigid to 1e-6, axes
/// that a bounded object can have together.
pub(crate) fn symmetries(
    file: &SymmetriesFile,
    path: &str,
) -> Result<ObjectSymmetries, SceneError> {
    let mut continuous = Vec::with_capacity(file.continuous.len());
    for (i, c) in file.continuous.iter().enumerate() {
        let at = format!("{path}.continuous[{i}]");
        let axis = finite3(|| format!("{at}.axis"), &c.axis)?;
        let offset = match &c.offset {
            Some(o) => finite3(|| format!("{at}.offset"), o)?,
            None => Vector3::zeros(),
        };
        continuous.push(
            ContinuousSymmetry::try_new(axis, offset).map_err(|e| match e {
                FisherError::InvalidSymmetry {
                    field: f, reason, ..
                } => field(format!("{at}.{f}"), reason),
                other => field(at.clone(), other.to_string()),
            })?,
        );
    }
    let mut discrete = Vec::with_capacity(file.discrete.len());
    for (i, m) in file.discrete.iter().enumerate() {
        discrete.push(rigid(m, &format!("{path}.discrete[{i}]"))?);
    }
    ObjectSymmetries::try_new(continuous, discrete).map_err(|e| match e {
        FisherError::IncompatibleSymmetries { index, reason } => {
            field(format!("{path}.continuous[{index}]"), reason)
        }
        other => field(path, other.to_string()),
    })
}

/// A row-major 4×4 `T_object_object'` as a rigid transform: finite, bottom row `[0, 0, 0, 1]`
/// and an orthonormal rotation block with determinant +1, each to 1e-6.
pub(crate) fn rigid(m: &[[f64; 4]; 4], path: &str) -> Result<Se3, SceneError> {
    for (r, row) in m.iter().enumerate() {
        for (c, &x) in row.iter().enumerate() {
            finite(&format!("{path}[{r}][{c}]"), x)?;
        }
    }
    for (c, want) in [0.0, 0.0, 0.0, 1.0].iter().enumerate() {
        let got = m[3][c];
        if (got - want).abs() > HOMOGENEOUS_ROW_TOL {
            return Err(field(
                format!("{path}[3][{c}]"),
                format!(
                    "not a rigid transform: the bottom row must be [0, 0, 0, 1] (to {HOMOGENEOUS_ROW_TOL:e}), got {got} here"
                ),
            ));
        }
    }
    let r = nalgebra::Matrix3::from_fn(|i, j| m[i][j]);
    let rotation = So3::try_from_matrix_within(&r, FILE_ROTATION_MATRIX_TOLERANCE)
        .map_err(|e| field(path, format!("not a rigid transform: {e}")))?;
    Ok(Se3::from_parts(
        rotation,
        Vector3::new(m[0][3], m[1][3], m[2][3]),
    ))
}

/// The Euclidean norm of `v` without overflow or underflow: the squares are summed after
/// scaling by the largest magnitude, so a normal written as `[1e308, 0, 0]` has norm 1e308
/// (the plain sum of squares is infinite) and `[1e-200, 0, 0]` has norm 1e-200 (not 0).
pub(crate) fn scaled_norm(v: &Vector3<f64>) -> f64 {
    let scale = v.amax();
    if scale == 0.0 {
        return 0.0;
    }
    (v / scale).norm() * scale
}

/// `v` scaled to unit length, through [`scaled_norm`]'s scaling (`v` finite, not zero).
fn unit(v: &Vector3<f64>) -> Vector3<f64> {
    let scaled = v / v.amax();
    scaled / scaled.norm()
}

/// The pose belief: pose-belief checks symmetry (naming the entry) and
/// positive definiteness (naming the Cholesky pivot); this adds the path.
pub(crate) fn belief(
    t_world_object: Se3,
    rows: &[[f64; 6]; 6],
    path: &str,
) -> Result<PoseGaussian, SceneError> {
    for (i, row) in rows.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            finite(&format!("{path}[{i}][{j}]"), x)?;
        }
    }
    PoseGaussian::try_new(t_world_object, matrix6_from_json(rows)).map_err(|e| match e {
        PoseError::NotSymmetric { row, col, .. } => {
            field(format!("{path}[{row}][{col}]"), e.to_string())
        }
        other => field(path, other.to_string()),
    })
}

/// The candidates, their ids moved into the scene (a copy of each would cost an
/// allocation per candidate). Problems are reported in file order, as one pass would.
fn candidates(files: Vec<CandidateFile>, path: &str) -> Result<Vec<SceneCandidate>, SceneError> {
    if files.is_empty() {
        return Err(field(path, "empty: at least one candidate view is needed"));
    }
    // Candidates before the first bad id are checked (a pose there fails first), then
    // that id's error is the answer.
    let (stop, id_error) = match first_id_error(&files, path) {
        Some((at, e)) => (at, Some(e)),
        None => (files.len(), None),
    };
    let mut out = Vec::with_capacity(stop);
    for (i, c) in files.into_iter().take(stop).enumerate() {
        let t_world_camera = pose_in(&c.pose, || format!("{path}[{i}].pose"))?;
        out.push(SceneCandidate {
            id: c.id,
            t_world_camera,
        });
    }
    match id_error {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// The index and error of the first candidate whose id is empty or used before.
fn first_id_error(files: &[CandidateFile], path: &str) -> Option<(usize, SceneError)> {
    let mut first_use: HashMap<&str, usize> = HashMap::with_capacity(files.len());
    for (i, c) in files.iter().enumerate() {
        let id_path = || format!("{path}[{i}].id");
        if c.id.trim().is_empty() {
            return Some((i, field(id_path(), "empty id")));
        }
        // One hash per id: the entry either is new or names the first use.
        match first_use.entry(&c.id) {
            Entry::Occupied(first) => {
                let why = format!(
                    "duplicate id {:?} (first used by {path}[{}])",
                    c.id,
                    first.get()
                );
                return Some((i, field(id_path(), why)));
            }
            Entry::Vacant(entry) => {
                entry.insert(i);
            }
        }
    }
    None
}

fn cost(file: Option<&CostFile>) -> Result<SceneCost, SceneError> {
    let Some(file) = file else {
        return Ok(SceneCost::default());
    };
    Ok(SceneCost {
        translation_weight: match file.translation_weight {
            Some(w) => non_negative("cost.translation_weight", w)?,
            None => DEFAULT_TRANSLATION_WEIGHT,
        },
        rotation_weight: match file.rotation_weight {
            Some(w) => non_negative("cost.rotation_weight", w)?,
            None => DEFAULT_ROTATION_WEIGHT,
        },
    })
}

/// A pose `T_world_X` from its file form, through pose-belief's checks
/// (unit quaternion within 1e-6, orthonormal rotation with det +1, exactly
/// one of the two); the error names the sub-field at fault.
pub(crate) fn pose(file: &PoseFile, path: &str) -> Result<Se3, SceneError> {
    pose_in(file, || path.to_owned())
}

/// [`pose`] with its path built only on error.
fn pose_in(file: &PoseFile, path: impl Fn() -> String) -> Result<Se3, SceneError> {
    finite3(|| format!("{}.translation", path()), &file.translation)?;
    Se3::try_from(*file).map_err(|e| {
        let sub = match &e {
            PoseError::RotationFieldCount { .. } => "",
            PoseError::NotARotation { .. } => ".rotation",
            PoseError::NonFinite { .. } if file.rotation.is_some() => ".rotation",
            _ if file.quaternion.is_some() => ".quaternion",
            _ => "",
        };
        field(format!("{}{sub}", path()), e.to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norms_neither_overflow_nor_underflow() {
        approx::assert_relative_eq!(scaled_norm(&Vector3::new(1e308, 0.0, 0.0)), 1e308);
        approx::assert_relative_eq!(
            scaled_norm(&Vector3::new(3e-200, 4e-200, 0.0)),
            5e-200,
            max_relative = 1e-15
        );
        assert_eq!(scaled_norm(&Vector3::zeros()), 0.0);
        let u = unit(&Vector3::new(1e308, 1e308, 0.0));
        approx::assert_relative_eq!(u.x, std::f64::consts::FRAC_1_SQRT_2, max_relative = 1e-15);
        approx::assert_relative_eq!(u.norm(), 1.0, max_relative = 1e-15);
    }
}
