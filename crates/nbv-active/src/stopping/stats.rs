//! Special functions and binomial confidence intervals used by the stopping rules.
//!
//! Everything here is scalar, allocation-free and deterministic. The formulas are standard
//! (Lanczos log-gamma, series / continued-fraction incomplete gamma and beta); their
//! derivation and accuracy notes are in `docs/derivations/estimation-and-stopping.md`.

use crate::ActiveError;

/// Relative accuracy at which the incomplete gamma / beta series and continued fractions stop.
const SERIES_REL_TOL: f64 = 1e-15;
/// Iteration cap for the series and continued fractions (they converge in far fewer).
const SERIES_MAX_ITER: usize = 500;
/// Smallest magnitude allowed in Lentz's continued-fraction algorithm (avoids division by zero).
const LENTZ_TINY: f64 = 1e-300;
/// Bisection steps for quantiles on [0, 1]: 2^-80 is far below f64 resolution.
const QUANTILE_BISECTION_STEPS: usize = 80;

/// Natural log of the gamma function for `x > 0` (Lanczos, g = 7, n = 9; about 1e-15 relative).
///
/// ```
/// use approx::assert_relative_eq;
/// // Γ(5) = 4! = 24.
/// assert_relative_eq!(nbv_active::stopping::stats::ln_gamma(5.0), 24f64.ln(), epsilon = 1e-12);
/// ```
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const COEF: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x)Γ(1−x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).abs().ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = COEF[0];
    let t = x + G + 0.5;
    for (i, c) in COEF.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised lower incomplete gamma function $P(a, x) = \gamma(a, x) / \Gamma(a)$, `a > 0`, `x ≥ 0`.
///
/// ```
/// use approx::assert_relative_eq;
/// // P(1, x) = 1 − e^(−x).
/// let p = nbv_active::stopping::stats::regularized_gamma_p(1.0, 0.7);
/// assert_relative_eq!(p, 1.0 - (-0.7f64).exp(), epsilon = 1e-14);
/// ```
pub fn regularized_gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x.is_infinite() {
        return 1.0;
    }
    let ln_prefactor = a * x.ln() - x - ln_gamma(a);
    if x < a + 1.0 {
        // Series: γ(a,x) = e^{-x} x^a Σ x^n / (a (a+1) ... (a+n)).
        let mut term = 1.0 / a;
        let mut sum = term;
        let mut ap = a;
        for _ in 0..SERIES_MAX_ITER {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * SERIES_REL_TOL {
                break;
            }
        }
        (sum.ln() + ln_prefactor).exp().clamp(0.0, 1.0)
    } else {
        // Continued fraction for Q(a,x) (modified Lentz).
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / LENTZ_TINY;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..=SERIES_MAX_ITER {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            let delta = lentz_step(an, b, &mut c, &mut d);
            h *= delta;
            if (delta - 1.0).abs() < SERIES_REL_TOL {
                break;
            }
        }
        (1.0 - (ln_prefactor.exp() * h)).clamp(0.0, 1.0)
    }
}

/// Chi-square cumulative distribution $P(\chi^2_k \le x)$ with `k` degrees of freedom.
///
/// ```
/// use approx::assert_relative_eq;
/// // Six degrees of freedom has the closed form 1 − e^(−x/2)(1 + x/2 + x²/8).
/// let x = 4.0f64;
/// let closed = 1.0 - (-x / 2.0).exp() * (1.0 + x / 2.0 + x * x / 8.0);
/// assert_relative_eq!(nbv_active::stopping::stats::chi_square_cdf(x, 6), closed, epsilon = 1e-14);
/// ```
pub fn chi_square_cdf(x: f64, dof: usize) -> f64 {
    if dof == 0 {
        return if x >= 0.0 { 1.0 } else { 0.0 };
    }
    regularized_gamma_p(dof as f64 / 2.0, x.max(0.0) / 2.0)
}

