//! Seeded Gaussian sampling: one Box–Muller core and the draws built on it.
//!
//! Every function here is a pure function of the generator's stream, so a
//! seeded run repeats bit for bit; the simulation goldens of the `nbv` crate
//! depend on that. The core is [`box_muller`], which takes its two uniforms
//! from the caller, so that code drawing its uniforms differently can share
//! the transform without changing its stream. [`standard_normal`] draws the
//! uniforms with one private function, documented below, and
//! [`tangent_sample`] fills a tangent vector with it.
//!
//! ```
//! use approx::assert_relative_eq;
//! use pose_belief::{Matrix6, sampling};
//! use rand::SeedableRng;
//!
//! // ξ = L z with Σ = L Lᵀ, here a diagonal with standard deviations 0.01 m and 0.02 rad.
//! let l = Matrix6::from_diagonal(&pose_belief::Vector6::new(0.01, 0.01, 0.01, 0.02, 0.02, 0.02));
//! let mut rng = rand::rngs::StdRng::seed_from_u64(11);
//! let n = 10_000;
//! let var_phi_x = (0..n).map(|_| sampling::tangent_sample(&l, &mut rng)[3].powi(2)).sum::<f64>() / n as f64;
//! // Variance 4e-4 with standard error 4e-4·√(2/n); five of them allowed.
//! assert_relative_eq!(var_phi_x, 4e-4, epsilon = 5.0 * 4e-4 * (2.0 / n as f64).sqrt());
//! ```

use nalgebra::{Matrix6, Vector6};

/// Smallest `u1` passed to `ln` by [`box_muller`], so that the logarithm
/// stays finite. The uniforms drawn in this crate are at least 2⁻⁵³, so the
/// clamp only acts on caller-supplied `u1 < 1e-300` (including 0).
const MIN_UNIFORM: f64 = 1e-300;

/// `2⁵³`: one uniform draw keeps the top 53 bits of a `u64`, the precision of
/// an `f64` mantissa, so every draw is an exact multiple of `2⁻⁵³`.
const UNIFORM_DENOMINATOR: f64 = (1u64 << 53) as f64;

