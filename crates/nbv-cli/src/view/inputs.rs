//! The documents `nbv view` reads beside the scene, each checked against it: the scores
//! (`nbv rank --format json`, or the library's ranking of the scene), a selected set
//! (`nbv select --format json`) and a loop's path (`nbv simulate --format json`).
//!
//! Each is read from the JSON the CLI prints (`docs/output.schema.json`), taking only the
//! fields the page shows; a view id must be one of the scene's, with the scene's pose.

use std::collections::HashMap;
use std::path::Path;

use nbv::rank::Ranking;
use nbv_scene::scene::Scene;
use pose_belief::Se3;
use pose_belief::serde_types::PoseJson;
use serde::Deserialize;
use serde::de::DeserializeOwned;

use crate::CliError;
use crate::output::OUTPUT_VERSION;

/// How far (‖Log(T_scene⁻¹·T_file)‖, metres and radians mixed) a view's pose in a
/// document may be from the scene's candidate of the same id. The CLI writes poses with
/// round-trip precision, so anything larger means the document is of another scene.
const POSE_MATCH_TOLERANCE: f64 = 1e-9;

/// One candidate's numbers, as `nbv rank` reports them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ScoreRow {
    /// Position in the ranking, from 1.
    pub(crate) rank: usize,
    /// Expected information gain, nats.
    pub(crate) gain: f64,
    /// Cost from the current view.
    pub(crate) cost: f64,
    /// gain − lambda · cost.
    pub(crate) score: f64,
    /// Object points seen at the belief mean.
    pub(crate) seen: usize,
}

/// The scores of a scene's candidates, in scene order (`None`: not in the ranking, as
/// after `nbv rank --top N`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Scores {
    /// The trade-off the scores use, nats per unit cost.
    pub(crate) lambda: f64,
    /// Entropy of the prior belief, nats.
    pub(crate) prior_entropy: f64,
    /// Where the scores come from, for the page.
    pub(crate) source: String,
    /// One entry per scene candidate.
    pub(crate) rows: Vec<Option<ScoreRow>>,
}

impl Scores {
    /// The library's ranking of the scene (every candidate).
    pub(crate) fn from_ranking(ranking: &Ranking, candidates: usize, source: String) -> Self {
        let mut rows = vec![None; candidates];
        for v in &ranking.views {
            if let Some(row) = rows.get_mut(v.index) {
                *row = Some(ScoreRow {
                    rank: v.rank,
                    gain: v.gain_nats,
                    cost: v.cost,
                    score: v.score,
                    seen: v.seen,
                });
            }
        }
        Self {
            lambda: ranking.lambda,
            prior_entropy: ranking.prior_entropy_nats,
            source,
            rows,
        }
    }
}

/// A set or a path to highlight, in pick or step order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub(crate) struct Highlight {
    /// `"selection"` or `"loop"`.
    pub(crate) kind: &'static str,
    /// A caption naming the document and summing it up.
    pub(crate) title: String,
    /// The views in pick (step) order.
    pub(crate) steps: Vec<HighlightStep>,
    /// Candidate indices the camera visits in order from the current view, drawn as a
    /// polyline; `None` when the document has no path (`nbv select` without `--path`).
    pub(crate) path: Option<Vec<usize>>,
}

/// One pick or step.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub(crate) struct HighlightStep {
    /// The candidate's index in the scene.
    pub(crate) index: usize,
    /// Its numbers, for the hover text.
    pub(crate) note: String,
}

/// `nbv rank --format json`, the fields the page uses.
#[derive(Deserialize)]
struct RankingDoc {
    lambda: f64,
    prior_entropy: f64,
    views: Vec<RankedViewDoc>,
}

#[derive(Deserialize)]
struct RankedViewDoc {
    id: String,
    rank: usize,
    gain: f64,
    cost: f64,
    score: f64,
    seen: usize,
    pose: PoseJson,
}

/// `nbv select --format json`, the fields the page uses.
#[derive(Deserialize)]
struct SelectionDoc {
    method: String,
    lambda: f64,
    selected: Vec<PickDoc>,
    total_gain: f64,
    total_score: f64,
    path: bool,
    visits: Vec<VisitDoc>,
}

#[derive(Deserialize)]
struct PickDoc {
    id: String,
    marginal_gain: f64,
    cost: f64,
    score: f64,
}

