//! Stopping rules and policies written as text or JSON: the `--policy` and `--stop`
//! grammar of the `nbv` command, stop-rule files and gripper poses.
//!
//! [`parse_policy`] and [`parse_stop`] read the command line's `--policy` and `--stop`
//! values (with [`parse_stop_in_gripper`] when a gripper frame is given,
//! [`parse_gripper_pose`] for its pose and [`parse_stop_json`] for a rule file). Every rule
//! goes through the validated `try_` constructors of `nbv_active::stopping`.

use nalgebra::{Matrix6, Vector6};
use nbv_active::policy::PolicySpec;
use nbv_active::stopping::checked;
use nbv_active::stopping::{
    DirectionGroup, DirectionStdRule, IntervalKind, MonteCarloSettings, PoseErrorRule, PoseMetric,
    StoppingRule, SuccessEstimator, SuccessRegion, SuccessRule, d_gripper_d_object,
};
use pose_belief::Se3;
use serde::Deserialize;

use crate::SceneError;
use crate::scene::check::ARRAY_QUATERNION_WHY;

fn bad(parameter: &'static str, reason: impl Into<String>) -> SceneError {
    SceneError::InvalidParameter {
        parameter,
        reason: reason.into(),
    }
}

fn number(parameter: &'static str, s: &str) -> Result<f64, SceneError> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(parameter, format!("`{s}` is not a finite number")))
}

/// A finite number that must be positive, `what` in `part` of a rule.
fn positive(parameter: &'static str, part: &str, what: &str, s: &str) -> Result<f64, SceneError> {
    let v = number(parameter, s)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(bad(
            parameter,
            format!("`{}`: {what} must be positive, got {v}", part.trim()),
        ))
    }
}

/// Parses `--policy`: `greedy`, `gain-cost:LAMBDA`, `random`, or `fixed:ID,ID,...`.
///
/// `LAMBDA` obeys a scene's rule (finite, non-negative). Whether the ids of `fixed:` name
/// views is checked against the scene ([`PolicySpec::check`]).
///
/// ```
/// use nbv_active::policy::PolicySpec;
/// use nbv_scene::rules::parse_policy;
/// assert_eq!(parse_policy("greedy")?, PolicySpec::InformationGreedy);
/// assert_eq!(parse_policy("gain-cost:0.5")?, PolicySpec::GainMinusCost { lambda: 0.5 });
/// assert_eq!(parse_policy("fixed:a,b")?, PolicySpec::FixedSequence { ids: vec!["a".into(), "b".into()] });
/// assert!(parse_policy("best").is_err());
/// assert_eq!(
///     parse_policy("gain-cost:-1").unwrap_err().to_string(),
///     "--policy: `gain-cost:-1`: lambda must be non-negative (as a scene's), got -1"
/// );
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_policy(s: &str) -> Result<PolicySpec, SceneError> {
    const P: &str = "--policy";
    let (head, tail) = s.split_once(':').unwrap_or((s, ""));
    match head {
        "greedy" | "information-greedy" => Ok(PolicySpec::InformationGreedy),
        "random" => Ok(PolicySpec::Random),
        "gain-cost" => {
            let lambda = number(P, tail)?;
            nbv::cost::validate_lambda(lambda).map_err(|_| {
                bad(
                    P,
                    format!("`{s}`: lambda must be non-negative (as a scene's), got {lambda}"),
                )
            })?;
            Ok(PolicySpec::GainMinusCost { lambda })
        }
        "fixed" => {
            let ids: Vec<String> = tail
                .split(',')
                .map(str::trim)
                .filter(|t| !t.is_empty())
                .map(str::to_owned)
                .collect();
            if ids.is_empty() {
                return Err(bad(P, "`fixed:` needs a comma-separated list of view ids"));
            }
            Ok(PolicySpec::FixedSequence { ids })
        }
        _ => Err(bad(
            P,
            format!(
                "unknown policy `{s}` (use greedy, gain-cost:LAMBDA, random or fixed:ID,ID,...)"
            ),
        )),
    }
}

