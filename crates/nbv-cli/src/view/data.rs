//! The data the page draws, in the world frame, serialised into the page as one JSON
//! document (`PageData`). The page's script (`assets/view/view.js`) only draws it.
//!
//! Candidate columns are flat arrays of `f32` (positions in metres, quaternions
//! `[w, x, y, z]` Hamilton, scalar first, as in code elsewhere): 10⁵ candidates are a few
//! megabytes, and `f32` is finer than anything drawn or printed in a hover.

use nalgebra::Vector2;
use nbv_scene::scene::Scene;
use pose_belief::Se3;
use serde::Serialize;

use super::geometry::{AxisCone, GLYPH_SIGMAS, rotation_cones, translation_ellipsoid_axes};
use super::inputs::{Highlight, Scores};

/// Version of the page data document (`PageData::version`).
pub(crate) const PAGE_DATA_VERSION: u32 = 1;

/// Frusta drawn at most by default (`--max-frusta`): beyond a few thousand the lines are
/// a blur and a software-rendered page turns slow.
pub(crate) const DEFAULT_MAX_FRUSTA: u32 = 2000;

/// Of the frusta drawn when subsampling, this fraction goes to the best scores (the rest
/// is an even stride over the other candidates, so the colours stay representative).
const BEST_FRUSTA_FRACTION: f64 = 0.1;

/// Object points drawn at most; more are subsampled by a stride (and the page says so).
const MAX_POINTS_DRAWN: usize = 200_000;

/// Frustum depth as a fraction of the median distance from a candidate to the object.
const FRUSTUM_DEPTH_FRACTION: f64 = 0.1;

/// The smallest object radius used for sizing glyphs, metres (a one-point object).
const MIN_OBJECT_RADIUS_M: f64 = 1e-3;

/// The page's data.
#[derive(Debug, Serialize)]
pub(crate) struct PageData {
    /// [`PAGE_DATA_VERSION`].
    pub(crate) version: u32,
    /// The scene's file name, for the title.
    pub(crate) scene: String,
    /// The trade-off of the scores, nats per unit cost.
    pub(crate) lambda: f64,
    /// Where the scores come from.
    pub(crate) score_source: String,
    /// Entropy of the prior, nats.
    pub(crate) prior_entropy: f64,
    /// The camera's image and field of view.
    pub(crate) camera: CameraData,
    /// Depth at which frusta are drawn, metres.
    pub(crate) frustum_depth: f64,
    /// The object at the belief mean.
    pub(crate) object: ObjectData,
    /// The belief's glyphs.
    pub(crate) belief: BeliefData,
    /// Occluders, as triangle soups in the world frame. The scene format has none yet;
    /// when it gains them (the mesh crate's `OcclusionScene` holds mesh occluders and
    /// planes), fill this and the page draws them as translucent grey surfaces.
    pub(crate) occluders: Vec<TrianglesData>,
    /// `T_world_camera` now, if the scene has one.
    pub(crate) current_view: Option<PoseData>,
    /// Every candidate, in scene order.
    pub(crate) candidates: CandidateData,
    /// Smallest and largest score over the candidates that have one (`None`: none has).
    pub(crate) score_range: Option<[f64; 2]>,
    /// Candidate indices drawn as frusta.
    pub(crate) drawn: Vec<usize>,
    /// Set when not every candidate is drawn as a frustum: what is drawn.
    pub(crate) drawn_note: Option<String>,
    /// Sets and paths to highlight.
    pub(crate) highlights: Vec<Highlight>,
}

/// The image size and the normalized image corners, for the frusta.
#[derive(Debug, Serialize)]
pub(crate) struct CameraData {
    /// Image width, pixels.
    pub(crate) width: u32,
    /// Image height, pixels.
    pub(crate) height: u32,
    /// Normalized coordinates `(x/z, y/z)` of the image's outer corners (-½,-½), (w-½,-½),
    /// (w-½,h-½), (-½,h-½) (integer pixels are centres: the convention on
    /// `camera::PinholeIntrinsics`), OpenCV axes (x right, y down); pinhole only,
    /// distortion is not drawn.
    pub(crate) corners: [[f64; 2]; 4],
}

