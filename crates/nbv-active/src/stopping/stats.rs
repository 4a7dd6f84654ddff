//! Special functions and binomial confidence intervals used by the stopping rules.
//!
//! Everything here is scalar, allocation-free and deterministic. The methods are standard —
//! Lanczos $\ln\Gamma$; the power series and Legendre's continued fraction for the incomplete
//! gamma function; the continued fraction for the incomplete beta function — with three
//! precautions that keep relative accuracy for large parameters and in the far tails:
//!
//! * the prefactors $x^a e^{-x}/\Gamma(a)$ and $x^a (1-x)^b / B(a, b)$ are formed from
//!   Stirling's formula and $\ln(1+u) - u$, never as a difference of large logarithms;
//! * each tail is computed directly (the series for $P$ below $x = a + 1$, the fraction for
//!   $Q$ above it; $\Phi(-t)$ from $Q(\tfrac12, t^2/2)$), and never as $1 - (\text{something
//!   near } 1)$;
//! * the series stops on a bound of its whole neglected tail, and has an iteration cap that
//!   provably suffices; the continued fractions have caps that grow with $\sqrt a$ and, when
//!   a cap is reached, the `try_` functions return `None` and the others NaN — never a
//!   truncated value.
//!
//! Quantiles solve for the tail that is small, so they keep relative accuracy there too.
//! Derivations and the accuracy measured against mpmath are in
//! `docs/derivations/estimation-and-stopping.md` (section 6); the reference values come from
//! `scripts/reference/stats_reference.py`.

use crate::ActiveError;

/// Unit roundoff of `f64`: the series stops once its neglected tail is below this share of
/// the sum.
const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;
/// $-\ln$ of [`UNIT_ROUNDOFF`] (36.7), rounded up: how far, in logarithm, the terms of the
/// incomplete-gamma series must fall; enters the provable iteration cap of the series.
const LN_INV_UNIT_ROUNDOFF: f64 = 37.0;
/// A continued fraction stops when its Lentz factor is within this of 1.
const CF_REL_TOL: f64 = f64::EPSILON;
/// Iteration cap of the continued fractions: `CF_BASE_ITER + CF_SQRT_FACTOR · √scale`, where
/// the scale is `a` (gamma) or `max(a, b)` (beta). The tests sweep `a` from 1e-3 to 1e8 and
/// binomial sample sizes up to 1e8, near the switch where convergence is slowest, and find
/// at most 30 % of the cap used.
const CF_BASE_ITER: f64 = 300.0;
/// See [`CF_BASE_ITER`].
const CF_SQRT_FACTOR: f64 = 10.0;
/// Smallest magnitude allowed in Lentz's continued-fraction algorithm (avoids division by zero).
const LENTZ_TINY: f64 = 1e-300;
/// From this argument on, $\ln\Gamma^*(a)$ (Stirling's remainder) comes from its asymptotic
/// series, whose first omitted term is below 2e-18 here; below it, by recurrence from
/// $a + k \ge$ `STIRLING_MIN`.
const STIRLING_MIN: f64 = 10.0;
/// Below this argument $\ln\Gamma^*(a)$ comes from Lanczos $\ln\Gamma$ (absolute error about
/// 1e-16 there), as the recurrence's first step $(a + \tfrac12)[\ln(1 + 1/a) - 1/a] + 1/(2a)$
/// cancels more and more as $a \to 0$.
const STIRLING_RECURRENCE_MIN: f64 = 0.5;
/// Below this `x`, $e^{-x}$ (≥ 1e-304) is a normal `f64`, so the incomplete-gamma prefactor of
/// small `a` can be formed as a product of correctly rounded factors.
const EXP_NORMAL_MAX: f64 = 700.0;
/// $\ln(1+u) - u$ uses the atanh series for `u` in `[LOG1PMX_SERIES_MIN, LOG1PMX_SERIES_MAX]`
/// (there $|s| = |u/(2+u)| \le 1/3$); callers pass `u` below the range as $\ln(1+u)$ formed
/// directly from the ratio it stands for.
const LOG1PMX_SERIES_MIN: f64 = -0.5;
/// See [`LOG1PMX_SERIES_MIN`].
const LOG1PMX_SERIES_MAX: f64 = 1.0;
/// Most terms of the atanh series, for $s^2 \le 1/9$: $9^{-18}/39 < 10^{-18}$ (fewer for
/// smaller $s$: it stops once $s^{2k}$ is below an eighth of the unit roundoff).
const LOG1PMX_SERIES_TERMS: usize = 18;
/// $t^2$ below which $\Phi(-t)$ comes from the series for $P(\tfrac12, t^2/2)$: the usual
/// switch $x < a + 1$ with $a = \tfrac12$, $x = t^2/2$. There $\Phi(-t) \ge 0.04$, so
/// $\tfrac12 - (\dots)$ loses at most a factor 12 to cancellation.
const NORMAL_SERIES_T2_MAX: f64 = 3.0;
/// Legendre's fraction for $Q(\tfrac12, x)$ is evaluated backward from term
/// $N = \lceil$`NORMAL_CF_TERMS_X`$/x\rceil +$ `NORMAL_CF_TERMS_MIN`: mpmath shows the
/// $N$-term truncation below $2^{-56}$ from $N = 85/x + 17$ on, over $x \in [1.5, 700]$.
const NORMAL_CF_TERMS_X: f64 = 100.0;
/// See [`NORMAL_CF_TERMS_X`].
const NORMAL_CF_TERMS_MIN: f64 = 20.0;
/// $e^{-t^2/2}$ is formed as $e^{-t_h^2/2} e^{-t_l (t + t_h)/2}$ with $t_h$ a multiple of
/// `1 / NORMAL_EXP_SPLIT`, so that $t_h^2$ is exact (Cody's device).
const NORMAL_EXP_SPLIT: f64 = 16.0;
/// The normal quantile solves $\Phi(t) - \tfrac12 = \tfrac12 - q$ for tail probabilities
/// $q \ge$ this (the right side is then exact) and $\ln \Phi(-t) = \ln q$ below it.
const NORMAL_CENTRAL_Q_MIN: f64 = 0.25;
/// Newton's method for the normal quantile stops when a step is below this share of the
/// iterate: rounding noise of the residual is about one ulp.
const NEWTON_REL_TOL: f64 = 4.0 * f64::EPSILON;
/// Newton steps allowed for the normal quantile; 5 suffice over the whole range (tested).
const NEWTON_MAX_STEPS: usize = 16;
/// $\ln\sqrt{2\pi}$.
const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_8;
/// $1/\sqrt{2\pi}$.
const FRAC_1_SQRT_2PI: f64 = 0.398_942_280_401_432_7;
/// $\sqrt{2\pi}$.
const SQRT_2PI: f64 = 2.506_628_274_631_000_7;
/// Abramowitz & Stegun 26.2.23 (absolute error below 4.5e-4): numerator coefficients
/// $c_0, c_1, c_2$ of the starting value for the normal quantile.
const AS_26_2_23_NUM: [f64; 3] = [2.515_517, 0.802_853, 0.010_328];
/// Abramowitz & Stegun 26.2.23: denominator coefficients $d_1, d_2, d_3$.
const AS_26_2_23_DEN: [f64; 3] = [1.432_788, 0.189_269, 0.001_308];
/// Coefficients $B_{2k} / (2k (2k-1))$, k = 1..8, of Stirling's series
/// $\ln\Gamma^*(a) = \sum_k B_{2k} / (2k(2k-1) a^{2k-1})$.
const STIRLING_SERIES: [f64; 8] = [
    1.0 / 12.0,
    -1.0 / 360.0,
    1.0 / 1260.0,
    -1.0 / 1680.0,
    1.0 / 1188.0,
    -691.0 / 360_360.0,
    1.0 / 156.0,
    -3617.0 / 122_400.0,
];

/// Natural log of the gamma function for `x > 0` (Lanczos, g = 7, n = 9): relative error
/// below 1e-14, absolute below 2e-15 near the zeros at 1 and 2. For `x < 0.5` it uses the
/// reflection formula and returns $\ln\lvert\Gamma(x)\rvert$ (`+∞` at the poles).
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
    LN_SQRT_2PI + (x + 0.5) * t.ln() - t + a.ln()
}

/// Stirling's remainder $\ln\Gamma^*(a) = \ln\Gamma(a) - [(a - \tfrac12)\ln a - a + \ln\sqrt{2\pi}]$
/// for `a > 0`, with absolute error below 3e-16 (mpmath): its asymptotic series from
/// [`STIRLING_MIN`] on; below, the recurrence
/// $\ln\Gamma^*(a) = \ln\Gamma^*(a+1) + (a + \tfrac12)[\ln(1 + 1/a) - 1/a] + 1/(2a)$, whose
/// terms ($\approx 1/(12a^2)$) are all positive; below [`STIRLING_RECURRENCE_MIN`], Lanczos.
/// (Lanczos alone leaves up to 5e-15 between 1 and 10, where the bracket cancels.)
fn ln_gamma_star(a: f64) -> f64 {
    if a < STIRLING_RECURRENCE_MIN {
        return ln_gamma(a) - ((a - 0.5) * a.ln() - a + LN_SQRT_2PI);
    }
    let mut a = a;
    let mut steps = 0.0;
    while a < STIRLING_MIN {
        let inv = 1.0 / a;
        steps += (a + 0.5) * log1p_minus_x(inv) + 0.5 * inv;
        a += 1.0;
    }
    let inv = 1.0 / a;
    let inv2 = inv * inv;
    steps
        + STIRLING_SERIES
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * inv2 + c)
            * inv
}

/// $\Gamma(a)$ for $0 < a <$ [`STIRLING_MIN`], to a few ulps: $\sqrt{2\pi}\, a^{a - 1/2}
/// e^{-a} e^{\ln\Gamma^*(a)}$ from [`STIRLING_RECURRENCE_MIN`] on, Lanczos below.
fn gamma_small(a: f64) -> f64 {
    if a < STIRLING_RECURRENCE_MIN {
        return ln_gamma(a).exp();
    }
    SQRT_2PI * a.powf(a - 0.5) * (ln_gamma_star(a) - a).exp()
}

