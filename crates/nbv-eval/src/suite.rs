//! Suites: a manifest or a folder of scenes, and what to run on them ([`EvalSpec`]).

use std::path::{Path, PathBuf};

use nbv_active::stopping::StoppingRule;
use serde::{Deserialize, Serialize};

use crate::EvalError;

/// The version of the manifest format this crate reads.
pub const MANIFEST_VERSION: u32 = 1;

/// The oracle enumerates every k-subset when there are at most this many (C(n, k) ≤ 10⁵):
/// about a tenth of a second of 6 × 6 factorisations per scene.
pub const ORACLE_MAX_SETS: u64 = 100_000;

/// The loop's stopping rule when a suite does not give one, as `nbv simulate`'s default:
/// every translation σ ≤ 1 mm and every rotation σ ≤ 10 mrad, or 10 views.
pub const DEFAULT_STOP: &str = "std:0.001,0.01+views:10";

/// The set size of a suite folder without a manifest.
pub const FOLDER_DEFAULT_K: usize = 3;

/// The file a suite folder may hold to act as its manifest.
pub const MANIFEST_FILE_NAME: &str = "suite.json";

/// A view-selection policy under evaluation. Each picks a set of `k` views on the scene's
/// prior belief, then drives the simulated loop: first its own picks in pick order, then
/// its continuation (see [`Policy::continuation`]) until the stopping rule fires.
///
/// ```
/// use nbv_eval::Policy;
/// let p: Policy = "distorted".parse()?;
/// assert_eq!(p, Policy::Distorted);
/// assert_eq!(p.name(), "distorted");
/// assert_eq!(Policy::ALL.len(), 6);
/// assert!("best".parse::<Policy>().is_err());
/// # Ok::<(), String>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Policy {
    /// Plain greedy on the score gain − λ·cost (`SelectionAlgorithm::Greedy`).
    Greedy,
    /// Lazy greedy: greedy's picks with fewer evaluations (`SelectionAlgorithm::LazyGreedy`).
    Lazy,
    /// Distorted greedy (Harshaw et al. 2019); may pick fewer than k views.
    Distorted,
    /// k distinct views drawn uniformly (seeded from the suite seed and the scene's index).
    Random,
    /// A fixed sweep that ignores the belief: candidates ordered by azimuth (then elevation,
    /// then id) of the camera centre about the prior mean, k of them evenly spaced along it.
    Ring,
    /// The exhaustive optimum of the score over all k-subsets, when C(n, k) ≤
    /// [`ORACLE_MAX_SETS`]; otherwise not computed.
    Oracle,
}

impl Policy {
    /// Every policy, in the order records and tables list them.
    pub const ALL: [Policy; 6] = [
        Policy::Greedy,
        Policy::Lazy,
        Policy::Distorted,
        Policy::Random,
        Policy::Ring,
        Policy::Oracle,
    ];

    /// The policy's name in manifests and records.
    ///
    /// ```
    /// assert_eq!(nbv_eval::Policy::Oracle.name(), "oracle");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Self::Greedy => "greedy",
            Self::Lazy => "lazy",
            Self::Distorted => "distorted",
            Self::Random => "random",
            Self::Ring => "ring",
            Self::Oracle => "oracle",
        }
    }

    /// What the loop takes once the policy's own picks are used up: `"score"` (the one
    /// scorer's gain − λ·cost, re-planned after each update) for greedy, lazy, distorted
    /// and oracle; `"random"` for random; `"sweep"` (the rest of the ring's sweep) for ring.
    ///
    /// ```
    /// assert_eq!(nbv_eval::Policy::Ring.continuation(), "sweep");
    /// ```
    pub fn continuation(self) -> &'static str {
        match self {
            Self::Random => "random",
            Self::Ring => "sweep",
            _ => "score",
        }
    }
}

impl std::fmt::Display for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Policy {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown policy `{s}` (use greedy, lazy, distorted, random, ring or oracle)"
                )
            })
    }
}

/// What to run on each scene of a suite.
///
/// ```
/// use nbv_eval::{EvalSpec, Policy};
/// let spec = EvalSpec::new(3)?;
/// assert_eq!(spec.policies, Policy::ALL);
/// assert_eq!((spec.k, spec.trials, spec.seed), (3, 1, 0));
/// assert!(EvalSpec::new(0).is_err());
/// # Ok::<(), nbv_eval::EvalError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EvalSpec {
    /// The policies, each once, in the order given.
    pub policies: Vec<Policy>,
    /// Views per selected set, ≥ 1 (fewer when a scene has fewer candidates).
    pub k: usize,
    /// Loop trials per scene and policy, ≥ 1; trial i of a scene has the same true pose and
    /// noise seeds under every policy.
    pub trials: usize,
    /// The suite seed; scene i's seeds derive from it and i only.
    pub seed: u64,
    /// The loop's stopping rule.
    pub stop: StoppingRule,
    /// The loop's hard cap on steps.
    pub max_steps: usize,
    /// The oracle runs when C(n, k) is at most this.
    pub oracle_max_sets: u64,
    /// Replaces every scene's `lambda` (nats per unit cost) when set; checked as a scene's
    /// is (finite, ≥ 0) when a scene is evaluated. `None`: each scene's own.
    pub lambda: Option<f64>,
}