/// Belief samples of a `mssd:` or `adds:` rule when the text does not say.
pub const DEFAULT_POSE_ERROR_SAMPLES: u64 = 400;

/// Seed of the sample stream of a `mssd:` or `adds:` rule (fixed, so a run repeats).
const POSE_ERROR_SEED: u64 = 13;

/// Confidence of the Wilson interval of a `mssd:` or `adds:` rule.
const POSE_ERROR_CONFIDENCE: f64 = 0.95;

/// Parses `--stop`: one or more of `views:N`, `cost:C`, `std:T_M,R_RAD` (every translation
/// std ≤ `T_M` metres and every rotation std ≤ `R_RAD`), `psucc:RHO:H1,...,H6` (Gaussian lower
/// bound of P(|ξ_i| ≤ H_i for all i) ≥ RHO, box in the object tangent),
/// `mssd:TAU_M:RHO[:SAMPLES]` and `adds:TAU_M:RHO[:SAMPLES]` (the lower end of the 95 % Wilson
/// interval of P(MSSD ≤ TAU_M), or of P(ADD-S ≤ TAU_M), over SAMPLES seeded belief draws,
/// default [`DEFAULT_POSE_ERROR_SAMPLES`], at least RHO; symmetry-aware with the scene's
/// `object.symmetries`), joined by `+` (stop when any holds). Same as
/// [`parse_stop_in_gripper`] without a gripper.
///
/// ```
/// use nbv_scene::rules::parse_stop;
/// use nbv_active::stopping::StoppingRule;
/// assert_eq!(parse_stop("views:5")?, StoppingRule::MaxViews { views: 5 });
/// let r = parse_stop("std:0.001,0.01+views:10")?;
/// assert!(matches!(r, StoppingRule::AnyOf { ref rules } if rules.len() == 2));
/// assert!(parse_stop("psucc:0.9:0.002,0.002,0.002,0.02,0.02,0.02").is_ok());
/// assert!(parse_stop("views:x").is_err());
/// let StoppingRule::PoseError(mssd) = parse_stop("mssd:0.005:0.9")? else { panic!("not mssd") };
/// assert_eq!(mssd.monte_carlo.samples, nbv_scene::rules::DEFAULT_POSE_ERROR_SAMPLES);
/// assert!(parse_stop("adds:0.002:0.95:500").is_ok());
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_stop(s: &str) -> Result<StoppingRule, SceneError> {
    parse_stop_in_gripper(s, None)
}

