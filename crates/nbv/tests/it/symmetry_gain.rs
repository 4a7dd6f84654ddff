//! The symmetry-aware gain (issue #13 item 2) against the brute-force numpy reference
//! `scripts/reference/symmetry_gain.py`, whose output is `tests/fixtures/symmetry/gains.json`
//! (regenerate with `python3 scripts/reference/symmetry_gain.py`). The reference
//! differentiates the projection by central finite differences (step 1e-6), takes P as an
//! SVD basis of the annihilator of the symmetry directions (not the Rust code's named basis)
//! and computes I_v = (P J⁻¹ Pᵀ)⁻¹ by plain inversion, so agreement is limited by the finite
//! differences: values are compared to [`FD_RELATIVE_TOLERANCE`].
//!
//! Also: invariance under Σ → Σ + 10³·s sᵀ (1e-9 relative), and no symmetry = the ordinary gain
//! bit for bit.

use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
use nalgebra::{Matrix6, Point3, Vector3};
use nbv::problem::{Candidate, ViewProblem};
use nbv::rank::RankOptions;
use nbv::symmetry::{ContinuousSymmetry, ObjectSymmetries};
use pose_belief::{PoseGaussian, Quaternion, Se3, Vector6};
use serde_json::Value;

/// Finite differences (step 1e-6) against analytic Jacobians: about 1e-9 relative per entry,
/// 1e-7 leaves room for its growth through the Schur complement and the log-determinant (as in
/// `rank_golden.rs`).
const FD_RELATIVE_TOLERANCE: f64 = 1e-7;

/// The tolerance for the gain under a huge prior variance along the symmetry.
const PRIOR_ALONG_S_REL_TOL: f64 = 1e-9;

fn fixture() -> Value {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/symmetry/gains.json");
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(f(&v[0]), f(&v[1]), f(&v[2]))
}

fn pose(translation: &Value, q: &Value) -> Se3 {
    Se3::try_from_quaternion_translation(
        &Quaternion::new(f(&q[0]), f(&q[1]), f(&q[2]), f(&q[3])),
        &v3(translation),
    )
    .unwrap()
}

struct Case {
    name: String,
    problem: ViewProblem,
    symmetries: ObjectSymmetries,
    expected: Value,
}

fn cases() -> Vec<Case> {
    let doc = fixture();
    doc["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|scene| {
            let input = &scene["input"];
            let k = &input["intrinsics"];
            let intrinsics = PinholeIntrinsics::try_new(
                f(&k["fx"]),
                f(&k["fy"]),
                f(&k["cx"]),
                f(&k["cy"]),
                k["width"].as_u64().unwrap() as u32,
                k["height"].as_u64().unwrap() as u32,
            )
            .unwrap();
            let camera = Camera::pinhole(intrinsics, f(&input["near"])).unwrap();
            let points: Vec<Point3<f64>> = input["points"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| Point3::from(v3(p)))
                .collect();
            let cov = &input["covariance"];
            let covariance = Matrix6::from_fn(|r, c| f(&cov[r][c]));
            let belief = PoseGaussian::try_new(
                pose(&input["pose"]["translation"], &input["pose"]["quaternion"]),
                covariance,
            )
            .unwrap();
            let candidates = input["candidates"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| {
                    Candidate::new(
                        c["id"].as_str().unwrap(),
                        pose(&c["translation"], &c["quaternion"]),
                    )
                })
                .collect();
            let continuous = input["symmetries"]
                .as_array()
                .unwrap()
                .iter()
                .map(|s| ContinuousSymmetry::try_new(v3(&s["axis"]), v3(&s["offset"])).unwrap())
                .collect();
            let symmetries = ObjectSymmetries::try_new(continuous, vec![]).unwrap();
            let problem = ViewProblem::try_new(
                candidates,
                camera,
                PixelNoise::try_new(f(&input["pixel_sigma"])).unwrap(),
                belief,
                ObjectPoints::try_new(&points, None).unwrap(),
            )
            .unwrap();
            Case {
                name: input["name"].as_str().unwrap().to_owned(),
                problem,
                symmetries,
                expected: scene["expected"].clone(),
            }
        })
        .collect()
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * want.abs(),
        "{what}: got {got}, reference {want} (relative {:e})",
        (got - want).abs() / want.abs()
    );
}