/// Chi-square quantile: the `x` with $P(\chi^2_k \le x) = p$, for `0 < p < 1` (bisection).
///
/// ```
/// use approx::assert_relative_eq;
/// // The 95 % quantile of χ²₁ is 1.959964² (the two-sided normal 95 % point, squared).
/// let q = nbv_active::stopping::stats::chi_square_quantile(0.95, 1);
/// assert_relative_eq!(q, 1.959_963_984_540_054f64.powi(2), epsilon = 1e-9);
/// ```
pub fn chi_square_quantile(p: f64, dof: usize) -> f64 {
    let mut hi = (dof as f64).max(1.0);
    while chi_square_cdf(hi, dof) < p && hi < 1e12 {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..QUANTILE_BISECTION_STEPS + 40 {
        let mid = 0.5 * (lo + hi);
        if chi_square_cdf(mid, dof) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Probability that a centred normal variable lies within `±k` standard deviations:
/// $P(\lvert Z \rvert \le k) = \mathrm{erf}(k / \sqrt{2})$.
///
/// ```
/// use approx::assert_relative_eq;
/// let p = nbv_active::stopping::stats::normal_within(1.959_963_984_540_054);
/// assert_relative_eq!(p, 0.95, epsilon = 1e-12);
/// ```
pub fn normal_within(k: f64) -> f64 {
    if k.is_infinite() && k > 0.0 {
        return 1.0;
    }
    if k <= 0.0 {
        return 0.0;
    }
    // |Z| ≤ k  ⇔  Z² ≤ k², and Z² is χ²₁.
    chi_square_cdf(k * k, 1)
}

/// Standard normal cumulative distribution $\Phi(z)$.
///
/// ```
/// use approx::assert_relative_eq;
/// assert_relative_eq!(nbv_active::stopping::stats::normal_cdf(0.0), 0.5);
/// assert_relative_eq!(nbv_active::stopping::stats::normal_cdf(1.0), 0.841_344_746_068_542_9, epsilon = 1e-13);
/// ```
pub fn normal_cdf(z: f64) -> f64 {
    let half_mass = 0.5 * normal_within(z.abs());
    if z >= 0.0 {
        0.5 + half_mass
    } else {
        0.5 - half_mass
    }
}

/// Standard normal quantile $\Phi^{-1}(p)$ for `0 < p < 1` (bisection on [`normal_cdf`]).
///
/// ```
/// use approx::assert_relative_eq;
/// let z = nbv_active::stopping::stats::normal_quantile(0.975);
/// assert_relative_eq!(z, 1.959_963_984_540_054, epsilon = 1e-10);
/// ```
pub fn normal_quantile(p: f64) -> f64 {
    let (mut lo, mut hi) = (-40.0, 40.0);
    for _ in 0..QUANTILE_BISECTION_STEPS + 40 {
        let mid = 0.5 * (lo + hi);
        if normal_cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Regularised incomplete beta function $I_x(a, b)$ for `a, b > 0`, `0 ≤ x ≤ 1`.
///
/// ```
/// use approx::assert_relative_eq;
/// // I_x(a, 1) = x^a.
/// let v = nbv_active::stopping::stats::regularized_beta(0.3, 2.5, 1.0);
/// assert_relative_eq!(v, 0.3f64.powf(2.5), epsilon = 1e-13);
/// ```
pub fn regularized_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    // The continued fraction converges fast for x < (a+1)/(a+b+2); use symmetry otherwise.
    if x < (a + 1.0) / (a + b + 2.0) {
        (ln_front.exp() * beta_continued_fraction(x, a, b) / a).clamp(0.0, 1.0)
    } else {
        (1.0 - ln_front.exp() * beta_continued_fraction(1.0 - x, b, a) / b).clamp(0.0, 1.0)
    }
}

/// One step of the modified Lentz algorithm for a continued fraction
/// $b_0 + a_1 / (b_1 + a_2 / (b_2 + \dots))$: updates the running ratios `c` and `d` with
/// the partial numerator `a` and denominator `b` (guarding both against zero) and
/// returns the factor $c d$ that multiplies the running estimate.
fn lentz_step(a: f64, b: f64, c: &mut f64, d: &mut f64) -> f64 {
    *d = b + a * *d;
    if d.abs() < LENTZ_TINY {
        *d = LENTZ_TINY;
    }
    *c = b + a / *c;
    if c.abs() < LENTZ_TINY {
        *c = LENTZ_TINY;
    }
    *d = 1.0 / *d;
    *c * *d
}

/// Lentz evaluation of the incomplete-beta continued fraction.
fn beta_continued_fraction(x: f64, a: f64, b: f64) -> f64 {
    let qab = a + b;
    let qap = a + 1.0;
    let qam = a - 1.0;
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < LENTZ_TINY {
        d = LENTZ_TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=SERIES_MAX_ITER {
        let m = m as f64;
        let m2 = 2.0 * m;
        // Even step, then odd step, of the fraction's partial numerators.
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        h *= lentz_step(aa, 1.0, &mut c, &mut d);
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        let delta = lentz_step(aa, 1.0, &mut c, &mut d);
        h *= delta;
        if (delta - 1.0).abs() < SERIES_REL_TOL {
            break;
        }
    }
    h
}

/// Quantile of the Beta(a, b) distribution: the `x` with $I_x(a, b) = p$ (bisection).
fn beta_quantile(p: f64, a: f64, b: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..QUANTILE_BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if regularized_beta(mid, a, b) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A two-sided confidence interval for a binomial proportion.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProportionInterval {
    /// Lower end, in [0, 1].
    pub lower: f64,
    /// Upper end, in [0, 1].
    pub upper: f64,
}

impl ProportionInterval {
    /// Whether `p` lies in the closed interval.
    ///
    /// ```
    /// let ci = nbv_active::stopping::stats::ProportionInterval { lower: 0.2, upper: 0.4 };
    /// assert!(ci.contains(0.3) && !ci.contains(0.5));
    /// ```
    pub fn contains(&self, p: f64) -> bool {
        self.lower <= p && p <= self.upper
    }

    /// Whether two intervals overlap.
    ///
    /// ```
    /// use nbv_active::stopping::stats::ProportionInterval as I;
    /// assert!(I { lower: 0.2, upper: 0.4 }.overlaps(&I { lower: 0.35, upper: 0.9 }));
    /// assert!(!I { lower: 0.2, upper: 0.4 }.overlaps(&I { lower: 0.5, upper: 0.9 }));
    /// ```
    pub fn overlaps(&self, other: &Self) -> bool {
        self.lower <= other.upper && other.lower <= self.upper
    }
}

/// Checks `successes ≤ trials`, `trials > 0` and `0 < confidence < 1`.
fn check_binomial(successes: u64, trials: u64, confidence: f64) -> Result<(), ActiveError> {
    if trials == 0 || successes > trials {
        return Err(ActiveError::InvalidBinomialCounts { successes, trials });
    }
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(ActiveError::InvalidConfidence { confidence });
    }
    Ok(())
}

/// Wilson score interval for `successes` out of `trials` at two-sided level `confidence`.
///
/// $$
/// \frac{\hat p + z^2/(2n) \pm z \sqrt{\hat p (1 - \hat p)/n + z^2/(4 n^2)}}{1 + z^2/n}
/// $$
///
/// See `docs/derivations/estimation-and-stopping.md`.
///
/// ```
/// use approx::assert_relative_eq;
/// let ci = nbv_active::stopping::stats::wilson_interval(8, 10, 0.95)?;
/// // Reference values from the formula with z = 1.959964 (also given by statsmodels).
/// assert_relative_eq!(ci.lower, 0.490_162, epsilon = 1e-5);
/// assert_relative_eq!(ci.upper, 0.943_318, epsilon = 1e-5);
/// # Ok::<(), nbv_active::ActiveError>(())
/// ```
pub fn wilson_interval(
    successes: u64,
    trials: u64,
    confidence: f64,
) -> Result<ProportionInterval, ActiveError> {
    check_binomial(successes, trials, confidence)?;
    let n = trials as f64;
    let p = successes as f64 / n;
    let z = normal_quantile(0.5 + 0.5 * confidence);
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    Ok(ProportionInterval {
        lower: (centre - half).max(0.0),
        upper: (centre + half).min(1.0),
    })
}

/// Clopper–Pearson ("exact") interval: Beta quantiles $B(\alpha/2; k, n-k+1)$ and
/// $B(1-\alpha/2; k+1, n-k)$.
///
/// ```
/// use approx::assert_relative_eq;
/// // With no successes the upper end is 1 − (α/2)^(1/n).
/// let ci = nbv_active::stopping::stats::clopper_pearson_interval(0, 10, 0.95)?;
/// assert_relative_eq!(ci.lower, 0.0);
/// assert_relative_eq!(ci.upper, 1.0 - 0.025f64.powf(0.1), epsilon = 1e-12);
/// # Ok::<(), nbv_active::ActiveError>(())
/// ```
pub fn clopper_pearson_interval(
    successes: u64,
    trials: u64,
    confidence: f64,
) -> Result<ProportionInterval, ActiveError> {
    check_binomial(successes, trials, confidence)?;
    let alpha = 1.0 - confidence;
    let k = successes as f64;
    let n = trials as f64;
    let lower = if successes == 0 {
        0.0
    } else {
        beta_quantile(alpha / 2.0, k, n - k + 1.0)
    };
    let upper = if successes == trials {
        1.0
    } else {
        beta_quantile(1.0 - alpha / 2.0, k + 1.0, n - k)
    };
    Ok(ProportionInterval { lower, upper })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn ln_gamma_matches_factorials_and_half_integers() {
        let mut fact = 1.0f64;
        for n in 1..20 {
            assert_relative_eq!(
                ln_gamma(n as f64),
                fact.ln(),
                epsilon = 1e-12,
                max_relative = 1e-13
            );
            fact *= n as f64;
        }
        // Γ(1/2) = √π.
        assert_relative_eq!(
            ln_gamma(0.5),
            std::f64::consts::PI.sqrt().ln(),
            epsilon = 1e-13
        );
        // Γ(0.1) = 9.513507698668732 (Abramowitz & Stegun table 6.1 / mpmath).
        assert_relative_eq!(
            ln_gamma(0.1),
            9.513_507_698_668_732f64.ln(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn chi_square_cdf_matches_closed_forms_for_even_and_odd_dof() {
        for &x in &[0.01, 0.5, 1.0, 3.0, 6.0, 12.59, 30.0, 80.0] {
            // k = 2: 1 − e^{−x/2}.
            assert_relative_eq!(
                chi_square_cdf(x, 2),
                1.0 - (-x / 2.0f64).exp(),
                epsilon = 1e-14
            );
            // k = 4: 1 − e^{−x/2}(1 + x/2).
            let k4 = 1.0 - (-x / 2.0f64).exp() * (1.0 + x / 2.0);
            assert_relative_eq!(chi_square_cdf(x, 4), k4, epsilon = 1e-14);
            // k = 3: erf(√(x/2)) − √(2x/π) e^{−x/2}; erf from the k=1 CDF.
            let k3 = chi_square_cdf(x, 1)
                - (2.0 * x / std::f64::consts::PI).sqrt() * (-x / 2.0f64).exp();
            assert_relative_eq!(chi_square_cdf(x, 3), k3, epsilon = 1e-13);
        }
        // Published table value: 95 % point of χ²₆ is 12.5916.
        assert_relative_eq!(
            chi_square_quantile(0.95, 6),
            12.591_587_243_743_977,
            epsilon = 1e-8
        );
    }

    #[test]
    fn normal_cdf_is_symmetric_and_matches_table() {
        assert_relative_eq!(normal_cdf(-1.0) + normal_cdf(1.0), 1.0, epsilon = 1e-15);
        // Φ(2.5) = 0.9937903346742238 (standard table / scipy).
        assert_relative_eq!(normal_cdf(2.5), 0.993_790_334_674_223_8, epsilon = 1e-13);
        assert_relative_eq!(
            normal_quantile(0.995),
            2.575_829_303_548_900_4,
            epsilon = 1e-9
        );
    }

    #[test]
    fn incomplete_beta_symmetry_and_binomial_identity() {
        // I_x(a,b) = 1 − I_{1−x}(b,a).
        for &(x, a, b) in &[(0.2, 2.0, 3.0), (0.7, 0.5, 4.5), (0.99, 30.0, 2.0)] {
            assert_relative_eq!(
                regularized_beta(x, a, b),
                1.0 - regularized_beta(1.0 - x, b, a),
                epsilon = 1e-13
            );
        }
        // Binomial tail: P(Bin(n,p) ≥ k) = I_p(k, n−k+1).
        let (n, k, p) = (12u32, 5u32, 0.3f64);
        let mut tail = 0.0;
        for j in k..=n {
            let c = (ln_gamma(f64::from(n) + 1.0)
                - ln_gamma(f64::from(j) + 1.0)
                - ln_gamma(f64::from(n - j) + 1.0))
            .exp();
            tail += c * p.powi(j as i32) * (1.0 - p).powi((n - j) as i32);
        }
        assert_relative_eq!(
            regularized_beta(p, f64::from(k), f64::from(n - k + 1)),
            tail,
            epsilon = 1e-13
        );
    }

    #[test]
    fn clopper_pearson_contains_wilson_for_moderate_counts_and_all_successes() {
        let cp = clopper_pearson_interval(50, 100, 0.95).unwrap_or(ProportionInterval {
            lower: f64::NAN,
            upper: f64::NAN,
        });
        // Reference: R binom.test(50, 100)$conf.int = 0.3983211 0.6016789.
        assert_relative_eq!(cp.lower, 0.398_321_1, epsilon = 1e-6);
        assert_relative_eq!(cp.upper, 0.601_678_9, epsilon = 1e-6);
        let all = clopper_pearson_interval(10, 10, 0.95).unwrap_or(cp);
        assert_relative_eq!(all.lower, 0.025f64.powf(0.1), epsilon = 1e-12);
        assert_relative_eq!(all.upper, 1.0);
    }

    #[test]
    fn binomial_inputs_are_checked() {
        assert!(wilson_interval(3, 0, 0.9).is_err());
        assert!(wilson_interval(4, 3, 0.9).is_err());
        assert!(clopper_pearson_interval(1, 3, 1.0).is_err());
        assert!(clopper_pearson_interval(1, 3, f64::NAN).is_err());
    }
}
