//! Sets along a path: cheapest insertion against brute force over every visiting order
//! (k ≤ 6), on the scorer's own cost model (`ViewProblem::leg_cost`, i.e.
//! `ViewScorer::cost` from the previous view's pose), and greedy selection along the path.

#![allow(clippy::unwrap_used)] // Test helpers: a failure should abort the test.

use camera::{Camera, ObjectPoints, PinholeIntrinsics};
use nalgebra::{Matrix6, Point3, Vector6};
use nbv::NbvError;
use nbv::cost::WeightedMotionCost;
use nbv::parallel::Parallelism;
use nbv::problem::{Candidate, ViewProblem};
use nbv::select::path::{cheapest_insertion_order, path_cost};
use nbv::select::{InformationProblem, InformationTerm, SelectOptions};
use pose_belief::{PoseGaussian, Se3, So3, Vector3};
use proptest::prelude::*;

/// Rounding slack between path costs summed in different orders.
const ROUNDING_SLACK: f64 = 1e-12;

/// A problem whose candidates are `poses` (with `fixed` costs), the camera at `current`,
/// costing `w_t` per metre and `w_r` per radian. Only the costs matter here: one point
/// and a small belief make the problem valid.
fn problem(poses: &[Se3], fixed: &[f64], current: Option<Se3>, w_t: f64, w_r: f64) -> ViewProblem {
    let camera = Camera::pinhole(
        PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480).unwrap(),
        0.1,
    )
    .unwrap();
    let belief = PoseGaussian::try_new(
        Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)),
        Matrix6::identity() * 1e-4,
    )
    .unwrap();
    let points = ObjectPoints::try_new(&[Point3::origin()], None).unwrap();
    let candidates = poses
        .iter()
        .zip(fixed)
        .enumerate()
        .map(|(i, (t, &c))| Candidate::new(format!("v{i}"), *t).with_fixed_cost(c))
        .collect();
    ViewProblem::try_new(
        candidates,
        camera,
        camera::PixelNoise::try_new(1.0).unwrap(),
        belief,
        points,
    )
    .unwrap()
    .with_current_view(current)
    .unwrap()
    .with_cost_model(WeightedMotionCost::new(w_t, w_r).unwrap())
}

fn at(x: f64, y: f64, z: f64) -> Se3 {
    Se3::from_translation(Vector3::new(x, y, z))
}

/// Every permutation of `items` (Heap's algorithm).
fn permutations(items: &[usize]) -> Vec<Vec<usize>> {
    fn heap(k: usize, a: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if k <= 1 {
            out.push(a.clone());
            return;
        }
        for i in 0..k {
            heap(k - 1, a, out);
            let j = if k.is_multiple_of(2) { i } else { 0 };
            a.swap(j, k - 1);
        }
    }
    let mut out = Vec::new();
    heap(items.len(), &mut items.to_vec(), &mut out);
    out
}

