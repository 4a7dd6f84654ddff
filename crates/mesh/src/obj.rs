//! The Wavefront OBJ reader: `v x y z [w | r g b]` and `f i j k ...` with the index forms
//! `i`, `i/t`, `i//n`, `i/t/n`; indices are 1-based, negative ones count back from the
//! last vertex read so far. Every other statement (`vt`, `vn`, `o`, `g`, `s`, `usemtl`,
//! `mtllib`, `l`, ...) and comments are ignored.

use crate::raw::RawMesh;
use crate::{Location, MeshError};

/// Reads an OBJ file held in memory. `file` names the source in errors.
pub(crate) fn read(text: &str, file: &str) -> Result<RawMesh, MeshError> {
    let mut raw = RawMesh::default();
    let mut face: Vec<i64> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let at = || Location::Line(i + 1);
        let line = line.split('#').next().unwrap_or("");
        let mut words = line.split_ascii_whitespace();
        match words.next() {
            Some("v") => {
                let mut position = [0.0; 3];
                for (axis, field) in ["x", "y", "z"].into_iter().enumerate() {
                    let token = words.next().ok_or_else(|| MeshError::Malformed {
                        file: file.to_owned(),
                        at: at(),
                        problem: "a vertex needs three coordinates".into(),
                    })?;
                    let value = token.parse::<f64>().map_err(|_| MeshError::BadNumber {
                        file: file.to_owned(),
                        at: at(),
                        field: field.into(),
                        token: token.into(),
                        expected: "a number",
                    })?;
                    if !value.is_finite() {
                        return Err(MeshError::NonFinite {
                            file: file.to_owned(),
                            at: at(),
                            field,
                            value,
                        });
                    }
                    position[axis] = value;
                }
                raw.vertices.push(position);
            }
            Some("f") => {
                face.clear();
                for token in words {
                    let index_text = token.split('/').next().unwrap_or("");
                    let written = index_text
                        .parse::<i64>()
                        .map_err(|_| MeshError::BadNumber {
                            file: file.to_owned(),
                            at: at(),
                            field: "f".into(),
                            token: token.into(),
                            expected: "a vertex index",
                        })?;
                    let count = raw.vertices.len();
                    let resolved = match written {
                        w if w > 0 => w - 1,
                        w if w < 0 => count as i64 + w,
                        _ => -1,
                    };
                    if resolved < 0 {
                        return Err(MeshError::IndexOutOfRange {
                            file: file.to_owned(),
                            at: at(),
                            vertex: written,
                            vertices: count,
                        });
                    }
                    face.push(resolved);
                }
                // Positive indices may refer forward; the builder checks them against the
                // final vertex count and reports them 1-based.
                raw.push_face(&face, at(), 1);
            }
            _ => {}
        }
    }
    Ok(raw)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_index_forms() {
        let raw = read("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1 -2//3 3/7\n", "t.obj").unwrap();
        assert_eq!(raw.indices, vec![0, 1, 2]);
        assert_eq!(raw.faces[0].at, Location::Line(4));
    }

    #[test]
    fn zero_and_too_negative_indices_are_errors() {
        let err = read("v 0 0 0\nf 0 1 1\n", "t.obj").unwrap_err();
        assert_eq!(
            err.to_string(),
            "t.obj: line 2: vertex index 0 out of range (1 vertices)"
        );
        let err = read("v 0 0 0\nf -2 1 1\n", "t.obj").unwrap_err();
        assert_eq!(
            err.to_string(),
            "t.obj: line 2: vertex index -2 out of range (1 vertices)"
        );
    }
}