/// Parses `--stop` (syntax as in [`parse_stop`]) with the task frame of a gripper fixed at
/// `t_object_gripper` on the object, when given: the `psucc` box half-widths are then the
/// gripper's own tangent error (translation along the gripper's axes, metres, then rotation
/// about them, radians) and `std` bounds the standard deviations along the gripper's axes.
/// The object tangent covariance is mapped with $\mathrm{Ad}(T_{og}^{-1})$
/// ([`d_gripper_d_object`]). Every rule goes through the validated `try_` constructors.
///
/// ```
/// use nalgebra::Vector3;
/// use nbv_scene::rules::parse_stop_in_gripper;
/// use nbv_active::stopping::{StoppingRule, SuccessRegion};
/// use pose_belief::Se3;
/// let t_og = Se3::from_translation(Vector3::new(0.0, 0.0, 0.08));
/// let r = parse_stop_in_gripper("psucc:0.9:0.001,0.001,0.001,0.01,0.01,0.01", Some(&t_og))?;
/// let StoppingRule::SuccessProbability(rule) = r else { panic!("not psucc") };
/// let SuccessRegion::Box { d_box_d_xi, .. } = rule.region else { panic!("not a box") };
/// // Object roll moves the gripper 8 cm above it sideways: d ρ_y / d φ_x = −0.08.
/// approx::assert_relative_eq!(d_box_d_xi[(1, 3)], -0.08, epsilon = 1e-15);
/// assert!(parse_stop_in_gripper("psucc:1.5:1,1,1,1,1,1", Some(&t_og)).is_err());
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_stop_in_gripper(
    s: &str,
    t_object_gripper: Option<&Se3>,
) -> Result<StoppingRule, SceneError> {
    const P: &str = "--stop";
    let d_task_d_xi = t_object_gripper.map_or_else(Matrix6::identity, d_gripper_d_object);
    let mut rules = Vec::new();
    for part in s.split('+') {
        let (head, tail) = part.trim().split_once(':').unwrap_or((part.trim(), ""));
        rules.push(match head {
            "views" => StoppingRule::MaxViews {
                views: tail
                    .trim()
                    .parse()
                    .map_err(|_| bad(P, format!("`views:{tail}` needs a whole number")))?,
            },
            "cost" => StoppingRule::try_max_cost(positive(P, part, "the budget", tail)?)?,
            "std" => {
                let (t, r) = tail
                    .split_once(',')
                    .ok_or_else(|| bad(P, "`std:` needs TRANSLATION_M,ROTATION_RAD"))?;
                let (t, r) = (
                    positive(P, part, "the translation threshold", t)?,
                    positive(P, part, "the rotation threshold", r)?,
                );
                let unit = |i: usize| Vector6::from_fn(|r, _| if r == i { 1.0 } else { 0.0 });
                let translation: Vec<_> = (0..3).map(unit).collect();
                let rotation: Vec<_> = (3..6).map(unit).collect();
                let groups = vec![
                    DirectionGroup::gripper_axes("translation", &d_task_d_xi, &translation, t)?,
                    DirectionGroup::gripper_axes("rotation", &d_task_d_xi, &rotation, r)?,
                ];
                StoppingRule::DirectionStd(DirectionStdRule::try_new(groups)?)
            }
            "psucc" => {
                let (rho, widths) = tail
                    .split_once(':')
                    .ok_or_else(|| bad(P, "`psucc:` needs RHO:H1,...,H6"))?;
                let h: Vec<f64> = widths
                    .split(',')
                    .map(|w| number(P, w))
                    .collect::<Result<_, _>>()?;
                if h.len() != 6 {
                    return Err(bad(
                        P,
                        format!("`psucc:` needs 6 half-widths, got {}", h.len()),
                    ));
                }
                if let Some((i, w)) = h.iter().enumerate().find(|(_, w)| **w <= 0.0) {
                    return Err(bad(
                        P,
                        format!("`{part}`: half-width H{} must be positive, got {w}", i + 1),
                    ));
                }
                let rho = number(P, rho)?;
                if !(rho > 0.0 && rho < 1.0) {
                    return Err(bad(
                        P,
                        format!("`{part}`: RHO must lie strictly between 0 and 1, got {rho}"),
                    ));
                }
                StoppingRule::SuccessProbability(Box::new(SuccessRule::try_new(
                    SuccessRegion::try_box(d_task_d_xi, Vector6::from_column_slice(&h))?,
                    rho,
                    SuccessEstimator::GaussianLowerBound,
                )?))
            }
            "mssd" | "adds" => {
                let metric = if head == "mssd" {
                    PoseMetric::Mssd
                } else {
                    PoseMetric::AddS
                };
                let fields: Vec<&str> = tail.split(':').collect();
                if !(2..=3).contains(&fields.len()) {
                    return Err(bad(P, format!("`{head}:` needs TAU_M:RHO[:SAMPLES]")));
                }
                let tau = positive(P, part, "TAU_M", fields[0])?;
                let rho = number(P, fields[1])?;
                if !(rho > 0.0 && rho < 1.0) {
                    return Err(bad(
                        P,
                        format!("`{part}`: RHO must lie strictly between 0 and 1, got {rho}"),
                    ));
                }
                let samples = match fields.get(2) {
                    None => DEFAULT_POSE_ERROR_SAMPLES,
                    Some(n) => n.trim().parse().ok().filter(|n| *n > 0).ok_or_else(|| {
                        bad(P, format!("`{part}`: SAMPLES must be a positive whole number"))
                    })?,
                };
                let mc = MonteCarloSettings::try_new(
                    samples,
                    POSE_ERROR_SEED,
                    POSE_ERROR_CONFIDENCE,
                    IntervalKind::Wilson,
                )?;
                StoppingRule::PoseError(Box::new(PoseErrorRule::try_new(metric, tau, rho, mc)?))
            }
            _ => {
                return Err(bad(
                    P,
                    format!(
                        "unknown rule `{part}` (use views:N, cost:C, std:T,R, psucc:RHO:H1..H6, mssd:TAU:RHO or adds:TAU:RHO)"
                    ),
                ));
            }
        });
    }
    if rules.len() == 1 {
        Ok(rules.remove(0))
    } else {
        Ok(StoppingRule::try_any_of(rules)?)
    }
}