#[derive(Deserialize)]
struct VisitDoc {
    id: String,
    pose: PoseJson,
}

/// `nbv simulate --format json`, the fields the page uses.
#[derive(Deserialize)]
struct SimulationDoc {
    trials: Vec<TrialDoc>,
}

#[derive(Deserialize)]
struct TrialDoc {
    policy: String,
    steps: Vec<StepDoc>,
    stop_reason: StopReasonDoc,
    total_cost: f64,
}

#[derive(Deserialize)]
struct StepDoc {
    id: String,
    gain: f64,
    cost: f64,
    seen: usize,
    entropy_after: f64,
}

#[derive(Deserialize)]
struct StopReasonDoc {
    kind: String,
}

/// The three documents, by the field only each has.
const KINDS: [(&str, &str, &str); 3] = [
    ("views", "nbv rank --format json", "--ranking"),
    ("selected", "nbv select --format json", "--selection"),
    ("trials", "nbv simulate --format json", "--log"),
];

/// Reads `path` as the document whose distinguishing field is `key`: the output version
/// first, then a helpful word when it is another command's output, then the typed parse
/// with the failing field's path.
fn read_doc<T: DeserializeOwned>(path: &Path, key: &str) -> Result<(String, T), CliError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::new(name.clone(), format!("cannot read: {e}")))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| CliError::new(name.clone(), format!(".: {e}")))?;
    let Some(object) = value.as_object() else {
        return Err(CliError::new(name, ".: expected a JSON object"));
    };
    match object.get("version") {
        Some(v) if v.as_u64() == Some(u64::from(OUTPUT_VERSION)) => {}
        Some(v) => {
            return Err(CliError::new(
                name,
                format!("version: expected {OUTPUT_VERSION} (the nbv output version), got {v}"),
            ));
        }
        None => return Err(CliError::new(name, "version: missing")),
    }
    if !object.contains_key(key) {
        let (_, wanted, _) = KINDS
            .iter()
            .find(|(k, _, _)| *k == key)
            .copied()
            .unwrap_or(KINDS[0]);
        let hint = KINDS
            .iter()
            .find(|(k, _, _)| object.contains_key(*k))
            .map(|(_, what, flag)| format!("; this is `{what}` output, pass it with {flag}"))
            .unwrap_or_default();
        return Err(CliError::new(
            name,
            format!("{key}: missing (expected `{wanted}` output){hint}"),
        ));
    }
    let doc = serde_path_to_error::deserialize(value).map_err(|e| {
        let field = e.path().to_string();
        CliError::new(name.clone(), format!("{field}: {}", e.into_inner()))
    })?;
    Ok((name, doc))
}

/// Candidate index by id.
fn index_by_id(scene: &Scene) -> HashMap<&str, usize> {
    scene
        .candidates
        .iter()
        .enumerate()
        .map(|(i, c)| (c.id.as_str(), i))
        .collect()
}

/// The scene index of `id`, named by `field` of `file` when unknown.
fn find(
    ids: &HashMap<&str, usize>,
    id: &str,
    file: &str,
    field: &str,
    scene_name: &str,
) -> Result<usize, CliError> {
    ids.get(id).copied().ok_or_else(|| {
        CliError::new(
            file,
            format!("{field}: unknown view id {id:?}: {scene_name} has no such candidate"),
        )
    })
}

/// Refuses a pose that is not the scene's candidate's.
fn check_pose(
    scene: &Scene,
    index: usize,
    pose: PoseJson,
    file: &str,
    field: &str,
    scene_name: &str,
) -> Result<(), CliError> {
    let t_world_camera =
        Se3::try_from(pose).map_err(|e| CliError::new(file, format!("{field}: {e}")))?;
    let candidate = &scene.candidates[index];
    let apart = candidate
        .t_world_camera
        .inverse()
        .compose(&t_world_camera)
        .log()
        .norm();
    if apart > POSE_MATCH_TOLERANCE {
        return Err(CliError::new(
            file,
            format!(
                "{field}: differs from {scene_name}'s candidate {:?} (candidates[{index}].pose) \
                 by {apart:.3e}: was it made from another scene?",
                candidate.id
            ),
        ));
    }
    Ok(())
}

