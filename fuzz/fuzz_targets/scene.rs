//! The scene parser and checker: `Scene::from_json_str`, then on success
//! `to_problem()`, a serial ranking, and a write/read round trip.
//!
//! Properties: no panic or hang; a rejected document's error starts with the
//! field path (`camera.near: …`) or, for the document itself, names a file
//! position; an accepted scene's ranking has one finite gain, cost, score and
//! posterior standard deviation per candidate; the written scene reads back.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nbv::parallel::Parallelism;
use nbv::rank::RankOptions;
use nbv_fuzz::{assert_finite, known, scene_error_names_a_place, text};
use nbv_scene::scene::Scene;

fuzz_target!(|data: &[u8]| {
    let Some(json) = text(data) else { return };
    let scene = match Scene::from_json_str(json) {
        Ok(scene) => scene,
        Err(e) => {
            let msg = e.to_string();
            assert!(
                scene_error_names_a_place(&msg),
                "error names no field or position: {msg}"
            );
            return;
        }
    };

    if let Some(normals) = &scene.object.normals_object
        && let Some(n) = normals.iter().find(|n| (n.norm() - 1.0).abs() > 1e-9)
    {
        // Known finding (issue 17, item 7): a normal of norm 1e308 overflows while
        // it is normalised and is stored as zero (then misreported as norm 0).
        return known("normal of norm 1e308", format!("stored normal {n:?}"));
    }
    // What the parser accepted, it must write, and read back the same way.
    let written = scene
        .to_json_string()
        .unwrap_or_else(|e| panic!("accepted scene does not write: {e}"));
    let again = Scene::from_json_str(&written)
        .unwrap_or_else(|e| panic!("written scene does not read back: {e}\n{written}"));
    assert_eq!(again.candidates.len(), scene.candidates.len());
    assert_eq!(
        again.object.points_object.len(),
        scene.object.points_object.len()
    );

    let problem = match scene.to_problem() {
        Ok(p) => p,
        Err(e) => {
            // Known finding (issue 17, item 7): `nbv check` is weaker than rank, and
            // these errors name the wrong field (cost model inf → current_view,
            // information non-finite → pixel_sigma, normal of norm 1e308).
            return known("check weaker than rank: to_problem", e);
        }
    };
    let ranking = match problem.rank(&RankOptions::new(Parallelism::Serial)) {
        Ok(r) => r,
        Err(e) => return known("check weaker than rank: rank", e),
    };
    assert_eq!(ranking.views.len(), scene.candidates.len());
    assert!(
        ranking.prior_entropy_nats.is_finite(),
        "prior entropy {}",
        ranking.prior_entropy_nats
    );
    assert_finite("prior_std", &ranking.prior_std);
    for v in &ranking.views {
        assert!(v.gain_nats.is_finite(), "{}: gain {}", v.id, v.gain_nats);
        assert!(
            v.gain_nats >= 0.0,
            "{}: negative gain {}",
            v.id,
            v.gain_nats
        );
        assert!(v.cost.is_finite(), "{}: cost {}", v.id, v.cost);
        assert_finite(&format!("{}: posterior_std", v.id), &v.posterior_std);
        if !v.score.is_finite() {
            // Known finding (issue 17, item 7): gain − λ·cost overflows for a huge
            // lambda and is printed as null.
            return known(
                "non-finite score with huge lambda",
                format!("{}: score {} (lambda {})", v.id, v.score, scene.lambda),
            );
        }
    }
});