/// Parses a stopping rule from JSON (the serialised [`StoppingRule`], e.g. a file given to
/// `--stop-file`), through the same validated constructors as code; errors are
/// [`SceneError::Field`]s that name the place in the document (`.` for the document itself).
/// Serde reports no path or position inside a tagged value (a rule, a `region`, an
/// `estimator`), so such an error names the innermost tagged value that fails on its own
/// (`rules[1]`, `rules[0].estimator`) and, when one of its fields is wrong by itself, that
/// field (`rules[1].cost`, `monte_carlo.samples`); a check across fields names the value.
///
/// ```
/// use nbv_scene::rules::parse_stop_json;
/// use nbv_active::stopping::StoppingRule;
/// let r = parse_stop_json(r#"{"kind": "any_of", "rules": [{"kind": "max_views", "views": 4},
///                                                        {"kind": "max_cost", "cost": 2.5}]}"#)?;
/// assert_eq!(r.cost_budget(), Some(2.5));
/// let err = parse_stop_json(r#"{"kind": "max_cost", "cost": -1}"#).unwrap_err().to_string();
/// assert!(err.contains("max_cost cost"), "{err}");
/// let err = parse_stop_json(r#"{"kind": "any_of", "rules": [{"kind": "max_cost", "cost": -1}]}"#);
/// assert!(err.unwrap_err().to_string().starts_with("rules[0]: "));
/// let err = parse_stop_json(r#"{"kind": "max_cost", "cost": "2"}"#).unwrap_err().to_string();
/// assert!(err.starts_with("cost: invalid type: string"), "{err}");
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_stop_json(text: &str) -> Result<StoppingRule, SceneError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = match e.path().to_string() {
            p if p == "?" || p.is_empty() => ".".to_owned(),
            p => p,
        };
        let reason = e.into_inner().to_string();
        // Rules, regions and estimators are internally tagged (`"kind"`): serde buffers
        // such a value before it reads it, and an error inside it loses both the path
        // and the file position. The document is valid JSON then (a syntax error keeps
        // its position), so find the innermost tagged value that fails on its own. The
        // first value is re-read alone: trailing text after it is reported only once the
        // value has read, so the value's own error comes first.
        let first = || {
            let mut values = serde_json::Deserializer::from_str(text).into_iter();
            values.next().and_then(Result::ok)
        };
        if path == "."
            && let Some(value) = first()
        {
            return match innermost_failure(&value, String::new(), Tagged::Rule) {
                Some((path, reason)) => SceneError::Field {
                    path: if path.is_empty() {
                        ".".to_owned()
                    } else {
                        path
                    },
                    reason,
                },
                // The value reads once each repeated key keeps only its last value (as
                // a JSON object does); the tagged read saw every copy.
                None => SceneError::Field {
                    path,
                    reason: format!(
                        "{reason}; a key is repeated inside a rule, region or estimator \
                         (the document reads when each repeated key keeps its last value)"
                    ),
                },
            };
        }
        SceneError::Field { path, reason }
    })
}

/// The internally tagged types of a rule file.
#[derive(Debug, Clone, Copy)]
enum Tagged {
    Rule,
    Region,
    Estimator,
}

impl Tagged {
    /// Reads `value` as this type, or says why not.
    fn check(self, value: &serde_json::Value) -> Result<(), String> {
        let result = match self {
            Tagged::Rule => StoppingRule::deserialize(value).map(drop),
            Tagged::Region => SuccessRegion::deserialize(value).map(drop),
            Tagged::Estimator => SuccessEstimator::deserialize(value).map(drop),
        };
        result.map_err(|e| e.to_string())
    }