/// `--ranking FILE`: scores from `nbv rank --format json`, checked against the scene.
pub(crate) fn read_ranking(
    path: &Path,
    scene: &Scene,
    scene_name: &str,
) -> Result<Scores, CliError> {
    let (name, doc): (String, RankingDoc) = read_doc(path, "views")?;
    let ids = index_by_id(scene);
    let mut rows = vec![None; scene.candidates.len()];
    for (i, v) in doc.views.into_iter().enumerate() {
        let index = find(&ids, &v.id, &name, &format!("views[{i}].id"), scene_name)?;
        if rows[index].is_some() {
            return Err(CliError::new(
                name,
                format!("views[{i}].id: {:?} appears twice", v.id),
            ));
        }
        check_pose(
            scene,
            index,
            v.pose,
            &name,
            &format!("views[{i}].pose"),
            scene_name,
        )?;
        rows[index] = Some(ScoreRow {
            rank: v.rank,
            gain: v.gain,
            cost: v.cost,
            score: v.score,
            seen: v.seen,
        });
    }
    Ok(Scores {
        lambda: doc.lambda,
        prior_entropy: doc.prior_entropy,
        source: format!("scores from {name}"),
        rows,
    })
}

/// `--selection FILE`: the picks of `nbv select --format json`, in pick order.
pub(crate) fn read_selection(
    path: &Path,
    scene: &Scene,
    scene_name: &str,
) -> Result<Highlight, CliError> {
    let (name, doc): (String, SelectionDoc) = read_doc(path, "selected")?;
    let ids = index_by_id(scene);
    let mut steps = Vec::with_capacity(doc.selected.len());
    for (i, p) in doc.selected.iter().enumerate() {
        let index = find(&ids, &p.id, &name, &format!("selected[{i}].id"), scene_name)?;
        steps.push(HighlightStep {
            index,
            note: format!(
                "pick {}: marginal gain {:.4} nats, cost {:.4}, score {:.4}",
                i + 1,
                p.marginal_gain,
                p.cost,
                p.score
            ),
        });
    }
    let mut visits = Vec::with_capacity(doc.visits.len());
    for (i, v) in doc.visits.into_iter().enumerate() {
        let field = format!("visits[{i}]");
        let index = find(&ids, &v.id, &name, &format!("{field}.id"), scene_name)?;
        check_pose(
            scene,
            index,
            v.pose,
            &name,
            &format!("{field}.pose"),
            scene_name,
        )?;
        visits.push(index);
    }
    Ok(Highlight {
        kind: "selection",
        title: format!(
            "{name}: {} views by {} (lambda {}), total gain {:.4} nats, total score {:.4}{}",
            steps.len(),
            doc.method,
            doc.lambda,
            doc.total_gain,
            doc.total_score,
            if doc.path {
                ", path from the current view"
            } else {
                ""
            }
        ),
        steps,
        path: doc.path.then_some(visits),
    })
}

/// `--log FILE`: the steps of trial `trial` (from 1) of `nbv simulate --format json`.
pub(crate) fn read_log(
    path: &Path,
    trial: usize,
    scene: &Scene,
    scene_name: &str,
) -> Result<Highlight, CliError> {
    let (name, doc): (String, SimulationDoc) = read_doc(path, "trials")?;
    let count = doc.trials.len();
    let Some(t) = trial
        .checked_sub(1)
        .and_then(|i| doc.trials.into_iter().nth(i))
    else {
        return Err(CliError::flag(
            "--trial",
            format!("{name} has {count} trial(s), so --trial is 1 to {count}; got {trial}"),
        ));
    };
    let ids = index_by_id(scene);
    let mut steps = Vec::with_capacity(t.steps.len());
    for (i, s) in t.steps.iter().enumerate() {
        let field = format!("trials[{}].steps[{i}].id", trial - 1);
        let index = find(&ids, &s.id, &name, &field, scene_name)?;
        steps.push(HighlightStep {
            index,
            note: format!(
                "step {}: predicted gain {:.4} nats, cost {:.4}, {} points seen, entropy after {:.3} nats",
                i + 1,
                s.gain,
                s.cost,
                s.seen,
                s.entropy_after
            ),
        });
    }
    let path = steps.iter().map(|s| s.index).collect();
    Ok(Highlight {
        kind: "loop",
        title: format!(
            "{name}: trial {trial} of {count}, policy {}, {} steps, stopped: {}, total cost {:.4}",
            t.policy,
            steps.len(),
            t.stop_reason.kind.replace('_', " "),
            t.total_cost
        ),
        steps,
        path: Some(path),
    })
}
