//! Outward orientation of triangle windings.
//!
//! 1. **Consistent winding.** Two triangles that share an edge used by exactly these two
//!    (a manifold edge) must traverse it in opposite directions. A breadth-first walk over
//!    manifold edges flips triangles until this holds within each connected component.
//!    Edges used by one triangle are boundary edges, by three or more non-manifold edges;
//!    the walk does not cross either. A component where the walk meets a contradiction
//!    (a Möbius strip) keeps the first choice and counts the edge as inconsistent.
//! 2. **Outward.** Per component, the signed volume
//!    $V = \tfrac16 \sum (a - o) \cdot ((b - o) \times (c - o))$ about the component's area
//!    centroid $o$ is positive when the normals $(b - a) \times (c - a)$ point outward of a
//!    closed surface; a component with $V < 0$ is flipped whole. For a closed component
//!    the choice of $o$ does not matter. For an open one (a cup without a lid, a sheet) the
//!    same rule makes the normals point away from $o$ on average (solid-angle weighted);
//!    when $|V|$ is below [`FLAT_VOLUME_RELATIVE`] times the cube of the component's
//!    bounding-box diagonal (a flat sheet), the orientation the majority of its triangles
//!    had in the source is kept.
//!
//! Limitation: nested shells (a hollow ball modelled as two closed surfaces) are each
//! made outward-facing on their own, so an inner shell's normals point into the cavity's
//! centre rather than into the material.

use nalgebra::{Point3, Vector3};

/// Below this $|V| / d^3$ ($d$ the component's bounding-box diagonal) a component is
/// treated as flat and keeps its source's majority winding.
pub const FLAT_VOLUME_RELATIVE: f64 = 1e-9;

/// What outward orientation (on every load) found and did; the rule is in
/// `docs/derivations/occlusion.md`, section 6.
///
/// ```
/// let loaded = mesh::TriangleMesh::try_from_arrays(
///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     // A tetrahedron with every face wound inward.
///     &[[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
///     mesh::Unit::Metre,
///     "tetrahedron",
/// )?;
/// let orientation = loaded.report.orientation;
/// assert_eq!((orientation.components, orientation.closed_components), (1, 1));
/// assert_eq!(orientation.flipped_triangles, 4);
/// # Ok::<(), mesh::MeshError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OrientationReport {
    /// Connected components (through manifold edges).
    pub components: usize,
    /// Components whose every edge is shared by exactly two triangles.
    pub closed_components: usize,
    /// Triangles whose winding was reversed relative to the source.
    pub flipped_triangles: usize,
    /// Edges used by one triangle.
    pub boundary_edges: usize,
    /// Edges used by three or more triangles.
    pub non_manifold_edges: usize,
    /// Manifold edges whose two triangles could not be made consistent (non-orientable).
    pub inconsistent_edges: usize,
}