/// $\ln(1+u) - u$ for $u \ge -\tfrac12$, to a few ulps relative.
///
/// With $s = u/(2+u)$, $\ln(1+u) = 2\,\mathrm{artanh}\, s = 2(s + s^3/3 + s^5/5 + \dots)$ and
/// $u - 2s = s u$, so $\ln(1+u) - u = -s u + 2 s^3 (1/3 + s^2/5 + \dots)$: no cancellation
/// for $|s| \le 1/3$. Above the series range `ln_1p(u) − u` loses less than a factor 3.
fn log1p_minus_x(u: f64) -> f64 {
    if u > LOG1PMX_SERIES_MAX {
        return u.ln_1p() - u;
    }
    let s = u / (2.0 + u);
    let s2 = s * s;
    // Σ_k s^{2k}/(2k+3) ≥ 1/3, summed forward until the next power of s² is negligible.
    let mut tail = 0.0;
    let mut power = 1.0;
    for k in 0..LOG1PMX_SERIES_TERMS {
        tail += power / (2 * k + 3) as f64;
        power *= s2;
        if power < UNIT_ROUNDOFF / 8.0 {
            break;
        }
    }
    -s * u + 2.0 * s * s2 * tail
}

/// A converged series or continued fraction, with the iterations it took (tests check them
/// against the caps).
#[derive(Debug, Clone, Copy)]
struct Converged {
    value: f64,
    /// Read by the tests that hold the iteration counts against the caps.
    #[cfg_attr(not(test), allow(dead_code))]
    iterations: usize,
}

/// Iteration cap of the incomplete-gamma series for `x < a + 1`, chosen so that the stopping
/// test is always met first.
///
/// The terms are $t_n = \prod_{k=1}^n x/(a+k) \le \prod_{j<n} (1 + j/(a+1))^{-1}$, so
/// $\ln t_n \le -n(n-1)/(2(a+n))$. The test needs $t_n x \le n u S$ with $S \ge 1$, which
/// holds once $n(n-1)/(2(a+n)) \ge L = 37 + \ln(a+1)$, i.e. from
/// $n = 1 + 2L + \sqrt{2 L a}$ on. (The series itself needs about $8.3\sqrt a$ terms near
/// $x = a$: 4555 at $a = 3\cdot10^5$, where the cap is 5557.)
fn gamma_series_cap(a: f64) -> usize {
    let l = LN_INV_UNIT_ROUNDOFF + (a + 1.0).ln();
    (1.0 + 2.0 * l + (2.0 * l * a).sqrt()).ceil() as usize
}

/// Iteration cap of the continued fractions for parameter scale `scale` (see [`CF_BASE_ITER`]).
fn cf_cap(scale: f64) -> usize {
    (CF_BASE_ITER + CF_SQRT_FACTOR * scale.sqrt()).ceil() as usize
}

/// The series $S = \sum_{n \ge 0} x^n / ((a+1)\cdots(a+n))$, so that
/// $P(a, x) = x^a e^{-x} S / \Gamma(a+1)$; for `0 ≤ x < a + 1`.
///
/// It stops when the neglected tail is below [`UNIT_ROUNDOFF`] of the sum: after term $t_n$
/// the ratios are below $r = x/(a+n+1) < 1$, so the tail is below $t_n r/(1-r)$.
/// `None` only if [`gamma_series_cap`] were reached, which its bound rules out.
fn gamma_series(a: f64, x: f64) -> Option<Converged> {
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut ap = a;
    for n in 1..=gamma_series_cap(a) {
        ap += 1.0;
        term *= x / ap;
        sum += term;
        let tail_denominator = ap + 1.0 - x;
        if tail_denominator > 0.0 && term * x <= tail_denominator * UNIT_ROUNDOFF * sum {
            return Some(Converged {
                value: sum,
                iterations: n,
            });
        }
    }
    None
}

/// Legendre's continued fraction $h$ with $Q(a, x) = x^a e^{-x} h / \Gamma(a)$,
/// $h = 1/(x+1-a-\,1(1-a)/(x+3-a-\,2(2-a)/(x+5-a-\dots)))$, by modified Lentz; for
/// `x ≥ a + 1`. `None` if the cap is reached.
fn gamma_continued_fraction(a: f64, x: f64) -> Option<Converged> {
    let mut b = x + 1.0 - a;
    let mut c = 1.0 / LENTZ_TINY;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..=cf_cap(a) {
        let an = -(i as f64) * (i as f64 - a);
        b += 2.0;
        let delta = lentz_step(an, b, &mut c, &mut d);
        h *= delta;
        if (delta - 1.0).abs() <= CF_REL_TOL {
            return Some(Converged {
                value: h,
                iterations: i,
            });
        }
    }
    None
}

/// $x^a e^{-x} / \Gamma(a)$ for `a > 0`, `x > 0`, finite.
///
/// For `a ≥ STIRLING_MIN` it is $\sqrt{a/2\pi}\, \exp(a\,[\ln(1+u) - u] - \ln\Gamma^*(a))$
/// with $u = (x-a)/a$: the exponent is formed without the cancellation of
/// $a \ln x - x - \ln\Gamma(a)$ (whose terms are each about $a \ln a$). For small `a` it is the
/// product of correctly rounded factors while $e^{-x}$ is normal, and the logarithmic form
/// beyond (results below 1e-290, relative error about $x \cdot 10^{-16}$).
fn gamma_prefactor(a: f64, x: f64) -> f64 {
    if a < STIRLING_MIN {
        if x < EXP_NORMAL_MAX {
            return x.powf(a) * (-x).exp() / gamma_small(a);
        }
        return (a * x.ln() - x - ln_gamma(a)).exp();
    }
    let u = (x - a) / a;
    let log1pmx = if u < LOG1PMX_SERIES_MIN {
        (x / a).ln() - u
    } else {
        log1p_minus_x(u)
    };
    (a / std::f64::consts::TAU).sqrt() * (a * log1pmx - ln_gamma_star(a)).exp()
}

/// $(P(a, x), Q(a, x))$, each computed as itself where it is the smaller; `None` outside the
/// domain (`a` not finite and positive, `x` NaN or negative) or if the continued fraction hits
/// its cap.
fn gamma_pq(a: f64, x: f64) -> Option<(f64, f64)> {
    if !(a > 0.0 && a.is_finite()) || x.is_nan() || x < 0.0 {
        return None;
    }
    if x == 0.0 {
        return Some((0.0, 1.0));
    }
    if x.is_infinite() {
        return Some((1.0, 0.0));
    }
    let prefactor = gamma_prefactor(a, x);
    if x < a + 1.0 {
        let p = (prefactor * gamma_series(a, x)?.value / a).min(1.0);
        Some((p, 1.0 - p))
    } else {
        let q = (prefactor * gamma_continued_fraction(a, x)?.value).min(1.0);
        Some((1.0 - q, q))
    }
}

/// Regularised lower incomplete gamma function $P(a, x) = \gamma(a, x) / \Gamma(a)$, or `None`
/// when `a` is not finite and positive, `x` is NaN or negative, or the continued fraction
/// (used for `x ≥ a + 1`) does not converge within its cap of $300 + 10\sqrt a$ iterations
/// (more than three times the most any tested `a` up to 1e8 needs).
///
/// Relative error against mpmath, for `a` up to 3e5: below 7e-15 where the value is at least
/// 1e-3; in the tails it grows with $\lvert\ln P\rvert$, to 2e-13 at 1e-280 (the exponent
/// of the prefactor carries a few ulps). The series sums about $8.3\sqrt a$ terms near
/// $x = a$, so the error there grows slowly with `a`: 7e-14 at $a = 10^8$.
///
/// ```
/// use approx::assert_relative_eq;
/// use nbv_active::stopping::stats::try_regularized_gamma_p;
/// // P(a, a) = 1/2 + (1/3 + 1/(540 a)) / √(2πa) + O(a^{-5/2}) for large a (Temme).
/// let a = 1e6;
/// let p = try_regularized_gamma_p(a, a).ok_or("no value")?;
/// let expansion = 0.5 + (1.0 / 3.0 + 1.0 / (540.0 * a)) / (std::f64::consts::TAU * a).sqrt();
/// assert_relative_eq!(p, expansion, max_relative = 1e-13);
/// assert!(try_regularized_gamma_p(-1.0, 2.0).is_none());
/// # Ok::<(), &str>(())
/// ```
pub fn try_regularized_gamma_p(a: f64, x: f64) -> Option<f64> {
    gamma_pq(a, x).map(|(p, _)| p)
}

/// Regularised upper incomplete gamma function $Q(a, x) = 1 - P(a, x)$, computed directly
/// where it is small; `None` in the cases listed at [`try_regularized_gamma_p`].
///
/// ```
/// use approx::assert_relative_eq;
/// use nbv_active::stopping::stats::try_regularized_gamma_q;
/// // Q(1, x) = e^(−x), here 1e-300 without loss.
/// let q = try_regularized_gamma_q(1.0, 690.0).ok_or("no value")?;
/// assert_relative_eq!(q, (-690f64).exp(), max_relative = 1e-13);
/// # Ok::<(), &str>(())
/// ```
pub fn try_regularized_gamma_q(a: f64, x: f64) -> Option<f64> {
    gamma_pq(a, x).map(|(_, q)| q)
}

/// Regularised lower incomplete gamma function $P(a, x) = \gamma(a, x) / \Gamma(a)$, `a > 0`,
/// `x ≥ 0`; NaN where [`try_regularized_gamma_p`] returns `None`.
///
/// ```
/// use approx::assert_relative_eq;
/// // P(1, x) = 1 − e^(−x).
/// let p = nbv_active::stopping::stats::regularized_gamma_p(1.0, 0.7);
/// assert_relative_eq!(p, 1.0 - (-0.7f64).exp(), epsilon = 1e-14);
/// ```
pub fn regularized_gamma_p(a: f64, x: f64) -> f64 {
    try_regularized_gamma_p(a, x).unwrap_or(f64::NAN)
}

