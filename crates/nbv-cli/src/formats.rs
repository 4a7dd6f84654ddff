//! `nbv import` and `nbv export`: other tools' files to and from viewpoint sets and
//! belief files, through `nbv_scene::formats` (which holds every conversion).

use std::path::{Path, PathBuf};

use clap::Subcommand;
use nbv_scene::formats::{belief, bop, colmap, estimators, nerfstudio, ros};
use nbv_scene::scene::Scene;
use nbv_scene::viewpoint_set::ViewpointSet;

use crate::CliError;
use crate::input::write_output;

/// Pixel noise written into imported viewpoint sets when `--pixel-sigma` is not given:
/// one pixel, the usual order of a keypoint detector's error.
const DEFAULT_PIXEL_SIGMA_PX: f64 = 1.0;

#[derive(Debug, Subcommand)]
pub(crate) enum ImportCommand {
    /// A BOP dataset's (scene, image, object) as a whole scene (version 2): the model in
    /// mm, cam_K, the other images as candidates, the belief from an estimate or the
    /// ground truth.
    Bop(BopArgs),
    /// A COLMAP sparse model folder (cameras.bin/images.bin, or the .txt pair) as a
    /// viewpoint set: ids are image names, poses T_world_camera, principal point −0.5 px.
    Colmap {
        /// The model folder (e.g. sparse/0).
        model_dir: PathBuf,
        #[command(flatten)]
        common: ViewsOut,
    },
    /// A nerfstudio / instant-ngp transforms.json as a viewpoint set (OpenGL camera axes
    /// converted to OpenCV's, principal point −0.5 px).
    Nerfstudio {
        /// The transforms.json file.
        transforms: PathBuf,
        #[command(flatten)]
        common: ViewsOut,
    },
    /// A FoundationPose ob_in_cam/<frame>.txt (object → camera, metres) as a belief file.
    Foundationpose {
        /// The 4x4 pose file.
        ob_in_cam: PathBuf,
        #[command(flatten)]
        estimate: EstimateOut,
    },
    /// A MegaPose object_data.json entry (TWO, quaternion x y z w) as a belief file.
    Megapose {
        /// The object_data.json file.
        object_data: PathBuf,
        /// The entry's label (needed when there are several objects).
        #[arg(long, value_name = "LABEL")]
        label: Option<String>,
        /// Every entry with the label as a competing pose hypothesis (weighted by its
        /// `score`, else equally): a version-2 belief file of `hypotheses`.
        #[arg(long)]
        hypotheses: bool,
        #[command(flatten)]
        estimate: EstimateOut,
    },
    /// A ROS geometry_msgs/PoseWithCovariance(Stamped), as rosbridge JSON, as a belief
    /// file (covariance read in the parent frame, as tf2 does).
    Ros {
        /// The message file: rosbridge JSON, or (`.yaml`/`.yml`) YAML as `rostopic echo` or
        /// `ros2 topic echo` print it.
        message: PathBuf,
        /// Standard deviations (millimetres, degrees) standing in for an all-zero
        /// covariance, ROS's "unknown".
        #[arg(long, value_name = "MM,DEG")]
        prior_std: Option<String>,
        /// Output file (`-` or absent: stdout).
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
}

/// `nbv import bop`.
#[derive(Debug, clap::Args)]
pub(crate) struct BopArgs {
    /// The dataset's root folder (camera.json, models/, the splits).
    #[arg(long, value_name = "DIR")]
    dataset: PathBuf,
    /// The split folder: test, val, test_primesense, ...
    #[arg(long, value_name = "SPLIT", default_value = "test")]
    split: String,
    /// CAMTYPE of a multi-sensor dataset: reads camera_CAMTYPE.json,
    /// scene_camera_CAMTYPE.json and scene_gt_CAMTYPE.json.
    #[arg(long, value_name = "CAMTYPE")]
    camera_type: Option<String>,
    /// The scene id (folder <split>/<scene:06d>).
    #[arg(long, value_name = "S")]
    scene: u32,
    /// The current image's id; the scene's other images are the candidates.
    #[arg(long, value_name = "I")]
    image: u32,
    /// The object's id (models/obj_<O:06d>.ply).
    #[arg(long, value_name = "O")]
    object: u32,
    /// A BOP19 results CSV: its highest-scored estimate for (S, I, O) is the belief mean
    /// (absent: the ground truth of scene_gt.json).
    #[arg(long, value_name = "results.csv")]
    estimate: Option<PathBuf>,
    /// Every estimate of (S, I, O) in --estimate as a competing hypothesis (the scene's
    /// object.hypotheses), weighted by its score (equally when every score is 0).
    #[arg(long, requires = "estimate")]
    hypotheses: bool,
    /// The belief's standard deviations, millimetres and degrees (isotropic).
    #[arg(
        long,
        value_name = "MM,DEG",
        conflicts_with = "prior",
        required_unless_present = "prior"
    )]
    prior_std: Option<String>,
    /// `laplace`: the covariance σ²(HᵀH)⁻¹ of the current image's view at the mean.
    #[arg(long, value_parser = ["laplace"])]
    prior: Option<String>,
    /// Model points to sample from the model (the scene's object.sample).
    #[arg(long, value_name = "N", default_value_t = 500, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    points: u32,
    /// Seed of the sampling.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// Pixel noise of the scene's camera, px.
    #[arg(long, value_name = "PX", default_value_t = DEFAULT_PIXEL_SIGMA_PX)]
    pixel_sigma: f64,
    /// Output file (`-` or absent: stdout).
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

