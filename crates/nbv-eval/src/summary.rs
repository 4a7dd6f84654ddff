//! Per-policy summary statistics over a suite's scenes: the mean of each record field and
//! its 95 % confidence interval, Student's t: mean ± t₀.₉₇₅,ₙ₋₁ · s / √n, with s the sample
//! standard deviation (n − 1 in the denominator) over the n scenes that have the field.
//!
//! The interval treats the scenes as a sample from the population of scenes the suite
//! stands for; it says nothing about the spread within a scene (trials are averaged into
//! each record first).

use std::fmt::Write as _;

use serde::Serialize;

use crate::{EvalRecord, Policy};

/// Bisection steps of [`t_quantile_975`]: from a bracket of width 1000 to below 1e-12.
const T_QUANTILE_BISECTIONS: usize = 64;

/// Upper end of [`t_quantile_975`]'s bracket (t₀.₉₇₅,₁ ≈ 12.7).
const T_QUANTILE_BRACKET: f64 = 1000.0;

/// A sample's mean and the half width of its 95 % t interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// Values summarised.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// t₀.₉₇₅,ₙ₋₁ · s / √n; `None` for fewer than two values.
    pub half_width: Option<f64>,
}

impl Interval {
    /// The mean and 95 % t interval of `values`; `None` when there are none.
    ///
    /// ```
    /// use nbv_eval::summary::Interval;
    /// // Mean 2, s = 1, n = 3: half width t(0.975, 2) / √3 = 4.302653 / 1.732051.
    /// let i = Interval::of(&[1.0, 2.0, 3.0]).unwrap();
    /// approx::assert_relative_eq!(i.mean, 2.0);
    /// approx::assert_relative_eq!(i.half_width.unwrap(), 4.302_652_729_7 / 3f64.sqrt(), max_relative = 1e-9);
    /// assert_eq!(Interval::of(&[5.0]).unwrap().half_width, None);
    /// assert!(Interval::of(&[]).is_none());
    /// ```
    pub fn of(values: &[f64]) -> Option<Self> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let half_width = (n >= 2).then(|| {
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            t_quantile_975(n - 1) * (var / n as f64).sqrt()
        });
        Some(Self {
            n,
            mean,
            half_width,
        })
    }
}

/// P(|T| ≤ t) for Student's t with `df` ≥ 1 degrees of freedom, by the finite series for
/// integer degrees of freedom (Abramowitz & Stegun 26.7.3 and 26.7.4) in θ = atan(t/√df).
///
/// ```
/// // df = 1 is the Cauchy distribution: P(|T| ≤ 1) = ½.
/// approx::assert_relative_eq!(nbv_eval::summary::t_two_sided_probability(1.0, 1), 0.5, epsilon = 1e-15);
/// ```
pub fn t_two_sided_probability(t: f64, df: usize) -> f64 {
    let df = df.max(1);
    let theta = (t.abs() / (df as f64).sqrt()).atan();
    let (s, c) = theta.sin_cos();
    let c2 = c * c;
    if df.is_multiple_of(2) {
        let mut term = 1.0;
        let mut sum = 1.0;
        for j in 1..=(df - 2) / 2 {
            term *= (2 * j - 1) as f64 / (2 * j) as f64 * c2;
            sum += term;
        }
        s * sum
    } else if df == 1 {
        theta * std::f64::consts::FRAC_2_PI
    } else {
        let mut term = c;
        let mut sum = c;
        for j in 1..=(df - 3) / 2 {
            term *= (2 * j) as f64 / (2 * j + 1) as f64 * c2;
            sum += term;
        }
        std::f64::consts::FRAC_2_PI * (theta + s * sum)
    }
}

/// t₀.₉₇₅ with `df` degrees of freedom: the t with P(|T| ≤ t) = 0.95, by bisection on
/// [`t_two_sided_probability`].
///
/// ```
/// use nbv_eval::summary::t_quantile_975;
/// approx::assert_relative_eq!(t_quantile_975(1), 12.706_204_736, max_relative = 1e-9);
/// approx::assert_relative_eq!(t_quantile_975(19), 2.093_024_054, max_relative = 1e-9);
/// ```
pub fn t_quantile_975(df: usize) -> f64 {
    let (mut lo, mut hi) = (0.0, T_QUANTILE_BRACKET);
    for _ in 0..T_QUANTILE_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if t_two_sided_probability(mid, df) < 0.95 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// One policy's summary over the scenes of a suite (the rows of the Markdown table).
/// Fields that are `None` in a record (the ratio to an optimum not computed) are left out
/// of that field's sample, so its `n` can be smaller than `scenes`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolicySummary {
    /// The policy.
    pub policy: Policy,
    /// Scenes with a record of this policy.
    pub scenes: usize,
    /// Total gain of the k picks, nats.
    pub total_gain: Option<Interval>,
    /// Total score, gain − λ·cost.
    pub total_score: Option<Interval>,
    /// Gain over the scene's upper bound.
    pub ratio_to_bound: Option<Interval>,
    /// Gain over the exhaustive optimum (scenes where the oracle ran).
    pub ratio_to_optimum: Option<Interval>,
    /// Views until the stopping rule fired.
    pub views_to_stop: Option<Interval>,
    /// Final translation error, metres.
    pub final_translation_error: Option<Interval>,
    /// Final rotation error, radians.
    pub final_rotation_error: Option<Interval>,
    /// Final NEES.
    pub mean_nees: Option<Interval>,
    /// Wall time, seconds.
    pub seconds: Option<Interval>,
}

