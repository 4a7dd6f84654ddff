//! The open segment from a surface point to a camera centre, precomputed once per query
//! for the watertight ray–triangle test of Woop, Benthin and Wald (JCGT 2013) and the
//! slab test against boxes. Derivation and tolerance rule: `docs/derivations/occlusion.md`.

use nalgebra::Point3;

/// A segment `from + t (to - from)`, blocked by hits with `t_min < t < 1`, where
/// `t_min · |to - from|` is the self-hit tolerance: a point does not hide itself.
#[derive(Debug, Clone, Copy)]
pub(crate) struct OpenSegment {
    origin: [f64; 3],
    inv_dir: [f64; 3],
    /// Per axis, 1 when the direction is negative: the index of the box bound the
    /// segment meets first along that axis is `sign`, the last `1 - sign`.
    sign: [usize; 3],
    /// Axis permutation: `kz` is the direction's largest component, `kx, ky` follow it
    /// cyclically, swapped when that component is negative (keeps the winding's sign).
    kx: usize,
    ky: usize,
    kz: usize,
    /// Shear constants `d[kx]/d[kz]`, `d[ky]/d[kz]`, `1/d[kz]`.
    sx: f64,
    sy: f64,
    sz: f64,
    t_min: f64,
}

impl OpenSegment {
    /// The segment from `from` to `to` ignoring hits within `tolerance_m` of `from`;
    /// `None` when the segment is no longer than that (nothing can lie between).
    #[inline]
    pub(crate) fn new(from: &Point3<f64>, to: &Point3<f64>, tolerance_m: f64) -> Option<Self> {
        let d = to - from;
        let length = d.norm();
        // Also rejects NaN endpoints (a NaN length is not finite).
        if !length.is_finite() || length <= tolerance_m {
            return None;
        }
        let abs = d.abs();
        let kz = if abs.x >= abs.y && abs.x >= abs.z {
            0
        } else if abs.y >= abs.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Some(OpenSegment {
            origin: [from.x, from.y, from.z],
            inv_dir: [1.0 / d.x, 1.0 / d.y, 1.0 / d.z],
            sign: [d.x, d.y, d.z].map(|x| usize::from(x.is_sign_negative())),
            kx,
            ky,
            kz,
            sx: d[kx] / d[kz],
            sy: d[ky] / d[kz],
            sz: 1.0 / d[kz],
            t_min: tolerance_m / length,
        })
    }

    /// Whether the open segment crosses the closed triangle `(a, b, c)` (either winding)
    /// at `t_min < t < 1`. Watertight: a segment through an edge or vertex shared by two
    /// triangles hits at least one of them; one in the triangle's plane hits neither.
    #[inline]
    pub(crate) fn hits_triangle(&self, tri: &[[f64; 3]; 3]) -> bool {
        let o = self.origin;
        let rel = |p: &[f64; 3]| [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        let (a, b, c) = (rel(&tri[0]), rel(&tri[1]), rel(&tri[2]));
        let (kx, ky, kz) = (self.kx, self.ky, self.kz);
        let ax = a[kx] - self.sx * a[kz];
        let ay = a[ky] - self.sy * a[kz];
        let bx = b[kx] - self.sx * b[kz];
        let by = b[ky] - self.sy * b[kz];
        let cx = c[kx] - self.sx * c[kz];
        let cy = c[ky] - self.sy * c[kz];
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return false;
        }
        let det = u + v + w;
        if det == 0.0 {
            return false;
        }
        let t_scaled = self.sz * (u * a[kz] + v * b[kz] + w * c[kz]);
        if det > 0.0 {
            t_scaled > self.t_min * det && t_scaled < det
        } else {
            t_scaled < self.t_min * det && t_scaled > det
        }
    }

    /// Whether the segment runs toward larger coordinates along `axis`.
    #[inline]
    pub(crate) fn direction_positive(&self, axis: usize) -> bool {
        self.sign[axis] == 0
    }