fn import_bop(args: &BopArgs) -> Result<(), CliError> {
    use nbv_scene::assemble::{ModelSampling, SamplingMethod};
    let covariance = match &args.prior_std {
        Some(text) => bop::BopCovariance::PriorStd(
            ros::PriorStd::parse_mm_deg(text).map_err(|e| CliError::flag("--prior-std", e))?,
        ),
        None => bop::BopCovariance::Laplace,
    };
    let imported = bop::import_scene(&bop::BopImport {
        dataset: args.dataset.clone(),
        split: args.split.clone(),
        camera_type: args.camera_type.clone(),
        scene_id: args.scene,
        image_id: args.image,
        obj_id: args.object,
        estimate: args.estimate.clone(),
        hypotheses: args.hypotheses,
        covariance,
        sampling: ModelSampling {
            count: args.points as usize,
            seed: args.seed,
            method: SamplingMethod::Even,
        },
        pixel_sigma_px: pixel_sigma(args.pixel_sigma)?,
    })
    .map_err(CliError::bare)?;
    let frame = match imported.world_frame {
        bop::BopWorldFrame::SceneCamera => {
            "camera poses from scene_camera.json's cam_R_w2c/cam_t_w2c (BOP's world frame)"
                .to_owned()
        }
        bop::BopWorldFrame::ObjectGroundTruth => format!(
            "scene_camera.json has no cam_R_w2c/cam_t_w2c: camera poses from the ground truth of \
             object {}, whose frame is the world frame",
            args.object
        ),
    };
    eprintln!("nbv: note: {frame}");
    match imported.estimate_score {
        Some(score) => eprintln!(
            "nbv: note: belief mean from the estimate of score {score} in {}",
            args.estimate.as_deref().map_or(String::new(), name)
        ),
        None => eprintln!("nbv: note: belief mean from the ground truth (scene_gt.json)"),
    }
    for note in &imported.notes {
        eprintln!("nbv: note: {note}");
    }
    let text = imported.scene.to_json_string().map_err(CliError::bare)?;
    write_output(args.output.as_deref(), &text)
}

