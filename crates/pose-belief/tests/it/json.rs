//! JSON shapes: round trips, the exact output shape, and every error case.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::assert_close;
use pose_belief::serde_types::{Matrix6Json, PoseGaussianJson, PoseJson, matrix6_from_json};
use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
use serde_json::{Value, json};

fn pose() -> Se3 {
    Se3::exp(&Vector6::new(0.25, -1.5, 3.0, 0.7, -0.2, 2.9))
}

fn parse_pose(v: Value) -> Result<Se3, String> {
    serde_json::from_value::<Se3>(v).map_err(|e| e.to_string())
}

fn identity_cov_json() -> Matrix6Json {
    std::array::from_fn(|r| std::array::from_fn(|c| if r == c { 1e-2 } else { 0.0 }))
}

#[test]
fn pose_round_trip_and_shape() {
    let t = pose();
    let text = serde_json::to_string(&t).unwrap();
    let back: Se3 = serde_json::from_str(&text).unwrap();
    assert_close(
        back.to_homogeneous().as_slice(),
        t.to_homogeneous().as_slice(),
        1e-16,
        "round trip",
    );
    // Shape: exactly translation + quaternion{w,x,y,z}; never nalgebra's arrays.
    let v: Value = serde_json::from_str(&text).unwrap();
    let obj = v.as_object().unwrap();
    let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["quaternion", "translation"]);
    let q = obj["quaternion"].as_object().unwrap();
    let mut qk: Vec<&str> = q.keys().map(String::as_str).collect();
    qk.sort_unstable();
    assert_eq!(qk, ["w", "x", "y", "z"]);
    let [w, x, y, z] = t.rotation().quaternion_wxyz();
    assert_eq!(q["w"].as_f64().unwrap(), w);
    assert_eq!(q["x"].as_f64().unwrap(), x);
    assert_eq!(q["y"].as_f64().unwrap(), y);
    assert_eq!(q["z"].as_f64().unwrap(), z);
    assert_eq!(obj["translation"][1].as_f64().unwrap(), t.translation().y);
}

#[test]
fn pose_from_rotation_matrix_is_row_major() {
    // 90° about z: row-major [[0,-1,0],[1,0,0],[0,0,1]] maps x to y.
    let t = parse_pose(json!({
        "translation": [1.0, 2.0, 3.0],
        "rotation": [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    }))
    .unwrap();
    let r = t.rotation_matrix();
    assert_eq!(r[(0, 1)], -1.0);
    assert_eq!(r[(1, 0)], 1.0);
    // Matches the same rotation given as a quaternion.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let q = parse_pose(json!({
        "translation": [1.0, 2.0, 3.0],
        "quaternion": {"w": h, "x": 0.0, "y": 0.0, "z": h}
    }))
    .unwrap();
    assert_close(
        t.to_homogeneous().as_slice(),
        q.to_homogeneous().as_slice(),
        1e-15,
        "matrix vs quaternion",
    );
}

#[test]
fn quaternion_norm_tolerance() {
    let q = |s: f64| json!({"translation": [0, 0, 0], "quaternion": {"w": 0.6 * s, "x": 0.8 * s, "y": 0.0, "z": 0.0}});
    // 5e-7 drift: accepted and normalised.
    let t = parse_pose(q(1.0 + 5e-7)).unwrap();
    assert!((t.rotation().unit_quaternion().norm() - 1.0).abs() < 1e-15);
    assert!((t.rotation().quaternion_wxyz()[0] - 0.6).abs() < 1e-15);
    // 2e-6 drift: rejected with the norm in the message.
    let err = parse_pose(q(1.0 + 2e-6)).unwrap_err();
    assert!(err.contains("quaternion is not unit"), "{err}");
    let err = parse_pose(q(0.5)).unwrap_err();
    assert!(err.contains("norm 0.5"), "{err}");
}

