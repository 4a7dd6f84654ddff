use nalgebra::{Point3, Vector3};

use crate::CameraError;

/// How far from 1 a normal's length may be (normals are only used through the sign
/// of a dot product, so rounding in files is harmless; a zero or garbage normal is not).
pub const NORMAL_UNIT_TOLERANCE: f64 = 1e-3;

/// Object-frame model points (metres) as a validated structure of arrays, with
/// optional unit surface normals, for streaming through kernels.
///
/// Every coordinate is finite, every array has the same length and every normal has
/// length within [`NORMAL_UNIT_TOLERANCE`] of 1.
///
/// ```
/// use camera::ObjectPoints;
/// use nalgebra::{Point3, Vector3};
/// let points = ObjectPoints::try_new(
///     &[Point3::new(0.0, 0.0, 0.0), Point3::new(0.1, 0.2, 0.3)],
///     Some(&[Vector3::z(), Vector3::x()]),
/// )?;
/// assert_eq!(points.len(), 2);
/// approx::assert_relative_eq!(points.ys()[1], 0.2);
/// # Ok::<(), camera::CameraError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObjectPoints {
    xs: Column,
    ys: Column,
    zs: Column,
    normals: Option<[Column; 3]>,
    /// A sphere holding every point (`None` when there are none), for culling.
    bound: Option<BoundingSphere>,
}

/// A sphere (object frame, metres) that holds every point of an [`ObjectPoints`] set:
/// centred on the middle of the points' axis-aligned box, with a radius a little more
/// than the farthest point's distance (by [`BOUND_RADIUS_MARGIN`], relative, so
/// rounding cannot put a point outside it).
///
/// ```
/// use camera::ObjectPoints;
/// use nalgebra::Point3;
/// let points = ObjectPoints::try_new(&[Point3::new(-1.0, 0.0, 0.0), Point3::new(1.0, 2.0, 0.0)], None)?;
/// let sphere = points.bounding_sphere().ok_or("no points")?;
/// approx::assert_relative_eq!(sphere.centre[1], 1.0);
/// approx::assert_relative_eq!(sphere.radius_m, 2f64.sqrt(), max_relative = 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundingSphere {
    /// The centre, object frame, metres.
    pub centre: [f64; 3],
    /// The radius, metres (at least the farthest point's distance from `centre`).
    pub radius_m: f64,
}

/// Relative amount by which a [`BoundingSphere`]'s radius exceeds the farthest
/// point's computed distance (the distance's rounding error is about 1e-16 relative).
pub const BOUND_RADIUS_MARGIN: f64 = 1e-9;

impl BoundingSphere {
    /// The sphere of a set of coordinate columns (equal lengths, finite); `None` when empty.
    fn of(xs: &[f64], ys: &[f64], zs: &[f64]) -> Option<Self> {
        let range = |c: &[f64]| {
            c.iter()
                .fold(None, |acc: Option<(f64, f64)>, &v| match acc {
                    None => Some((v, v)),
                    Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
                })
                .map(|(lo, hi)| 0.5 * (lo + hi))
        };
        let centre = [range(xs)?, range(ys)?, range(zs)?];
        let farthest = xs
            .iter()
            .zip(ys)
            .zip(zs)
            .map(|((x, y), z)| {
                let d = [x - centre[0], y - centre[1], z - centre[2]];
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            })
            .fold(0.0, f64::max);
        let scale = farthest.max(centre.iter().fold(0.0, |m, c| m.max(c.abs())));
        Some(Self {
            centre,
            radius_m: farthest + BOUND_RADIUS_MARGIN * scale,
        })
    }
}

/// One coordinate column, stored in whole 64-byte cache lines (zero-padded past the
/// end) so that every column starts on a line boundary.
///
/// The kernel loads a column a SIMD register at a time. From a plain `Vec<f64>`, which
/// the allocator aligns to 16 bytes, a column starting at 16 mod 32 splits every other
/// 32-byte load across two cache lines, and whether a run got that case depended on the
/// heap's state: the same ranking then took 6–9 % longer from one process to the next.
#[derive(Clone, PartialEq, Default)]
struct Column {
    lines: Vec<CacheLine>,
    len: usize,
}

/// Eight `f64`s on one 64-byte cache line.
#[derive(Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C, align(64))]
struct CacheLine([f64; 8]);

impl Column {
    fn from_slice(values: &[f64]) -> Self {
        let mut lines = vec![CacheLine([0.0; 8]); values.len().div_ceil(8)];
        bytemuck::cast_slice_mut::<CacheLine, f64>(&mut lines)[..values.len()]
            .copy_from_slice(values);
        Self {
            lines,
            len: values.len(),
        }
    }

