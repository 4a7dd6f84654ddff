//! Shared test helpers: tolerant comparison of nalgebra values (nalgebra 0.35
//! implements the traits of approx 0.5, not the workspace's approx 0.7),
//! the curated edge-case tangents, and Monte Carlo covariance estimation.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::f64::consts::PI;

use pose_belief::{Matrix6, Vector3, Vector6};

/// Asserts `|a − b| ≤ tol · max(1, max |b|)` entrywise, with a message.
pub(crate) fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: length mismatch");
    let scale = b.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * scale,
            "{what}: entry {i}: {x} vs {y} (diff {:e}, allowed {:e})\n a = {a:?}\n b = {b:?}",
            (x - y).abs(),
            tol * scale
        );
    }
}

/// Rotation angles that exercise every branch: identity, tiny, both sides of
/// the SO(3) series threshold (1e-4) and of the Q-block threshold (0.1),
/// a former threshold (1e-2) where the closed form lost 4 digits,
/// moderate, near π and at π.
pub(crate) const EDGE_ANGLES_RAD: [f64; 14] = [
    0.0,
    1e-8,
    0.99e-4,
    1e-4,
    1.01e-4,
    0.99e-2,
    1.01e-2,
    0.099,
    0.101,
    0.5,
    2.0,
    3.0,
    PI - 1e-6,
    PI,
];

/// Unit axes plus a generic direction.
pub(crate) fn edge_axes() -> Vec<Vector3<f64>> {
    vec![
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        Vector3::new(1.0, -2.0, 3.0).normalize(),
    ]
}

/// The curated edge-case tangents `[ρ; φ]` (with and without translation).
pub(crate) fn edge_tangents() -> Vec<Vector6<f64>> {
    let mut out = Vec::new();
    for rho in [Vector3::zeros(), Vector3::new(1.0, -0.5, 0.25)] {
        for axis in edge_axes() {
            for angle in EDGE_ANGLES_RAD {
                let phi = axis * angle;
                out.push(Vector6::new(rho.x, rho.y, rho.z, phi.x, phi.y, phi.z));
            }
        }
    }
    out
}

/// Sample covariance (about the known zero mean) of tangent samples.
pub(crate) fn sample_covariance(samples: &[Vector6<f64>]) -> Matrix6<f64> {
    let mut c = Matrix6::zeros();
    for s in samples {
        c += s * s.transpose();
    }
    c / samples.len() as f64
}

/// Checks a Monte Carlo covariance against a prediction entry by entry:
/// each entry within `k` standard errors, `sqrt((Σii Σjj + Σij²)/n)`, plus
/// a relative allowance `bias` (times `sqrt(Σii Σjj)`) for the neglected
/// second-order terms.
pub(crate) fn assert_covariance_matches(
    estimate: &Matrix6<f64>,
    predicted: &Matrix6<f64>,
    n: usize,
    k: f64,
    bias: f64,
    what: &str,
) {
    for i in 0..6 {
        for j in 0..6 {
            let sii = predicted[(i, i)];
            let sjj = predicted[(j, j)];
            let sij = predicted[(i, j)];
            let se = ((sii * sjj + sij * sij) / n as f64).sqrt();
            let allowed = k * se + bias * (sii * sjj).sqrt();
            let diff = (estimate[(i, j)] - sij).abs();
            assert!(
                diff <= allowed,
                "{what}: entry ({i}, {j}): estimate {} vs predicted {sij} (diff {diff:e}, allowed {allowed:e})",
                estimate[(i, j)]
            );
        }
    }
}