#[test]
fn pose_error_cases() {
    let cases: Vec<(Value, &str)> = vec![
        (
            json!({"translation": [0, 0, 0],
                   "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0},
                   "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}),
            "found both",
        ),
        (json!({"translation": [0, 0, 0]}), "found neither"),
        (
            json!({"translation": [0, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}, "scale": 2}),
            "unknown field `scale`",
        ),
        (
            json!({"translation": [0, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0, "q": 0}}),
            "unknown field `q`",
        ),
        (
            json!({"translation": [0, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0}}),
            "missing field `z`",
        ),
        (
            json!({"quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}),
            "missing field `translation`",
        ),
        (
            json!({"translation": [0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}),
            "invalid length 2",
        ),
        (
            json!({"translation": [0, 0, "a"], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}),
            "invalid type",
        ),
        (
            // Not orthonormal (1e-3 shear).
            json!({"translation": [0, 0, 0], "rotation": [[1, 0.001, 0], [0, 1, 0], [0, 0, 1]]}),
            "RᵀR − I",
        ),
        (
            // A reflection.
            json!({"translation": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}),
            "determinant",
        ),
        (
            json!({"translation": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0]]}),
            "invalid length 2",
        ),
        (
            // The Euclidean arrays of nalgebra's own serde are not accepted.
            json!({"rotation": [0, 0, 0, 1], "translation": [0, 0, 0]}),
            "invalid type",
        ),
    ];
    for (v, expected) in cases {
        let err = parse_pose(v.clone()).unwrap_err();
        assert!(
            err.contains(expected),
            "{v}: got {err:?}, expected {expected:?}"
        );
    }
    // Out-of-range numbers and non-JSON NaN never become a pose.
    for text in [
        r#"{"translation": [1e400, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}"#,
        r#"{"translation": [NaN, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}"#,
    ] {
        assert!(serde_json::from_str::<Se3>(text).is_err(), "{text}");
    }
    // Within the matrix tolerance (1e-7 shear): accepted.
    assert!(
        parse_pose(json!({"translation": [0, 0, 0],
        "rotation": [[1, 1e-7, 0], [0, 1, 0], [0, 0, 1]]}))
        .is_ok()
    );
}

#[test]
fn shadow_type_round_trip() {
    let j = PoseJson::from(pose());
    assert!(j.rotation.is_none());
    let back = Se3::try_from(j).unwrap();
    assert_close(
        back.to_homogeneous().as_slice(),
        pose().to_homogeneous().as_slice(),
        1e-16,
        "PoseJson",
    );
}

#[test]
fn gaussian_round_trip_and_row_major() {
    let a = Matrix6::from_fn(|r, c| {
        if r == c {
            0.1 + 0.01 * r as f64
        } else {
            0.001 * (r + 2 * c) as f64
        }
    });
    let g = PoseGaussian::try_new(pose(), a * a.transpose()).unwrap();
    let text = serde_json::to_string(&g).unwrap();
    let back: PoseGaussian = serde_json::from_str(&text).unwrap();
    // serde_json without its `float_roundtrip` feature may parse the last
    // bit differently, so compare to 1 ulp-ish rather than bit for bit.
    assert_close(
        back.covariance().as_slice(),
        g.covariance().as_slice(),
        1e-16,
        "covariance",
    );
    let v: Value = serde_json::from_str(&text).unwrap();
    assert!((v["covariance"][1][4].as_f64().unwrap() - g.covariance()[(1, 4)]).abs() < 1e-18);
    assert_eq!(v["covariance"].as_array().unwrap().len(), 6);
    // Row-major reading of an asymmetric-looking layout through the helper.
    let mut rows = identity_cov_json();
    rows[0][3] = 7.0;
    assert_eq!(matrix6_from_json(&rows)[(0, 3)], 7.0);
    // Shadow type.
    let s = PoseGaussianJson::from(g);
    assert_eq!(
        PoseGaussian::try_from(s).unwrap().covariance(),
        g.covariance()
    );
}

#[test]
fn gaussian_error_cases() {
    let mean = json!({"translation": [0, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}});
    let mut asym = identity_cov_json();
    asym[0][1] = 1e-3;
    let mut negative = identity_cov_json();
    negative[2][2] = -1.0;
    // ρz and φx perfectly correlated (identity_cov_json has variances 0.01).
    let mut singular = identity_cov_json();
    singular[3][2] = 0.01;
    singular[2][3] = 0.01;
    let cases: Vec<(Value, &str)> = vec![
        (
            json!({"mean": mean, "covariance": asym}),
            "not symmetric: entry (0, 1)",
        ),
        (
            json!({"mean": mean, "covariance": negative}),
            "diagonal entry 2 (the variance of axis rho_z) is -1e0",
        ),
        (
            json!({"mean": mean, "covariance": singular}),
            "not positive definite: Cholesky pivot 3 (axis phi_x)",
        ),
        (
            json!({"mean": mean, "covariance": identity_cov_json(), "extra": 1}),
            "unknown field `extra`",
        ),
        (json!({"mean": mean}), "missing field `covariance`"),
        (
            json!({"mean": mean, "covariance": [[1, 0, 0, 0, 0, 0]]}),
            "invalid length 1",
        ),
        (
            json!({"mean": {"translation": [0, 0, 0]}, "covariance": identity_cov_json()}),
            "found neither",
        ),
    ];
    for (v, expected) in cases {
        let err = serde_json::from_value::<PoseGaussian>(v.clone())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(expected),
            "{v}: got {err:?}, expected {expected:?}"
        );
    }
}
