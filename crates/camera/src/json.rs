//! The one JSON shape of a camera, shared by every file format of the project.
//!
//! ```json
//! {"intrinsics": {"fx": 600, "fy": 600, "cx": 320, "cy": 240, "width": 640, "height": 480},
//!  "pixel_sigma": 1.0,
//!  "near": 0.01,
//!  "distortion": {"k1": -0.1, "k2": 0.0, "p1": 0.0, "p2": 0.0, "k3": 0.0}}
//! ```
//!
//! - `intrinsics`: pixels, as [`PinholeIntrinsics`]; `fx`, `fy` > 0, `cx`, `cy`
//!   finite, `width`, `height` ≥ 1.
//! - `pixel_sigma`: the standard deviation of each pixel coordinate's noise, px, > 0
//!   ([`PixelNoise`]).
//! - `near` (optional, metres, > 0, default [`DEFAULT_NEAR_M`]): points must lie
//!   deeper than this to be seen.
//! - `distortion` (optional; absent or `null`: none): Brown–Conrady coefficients
//!   in OpenCV's order (ROS `plumb_bob`); an absent or `null` term is 0.
//!
//! Optional fields may be absent or `null`; unknown fields are rejected. The
//! types here mirror the JSON one to one and carry no invariants;
//! [`CameraJson::to_camera`] is the one place that validates them and builds a
//! [`Camera`], reporting the offending field by its path inside the camera
//! object (`intrinsics.fx`), so a file format only prefixes its own path.

use serde::{Deserialize, Serialize};

use crate::{BrownConrady, Camera, CameraError, Distortion, PinholeIntrinsics, PixelNoise};

/// `near` when absent, metres. One centimetre is closer than any real camera
/// focuses, so the default only removes points at or behind the camera centre.
pub const DEFAULT_NEAR_M: f64 = 0.01;

/// A camera with its pixel noise, as written in files (see the [module docs](self)).
///
/// ```
/// use camera::json::CameraJson;
/// let json = r#"{"intrinsics": {"fx": 600, "fy": 610, "cx": 320, "cy": 240,
///                               "width": 640, "height": 480},
///                "pixel_sigma": 0.5, "distortion": {"k1": -0.1}}"#;
/// let file: CameraJson = serde_json::from_str(json)?;
/// let (camera, noise) = file.to_camera()?;
/// approx::assert_relative_eq!(camera.intrinsics().fy(), 610.0);
/// approx::assert_relative_eq!(camera.near_m(), camera::json::DEFAULT_NEAR_M);
/// approx::assert_relative_eq!(noise.inverse_variance(), 4.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraJson {
    /// Pinhole intrinsics, pixels.
    pub intrinsics: IntrinsicsJson,
    /// Standard deviation of each pixel coordinate's noise, px.
    pub pixel_sigma: f64,
    /// Near plane, metres; `None`: [`DEFAULT_NEAR_M`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub near: Option<f64>,
    /// Brown–Conrady distortion; `None`: an ideal pinhole.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distortion: Option<DistortionJson>,
}

/// `intrinsics` of a [`CameraJson`]: focal lengths and principal point in
/// pixels, image size in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)] // The names are the pinhole model's own.
pub struct IntrinsicsJson {
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub width: u32,
    pub height: u32,
}

/// `distortion` of a [`CameraJson`]: Brown–Conrady terms in OpenCV's order;
/// `None` (absent or `null`) is 0.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistortionJson {
    /// Radial, r².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k1: Option<f64>,
    /// Radial, r⁴.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k2: Option<f64>,
    /// Tangential 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p1: Option<f64>,
    /// Tangential 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p2: Option<f64>,
    /// Radial, r⁶.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k3: Option<f64>,
}

fn invalid(path: &'static str, reason: String) -> CameraError {
    CameraError::InvalidField { path, reason }
}

fn finite(path: &'static str, value: f64) -> Result<f64, CameraError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(path, format!("not finite ({value})")))
    }
}

fn positive(path: &'static str, value: f64) -> Result<f64, CameraError> {
    finite(path, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(invalid(path, format!("must be positive, got {value}")))
    }
}

fn pixels(path: &'static str, value: u32) -> Result<u32, CameraError> {
    if value == 0 {
        Err(invalid(path, "must be at least 1 pixel".to_owned()))
    } else {
        Ok(value)
    }
}

