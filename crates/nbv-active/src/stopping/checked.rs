//! File shapes of the stopping rules, each turned into the real type through its validated
//! `try_` constructor, so a rule read from JSON obeys exactly the checks a rule built in code
//! does (serde's `try_from`; the error names the offending field).
//!
//! Public are only the field shapes of the rules that have no type of their own
//! ([`MaxViewsFile`], [`MaxCostFile`], [`AnyOfFile`]): a reader that must say which field
//! of such a rule is wrong (serde reports no path inside an internally tagged value)
//! reads the fields through them, so its check is the one the rule file uses.

use nalgebra::{Matrix6, Vector6};
use serde::Deserialize;

use super::{
    DirectionGroup, DirectionStdRule, IntervalKind, MonteCarloSettings, PoseErrorRule, PoseMetric,
    StoppingRule, SuccessEstimator, SuccessRegion, SuccessRule, fixed_serde,
};
use crate::ActiveError;

/// [`DirectionGroup`] as written in a file.
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a direction group {\"name\": ..., \"directions\": [[6 numbers], ...], \"max_std\": ...}"
)]
pub(super) struct DirectionGroupFile {
    name: String,
    #[serde(with = "fixed_serde::vec_of_vec6")]
    directions: Vec<Vector6<f64>>,
    max_std: f64,
}

impl TryFrom<DirectionGroupFile> for DirectionGroup {
    type Error = ActiveError;
    fn try_from(f: DirectionGroupFile) -> Result<Self, ActiveError> {
        Self::try_new(f.name, f.directions, f.max_std)
    }
}

/// [`DirectionStdRule`] as written in a file.
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a direction_std rule {\"kind\": \"direction_std\", \"groups\": [...]}"
)]
pub(super) struct DirectionStdRuleFile {
    groups: Vec<DirectionGroup>,
}

impl TryFrom<DirectionStdRuleFile> for DirectionStdRule {
    type Error = ActiveError;
    fn try_from(f: DirectionStdRuleFile) -> Result<Self, ActiveError> {
        Self::try_new(f.groups)
    }
}

/// [`SuccessRegion`] as written in a file.
#[derive(Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    expecting = "a success region object {\"kind\": \"box\" | \"ellipsoid\", ...}"
)]
pub(super) enum SuccessRegionFile {
    Box(BoxRegionFile),
    Ellipsoid(EllipsoidRegionFile),
}

/// A `box` region's fields (a struct, so that a message says what the region looks like).
#[derive(Deserialize)]
#[serde(
    expecting = "a box region {\"kind\": \"box\", \"d_box_d_xi\": [6 rows of 6], \"half_widths\": [6 numbers]}"
)]
pub(super) struct BoxRegionFile {
    #[serde(with = "fixed_serde::mat6")]
    d_box_d_xi: Matrix6<f64>,
    #[serde(with = "fixed_serde::vec6_or_inf")]
    half_widths: Vector6<f64>,
}

/// An `ellipsoid` region's fields.
#[derive(Deserialize)]
#[serde(expecting = "an ellipsoid region {\"kind\": \"ellipsoid\", \"a\": [6 rows of 6]}")]
pub(super) struct EllipsoidRegionFile {
    #[serde(with = "fixed_serde::mat6")]
    a: Matrix6<f64>,
}

impl TryFrom<SuccessRegionFile> for SuccessRegion {
    type Error = ActiveError;
    fn try_from(f: SuccessRegionFile) -> Result<Self, ActiveError> {
        match f {
            SuccessRegionFile::Box(BoxRegionFile {
                d_box_d_xi,
                half_widths,
            }) => Self::try_box(d_box_d_xi, half_widths),
            SuccessRegionFile::Ellipsoid(EllipsoidRegionFile { a }) => Self::try_ellipsoid(a),
        }
    }
}

/// [`MonteCarloSettings`] as written in a file.
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "Monte Carlo settings {\"samples\": ..., \"seed\": ..., \"confidence\": ..., \"interval\": ...}"
)]
pub(super) struct MonteCarloSettingsFile {
    samples: u64,
    seed: u64,
    confidence: f64,
    interval: IntervalKind,
}

impl TryFrom<MonteCarloSettingsFile> for MonteCarloSettings {
    type Error = ActiveError;
    fn try_from(f: MonteCarloSettingsFile) -> Result<Self, ActiveError> {
        Self::try_new(f.samples, f.seed, f.confidence, f.interval)
    }
}