/// Regularised upper incomplete gamma function $Q(a, x) = \Gamma(a, x) / \Gamma(a)$, `a > 0`,
/// `x ≥ 0`; NaN where [`try_regularized_gamma_q`] returns `None`.
///
/// ```
/// use approx::assert_relative_eq;
/// // Q(1/2, x) = erfc(√x); erfc(5) = 1.5374597944280349e-12.
/// let q = nbv_active::stopping::stats::regularized_gamma_q(0.5, 25.0);
/// assert_relative_eq!(q, 1.537_459_794_428_035e-12, max_relative = 1e-14);
/// ```
pub fn regularized_gamma_q(a: f64, x: f64) -> f64 {
    try_regularized_gamma_q(a, x).unwrap_or(f64::NAN)
}

/// Chi-square cumulative distribution $P(\chi^2_k \le x) = P(k/2, x/2)$ with `k` degrees of
/// freedom; NaN for NaN `x`.
///
/// ```
/// use approx::assert_relative_eq;
/// // Six degrees of freedom has the closed form 1 − e^(−x/2)(1 + x/2 + x²/8).
/// let x = 4.0f64;
/// let closed = 1.0 - (-x / 2.0).exp() * (1.0 + x / 2.0 + x * x / 8.0);
/// assert_relative_eq!(nbv_active::stopping::stats::chi_square_cdf(x, 6), closed, epsilon = 1e-14);
/// ```
pub fn chi_square_cdf(x: f64, dof: usize) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if dof == 0 {
        return if x >= 0.0 { 1.0 } else { 0.0 };
    }
    regularized_gamma_p(dof as f64 / 2.0, x.max(0.0) / 2.0)
}

/// Bisection over the bit patterns of the non-negative floats in `[lo, hi]`: the order of the
/// patterns is the order of the values, so at most 64 halvings reach adjacent floats — no
/// tolerance, no cap. `below(v)` says whether the root lies above `v`; the result is the
/// smallest float at which it does not (so within one ulp of the root). `None` if `below`
/// fails.
fn bisect_bits(lo: f64, hi: f64, mut below: impl FnMut(f64) -> Option<bool>) -> Option<f64> {
    let (mut lo, mut hi) = (lo.to_bits(), hi.to_bits());
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if below(f64::from_bits(mid))? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(f64::from_bits(hi))
}

/// Chi-square quantile: the `x` with $P(\chi^2_k \le x) = p$, for `0 ≤ p ≤ 1` (`+∞` at 1, NaN
/// outside or if the incomplete gamma fails), to one ulp of the exact quantile of the
/// computed CDF.
///
/// It bisects the bit patterns of `x` (at most 64 CDF evaluations), comparing $P$ with `p`
/// for `p ≤ ½` and $Q$ with $1 - p$ (exact) above, so both tails keep relative accuracy: the
/// 1e-300 quantile of $\chi^2_6$ (3.6e-100) is as accurate as the median.
///
/// ```
/// use approx::assert_relative_eq;
/// // The 95 % quantile of χ²₁ is 1.959964² (the two-sided normal 95 % point, squared).
/// let q = nbv_active::stopping::stats::chi_square_quantile(0.95, 1);
/// assert_relative_eq!(q, 1.959_963_984_540_054f64.powi(2), max_relative = 1e-14);
/// ```
pub fn chi_square_quantile(p: f64, dof: usize) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if dof == 0 || p == 0.0 {
        return 0.0;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    let a = dof as f64 / 2.0;
    let half = if p <= 0.5 {
        bisect_bits(0.0, f64::INFINITY, |y| {
            gamma_pq(a, y).map(|(lower, _)| lower < p)
        })
    } else {
        let q = 1.0 - p;
        bisect_bits(0.0, f64::INFINITY, |y| {
            gamma_pq(a, y).map(|(_, upper)| upper > q)
        })
    };
    half.map_or(f64::NAN, |y| 2.0 * y)
}

/// $\varphi(t) = e^{-t^2/2}/\sqrt{2\pi}$, with $t^2/2$ split so that its rounding does not
/// enter the exponent (relative error a few ulps even at $t = 37$, where a rounded $t^2/2$
/// would cost 700 ulps).
fn normal_density(t: f64) -> f64 {
    let t_hi = (t * NORMAL_EXP_SPLIT).trunc() / NORMAL_EXP_SPLIT;
    let t_lo = t - t_hi;
    FRAC_1_SQRT_2PI * (-0.5 * t_hi * t_hi).exp() * (-0.5 * t_lo * (t + t_hi)).exp()
}

/// The standard normal distribution at $\pm t$, $t \ge 0$ finite, each part computed where it
/// is small.
#[derive(Debug, Clone, Copy)]
struct NormalTail {
    /// $\Phi(-t)$.
    lower: f64,
    /// $\Phi(t)$.
    upper: f64,
    /// $P(\lvert Z \rvert \le t)$.
    within: f64,
    /// Mills' ratio $\Phi(-t) / \varphi(t)$ (finite where $\Phi(-t)$ underflows).
    mills: f64,
}

/// Legendre's fraction $h$ of [`gamma_continued_fraction`] for $a = \tfrac12$, $x \ge 1.5$,
/// evaluated backward over a number of terms fixed in advance (see [`NORMAL_CF_TERMS_X`]).
/// Backward evaluation is the stable one: relative error below 3e-16 where forward Lentz
/// leaves 2e-15 (at $x \approx 2$), for 87 terms at most (at $x = 1.5$, where Lentz takes 61).
fn half_gamma_fraction(x: f64) -> f64 {
    let terms = (NORMAL_CF_TERMS_X / x + NORMAL_CF_TERMS_MIN).ceil() as usize;
    let base = x + 0.5;
    let mut tail = 0.0;
    for i in (1..=terms).rev() {
        let i = i as f64;
        tail = -i * (i - 0.5) / (base + 2.0 * i + tail);
    }
    1.0 / (base + tail)
}

/// [`NormalTail`] from $P(|Z| \le t) = P(\tfrac12, t^2/2) = 2 t \varphi(t) S$ (the series) for
/// $t^2 < 3$, and from $\Phi(-t) = \tfrac12 Q(\tfrac12, t^2/2) = \tfrac12 t \varphi(t) h$
/// (Legendre's fraction) beyond. The rounding of $t^2/2$ only enters $S$ and $h$, which are
/// insensitive to it.
fn normal_tail(t: f64) -> NormalTail {
    let x = 0.5 * t * t;
    let density = normal_density(t);
    if t * t < NORMAL_SERIES_T2_MAX {
        let s = gamma_series(0.5, x).map_or(f64::NAN, |c| c.value);
        let half_within = t * density * s;
        let lower = 0.5 - half_within;
        NormalTail {
            lower,
            upper: 0.5 + half_within,
            within: 2.0 * half_within,
            mills: lower / density,
        }
    } else {
        let mills = 0.5 * t * half_gamma_fraction(x);
        let lower = mills * density;
        NormalTail {
            lower,
            upper: 1.0 - lower,
            within: 1.0 - 2.0 * lower,
            mills,
        }
    }
}

/// Probability that a centred normal variable lies within `±k` standard deviations:
/// $P(\lvert Z \rvert \le k) = \mathrm{erf}(k / \sqrt{2})$; relative error below 4e-16 against
/// mpmath, for small `k` too; NaN for NaN.
///
/// ```
/// use approx::assert_relative_eq;
/// let p = nbv_active::stopping::stats::normal_within(1.959_963_984_540_054);
/// assert_relative_eq!(p, 0.95, epsilon = 1e-12);
/// ```
pub fn normal_within(k: f64) -> f64 {
    if k.is_nan() {
        return f64::NAN;
    }
    if k <= 0.0 {
        return 0.0;
    }
    if k.is_infinite() {
        return 1.0;
    }
    normal_tail(k).within
}

/// Standard normal cumulative distribution $\Phi(z)$; NaN for NaN.
///
/// Relative error against mpmath below 6e-16 for $\lvert z \rvert \ge \sqrt 3$, the lower
/// tail down to $\Phi(-37) \approx 6 \cdot 10^{-300}$ included (it underflows to 0 below
/// about −38.5), and below 6e-15 for $\lvert z \rvert < \sqrt 3$, where
/// $\tfrac12 - t\varphi(t) S$ cancels up to a factor 12.
///
/// ```
/// use approx::assert_relative_eq;
/// use nbv_active::stopping::stats::normal_cdf;
/// assert_relative_eq!(normal_cdf(0.0), 0.5);
/// assert_relative_eq!(normal_cdf(1.0), 0.841_344_746_068_542_9, epsilon = 1e-13);
/// // Far tail: Φ(−20) = 2.7536241186062337e-89 (mpmath).
/// assert_relative_eq!(normal_cdf(-20.0), 2.753_624_118_606_233_7e-89, max_relative = 1e-14);
/// ```
pub fn normal_cdf(z: f64) -> f64 {
    if z.is_nan() {
        return f64::NAN;
    }
    if z.is_infinite() {
        return if z > 0.0 { 1.0 } else { 0.0 };
    }
    let tail = normal_tail(z.abs());
    if z < 0.0 { tail.lower } else { tail.upper }
}

/// Starting value for [`upper_deviate`]: Abramowitz & Stegun 26.2.23, $t \approx \tau -
/// (c_0 + c_1\tau + c_2\tau^2)/(1 + d_1\tau + d_2\tau^2 + d_3\tau^3)$ with
/// $\tau = \sqrt{-2\ln q}$, absolute error below 4.5e-4 for $0 < q \le \tfrac12$.
fn upper_deviate_start(q: f64) -> f64 {
    let tau = (-2.0 * q.ln()).sqrt();
    let [c0, c1, c2] = AS_26_2_23_NUM;
    let [d1, d2, d3] = AS_26_2_23_DEN;
    tau - (c0 + tau * (c1 + tau * c2)) / (1.0 + tau * (d1 + tau * (d2 + tau * d3)))
}