impl CameraJson {
    /// Validates every field and builds the camera and its pixel noise.
    ///
    /// An error is [`CameraError::InvalidField`] with the field's path inside
    /// the camera object (`intrinsics.fx`, `pixel_sigma`, `near`,
    /// `distortion.k1`).
    ///
    /// ```
    /// use camera::CameraError;
    /// use camera::json::{CameraJson, IntrinsicsJson};
    /// let mut file = CameraJson {
    ///     intrinsics: IntrinsicsJson { fx: 600.0, fy: 600.0, cx: 320.0, cy: 240.0, width: 640, height: 480 },
    ///     pixel_sigma: 1.0,
    ///     near: Some(0.05),
    ///     distortion: None,
    /// };
    /// approx::assert_relative_eq!(file.to_camera()?.0.near_m(), 0.05);
    /// file.intrinsics.fx = -600.0;
    /// let err = file.to_camera().unwrap_err();
    /// assert_eq!(err.to_string(), "intrinsics.fx: must be positive, got -600");
    /// assert!(matches!(err, CameraError::InvalidField { path: "intrinsics.fx", .. }));
    /// # Ok::<(), CameraError>(())
    /// ```
    pub fn to_camera(&self) -> Result<(Camera, PixelNoise), CameraError> {
        let k = &self.intrinsics;
        let fx = positive("intrinsics.fx", k.fx)?;
        let fy = positive("intrinsics.fy", k.fy)?;
        let cx = finite("intrinsics.cx", k.cx)?;
        let cy = finite("intrinsics.cy", k.cy)?;
        let width = pixels("intrinsics.width", k.width)?;
        let height = pixels("intrinsics.height", k.height)?;
        let intrinsics = PinholeIntrinsics::try_new(fx, fy, cx, cy, width, height)?;
        let sigma_px = positive("pixel_sigma", self.pixel_sigma)?;
        let noise = PixelNoise::try_new(sigma_px)?;
        let near_m = match self.near {
            Some(near) => positive("near", near)?,
            None => DEFAULT_NEAR_M,
        };
        let distortion = match &self.distortion {
            None => Distortion::None,
            Some(d) => {
                let term = |path, value: Option<f64>| finite(path, value.unwrap_or(0.0));
                Distortion::BrownConrady(BrownConrady::try_new(
                    term("distortion.k1", d.k1)?,
                    term("distortion.k2", d.k2)?,
                    term("distortion.p1", d.p1)?,
                    term("distortion.p2", d.p2)?,
                    term("distortion.k3", d.k3)?,
                )?)
            }
        };
        Ok((Camera::try_new(intrinsics, distortion, near_m)?, noise))
    }

    /// The file form of a camera and its noise; every field is written
    /// explicitly (`near` and, for Brown–Conrady, all five terms), so that
    /// `to_camera` gives back the same camera bit for bit.
    ///
    /// ```
    /// use camera::{Camera, PinholeIntrinsics, PixelNoise};
    /// use camera::json::CameraJson;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let file = CameraJson::from_camera(&camera, PixelNoise::try_new(0.7)?);
    /// assert_eq!(file.near, Some(0.1));
    /// assert_eq!(file.distortion, None);
    /// let (back, noise) = file.to_camera()?;
    /// assert_eq!(back, camera);
    /// assert_eq!(noise.sigma_px(), 0.7);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn from_camera(camera: &Camera, noise: PixelNoise) -> Self {
        let k = camera.intrinsics();
        Self {
            intrinsics: IntrinsicsJson {
                fx: k.fx(),
                fy: k.fy(),
                cx: k.cx(),
                cy: k.cy(),
                width: k.width(),
                height: k.height(),
            },
            pixel_sigma: noise.sigma_px(),
            near: Some(camera.near_m()),
            distortion: match camera.distortion() {
                Distortion::None => None,
                Distortion::BrownConrady(b) => Some(DistortionJson {
                    k1: Some(b.k1()),
                    k2: Some(b.k2()),
                    p1: Some(b.p1()),
                    p2: Some(b.p2()),
                    k3: Some(b.k3()),
                }),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    const BASE: &str = r#"{"intrinsics": {"fx": 600, "fy": 610, "cx": 320, "cy": 240,
                                          "width": 640, "height": 480},
                           "pixel_sigma": 1.5, "near": 0.05,
                           "distortion": {"k1": -0.25, "k2": 0.07, "p1": 1e-4, "p2": -2e-4, "k3": 0.01}}"#;