/// [`SuccessRule`] as written in a file.
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a success_probability rule {\"kind\": \"success_probability\", \"region\": ..., \"min_probability\": ..., \"estimator\": ...}"
)]
pub(super) struct SuccessRuleFile {
    region: SuccessRegion,
    min_probability: f64,
    estimator: SuccessEstimator,
}

impl TryFrom<SuccessRuleFile> for SuccessRule {
    type Error = ActiveError;
    fn try_from(f: SuccessRuleFile) -> Result<Self, ActiveError> {
        Self::try_new(f.region, f.min_probability, f.estimator)
    }
}

/// [`PoseErrorRule`] as written in a file.
#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a pose_error rule {\"kind\": \"pose_error\", \"metric\": ..., \"max_error\": ..., \"min_probability\": ..., \"monte_carlo\": ...}"
)]
pub(super) struct PoseErrorRuleFile {
    metric: PoseMetric,
    max_error: f64,
    min_probability: f64,
    monte_carlo: MonteCarloSettings,
}

impl TryFrom<PoseErrorRuleFile> for PoseErrorRule {
    type Error = ActiveError;
    fn try_from(f: PoseErrorRuleFile) -> Result<Self, ActiveError> {
        Self::try_new(f.metric, f.max_error, f.min_probability, f.monte_carlo)
    }
}

/// [`StoppingRule`] as written in a file.
#[derive(Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    expecting = "a stop rule object {\"kind\": \"max_views\" | \"max_cost\" | \"direction_std\" | \"success_probability\" | \"pose_error\" | \"any_of\", ...}"
)]
pub(super) enum StoppingRuleFile {
    DirectionStd(DirectionStdRule),
    SuccessProbability(Box<SuccessRule>),
    PoseError(Box<PoseErrorRule>),
    MaxViews(MaxViewsFile),
    MaxCost(MaxCostFile),
    AnyOf(AnyOfFile),
}

// The fields of the rules that have no struct of their own, as structs so that a
// message says what the rule looks like (a struct variant's says
// `struct variant StoppingRuleFile::MaxViews`), and so that, like every other rule
// shape, they refuse unknown fields (the struct variants ignored them).

/// `max_views`'s fields.
///
/// ```
/// use nbv_active::stopping::checked::MaxViewsFile;
/// assert!(serde_json::from_str::<MaxViewsFile>(r#"{"views": 3}"#).is_ok());
/// assert!(serde_json::from_str::<MaxViewsFile>(r#"{"views": 3, "veiws": 4}"#).is_err());
/// ```
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a max_views rule {\"kind\": \"max_views\", \"views\": N}"
)]
pub struct MaxViewsFile {
    views: usize,
}

/// `max_cost`'s fields (the budget's check is the rule's, [`StoppingRule::try_max_cost`]).
///
/// ```
/// use nbv_active::stopping::checked::MaxCostFile;
/// let err = serde_json::from_str::<MaxCostFile>(r#"{"cost": "2"}"#).unwrap_err();
/// assert!(err.to_string().contains("expected f64"), "{err}");
/// ```
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a max_cost rule {\"kind\": \"max_cost\", \"cost\": C}"
)]
pub struct MaxCostFile {
    cost: f64,
}

/// `any_of`'s fields (at least one rule is the rule's check, [`StoppingRule::try_any_of`]).
///
/// ```
/// use nbv_active::stopping::checked::AnyOfFile;
/// assert!(serde_json::from_str::<AnyOfFile>(r#"{"rules": [{"kind": "max_views", "views": 2}]}"#).is_ok());
/// assert!(serde_json::from_str::<AnyOfFile>(r#"{"rules": "x"}"#).is_err());
/// ```
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an any_of rule {\"kind\": \"any_of\", \"rules\": [...]}"
)]
pub struct AnyOfFile {
    rules: Vec<StoppingRule>,
}

impl TryFrom<StoppingRuleFile> for StoppingRule {
    type Error = ActiveError;
    fn try_from(f: StoppingRuleFile) -> Result<Self, ActiveError> {
        match f {
            StoppingRuleFile::DirectionStd(rule) => Ok(Self::DirectionStd(rule)),
            StoppingRuleFile::SuccessProbability(rule) => Ok(Self::SuccessProbability(rule)),
            StoppingRuleFile::PoseError(rule) => Ok(Self::PoseError(rule)),
            StoppingRuleFile::MaxViews(MaxViewsFile { views }) => Ok(Self::MaxViews { views }),
            StoppingRuleFile::MaxCost(MaxCostFile { cost }) => Self::try_max_cost(cost),
            StoppingRuleFile::AnyOf(AnyOfFile { rules }) => Self::try_any_of(rules),
        }
    }
}
