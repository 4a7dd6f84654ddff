//! From a pose estimate to "which camera pose next?", with no file in between.
//!
//! A pose estimator (PnP, FoundationPose, MegaPose, …) reports where the object is,
//! `T_camera_object` in the camera that took the image, with a covariance over the
//! right-perturbation tangent ξ = [ρ; φ] (translation first). This example turns that into
//! a belief over `T_world_object`, builds candidate camera poses on a sphere around the
//! estimate, ranks them by gain − λ·cost, and prints the best few with their poses.
//!
//! ```text
//! cargo run -p nbv-examples --example rank_from_pose_estimate
//! ```

use std::process::ExitCode;

use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
use nalgebra::{Matrix6, Point3, Vector3, Vector6};
use nbv::prelude::*;
use nbv::viewpoints::ViewSphere;
use pose_belief::{PoseGaussian, Se3, So3};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rank_from_pose_estimate: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    // The camera that saw the object, 0.5 m above the table looking straight down
    // (optical z = world −z), and its intrinsics.
    let t_world_camera_now = Se3::from_parts(
        So3::exp(&Vector3::new(std::f64::consts::PI, 0.0, 0.0)),
        Vector3::new(0.0, 0.0, 0.5),
    );
    let camera = Camera::pinhole(
        PinholeIntrinsics::try_new(615.0, 615.0, 320.0, 240.0, 640, 480)?,
        0.05,
    )?;

    // The estimator's answer: the object 0.5 m in front of the camera, with 5 mm and
    // 3° (1σ) uncertainty per axis, and depth the worst (15 mm), as single views give.
    let t_camera_object = Se3::from_translation(Vector3::new(0.0, 0.0, 0.5));
    let std = Vector6::new(0.005, 0.005, 0.015, 0.05, 0.05, 0.05);
    let covariance = Matrix6::from_diagonal(&std.component_mul(&std));
    // The tangent is the object's own (right perturbation), so composing with the camera
    // pose on the left leaves the covariance unchanged.
    let belief = PoseGaussian::try_new(t_world_camera_now.compose(&t_camera_object), covariance)?;

    // Model points: the 8 corners of a 6 × 4 × 3 cm box, in the object frame.
    let mut corners = Vec::new();
    for x in [-0.03, 0.03] {
        for y in [-0.02, 0.02] {
            for z in [-0.015, 0.015] {
                corners.push(Point3::new(x, y, z));
            }
        }
    }
    let points = ObjectPoints::try_new(&corners, None)?;

    // Candidates: 40 look-at views on a 0.4 m sphere around the estimate, up = world +z.
    let target = Point3::from(*belief.mean().translation());
    let poses = ViewSphere::new(target, Vector3::z(), vec![0.4], 40).generate()?;
    let candidates: Vec<Candidate> = poses
        .into_iter()
        .enumerate()
        .map(|(i, t_world_camera)| Candidate::new(format!("v{i:02}"), t_world_camera))
        .collect();

    // Rank by gain − λ·cost, cost = metres travelled from the current camera pose.
    let scorer = ViewScorer::try_new(candidates, camera, PixelNoise::try_new(1.0)?, points)?
        .with_cost_model(WeightedMotionCost::new(1.0, 0.0)?);
    let problem = ViewProblem::from_scorer(scorer, belief)?
        .with_current_view(Some(t_world_camera_now))?
        .with_lambda(2.0)?;
    let ranking = problem.rank(&RankOptions::default())?;

    println!("prior entropy {:.3} nats", ranking.prior_entropy_nats);
    println!(
        "{:<4} {:>9} {:>8} {:>9}  T_world_camera translation (m)",
        "id", "gain/nats", "cost/m", "score"
    );
    for view in ranking.views.iter().take(5) {
        let t = problem.candidates()[view.index]
            .t_world_camera
            .translation();
        println!(
            "{:<4} {:>9.3} {:>8.3} {:>9.3}  [{:+.3}, {:+.3}, {:+.3}]",
            view.id, view.gain_nats, view.cost, view.score, t.x, t.y, t.z
        );
    }
    let best = ranking.views.first().ok_or("no candidate was ranked")?;
    if best.seen == 0 {
        return Err("the best view sees no model point".into());
    }
    Ok(())
}
