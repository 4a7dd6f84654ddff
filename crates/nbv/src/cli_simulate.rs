//! The library side of `nbv simulate`: parsed inputs in, a serialisable report out.
//!
//! [`simulate_scene`] turns a [`Scene`] into a [`LoopScene`] (camera, points, candidates,
//! and the scene's motion cost, charged from wherever the camera is), runs [`run_simulation`] and returns
//! the per-trial step logs and summary. [`parse_policy`] and [`parse_stop`] read the command
//! line's `--policy` and `--stop` values (with [`parse_stop_in_gripper`] when a gripper frame
//! is given, [`parse_gripper_pose`] for its pose and [`parse_stop_json`] for a rule file);
//! [`format_table`] prints a report for people.

use std::fmt::Write as _;

use camera::{BrownConrady, Camera, Distortion, ObjectPoints, PinholeIntrinsics};
use nalgebra::{Matrix6, Vector6};
use pose_belief::Se3;

use crate::NbvError;
use crate::active::{CandidateView, PolicySpec};
use crate::cost::WeightedMotionCost;
use crate::scene::Scene;
use crate::simulate::{LoopScene, SimulationReport, SimulationSpec, TruthSpec, run_simulation};
use crate::stopping::{
    DirectionGroup, DirectionStdRule, StoppingRule, SuccessEstimator, SuccessRegion, SuccessRule,
    d_gripper_d_object,
};

/// Default hard cap on steps per trial.
pub const DEFAULT_MAX_STEPS: usize = 64;

/// Options of `nbv simulate` other than the scene and the true pose.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOptions {
    /// View-selection policy.
    pub policy: PolicySpec,
    /// Stopping rule.
    pub stop: StoppingRule,
    /// Master seed.
    pub seed: u64,
    /// Number of trials.
    pub trials: usize,
    /// Huber threshold, pixels.
    pub huber_px: Option<f64>,
    /// Whether views may repeat.
    pub allow_repeats: bool,
    /// Hard cap on steps per trial.
    pub max_steps: usize,
}

fn camera_error(source: camera::CameraError) -> NbvError {
    NbvError::CameraModel {
        context: "building the scene's camera and points",
        source,
    }
}

/// The loop's inputs from a scene file: candidates have no fixed cost, and each move costs the
/// scene's weighted motion cost (`cost.translation_weight`, `cost.rotation_weight`) from where
/// the camera is — the scene's `current_view` before the first view, then the last view taken.
///
/// ```
/// let json = r#"{
///   "version": 1,
///   "camera": {"intrinsics": {"fx": 600, "fy": 600, "cx": 320, "cy": 240, "width": 640, "height": 480},
///              "pixel_sigma": 1.0},
///   "object": {
///     "pose": {"translation": [0, 0, 0.6], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}},
///     "covariance": [[1e-4,0,0,0,0,0],[0,1e-4,0,0,0,0],[0,0,1e-4,0,0,0],
///                    [0,0,0,1e-3,0,0],[0,0,0,0,1e-3,0],[0,0,0,0,0,1e-3]],
///     "points": [[0.05, 0.0, 0.0], [0.0, 0.05, 0.0], [-0.05, 0.0, 0.01], [0.0, -0.05, 0.02]]
///   },
///   "candidates": [{"id": "v000", "pose": {"translation": [0.3, 0, 0],
///                   "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}}]
/// }"#;
/// let scene = nbv::scene::Scene::from_json_str(json)?;
/// let loop_scene = nbv::cli_simulate::loop_scene_from_scene(&scene)?;
/// assert_eq!(loop_scene.candidates.len(), 1);
/// approx::assert_relative_eq!(loop_scene.candidates[0].cost, 0.0);
/// // No current view in the file: the loop starts with no known camera pose.
/// assert!(loop_scene.t_world_camera_start.is_none());
/// assert!(loop_scene.motion_cost.is_some());
/// approx::assert_relative_eq!(loop_scene.sigma_px, 1.0);
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn loop_scene_from_scene(scene: &Scene) -> Result<LoopScene, NbvError> {
    let k = &scene.camera.intrinsics;
    let intrinsics = PinholeIntrinsics::try_new(k.fx, k.fy, k.cx, k.cy, k.width, k.height)
        .map_err(camera_error)?;
    let distortion = match scene.camera.distortion {
        None => Distortion::None,
        Some(d) => Distortion::BrownConrady(
            BrownConrady::try_new(d.k1, d.k2, d.p1, d.p2, d.k3).map_err(camera_error)?,
        ),
    };
    let camera =
        Camera::try_new(intrinsics, distortion, scene.camera.near_m).map_err(camera_error)?;
    let points = ObjectPoints::try_new(
        &scene.object.points_object,
        scene.object.normals_object.as_deref(),
    )
    .map_err(camera_error)?;
    let cost_model =
        WeightedMotionCost::new(scene.cost.translation_weight, scene.cost.rotation_weight)?;
    let candidates = scene
        .candidates
        .iter()
        .map(|c| CandidateView {
            id: c.id.clone(),
            t_world_camera: c.t_world_camera,
            cost: 0.0,
        })
        .collect();
    Ok(LoopScene {
        camera,
        points,
        candidates,
        prior: scene.object.belief,
        sigma_px: scene.camera.pixel_sigma_px,
        motion_cost: Some(cost_model),
        t_world_camera_start: scene.current_view,
    })
}

