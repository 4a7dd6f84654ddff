//! File shapes of the stopping rules, each turned into the real type through its validated
//! `try_` constructor, so a rule read from JSON obeys exactly the checks a rule built in code
//! does (serde's `try_from`; the error names the offending field).

use nalgebra::{Matrix6, Vector6};
use serde::Deserialize;

use super::{
    DirectionGroup, DirectionStdRule, IntervalKind, MonteCarloSettings, PoseErrorRule, PoseMetric,
    StoppingRule, SuccessEstimator, SuccessRegion, SuccessRule, fixed_serde,
};
use crate::ActiveError;

/// [`DirectionGroup`] as written in a file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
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
    Box {
        #[serde(with = "fixed_serde::mat6")]
        d_box_d_xi: Matrix6<f64>,
        #[serde(with = "fixed_serde::vec6_or_inf")]
        half_widths: Vector6<f64>,
    },
    Ellipsoid {
        #[serde(with = "fixed_serde::mat6")]
        a: Matrix6<f64>,
    },
}

impl TryFrom<SuccessRegionFile> for SuccessRegion {
    type Error = ActiveError;
    fn try_from(f: SuccessRegionFile) -> Result<Self, ActiveError> {
        match f {
            SuccessRegionFile::Box {
                d_box_d_xi,
                half_widths,
            } => Self::try_box(d_box_d_xi, half_widths),
            SuccessRegionFile::Ellipsoid { a } => Self::try_ellipsoid(a),
        }
    }
}

/// [`MonteCarloSettings`] as written in a file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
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
    MaxViews { views: usize },
    MaxCost { cost: f64 },
    AnyOf { rules: Vec<StoppingRule> },
}

impl TryFrom<StoppingRuleFile> for StoppingRule {
    type Error = ActiveError;
    fn try_from(f: StoppingRuleFile) -> Result<Self, ActiveError> {
        match f {
            StoppingRuleFile::DirectionStd(rule) => Ok(Self::DirectionStd(rule)),
            StoppingRuleFile::SuccessProbability(rule) => Ok(Self::SuccessProbability(rule)),
            StoppingRuleFile::PoseError(rule) => Ok(Self::PoseError(rule)),
            StoppingRuleFile::MaxViews { views } => Ok(Self::MaxViews { views }),
            StoppingRuleFile::MaxCost { cost } => Self::try_max_cost(cost),
            StoppingRuleFile::AnyOf { rules } => Self::try_any_of(rules),
        }
    }
}