/// The `t ≥ 0` with $\Phi(-t) = q$ for $0 < q \le \tfrac12$, and the Newton steps it took.
///
/// Both equations solved are concave in the unknown, so Newton's iterates approach the root
/// from one side and monotonically (after the first step in the tail):
/// * $q \ge \tfrac14$: $\Phi(t) - \tfrac12 = \tfrac12 - q$ (exact), concave in $t \ge 0$,
///   from $t_0 = (\tfrac12 - q)\sqrt{2\pi}$, left of the root;
/// * $q < \tfrac14$: $\ln \Phi(-t) = \ln q$, concave in $z = -t$ (Φ is log-concave), from
///   Abramowitz & Stegun's value; $\ln \Phi(-t) = \ln(\text{Mills}) - t^2/2 - \ln\sqrt{2\pi}$
///   does not underflow, so subnormal `q` work too.
fn upper_deviate(q: f64) -> (f64, usize) {
    if q >= NORMAL_CENTRAL_Q_MIN {
        let target = 0.5 - q;
        let mut t = target * SQRT_2PI;
        for step in 1..=NEWTON_MAX_STEPS {
            let tail = normal_tail(t);
            let dt = (target - 0.5 * tail.within) / normal_density(t);
            t += dt;
            if dt.abs() <= NEWTON_REL_TOL * t {
                return (t, step);
            }
        }
        return (t, NEWTON_MAX_STEPS + 1);
    }
    let ln_q = q.ln();
    let mut t = upper_deviate_start(q);
    for step in 1..=NEWTON_MAX_STEPS {
        let tail = normal_tail(t);
        let ln_lower = tail.mills.ln() - 0.5 * t * t - LN_SQRT_2PI;
        // d ln Φ(−t) / dt = −φ(t)/Φ(−t) = −1/Mills.
        let dt = (ln_lower - ln_q) * tail.mills;
        t += dt;
        if dt.abs() <= NEWTON_REL_TOL * t {
            return (t, step);
        }
    }
    (t, NEWTON_MAX_STEPS + 1)
}

/// Standard normal quantile $\Phi^{-1}(p)$ for `0 ≤ p ≤ 1` (`∓∞` at 0 and 1, NaN outside).
///
/// Newton's method on the tail that is small (see the derivation notes), from
/// Abramowitz & Stegun 26.2.23; relative error below 1e-15 against mpmath for every `p`,
/// from 5e-324 to $1 - 2^{-53}$, in at most 5 evaluations of $\Phi$.
///
/// ```
/// use approx::assert_relative_eq;
/// use nbv_active::stopping::stats::normal_quantile;
/// let z = normal_quantile(0.975);
/// assert_relative_eq!(z, 1.959_963_984_540_054, max_relative = 1e-15);
/// // Far tail: Φ⁻¹(1e-300) = −37.0470962993612 (mpmath).
/// assert_relative_eq!(normal_quantile(1e-300), -37.047_096_299_361_2, max_relative = 1e-15);
/// ```
pub fn normal_quantile(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        -upper_deviate(p).0
    } else {
        // 1 − p is exact for p ≥ 1/2.
        upper_deviate(1.0 - p).0
    }
}

/// Regularised incomplete beta function $I_x(a, b)$ for `a, b > 0`, `0 ≤ x ≤ 1`; NaN where
/// [`try_regularized_beta`] returns `None`.
///
/// ```
/// use approx::assert_relative_eq;
/// // I_x(a, 1) = x^a.
/// let v = nbv_active::stopping::stats::regularized_beta(0.3, 2.5, 1.0);
/// assert_relative_eq!(v, 0.3f64.powf(2.5), epsilon = 1e-13);
/// ```
pub fn regularized_beta(x: f64, a: f64, b: f64) -> f64 {
    try_regularized_beta(x, a, b).unwrap_or(f64::NAN)
}

/// Regularised incomplete beta function $I_x(a, b)$, or `None` when `a` or `b` is not finite
/// and positive, `x` lies outside `[0, 1]` (or is NaN), or the continued fraction does not
/// converge within its cap of $300 + 10\sqrt{\max(a, b)}$ iterations.
///
/// Relative error against mpmath (binomial sums), for sample sizes $a + b - 1$ up to 1e6:
/// below 4e-15 where the value is at least 1e-3, 1.2e-14 at 7.5e-24.
///
/// ```
/// use approx::assert_relative_eq;
/// use nbv_active::stopping::stats::try_regularized_beta;
/// // I_{1/2}(a, a) = 1/2 by symmetry, also for a = 5e5.
/// let v = try_regularized_beta(0.5, 5e5, 5e5).ok_or("no value")?;
/// assert_relative_eq!(v, 0.5, max_relative = 1e-14);
/// assert!(try_regularized_beta(1.5, 2.0, 3.0).is_none());
/// # Ok::<(), &str>(())
/// ```
pub fn try_regularized_beta(x: f64, a: f64, b: f64) -> Option<f64> {
    let valid = a > 0.0 && a.is_finite() && b > 0.0 && b.is_finite();
    if !(valid && (0.0..=1.0).contains(&x)) {
        return None;
    }
    if x == 0.0 || x == 1.0 {
        return Some(x);
    }
    // For x > 1/2, 1 − x is exact; for x ≤ 1/2, beta_pair uses x itself.
    beta_pair(x, 1.0 - x, a, b).map(|(i, _)| i)
}

/// $s$ and $e$ with $s + e = a + b$ exactly (Knuth's TwoSum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// $x^a y^b / B(a, b)$ with $y = 1 - x$, where the smaller of `x` and `y` is exact.
///
/// With $n = a + b$ and $D = x n - a = b - y n$ (passed in, see [`beta_pair`]),
/// $u = D/a$, $v = -D/b$:
/// $a\ln(x n / a) + b \ln(y n / b) = a[\ln(1+u) - u] + b[\ln(1+v) - v]$ since $a u + b v = 0$,
/// and Stirling's formula gives $1/B(a, b) = \sqrt{ab/(2\pi n)}\, n^n a^{-a} b^{-b}
/// \exp(\ln\Gamma^*(n) - \ln\Gamma^*(a) - \ln\Gamma^*(b))$. Both exponents are formed without
/// cancellation, unlike $\ln\Gamma(n) - \ln\Gamma(a) - \ln\Gamma(b) + a\ln x + b\ln y$, whose
/// terms are each about $n \ln n$.
fn beta_prefactor(x: f64, y: f64, a: f64, b: f64, n: f64, d: f64) -> f64 {
    let u = d / a;
    let v = -d / b;
    // Below the series range, x (resp. y) is the smaller, exact one and 1 + u = x n / a.
    let log1pmx_u = if u < LOG1PMX_SERIES_MIN {
        (x * (n / a)).ln() - u
    } else {
        log1p_minus_x(u)
    };
    let log1pmx_v = if v < LOG1PMX_SERIES_MIN {
        (y * (n / b)).ln() - v
    } else {
        log1p_minus_x(v)
    };
    let exponent =
        a * log1pmx_u + b * log1pmx_v + ln_gamma_star(n) - ln_gamma_star(a) - ln_gamma_star(b);
    (a / n * b / std::f64::consts::TAU).sqrt() * exponent.exp()
}

