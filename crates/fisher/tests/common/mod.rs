//! Shared helpers for the integration tests: seeded random matrices and a double-double
//! reference implementation of the gain.
#![allow(dead_code)]
// Index loops mirror the textbook Cholesky and product formulas.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};

pub(crate) fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

pub(crate) fn normal(rng: &mut StdRng) -> f64 {
    StandardNormal.sample(rng)
}

/// A random SPD 6x6 covariance with standard deviations around `scale`.
pub(crate) fn random_spd6(rng: &mut StdRng, scale: f64) -> Matrix6<f64> {
    let b = Matrix6::from_fn(|_, _| normal(rng));
    (b * b.transpose() / 6.0 + Matrix6::from_diagonal_element(0.2)) * (scale * scale)
}

/// A random PSD information of rank `rank` (sum of `rank` outer products).
pub(crate) fn random_information6(rng: &mut StdRng, rank: usize, scale: f64) -> Matrix6<f64> {
    let mut j = Matrix6::zeros();
    for _ in 0..rank {
        let h = nalgebra::Vector6::from_fn(|_, _| normal(rng) * scale);
        j += h * h.transpose();
    }
    j
}

pub(crate) fn uniform(rng: &mut StdRng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

pub(crate) fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Adjoint of T = (R, t) for the tangent order [rho; phi]:
/// `[[R, [t]x R], [0, R]]`, mapping a right-perturbation tangent to the left one.
pub(crate) fn adjoint(rotation: &Rotation3<f64>, t: &Vector3<f64>) -> Matrix6<f64> {
    let r = *rotation.matrix();
    let mut ad = Matrix6::zeros();
    ad.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    ad.fixed_view_mut::<3, 3>(0, 3).copy_from(&(skew(t) * r));
    ad.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    ad
}

/// Permutation from [rho; phi] to [phi; rho]: row i of the result picks component perm[i].
pub(crate) fn rotation_first_permutation() -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| if c == (r + 3) % 6 { 1.0 } else { 0.0 })
}

// ---------------------------------------------------------------------------------------------
// Double-double ("dd") arithmetic: an unevaluated sum hi + lo with |lo| <= ulp(hi)/2, about 106
// bits of precision. Algorithms from Dekker (1971) and Knuth's TwoSum; products use FMA.
// Used as the high-precision reference for ill-conditioned gains.

#[derive(Clone, Copy, Debug)]
pub(crate) struct Dd {
    pub(crate) hi: f64,
    pub(crate) lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    pub(crate) const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    pub(crate) fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
    pub(crate) fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }
    pub(crate) fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    pub(crate) fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }
    pub(crate) fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, o.hi);
        let e = e + (self.hi * o.lo + self.lo * o.hi);
        let (hi, lo) = quick_two_sum(p, e);
        Dd { hi, lo }
    }
    pub(crate) fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.sub(o.mul(Dd::from(q1)));
        let q2 = r.hi / o.hi;
        let r = r.sub(o.mul(Dd::from(q2)));
        let q3 = r.hi / o.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo }.add(Dd::from(q3))
    }
    pub(crate) fn sqrt(self) -> Dd {
        // One Newton step from the f64 root doubles the precision.
        let s = Dd::from(self.hi.sqrt());
        let correction = self.sub(s.mul(s)).div(s.add(s));
        s.add(correction)
    }
    /// ln(1 + self), accurate to f64 precision relative to the result.
    pub(crate) fn ln_1p(self) -> f64 {
        self.hi.ln_1p() + self.lo / (1.0 + self.hi)
    }
}

/// Reference `1/2 logdet(I + S^T J S)` with `Sigma = S S^T`, all in double-double, treating the
/// f64 inputs as exact. Pivots of I + K are written 1 + e_j so small gains keep their precision.
pub(crate) fn reference_gain_dd(sigma: &Matrix6<f64>, j: &Matrix6<f64>) -> f64 {
    let n = 6;
    let a = |m: &Matrix6<f64>, r: usize, c: usize| Dd::from(m[(r, c)]);
    // Cholesky of sigma.
    let mut l = [[Dd::ZERO; 6]; 6];
    for c in 0..n {
        let mut d = a(sigma, c, c);
        for k in 0..c {
            d = d.sub(l[c][k].mul(l[c][k]));
        }
        assert!(d.hi > 0.0, "reference: sigma not SPD at pivot {c}");
        l[c][c] = d.sqrt();
        for r in (c + 1)..n {
            let mut s = a(sigma, r, c);
            for k in 0..c {
                s = s.sub(l[r][k].mul(l[c][k]));
            }
            l[r][c] = s.div(l[c][c]);
        }
    }
    // K = L^T J L.
    let mut jl = [[Dd::ZERO; 6]; 6];
    for r in 0..n {
        for c in 0..n {
            let mut s = Dd::ZERO;
            for k in 0..n {
                s = s.add(a(j, r, k).mul(l[k][c]));
            }
            jl[r][c] = s;
        }
    }
    let mut kk = [[Dd::ZERO; 6]; 6];
    for r in 0..n {
        for c in 0..n {
            let mut s = Dd::ZERO;
            for k in 0..n {
                s = s.add(l[k][r].mul(jl[k][c]));
            }
            kk[r][c] = s;
        }
    }
    // Cholesky of I + K with pivots 1 + e.
    let mut cf = [[Dd::ZERO; 6]; 6];
    let mut gain = 0.0;
    for c in 0..n {
        let mut e = kk[c][c];
        for k in 0..c {
            e = e.sub(cf[c][k].mul(cf[c][k]));
        }
        gain += 0.5 * e.ln_1p();
        cf[c][c] = Dd::from(1.0).add(e).sqrt();
        for r in (c + 1)..n {
            let mut s = kk[r][c];
            for k in 0..c {
                s = s.sub(cf[r][k].mul(cf[c][k]));
            }
            cf[r][c] = s.div(cf[c][c]);
        }
    }
    gain
}