impl EvalSpec {
    /// Every policy, `k` views, one trial, seed 0, the stopping rule [`DEFAULT_STOP`].
    ///
    /// Errors: `k` = 0 ([`EvalError::Spec`] on the field `k`).
    ///
    /// ```
    /// let spec = nbv_eval::EvalSpec::new(4)?;
    /// assert_eq!(spec.oracle_max_sets, 100_000);
    /// assert_eq!(nbv_eval::EvalSpec::new(0).unwrap_err().to_string(), "k: must be at least 1");
    /// # Ok::<(), nbv_eval::EvalError>(())
    /// ```
    pub fn new(k: usize) -> Result<Self, EvalError> {
        if k == 0 {
            return Err(EvalError::Spec {
                field: "k",
                message: "must be at least 1".into(),
            });
        }
        let stop = nbv_scene::rules::parse_stop(DEFAULT_STOP).map_err(|e| EvalError::Spec {
            field: "stop",
            message: e.to_string(),
        })?;
        Ok(Self {
            policies: Policy::ALL.to_vec(),
            k,
            trials: 1,
            seed: 0,
            stop,
            max_steps: nbv_active::active_loop::DEFAULT_LOOP_MAX_STEPS,
            oracle_max_sets: ORACLE_MAX_SETS,
            lambda: None,
        })
    }
}

/// A suite manifest as written (format version 1):
/// `{"version": 1, "name": ..., "scenes": [paths], "policies": [...], "k": K, "trials": T,
/// "seed": S, "stop": "std:0.001,0.01+views:10"}`. `name`, `policies` (default: all),
/// `trials` (1), `seed` (0) and `stop` ([`DEFAULT_STOP`]) are optional; unknown fields
/// are errors. Scene paths are relative to the manifest's folder.
///
/// ```
/// let m: nbv_eval::SuiteManifest = serde_json::from_str(r#"{"version": 1, "scenes": ["a.json"], "k": 2}"#)?;
/// assert_eq!(m.k, 2);
/// assert_eq!(m.trials, 1);
/// assert!(m.policies.is_none());
/// # Ok::<(), serde_json::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteManifest {
    /// Format version, 1.
    pub version: u32,
    /// The suite's name (titles of tables and plots); default: the manifest's folder name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Scene files, relative to the manifest's folder.
    pub scenes: Vec<PathBuf>,
    /// Policies to run (default: all six).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policies: Option<Vec<Policy>>,
    /// Views per selected set.
    pub k: usize,
    /// Loop trials per scene and policy.
    #[serde(default = "one")]
    pub trials: usize,
    /// Suite seed.
    #[serde(default)]
    pub seed: u64,
    /// Stopping rule in `--stop` syntax.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<String>,
}

fn one() -> usize {
    1
}

/// One scene of a suite: its label in records (the path as the manifest writes it) and
/// the path to read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SuiteScene {
    /// The path as written in the manifest (or the file name in a folder).
    pub label: String,
    /// The path to read (the manifest's folder joined with the label).
    pub path: PathBuf,
}

/// A suite ready to run: its name, scenes and spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Suite {
    /// Title of tables and plots.
    pub name: String,
    /// The scenes, in manifest order (folder: file-name order).
    pub scenes: Vec<SuiteScene>,
    /// What to run on each.
    pub spec: EvalSpec,
}