/// The object at the belief mean.
#[derive(Debug, Serialize)]
pub(crate) struct ObjectData {
    /// Model points in the world frame, flat `[x, y, z, …]`, metres.
    pub(crate) points: Vec<f32>,
    /// Points in the scene (more than drawn when subsampled).
    pub(crate) point_count: usize,
    /// A triangle mesh of the object, world frame. Scenes hold points only so far; when
    /// they hold a mesh, fill this and the page draws it instead of the points' hull.
    pub(crate) mesh: Option<TrianglesData>,
    /// The object origin `t̄`, world frame.
    pub(crate) origin: [f64; 3],
    /// Distance of the farthest model point from the origin, metres.
    pub(crate) radius: f64,
}

/// Triangles: `positions` flat `[x, y, z, …]` (metres, world frame), `indices` three
/// per triangle.
#[derive(Debug, Serialize)]
pub(crate) struct TrianglesData {
    /// A label for the legend and the hover.
    pub(crate) label: String,
    /// Vertex positions.
    pub(crate) positions: Vec<f32>,
    /// Vertex indices, three per triangle.
    pub(crate) indices: Vec<u32>,
}

/// The belief's glyphs.
#[derive(Debug, Serialize)]
pub(crate) struct BeliefData {
    /// The glyphs' Mahalanobis radius (3).
    pub(crate) sigmas: f64,
    /// Semi-axes of the translation ellipsoid, world frame, metres, longest first.
    pub(crate) ellipsoid_axes: [[f64; 3]; 3],
    /// Per object axis x, y, z: where it points, within 3σ.
    pub(crate) cones: [AxisCone; 3],
    /// Standard deviation per tangent axis [ρx, ρy, ρz, φx, φy, φz], metres then radians.
    pub(crate) std: [f64; 6],
}

/// A camera pose: centre and `[w, x, y, z]` rotation of `T_world_camera`.
#[derive(Debug, Serialize)]
pub(crate) struct PoseData {
    /// The optical centre, world frame, metres.
    pub(crate) position: [f64; 3],
    /// The rotation, Hamilton `[w, x, y, z]`.
    pub(crate) quaternion: [f64; 4],
}

/// Every candidate, columns in scene order.
#[derive(Debug, Serialize)]
pub(crate) struct CandidateData {
    /// Candidate count.
    pub(crate) count: usize,
    /// Ids.
    pub(crate) ids: Vec<String>,
    /// Optical centres, flat `[x, y, z, …]`, metres.
    pub(crate) position: Vec<f32>,
    /// Rotations of `T_world_camera`, flat `[w, x, y, z, …]`.
    pub(crate) quaternion: Vec<f32>,
    /// Rank from 1 (`None`: not in the ranking).
    pub(crate) rank: Vec<Option<usize>>,
    /// Gain, nats.
    pub(crate) gain: Vec<Option<f32>>,
    /// Cost from the current view.
    pub(crate) cost: Vec<Option<f32>>,
    /// Score, gain − lambda · cost, nats.
    pub(crate) score: Vec<Option<f32>>,
    /// Object points seen at the belief mean.
    pub(crate) seen: Vec<Option<usize>>,
}

fn pose_data(t_world_camera: &Se3) -> PoseData {
    let (q, p) = t_world_camera.to_quaternion_translation();
    PoseData {
        position: [p.x, p.y, p.z],
        quaternion: [q.w, q.i, q.j, q.k],
    }
}