/// Runs `nbv simulate`: the loop on `scene`, `options.trials` times, with the given true pose
/// (every trial) or, without one, a fresh draw from the scene's belief per trial.
///
/// ```
/// use nbv::active::PolicySpec;
/// use nbv::cli_simulate::{SimulateOptions, parse_stop};
/// use nbv::simulate::{LoopScene, SimulationSpec, TruthSpec, run_simulation};
/// // (With a parsed `Scene`, call `simulate_scene(&scene, truth, &options, &mut |_| {})`.)
/// let options = SimulateOptions {
///     policy: PolicySpec::InformationGreedy, stop: parse_stop("views:2")?, seed: 3, trials: 2,
///     huber_px: None, allow_repeats: false, max_steps: 10,
/// };
/// assert_eq!(options.stop, nbv::stopping::StoppingRule::MaxViews { views: 2 });
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn simulate_scene(
    scene: &Scene,
    t_world_object_true: Option<Se3>,
    options: &SimulateOptions,
    on_trial: &mut dyn FnMut(usize),
) -> Result<SimulationReport, NbvError> {
    let loop_scene = loop_scene_from_scene(scene)?;
    let spec = SimulationSpec {
        policy: options.policy.clone(),
        stop: options.stop.clone(),
        truth: match t_world_object_true {
            Some(t) => TruthSpec::Fixed { t_world_object: t },
            None => TruthSpec::SampleFromPrior,
        },
        seed: options.seed,
        trials: options.trials,
        huber_px: options.huber_px,
        allow_repeats: options.allow_repeats,
        max_steps: options.max_steps,
    };
    run_simulation(&loop_scene, &spec, on_trial)
}

fn bad(parameter: &'static str, reason: impl Into<String>) -> NbvError {
    NbvError::InvalidParameter {
        parameter,
        reason: reason.into(),
    }
}

fn number(parameter: &'static str, s: &str) -> Result<f64, NbvError> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(parameter, format!("`{s}` is not a finite number")))
}

