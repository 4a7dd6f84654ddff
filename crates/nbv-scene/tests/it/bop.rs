//! BOP's `models_info.json` symmetries (issue #13 item 1), on the hand-written fixture
//! `tests/fixtures/bop/models/models_info.json` (its README says what each object is).

use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};
use nbv_scene::formats::bop::{models_info_symmetries, read_models_info};

fn fixture_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bop/models/models_info.json")
}

#[test]
fn the_fixture_reads_in_metres() {
    let text = std::fs::read_to_string(fixture_path()).unwrap();
    let info = read_models_info(&text).unwrap();
    assert_eq!(info.keys().copied().collect::<Vec<_>>(), [1, 2, 3, 4]);
    // 1: the can, axis z through the origin; diameter 63.5151 mm.
    assert_relative_eq!(
        info[&1].diameter_m.unwrap(),
        0.0635151,
        max_relative = 1e-15
    );
    let can = &info[&1].symmetries;
    assert_eq!(can.continuous().len(), 1);
    assert_eq!(can.continuous()[0].axis_object().into_inner(), Vector3::z());
    assert!(can.discrete().is_empty());
    // 2: two half turns; the second moves the origin 5 mm = 0.005 m along z.
    let flips = info[&2].symmetries.discrete();
    assert_eq!(flips.len(), 2);
    let p = flips[1].transform_point(&Point3::new(0.01, 0.02, 0.03));
    assert_relative_eq!(
        p.coords,
        Vector3::new(0.01, -0.02, 0.005 - 0.03),
        epsilon = 1e-15
    );
    // 3: the axis 4 mm above the origin, the flip 8 mm: (0, 0, 0.01) → (0, 0, -0.002).
    let sym3 = &info[&3].symmetries;
    assert_relative_eq!(
        sym3.continuous()[0].offset_object().z,
        0.004,
        epsilon = 1e-18
    );
    let q = sym3.discrete()[0].transform_point(&Point3::new(0.0, 0.0, 0.01));
    assert_relative_eq!(q.coords, Vector3::new(0.0, 0.0, -0.002), epsilon = 1e-15);
    // The flip maps the axis onto itself: the axis point stays on the axis.
    let o = sym3.discrete()[0].transform_point(&Point3::new(0.0, 0.0, 0.004));
    assert_relative_eq!(o.coords, Vector3::new(0.0, 0.0, 0.004), epsilon = 1e-15);
    // 4: no symmetry fields, no symmetries.
    assert!(info[&4].symmetries.is_empty());
    // The importer's entry point (issue #12 will call it per placed object).
    assert_eq!(models_info_symmetries(&fixture_path(), 3).unwrap(), *sym3);
}

#[test]
fn bad_entries_name_the_field() {
    let cases = [
        (
            r#"{"1": {"symmetries_continuous": [{"axis": [0, 0, 0], "offset": [0, 0, 0]}]}}"#,
            "\"1\".symmetries_continuous[0].axis: is zero (a rotation axis needs a direction)",
        ),
        (
            r#"{"2": {"symmetries_discrete": [[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]]}}"#,
            "\"2\".symmetries_discrete[0]: expected 16 numbers (a row-major 4x4 matrix), found 12",
        ),
        (
            r#"{"2": {"symmetries_discrete": [[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0.5, 1]]}}"#,
            "\"2\".symmetries_discrete[0][3][2]: not a rigid transform: the bottom row must be [0, 0, 0, 1] (to 1e-6), got 0.5 here",
        ),
        (
            r#"{"x": {}}"#,
            "\"x\": not an object id (BOP keys models by their integer id)",
        ),
        (
            r#"{"5": {"symmetries_continuous": [{"axis": [0, 0, 1], "offset": [0, 0, 0]}, {"axis": [0, 0, 1], "offset": [10, 0, 0]}]}}"#,
            "\"5\".symmetries_continuous[1]: its axis neither coincides",
        ),
    ];
    for (json, want) in cases {
        let got = read_models_info(json).unwrap_err().to_string();
        assert!(got.starts_with(want), "{got}");
    }
    // A rotation block off by more than 1e-6 (a scaled axis).
    let sheared = r#"{"2": {"symmetries_discrete": [[1.00001, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]]}}"#;
    let got = read_models_info(sheared).unwrap_err().to_string();
    assert!(
        got.starts_with("\"2\".symmetries_discrete[0]: not a rigid transform: "),
        "{got}"
    );
    let err = models_info_symmetries(&fixture_path(), 9)
        .unwrap_err()
        .to_string();
    assert!(
        err.ends_with("models_info.json: no entry for object id 9"),
        "{err}"
    );
}