/// Which candidates to draw as frusta, at most `max` of them plus every highlighted one,
/// and the note that says so when not all are drawn. Deterministic: the highlighted
/// views, the best `BEST_FRUSTA_FRACTION · max` by rank, then every s-th of the rest in
/// scene order.
pub(crate) fn drawn_frusta(
    scores: &Scores,
    highlights: &[Highlight],
    max: usize,
) -> (Vec<usize>, Option<String>) {
    let n = scores.rows.len();
    if n <= max {
        return ((0..n).collect(), None);
    }
    let mut drawn = vec![false; n];
    for h in highlights {
        for s in &h.steps {
            if let Some(d) = drawn.get_mut(s.index) {
                *d = true;
            }
        }
    }
    let best = ((max as f64) * BEST_FRUSTA_FRACTION).round() as usize;
    for (d, row) in drawn.iter_mut().zip(&scores.rows) {
        if row.is_some_and(|r| r.rank <= best) {
            *d = true;
        }
    }
    let taken = drawn.iter().filter(|d| **d).count();
    let rest = n - taken;
    let budget = max.saturating_sub(taken).max(1);
    let stride = rest.div_ceil(budget).max(1);
    let mut k = 0usize;
    for d in &mut drawn {
        if !*d {
            if k.is_multiple_of(stride) {
                *d = true;
            }
            k += 1;
        }
    }
    let indices: Vec<usize> = (0..n).filter(|&i| drawn[i]).collect();
    let note = format!(
        "{} of {n} candidates drawn as frusta (the highlighted views, the {best} best scores, \
         and every {stride}th of the rest); every candidate is drawn as a dot and is in the \
         hover data and the table.",
        indices.len()
    );
    (indices, Some(note))
}