/// Parses `--policy`: `greedy`, `gain-cost:LAMBDA`, `random`, or `fixed:ID,ID,...`.
///
/// ```
/// use nbv::active::PolicySpec;
/// use nbv::cli_simulate::parse_policy;
/// assert_eq!(parse_policy("greedy")?, PolicySpec::InformationGreedy);
/// assert_eq!(parse_policy("gain-cost:0.5")?, PolicySpec::GainMinusCost { lambda: 0.5 });
/// assert_eq!(parse_policy("fixed:a,b")?, PolicySpec::FixedSequence { ids: vec!["a".into(), "b".into()] });
/// assert!(parse_policy("best").is_err());
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn parse_policy(s: &str) -> Result<PolicySpec, NbvError> {
    const P: &str = "--policy";
    let (head, tail) = s.split_once(':').unwrap_or((s, ""));
    match head {
        "greedy" | "information-greedy" => Ok(PolicySpec::InformationGreedy),
        "random" => Ok(PolicySpec::Random),
        "gain-cost" => Ok(PolicySpec::GainMinusCost {
            lambda: number(P, tail)?,
        }),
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

/// Parses `--stop`: one or more of `views:N`, `cost:C`, `std:T_M,R_RAD` (every translation
/// std ≤ `T_M` metres and every rotation std ≤ `R_RAD`), `psucc:RHO:H1,...,H6` (Gaussian lower
/// bound of P(|ξ_i| ≤ H_i for all i) ≥ RHO, box in the object tangent), joined by `+`
/// (stop when any holds). Same as [`parse_stop_in_gripper`] without a gripper.
///
/// ```
/// use nbv::cli_simulate::parse_stop;
/// use nbv::stopping::StoppingRule;
/// assert_eq!(parse_stop("views:5")?, StoppingRule::MaxViews { views: 5 });
/// let r = parse_stop("std:0.001,0.01+views:10")?;
/// assert!(matches!(r, StoppingRule::AnyOf { ref rules } if rules.len() == 2));
/// assert!(parse_stop("psucc:0.9:0.002,0.002,0.002,0.02,0.02,0.02").is_ok());
/// assert!(parse_stop("views:x").is_err());
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn parse_stop(s: &str) -> Result<StoppingRule, NbvError> {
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
/// use nbv::cli_simulate::parse_stop_in_gripper;
/// use nbv::stopping::{StoppingRule, SuccessRegion};
/// use pose_belief::Se3;
/// let t_og = Se3::from_translation(Vector3::new(0.0, 0.0, 0.08));
/// let r = parse_stop_in_gripper("psucc:0.9:0.001,0.001,0.001,0.01,0.01,0.01", Some(&t_og))?;
/// let StoppingRule::SuccessProbability(rule) = r else { panic!("not psucc") };
/// let SuccessRegion::Box { d_box_d_xi, .. } = rule.region else { panic!("not a box") };
/// // Object roll moves the gripper 8 cm above it sideways: d ρ_y / d φ_x = −0.08.
/// approx::assert_relative_eq!(d_box_d_xi[(1, 3)], -0.08, epsilon = 1e-15);
/// assert!(parse_stop_in_gripper("psucc:1.5:1,1,1,1,1,1", Some(&t_og)).is_err());
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn parse_stop_in_gripper(
    s: &str,
    t_object_gripper: Option<&Se3>,
) -> Result<StoppingRule, NbvError> {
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
            "cost" => StoppingRule::try_max_cost(number(P, tail)?)?,
            "std" => {
                let (t, r) = tail
                    .split_once(',')
                    .ok_or_else(|| bad(P, "`std:` needs TRANSLATION_M,ROTATION_RAD"))?;
                let unit = |i: usize| Vector6::from_fn(|r, _| if r == i { 1.0 } else { 0.0 });
                let translation: Vec<_> = (0..3).map(unit).collect();
                let rotation: Vec<_> = (3..6).map(unit).collect();
                let groups = vec![
                    DirectionGroup::gripper_axes(
                        "translation",
                        &d_task_d_xi,
                        &translation,
                        number(P, t)?,
                    )?,
                    DirectionGroup::gripper_axes(
                        "rotation",
                        &d_task_d_xi,
                        &rotation,
                        number(P, r)?,
                    )?,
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
                StoppingRule::SuccessProbability(Box::new(SuccessRule::try_new(
                    SuccessRegion::try_box(d_task_d_xi, Vector6::from_column_slice(&h))?,
                    number(P, rho)?,
                    SuccessEstimator::GaussianLowerBound,
                )?))
            }
            _ => {
                return Err(bad(
                    P,
                    format!(
                        "unknown rule `{part}` (use views:N, cost:C, std:T,R or psucc:RHO:H1..H6)"
                    ),
                ));
            }
        });
    }
    if rules.len() == 1 {
        Ok(rules.remove(0))
    } else {
        StoppingRule::try_any_of(rules)
    }
}

/// Parses a stopping rule from JSON (the serialised [`StoppingRule`], e.g. a file given to
/// `--stop-file`), through the same validated constructors as code; errors name the place in
/// the document and the field.
///
/// ```
/// use nbv::cli_simulate::parse_stop_json;
/// use nbv::stopping::StoppingRule;
/// let r = parse_stop_json(r#"{"kind": "any_of", "rules": [{"kind": "max_views", "views": 4},
///                                                        {"kind": "max_cost", "cost": 2.5}]}"#)?;
/// assert_eq!(r.cost_budget(), Some(2.5));
/// let err = parse_stop_json(r#"{"kind": "max_cost", "cost": -1}"#).unwrap_err().to_string();
/// assert!(err.contains("max_cost cost"), "{err}");
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn parse_stop_json(text: &str) -> Result<StoppingRule, NbvError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        bad("stop rule file", format!("at `{path}`: {}", e.inner()))
    })
}

