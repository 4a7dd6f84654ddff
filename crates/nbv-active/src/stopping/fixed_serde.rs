//! File shapes for fixed-size nalgebra types (never nalgebra's own column-major serde):
//! vectors as arrays, matrices as row-major nested arrays.

use nalgebra::{Matrix6, Vector6};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `Vec<Vector6>` as a list of 6-arrays.
pub(crate) mod vec_of_vec6 {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(v: &[Vector6<f64>], s: S) -> Result<S::Ok, S::Error> {
        let rows: Vec<[f64; 6]> = v.iter().map(|d| (*d).into()).collect();
        rows.serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<Vector6<f64>>, D::Error> {
        let rows = Vec::<[f64; 6]>::deserialize(d)?;
        Ok(rows.into_iter().map(Vector6::from).collect())
    }
}

/// `Matrix6` as six rows of six numbers, in pose-belief's one JSON layout
/// ([`pose_belief::serde_types::Matrix6Json`]).
pub(crate) mod mat6 {
    use super::*;
    use pose_belief::serde_types::{Matrix6Json, matrix6_from_json, matrix6_to_json};

    pub(crate) fn serialize<S: Serializer>(m: &Matrix6<f64>, s: S) -> Result<S::Ok, S::Error> {
        matrix6_to_json(m).serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Matrix6<f64>, D::Error> {
        Ok(matrix6_from_json(&Matrix6Json::deserialize(d)?))
    }
}

/// `Vector6` with `null` for an infinite entry (JSON has no infinity).
pub(crate) mod vec6_or_inf {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(v: &Vector6<f64>, s: S) -> Result<S::Ok, S::Error> {
        let a: [Option<f64>; 6] = std::array::from_fn(|i| v[i].is_finite().then_some(v[i]));
        a.serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vector6<f64>, D::Error> {
        let a = <[Option<f64>; 6]>::deserialize(d)?;
        Ok(Vector6::from_fn(|i, _| a[i].unwrap_or(f64::INFINITY)))
    }
}
