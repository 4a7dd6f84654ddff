//! Model points on a mesh's surface: area-weighted random samples and deterministic
//! even samples (farthest-point selection from a dense area-weighted sample). Derivation:
//! `docs/derivations/occlusion.md`.

use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;

use crate::TriangleMesh;

/// [`TriangleMesh::sample_even`] picks its points from an area-weighted sample this many
/// times larger: enough that the farthest-point picks land within a small fraction of the
/// final spacing of where an ideal even set would put them.
pub const EVEN_OVERSAMPLING: usize = 16;

/// An interpolated vertex normal shorter than this (the corners' normals cancel) is not
/// trusted; the face normal is used instead.
pub const MIN_INTERPOLATED_NORMAL: f64 = 1e-9;

/// A point on a mesh's surface with its outward unit normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// The point in the mesh's frame (the object frame for an object model), metres.
    pub p_object: Point3<f64>,
    /// Outward unit normal: the barycentric-interpolated vertex normal when the mesh has
    /// vertex normals (sign made to agree with the face), else the face normal.
    pub normal: Vector3<f64>,
    /// The triangle the point lies on.
    pub triangle: u32,
}

/// `2^53`: a `u64`'s top 53 bits over this is uniform on `[0, 1)`, exactly.
const UNIFORM_DENOMINATOR: f64 = 9_007_199_254_740_992.0;

fn uniform(rng: &mut StdRng) -> f64 {
    use rand::Rng;
    (rng.next_u64() >> 11) as f64 / UNIFORM_DENOMINATOR
}

impl TriangleMesh {
    /// `count` points drawn uniformly over the surface area, with a seed: a triangle with
    /// probability proportional to its area, then a uniform point in it through the
    /// $\sqrt{u}$ map, $p = (1 - \sqrt{u_1})\,a + \sqrt{u_1}(1 - u_2)\,b + \sqrt{u_1} u_2\,c$.
    /// Each draw takes three `next_u64` words of `StdRng::seed_from_u64(seed)`, so a seed
    /// repeats exactly.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use mesh::{TriangleMesh, Unit};
    /// // A unit square in z = 0, wound so that its normal is +z.
    /// let square = TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ///     &[[0, 1, 2], [0, 2, 3]],
    ///     Unit::Metre,
    ///     "square",
    /// )?.mesh;
    /// let points = square.sample_area_weighted(4000, 7);
    /// let mean_x = points.iter().map(|p| p.p_object.x).sum::<f64>() / 4000.0;
    /// assert_relative_eq!(mean_x, 0.5, epsilon = 0.02); // 0.29/√4000 = 0.005 per σ
    /// assert!(points.iter().all(|p| p.normal == nalgebra::Vector3::z()));
    /// assert_eq!(points, square.sample_area_weighted(4000, 7));
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn sample_area_weighted(&self, count: usize, seed: u64) -> Vec<SurfacePoint> {
        let mut cumulative = Vec::with_capacity(self.triangles().len());
        let mut total = 0.0;
        for i in 0..self.triangles().len() {
            if let Some([a, b, c]) = self.triangle_corners(i) {
                total += 0.5 * (b - a).cross(&(c - a)).norm();
            }
            cumulative.push(total);
        }
        let mut rng = StdRng::seed_from_u64(seed);
        let last = self.triangles().len().saturating_sub(1);
        (0..count)
            .map(|_| {
                let target = uniform(&mut rng) * total;
                let t = cumulative.partition_point(|&c| c <= target).min(last);
                let s = uniform(&mut rng).sqrt();
                let u2 = uniform(&mut rng);
                self.point_on(t, [1.0 - s, s * (1.0 - u2), s * u2])
            })
            .collect()
    }

    /// `count` points spread evenly and deterministically: farthest-point selection
    /// (Euclidean) from an area-weighted sample of `count` × [`EVEN_OVERSAMPLING`]
    /// points drawn with `seed`. The first point is the dense sample's first; each next
    /// one is the dense point farthest from those chosen (lowest index on ties). The
    /// result hardly depends on the seed (the gap between neighbours is nearly uniform),
    /// which is the point: a ranking should not hinge on sample luck. Cost
    /// $O(\text{count}^2 \cdot \text{EVEN\_OVERSAMPLING})$.
    ///
    /// ```
    /// use mesh::{TriangleMesh, Unit};
    /// let square = TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ///     &[[0, 1, 2], [0, 2, 3]],
    ///     Unit::Metre,
    ///     "square",
    /// )?.mesh;
    /// let even = square.sample_even(100, 3);
    /// // Nearest-neighbour gaps are all close to the 1/√100 = 0.1 m grid spacing.
    /// let gap = |i: usize| even.iter().enumerate().filter(|&(j, _)| j != i)
    ///     .map(|(_, q)| (q.p_object - even[i].p_object).norm()).fold(f64::INFINITY, f64::min);
    /// assert!((0..100).all(|i| gap(i) > 0.05 && gap(i) < 0.16));
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn sample_even(&self, count: usize, seed: u64) -> Vec<SurfacePoint> {
        if count == 0 {
            return Vec::new();
        }
        let dense = self.sample_area_weighted(count.saturating_mul(EVEN_OVERSAMPLING), seed);
        let mut nearest_sq = vec![f64::INFINITY; dense.len()];
        let mut chosen = Vec::with_capacity(count);
        let mut next = 0;
        for _ in 0..count.min(dense.len()) {
            let picked = dense[next];
            chosen.push(picked);
            let mut best = (f64::NEG_INFINITY, 0);
            for (i, (point, d)) in dense.iter().zip(nearest_sq.iter_mut()).enumerate() {
                *d = d.min((point.p_object - picked.p_object).norm_squared());
                if *d > best.0 {
                    best = (*d, i);
                }
            }
            next = best.1;
        }
        chosen
    }

    /// The surface point of triangle `t` at barycentric weights `w` (for a, b, c).
    fn point_on(&self, t: usize, w: [f64; 3]) -> SurfacePoint {
        let tri = self.triangles()[t];
        let [a, b, c] = tri.map(|i| self.vertices()[i as usize].coords);
        let p = Point3::from(w[0] * a + w[1] * b + w[2] * c);
        let face = (b - a).cross(&(c - a)).normalize();
        let normal = self
            .vertex_normals()
            .map(|ns| {
                let [na, nb, nc] = tri.map(|i| ns[i as usize]);
                w[0] * na + w[1] * nb + w[2] * nc
            })
            .filter(|n| n.norm() > MIN_INTERPOLATED_NORMAL)
            .map(|n| {
                let n = n.normalize();
                if n.dot(&face) < 0.0 { -n } else { n }
            })
            .unwrap_or(face);
        SurfacePoint {
            p_object: p,
            normal,
            triangle: t as u32,
        }
    }
}