    fn as_slice(&self) -> &[f64] {
        &bytemuck::cast_slice::<CacheLine, f64>(&self.lines)[..self.len]
    }
}

impl std::fmt::Debug for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

/// Borrowed coordinate arrays of the normals of an [`ObjectPoints`] set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalColumns<'a> {
    /// x components.
    pub nx: &'a [f64],
    /// y components.
    pub ny: &'a [f64],
    /// z components.
    pub nz: &'a [f64],
}

fn check_column(field: &'static str, values: &[f64], expected: usize) -> Result<(), CameraError> {
    if values.len() != expected {
        return Err(CameraError::LengthMismatch {
            field,
            expected,
            found: values.len(),
        });
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(CameraError::NonFinitePoint {
            field,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

impl ObjectPoints {
    /// Builds a set from points and optional normals (one per point).
    ///
    /// ```
    /// use camera::{CameraError, ObjectPoints};
    /// use nalgebra::{Point3, Vector3};
    /// let bad = ObjectPoints::try_new(&[Point3::origin()], Some(&[Vector3::new(0.0, 0.0, 2.0)]));
    /// assert!(matches!(bad, Err(CameraError::NormalNotUnit { index: 0, .. })));
    /// let ok = ObjectPoints::try_new(&[Point3::new(1.0, 2.0, 3.0)], None)?;
    /// approx::assert_relative_eq!(ok.point(0).unwrap_or_default().z, 3.0);
    /// # Ok::<(), CameraError>(())
    /// ```
    pub fn try_new(
        points: &[Point3<f64>],
        normals: Option<&[Vector3<f64>]>,
    ) -> Result<Self, CameraError> {
        let normals = normals.map(|ns| {
            [
                ns.iter().map(|n| n.x).collect(),
                ns.iter().map(|n| n.y).collect(),
                ns.iter().map(|n| n.z).collect(),
            ]
        });
        Self::from_columns(
            points.iter().map(|p| p.x).collect(),
            points.iter().map(|p| p.y).collect(),
            points.iter().map(|p| p.z).collect(),
            normals,
        )
    }

    /// Builds a set from coordinate arrays `xs, ys, zs` and optional normal arrays
    /// `[nx, ny, nz]`, all of the same length.
    ///
    /// ```
    /// use camera::{CameraError, ObjectPoints};
    /// let bad = ObjectPoints::from_columns(vec![0.0, 1.0], vec![0.0], vec![0.0, 0.0], None);
    /// assert!(matches!(bad, Err(CameraError::LengthMismatch { field: "ys", .. })));
    /// let ok = ObjectPoints::from_columns(vec![0.5], vec![0.0], vec![1.0], Some([vec![0.0], vec![0.0], vec![-1.0]]))?;
    /// approx::assert_relative_eq!(ok.normals().map_or(0.0, |n| n.nz[0]), -1.0);
    /// # Ok::<(), CameraError>(())
    /// ```
    pub fn from_columns(
        xs: Vec<f64>,
        ys: Vec<f64>,
        zs: Vec<f64>,
        normals: Option<[Vec<f64>; 3]>,
    ) -> Result<Self, CameraError> {
        let m = xs.len();
        check_column("xs", &xs, m)?;
        check_column("ys", &ys, m)?;
        check_column("zs", &zs, m)?;
        if let Some([nx, ny, nz]) = &normals {
            check_column("normals.nx", nx, m)?;
            check_column("normals.ny", ny, m)?;
            check_column("normals.nz", nz, m)?;
            for index in 0..m {
                let norm =
                    (nx[index] * nx[index] + ny[index] * ny[index] + nz[index] * nz[index]).sqrt();
                if (norm - 1.0).abs() > NORMAL_UNIT_TOLERANCE {
                    return Err(CameraError::NormalNotUnit {
                        index,
                        norm,
                        tolerance: NORMAL_UNIT_TOLERANCE,
                    });
                }
            }
        }
        let bound = BoundingSphere::of(&xs, &ys, &zs);
        Ok(Self {
            xs: Column::from_slice(&xs),
            ys: Column::from_slice(&ys),
            zs: Column::from_slice(&zs),
            normals: normals.map(|n| n.map(|c| Column::from_slice(&c))),
            bound,
        })
    }

    /// Number of points.
    ///
    /// ```
    /// assert_eq!(camera::ObjectPoints::default().len(), 0);
    /// ```
    pub fn len(&self) -> usize {
        self.xs.len
    }

    /// Whether there are no points.
    ///
    /// ```
    /// assert!(camera::ObjectPoints::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.xs.len == 0
    }

    /// A sphere holding every point, `None` for an empty set (see [`BoundingSphere`]).
    ///
    /// ```
    /// use camera::ObjectPoints;
    /// use nalgebra::Point3;
    /// let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 3.0)], None)?;
    /// approx::assert_relative_eq!(points.bounding_sphere().map_or(0.0, |s| s.centre[2]), 3.0);
    /// assert!(ObjectPoints::default().bounding_sphere().is_none());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn bounding_sphere(&self) -> Option<&BoundingSphere> {
        self.bound.as_ref()
    }

    /// x coordinates, metres.
    ///
    /// ```
    /// let p = camera::ObjectPoints::from_columns(vec![1.0], vec![2.0], vec![3.0], None)?;
    /// approx::assert_relative_eq!(p.xs()[0], 1.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn xs(&self) -> &[f64] {
        self.xs.as_slice()
    }

    /// y coordinates, metres.
    ///
    /// ```
    /// let p = camera::ObjectPoints::from_columns(vec![1.0], vec![2.0], vec![3.0], None)?;
    /// approx::assert_relative_eq!(p.ys()[0], 2.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn ys(&self) -> &[f64] {
        self.ys.as_slice()
    }

    /// z coordinates, metres.
    ///
    /// ```
    /// let p = camera::ObjectPoints::from_columns(vec![1.0], vec![2.0], vec![3.0], None)?;
    /// approx::assert_relative_eq!(p.zs()[0], 3.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn zs(&self) -> &[f64] {
        self.zs.as_slice()
    }

    /// The normal arrays, if the set has normals.
    ///
    /// ```
    /// let p = camera::ObjectPoints::from_columns(vec![1.0], vec![2.0], vec![3.0], None)?;
    /// assert!(p.normals().is_none());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn normals(&self) -> Option<NormalColumns<'_>> {
        self.normals.as_ref().map(|[nx, ny, nz]| NormalColumns {
            nx: nx.as_slice(),
            ny: ny.as_slice(),
            nz: nz.as_slice(),
        })
    }

    /// Point `index`, or `None` past the end.
    ///
    /// ```
    /// let p = camera::ObjectPoints::from_columns(vec![1.0], vec![2.0], vec![3.0], None)?;
    /// approx::assert_relative_eq!(p.point(0).unwrap_or_default().coords.as_slice(), nalgebra::Point3::new(1.0, 2.0, 3.0).coords.as_slice());
    /// assert!(p.point(1).is_none());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn point(&self, index: usize) -> Option<Point3<f64>> {
        Some(Point3::new(
            *self.xs().get(index)?,
            *self.ys().get(index)?,
            *self.zs().get(index)?,
        ))
    }

    /// Normal of point `index`, or `None` without normals or past the end.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// let p = camera::ObjectPoints::try_new(&[nalgebra::Point3::origin()], Some(&[Vector3::y()]))?;
    /// approx::assert_relative_eq!(p.normal(0).unwrap_or_default().as_slice(), Vector3::y().as_slice());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn normal(&self, index: usize) -> Option<Vector3<f64>> {
        let n = self.normals()?;
        Some(Vector3::new(
            *n.nx.get(index)?,
            *n.ny.get(index)?,
            *n.nz.get(index)?,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_start_on_cache_lines_and_keep_their_length() {
        for m in [1usize, 7, 8, 9, 1000] {
            let xs: Vec<f64> = (0..m).map(|i| i as f64).collect();
            let ys: Vec<f64> = xs.iter().map(|x| -x).collect();
            let zs: Vec<f64> = xs.iter().map(|x| 2.0 * x).collect();
            let normals = [vec![1.0; m], vec![0.0; m], vec![0.0; m]];
            let p = ObjectPoints::from_columns(xs.clone(), ys.clone(), zs.clone(), Some(normals))
                .unwrap_or_default();
            assert_eq!(p.len(), m);
            assert_eq!((p.xs(), p.ys(), p.zs()), (&xs[..], &ys[..], &zs[..]));
            let n = p.normals().map_or(0, |n| n.nx.len());
            assert_eq!(n, m);
            let columns = [p.xs(), p.ys(), p.zs()];
            for column in columns {
                assert_eq!(column.as_ptr() as usize % 64, 0, "m = {m}");
            }
        }
        assert_eq!(
            format!("{:?}", Column::from_slice(&[1.0, 2.5])),
            "[1.0, 2.5]"
        );
    }
}
