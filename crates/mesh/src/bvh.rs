//! A bounding-volume hierarchy over a mesh's triangles for any-hit segment queries:
//! binned surface-area-heuristic splits, boxes padded by the self-hit tolerance (so that
//! culling never rejects a box holding a hit, whatever the slab test's rounding), a depth
//! bound (so that traversal uses a fixed stack, without allocation, on any input).

use nalgebra::Point3;

use crate::TriangleMesh;
use crate::segment::OpenSegment;

/// The self-hit tolerance as a fraction of the mesh's bounding-box diagonal: a segment
/// is not blocked by surface within $\varepsilon = 10^{-6}\,d$ of its point end. It sits
/// far above f64 rounding of coordinates ($10^{-16}$ relative) and far below any feature
/// of a real part (1 µm on a 1 m part). The boxes are padded by the same $\varepsilon$.
pub const SELF_HIT_RELATIVE_TOLERANCE: f64 = 1e-6;

/// At most this many triangles in a leaf when the SAH says splitting does not pay.
const MAX_LEAF_TRIANGLES: usize = 4;
/// Above this many a leaf is split even when the SAH prefers a leaf.
const FORCED_SPLIT_TRIANGLES: usize = 16;
/// Bins per axis for the SAH.
const SAH_BINS: usize = 16;
/// The tree is never deeper than this; a node at this depth is a leaf whatever its size
/// (only many triangles with the same centroid can get here), so the traversal stack
/// has a fixed size.
const MAX_DEPTH: usize = 48;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    /// The padded box: `[min, max]`.
    bounds: [[f64; 3]; 2],
    /// Interior: index of the left child (the right is next); leaf: first triangle.
    first: u32,
    /// Triangles in a leaf; 0 for an interior node.
    count: u32,
    /// The split axis of an interior node (left child holds the smaller coordinates).
    axis: u32,
}

/// A BVH over the triangles of one mesh, in that mesh's frame.
///
/// ```
/// use mesh::{Bvh, TriangleMesh, Unit};
/// use nalgebra::Point3;
/// // A unit square in z = 0.
/// let square = TriangleMesh::try_from_arrays(
///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
///     &[[0, 1, 2], [0, 2, 3]],
///     Unit::Metre,
///     "square",
/// )?.mesh;
/// let bvh = Bvh::new(&square);
/// assert_eq!(bvh.tolerance_m(), 1e-6 * 2f64.sqrt());
/// assert!(bvh.segment_blocked(&Point3::new(0.5, 0.5, -1.0), &Point3::new(0.5, 0.5, 1.0)));
/// // A point on the square does not hide itself.
/// assert!(!bvh.segment_blocked(&Point3::new(0.5, 0.5, 0.0), &Point3::new(0.2, 0.9, 1.0)));
/// # Ok::<(), mesh::MeshError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Triangle corners in leaf order.
    triangles: Vec<[[f64; 3]; 3]>,
    tolerance_m: f64,
}

#[derive(Clone, Copy)]
struct Bounds {
    min: [f64; 3],
    max: [f64; 3],
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
    };

    fn grow(&mut self, other: &Bounds) {
        for i in 0..3 {
            self.min[i] = self.min[i].min(other.min[i]);
            self.max[i] = self.max[i].max(other.max[i]);
        }
    }

    fn grow_point(&mut self, p: &[f64; 3]) {
        for (i, &x) in p.iter().enumerate() {
            self.min[i] = self.min[i].min(x);
            self.max[i] = self.max[i].max(x);
        }
    }

    /// Half the surface area (the SAH only compares them); 0 for an empty box.
    fn half_area(&self) -> f64 {
        let e = [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ];
        if e.iter().any(|&x| x < 0.0) {
            return 0.0;
        }
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }
}

struct Builder<'a> {
    boxes: &'a [Bounds],
    centroids: &'a [[f64; 3]],
    order: Vec<u32>,
    nodes: Vec<Node>,
    pad: f64,
}