/// One [`PolicySummary`] per policy present in `records`, in [`Policy::ALL`] order.
///
/// ```
/// use nbv_eval::{EvalSpec, Policy, Suite, SuiteScene, run_suite, summary::summarise};
/// let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenes/demo.json");
/// let suite = Suite {
///     name: "doc".into(),
///     scenes: vec![SuiteScene { label: "demo".into(), path: demo.into() }],
///     spec: EvalSpec { policies: vec![Policy::Ring], ..EvalSpec::new(2)? },
/// };
/// let records = run_suite(&suite, 1)?.records;
/// let rows = summarise(&records);
/// assert_eq!(rows.len(), 1);
/// approx::assert_relative_eq!(rows[0].total_gain.unwrap().mean, records[0].total_gain);
/// # Ok::<(), nbv_eval::EvalError>(())
/// ```
pub fn summarise(records: &[EvalRecord]) -> Vec<PolicySummary> {
    Policy::ALL
        .into_iter()
        .filter_map(|policy| {
            let rows: Vec<&EvalRecord> = records.iter().filter(|r| r.policy == policy).collect();
            if rows.is_empty() {
                return None;
            }
            let field = |f: fn(&EvalRecord) -> Option<f64>| {
                Interval::of(&rows.iter().filter_map(|r| f(r)).collect::<Vec<_>>())
            };
            Some(PolicySummary {
                policy,
                scenes: rows.len(),
                total_gain: field(|r| Some(r.total_gain)),
                total_score: field(|r| Some(r.total_score)),
                ratio_to_bound: field(|r| r.ratio_to_bound),
                ratio_to_optimum: field(|r| r.ratio_to_optimum),
                views_to_stop: field(|r| Some(r.views_to_stop)),
                final_translation_error: field(|r| Some(r.final_translation_error)),
                final_rotation_error: field(|r| Some(r.final_rotation_error)),
                mean_nees: field(|r| Some(r.mean_nees)),
                seconds: field(|r| Some(r.seconds)),
            })
        })
        .collect()
}

/// Millimetres per metre (the tables' unit for translation errors).
const MM_PER_M: f64 = 1e3;
/// Milliradians per radian (the tables' unit for rotation errors).
const MRAD_PER_RAD: f64 = 1e3;

/// `mean ± half` with `digits` decimals, `mean` alone for one value, `–` for none; every
/// value multiplied by `scale`.
fn cell(i: Option<Interval>, scale: f64, digits: usize) -> String {
    match i {
        None => "–".into(),
        Some(Interval {
            mean,
            half_width: None,
            ..
        }) => format!("{:.digits$}", mean * scale),
        Some(Interval {
            mean,
            half_width: Some(h),
            ..
        }) => format!("{:.digits$} ± {:.digits$}", mean * scale, h * scale),
    }
}

/// The column headers of the summary tables, with units.
pub const SUMMARY_HEADERS: [&str; 10] = [
    "policy",
    "scenes",
    "gain/nats",
    "gain/bound",
    "gain/optimum",
    "views to stop",
    "final err t/mm",
    "final err r/mrad",
    "NEES",
    "time/s",
];

/// The cells of the summary tables, one row per policy (means ± 95 % half widths; errors
/// in mm and mrad, as every `nbv` table shows them).
///
/// ```
/// use nbv_eval::summary::{Interval, PolicySummary, summary_cells};
/// let i = |m| Some(Interval { n: 2, mean: m, half_width: Some(0.5 * m) });
/// let row = PolicySummary { policy: nbv_eval::Policy::Greedy, scenes: 2, total_gain: i(2.0), total_score: i(2.0),
///     ratio_to_bound: i(0.9), ratio_to_optimum: None, views_to_stop: i(4.0), final_translation_error: i(0.002),
///     final_rotation_error: i(0.01), mean_nees: i(6.0), seconds: i(0.1) };
/// let cells = summary_cells(&[row]);
/// assert_eq!(cells[0][2], "2.000 ± 1.000");
/// assert_eq!(cells[0][4], "–");
/// assert_eq!(cells[0][6], "2.000 ± 1.000");
/// ```
pub fn summary_cells(rows: &[PolicySummary]) -> Vec<[String; 10]> {
    rows.iter()
        .map(|r| {
            [
                r.policy.name().to_owned(),
                r.scenes.to_string(),
                cell(r.total_gain, 1.0, 3),
                cell(r.ratio_to_bound, 1.0, 3),
                cell(r.ratio_to_optimum, 1.0, 3),
                cell(r.views_to_stop, 1.0, 2),
                cell(r.final_translation_error, MM_PER_M, 3),
                cell(r.final_rotation_error, MRAD_PER_RAD, 3),
                cell(r.mean_nees, 1.0, 2),
                cell(r.seconds, 1.0, 3),
            ]
        })
        .collect()
}

