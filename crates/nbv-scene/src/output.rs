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
    let cannot = |e: &dyn std::fmt::Display| field(".", format!("cannot serialise: {e}"));
    let mut bytes = Vec::with_capacity(INITIAL_TEXT_BYTES);
    doc.serialize(&mut serde_json::Serializer::with_formatter(
        &mut bytes,
        Pretty::default(),
    ))
    .map_err(|e| cannot(&e))?;
    bytes.push(b'\n');
    // serde_json writes UTF-8 only; the check is one fast pass over the text.
    String::from_utf8(bytes).map_err(|e| cannot(&e))
}

/// The text buffer's first size: a document of a few views fits, and a long one grows
/// from here by doubling.
const INITIAL_TEXT_BYTES: usize = 4096;

/// serde_json's `PrettyFormatter` with its two-space indent, byte for byte, but each
/// line break and its indent written at once: serde_json writes the indent one level at
/// a time, and on `nbv rank`'s document (most lines four or five levels deep) those small
/// writes were most of the writing.
#[derive(Default)]
struct Pretty {
    /// Nesting depth of the value being written.
    depth: usize,
    /// Whether the array or object just closed had an element.
    has_value: bool,
}

/// `",\n"` and the deepest indent written at once; deeper lines add the rest in pieces.
const BREAK_AND_INDENT: &[u8; 2 + 2 * 32] =
    b",\n                                                                ";

impl Pretty {
    /// A line break (after a comma unless `first`) and the indent of the current depth.
    fn line<W: ?Sized + std::io::Write>(&self, w: &mut W, first: bool) -> std::io::Result<()> {
        let start = usize::from(first);
        let indent = 2 * self.depth;
        let max_indent = BREAK_AND_INDENT.len() - 2;
        w.write_all(&BREAK_AND_INDENT[start..2 + indent.min(max_indent)])?;
        let mut rest = indent.saturating_sub(max_indent);
        while rest > 0 {
            let n = rest.min(max_indent);
            w.write_all(&BREAK_AND_INDENT[2..2 + n])?;
            rest -= n;
        }
        Ok(())
    }

    fn close<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        bracket: &[u8],
    ) -> std::io::Result<()> {
        self.depth -= 1;
        if self.has_value {
            self.line(w, true)?;
        }
        w.write_all(bracket)
    }
}

impl serde_json::ser::Formatter for Pretty {
    fn begin_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.depth += 1;
        self.has_value = false;
        w.write_all(b"[")
    }

    fn end_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.close(w, b"]")
    }

    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.line(w, first)
    }

    fn end_array_value<W: ?Sized + std::io::Write>(&mut self, _w: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }

    fn begin_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.depth += 1;
        self.has_value = false;
        w.write_all(b"{")
    }

    fn end_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.close(w, b"}")
    }

    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.line(w, first)
    }

    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + std::io::Write>(&mut self, _w: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }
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

#[cfg(test)]
mod tests {
    use super::json_text;

    /// What serde_json's own pretty printer writes, with the trailing newline.
    fn serde_json_pretty(doc: &serde_json::Value) -> String {
        let mut text = serde_json::to_string_pretty(doc).unwrap();
        text.push('\n');
        text
    }

    #[test]
    fn the_text_is_serde_json_pretty_text_byte_for_byte() {
        let mut deep = serde_json::json!([1, {"k": []}]);
        for depth in 0..80 {
            deep = if depth % 2 == 0 {
                serde_json::json!([deep, [], {}])
            } else {
                serde_json::json!({"a": deep, "b": {}, "c": [[]], "e": "\u{e9}\"\n"})
            };
        }
        for doc in [
            serde_json::json!(1.5),
            serde_json::json!([]),
            serde_json::json!({}),
            serde_json::json!({"version": 1, "views": [{"id": "v0", "std": [0.1, -2e-300]}]}),
            serde_json::json!([[[]], [{}], {"x": [1, [2, [3]]]}]),
            deep,
        ] {
            assert_eq!(json_text(&doc).unwrap(), serde_json_pretty(&doc));
        }
    }
}