/// Everything the page needs, from the scene, its scores and the highlights.
pub(crate) fn page_data(
    scene_name: &str,
    scene: &Scene,
    scores: &Scores,
    highlights: Vec<Highlight>,
    max_frusta: usize,
) -> PageData {
    let belief = &scene.object.belief;
    let t_world_object = belief.mean();
    let origin = t_world_object.translation();
    let stride = scene
        .object
        .points_object
        .len()
        .div_ceil(MAX_POINTS_DRAWN)
        .max(1);
    let mut points = Vec::with_capacity(3 * scene.object.points_object.len().min(MAX_POINTS_DRAWN));
    for p in scene.object.points_object.iter().step_by(stride) {
        let p_world = t_world_object.transform_point(p);
        points.extend([p_world.x as f32, p_world.y as f32, p_world.z as f32]);
    }
    let radius = scene
        .object
        .points_object
        .iter()
        .map(|p| p.coords.norm())
        .fold(0.0_f64, f64::max)
        .max(MIN_OBJECT_RADIUS_M);

    let k = scene.camera.model.intrinsics();
    // The image's outer edges, half a pixel beyond the edge pixels' centres.
    let (lo, w, h) = (
        -0.5,
        f64::from(k.width()) - 0.5,
        f64::from(k.height()) - 0.5,
    );
    let corner = |u: f64, v: f64| {
        let xy = k.normalized_from_pixel(&Vector2::new(u, v));
        [xy.x, xy.y]
    };

    let n = scene.candidates.len();
    let mut candidates = CandidateData {
        count: n,
        ids: Vec::with_capacity(n),
        position: Vec::with_capacity(3 * n),
        quaternion: Vec::with_capacity(4 * n),
        rank: Vec::with_capacity(n),
        gain: Vec::with_capacity(n),
        cost: Vec::with_capacity(n),
        score: Vec::with_capacity(n),
        seen: Vec::with_capacity(n),
    };
    let mut distances = Vec::with_capacity(n);
    for (c, row) in scene.candidates.iter().zip(&scores.rows) {
        let pose = pose_data(&c.t_world_camera);
        candidates.ids.push(c.id.clone());
        candidates.position.extend(pose.position.map(|x| x as f32));
        candidates
            .quaternion
            .extend(pose.quaternion.map(|x| x as f32));
        candidates.rank.push(row.map(|r| r.rank));
        candidates.gain.push(row.map(|r| r.gain as f32));
        candidates.cost.push(row.map(|r| r.cost as f32));
        candidates.score.push(row.map(|r| r.score as f32));
        candidates.seen.push(row.map(|r| r.seen));
        distances.push((c.t_world_camera.translation() - origin).norm());
    }
    distances.sort_by(f64::total_cmp);
    let median_distance = distances.get(n / 2).copied().unwrap_or(0.0);
    let frustum_depth = if median_distance > 0.0 {
        FRUSTUM_DEPTH_FRACTION * median_distance
    } else {
        radius
    };
    let score_range = scores
        .rows
        .iter()
        .flatten()
        .map(|r| r.score)
        .fold(None, |range: Option<[f64; 2]>, s| {
            Some(range.map_or([s, s], |[lo, hi]| [lo.min(s), hi.max(s)]))
        });
    let (drawn, drawn_note) = drawn_frusta(scores, &highlights, max_frusta);
    let std = belief.std_per_axis();

    PageData {
        version: PAGE_DATA_VERSION,
        scene: scene_name.to_owned(),
        lambda: scores.lambda,
        score_source: scores.source.clone(),
        prior_entropy: scores.prior_entropy,
        camera: CameraData {
            width: k.width(),
            height: k.height(),
            corners: [corner(lo, lo), corner(w, lo), corner(w, h), corner(lo, h)],
        },
        frustum_depth,
        object: ObjectData {
            points,
            point_count: scene.object.points_object.len(),
            mesh: None,
            origin: [origin.x, origin.y, origin.z],
            radius,
        },
        belief: BeliefData {
            sigmas: GLYPH_SIGMAS,
            ellipsoid_axes: translation_ellipsoid_axes(belief),
            cones: rotation_cones(belief),
            std: [std[0], std[1], std[2], std[3], std[4], std[5]],
        },
        occluders: Vec::new(),
        current_view: scene.current_view.as_ref().map(pose_data),
        candidates,
        score_range,
        drawn,
        drawn_note,
        highlights,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::view::inputs::{HighlightStep, ScoreRow};

    fn scores(n: usize) -> Scores {
        Scores {
            lambda: 1.0,
            prior_entropy: -10.0,
            source: "test".to_owned(),
            // Rank i + 1 for candidate i: the first candidates are the best.
            rows: (0..n)
                .map(|i| {
                    Some(ScoreRow {
                        rank: i + 1,
                        gain: 1.0,
                        cost: 0.0,
                        score: -(i as f64),
                        seen: 10,
                    })
                })
                .collect(),
        }
    }

    #[test]
    fn every_frustum_is_drawn_up_to_the_limit() {
        let (drawn, note) = drawn_frusta(&scores(50), &[], 50);
        assert_eq!(drawn, (0..50).collect::<Vec<_>>());
        assert_eq!(note, None);
    }

    #[test]
    fn a_large_set_is_subsampled_keeping_the_best_and_the_highlighted() {
        let highlight = Highlight {
            kind: "selection",
            title: "t".to_owned(),
            steps: vec![HighlightStep {
                index: 99_999,
                note: String::new(),
            }],
            path: None,
        };
        let (drawn, note) = drawn_frusta(&scores(100_000), &[highlight], 2000);
        // 1 highlighted + the 200 best + an even stride over the other 99 799.
        assert!(drawn.len() <= 2000 + 1, "{}", drawn.len());
        assert!(drawn.len() >= 1900, "{}", drawn.len());
        assert!((0..200).all(|i| drawn.contains(&i)));
        assert!(drawn.contains(&99_999));
        let note = note.unwrap();
        assert!(note.starts_with(&format!("{} of 100000 candidates drawn", drawn.len())));
        assert!(note.contains("the 200 best scores"), "{note}");
        // The stride sample is even: no gap between drawn indices past the best is wider
        // than the stride.
        let stride = 99_799_usize.div_ceil(2000 - 201);
        assert!(drawn.windows(2).all(|w| w[1] - w[0] <= stride + 1));
    }
}