    /// Whether the segment `0 ≤ t ≤ 1` meets the box `[bounds[0], bounds[1]]` (slab
    /// test). Conservative for boxes padded by more than the rounding of `t` (see the
    /// BVH's padding). An axis-parallel direction has an infinite inverse; a slab bound
    /// exactly at the origin then gives `0 · ∞ = NaN`, which `f64::min`/`max` drop: that
    /// can reject only a box whose padded face the segment lies in, and the padding keeps
    /// every triangle off that face.
    #[inline]
    pub(crate) fn hits_box(&self, bounds: &[[f64; 3]; 2]) -> bool {
        let [lo, hi] = bounds;
        let mut near = 0.0f64;
        let mut far = 1.0f64;
        for (i, (&o, &inv)) in self.origin.iter().zip(&self.inv_dir).enumerate() {
            let t0 = (lo[i] - o) * inv;
            let t1 = (hi[i] - o) * inv;
            near = near.max(t0.min(t1));
            far = far.min(t0.max(t1));
        }
        near <= far
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRI: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    fn seg(a: [f64; 3], b: [f64; 3]) -> OpenSegment {
        OpenSegment::new(&Point3::from(a), &Point3::from(b), 1e-9).unwrap()
    }

    #[test]
    fn crossing_either_way_and_missing() {
        assert!(seg([0.2, 0.2, -1.0], [0.2, 0.2, 1.0]).hits_triangle(&TRI));
        assert!(seg([0.2, 0.2, 1.0], [0.2, 0.2, -1.0]).hits_triangle(&TRI));
        assert!(!seg([0.8, 0.8, -1.0], [0.8, 0.8, 1.0]).hits_triangle(&TRI));
        // Ends before the plane.
        assert!(!seg([0.2, 0.2, -1.0], [0.2, 0.2, -0.5]).hits_triangle(&TRI));
        // In the plane: no hit.
        assert!(!seg([-1.0, 0.2, 0.0], [2.0, 0.2, 0.0]).hits_triangle(&TRI));
    }

    #[test]
    fn the_point_does_not_hide_itself_but_the_far_end_is_open() {
        // Starts on the triangle: within the tolerance, ignored.
        assert!(!seg([0.2, 0.2, 0.0], [0.2, 0.2, 1.0]).hits_triangle(&TRI));
        // Ends exactly on the triangle: the open segment does not include its end.
        assert!(!seg([0.2, 0.2, 1.0], [0.2, 0.2, 0.0]).hits_triangle(&TRI));
    }

    #[test]
    fn shared_edge_is_watertight() {
        let other = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
        let s = seg([0.5, 0.5, -1.0], [0.5, 0.5, 1.0]);
        assert!(s.hits_triangle(&TRI) || s.hits_triangle(&other));
    }

    #[test]
    fn boxes() {
        let s = seg([-1.0, 0.5, 0.5], [2.0, 0.5, 0.5]);
        assert!(s.hits_box(&[[0.0; 3], [1.0; 3]]));
        assert!(!s.hits_box(&[[0.0, 0.6, 0.0], [1.0, 1.0, 1.0]]));
        // Axis-parallel segment: infinite inverse components.
        let s = seg([0.5, 0.5, -1.0], [0.5, 0.5, -0.1]);
        assert!(!s.hits_box(&[[0.0; 3], [1.0; 3]]));
        assert!(s.hits_box(&[[0.0, 0.0, -0.5], [1.0, 1.0, 1.0]]));
        // Backwards through the box.
        let s = seg([0.5, 0.2, 2.0], [0.5, 0.2, 0.5]);
        assert!(s.hits_box(&[[0.0; 3], [1.0; 3]]));
        assert!(!s.hits_box(&[[0.0, 0.3, 0.0], [1.0, 1.0, 1.0]]));
        // Lying in a face of the box (0 · ∞ = NaN on that axis): rejected, which the
        // BVH's padding makes harmless (no triangle lies on a padded face).
        let s = seg([0.5, 0.0, 2.0], [0.5, 0.0, 0.5]);
        assert!(!s.hits_box(&[[0.0; 3], [1.0; 3]]));
    }
}