impl Builder<'_> {
    fn bounds(&self, start: usize, end: usize) -> Bounds {
        let mut b = Bounds::EMPTY;
        for &t in &self.order[start..end] {
            b.grow(&self.boxes[t as usize]);
        }
        b
    }

    /// Fills node `index` with triangles `order[start..end]`.
    fn build(&mut self, index: usize, start: usize, end: usize, depth: usize) {
        let b = self.bounds(start, end);
        let pad = self.pad;
        self.nodes[index].bounds = [b.min.map(|x| x - pad), b.max.map(|x| x + pad)];
        let count = end - start;
        let leaf = |nodes: &mut Vec<Node>| {
            nodes[index].first = start as u32;
            nodes[index].count = count as u32;
        };
        if count <= MAX_LEAF_TRIANGLES || depth >= MAX_DEPTH {
            return leaf(&mut self.nodes);
        }
        let Some((axis, split_at)) = self.split(start, end, &b) else {
            return leaf(&mut self.nodes);
        };
        let mid = start + split_at;
        let left = self.nodes.len();
        self.nodes.push(self.nodes[index]);
        self.nodes.push(self.nodes[index]);
        self.nodes[index].first = left as u32;
        self.nodes[index].count = 0;
        self.nodes[index].axis = axis as u32;
        self.build(left, start, mid, depth + 1);
        self.build(left + 1, mid, end, depth + 1);
    }

    /// Chooses a split and partitions `order[start..end]`; returns the axis and the size
    /// of the left part, or `None` for a leaf.
    fn split(&mut self, start: usize, end: usize, b: &Bounds) -> Option<(usize, usize)> {
        let count = end - start;
        let mut cb = Bounds::EMPTY;
        for &t in &self.order[start..end] {
            cb.grow_point(&self.centroids[t as usize]);
        }
        let bin_of = |c: f64, axis: usize| -> usize {
            let extent = cb.max[axis] - cb.min[axis];
            let k = ((c - cb.min[axis]) / extent * SAH_BINS as f64) as usize;
            k.min(SAH_BINS - 1)
        };
        // (cost, axis, first bin of the right part)
        let mut best: Option<(f64, usize, usize)> = None;
        for axis in 0..3 {
            if cb.max[axis] - cb.min[axis] <= 0.0 {
                continue;
            }
            let mut bins = [(0usize, Bounds::EMPTY); SAH_BINS];
            for &t in &self.order[start..end] {
                let k = bin_of(self.centroids[t as usize][axis], axis);
                bins[k].0 += 1;
                bins[k].1.grow(&self.boxes[t as usize]);
            }
            let mut right_cost = [0.0; SAH_BINS];
            let mut acc = Bounds::EMPTY;
            let mut n = 0;
            for k in (1..SAH_BINS).rev() {
                acc.grow(&bins[k].1);
                n += bins[k].0;
                right_cost[k] = acc.half_area() * n as f64;
            }
            let mut acc = Bounds::EMPTY;
            let mut n = 0;
            for k in 1..SAH_BINS {
                acc.grow(&bins[k - 1].1);
                n += bins[k - 1].0;
                if n == 0 || n == count {
                    continue;
                }
                let cost = acc.half_area() * n as f64 + right_cost[k];
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, axis, k));
                }
            }
        }
        let (cost, axis, k) = best?;
        // Traversal and intersection costs taken equal: split when the expected number
        // of triangle tests falls, or when the leaf would be too big.
        let leaf_cost = b.half_area() * count as f64;
        if cost >= leaf_cost && count <= FORCED_SPLIT_TRIANGLES {
            return None;
        }
        let centroids = self.centroids;
        let slice = &mut self.order[start..end];
        let mut left = 0;
        for i in 0..slice.len() {
            if bin_of(centroids[slice[i] as usize][axis], axis) < k {
                slice.swap(i, left);
                left += 1;
            }
        }
        (left > 0 && left < count).then_some((axis, left))
    }
}