#[test]
fn gains_match_the_numpy_reference() {
    for case in cases() {
        let plain = case.problem.rank(&RankOptions::default()).unwrap();
        let symmetric = case
            .problem
            .clone()
            .with_symmetries(&case.symmetries)
            .unwrap();
        let ranking = symmetric.rank(&RankOptions::default()).unwrap();
        for view in case.expected["views"].as_array().unwrap() {
            let id = view["id"].as_str().unwrap();
            let find =
                |r: &nbv::rank::Ranking| r.views.iter().find(|v| v.id == id).cloned().unwrap();
            let (p, s) = (find(&plain), find(&ranking));
            assert_eq!(
                s.seen as u64,
                view["seen"].as_u64().unwrap(),
                "{} {id}",
                case.name
            );
            let what = format!("{} {id}", case.name);
            close(
                p.gain_nats,
                f(&view["ordinary_gain"]),
                FD_RELATIVE_TOLERANCE,
                &format!("{what} ordinary"),
            );
            close(
                s.gain_nats,
                f(&view["gain"]),
                FD_RELATIVE_TOLERANCE,
                &format!("{what} symmetric"),
            );
            // The spurious nats of the ordinary gain: at least 4 here in every scene.
            assert!(p.gain_nats > s.gain_nats + 4.0, "{what}");
        }
        // The set of all four views: efficient informations add in y.
        let info = symmetric.information_problem(Default::default()).unwrap();
        close(
            info.set_gain_nats(&[0, 1, 2, 3]).unwrap(),
            f(&case.expected["set_gain_all"]),
            FD_RELATIVE_TOLERANCE,
            &format!("{} set of 4", case.name),
        );
        // Posterior std of the symmetry point after the first view (quotient rows 0..3).
        let first = ranking.views.iter().find(|v| v.id == "v0").unwrap();
        for (k, want) in case.expected["first_view_point_std"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            close(
                first.posterior_std[k],
                f(want),
                1e-6,
                &format!("{} std {k}", case.name),
            );
        }
        let q = symmetric.scorer().symmetry_quotient().unwrap();
        for k in q.dim()..6 {
            assert_eq!(first.posterior_std[k], 0.0);
        }
    }
}

#[test]
fn the_gain_ignores_the_prior_variance_along_the_symmetry() {
    for case in cases() {
        let symmetric = case
            .problem
            .clone()
            .with_symmetries(&case.symmetries)
            .unwrap();
        let base = symmetric.rank(&RankOptions::default()).unwrap();
        let mut sigma = *symmetric.belief().covariance();
        for axis in case.symmetries.continuous() {
            let s: Vector6<f64> = axis.tangent();
            sigma += s * s.transpose() * 1e3;
        }
        let wide = PoseGaussian::try_new(*symmetric.belief().mean(), sigma).unwrap();
        let widened = symmetric.clone().with_belief(wide).unwrap();
        let again = widened.rank(&RankOptions::default()).unwrap();
        let plain_wide = case.problem.clone().with_belief(wide).unwrap();
        let plain_again = plain_wide.rank(&RankOptions::default()).unwrap();
        for (a, b) in base.views.iter().zip(&again.views) {
            assert_eq!(a.id, b.id);
            close(
                b.gain_nats,
                a.gain_nats,
                PRIOR_ALONG_S_REL_TOL,
                &format!("{} {}", case.name, a.id),
            );
        }
        // So does the prior entropy the ranking reports: the quotient's, which the gains
        // reduce (`nbv simulate` logs the same).
        close(
            again.prior_entropy_nats,
            base.prior_entropy_nats,
            PRIOR_ALONG_S_REL_TOL,
            &format!("{} prior entropy", case.name),
        );
        // The ordinary gain and entropy, in contrast, grow by nats.
        let plain = case.problem.rank(&RankOptions::default()).unwrap();
        assert!(
            plain_again.prior_entropy_nats > plain.prior_entropy_nats + 1.0,
            "{}",
            case.name
        );
        assert!(
            plain_again.views[0].gain_nats > plain.views[0].gain_nats + 1.0,
            "{}",
            case.name
        );
    }
}

#[test]
fn no_continuous_symmetry_is_the_ordinary_gain_bit_for_bit() {
    let flip = Se3::exp(&Vector6::new(0.0, 0.0, 0.0, std::f64::consts::PI, 0.0, 0.0));
    for case in cases() {
        let plain = case.problem.rank(&RankOptions::default()).unwrap();
        for symmetries in [
            ObjectSymmetries::none(),
            ObjectSymmetries::try_new(vec![], vec![flip]).unwrap(),
        ] {
            let same = case.problem.clone().with_symmetries(&symmetries).unwrap();
            let ranking = same.rank(&RankOptions::default()).unwrap();
            for (a, b) in plain.views.iter().zip(&ranking.views) {
                assert_eq!(a.id, b.id);
                assert_eq!(a.gain_nats.to_bits(), b.gain_nats.to_bits());
                assert_eq!(a.posterior_std, b.posterior_std);
            }
            let set = |p: &ViewProblem| {
                p.information_problem(Default::default())
                    .unwrap()
                    .set_gain_nats(&[0, 1, 2, 3])
                    .unwrap()
            };
            assert_eq!(set(&case.problem).to_bits(), set(&same).to_bits());
        }
    }
}

#[test]
fn greedy_selection_runs_in_the_quotient() {
    for case in cases() {
        let symmetric = case
            .problem
            .clone()
            .with_symmetries(&case.symmetries)
            .unwrap();
        let selection = symmetric
            .select(&nbv::select::SelectOptions::new(2))
            .unwrap();
        let info = symmetric.information_problem(Default::default()).unwrap();
        let picks: Vec<usize> = selection.picks.iter().map(|p| p.index).collect();
        close(
            selection.total_gain_nats,
            info.set_gain_nats(&picks).unwrap(),
            1e-10,
            &case.name,
        );
        assert!(selection.gain_upper_bound_nats >= selection.total_gain_nats);
        let q = symmetric.scorer().symmetry_quotient().unwrap();
        assert!(selection.posterior_std[q.dim()..].iter().all(|s| *s == 0.0));
    }
}