    #[test]
    fn parses_every_field_by_hand() {
        let file: CameraJson = serde_json::from_str(BASE).unwrap();
        let (camera, noise) = file.to_camera().unwrap();
        let k = camera.intrinsics();
        assert_eq!(
            (k.fx(), k.fy(), k.cx(), k.cy(), k.width(), k.height()),
            (600.0, 610.0, 320.0, 240.0, 640, 480)
        );
        assert_eq!(noise.sigma_px(), 1.5);
        assert_eq!(camera.near_m(), 0.05);
        let Distortion::BrownConrady(b) = camera.distortion() else {
            panic!("expected Brown–Conrady");
        };
        assert_eq!(
            (b.k1(), b.k2(), b.p1(), b.p2(), b.k3()),
            (-0.25, 0.07, 1e-4, -2e-4, 0.01)
        );
    }

    #[test]
    fn round_trip_is_exact() {
        let file: CameraJson = serde_json::from_str(BASE).unwrap();
        let (camera, noise) = file.to_camera().unwrap();
        let again = CameraJson::from_camera(&camera, noise);
        assert_eq!(again, file);
        let text = serde_json::to_string(&again).unwrap();
        let back: CameraJson = serde_json::from_str(&text).unwrap();
        assert_eq!(back.to_camera().unwrap(), (camera, noise));
    }

    #[test]
    fn absent_and_null_terms_are_zero() {
        let file: CameraJson = serde_json::from_str(
            r#"{"intrinsics": {"fx": 1, "fy": 1, "cx": 0, "cy": 0, "width": 1, "height": 1},
                "pixel_sigma": 1, "near": null, "distortion": {"k2": 0.2, "k1": null}}"#,
        )
        .unwrap();
        let (camera, _) = file.to_camera().unwrap();
        assert_eq!(camera.near_m(), DEFAULT_NEAR_M);
        let Distortion::BrownConrady(b) = camera.distortion() else {
            panic!("expected Brown–Conrady");
        };
        assert_eq!(
            (b.k1(), b.k2(), b.p1(), b.p2(), b.k3()),
            (0.0, 0.2, 0.0, 0.0, 0.0)
        );
        let none: CameraJson = serde_json::from_str(
            r#"{"intrinsics": {"fx": 1, "fy": 1, "cx": 0, "cy": 0, "width": 1, "height": 1},
                "pixel_sigma": 1, "distortion": null}"#,
        )
        .unwrap();
        assert_eq!(*none.to_camera().unwrap().0.distortion(), Distortion::None);
    }

    #[test]
    fn each_invalid_field_is_named() {
        let base: CameraJson = serde_json::from_str(BASE).unwrap();
        type Edit = fn(&mut CameraJson);
        let cases: [(Edit, &str, &str); 9] = [
            (
                |c| c.intrinsics.fx = 0.0,
                "intrinsics.fx",
                "must be positive, got 0",
            ),
            (
                |c| c.intrinsics.fy = -1.0,
                "intrinsics.fy",
                "must be positive, got -1",
            ),
            (
                |c| c.intrinsics.cx = f64::NAN,
                "intrinsics.cx",
                "not finite (NaN)",
            ),
            (
                |c| c.intrinsics.cy = f64::INFINITY,
                "intrinsics.cy",
                "not finite (inf)",
            ),
            (
                |c| c.intrinsics.width = 0,
                "intrinsics.width",
                "must be at least 1 pixel",
            ),
            (
                |c| c.intrinsics.height = 0,
                "intrinsics.height",
                "must be at least 1 pixel",
            ),
            (
                |c| c.pixel_sigma = 0.0,
                "pixel_sigma",
                "must be positive, got 0",
            ),
            (
                |c| c.near = Some(-0.1),
                "near",
                "must be positive, got -0.1",
            ),
            (
                |c| {
                    c.distortion = Some(DistortionJson {
                        k3: Some(f64::NAN),
                        ..Default::default()
                    })
                },
                "distortion.k3",
                "not finite (NaN)",
            ),
        ];
        for (edit, path, reason) in cases {
            let mut file = base.clone();
            edit(&mut file);
            match file.to_camera() {
                Err(CameraError::InvalidField { path: p, reason: r }) => {
                    assert_eq!((p, r.as_str()), (path, reason));
                }
                other => panic!("{path}: expected InvalidField, got {other:?}"),
            }
        }
    }

    #[test]
    fn rejects_unknown_fields() {
        let unknown = BASE.replace("\"near\"", "\"near_m\"");
        let err = serde_json::from_str::<CameraJson>(&unknown).unwrap_err();
        assert!(err.to_string().contains("unknown field `near_m`"), "{err}");
        let k4 = BASE.replace("\"k3\"", "\"k4\"");
        assert!(serde_json::from_str::<CameraJson>(&k4).is_err());
    }
}
