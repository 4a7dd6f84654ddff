//! How model points are drawn from a mesh: one definition for `nbv` scene files
//! (`object.sample`), the assembler and the generator.

use mesh::TriangleMesh;
use nalgebra::{Point3, Vector3};

/// How model points are drawn from a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SamplingMethod {
    /// Area-weighted, independent draws.
    Area,
    /// Farthest-point selection from a dense area-weighted draw: even spacing, so a
    /// ranking does not hinge on sample luck.
    Even,
}

/// How many points, with which seed and method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelSampling {
    /// Number of points, at least 1.
    pub count: usize,
    /// Seed of the draw.
    pub seed: u64,
    /// Area-weighted or even.
    pub method: SamplingMethod,
}

impl ModelSampling {
    /// The sampled points of `mesh` (object frame, metres) and their unit outward
    /// normals, in the mesh crate's order.
    ///
    /// ```
    /// use nbv_scene::assemble::{ModelSampling, SamplingMethod};
    /// let tetra = mesh::TriangleMesh::try_from_arrays(
    ///     &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    ///     &[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], mesh::Unit::Metre, "tetra",
    /// )?.mesh;
    /// let (points, normals) = ModelSampling { count: 20, seed: 1, method: SamplingMethod::Area }.sample(&tetra);
    /// assert_eq!((points.len(), normals.len()), (20, 20));
    /// approx::assert_relative_eq!(normals[0].norm(), 1.0, max_relative = 1e-12);
    /// # Ok::<(), mesh::MeshError>(())
    /// ```
    pub fn sample(&self, mesh: &TriangleMesh) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
        let samples = match self.method {
            SamplingMethod::Area => mesh.sample_area_weighted(self.count, self.seed),
            SamplingMethod::Even => mesh.sample_even(self.count, self.seed),
        };
        (
            samples.iter().map(|s| s.p_object).collect(),
            samples.iter().map(|s| s.normal).collect(),
        )
    }
}
