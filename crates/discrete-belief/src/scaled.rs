//! Positive numbers as $m \cdot 2^e$ with $m \in [1, 2)$ and an `i32`
//! exponent: products of probabilities far below the smallest `f64`
//! (Bayes' update of extreme beliefs) without underflow. Splitting is
//! exact; a product and the conversion back to `f64` round once each, like
//! the plain `f64` operations they replace.

use std::f64::consts::LN_2;

/// Exponent bias of an IEEE 754 double.
const EXP_BIAS: i32 = 1023;
/// The 52 stored mantissa bits of a double.
const MANTISSA_BITS: u64 = (1 << 52) - 1;
/// $2^{64}$: lifts any subnormal into the normal range, exactly.
const TWO_POW_64: f64 = 18_446_744_073_709_551_616.0;
/// Below this exponent $m \cdot 2^k$ ($m < 2$) is under $2^{-1076}$, less
/// than half the smallest subnormal $2^{-1074}$, and rounds to zero.
const SMALLEST_ROUNDED_EXP: i32 = -1076;

/// $m \cdot 2^e$, $m \in [1, 2)$: a finite positive number with an
/// unbounded (`i32`) exponent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scaled {
    mantissa: f64,
    exp2: i32,
}

impl Scaled {
    /// `x` split exactly into $m \cdot 2^e$; `None` unless `x` is finite
    /// and positive (subnormals included).
    pub(crate) fn new(x: f64) -> Option<Self> {
        if !(x > 0.0 && x.is_finite()) {
            return None;
        }
        let (x, shift) = if x < f64::MIN_POSITIVE {
            (x * TWO_POW_64, -64)
        } else {
            (x, 0)
        };
        let bits = x.to_bits();
        let biased = ((bits >> 52) & 0x7ff) as i32;
        Some(Self {
            mantissa: f64::from_bits((bits & MANTISSA_BITS) | ((EXP_BIAS as u64) << 52)),
            exp2: biased - EXP_BIAS + shift,
        })
    }

    /// The binary exponent $e$.
    pub(crate) fn exp2(self) -> i32 {
        self.exp2
    }

    /// The product (the mantissas' product rounds once; the exponents add).
    pub(crate) fn mul(self, other: Self) -> Self {
        let m = self.mantissa * other.mantissa; // in [1, 4)
        let exp2 = self.exp2.saturating_add(other.exp2);
        if m >= 2.0 {
            Self {
                mantissa: 0.5 * m,
                exp2: exp2.saturating_add(1),
            }
        } else {
            Self { mantissa: m, exp2 }
        }
    }

    /// $m \cdot 2^{e + k}$ (exact).
    pub(crate) fn mul_pow2(self, k: i32) -> Self {
        Self {
            mantissa: self.mantissa,
            exp2: self.exp2.saturating_add(k),
        }
    }

    /// $m \cdot 2^{e + k}$ as an `f64`, rounded once: zero below the
    /// subnormals, infinite above `f64::MAX`.
    pub(crate) fn to_f64_times_pow2(self, k: i32) -> f64 {
        mul_pow2(self.mantissa, self.exp2.saturating_add(k))
    }

    /// The value as an `f64` (see [`Scaled::to_f64_times_pow2`]).
    pub(crate) fn to_f64(self) -> f64 {
        self.to_f64_times_pow2(0)
    }

    /// $\ln m + e \ln 2$: the natural logarithm, accurate at any exponent.
    pub(crate) fn ln(self) -> f64 {
        self.mantissa.ln() + f64::from(self.exp2) * LN_2
    }
}

/// $2^k$ for $k \in [-1022, 1023]$ (a normal float, exact).
fn pow2(k: i32) -> f64 {
    debug_assert!((-1022..=1023).contains(&k));
    f64::from_bits(((k + EXP_BIAS) as u64) << 52)
}

/// $m \cdot 2^k$ for $m \in [1, 2)$, rounded once.
fn mul_pow2(m: f64, k: i32) -> f64 {
    if k > 1023 {
        f64::INFINITY
    } else if k >= -1022 {
        m * pow2(k)
    } else if k >= SMALLEST_ROUNDED_EXP {
        // m · 2^(k + 1022) is normal and exact; the second product is the
        // only rounding (into the subnormals).
        (m * pow2(k + 1022)) * pow2(-1022)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_is_exact_for_normals_and_subnormals() {
        for x in [
            1.0,
            1.5,
            0.75,
            1e-300,
            f64::MIN_POSITIVE,
            5e-324,
            3e-310,
            1e300,
        ] {
            let s = Scaled::new(x).unwrap();
            assert!((1.0..2.0).contains(&s.mantissa), "{x}: {s:?}");
            assert_eq!(s.to_f64(), x);
        }
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(Scaled::new(bad), None);
        }
    }

    #[test]
    fn products_below_the_smallest_float_keep_their_value() {
        let a = Scaled::new(1e-250).unwrap();
        let b = Scaled::new(3e-90).unwrap();
        let p = a.mul(b);
        assert_eq!(p.to_f64(), 0.0); // 3e-340 underflows as an f64
        let ln10 = std::f64::consts::LN_10;
        assert!((p.ln() - (3f64.ln() - 340.0 * ln10)).abs() <= 1e-12);
        // Scaled back up by 2^1000 it is an ordinary number again.
        let up = p.to_f64_times_pow2(1000);
        let want = (3f64.ln() - 340.0 * ln10 + 1000.0 * LN_2).exp();
        assert!((up - want).abs() <= 1e-13 * want, "{up} vs {want}");
    }

    #[test]
    fn rounding_into_the_subnormals_is_a_single_rounding() {
        let s = Scaled::new(1.5).unwrap();
        assert_eq!(s.to_f64_times_pow2(-1074), 2.0 * 5e-324); // 1.5 ulp, ties to even
        assert_eq!(s.to_f64_times_pow2(-1075), 5e-324);
        assert_eq!(s.to_f64_times_pow2(-1077), 0.0);
        assert_eq!(s.to_f64_times_pow2(1024), f64::INFINITY);
        assert_eq!(s.to_f64_times_pow2(-1030), 1.5 * 2f64.powi(-1030));
    }
}