impl Bvh {
    /// Builds the hierarchy over `mesh`'s triangles, with the self-hit tolerance
    /// [`SELF_HIT_RELATIVE_TOLERANCE`] × the mesh's bounding-box diagonal.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// assert_eq!(mesh::Bvh::new(&m).triangle_count(), 1);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn new(mesh: &TriangleMesh) -> Bvh {
        let corners: Vec<[[f64; 3]; 3]> = mesh
            .triangles()
            .iter()
            .map(|t| t.map(|i| point_array(&mesh.vertices()[i as usize])))
            .collect();
        let boxes: Vec<Bounds> = corners
            .iter()
            .map(|c| {
                let mut b = Bounds::EMPTY;
                c.iter().for_each(|p| b.grow_point(p));
                b
            })
            .collect();
        let centroids: Vec<[f64; 3]> = corners
            .iter()
            .map(|c| [0, 1, 2].map(|i| (c[0][i] + c[1][i] + c[2][i]) / 3.0))
            .collect();
        let tolerance_m = SELF_HIT_RELATIVE_TOLERANCE * mesh.bounding_box().diagonal();
        let root = Node {
            bounds: [[0.0; 3]; 2],
            first: 0,
            count: 0,
            axis: 0,
        };
        let mut builder = Builder {
            boxes: &boxes,
            centroids: &centroids,
            order: (0..corners.len() as u32).collect(),
            nodes: vec![root],
            pad: tolerance_m,
        };
        builder.build(0, 0, corners.len(), 0);
        let triangles = builder.order.iter().map(|&t| corners[t as usize]).collect();
        Bvh {
            nodes: builder.nodes,
            triangles,
            tolerance_m,
        }
    }

    /// The self-hit tolerance ε, metres.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// approx::assert_relative_eq!(mesh::Bvh::new(&m).tolerance_m(), 5e-6);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn tolerance_m(&self) -> f64 {
        self.tolerance_m
    }

    /// The number of triangles indexed.
    ///
    /// ```
    /// let m = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], mesh::Unit::Metre, "t",
    /// )?.mesh;
    /// assert_eq!(mesh::Bvh::new(&m).triangle_count(), 1);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Whether a triangle crosses the open segment from `from` (a surface point) to `to`
    /// (a camera centre), both in the mesh's frame, ignoring hits within
    /// [`Bvh::tolerance_m`] of `from`. A segment through an edge or vertex counts as
    /// crossing (watertight: no gap between neighbours); one lying in a triangle's plane
    /// does not cross that triangle. Allocates nothing.
    ///
    /// ```
    /// use mesh::{Bvh, TriangleMesh, Unit};
    /// use nalgebra::Point3;
    /// let tri = TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 1, 2]], Unit::Metre, "t",
    /// )?.mesh;
    /// let bvh = Bvh::new(&tri);
    /// let camera = Point3::new(0.25, 0.25, 1.0);
    /// assert!(bvh.segment_blocked(&Point3::new(0.25, 0.25, -1.0), &camera));
    /// assert!(!bvh.segment_blocked(&Point3::new(0.9, 0.9, -1.0), &camera));
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn segment_blocked(&self, from: &Point3<f64>, to: &Point3<f64>) -> bool {
        OpenSegment::new(from, to, self.tolerance_m).is_some_and(|s| self.any_hit(&s))
    }

    /// Any-hit traversal, far child first: the segment starts on the surface, so the
    /// child holding its start holds the point's own neighbourhood, which the tolerance
    /// ignores; an occluder lies farther along. (Measured on the bench torus: 2200
    /// instructions per all-pairs query far-first, 3300 near-first.)
    #[inline]
    pub(crate) fn any_hit(&self, segment: &OpenSegment) -> bool {
        let Some(root) = self.nodes.first() else {
            return false;
        };
        if !segment.hits_box(&root.bounds) {
            return false;
        }
        // Each level pushes at most one node, and the depth is at most MAX_DEPTH.
        let mut stack = [0u32; MAX_DEPTH + 1];
        let mut top = 0;
        let mut node = root;
        loop {
            if node.count > 0 {
                let first = node.first as usize;
                let leaf = &self.triangles[first..first + node.count as usize];
                if leaf.iter().any(|t| segment.hits_triangle(t)) {
                    return true;
                }
            } else {
                // `near` is the child the segment reaches first along the split axis; the
                // far one is visited first, the near one pushed.
                let (left, right) = (node.first, node.first + 1);
                let (near, far) = if segment.direction_positive(node.axis as usize) {
                    (left, right)
                } else {
                    (right, left)
                };
                let near_node = &self.nodes[near as usize];
                let far_node = &self.nodes[far as usize];
                let hit_near = segment.hits_box(&near_node.bounds);
                let hit_far = segment.hits_box(&far_node.bounds);
                if hit_far {
                    if hit_near {
                        stack[top] = near;
                        top += 1;
                    }
                    node = far_node;
                    continue;
                }
                if hit_near {
                    node = near_node;
                    continue;
                }
            }
            if top == 0 {
                return false;
            }
            top -= 1;
            node = &self.nodes[stack[top] as usize];
        }
    }
}

fn point_array(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Unit;

    fn depth(bvh: &Bvh, node: usize) -> usize {
        let n = &bvh.nodes[node];
        if n.count > 0 {
            1
        } else {
            1 + depth(bvh, n.first as usize).max(depth(bvh, n.first as usize + 1))
        }
    }

    #[test]
    fn every_triangle_in_exactly_one_leaf_and_depth_bounded() {
        // 300 copies of one triangle: same centroid, no split possible.
        let vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let triangles = vec![[0u32, 1, 2]; 300];
        let m = TriangleMesh::try_from_arrays(&vertices, &triangles, Unit::Metre, "t").unwrap();
        let bvh = Bvh::new(&m.mesh);
        assert_eq!(bvh.nodes.len(), 1);
        assert_eq!(bvh.nodes[0].count, 300);
        // A long strip, spaced cubically so that splits are lopsided: deep but bounded.
        // In micrometres, so that the last triangle (x = 1.25e5 m) stays inside
        // MAX_COORDINATE_M.
        let n = 5000;
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for i in 0..n {
            let x = (i as f64).powi(3) * 1e-6;
            vertices.extend([[x, 0.0, 0.0], [x + 0.5e-6, 0.0, 0.0], [x, 1e-6, 0.0]]);
            triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let m = TriangleMesh::try_from_arrays(&vertices, &triangles, Unit::Metre, "t").unwrap();
        let bvh = Bvh::new(&m.mesh);
        assert!(depth(&bvh, 0) <= MAX_DEPTH + 1);
        let leaves: usize = bvh.nodes.iter().map(|n| n.count as usize).sum();
        assert_eq!(leaves, n as usize);
    }
}