/// $(I_x(a, b), 1 - I_x(a, b))$ for `0 < x < 1`, `y = 1 − x`, the smaller of the two exact;
/// each part computed as itself where it is the smaller. `None` if the continued fraction
/// hits its cap.
///
/// Both the prefactor and the fraction need $D = x(a+b) - a = b - y(a+b)$, which near the
/// mean is a small difference of large numbers: it is formed by one fused multiply-add on the
/// exact one of `x` and `y`, with $a + b$ held exactly as a sum of two floats.
fn beta_pair(x: f64, y: f64, a: f64, b: f64) -> Option<(f64, f64)> {
    let (n, n_err) = two_sum(a, b);
    let excess = if x <= y {
        x.mul_add(n, -a) + x * n_err
    } else {
        (-y).mul_add(n, b) - y * n_err
    };
    let front = beta_prefactor(x, y, a, b, n, excess);
    // The continued fraction converges fast for x < (a+1)/(a+b+2); use symmetry otherwise
    // (y (a+b) − b = −excess).
    if x < (a + 1.0) / (a + b + 2.0) {
        let i = (front * beta_continued_fraction(x, y, a, b, excess)?.value / a).min(1.0);
        Some((i, 1.0 - i))
    } else {
        let j = (front * beta_continued_fraction(y, x, b, a, -excess)?.value / b).min(1.0);
        Some((1.0 - j, j))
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

/// The incomplete-beta continued fraction $f$ with $I_w(s, o) = w^s (1-w)^o f / (s\,B(s, o))$,
/// for $w < (s+1)/(s+o+2)$, given $\bar w = 1 - w$ and `excess` $= w (s+o) - s$ (both
/// accurate); `None` if the cap is reached.
///
/// The classical fraction $1/(1 + d_1/(1 + d_2/(1 + \dots)))$ has
/// $d_{2m+1} = -(s+m)(s+o+m)w/((s+2m)(s+2m+1))$ close to $-1$ near the mean, so forming
/// $1 + d_{2m+1} D$ in Lentz's recurrence loses up to $s \cdot 10^{-16}$ (6e-12 at
/// $s = 10^6$, $o = 10$). Here it is contracted to its even part,
/// $f = 1/(B_0 + A_1/(B_1 + A_2/(B_2 + \dots)))$ with $B_m = 1 + d_{2m} + d_{2m+1}$ and
/// $A_m = -d_{2m-1} d_{2m}$, and $1 + d_{2m+1}$ is formed as
/// $[(s+m)(2m + 1 - \text{excess} + m\bar w) + m(m+1)] / ((s+2m)(s+2m+1))$, a sum of
/// positive terms ($\text{excess} < 1$ on this side of the switch).
fn beta_continued_fraction(
    w: f64,
    w_complement: f64,
    s: f64,
    o: f64,
    excess: f64,
) -> Option<Converged> {
    let n = s + o;
    let one_plus_d_odd = |m: f64| {
        ((s + m) * (2.0 * m + 1.0 - excess + w_complement * m) + m * (m + 1.0))
            / ((s + 2.0 * m) * (s + 2.0 * m + 1.0))
    };
    let d_odd = |m: f64| -(s + m) * (n + m) * w / ((s + 2.0 * m) * (s + 2.0 * m + 1.0));
    let d_even = |m: f64| m * (o - m) * w / ((s + 2.0 * m - 1.0) * (s + 2.0 * m));
    let b0 = one_plus_d_odd(0.0);
    let mut h = if b0.abs() < LENTZ_TINY {
        LENTZ_TINY
    } else {
        b0
    };
    let mut c = h;
    let mut d = 0.0;
    for m in 1..=cf_cap(s.max(o)) {
        let mf = m as f64;
        let d_2m = d_even(mf);
        let delta = lentz_step(
            -d_odd(mf - 1.0) * d_2m,
            one_plus_d_odd(mf) + d_2m,
            &mut c,
            &mut d,
        );
        h *= delta;
        if (delta - 1.0).abs() <= CF_REL_TOL {
            return Some(Converged {
                value: 1.0 / h,
                iterations: m,
            });
        }
    }
    None
}

/// The quantile of Beta(a, b) at lower-tail probability `alpha`, as the pair
/// $(x, 1 - x)$ with $I_x(a, b) = \alpha$, both to about one ulp: it bisects the bit patterns
/// of whichever of `x` and `1 − x` is below ½. `None` if the incomplete beta fails.
fn beta_quantile(alpha: f64, a: f64, b: f64) -> Option<(f64, f64)> {
    let (i_half, _) = beta_pair(0.5, 0.5, a, b)?;
    if alpha <= i_half {
        let x = bisect_bits(0.0, 0.5, |x| {
            beta_pair(x, 1.0 - x, a, b).map(|(i, _)| i < alpha)
        })?;
        Some((x, 1.0 - x))
    } else {
        // The root lies above 1/2: search y = 1 − x; I_{1−y} falls as y grows.
        let y = bisect_bits(0.0, 0.5, |y| {
            beta_pair(1.0 - y, y, a, b).map(|(i, _)| i > alpha)
        })?;
        Some((1.0 - y, y))
    }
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
/// with $z = \Phi^{-1}(1 - \alpha/2)$. The upper end is computed as written (no cancellation);
/// the lower end as $\hat p^2 / ((1 + z^2/n)\,\text{upper})$ — the product of the two ends is
/// $\hat p^2/(1 + z^2/n)$ — which keeps its relative accuracy when $\hat p \ll z^2/n$.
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
    // 1 − confidence is exact for confidence ≥ 1/2, so z keeps its accuracy near 1.
    let z = -normal_quantile(0.5 * (1.0 - confidence));
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    let upper = (centre + half).min(1.0);
    Ok(ProportionInterval {
        lower: p * p / (denom * (centre + half)),
        upper,
    })
}

/// Clopper–Pearson ("exact") interval: Beta quantiles $B(\alpha/2; k, n-k+1)$ and
/// $B(1-\alpha/2; k+1, n-k)$, each to about one ulp (the upper end is solved as
/// $1 - B(\alpha/2; n-k, k+1)$, so it stays accurate when it is small).
///
/// Relative error of the ends against mpmath below 1e-15 up to 1e6 trials. Fails with
/// [`ActiveError::InvalidParameter`] (for `trials`) if the incomplete beta's continued fraction
/// does not converge, which no tested sample size up to 1e8 comes near.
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
    let half_alpha = 0.5 * (1.0 - confidence);
    let k = successes as f64;
    let n = trials as f64;
    let not_converged = || ActiveError::InvalidParameter {
        parameter: "trials",
        reason: format!(
            "the Clopper–Pearson interval for {successes} of {trials} needs an incomplete beta \
             whose continued fraction did not converge"
        ),
    };
    let lower = if successes == 0 {
        0.0
    } else {
        beta_quantile(half_alpha, k, n - k + 1.0)
            .ok_or_else(not_converged)?
            .0
    };
    let upper = if successes == trials {
        1.0
    } else {
        beta_quantile(half_alpha, n - k, k + 1.0)
            .ok_or_else(not_converged)?
            .1
    };
    Ok(ProportionInterval { lower, upper })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    // Reference values: the output of `scripts/reference/stats_reference.py` (mpmath 1.3.0,
    // 80 digits), pasted verbatim; `stats_reference.py --check <this file>` confirms it is
    // current.
    // BEGIN generated by scripts/reference/stats_reference.py
    // mpmath 1.3.0, 80 digits; inputs are the exact f64 values shown,
    // outputs the nearest f64. Regenerate with the script; do not edit by hand.
    /// (z, Φ(z))
    const NORMAL_CDF_REF: [(f64, f64); 28] = [
        (-37.0, 5.725571222524577e-300),
        (-30.0, 4.906713927148187e-198),
        (-20.0, 2.7536241186062337e-89),
        (-10.0, 7.619853024160525e-24),
        (-8.3, 5.205569744890254e-17),
        (-6.0, 9.86587645037698e-10),
        (-4.0, 3.1671241833119924e-05),
        (-3.0, 0.0013498980316300946),
        (-2.3, 0.01072411002167581),
        (-2.0, 0.02275013194817921),
        (-1.8, 0.0359303191129258),
        (-1.7320508075688774, 0.04163225833177519),
        (-1.7320508075688772, 0.04163225833177521),
        (-1.7, 0.04456546275854304),
        (-1.6, 0.05479929169955798),
        (-1.5, 0.06680720126885807),
        (-1.3, 0.09680048458561033),
        (-1.0, 0.15865525393145705),
        (-0.5, 0.3085375387259869),
        (-1e-08, 0.4999999960105772),
        (0.0, 0.5),
        (1e-08, 0.5000000039894228),
        (0.5, 0.6914624612740131),
        (1.0, 0.8413447460685429),
        (1.7, 0.955434537241457),
        (2.5, 0.9937903346742238),
        (6.0, 0.9999999990134123),
        (8.3, 1.0),
    ];
    /// (p, Φ⁻¹(p))
    const NORMAL_QUANTILE_REF: [(f64, f64); 20] = [
        (0.5, 0.0),
        (0.49999999999999994, -1.3914582123358836e-16),
        (0.4, -0.2533471031357997),
        (0.25, -0.6744897501960817),
        (0.24999999999999997, -0.6744897501960818),
        (0.1, -1.2815515655446004),
        (0.025, -1.9599639845400543),
        (1e-05, -4.264890793922825),
        (1e-10, -6.361340902404057),
        (1e-20, -9.262340089798407),
        (1e-100, -21.273453560965326),
        (1e-300, -37.0470962993612),
        (2.2250738585072014e-308, -37.5193793471445),
        (5e-324, -38.467405617144344),
        (0.6, 0.2533471031357997),
        (0.75, 0.6744897501960817),
        (0.975, 1.9599639845400538),
        (0.999, 3.090232306167813),
        (0.999999999999, 7.0344869100478356),
        (0.9999999999999999, 8.209536151601387),
    ];
    /// (k, P(|Z| ≤ k) = erf(k/√2))
    const NORMAL_WITHIN_REF: [(f64, f64); 8] = [
        (1e-300, 7.978845608028653e-301),
        (1e-10, 7.978845608028654e-11),
        (0.1, 0.07965567455405796),
        (1.0, 0.6826894921370859),
        (1.7320508075688772, 0.9167354833364496),
        (1.959963984540054, 0.95),
        (3.0, 0.9973002039367398),
        (6.0, 0.9999999980268247),
    ];
    /// (a, x, P(a, x), Q(a, x))
    const GAMMA_REF: [(f64, f64, f64, f64); 54] = [
        (0.5, 1e-20, 1.1283791670955126e-10, 0.999999999887162),
        (0.5, 0.001, 0.03567059172967989, 0.9643294082703201),
        (0.5, 0.1, 0.345279153981423, 0.654720846018577),
        (0.5, 0.5, 0.6826894921370859, 0.3173105078629141),
        (
            0.5,
            1.4999999999999998,
            0.9167354833364496,
            0.08326451666355042,
        ),
        (0.5, 1.5, 0.9167354833364496, 0.0832645166635504),
        (0.5, 3.0, 0.9856941215645704, 0.01430587843542964),
        (0.5, 30.0, 0.9999999999999906, 9.485737571073848e-15),
        (0.5, 300.0, 1.0, 1.674167984691788e-132),
        (0.5, 690.0, 1.0, 4.661158455673913e-302),
        (3.0, 1e-100, 1.6666666666666667e-301, 1.0),
        (3.0, 1e-05, 1.666654166716667e-16, 0.9999999999999998),
        (3.0, 0.5, 0.014387677966970687, 0.9856123220330293),
        (3.0, 2.0, 0.32332358381693654, 0.6766764161830635),
        (3.0, 3.0, 0.5768099188731565, 0.42319008112684353),
        (
            3.0,
            3.9999999999999996,
            0.7618966944464556,
            0.23810330555354442,
        ),
        (3.0, 4.0, 0.7618966944464557, 0.23810330555354434),
        (3.0, 10.0, 0.9972306042844884, 0.002769395715511576),
        (3.0, 50.0, 1.0, 2.509303552201057e-19),
        (3.0, 600.0, 1.0, 4.786642678691315e-256),
        (100.0, 5.0, 5.991878303535651e-91, 1.0),
        (100.0, 30.0, 7.338468632878333e-24, 1.0),
        (100.0, 60.0, 1.4815276326460468e-06, 0.9999985184723673),
        (100.0, 90.0, 0.15822098918643016, 0.8417790108135699),
        (100.0, 99.0, 0.473304330399461, 0.526695669600539),
        (100.0, 100.0, 0.5132987982791487, 0.48670120172085135),
        (
            100.0,
            100.99999999999999,
            0.5528962934345106,
            0.4471037065654893,
        ),
        (100.0, 101.0, 0.5528962934345113, 0.44710370656548876),
        (100.0, 110.0, 0.8417213299399129, 0.15827867006008708),
        (100.0, 130.0, 0.9972495916326934, 0.002750408367306526),
        (100.0, 200.0, 0.9999999999999981, 1.843893649711574e-15),
        (100.0, 400.0, 1.0, 1.0943747087346983e-72),
        (100.0, 600.0, 1.0, 3.701894750194653e-142),
        (5000.0, 4292.893218813452, 3.8925776989752564e-26, 1.0),
        (
            5000.0,
            4787.867965644035,
            0.0011877012942040678,
            0.9988122987057959,
        ),
        (
            5000.0,
            4929.289321881345,
            0.158647106266362,
            0.841352893733638,
        ),
        (5000.0, 4999.0, 0.49623845607517864, 0.5037615439248213),
        (5000.0, 5000.0, 0.5018806340338173, 0.49811936596618267),
        (5000.0, 5001.0, 0.5075216837260982, 0.4924783162739018),
        (
            5000.0,
            5070.710678118655,
            0.8413527314880205,
            0.15864726851197952,
        ),
        (
            5000.0,
            5212.132034355965,
            0.9984781576285573,
            0.0015218423714426865,
        ),
        (5000.0, 5707.106781186548, 1.0, 5.4134031956141835e-22),
        (5000.0, 7474.873734152916, 1.0, 2.521059176784975e-204),
        (300000.0, 280829.71048731916, 1.4019053980405246e-280, 1.0),
        (300000.0, 294522.7744249483, 4.111940413767461e-24, 1.0),
        (
            300000.0,
            298356.8323274845,
            0.0013284023252769126,
            0.9986715976747231,
        ),
        (
            300000.0,
            299452.2774424948,
            0.15865511932850265,
            0.8413448806714974,
        ),
        (300000.0, 299999.0, 0.4995144223172605, 0.5004855776827395),
        (300000.0, 300000.0, 0.5002427885446277, 0.4997572114553724),
        (300000.0, 300001.0, 0.5009711523441134, 0.4990288476558866),
        (
            300000.0,
            300547.7225575052,
            0.841344880322439,
            0.15865511967756096,
        ),
        (
            300000.0,
            301643.1676725155,
            0.998628443761592,
            0.0013715562384080597,
        ),
        (300000.0, 305477.2255750517, 1.0, 1.388693245580012e-23),
        (300000.0, 319170.28951268084, 1.0, 7.351274302242075e-258),
    ];
    /// (x, dof, P(χ²_dof ≤ x))
    const CHI_SQUARE_CDF_REF: [(f64, f64, f64); 14] = [
        (1e-06, 6.0, 2.0833325520834893e-20),
        (0.5, 6.0, 0.0021614966897625125),
        (6.0, 6.0, 0.5768099188731565),
        (12.591587243743977, 6.0, 0.95),
        (30.0, 6.0, 0.9999606915518156),
        (100.0, 6.0, 1.0),
        (1000.0, 6.0, 1.0),
        (25101.020514433643, 30000.0, 4.47416415512114e-100),
        (28775.255128608413, 30000.0, 2.0209029741611901e-07),
        (29519.900010414498, 30000.0, 0.02454386342439887),
        (30000.0, 30000.0, 0.5010857837618664),
        (30480.099989585502, 30000.0, 0.9745522055171582),
        (31224.744871391587, 30000.0, 0.9999996017986172),
        (34898.97948556636, 30000.0, 1.0),
    ];
    /// (p, dof, x with P(χ²_dof ≤ x) = p)
    const CHI_SQUARE_QUANTILE_REF: [(f64, f64, f64); 17] = [
        (1e-10, 1.0, 1.5707963267948968e-20),
        (0.025, 1.0, 0.000982069117175256),
        (0.5, 1.0, 0.4549364231195728),
        (0.975, 1.0, 5.023886187314887),
        (0.9999999999, 1.0, 41.82145620298279),
        (1e-300, 6.0, 3.6342411856642795e-100),
        (1e-10, 6.0, 0.001687221124969455),
        (0.025, 6.0, 1.2373442457912025),
        (0.5, 6.0, 5.348120627447121),
        (0.975, 6.0, 14.44937533544792),
        (0.9999999999, 6.0, 58.291802780433365),
        (1e-300, 30000.0, 21815.781530723092),
        (1e-10, 30000.0, 28468.009749123055),
        (0.025, 30000.0, 29521.80593725269),
        (0.5, 30000.0, 29999.33333596714),
        (0.975, 30000.0, 30481.982656347922),
        (0.9999999999, 30000.0, 31584.610753133584),
    ];
    /// (x, a, b, I_x(a, b), 1 − I_x(a, b))
    const BETA_REF: [(f64, f64, f64, f64, f64); 29] = [
        (0.01, 3.0, 8.0, 0.00011384911790577965, 0.9998861508820942),
        (0.1, 3.0, 8.0, 0.0701908264, 0.9298091736),
        (0.25, 3.0, 8.0, 0.4744071960449219, 0.5255928039550781),
        (0.5, 3.0, 8.0, 0.9453125, 0.0546875),
        (0.9, 3.0, 8.0, 0.9999996264, 3.735999999999994e-07),
        (
            0.4,
            500.0,
            501.0,
            1.0148030384400218e-10,
            0.9999999998985197,
        ),
        (0.48, 500.0, 501.0, 0.10858106325437795, 0.891418936745622),
        (0.5, 500.0, 501.0, 0.5126125090891804, 0.4873874909108196),
        (0.52, 500.0, 501.0, 0.9027460086403866, 0.09725399135961346),
        (0.6, 500.0, 501.0, 0.9999999999329903, 6.70097701347217e-11),
        (1e-06, 1.0, 1000.0, 0.000999500666125591, 0.9990004993338744),
        (0.001, 1.0, 1000.0, 0.6323045752290359, 0.36769542477096406),
        (0.01, 1.0, 1000.0, 0.9999568287525893, 4.317124741065824e-05),
        (0.495, 500000.0, 500001.0, 7.677585233713693e-24, 1.0),
        (
            0.499,
            500000.0,
            500001.0,
            0.022804041698682973,
            0.977195958301317,
        ),
        (
            0.5,
            500000.0,
            500001.0,
            0.5003989421806658,
            0.4996010578193341,
        ),
        (
            0.501,
            500000.0,
            500001.0,
            0.97730393977542,
            0.02269606022457999,
        ),
        (0.505, 500000.0, 500001.0, 1.0, 7.524077574562467e-24),
        (
            1e-06,
            10.0,
            999991.0,
            1.1142142328861837e-07,
            0.9999998885785767,
        ),
        (
            1e-05,
            10.0,
            999991.0,
            0.5420709110818713,
            0.45792908891812867,
        ),
        (
            3e-05,
            10.0,
            999991.0,
            0.9999928798478316,
            7.120152168407641e-06,
        ),
        (
            0.99997,
            999991.0,
            10.0,
            7.120152168537092e-06,
            0.9999928798478315,
        ),
        (
            0.99999,
            999991.0,
            10.0,
            0.4579290889238226,
            0.5420709110761774,
        ),
        (
            0.999999,
            999991.0,
            10.0,
            0.9999998885785767,
            1.1142142331776922e-07,
        ),
        (1e-10, 0.5, 0.5, 6.366197723781917e-06, 0.9999936338022762),
        (0.3, 0.5, 0.5, 0.36901011956554536, 0.6309898804344546),
        (0.9, 0.5, 0.5, 0.7951672353008665, 0.20483276469913342),
        (0.2, 2.5, 0.7, 0.010532224589409257, 0.9894677754105907),
        (0.95, 2.5, 0.7, 0.7610736381393804, 0.23892636186061952),
    ];
    /// (successes, trials, lower, upper) at 95 % confidence
    const CLOPPER_PEARSON_95_REF: [(f64, f64, f64, f64); 10] = [
        (0.0, 10.0, 0.0, 0.3084971078187608),
        (3.0, 10.0, 0.0667395111777345, 0.6524528500599972),
        (10.0, 10.0, 0.6915028921812393, 1.0),
        (1.0, 1000.0, 2.5317487491294065e-05, 0.005558924279826672),
        (500.0, 1000.0, 0.46854917297179194, 0.531450827028208),
        (999.0, 1000.0, 0.9944410757201734, 0.9999746825125088),
        (0.0, 1000000.0, 0.0, 3.688872650206488e-06),
        (
            10.0,
            1000000.0,
            4.795398777545603e-06,
            1.8390278891238532e-05,
        ),
        (500000.0, 1000000.0, 0.49901951919531184, 0.5009804808046882),
        (999999.0, 1000000.0, 0.9999944283693448, 0.9999999746821924),
    ];
    /// (successes, trials, lower, upper) at 95 % confidence
    const WILSON_95_REF: [(f64, f64, f64, f64); 8] = [
        (0.0, 10.0, 0.0, 0.2775327998628892),
        (8.0, 10.0, 0.4901624715366418, 0.9433178485456247),
        (10.0, 10.0, 0.7224672001371109, 1.0),
        (50.0, 100.0, 0.4038315303659957, 0.5961684696340044),
        (1.0, 1000.0, 0.00017654637062607806, 0.005642558597957935),
        (
            1.0,
            1000000.0,
            1.7652457674537152e-07,
            5.664911804311441e-06,
        ),
        (999999.0, 1000000.0, 0.9999943350881957, 0.9999998234754233),
        (
            3.0,
            1000000000000.0,
            1.020270728364833e-12,
            8.821188092291485e-12,
        ),
    ];
    // END generated by scripts/reference/stats_reference.py

    // Tolerances: the relative errors these tests allow, each just above what was measured
    // against the table (the derivation notes list the measured values).

    /// Φ and erf: 3.0e-15 measured (at z = −√3, where ½ − tφ(t)S cancels a factor 12;
    /// 6e-16 for |z| ≥ √3).
    const NORMAL_CDF_TOL: f64 = 4e-15;
    /// Φ⁻¹: 6.6e-16 measured.
    const NORMAL_QUANTILE_TOL: f64 = 1e-15;
    /// Incomplete gamma, beta and χ² CDF: the error grows with the logarithm of the value (the
    /// exponent of the prefactor, about |ln v|, carries a relative error of a few ulps) and
    /// with the number of terms summed, about √a (gamma) or √max(a, b) (beta):
    /// `SPECIAL_TOL_BASE + SPECIAL_TOL_PER_LN · |ln v| + TOL_PER_SQRT_SCALE · √scale`, plus
    /// [`COMPLEMENT_TOL`] for values formed as complements.
    const SPECIAL_TOL_BASE: f64 = 3e-15;
    /// See [`SPECIAL_TOL_BASE`].
    const SPECIAL_TOL_PER_LN: f64 = 4e-16;
    /// See [`SPECIAL_TOL_BASE`].
    const TOL_PER_SQRT_SCALE: f64 = 1e-17;
    /// A value computed as the complement $1 - w$ of the other tail $w$ (where that tail is the
    /// smaller one: just below the switch $x = a + 1$, or past the beta switch) adds $w$'s
    /// rounding, amplified by $w/(1 - w)$: this share of it.
    const COMPLEMENT_TOL: f64 = 5e-16;
    /// χ² quantiles: 8.8e-16 measured (one ulp of the computed CDF's exact quantile).
    const CHI_SQUARE_QUANTILE_TOL: f64 = 2e-15;
    /// Clopper–Pearson and Wilson ends: 2.1e-15 measured.
    const INTERVAL_TOL: f64 = 3e-15;
    /// Most Newton steps the normal quantile takes over a sweep of its range (measured: 5).
    const NORMAL_MAX_NEWTON_STEPS_SEEN: usize = 5;

    /// The tolerance of [`SPECIAL_TOL_BASE`] for value `v` of a function with parameter
    /// scale `a`, computed as a complement or not.
    fn special_tol(v: f64, a: f64, complement: bool) -> f64 {
        let cancellation = if complement {
            COMPLEMENT_TOL * (1.0 - v) / v
        } else {
            0.0
        };
        SPECIAL_TOL_BASE
            + SPECIAL_TOL_PER_LN * v.ln().abs()
            + TOL_PER_SQRT_SCALE * a.sqrt()
            + cancellation
    }

    /// Relative error of `got` against `want` (0 when they are equal, infinities included).
    fn rel_err(got: f64, want: f64) -> f64 {
        if got == want {
            0.0
        } else {
            ((got - want) / want).abs()
        }
    }

    /// One comparison: what, computed, reference, allowed relative error.
    struct Check {
        label: String,
        got: f64,
        want: f64,
        tol: f64,
    }

    /// Asserts every check, naming the worst (by its share of its tolerance).
    fn assert_checks(what: &str, checks: Vec<Check>) {
        let mut worst: Option<(f64, &Check)> = None;
        for c in &checks {
            let share = rel_err(c.got, c.want) / c.tol;
            if worst.is_none_or(|(w, _)| share > w || share.is_nan()) {
                worst = Some((share, c));
            }
        }
        if let Some((share, c)) = worst {
            let err = rel_err(c.got, c.want);
            eprintln!(
                "{what}: worst {}: relative error {err:.2e} = {share:.2} of its tolerance",
                c.label
            );
            assert!(
                share <= 1.0,
                "{what}: {} = {:e}, reference {:e}: relative error {err:.2e} > {:.1e}",
                c.label,
                c.got,
                c.want,
                c.tol
            );
        }
    }

    /// Checks with one tolerance for all rows.
    fn uniform(rows: impl IntoIterator<Item = (String, f64, f64)>, tol: f64) -> Vec<Check> {
        rows.into_iter()
            .map(|(label, got, want)| Check {
                label,
                got,
                want,
                tol,
            })
            .collect()
    }

    #[test]
    fn normal_cdf_keeps_relative_accuracy_to_the_far_lower_tail() {
        // The old Φ = ½ − ½ P(χ²₁ ≤ z²) gave 0 below z = −8.3 and lost digits from −6.
        let rows = NORMAL_CDF_REF
            .iter()
            .map(|&(z, want)| (format!("Φ({z})"), normal_cdf(z), want));
        assert_checks("normal_cdf", uniform(rows, NORMAL_CDF_TOL));
    }

    #[test]
    fn normal_quantile_keeps_relative_accuracy_in_both_tails() {
        let rows = NORMAL_QUANTILE_REF
            .iter()
            .map(|&(p, want)| (format!("Φ⁻¹({p:e})"), normal_quantile(p), want));
        assert_checks("normal_quantile", uniform(rows, NORMAL_QUANTILE_TOL));
    }

    #[test]
    fn normal_within_matches_erf_for_small_and_large_k() {
        let rows = NORMAL_WITHIN_REF
            .iter()
            .map(|&(k, want)| (format!("within({k:e})"), normal_within(k), want));
        assert_checks("normal_within", uniform(rows, NORMAL_CDF_TOL));
    }

    #[test]
    fn incomplete_gamma_is_accurate_for_large_a_and_in_the_tails() {
        // The old 500-term cap gave P(3e5, 3e5 − 1) = 0.320; it is 0.4995.
        let mut checks = Vec::new();
        for &(a, x, p, q) in &GAMMA_REF {
            for (name, got, want) in [
                ("P", regularized_gamma_p(a, x), p),
                ("Q", regularized_gamma_q(a, x), q),
            ] {
                checks.push(Check {
                    label: format!("{name}({a}, {x})"),
                    got,
                    want,
                    // P is computed below x = a + 1 and Q above; the other is 1 minus it.
                    tol: special_tol(want, a, (name == "Q") == (x < a + 1.0)),
                });
            }
        }
        assert_checks("incomplete gamma", checks);
    }

    #[test]
    fn chi_square_cdf_and_quantile_match_mpmath_for_nees_sized_dof() {
        let checks = CHI_SQUARE_CDF_REF
            .iter()
            .map(|&(x, dof, want)| Check {
                label: format!("F({x}; {dof})"),
                got: chi_square_cdf(x, dof as usize),
                want,
                tol: special_tol(want, dof / 2.0, x / 2.0 >= dof / 2.0 + 1.0),
            })
            .collect();
        assert_checks("chi_square_cdf", checks);
        let rows = CHI_SQUARE_QUANTILE_REF.iter().map(|&(p, dof, want)| {
            (
                format!("F⁻¹({p:e}; {dof})"),
                chi_square_quantile(p, dof as usize),
                want,
            )
        });
        assert_checks(
            "chi_square_quantile",
            uniform(rows, CHI_SQUARE_QUANTILE_TOL),
        );
    }

    #[test]
    fn incomplete_beta_and_its_complement_match_binomial_sums() {
        // Before the contracted fraction, I_0.99997(999991, 10) was off by 6e-12.
        let mut checks = Vec::new();
        for &(x, a, b, i, j) in &BETA_REF {
            let pair = beta_pair(x, 1.0 - x, a, b).unwrap_or((f64::NAN, f64::NAN));
            let direct_is_i = x < (a + 1.0) / (a + b + 2.0);
            for (label, got, want, complement) in [
                (
                    format!("I_{x}({a}, {b})"),
                    regularized_beta(x, a, b),
                    i,
                    !direct_is_i,
                ),
                (format!("1 − I_{x}({a}, {b})"), pair.1, j, direct_is_i),
            ] {
                checks.push(Check {
                    label,
                    got,
                    want,
                    tol: special_tol(want, a.max(b), complement),
                });
            }
        }
        assert_checks("incomplete beta", checks);
    }

    #[test]
    fn clopper_pearson_and_wilson_match_mpmath_up_to_a_million_trials() {
        let nan = ProportionInterval {
            lower: f64::NAN,
            upper: f64::NAN,
        };
        let mut rows = Vec::new();
        for &(k, n, lower, upper) in &CLOPPER_PEARSON_95_REF {
            let ci = clopper_pearson_interval(k as u64, n as u64, 0.95).unwrap_or(nan);
            rows.push((format!("CP lower {k}/{n}"), ci.lower, lower));
            rows.push((format!("CP upper {k}/{n}"), ci.upper, upper));
        }
        assert_checks("clopper_pearson_interval", uniform(rows, INTERVAL_TOL));
        let mut rows = Vec::new();
        for &(k, n, lower, upper) in &WILSON_95_REF {
            let ci = wilson_interval(k as u64, n as u64, 0.95).unwrap_or(nan);
            rows.push((format!("Wilson lower {k}/{n}"), ci.lower, lower));
            rows.push((format!("Wilson upper {k}/{n}"), ci.upper, upper));
        }
        assert_checks("wilson_interval", uniform(rows, INTERVAL_TOL));
    }

    #[test]
    fn incomplete_gamma_at_its_mean_follows_temme_beyond_the_table() {
        // P(a, a) = 1/2 + (1/3 + 1/(540 a) − 25/(6048 a²)) / √(2πa) + O(a^{-7/2})
        // (Temme's uniform expansion at η = 0; an independent check for a above the table).
        for a in [1e6, 1e7, 1e8] {
            let expansion = 0.5
                + (1.0 / 3.0 + 1.0 / (540.0 * a) - 25.0 / (6048.0 * a * a))
                    / (std::f64::consts::TAU * a).sqrt();
            let (p, q) = gamma_pq(a, a).unwrap_or((f64::NAN, f64::NAN));
            let checks = vec![
                Check {
                    label: format!("P({a:e}, {a:e})"),
                    got: p,
                    want: expansion,
                    tol: special_tol(expansion, a, false),
                },
                Check {
                    label: format!("Q({a:e}, {a:e})"),
                    got: q,
                    want: 1.0 - expansion,
                    tol: special_tol(1.0 - expansion, a, true),
                },
            ];
            assert_checks("incomplete gamma at its mean", checks);
        }
    }

    #[test]
    fn series_and_fraction_caps_are_never_approached() {
        // The series cap is a proven bound; the continued-fraction caps are measured: check
        // both, with the fraction needing at most half its cap, over a sweep of a and x that
        // covers the switch x = a + 1 where both converge slowest.
        let mut worst_cf: f64 = 0.0;
        let mut a = 1e-3f64;
        while a <= 1e8 {
            let r = (a + 1.0).sqrt();
            for f in [
                -3.0, -1.0, -0.3, -1e-9, 0.0, 1e-9, 0.3, 1.0, 3.0, 10.0, 100.0,
            ] {
                let x = a + 1.0 + f * r;
                if x <= 0.0 {
                    continue;
                }
                if x < a + 1.0 {
                    let s = gamma_series(a, x).map_or(usize::MAX, |c| c.iterations);
                    assert!(s <= gamma_series_cap(a), "series P({a}, {x}) needed {s}");
                } else {
                    let c = gamma_continued_fraction(a, x).map_or(usize::MAX, |c| c.iterations);
                    assert!(
                        2 * c <= cf_cap(a),
                        "fraction Q({a}, {x}) needed {c} of {}",
                        cf_cap(a)
                    );
                    worst_cf = worst_cf.max(c as f64 / cf_cap(a) as f64);
                }
            }
            a *= 3.0;
        }
        // Binomial proportions from 1 to 1e8 trials, near the mean and in the tails.
        let mut n = 1.0f64;
        while n <= 1e8 {
            for share in [0.0, 1e-6, 0.01, 0.3, 0.5] {
                let k = (share * n).round().max(1.0);
                let (a, b) = (k, n - k + 1.0);
                let sd = (a * b / ((a + b) * (a + b) * (a + b + 1.0))).sqrt();
                for zs in [-10.0, -3.0, -1.0, 0.0, 1.0, 3.0, 10.0] {
                    let x = a / (a + b) + zs * sd;
                    if !(x > 0.0 && x < 1.0) {
                        continue;
                    }
                    let excess = x * (a + b) - a;
                    let c = if x < (a + 1.0) / (a + b + 2.0) {
                        beta_continued_fraction(x, 1.0 - x, a, b, excess)
                    } else {
                        beta_continued_fraction(1.0 - x, x, b, a, -excess)
                    };
                    let c = c.map_or(usize::MAX, |c| c.iterations);
                    assert!(
                        2 * c <= cf_cap(a.max(b)),
                        "beta fraction ({x}, {a}, {b}) needed {c}"
                    );
                    worst_cf = worst_cf.max(c as f64 / cf_cap(a.max(b)) as f64);
                }
            }
            n *= 10.0;
        }
        eprintln!("worst continued-fraction use of its cap: {worst_cf:.3}");
    }

    #[test]
    fn normal_quantile_converges_in_few_newton_steps_and_round_trips() {
        let mut max_steps = 0;
        // Start above the smallest subnormal, whose product with 1.37 rounds back to itself.
        let mut q = 1e-320f64;
        while q < 0.5 {
            let (t, steps) = upper_deviate(q);
            max_steps = max_steps.max(steps);
            // Round trip: Φ(−t) = q to the conditioning of Φ at −t (|d ln Φ / d ln t| ≈ t²+1)
            // times a few ulps, where Φ does not underflow.
            if q > 1e-300 {
                let tol = 8.0 * f64::EPSILON * (1.0 + t * t);
                assert!(rel_err(normal_cdf(-t), q) <= tol, "Φ(−{t}) vs {q}");
            }
            q *= 1.37;
        }
        for i in 1..200 {
            let (_, steps) = upper_deviate(0.25 + 0.25 * f64::from(i) / 200.0);
            max_steps = max_steps.max(steps);
        }
        eprintln!("most Newton steps: {max_steps}");
        assert!(
            max_steps <= NORMAL_MAX_NEWTON_STEPS_SEEN,
            "{max_steps} Newton steps"
        );
    }

    #[test]
    fn normal_cdf_is_monotone_and_continuous_across_the_method_switch() {
        // Series below t = √3, continued fraction above: neighbouring floats agree.
        let t = NORMAL_SERIES_T2_MAX.sqrt();
        let (below, above) = (t - 4.0 * f64::EPSILON, t + 4.0 * f64::EPSILON);
        assert!(normal_cdf(-below) >= normal_cdf(-above));
        assert_relative_eq!(normal_cdf(-below), normal_cdf(-above), max_relative = 1e-14);
        let mut z = -38.0;
        let mut last = 0.0;
        while z < 38.0 {
            let p = normal_cdf(z);
            assert!(p >= last, "Φ not monotone at {z}");
            last = p;
            z += 0.013;
        }
    }

    #[test]
    fn invalid_arguments_give_none_or_nan_not_values() {
        assert!(try_regularized_gamma_p(0.0, 1.0).is_none());
        assert!(try_regularized_gamma_q(f64::NAN, 1.0).is_none());
        assert!(try_regularized_gamma_p(2.0, -1.0).is_none());
        assert!(try_regularized_gamma_p(f64::INFINITY, 1.0).is_none());
        assert!(regularized_gamma_p(2.0, f64::NAN).is_nan());
        assert!(try_regularized_beta(0.5, -1.0, 2.0).is_none());
        assert!(regularized_beta(f64::NAN, 1.0, 2.0).is_nan());
        assert!(chi_square_cdf(f64::NAN, 3).is_nan());
        assert!(chi_square_quantile(f64::NAN, 3).is_nan());
        assert!(chi_square_quantile(1.5, 3).is_nan());
        assert!(normal_cdf(f64::NAN).is_nan());
        assert!(normal_within(f64::NAN).is_nan());
        assert!(normal_quantile(f64::NAN).is_nan());
        assert!(normal_quantile(-0.1).is_nan());
        // The ends of the domain are values, not errors.
        assert_eq!(normal_quantile(0.0), f64::NEG_INFINITY);
        assert_eq!(normal_quantile(1.0), f64::INFINITY);
        assert_eq!(chi_square_quantile(1.0, 4), f64::INFINITY);
        assert_eq!(chi_square_quantile(0.0, 4), 0.0);
        assert_eq!(normal_cdf(f64::NEG_INFINITY), 0.0);
        assert_eq!(regularized_gamma_q(3.0, f64::INFINITY), 0.0);
    }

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
        // Stirling's remainder is continuous where its method switches.
        let below = ln_gamma_star(STIRLING_MIN - 1e-12);
        assert_relative_eq!(below, ln_gamma_star(STIRLING_MIN), max_relative = 1e-12);
    }

    #[test]
    fn log1p_minus_x_matches_its_definition_away_from_cancellation() {
        for u in [-0.5f64, -0.3, -1e-3, 1e-3, 0.2, 0.999, 1.0, 3.0, 100.0] {
            let direct = u.ln_1p() - u;
            // The direct form loses about |u| / |ln(1+u) − u| ulps; allow for that.
            let tol = 4.0 * f64::EPSILON * (u.abs() / direct.abs()).max(1.0);
            assert_relative_eq!(log1p_minus_x(u), direct, max_relative = tol);
        }
        assert_eq!(log1p_minus_x(0.0), 0.0);
        // Small u: −u²/2 + u³/3 − u⁴/4.
        let u = 1e-5;
        assert_relative_eq!(
            log1p_minus_x(u),
            -u * u / 2.0 + u * u * u / 3.0,
            max_relative = 1e-14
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
    fn clopper_pearson_contains_wilson_except_at_extreme_counts_of_larger_samples() {
        let nan = ProportionInterval {
            lower: f64::NAN,
            upper: f64::NAN,
        };
        let cp = clopper_pearson_interval(50, 100, 0.95).unwrap_or(nan);
        // Reference: R binom.test(50, 100)$conf.int = 0.3983211 0.6016789.
        assert_relative_eq!(cp.lower, 0.398_321_1, epsilon = 1e-6);
        assert_relative_eq!(cp.upper, 0.601_678_9, epsilon = 1e-6);
        let all = clopper_pearson_interval(10, 10, 0.95).unwrap_or(nan);
        assert_relative_eq!(all.lower, 0.025f64.powf(0.1), epsilon = 1e-12);
        assert_relative_eq!(all.upper, 1.0);
        // The Wilson interval, written out here from its textbook formula with
        // z = Φ⁻¹(0.975), lies inside Clopper–Pearson for every count of 1 to 120 trials except
        // at the extremes of larger samples: at k = 0 (and k = n) Wilson's outer end
        // z²/(n + z²) passes Clopper–Pearson's 1 − (α/2)^(1/n) from 46 trials on, and at
        // k = 1 (and n − 1) from 97 trials on. Both halves of that claim are checked.
        let z = 1.959_963_984_540_054f64;
        for n in 1..=120u64 {
            for k in 0..=n {
                let (nf, p) = (n as f64, k as f64 / n as f64);
                let denom = 1.0 + z * z / nf;
                let centre = (p + z * z / (2.0 * nf)) / denom;
                let half = z * (p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt() / denom;
                let (w_lower, w_upper) = ((centre - half).max(0.0), (centre + half).min(1.0));
                let cp = clopper_pearson_interval(k, n, 0.95).unwrap_or(nan);
                let slack = 1e-12;
                let inside = cp.lower <= w_lower + slack && w_upper <= cp.upper + slack;
                let extreme = k.min(n - k);
                let expected = !((extreme == 0 && n >= 46) || (extreme == 1 && n >= 97));
                assert_eq!(
                    inside, expected,
                    "{k}/{n}: Wilson [{w_lower}, {w_upper}], Clopper–Pearson [{}, {}]",
                    cp.lower, cp.upper
                );
                // And the library's Wilson interval is that formula.
                let w = wilson_interval(k, n, 0.95).unwrap_or(nan);
                assert_relative_eq!(w.lower, w_lower, epsilon = 1e-15, max_relative = 1e-13);
                assert_relative_eq!(w.upper, w_upper, epsilon = 1e-15, max_relative = 1e-13);
            }
        }
    }

    #[test]
    fn binomial_inputs_are_checked() {
        assert!(wilson_interval(3, 0, 0.9).is_err());
        assert!(wilson_interval(4, 3, 0.9).is_err());
        assert!(clopper_pearson_interval(1, 3, 1.0).is_err());
        assert!(clopper_pearson_interval(1, 3, f64::NAN).is_err());
    }
}