/// The cheapest visiting order of `views` by brute force, and its cost.
fn brute_force(
    views: &[usize],
    leg: impl Fn(Option<usize>, usize) -> Result<f64, NbvError> + Copy,
) -> (Vec<usize>, f64) {
    permutations(views)
        .into_iter()
        .map(|order| {
            let cost = path_cost(&order, leg).unwrap();
            (order, cost)
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

#[test]
fn permutations_are_all_there() {
    assert_eq!(permutations(&[0, 1, 2, 3]).len(), 24);
    let mut all = permutations(&[0, 1, 2]);
    all.sort();
    all.dedup();
    assert_eq!(all.len(), 6);
}

#[test]
fn hand_worked_square_is_visited_optimally() {
    // The camera at the origin, views at (1,0), (1,1), (0,1), 1 per metre. By hand:
    // first (1,0) (1 m; a tie with (0,1) goes to the earlier view); then (1,1) after it
    // (1 m, against √2 for (0,1) anywhere); then (0,1) at the end (1 m, against √2 in
    // either gap). The path costs 3 m, the optimum ((0,1),(1,1),(1,0) also costs 3).
    let p = problem(
        &[at(1.0, 0.0, 0.0), at(1.0, 1.0, 0.0), at(0.0, 1.0, 0.0)],
        &[0.0; 3],
        Some(at(0.0, 0.0, 0.0)),
        1.0,
        0.0,
    );
    let leg = |from, to| p.leg_cost(from, to);
    let path = cheapest_insertion_order(&[0, 1, 2], leg).unwrap();
    assert_eq!(path.order, [0, 1, 2]);
    assert_eq!(path.leg_costs, [1.0, 1.0, 1.0]);
    let (_, best) = brute_force(&[0, 1, 2], leg);
    assert_eq!(path.total_cost(), best);
    assert_eq!(best, 3.0);
}

#[test]
fn views_along_a_ray_are_visited_outwards() {
    // Views at x = 3, 1, 2, 5 from the camera at x = 0: out along the ray, 5 m.
    let xs = [3.0, 1.0, 2.0, 5.0];
    let poses: Vec<Se3> = xs.iter().map(|&x| at(x, 0.0, 0.0)).collect();
    let p = problem(&poses, &[0.0; 4], Some(at(0.0, 0.0, 0.0)), 1.0, 0.0);
    let leg = |from, to| p.leg_cost(from, to);
    let path = cheapest_insertion_order(&[0, 1, 2, 3], leg).unwrap();
    assert_eq!(path.order, [1, 2, 0, 3]);
    assert_eq!(path.total_cost(), 5.0);
    assert_eq!(brute_force(&[0, 1, 2, 3], leg).1, 5.0);
}

#[test]
fn a_hand_worked_case_where_cheapest_insertion_is_not_optimal() {
    // The camera at x = 0, views at x = 1, −1, 3 (indices 0, 1, 2), 1 per metre. By hand,
    // with the tie rules (an earlier view, then a later position): x = 1 first (1 m, tied
    // with x = −1); then x = −1 at the end (2 m; before x = 1 also 1 + 2 − 1 = 2), tied
    // with x = 3 at the end (2 m) and taken as the earlier view; then x = 3 costs 4 m in
    // every place. 1 + 2 + 4 = 7 m, while −1, 1, 3 costs 1 + 2 + 2 = 5 m.
    let poses = [at(1.0, 0.0, 0.0), at(-1.0, 0.0, 0.0), at(3.0, 0.0, 0.0)];
    let p = problem(&poses, &[0.0; 3], Some(at(0.0, 0.0, 0.0)), 1.0, 0.0);
    let leg = |from, to| p.leg_cost(from, to);
    let path = cheapest_insertion_order(&[0, 1, 2], leg).unwrap();
    assert_eq!(path.order, [0, 1, 2]);
    assert_eq!(path.leg_costs, [1.0, 2.0, 4.0]);
    let (best_order, best) = brute_force(&[0, 1, 2], leg);
    assert_eq!(best_order, [1, 0, 2]);
    assert_eq!(best, 5.0);
}

/// Three equally informative views on independent axes, at x = 1, 2, 3 (listed in
/// another order), so that the gains tie and only the path decides.
fn line_information(p: &ViewProblem) -> InformationProblem {
    let terms = (0..3)
        .map(|i| {
            let mut j = Matrix6::zeros();
            j[(i, i)] = 3.0;
            InformationTerm {
                id: p.candidates()[i].id.clone(),
                information: j,
                cost: p.cost(i).unwrap(),
            }
        })
        .collect();
    InformationProblem::new(Matrix6::identity(), terms, 0.5).unwrap()
}

#[test]
fn selection_along_a_path_charges_the_legs_and_reports_the_order() {
    let poses = [at(3.0, 0.0, 0.0), at(1.0, 0.0, 0.0), at(2.0, 0.0, 0.0)];
    let p = problem(&poses, &[0.0; 3], Some(at(0.0, 0.0, 0.0)), 1.0, 0.0)
        .with_lambda(0.5)
        .unwrap();
    let info = line_information(&p);
    let leg = |from, to| p.leg_cost(from, to);
    let s = info
        .select_along_path(&SelectOptions::new(3), &leg)
        .unwrap();
    assert!(s.path);
    // Picks by gain − λ·insertion: x = 1 (1 m), x = 2 (1 m after it), x = 3 (1 m).
    assert_eq!(s.ids(), ["v1", "v2", "v0"]);
    let order: Vec<&str> = s.visits.iter().map(|v| v.id.as_str()).collect();
    assert_eq!(order, ["v1", "v2", "v0"]);
    assert_eq!(s.total_cost, 3.0);
    let gain = 3.0 * 0.5 * 4f64.ln();
    approx::assert_relative_eq!(s.total_gain_nats, gain, max_relative = 1e-12);
    approx::assert_relative_eq!(s.total_score, gain - 0.5 * 3.0, max_relative = 1e-12);
    // Charged from the current view instead, the same set costs 1 + 2 + 3 m.
    let plain = info.select(&SelectOptions::new(3)).unwrap();
    assert_eq!(plain.total_cost, 6.0);
    assert!(!plain.path);
    // Through the problem, the visits carry their poses.
    let s = p.select(&SelectOptions::new(3).with_path(true)).unwrap();
    assert_eq!(s.visits[0].t_world_camera, Some(poses[1]));
    assert_eq!(s.visits[2].t_world_camera, Some(poses[0]));
    // Distorted greedy has no path.
    let distorted = SelectOptions::new(3)
        .with_path(true)
        .with_algorithm(nbv::select::SelectionAlgorithm::DistortedGreedy);
    assert!(matches!(
        p.select(&distorted),
        Err(NbvError::PathNeedsGreedy)
    ));
}

fn pose_strategy() -> impl Strategy<Value = Se3> {
    (
        proptest::array::uniform3(-2.0f64..2.0),
        proptest::array::uniform3(-3.0f64..3.0),
    )
        .prop_map(|(t, r)| Se3::from_parts(So3::exp(&Vector3::from(r)), Vector3::from(t)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Cheapest insertion visits every view once, reports its legs truthfully, and never
    /// beats brute force over all orders (k ≤ 6); for one and two views it is optimal.
    #[test]
    fn cheapest_insertion_is_never_below_brute_force(
        poses in proptest::collection::vec(pose_strategy(), 1..=6),
        fixed in proptest::collection::vec(0.0f64..0.5, 6),
        current in proptest::option::of(pose_strategy()),
        w_t in 0.0f64..2.0,
        w_r in 0.0f64..1.0,
    ) {
        let k = poses.len();
        let p = problem(&poses, &fixed[..k], current, w_t, w_r);
        let leg = |from, to| p.leg_cost(from, to);
        let views: Vec<usize> = (0..k).collect();
        let path = cheapest_insertion_order(&views, leg).unwrap();
        let mut visited = path.order.clone();
        visited.sort_unstable();
        prop_assert_eq!(&visited, &views);
        let recomputed = path_cost(&path.order, leg).unwrap();
        prop_assert!((path.total_cost() - recomputed).abs() <= ROUNDING_SLACK * (1.0 + recomputed));
        let (_, best) = brute_force(&views, leg);
        prop_assert!(path.total_cost() >= best - ROUNDING_SLACK * (1.0 + best));
        if k <= 2 {
            prop_assert!((path.total_cost() - best).abs() <= ROUNDING_SLACK * (1.0 + best));
        }
    }

    /// Greedy selection along the path: the visits are the picks, their costs add up to the
    /// total (as do the picks' insertion costs), the path is never below brute force over
    /// the orders of the chosen set, and one thread equals two to the bit.
    #[test]
    fn selection_along_a_path_is_consistent(
        poses in proptest::collection::vec(pose_strategy(), 2..=8),
        seeds in proptest::collection::vec(proptest::array::uniform6(-2.0f64..2.0), 8),
        k in 1usize..=6,
        lambda in 0.0f64..3.0,
        current in proptest::option::of(pose_strategy()),
    ) {
        let n = poses.len();
        let p = problem(&poses, &vec![0.1; n], current, 1.0, 0.3).with_lambda(lambda).unwrap();
        let terms = (0..n)
            .map(|i| {
                let h = Vector6::from(seeds[i]);
                InformationTerm {
                    id: p.candidates()[i].id.clone(),
                    information: h * h.transpose() + Matrix6::identity() * 0.1,
                    cost: p.cost(i).unwrap(),
                }
            })
            .collect();
        let info = InformationProblem::new(Matrix6::identity() * 0.5, terms, lambda).unwrap();
        let leg = |from, to| p.leg_cost(from, to);
        let options = SelectOptions::new(k).with_parallelism(Parallelism::Serial);
        let s = info.select_along_path(&options, &leg).unwrap();
        prop_assert_eq!(s.picks.len(), k.min(n));
        let mut picked: Vec<usize> = s.picks.iter().map(|v| v.index).collect();
        let mut visited: Vec<usize> = s.visits.iter().map(|v| v.index).collect();
        let order = visited.clone();
        picked.sort_unstable();
        visited.sort_unstable();
        prop_assert_eq!(&picked, &visited);
        let legs: f64 = s.visits.iter().map(|v| v.cost).sum();
        prop_assert!((legs - s.total_cost).abs() <= ROUNDING_SLACK * (1.0 + legs));
        let recomputed = path_cost(&order, leg).unwrap();
        prop_assert!((recomputed - s.total_cost).abs() <= 1e-10 * (1.0 + recomputed));
        let inserted: f64 = s.picks.iter().map(|v| v.cost).sum();
        prop_assert!((inserted - s.total_cost).abs() <= 1e-10 * (1.0 + inserted.abs()));
        let (_, best) = brute_force(&picked, leg);
        prop_assert!(s.total_cost >= best - ROUNDING_SLACK * (1.0 + best));
        let two = info
            .select_along_path(&SelectOptions::new(k).with_threads(Some(2)), &leg)
            .unwrap();
        prop_assert_eq!(&two, &s);
        // With lambda 0 the path does not change the picks: plain greedy's.
        let free = InformationProblem::new(
            Matrix6::identity() * 0.5,
            (0..n).map(|i| InformationTerm {
                id: info.ids()[i].clone(),
                information: {
                    let h = Vector6::from(seeds[i]);
                    h * h.transpose() + Matrix6::identity() * 0.1
                },
                cost: info.costs()[i],
            }).collect(),
            0.0,
        ).unwrap();
        let along = free.select_along_path(&SelectOptions::new(k), &leg).unwrap();
        let greedy = free
            .select(&SelectOptions::new(k).with_algorithm(nbv::select::SelectionAlgorithm::Greedy))
            .unwrap();
        prop_assert_eq!(along.ids(), greedy.ids());
    }
}