/// Reorders the windings of `triangles` (indices into `vertices`, in range) so that
/// normals $(b - a) \times (c - a)$ point outward by the rule of this module's docs.
pub(crate) fn orient_outward(
    vertices: &[Point3<f64>],
    triangles: &mut [[u32; 3]],
) -> OrientationReport {
    let n = triangles.len();
    let mut report = OrientationReport::default();
    // (low vertex, high vertex, triangle, traversed low → high)
    let mut edges: Vec<(u32, u32, u32, bool)> = Vec::with_capacity(3 * n);
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b), t as u32, a < b));
        }
    }
    edges.sort_unstable();
    // Adjacency in CSR form: (neighbour, same direction).
    let mut degree = vec![0u32; n + 1];
    let mut open = vec![false; n];
    let mut links: Vec<(u32, u32, bool)> = Vec::new();
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && (edges[j].0, edges[j].1) == (edges[i].0, edges[i].1) {
            j += 1;
        }
        match j - i {
            1 => {
                report.boundary_edges += 1;
                open[edges[i].2 as usize] = true;
            }
            2 => {
                let (ea, eb) = (edges[i], edges[i + 1]);
                links.push((ea.2, eb.2, ea.3 == eb.3));
                degree[ea.2 as usize] += 1;
                degree[eb.2 as usize] += 1;
            }
            _ => {
                report.non_manifold_edges += 1;
                for e in &edges[i..j] {
                    open[e.2 as usize] = true;
                }
            }
        }
        i = j;
    }
    let mut offsets = vec![0usize; n + 1];
    for t in 0..n {
        offsets[t + 1] = offsets[t] + degree[t] as usize;
    }
    let mut fill = offsets.clone();
    let mut adjacency = vec![(0u32, false); offsets[n]];
    for &(a, b, same) in &links {
        adjacency[fill[a as usize]] = (b, same);
        fill[a as usize] += 1;
        adjacency[fill[b as usize]] = (a, same);
        fill[b as usize] += 1;
    }

    const UNSEEN: u32 = u32::MAX;
    let mut component = vec![UNSEEN; n];
    let mut flip = vec![false; n];
    let mut queue: Vec<u32> = Vec::new();
    let mut members: Vec<u32> = Vec::new();
    for seed in 0..n {
        if component[seed] != UNSEEN {
            continue;
        }
        let id = report.components as u32;
        report.components += 1;
        component[seed] = id;
        queue.clear();
        members.clear();
        queue.push(seed as u32);
        let mut head = 0;
        while head < queue.len() {
            let t = queue[head] as usize;
            head += 1;
            members.push(t as u32);
            for &(u, same) in &adjacency[offsets[t]..offsets[t + 1]] {
                let want = flip[t] ^ same;
                let u = u as usize;
                if component[u] == UNSEEN {
                    component[u] = id;
                    flip[u] = want;
                    queue.push(u as u32);
                } else if flip[u] != want && t < u {
                    report.inconsistent_edges += 1;
                }
            }
        }
        let closed = members.iter().all(|&t| !open[t as usize]);
        if closed {
            report.closed_components += 1;
        }
        let volume = signed_volume(vertices, triangles, &members, &flip);
        let diagonal = bounding_diagonal(vertices, triangles, &members);
        let reverse = if volume.abs() > FLAT_VOLUME_RELATIVE * diagonal.powi(3) {
            volume < 0.0
        } else {
            let flipped = members.iter().filter(|&&t| flip[t as usize]).count();
            2 * flipped > members.len()
        };
        if reverse {
            for &t in &members {
                flip[t as usize] = !flip[t as usize];
            }
        }
    }
    for (tri, &f) in triangles.iter_mut().zip(&flip) {
        if f {
            tri.swap(1, 2);
            report.flipped_triangles += 1;
        }
    }
    report
}

fn corners(vertices: &[Point3<f64>], tri: [u32; 3], flip: bool) -> [Vector3<f64>; 3] {
    let [a, b, c] = tri.map(|i| vertices[i as usize].coords);
    if flip { [a, c, b] } else { [a, b, c] }
}

/// Signed volume of the members (with their flips) about their area centroid.
fn signed_volume(
    vertices: &[Point3<f64>],
    triangles: &[[u32; 3]],
    members: &[u32],
    flip: &[bool],
) -> f64 {
    let mut area_sum = 0.0;
    let mut centroid = Vector3::zeros();
    for &t in members {
        let [a, b, c] = corners(vertices, triangles[t as usize], false);
        let area = (b - a).cross(&(c - a)).norm();
        area_sum += area;
        centroid += area * (a + b + c) / 3.0;
    }
    if area_sum > 0.0 {
        centroid /= area_sum;
    }
    members
        .iter()
        .map(|&t| {
            let [a, b, c] = corners(vertices, triangles[t as usize], flip[t as usize]);
            (a - centroid).dot(&(b - centroid).cross(&(c - centroid))) / 6.0
        })
        .sum()
}

fn bounding_diagonal(vertices: &[Point3<f64>], triangles: &[[u32; 3]], members: &[u32]) -> f64 {
    let mut min = Vector3::repeat(f64::INFINITY);
    let mut max = Vector3::repeat(f64::NEG_INFINITY);
    for &t in members {
        for i in triangles[t as usize] {
            let p = vertices[i as usize].coords;
            min = min.inf(&p);
            max = max.sup(&p);
        }
    }
    (max - min).norm()
}