/// The Markdown summary: a heading naming the suite, one row per policy with means and
/// 95 % t intervals over the scenes, and a note on how the interval is computed.
///
/// ```
/// use nbv_eval::summary::{Interval, PolicySummary, markdown};
/// let one = Some(Interval { n: 1, mean: 1.5, half_width: None });
/// let row = PolicySummary { policy: nbv_eval::Policy::Ring, scenes: 1, total_gain: one, total_score: one,
///     ratio_to_bound: one, ratio_to_optimum: None, views_to_stop: one, final_translation_error: one,
///     final_rotation_error: one, mean_nees: one, seconds: one };
/// let text = markdown("standard", 3, &[row]);
/// assert!(text.starts_with("## Suite `standard`: 1 scenes, k = 3\n"));
/// assert!(text.contains("| ring | 1 | 1.500 |"));
/// ```
pub fn markdown(suite_name: &str, k: usize, rows: &[PolicySummary]) -> String {
    let scenes = rows.iter().map(|r| r.scenes).max().unwrap_or(0);
    let mut out = format!("## Suite `{suite_name}`: {scenes} scenes, k = {k}\n\n");
    let _ = writeln!(out, "| {} |", SUMMARY_HEADERS.join(" | "));
    let _ = writeln!(out, "|{}", SUMMARY_HEADERS.map(|_| " --- |").concat());
    for cells in summary_cells(rows) {
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    out.push_str(
        "\nMean ± half width of the 95 % Student t interval over the scenes \
         (t₀.₉₇₅,ₙ₋₁ · s / √n); each scene's loop values are means over its trials. \
         gain/optimum only over scenes where the exhaustive oracle ran.\n",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Γ((ν+1)/2) / Γ(ν/2), by the recursion r(ν + 2) = r(ν) (ν + 1) / ν.
    fn gamma_ratio(df: usize) -> f64 {
        let pi = std::f64::consts::PI;
        let mut r = if df % 2 == 1 {
            1.0 / pi.sqrt()
        } else {
            pi.sqrt() / 2.0
        };
        let mut nu = 2 - df % 2;
        while nu < df {
            r *= (nu + 1) as f64 / nu as f64;
            nu += 2;
        }
        r
    }

    /// Brute force: Simpson's rule on Student's density over [−t, t].
    fn simpson_probability(t: f64, df: usize) -> f64 {
        let nu = df as f64;
        let c = gamma_ratio(df) / (nu * std::f64::consts::PI).sqrt();
        let pdf = |x: f64| c * (1.0 + x * x / nu).powf(-(nu + 1.0) / 2.0);
        let steps = 20_000;
        let h = t / steps as f64;
        let mut sum = pdf(0.0) + pdf(t);
        for i in 1..steps {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * pdf(i as f64 * h);
        }
        2.0 * sum * h / 3.0
    }

    #[test]
    fn series_matches_numerical_integration() {
        for df in 1..=40 {
            for t in [0.3, 1.0, 2.0, 2.5, 4.0] {
                let series = t_two_sided_probability(t, df);
                let brute = simpson_probability(t, df);
                approx::assert_relative_eq!(series, brute, max_relative = 1e-10);
            }
            let q = t_quantile_975(df);
            approx::assert_relative_eq!(simpson_probability(q, df), 0.95, max_relative = 1e-10);
        }
    }

    #[test]
    fn quantiles_match_the_printed_table() {
        // Student's t table, two-sided 95 % (e.g. NIST/SEMATECH e-Handbook 1.3.6.7.2).
        for (df, t) in [
            (1, 12.706),
            (2, 4.303),
            (5, 2.571),
            (10, 2.228),
            (30, 2.042),
        ] {
            approx::assert_abs_diff_eq!(t_quantile_975(df), t, epsilon = 5e-4);
        }
        // Large df approaches the normal 1.959964.
        approx::assert_abs_diff_eq!(t_quantile_975(10_000), 1.96, epsilon = 1e-3);
    }
}
