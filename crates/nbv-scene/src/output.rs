//! The JSON documents the `nbv` commands print, built in one place for every front end
//! (the `nbv` binary and the Python package `nbv`), so that both print the same text for
//! the same result.
//!
//! Every document starts with `"version": OUTPUT_VERSION`; numbers are SI (metres,
//! radians, seconds) or nats and names carry no unit suffix (`docs/output.schema.json`).
//! The ranking core's results serialise themselves in these shapes; this module adds the
//! version and the command's own fields, and writes pretty JSON with a trailing newline.
//!
//! ```
//! use nbv::rank::RankOptions;
//! use nbv_scene::output;
//! let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../examples/scenes/demo.json"))?;
//! let ranking = scene.to_problem()?.rank(&RankOptions::default())?;
//! let text = output::ranking_json(&ranking, 2)?;
//! let doc: serde_json::Value = serde_json::from_str(&text)?;
//! assert_eq!(doc["version"], output::OUTPUT_VERSION);
//! assert_eq!(doc["views"].as_array().map(Vec::len), Some(2));
//! assert_eq!(doc["views"][0]["id"], ranking.views[0].id.as_str());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nbv::rank::Ranking;
use nbv::select::Selection;
use serde::Serialize;

use crate::SceneError;
use crate::scene::check::field;

/// Version of the JSON documents the commands print (`docs/output.schema.json`).
pub const OUTPUT_VERSION: u32 = 1;

/// `nbv rank --format json`: the output version, then the library's [`Ranking`] as it
/// serialises itself.
#[derive(Debug, Serialize)]
pub struct RankingDocument<'a> {
    /// [`OUTPUT_VERSION`].
    pub version: u32,
    /// The ranking (its `prior_entropy`, `prior_std`, `lambda` and `views`).
    #[serde(flatten)]
    pub ranking: &'a Ranking,
}

/// `nbv select --format json`: the output version, the method's name and lambda, then
/// the library's [`Selection`] as it serialises itself.
#[derive(Debug, Serialize)]
pub struct SelectionDocument<'a> {
    /// [`OUTPUT_VERSION`].
    pub version: u32,
    /// `"greedy"` or `"distorted"`.
    pub method: &'static str,
    /// The trade-off the scores use (nats per unit cost).
    pub lambda: f64,
    /// The selection (picks, totals, bound, posterior std, visits).
    #[serde(flatten)]
    pub selection: &'a Selection,
}

/// Pretty JSON with a trailing newline, the text every command prints.
///
/// ```
/// let text = nbv_scene::output::json_text(&serde_json::json!({"version": 1}))?;
/// assert_eq!(text, "{\n  \"version\": 1\n}\n");
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn json_text<T: Serialize + ?Sized>(doc: &T) -> Result<String, SceneError> {
    let mut text = serde_json::to_string_pretty(doc)
        .map_err(|e| field(".", format!("cannot serialise: {e}")))?;
    text.push('\n');
    Ok(text)
}

/// The text of `nbv rank --format json --top N` for `ranking` (`top = usize::MAX` for
/// every view). Errors when the ranking holds a non-finite number
/// ([`first_non_finite`]), which JSON cannot hold.
///
/// ```
/// # use nbv::rank::RankOptions;
/// let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../examples/scenes/demo.json"))?;
/// let ranking = scene.to_problem()?.rank(&RankOptions::default())?;
/// let doc: serde_json::Value = serde_json::from_str(&nbv_scene::output::ranking_json(&ranking, usize::MAX)?)?;
/// assert_eq!(doc["views"].as_array().map(Vec::len), Some(scene.candidates.len()));
/// approx::assert_relative_eq!(doc["lambda"].as_f64().unwrap_or(f64::NAN), 2.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn ranking_json(ranking: &Ranking, top: usize) -> Result<String, SceneError> {
    let top = ranking.top(top);
    let doc = RankingDocument {
        version: OUTPUT_VERSION,
        ranking: &top,
    };
    check_finite(&doc)?;
    json_text(&doc)
}

/// The text of `nbv select --format json` for `selection`, picked by `method`
/// (`"greedy"` or `"distorted"`) under `lambda`. Errors on a non-finite number, as
/// [`ranking_json`] does.
///
/// ```
/// use nbv::select::SelectOptions;
/// let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../examples/scenes/demo.json"))?;
/// let problem = scene.to_problem()?;
/// let selection = problem.select(&SelectOptions::new(3))?;
/// let text = nbv_scene::output::selection_json(&selection, "greedy", problem.lambda())?;
/// let doc: serde_json::Value = serde_json::from_str(&text)?;
/// assert_eq!(doc["method"], "greedy");
/// assert_eq!(doc["selected"].as_array().map(Vec::len), Some(3));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn selection_json(
    selection: &Selection,
    method: &'static str,
    lambda: f64,
) -> Result<String, SceneError> {
    let doc = SelectionDocument {
        version: OUTPUT_VERSION,
        method,
        lambda,
        selection,
    };
    check_finite(&doc)?;
    json_text(&doc)
}

/// The path and value of the first non-finite number in `value`, in serialisation order
/// (`views[3].score`), or `None` when every number is finite. serde_json would write such
/// a number as `null`; the commands refuse to print it instead.
///
/// ```
/// let doc = serde_json::json!({"views": [{"score": 1.0}]});
/// assert_eq!(nbv_scene::output::first_non_finite(&doc), None);
/// let bad = [1.0, f64::INFINITY];
/// assert_eq!(nbv_scene::output::first_non_finite(&bad), Some(("[1]".to_owned(), f64::INFINITY)));
/// ```
pub fn first_non_finite<T: Serialize + ?Sized>(value: &T) -> Option<(String, f64)> {
    crate::finite::first_non_finite(value)
}

/// The error of a document holding a non-finite number.
fn check_finite<T: Serialize + ?Sized>(doc: &T) -> Result<(), SceneError> {
    match first_non_finite(doc) {
        None => Ok(()),
        Some((path, value)) => Err(field(
            path,
            format!(
                "the result is not a finite number: {value} (the inputs are too extreme for \
                 f64 arithmetic)"
            ),
        )),
    }
}