#[derive(Debug, clap::Args)]
pub(crate) struct ViewsOut {
    /// Pixel noise to write into the viewpoint set's camera, px.
    #[arg(long, value_name = "PX", default_value_t = DEFAULT_PIXEL_SIGMA_PX)]
    pixel_sigma: f64,
    /// Output file (`-` or absent: stdout).
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub(crate) struct EstimateOut {
    /// Standard deviations (millimetres, degrees) of the belief: estimators report none.
    #[arg(long, value_name = "MM,DEG")]
    prior_std: String,
    /// The camera's pose T_world_camera (a pose file, named quaternion fields); absent:
    /// the world is the camera's frame.
    #[arg(long, value_name = "POSE.json")]
    camera_pose: Option<PathBuf>,
    /// Output file (`-` or absent: stdout).
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

impl EstimateOut {
    fn prior(&self) -> Result<ros::PriorStd, CliError> {
        ros::PriorStd::parse_mm_deg(&self.prior_std).map_err(|e| CliError::flag("--prior-std", e))
    }

    fn t_world_camera(&self) -> Result<pose_belief::Se3, CliError> {
        match &self.camera_pose {
            None => Ok(pose_belief::Se3::identity()),
            Some(path) => nbv_scene::rules::parse_pose_json(&read_text(path)?)
                .map_err(|e| CliError::new(name(path), e)),
        }
    }

    fn write(&self, b: &pose_belief::PoseGaussian, source: &str) -> Result<(), CliError> {
        let text = belief::to_json_string(b).map_err(|e| CliError::new(source, e))?;
        write_output(self.output.as_deref(), &text)
    }
}

#[derive(Debug, Subcommand)]
pub(crate) enum ExportCommand {
    /// A viewpoint set's (or a scene's) views as a BOP scene_camera.json (cam_K, cam_R_w2c,
    /// cam_t_w2c in mm; keys the candidate ids when all are whole numbers, else 0, 1, 2, …).
    Bop {
        /// A viewpoint-set or scene file.
        views: PathBuf,
        #[command(flatten)]
        choice: ViewChoice,
        /// Output file (`-` or absent: stdout).
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
    /// A viewpoint set's (or a scene's) views as COLMAP cameras.txt and images.txt.
    Colmap {
        /// A viewpoint-set or scene file.
        views: PathBuf,
        #[command(flatten)]
        choice: ViewChoice,
        /// The folder to write cameras.txt and images.txt into (created if missing).
        #[arg(short, long, value_name = "DIR")]
        output: PathBuf,
    },
    /// A viewpoint set's (or a scene's) views as a nerfstudio transforms.json.
    Nerfstudio {
        /// A viewpoint-set or scene file.
        views: PathBuf,
        #[command(flatten)]
        choice: ViewChoice,
        /// Output file (`-` or absent: stdout).
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
    /// A belief file (or a scene's belief) as a ROS PoseWithCovariance(Stamped) in
    /// rosbridge JSON.
    Ros {
        /// A belief or scene file.
        belief: PathBuf,
        /// The world frame's name: writes a PoseWithCovarianceStamped with this frame_id.
        #[arg(long, value_name = "FRAME")]
        frame_id: Option<String>,
        /// Output file (`-` or absent: stdout).
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
}

/// Which of the views to export: all of them, a ranking's (best first, or its best K), or
/// a selection's (in visiting order).
#[derive(Debug, clap::Args)]
pub(crate) struct ViewChoice {
    /// Only the views of this `nbv rank --format json` output, best first.
    #[arg(long, value_name = "RANK.json", conflicts_with = "selection")]
    ranking: Option<PathBuf>,
    /// With --ranking: only its best K views.
    #[arg(long, value_name = "K", requires = "ranking")]
    top: Option<usize>,
    /// Only the views of this `nbv select --format json` output, in visiting order.
    #[arg(long, value_name = "SELECT.json")]
    selection: Option<PathBuf>,
}

impl ViewChoice {
    /// `set` with only the chosen views, in the ranking's or the selection's order; every
    /// id must be one of `set`'s (`source` names it in errors).
    fn apply(&self, set: ViewpointSet, source: &str) -> Result<ViewpointSet, CliError> {
        let (path, key, limit) = match (&self.ranking, &self.selection) {
            (Some(r), _) => (r, "views", self.top),
            (None, Some(s)) => (s, "visits", None),
            (None, None) => return Ok(set),
        };
        let file = name(path);
        let doc: serde_json::Value = serde_json::from_str(&read_text(path)?)
            .map_err(|e| CliError::new(&file, format!("not JSON: {e}")))?;
        let entries = doc
            .get(key)
            .and_then(serde_json::Value::as_array)
            .filter(|a| !a.is_empty())
            .or_else(|| doc.get("selected").and_then(serde_json::Value::as_array))
            .ok_or_else(|| {
                CliError::new(
                    &file,
                    format!("{key}: missing: expected the JSON of `nbv rank` or `nbv select`"),
                )
            })?;
        let mut chosen = Vec::new();
        for (i, entry) in entries.iter().take(limit.unwrap_or(usize::MAX)).enumerate() {
            let id = entry
                .get("id")
                .and_then(serde_json::Value::as_str)
                .ok_or_else(|| {
                    CliError::new(&file, format!("{key}[{i}].id: missing or not a string"))
                })?;
            let view = set.candidates.iter().find(|c| c.id == id).ok_or_else(|| {
                CliError::new(
                    &file,
                    format!("{key}[{i}].id: {id:?} is not a view of {source}"),
                )
            })?;
            chosen.push(view.clone());
        }
        if chosen.is_empty() {
            return Err(CliError::new(&file, "no view chosen (--top 0?)"));
        }
        Ok(ViewpointSet {
            camera: set.camera,
            candidates: chosen,
        })
    }
}

fn read_text(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path)
        .map_err(|e| CliError::new(path.display().to_string(), format!("cannot read: {e}")))
}

fn name(path: &Path) -> String {
    path.display().to_string()
}

/// A file that holds views: a scene (its candidates and camera) or a viewpoint set,
/// told apart by the scene's `object`.
fn read_views(path: &Path) -> Result<ViewpointSet, CliError> {
    let text = read_text(path)?;
    let is_scene =
        serde_json::from_str::<serde_json::Value>(&text).is_ok_and(|v| v.get("object").is_some());
    if is_scene {
        let scene = Scene::from_path(path).map_err(|e| CliError::new(name(path), e))?;
        Ok(ViewpointSet {
            camera: scene.camera,
            candidates: scene.candidates,
        })
    } else {
        ViewpointSet::from_json_str(&text).map_err(|e| CliError::new(name(path), e))
    }
}

/// A file that holds a belief: a scene (its object's) or a belief file.
fn read_belief(path: &Path) -> Result<pose_belief::PoseGaussian, CliError> {
    let text = read_text(path)?;
    let is_scene =
        serde_json::from_str::<serde_json::Value>(&text).is_ok_and(|v| v.get("object").is_some());
    if is_scene {
        let scene = Scene::from_path(path).map_err(|e| CliError::new(name(path), e))?;
        Ok(scene.object.belief)
    } else {
        belief::from_json_str(&text).map_err(|e| CliError::new(name(path), e))
    }
}

fn pixel_sigma(px: f64) -> Result<f64, CliError> {
    if px.is_finite() && px > 0.0 {
        Ok(px)
    } else {
        Err(CliError::flag(
            "--pixel-sigma",
            format!("must be positive and finite, got {px}"),
        ))
    }
}

fn write_set(set: &ViewpointSet, output: Option<&Path>, source: &str) -> Result<(), CliError> {
    let text = set.to_json_string().map_err(|e| CliError::new(source, e))?;
    write_output(output, &text)
}

/// Runs `nbv import …`.
pub(crate) fn import(command: &ImportCommand) -> Result<(), CliError> {
    match command {
        ImportCommand::Bop(args) => import_bop(args),
        ImportCommand::Colmap { model_dir, common } => {
            let sigma = pixel_sigma(common.pixel_sigma)?;
            let source = name(model_dir);
            let set = colmap::Model::read_dir(model_dir)
                .and_then(|m| m.to_viewpoint_set(sigma))
                .map_err(|e| CliError::new(&source, e))?;
            write_set(&set, common.output.as_deref(), &source)
        }
        ImportCommand::Nerfstudio { transforms, common } => {
            let sigma = pixel_sigma(common.pixel_sigma)?;
            let source = name(transforms);
            let set = nerfstudio::from_json_str(&read_text(transforms)?, sigma)
                .map_err(|e| CliError::new(&source, e))?;
            write_set(&set, common.output.as_deref(), &source)
        }
        ImportCommand::Foundationpose {
            ob_in_cam,
            estimate,
        } => {
            let source = name(ob_in_cam);
            let b = estimators::foundationpose_belief(
                &read_text(ob_in_cam)?,
                &source,
                &estimate.t_world_camera()?,
                estimate.prior()?,
            )
            .map_err(CliError::bare)?;
            estimate.write(&b, &source)
        }
        ImportCommand::Megapose {
            object_data,
            label,
            hypotheses: true,
            estimate,
        } => {
            let source = name(object_data);
            let set = estimators::megapose_hypotheses(
                &read_text(object_data)?,
                label.as_deref(),
                &estimate.t_world_camera()?,
                estimate.prior()?,
            )
            .map_err(|e| CliError::new(&source, e))?;
            let text =
                belief::hypotheses_to_json_string(&set).map_err(|e| CliError::new(&source, e))?;
            write_output(estimate.output.as_deref(), &text)
        }
        ImportCommand::Megapose {
            object_data,
            label,
            hypotheses: false,
            estimate,
        } => {
            let source = name(object_data);
            let b = estimators::megapose_belief(
                &read_text(object_data)?,
                label.as_deref(),
                &estimate.t_world_camera()?,
                estimate.prior()?,
            )
            .map_err(|e| CliError::new(&source, e))?;
            estimate.write(&b, &source)
        }
        ImportCommand::Ros {
            message,
            prior_std,
            output,
        } => {
            let prior = prior_std
                .as_deref()
                .map(ros::PriorStd::parse_mm_deg)
                .transpose()
                .map_err(|e| CliError::flag("--prior-std", e))?;
            let source = name(message);
            let text = read_text(message)?;
            let yaml = message
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml"));
            let read = if yaml {
                ros::from_yaml_str(&text, prior)
            } else {
                ros::from_json_str(&text, prior)
            }
            .map_err(|e| CliError::new(&source, e))?;
            let text =
                belief::to_json_string(&read.belief).map_err(|e| CliError::new(&source, e))?;
            write_output(output.as_deref(), &text)
        }
    }
}

/// Runs `nbv export …`.
pub(crate) fn export(command: &ExportCommand) -> Result<(), CliError> {
    match command {
        ExportCommand::Bop {
            views,
            choice,
            output,
        } => {
            let set = choice.apply(read_views(views)?, &name(views))?;
            let (text, renumbered) = bop::scene_camera_to_json_string(&set)
                .map_err(|e| CliError::new(name(views), e))?;
            if renumbered {
                eprintln!(
                    "nbv: note: not every candidate id is a distinct whole number: images are \
                     numbered 0, 1, 2, ... in candidate order"
                );
            }
            write_output(output.as_deref(), &text)
        }
        ExportCommand::Colmap {
            views,
            choice,
            output,
        } => {
            let set = choice.apply(read_views(views)?, &name(views))?;
            let (cameras, images) =
                colmap::to_text(&set).map_err(|e| CliError::new(name(views), e))?;
            std::fs::create_dir_all(output)
                .map_err(|e| CliError::new(name(output), format!("cannot create: {e}")))?;
            write_output(Some(&output.join("cameras.txt")), &cameras)?;
            write_output(Some(&output.join("images.txt")), &images)
        }
        ExportCommand::Nerfstudio {
            views,
            choice,
            output,
        } => {
            let set = choice.apply(read_views(views)?, &name(views))?;
            let text =
                nerfstudio::to_json_string(&set).map_err(|e| CliError::new(name(views), e))?;
            write_output(output.as_deref(), &text)
        }
        ExportCommand::Ros {
            belief,
            frame_id,
            output,
        } => {
            let b = read_belief(belief)?;
            let text = ros::to_json_string(&b, frame_id.as_deref())
                .map_err(|e| CliError::new(name(belief), e))?;
            write_output(output.as_deref(), &text)
        }
    }
}

/// `nbv scene`: a scene from its parts.
#[derive(Debug, clap::Args)]
pub(crate) struct SceneArgs {
    /// The candidate views: a viewpoint-set file.
    #[arg(long, value_name = "VIEWS.json")]
    views: PathBuf,
    /// The pose belief: a belief file.
    #[arg(long, value_name = "BELIEF.json")]
    belief: PathBuf,
    /// The object's mesh (.ply or .obj), sampled into model points with outward normals.
    #[arg(long, value_name = "MODEL")]
    model: PathBuf,
    /// The mesh's unit, never guessed (BOP models are in mm).
    #[arg(long, value_parser = ["mm", "m"])]
    unit: String,
    /// Model points to sample.
    #[arg(long, value_name = "N", default_value_t = 200, value_parser = clap::value_parser!(u32).range(1..))]
    points: u32,
    /// Seed of the sampling.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// `even` (farthest-point, spacing independent of luck) or `area` (independent draws).
    #[arg(long, value_parser = ["even", "area"], default_value = "even")]
    sampling: String,
    /// Trade-off written into the scene (score = gain − lambda · cost).
    #[arg(
        long,
        value_name = "LAMBDA",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    lambda: f64,
    /// The camera's pose now, T_world_camera (a pose file); absent: every cost is 0.
    #[arg(long, value_name = "POSE.json")]
    current_view: Option<PathBuf>,
    /// Output file (`-` or absent: stdout).
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

/// Runs `nbv scene`; the mesh reader's warnings (a size that suggests a mm/m slip) go
/// to stderr.
pub(crate) fn scene(args: &SceneArgs) -> Result<(), CliError> {
    use nbv_scene::assemble::{ModelSampling, SamplingMethod, assemble_scene, model_points};
    crate::flags::lambda_override(Some(args.lambda))?;
    let views =
        ViewpointSet::from_path(&args.views).map_err(|e| CliError::new(name(&args.views), e))?;
    let read = belief::read(&read_text(&args.belief)?)
        .map_err(|e| CliError::new(name(&args.belief), e))?;
    let unit = if args.unit == "mm" {
        mesh::Unit::Millimetre
    } else {
        mesh::Unit::Metre
    };
    let sampling = ModelSampling {
        count: args.points as usize,
        seed: args.seed,
        method: if args.sampling == "area" {
            SamplingMethod::Area
        } else {
            SamplingMethod::Even
        },
    };
    let model = model_points(&args.model, unit, &sampling).map_err(CliError::bare)?;
    for warning in &model.report.warnings {
        eprintln!("nbv: warning: {}: {warning}", args.model.display());
    }
    let current_view = args
        .current_view
        .as_deref()
        .map(|p| {
            nbv_scene::rules::parse_pose_json(&read_text(p)?).map_err(|e| CliError::new(name(p), e))
        })
        .transpose()?;
    let mut scene = assemble_scene(
        views,
        read.belief,
        model.points_object,
        Some(model.normals_object),
        args.lambda,
        current_view,
    )
    .map_err(CliError::bare)?;
    // Competing hypotheses (a version-2 belief file) go into the scene's object as they are.
    scene.object.hypotheses = read.hypotheses;
    let text = scene.to_json_string().map_err(CliError::bare)?;
    write_output(args.output.as_deref(), &text)
}