/// Parses a gripper pose `T_object_gripper` written `TX,TY,TZ,QW,QX,QY,QZ`: translation in
/// metres, then a Hamilton unit quaternion, scalar first (the project's file convention;
/// the quaternion is checked and normalised as pose files are).
///
/// ```
/// use nbv::cli_simulate::parse_gripper_pose;
/// let t = parse_gripper_pose("0,0,0.08, 0.7071068,0,0,0.7071068")?;
/// approx::assert_relative_eq!(t.translation().z, 0.08);
/// // 90° about z: the gripper's x axis is the object's y axis.
/// approx::assert_relative_eq!((t.rotation_matrix() * nalgebra::Vector3::x()).y, 1.0, epsilon = 1e-7);
/// assert!(parse_gripper_pose("0,0,0.08,2,0,0,0").is_err());
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn parse_gripper_pose(s: &str) -> Result<Se3, NbvError> {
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

/// A people-readable rendering: the first trial's step log, then the summary.
///
/// ```
/// use nbv::active::PolicySpec;
/// use nbv::simulate::{LoopScene, SimulationSpec, TruthSpec, run_simulation};
/// use nbv::stopping::StoppingRule;
/// let scene = LoopScene::standard()?;
/// let spec = SimulationSpec { policy: PolicySpec::InformationGreedy, stop: StoppingRule::MaxViews { views: 2 },
///     truth: TruthSpec::SampleFromPrior, seed: 1, trials: 1, huber_px: None, allow_repeats: false, max_steps: 5 };
/// let text = nbv::cli_simulate::format_table(&run_simulation(&scene, &spec, &mut |_| {})?);
/// assert!(text.contains("view_budget"));
/// assert_eq!(text.lines().filter(|l| l.starts_with("  ")).count(), 2);
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn format_table(report: &SimulationReport) -> String {
    let mut out = String::new();
    if let Some(first) = report.trials.first() {
        let _ = writeln!(out, "trial 1 ({}):", first.policy);
        let _ = writeln!(
            out,
            "{:>4}  {:<16} {:>10} {:>10} {:>10} {:>10} {:>8} {:>10} {:>10} {:>8}",
            "step",
            "view",
            "cost",
            "gain_nats",
            "H_before",
            "H_after",
            "pixels",
            "err_mm",
            "err_mrad",
            "nees"
        );
        for s in &first.steps {
            let (t, r, n) = s.error_after.map_or((f64::NAN, f64::NAN, f64::NAN), |e| {
                (e.translation_m * 1e3, e.rotation_rad * 1e3, e.nees)
            });
            let _ = writeln!(
                out,
                "  {:>2}  {:<16} {:>10.4} {:>10.3} {:>10.3} {:>10.3} {:>8} {:>10.3} {:>10.3} {:>8.2}",
                s.step,
                s.view_id,
                s.cost,
                s.predicted_gain_nats,
                s.entropy_before_nats,
                s.entropy_after_nats,
                s.measurements,
                t,
                r,
                n
            );
        }
        let reason = serde_json::to_value(&first.stop_reason)
            .ok()
            .and_then(|v| v.get("kind").and_then(|k| k.as_str().map(str::to_owned)))
            .unwrap_or_default();
        let _ = writeln!(out, "stopped: {reason}");
    }
    let s = &report.summary;
    let _ = writeln!(out, "\nsummary over {} trials:", s.trials);
    let _ = writeln!(
        out,
        "views            mean {:.2}  median {:.1}  p90 {:.0}",
        s.views.mean, s.views.median, s.views.p90
    );
    let _ = writeln!(
        out,
        "final error      mean {:.3} mm / {:.3} mrad  median {:.3} mm / {:.3} mrad",
        s.final_translation_error_m.mean * 1e3,
        s.final_rotation_error_rad.mean * 1e3,
        s.final_translation_error_m.median * 1e3,
        s.final_rotation_error_rad.median * 1e3
    );
    let _ = writeln!(
        out,
        "final NEES       mean {:.3} (95 % band for a consistent belief drawn from the prior: [{:.3}, {:.3}])",
        s.final_nees.mean, s.mean_nees_bounds_95.0, s.mean_nees_bounds_95.1
    );
    let _ = writeln!(out, "total cost       mean {:.3}", s.total_cost.mean);
    let reasons: Vec<String> = s
        .stop_reasons
        .iter()
        .map(|(k, v)| format!("{k}: {v}"))
        .collect();
    let _ = writeln!(out, "stop reasons     {}", reasons.join(", "));
    out
}