    /// The tagged values directly inside `value` (a value of this type), with their
    /// paths relative to it.
    fn children(self, value: &serde_json::Value) -> Vec<(String, &serde_json::Value, Tagged)> {
        let kind = value.get("kind").and_then(serde_json::Value::as_str);
        match (self, kind) {
            (Tagged::Rule, Some("any_of")) => value
                .get("rules")
                .and_then(serde_json::Value::as_array)
                .map(|rules| {
                    let each = rules.iter().enumerate();
                    each.map(|(i, r)| (format!("rules[{i}]"), r, Tagged::Rule))
                        .collect()
                })
                .unwrap_or_default(),
            (Tagged::Rule, Some("success_probability")) => {
                [("region", Tagged::Region), ("estimator", Tagged::Estimator)]
                    .into_iter()
                    .filter_map(|(key, ty)| value.get(key).map(|v| (key.to_owned(), v, ty)))
                    .collect()
            }
            _ => Vec::new(),
        }
    }
}

/// The path (from `path`, `""` for the document) and error of the innermost tagged value
/// under `value` that fails to read on its own, or of `value` itself; `None` when it reads.
fn innermost_failure(
    value: &serde_json::Value,
    path: String,
    ty: Tagged,
) -> Option<(String, String)> {
    let reason = ty.check(value).err()?;
    for (key, child, child_ty) in ty.children(value) {
        let child_path = if path.is_empty() {
            key
        } else {
            format!("{path}.{key}")
        };
        if let Some(found) = innermost_failure(child, child_path, child_ty) {
            return Some(found);
        }
    }
    Some(match field_failure(ty, value) {
        Some((field, why)) if path.is_empty() => (field, why),
        Some((field, why)) => (format!("{path}.{field}"), why),
        None => (path, reason),
    })
}

/// Where inside a tagged value that fails (and whose tagged children read) the error lies:
/// the value without its `"kind"`, read as that kind's fields with the path tracked, gives
/// the field (`cost`, `groups[0]`, `monte_carlo.samples`) and its error. `None` when the
/// fields read on their own: the failure is then the kind itself or a check across fields
/// (`min_probability` of a success rule), which the value's own message names.
fn field_failure(ty: Tagged, value: &serde_json::Value) -> Option<(String, String)> {
    fn read<T: serde::de::DeserializeOwned>(
        fields: &serde_json::Value,
    ) -> Option<(String, String)> {
        let e = serde_path_to_error::deserialize::<_, T>(fields).err()?;
        let path = e.path().to_string();
        (!matches!(path.as_str(), "" | "." | "?")).then(|| (path, e.into_inner().to_string()))
    }
    let kind = match value.get("kind")? {
        serde_json::Value::String(kind) => kind.as_str(),
        other => {
            let why = format!("expected the kind's name, a string, got {other}");
            return Some(("kind".to_owned(), why));
        }
    };
    let mut fields = value.as_object()?.clone();
    fields.remove("kind");
    let fields = serde_json::Value::Object(fields);
    match (ty, kind) {
        (Tagged::Rule, "max_views") => read::<checked::MaxViewsFile>(&fields),
        (Tagged::Rule, "max_cost") => read::<checked::MaxCostFile>(&fields),
        (Tagged::Rule, "any_of") => read::<checked::AnyOfFile>(&fields),
        (Tagged::Rule, "direction_std") => read::<DirectionStdRule>(&fields),
        (Tagged::Rule, "success_probability") => read::<SuccessRule>(&fields),
        (Tagged::Rule, "pose_error") => read::<PoseErrorRule>(&fields),
        (Tagged::Estimator, "monte_carlo") => read::<MonteCarloSettings>(&fields),
        _ => None,
    }
}