/// The Box–Muller transform, cosine branch:
///
/// $$
/// z = \sqrt{-2 \ln u_1} \, \cos(2 \pi u_2),
/// $$
///
/// standard normal when $u_1$ is uniform on $(0, 1]$ and $u_2$ uniform on
/// $[0, 1)$, independently. The caller draws the uniforms, so callers with
/// different uniform constructions share this one transform bit for bit.
///
/// `u1_in_0_1_closed` is clamped below at `1e-300` (so `0`, negative values
/// and NaN give a large finite value instead of an infinite or NaN one); a
/// `u1` above 1 gives NaN, and so does a non-finite `u2`. Neither happens for
/// draws in the stated ranges.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::sampling::box_muller;
/// // −2 ln u₁ = 1 and cos 0 = 1.
/// assert_relative_eq!(box_muller((-0.5_f64).exp(), 0.0), 1.0, max_relative = 1e-15);
/// // −2 ln u₁ = 4 and cos π = −1.
/// assert_relative_eq!(box_muller((-2.0_f64).exp(), 0.5), -2.0, max_relative = 1e-15);
/// assert_eq!(box_muller(1.0, 0.3), 0.0);
/// assert!(box_muller(0.0, 0.0).is_finite());
/// ```
#[inline]
pub fn box_muller(u1_in_0_1_closed: f64, u2: f64) -> f64 {
    (-2.0 * u1_in_0_1_closed.max(MIN_UNIFORM).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// The two uniforms of one [`standard_normal`] draw, taken from two
/// consecutive `next_u64` calls in this order:
///
/// - `u1 = (⌊x₁ / 2¹¹⌋ + 1) / 2⁵³ ∈ (0, 1]`,
/// - `u2 = ⌊x₂ / 2¹¹⌋ / 2⁵³ ∈ [0, 1)`,
///
/// i.e. the top 53 bits of each word. Every operation is exact, so the pair
/// is a pure function of the two words. (rand's `random::<f64>()` gives the
/// same `u2`, but `1.0 - random::<f64>()` is a different `u1`.)
#[inline]
fn uniform_pair<R: rand::Rng + ?Sized>(rng: &mut R) -> (f64, f64) {
    let u1 = ((rng.next_u64() >> 11) as f64 + 1.0) / UNIFORM_DENOMINATOR;
    let u2 = (rng.next_u64() >> 11) as f64 / UNIFORM_DENOMINATOR;
    (u1, u2)
}

/// One standard normal variate: [`box_muller`] of two uniforms from two
/// `next_u64` calls (`u1 ∈ (0, 1]`, then `u2 ∈ [0, 1)`, the top 53 bits of
/// each word). The second Box–Muller variate is discarded, so each call
/// consumes exactly two words and seeded runs repeat exactly.
///
/// ```
/// use approx::assert_abs_diff_eq;
/// use rand::SeedableRng;
/// let mut rng = rand::rngs::StdRng::seed_from_u64(7);
/// let n = 20_000;
/// let draws: Vec<f64> = (0..n).map(|_| pose_belief::sampling::standard_normal(&mut rng)).collect();
/// let mean = draws.iter().sum::<f64>() / n as f64;
/// let var = draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
/// // Five standard errors: 5/√n for the mean, 5·√(2/n) for the variance.
/// assert_abs_diff_eq!(mean, 0.0, epsilon = 5.0 / (n as f64).sqrt());
/// assert_abs_diff_eq!(var, 1.0, epsilon = 5.0 * (2.0 / n as f64).sqrt());
/// ```
#[inline]
pub fn standard_normal<R: rand::Rng + ?Sized>(rng: &mut R) -> f64 {
    let (u1, u2) = uniform_pair(rng);
    box_muller(u1, u2)
}

/// Draws a tangent vector $\xi = L z$, $z \sim \mathcal N(0, I_6)$, where `l`
/// is a square root of the covariance ($\Sigma = L L^\top$, for example
/// [`crate::PoseGaussian::cholesky_lower`]); so $\xi \sim \mathcal N(0, \Sigma)$
/// in whatever tangent `l` belongs to. The six entries of `z` are drawn with
/// [`standard_normal`] in index order, `z₀` first.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{Matrix6, Vector6, sampling};
/// use rand::SeedableRng;
/// let l = Matrix6::from_diagonal(&Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3));
/// let mut rng = rand::rngs::StdRng::seed_from_u64(3);
/// let mut same = rand::rngs::StdRng::seed_from_u64(3);
/// let xi = sampling::tangent_sample(&l, &mut rng);
/// // z is drawn in index order: the same stream gives z₀, then z₁, …
/// let z0 = sampling::standard_normal(&mut same);
/// let z1 = sampling::standard_normal(&mut same);
/// assert_relative_eq!(xi[0], z0);
/// assert_relative_eq!(xi[1], 2.0 * z1);
/// ```
#[inline]
pub fn tangent_sample<R: rand::Rng + ?Sized>(l: &Matrix6<f64>, rng: &mut R) -> Vector6<f64> {
    let z = Vector6::from_fn(|_, _| standard_normal(rng));
    l * z
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::{StdRng, Xoshiro256PlusPlus};
    use rand::{Rng, RngExt, SeedableRng};

    /// Draws per moment test; standard errors below are stated for this n.
    const N: usize = 200_000;
    /// Standard errors allowed (a two-sided 5σ event has probability ~6e-7).
    const K_SIGMA: f64 = 5.0;
    /// Words compared in the bit-identity tests.
    const N_BITWISE: usize = 10_000;

    /// The original `nbv::simulate::standard_normal`, copied verbatim as the oracle.
    fn simulate_oracle<R: Rng + ?Sized>(rng: &mut R) -> f64 {
        let u1 = ((rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
        let u2 = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (-2.0 * u1.max(MIN_UNIFORM).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// The original `nbv::generate::standard_normal`, copied verbatim as the oracle.
    fn generate_oracle(rng: &mut Xoshiro256PlusPlus) -> f64 {
        let u1 = 1.0 - rng.random::<f64>();
        let u2 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// The original `nbv::simulate::gaussian_tangent_sample`, with the oracle sampler.
    fn tangent_oracle<R: Rng + ?Sized>(l: &Matrix6<f64>, rng: &mut R) -> Vector6<f64> {
        let z = Vector6::from_fn(|_, _| simulate_oracle(rng));
        l * z
    }

    #[test]
    fn standard_normal_is_bit_identical_to_the_simulate_original() {
        for seed in [0, 7, 42] {
            let mut ours = StdRng::seed_from_u64(seed);
            let mut theirs = StdRng::seed_from_u64(seed);
            for i in 0..N_BITWISE {
                let (a, b) = (standard_normal(&mut ours), simulate_oracle(&mut theirs));
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "seed {seed}, draw {i}: {a} vs {b}"
                );
            }
            // Both consumed the same number of words.
            assert_eq!(ours.next_u64(), theirs.next_u64());
        }
    }

    #[test]
    fn box_muller_reproduces_the_generate_original_with_its_own_uniforms() {
        // `TAU` and `2.0 * PI` are the same double, so the cosine argument matches.
        assert_eq!(
            std::f64::consts::TAU.to_bits(),
            (2.0 * std::f64::consts::PI).to_bits()
        );
        for seed in [0, 3, 2024] {
            let mut ours = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut theirs = ours.clone();
            for i in 0..N_BITWISE {
                let u1 = 1.0 - ours.random::<f64>();
                let u2 = ours.random::<f64>();
                let (a, b) = (box_muller(u1, u2), generate_oracle(&mut theirs));
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "seed {seed}, draw {i}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn standard_normal_differs_from_the_generate_stream() {
        // Same generator and seed, different u1 construction: the draws differ,
        // so `generate` cannot call `standard_normal` without changing its output.
        let mut a = Xoshiro256PlusPlus::seed_from_u64(5);
        let mut b = a.clone();
        let differing = (0..100)
            .filter(|_| standard_normal(&mut a) != generate_oracle(&mut b))
            .count();
        assert_eq!(differing, 100);
    }

    #[test]
    fn tangent_sample_is_bit_identical_to_the_simulate_original() {
        let l = Matrix6::from_fn(|r, c| {
            if c <= r {
                0.1 + 0.05 * (r as f64) - 0.02 * (c as f64)
            } else {
                0.0
            }
        });
        let mut ours = StdRng::seed_from_u64(9);
        let mut theirs = StdRng::seed_from_u64(9);
        for i in 0..N_BITWISE {
            let (a, b) = (
                tangent_sample(&l, &mut ours),
                tangent_oracle(&l, &mut theirs),
            );
            for k in 0..6 {
                assert_eq!(a[k].to_bits(), b[k].to_bits(), "draw {i}, entry {k}");
            }
        }
    }

    #[test]
    fn box_muller_edges() {
        // Largest |z| reachable from this crate's uniforms: u1 = 2⁻⁵³.
        let smallest = 1.0 / UNIFORM_DENOMINATOR;
        let z_max = box_muller(smallest, 0.0);
        let expected = (106.0 * std::f64::consts::LN_2).sqrt(); // √(−2 ln 2⁻⁵³) ≈ 8.57
        assert!(
            (z_max - expected).abs() <= 4.0 * f64::EPSILON * expected,
            "{z_max}"
        );
        // The clamp: 0, negatives and NaN act as 1e-300.
        let clamped = box_muller(MIN_UNIFORM, 0.0);
        assert_eq!(box_muller(0.0, 0.0), clamped);
        assert_eq!(box_muller(-1.0, 0.0), clamped);
        assert_eq!(box_muller(f64::NAN, 0.0), clamped);
        assert!(clamped.is_finite());
        // u1 = 1 is the mode: zero.
        assert_eq!(box_muller(1.0, 0.25), 0.0);
        // Out of range: NaN, not a panic.
        assert!(box_muller(1.5, 0.0).is_nan());
        assert!(box_muller(0.5, f64::INFINITY).is_nan());
    }

    #[test]
    fn uniform_pair_is_in_range_and_exact() {
        let mut rng = StdRng::seed_from_u64(1);
        let mut words = StdRng::seed_from_u64(1);
        for _ in 0..N_BITWISE {
            let (u1, u2) = uniform_pair(&mut rng);
            assert!(u1 > 0.0 && u1 <= 1.0, "{u1}");
            assert!((0.0..1.0).contains(&u2), "{u2}");
            // Exact multiples of 2⁻⁵³ of the top 53 bits.
            assert_eq!(
                (u1 * UNIFORM_DENOMINATOR) as u64,
                (words.next_u64() >> 11) + 1
            );
            assert_eq!((u2 * UNIFORM_DENOMINATOR) as u64, words.next_u64() >> 11);
        }
    }

    /// Mean of `f` over `N` standard normal draws from `seed`.
    fn sample_mean(seed: u64, f: impl Fn(f64) -> f64) -> f64 {
        let mut rng = StdRng::seed_from_u64(seed);
        (0..N).map(|_| f(standard_normal(&mut rng))).sum::<f64>() / N as f64
    }

    #[test]
    fn standard_normal_moments_within_five_standard_errors() {
        let n = N as f64;
        // E z^k and Var z^k = E z^{2k} − (E z^k)² of the standard normal, k = 1..4:
        // (0, 1), (1, 2), (0, 15), (3, 96).
        let cases: [(i32, f64, f64); 4] =
            [(1, 0.0, 1.0), (2, 1.0, 2.0), (3, 0.0, 15.0), (4, 3.0, 96.0)];
        for (k, expected, variance) in cases {
            let got = sample_mean(17, |z| z.powi(k));
            let standard_error = (variance / n).sqrt();
            assert!(
                (got - expected).abs() <= K_SIGMA * standard_error,
                "E z^{k} = {got}, expected {expected} ± {K_SIGMA}·{standard_error:e}"
            );
        }
        // The CDF at a few points: an indicator has variance p(1 − p).
        for (x, p) in [
            (-1.0, 0.158_655_253_931_457_05),
            (0.0, 0.5),
            (1.959_963_984_540_054, 0.975),
        ] {
            let got = sample_mean(23, |z| f64::from(u8::from(z <= x)));
            let standard_error = (p * (1.0 - p) / n).sqrt();
            assert!(
                (got - p).abs() <= K_SIGMA * standard_error,
                "P(z ≤ {x}) = {got}, expected {p} ± {K_SIGMA}·{standard_error:e}"
            );
        }
    }

    #[test]
    fn consecutive_draws_are_uncorrelated() {
        // E[z_i z_{i+1}] = 0 with variance 1 for independent standard normals.
        let mut rng = StdRng::seed_from_u64(29);
        let mut previous = standard_normal(&mut rng);
        let mut sum = 0.0;
        for _ in 0..N {
            let z = standard_normal(&mut rng);
            sum += previous * z;
            previous = z;
        }
        let got = sum / N as f64;
        let standard_error = (1.0 / N as f64).sqrt();
        assert!(got.abs() <= K_SIGMA * standard_error, "lag-1 moment {got}");
    }

    #[test]
    fn tangent_sample_covariance_within_five_standard_errors() {
        // A full lower factor, so every covariance entry is exercised.
        let l = Matrix6::from_fn(|r, c| match r.cmp(&c) {
            std::cmp::Ordering::Equal => 0.5 + 0.1 * r as f64,
            std::cmp::Ordering::Greater => 0.2 - 0.03 * (r + c) as f64,
            std::cmp::Ordering::Less => 0.0,
        });
        let sigma = l * l.transpose();
        let mut rng = StdRng::seed_from_u64(31);
        let mut second = Matrix6::<f64>::zeros();
        let mut first = Vector6::<f64>::zeros();
        for _ in 0..N {
            let xi = tangent_sample(&l, &mut rng);
            first += xi;
            second += xi * xi.transpose();
        }
        let n = N as f64;
        for i in 0..6 {
            // Mean: standard error √(Σii / n).
            let se_mean = (sigma[(i, i)] / n).sqrt();
            assert!(
                (first[i] / n).abs() <= K_SIGMA * se_mean,
                "mean {i}: {}",
                first[i] / n
            );
            for j in 0..6 {
                // E[ξi ξj] = Σij; Var(ξi ξj) = Σii Σjj + Σij² (Isserlis).
                let se = ((sigma[(i, i)] * sigma[(j, j)] + sigma[(i, j)].powi(2)) / n).sqrt();
                let got = second[(i, j)] / n;
                assert!(
                    (got - sigma[(i, j)]).abs() <= K_SIGMA * se,
                    "({i}, {j}): {got} vs {} ± {K_SIGMA}·{se:e}",
                    sigma[(i, j)]
                );
            }
        }
    }
}