impl Suite {
    /// Reads a suite: a manifest file, a folder holding [`MANIFEST_FILE_NAME`], or a
    /// folder of scene files (every `*.json`, in file-name order, with
    /// [`EvalSpec::new`]`(`[`FOLDER_DEFAULT_K`]`)`). The scenes themselves are read when
    /// the suite runs, so that one bad scene does not stop the others.
    ///
    /// Errors: an unreadable file or folder, a manifest that is not valid (the error names
    /// the field), an empty folder.
    ///
    /// ```
    /// let dir = std::env::temp_dir().join(format!("nbv-eval-doc-{}", std::process::id()));
    /// std::fs::create_dir_all(&dir)?;
    /// std::fs::write(dir.join("suite.json"), r#"{"version": 1, "scenes": ["s.json"], "k": 2, "policies": ["greedy", "ring"]}"#)?;
    /// let suite = nbv_eval::Suite::from_path(&dir)?;
    /// assert_eq!(suite.scenes[0].path, dir.join("s.json"));
    /// assert_eq!(suite.spec.policies, [nbv_eval::Policy::Greedy, nbv_eval::Policy::Ring]);
    /// std::fs::write(dir.join("suite.json"), r#"{"version": 1, "scenes": [], "k": 0}"#)?;
    /// let err = nbv_eval::Suite::from_path(&dir).unwrap_err().to_string();
    /// assert!(err.ends_with("suite.json: k: must be at least 1"), "{err}");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_path(path: &Path) -> Result<Self, EvalError> {
        let read_err = |source| EvalError::Read {
            path: path.to_owned(),
            source,
        };
        let meta = std::fs::metadata(path).map_err(read_err)?;
        if !meta.is_dir() {
            return Self::from_manifest(path);
        }
        let manifest = path.join(MANIFEST_FILE_NAME);
        if manifest.is_file() {
            return Self::from_manifest(&manifest);
        }
        let mut labels = Vec::new();
        for entry in std::fs::read_dir(path).map_err(read_err)? {
            let entry = entry.map_err(read_err)?;
            let file = entry.path();
            if file.is_file() && file.extension().is_some_and(|e| e == "json") {
                labels.push(entry.file_name().to_string_lossy().into_owned());
            }
        }
        if labels.is_empty() {
            return Err(EvalError::EmptyFolder {
                path: path.to_owned(),
            });
        }
        labels.sort();
        Ok(Self {
            name: folder_name(path),
            scenes: labels
                .into_iter()
                .map(|label| SuiteScene {
                    path: path.join(&label),
                    label,
                })
                .collect(),
            spec: EvalSpec::new(FOLDER_DEFAULT_K)?,
        })
    }

    /// Reads a manifest file (see [`SuiteManifest`]).
    fn from_manifest(path: &Path) -> Result<Self, EvalError> {
        let text = std::fs::read_to_string(path).map_err(|source| EvalError::Read {
            path: path.to_owned(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new(""));
        Self::from_manifest_str(&text, path, base)
    }

    /// Parses manifest text `text`, read from `path` (for errors), resolving scene paths
    /// against `base_dir`.
    ///
    /// ```
    /// use std::path::Path;
    /// let text = r#"{"version": 1, "scenes": ["a.json"], "k": 2, "policies": ["greedy", "nope"]}"#;
    /// let err = nbv_eval::Suite::from_manifest_str(text, Path::new("s.json"), Path::new("")).unwrap_err();
    /// assert!(err.to_string().starts_with("s.json: policies[1]: unknown variant `nope`"), "{err}");
    /// let ok = r#"{"version": 1, "scenes": ["a.json"], "k": 2}"#;
    /// let suite = nbv_eval::Suite::from_manifest_str(ok, Path::new("b/s.json"), Path::new("b"))?;
    /// assert_eq!(suite.name, "b");
    /// assert_eq!(suite.scenes[0].path, Path::new("b/a.json"));
    /// # Ok::<(), nbv_eval::EvalError>(())
    /// ```
    pub fn from_manifest_str(text: &str, path: &Path, base_dir: &Path) -> Result<Self, EvalError> {
        let bad = |field: &str, message: String| EvalError::Manifest {
            path: path.to_owned(),
            field: field.to_owned(),
            message,
        };
        let de = &mut serde_json::Deserializer::from_str(text);
        let manifest: SuiteManifest = serde_path_to_error::deserialize(de).map_err(|e| {
            let field = e.path().to_string();
            bad(&field, e.into_inner().to_string())
        })?;
        if manifest.version != MANIFEST_VERSION {
            return Err(bad(
                "version",
                format!(
                    "unsupported version {} (this build reads {MANIFEST_VERSION})",
                    manifest.version
                ),
            ));
        }
        if manifest.k == 0 {
            return Err(bad("k", "must be at least 1".into()));
        }
        if manifest.trials == 0 {
            return Err(bad("trials", "must be at least 1".into()));
        }
        if manifest.scenes.is_empty() {
            return Err(bad("scenes", "lists no scene".into()));
        }
        let policies = manifest.policies.unwrap_or_else(|| Policy::ALL.to_vec());
        if policies.is_empty() {
            return Err(bad("policies", "lists no policy".into()));
        }
        for (i, p) in policies.iter().enumerate() {
            if policies[..i].contains(p) {
                return Err(bad(
                    &format!("policies[{i}]"),
                    format!("`{p}` is listed twice"),
                ));
            }
        }
        let stop = match &manifest.stop {
            Some(s) => nbv_scene::rules::parse_stop(s).map_err(|e| bad("stop", e.to_string()))?,
            None => nbv_scene::rules::parse_stop(DEFAULT_STOP)
                .map_err(|e| bad("stop", e.to_string()))?,
        };
        let spec = EvalSpec {
            policies,
            k: manifest.k,
            trials: manifest.trials,
            seed: manifest.seed,
            stop,
            ..EvalSpec::new(manifest.k)?
        };
        Ok(Self {
            name: manifest.name.unwrap_or_else(|| folder_name(base_dir)),
            scenes: manifest
                .scenes
                .iter()
                .map(|p| SuiteScene {
                    label: p.display().to_string(),
                    path: base_dir.join(p),
                })
                .collect(),
            spec,
        })
    }
}

/// The last component of a folder (`"suite"` when there is none, as for `.`).
fn folder_name(dir: &Path) -> String {
    let absolute = std::path::absolute(dir).unwrap_or_else(|_| dir.to_owned());
    absolute
        .file_name()
        .map_or_else(|| "suite".into(), |n| n.to_string_lossy().into_owned())
}