/// Parses a gripper pose `T_object_gripper` written `TX,TY,TZ,QW,QX,QY,QZ`: translation in
/// metres, then a Hamilton unit quaternion, scalar first (the project's file convention;
/// the quaternion is checked and normalised as pose files are).
///
/// ```
/// use nbv_scene::rules::parse_gripper_pose;
/// let t = parse_gripper_pose("0,0,0.08, 0.7071068,0,0,0.7071068")?;
/// approx::assert_relative_eq!(t.translation().z, 0.08);
/// // 90° about z: the gripper's x axis is the object's y axis.
/// approx::assert_relative_eq!((t.rotation_matrix() * nalgebra::Vector3::x()).y, 1.0, epsilon = 1e-7);
/// assert!(parse_gripper_pose("0,0,0.08,2,0,0,0").is_err());
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_gripper_pose(s: &str) -> Result<Se3, SceneError> {
    const P: &str = "--gripper";
    let v: Vec<f64> = s
        .split(',')
        .map(|w| number(P, w))
        .collect::<Result<_, _>>()?;
    let [tx, ty, tz, w, x, y, z] = v[..] else {
        return Err(bad(
            P,
            format!("needs 7 numbers TX,TY,TZ,QW,QX,QY,QZ, got {}", v.len()),
        ));
    };
    let json = pose_belief::serde_types::PoseJson {
        translation: [tx, ty, tz],
        quaternion: Some(pose_belief::serde_types::QuaternionJson { w, x, y, z }),
        rotation: None,
    };
    Se3::try_from(json).map_err(|e| bad(P, e.to_string()))
}

/// Parses a pose file `T_a_b` (`--true-pose`, `--gripper-file`): an object with
/// `translation` (metres) and exactly one of `quaternion` (named fields `w`, `x`, `y`, `z`)
/// or `rotation` (row-major 3×3), as poses are written in scene files. Arrays are refused,
/// for the pose and for the quaternion: `[x, y, z, w]` (ROS) and `[w, x, y, z]` cannot be
/// told apart. Errors name the field.
///
/// ```
/// use nbv_scene::rules::parse_pose_json;
/// let t = parse_pose_json(r#"{"translation": [0, 0, 0.1], "quaternion": {"w": 0, "x": 1, "y": 0, "z": 0}}"#)?;
/// approx::assert_relative_eq!(t.translation().z, 0.1);
/// let err = parse_pose_json(r#"{"translation": [0, 0, 0.1], "quaternion": [0, 0, 0, 1]}"#).unwrap_err();
/// assert!(err.to_string().starts_with("quaternion: invalid type: sequence"), "{err}");
/// assert!(parse_pose_json("[[0, 0, 0.1], [1, 0, 0, 0]]").is_err());
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_pose_json(text: &str) -> Result<Se3, SceneError> {
    let field = |path: &str, reason: String| SceneError::Field {
        path: path.to_owned(),
        reason,
    };
    if let Ok(value) = serde_json::from_str::<serde_json::Value>(text) {
        if value.is_array() {
            return Err(field(
                ".",
                format!(
                    "invalid type: sequence, expected a pose object {{\"translation\": [x, y, z], \
                     \"quaternion\": {{\"w\": .., \"x\": .., \"y\": .., \"z\": ..}}}}; \
                     {ARRAY_QUATERNION_WHY}"
                ),
            ));
        }
        if value
            .get("quaternion")
            .is_some_and(serde_json::Value::is_array)
        {
            return Err(field(
                "quaternion",
                format!(
                    "invalid type: sequence, expected an object with named fields w, x, y, z; \
                     {ARRAY_QUATERNION_WHY}"
                ),
            ));
        }
    }
    let de = &mut serde_json::Deserializer::from_str(text);
    let file: pose_belief::serde_types::PoseJson =
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = match e.path().to_string() {
                p if p == "?" || p.is_empty() => ".".to_owned(),
                p => p,
            };
            field(&path, e.into_inner().to_string())
        })?;
    // The scene's pose check, which names the sub-field at fault (`quaternion`).
    crate::scene::check_pose(&file, "").map_err(|e| match e {
        SceneError::Field { path, reason } => {
            let path = path.trim_start_matches('.');
            field(if path.is_empty() { "." } else { path }, reason)
        }
        other => other,
    })
}
