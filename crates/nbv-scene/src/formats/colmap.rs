//! COLMAP sparse models: `cameras.txt`/`images.txt` and `cameras.bin`/`images.bin`,
//! read into a viewpoint set and written from one.
//!
//! Conventions, each converted explicitly:
//! - an image's pose is **world → camera** (`x_cam = R x_world + t`, quaternion
//!   `QW QX QY QZ`), so `T_world_camera` is its inverse; COLMAP's camera axes are
//!   OpenCV's (x right, y down, z forward), so no axis change;
//! - COLMAP puts the top-left pixel's centre at (0.5, 0.5), OpenCV at (0, 0): the
//!   principal point moves by −0.5 px on reading and +0.5 px on writing;
//! - camera models map onto Brown–Conrady where they can: `SIMPLE_PINHOLE`
//!   (f, cx, cy), `PINHOLE` (fx, fy, cx, cy), `SIMPLE_RADIAL` (f, cx, cy, k),
//!   `RADIAL` (f, cx, cy, k1, k2), `OPENCV` (fx, fy, cx, cy, k1, k2, p1, p2) and
//!   `FULL_OPENCV` (… k3, k4, k5, k6) when its rational terms k4 = k5 = k6 = 0.
//!   Other models (fisheye, FOV, thin prism) are refused by name.
//!
//! A viewpoint set has one camera, so images on cameras with different
//! intrinsics are refused with the ids of two that differ. Candidate ids are the
//! image names, in image-id order. Binary files are preferred when both forms
//! exist, as COLMAP does.
//!
//! ```
//! use nbv_scene::formats::colmap;
//! let cameras = "# comment\n1 PINHOLE 640 480 500 500 320.5 240.5\n";
//! let images = "1 1 0 0 0 0 0 0 1 a.png\n\n";
//! let model = colmap::Model {
//!     cameras: colmap::parse_cameras_txt(cameras, "cameras.txt")?,
//!     images: colmap::parse_images_txt(images, "images.txt")?,
//! };
//! let set = model.to_viewpoint_set(1.0)?;
//! approx::assert_relative_eq!(set.camera.model.intrinsics().cx(), 320.0);
//! assert_eq!(set.candidates[0].id, "a.png");
//! # Ok::<(), nbv_scene::SceneError>(())
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use camera::Distortion;
use camera::json::{CameraJson, DistortionJson, IntrinsicsJson};
use nalgebra::{Quaternion, Vector3};
use pose_belief::{Se3, So3};

use crate::SceneError;
use crate::scene::check::{camera_error, field};
use crate::scene::{SceneCamera, SceneCandidate};
use crate::viewpoint_set::ViewpointSet;

/// COLMAP's pixel-centre offset: its top-left pixel centre is (0.5, 0.5).
pub const COLMAP_PIXEL_CENTRE_OFFSET_PX: f64 = 0.5;

/// Quaternions in COLMAP files are normalised by COLMAP; this much deviation
/// from unit norm (float text rounding) is accepted and renormalised.
const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;

/// One camera of `cameras.txt` / `cameras.bin`, as COLMAP writes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    /// The model's name (`PINHOLE`, `OPENCV`, ...).
    pub model: String,
    /// Image width, px.
    pub width: u64,
    /// Image height, px.
    pub height: u64,
    /// The model's parameters in COLMAP's order and pixel convention.
    pub params: Vec<f64>,
}

/// One registered image of `images.txt` / `images.bin`.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// COLMAP's image id.
    pub image_id: u32,
    /// `cam_from_world` rotation, `[w, x, y, z]`.
    pub q_camera_world: [f64; 4],
    /// `cam_from_world` translation, metres (or the model's units).
    pub t_camera_world: [f64; 3],
    /// The camera it was taken with.
    pub camera_id: u32,
    /// The image file name; the candidate's id.
    pub name: String,
}

/// A sparse model's cameras (by id) and images.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Model {
    /// Cameras by id.
    pub cameras: BTreeMap<u32, Camera>,
    /// Images, in file order.
    pub images: Vec<Image>,
}

/// The model name of COLMAP's numeric model id (binary files), or `None`.
fn model_name(id: i32) -> Option<&'static str> {
    Some(match id {
        0 => "SIMPLE_PINHOLE",
        1 => "PINHOLE",
        2 => "SIMPLE_RADIAL",
        3 => "RADIAL",
        4 => "OPENCV",
        5 => "OPENCV_FISHEYE",
        6 => "FULL_OPENCV",
        7 => "FOV",
        8 => "SIMPLE_RADIAL_FISHEYE",
        9 => "RADIAL_FISHEYE",
        10 => "THIN_PRISM_FISHEYE",
        _ => return None,
    })
}

/// The number of parameters of the models this reader maps, or `None`.
fn param_count(model: &str) -> Option<usize> {
    Some(match model {
        "SIMPLE_PINHOLE" => 3,
        "PINHOLE" => 4,
        "SIMPLE_RADIAL" => 4,
        "RADIAL" => 5,
        "OPENCV" => 8,
        "FULL_OPENCV" => 12,
        _ => return None,
    })
}

fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()))
}

fn number<T: std::str::FromStr>(
    token: Option<&str>,
    at: &str,
    what: &str,
) -> Result<T, SceneError> {
    let token = token.ok_or_else(|| field(at, format!("missing {what}")))?;
    token
        .parse()
        .map_err(|_| field(at, format!("{what} is not a number: {token:?}")))
}

/// Parses `cameras.txt` (`CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]` per line, `#`
/// comments); `file` names it in errors (`cameras.txt:4: ...`).
///
/// ```
/// let cams = nbv_scene::formats::colmap::parse_cameras_txt("2 SIMPLE_PINHOLE 100 50 80 50 25\n", "cameras.txt")?;
/// assert_eq!(cams[&2].params, [80.0, 50.0, 25.0]);
/// assert!(nbv_scene::formats::colmap::parse_cameras_txt("2 PINHOLE 100 50 80\n", "cameras.txt").is_err());
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_cameras_txt(text: &str, file: &str) -> Result<BTreeMap<u32, Camera>, SceneError> {
    let mut cameras = BTreeMap::new();
    for (n, line) in lines(text) {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let at = format!("{file}:{n}");
        let mut tokens = line.split_whitespace();
        let id: u32 = number(tokens.next(), &at, "CAMERA_ID")?;
        let model = tokens
            .next()
            .ok_or_else(|| field(&at, "missing MODEL"))?
            .to_owned();
        let width = number(tokens.next(), &at, "WIDTH")?;
        let height = number(tokens.next(), &at, "HEIGHT")?;
        let params = tokens
            .map(|t| number(Some(t), &at, "a parameter").and_then(|v| finite_param(v, &at)))
            .collect::<Result<Vec<f64>, _>>()?;
        let camera = Camera {
            model,
            width,
            height,
            params,
        };
        check_params(&camera, &at)?;
        if cameras.insert(id, camera).is_some() {
            return Err(field(at, format!("camera {id} listed twice")));
        }
    }
    Ok(cameras)
}

/// A camera parameter, refused unless finite (COLMAP never writes NaN or infinity;
/// such a value is a corrupt file, and would become NaN intrinsics).
fn finite_param(value: f64, at: &str) -> Result<f64, SceneError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(field(at, format!("a parameter is not finite ({value})")))
    }
}

fn check_params(camera: &Camera, at: &str) -> Result<(), SceneError> {
    if let Some(count) = param_count(&camera.model)
        && camera.params.len() != count
    {
        return Err(field(
            at,
            format!(
                "{} has {count} parameters, found {}",
                camera.model,
                camera.params.len()
            ),
        ));
    }
    Ok(())
}

/// Parses `images.txt`: two lines per image, `IMAGE_ID QW QX QY QZ TX TY TZ
/// CAMERA_ID NAME`, then the 2D points (ignored; possibly empty).
///
/// ```
/// let images = nbv_scene::formats::colmap::parse_images_txt(
///     "# two lines per image\n7 1 0 0 0 0.5 0 0 1 left.png\n10 20 -1\n", "images.txt")?;
/// assert_eq!((images[0].image_id, images[0].name.as_str()), (7, "left.png"));
/// assert_eq!(images[0].t_camera_world, [0.5, 0.0, 0.0]);
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_images_txt(text: &str, file: &str) -> Result<Vec<Image>, SceneError> {
    let mut images = Vec::new();
    // Comments are skipped; every other line alternates pose line, points line
    // (an empty line when the image has no points).
    let mut expect_pose = true;
    for (n, line) in text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end())) {
        if line.trim_start().starts_with('#') {
            continue;
        }
        if !expect_pose {
            expect_pose = true;
            continue;
        }
        if line.trim().is_empty() {
            continue;
        }
        let at = format!("{file}:{n}");
        let mut tokens = line.split_whitespace();
        let image_id = number(tokens.next(), &at, "IMAGE_ID")?;
        let mut q = [0.0; 4];
        for (k, name) in ["QW", "QX", "QY", "QZ"].iter().enumerate() {
            q[k] = number(tokens.next(), &at, name)?;
        }
        let mut t = [0.0; 3];
        for (k, name) in ["TX", "TY", "TZ"].iter().enumerate() {
            t[k] = number(tokens.next(), &at, name)?;
        }
        let camera_id = number(tokens.next(), &at, "CAMERA_ID")?;
        // Names may contain spaces: the rest of the line.
        let name = tokens.collect::<Vec<_>>().join(" ");
        if name.is_empty() {
            return Err(field(at, "missing NAME"));
        }
        images.push(Image {
            image_id,
            q_camera_world: q,
            t_camera_world: t,
            camera_id,
            name,
        });
        expect_pose = false;
    }
    Ok(images)
}

/// A little-endian reader over a byte slice that names the file and offset on
/// truncation.
struct Bytes<'a> {
    data: &'a [u8],
    offset: usize,
    file: &'a str,
}

impl<'a> Bytes<'a> {
    fn take<const N: usize>(&mut self, what: &str) -> Result<[u8; N], SceneError> {
        let end = self.offset.checked_add(N).filter(|&e| e <= self.data.len());
        let Some(end) = end else {
            return Err(field(
                format!("{}@{}", self.file, self.offset),
                format!(
                    "truncated: {what} needs {N} bytes, {} left",
                    self.data.len() - self.offset
                ),
            ));
        };
        let mut out = [0; N];
        out.copy_from_slice(&self.data[self.offset..end]);
        self.offset = end;
        Ok(out)
    }
    fn u64(&mut self, what: &str) -> Result<u64, SceneError> {
        self.take::<8>(what).map(u64::from_le_bytes)
    }
    fn i32(&mut self, what: &str) -> Result<i32, SceneError> {
        self.take::<4>(what).map(i32::from_le_bytes)
    }
    fn u32(&mut self, what: &str) -> Result<u32, SceneError> {
        self.take::<4>(what).map(u32::from_le_bytes)
    }
    fn f64(&mut self, what: &str) -> Result<f64, SceneError> {
        self.take::<8>(what).map(f64::from_le_bytes)
    }
    fn at(&self) -> String {
        format!("{}@{}", self.file, self.offset)
    }
    /// A count that must fit in what is left, `min_bytes` each.
    fn count(&mut self, what: &str, min_bytes: usize) -> Result<usize, SceneError> {
        let at = self.at();
        let n = self.u64(what)?;
        let left = (self.data.len() - self.offset) as u64;
        if n.saturating_mul(min_bytes as u64) > left {
            return Err(field(
                at,
                format!("{what} {n} does not fit in the {left} bytes left"),
            ));
        }
        usize::try_from(n).map_err(|_| field(at, format!("{what} {n} is too large")))
    }
}

/// Parses `cameras.bin` (COLMAP's little-endian layout: `u64` count, then per
/// camera `i32` id, `i32` model id, `u64` width, `u64` height, `f64` params).
///
/// ```
/// let mut bytes = 1u64.to_le_bytes().to_vec();
/// bytes.extend(3i32.to_le_bytes());
/// bytes.extend(0i32.to_le_bytes()); // SIMPLE_PINHOLE
/// bytes.extend(64u64.to_le_bytes());
/// bytes.extend(48u64.to_le_bytes());
/// for p in [50.0f64, 32.0, 24.0] { bytes.extend(p.to_le_bytes()); }
/// let cams = nbv_scene::formats::colmap::parse_cameras_bin(&bytes, "cameras.bin")?;
/// assert_eq!(cams[&3].model, "SIMPLE_PINHOLE");
/// assert!(nbv_scene::formats::colmap::parse_cameras_bin(&bytes[..30], "cameras.bin").is_err());
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_cameras_bin(data: &[u8], file: &str) -> Result<BTreeMap<u32, Camera>, SceneError> {
    let mut b = Bytes {
        data,
        offset: 0,
        file,
    };
    let n = b.count("camera count", 24)?;
    let mut cameras = BTreeMap::new();
    for _ in 0..n {
        let at = b.at();
        let id = b.u32("camera id")?;
        let model_id = b.i32("model id")?;
        let model = model_name(model_id)
            .ok_or_else(|| field(&at, format!("unknown camera model id {model_id}")))?;
        let width = b.u64("width")?;
        let height = b.u64("height")?;
        let count = param_count(model).ok_or_else(|| {
            field(
                &at,
                format!("camera model {model} does not map onto Brown–Conrady"),
            )
        })?;
        let params = (0..count)
            .map(|_| {
                let at = b.at();
                b.f64("a parameter").and_then(|v| finite_param(v, &at))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let camera = Camera {
            model: model.to_owned(),
            width,
            height,
            params,
        };
        if cameras.insert(id, camera).is_some() {
            return Err(field(at, format!("camera {id} listed twice")));
        }
    }
    Ok(cameras)
}

/// Parses `images.bin` (`u64` count, then per image `i32` id, 4 `f64` quaternion
/// `w x y z`, 3 `f64` translation, `i32` camera id, a NUL-terminated name, `u64`
/// point count and 24 bytes per point, skipped).
///
/// ```
/// let mut bytes = 1u64.to_le_bytes().to_vec();
/// bytes.extend(5i32.to_le_bytes());
/// for v in [1.0f64, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0] { bytes.extend(v.to_le_bytes()); }
/// bytes.extend(1i32.to_le_bytes());
/// bytes.extend(b"x.png\0");
/// bytes.extend(0u64.to_le_bytes());
/// let images = nbv_scene::formats::colmap::parse_images_bin(&bytes, "images.bin")?;
/// assert_eq!((images[0].image_id, images[0].t_camera_world[2]), (5, 2.0));
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn parse_images_bin(data: &[u8], file: &str) -> Result<Vec<Image>, SceneError> {
    let mut b = Bytes {
        data,
        offset: 0,
        file,
    };
    let n = b.count("image count", 64 + 1 + 8)?;
    let mut images = Vec::with_capacity(n);
    for _ in 0..n {
        let image_id = b.u32("image id")?;
        let mut q = [0.0; 4];
        for v in &mut q {
            *v = b.f64("quaternion")?;
        }
        let mut t = [0.0; 3];
        for v in &mut t {
            *v = b.f64("translation")?;
        }
        let camera_id = b.u32("camera id")?;
        let at = b.at();
        let rest = &data[b.offset..];
        let len = rest
            .iter()
            .position(|&c| c == 0)
            .ok_or_else(|| field(&at, "image name has no terminating NUL"))?;
        let name = std::str::from_utf8(&rest[..len])
            .map_err(|_| field(&at, "image name is not UTF-8"))?
            .to_owned();
        b.offset += len + 1;
        let points = b.count("2D point count", 24)?;
        b.offset += points * 24;
        images.push(Image {
            image_id,
            q_camera_world: q,
            t_camera_world: t,
            camera_id,
            name,
        });
    }
    Ok(images)
}

impl Camera {
    /// The camera in the project's shape, principal point moved into OpenCV's
    /// pixel convention. `at` names the camera in errors.
    ///
    /// ```
    /// let cam = nbv_scene::formats::colmap::Camera {
    ///     model: "SIMPLE_RADIAL".into(), width: 640, height: 480, params: vec![500.0, 320.5, 240.5, -0.05],
    /// };
    /// let json = cam.to_camera_json(1.0, "camera 1")?;
    /// assert_eq!((json.intrinsics.fx, json.intrinsics.fy, json.intrinsics.cx), (500.0, 500.0, 320.0));
    /// assert_eq!(json.distortion.and_then(|d| d.k1), Some(-0.05));
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn to_camera_json(&self, pixel_sigma_px: f64, at: &str) -> Result<CameraJson, SceneError> {
        let p = &self.params;
        let count = param_count(&self.model).ok_or_else(|| {
            field(
                at,
                format!(
                    "camera model {} does not map onto Brown–Conrady (supported: SIMPLE_PINHOLE, \
                     PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV)",
                    self.model
                ),
            )
        })?;
        if p.len() != count {
            return Err(field(
                at,
                format!("{} has {count} parameters, found {}", self.model, p.len()),
            ));
        }
        // (fx, fy, cx, cy, [k1, k2, p1, p2, k3])
        let (fx, fy, cx, cy, d) = match self.model.as_str() {
            "SIMPLE_PINHOLE" => (p[0], p[0], p[1], p[2], None),
            "PINHOLE" => (p[0], p[1], p[2], p[3], None),
            "SIMPLE_RADIAL" => (p[0], p[0], p[1], p[2], Some([p[3], 0.0, 0.0, 0.0, 0.0])),
            "RADIAL" => (p[0], p[0], p[1], p[2], Some([p[3], p[4], 0.0, 0.0, 0.0])),
            "OPENCV" => (p[0], p[1], p[2], p[3], Some([p[4], p[5], p[6], p[7], 0.0])),
            _ => {
                // FULL_OPENCV: k1 k2 p1 p2 k3 k4 k5 k6, rational when k4..k6 ≠ 0.
                if p[9..12].iter().any(|&k| k != 0.0) {
                    return Err(field(
                        at,
                        format!(
                            "FULL_OPENCV with rational terms k4, k5, k6 = {}, {}, {} does not map \
                             onto Brown–Conrady",
                            p[9], p[10], p[11]
                        ),
                    ));
                }
                (p[0], p[1], p[2], p[3], Some([p[4], p[5], p[6], p[7], p[8]]))
            }
        };
        let size = |v: u64, what: &str| {
            u32::try_from(v).map_err(|_| field(at, format!("{what} {v} is too large")))
        };
        Ok(CameraJson {
            intrinsics: IntrinsicsJson {
                fx,
                fy,
                cx: cx - COLMAP_PIXEL_CENTRE_OFFSET_PX,
                cy: cy - COLMAP_PIXEL_CENTRE_OFFSET_PX,
                width: size(self.width, "width")?,
                height: size(self.height, "height")?,
            },
            pixel_sigma: pixel_sigma_px,
            near: None,
            distortion: d.map(|[k1, k2, p1, p2, k3]| DistortionJson {
                k1: Some(k1),
                k2: Some(k2),
                p1: Some(p1),
                p2: Some(p2),
                k3: Some(k3),
            }),
        })
    }
}

impl Image {
    /// `T_world_camera`: the inverse of the image's `cam_from_world`.
    ///
    /// ```
    /// let img = nbv_scene::formats::colmap::Image {
    ///     image_id: 1, q_camera_world: [1.0, 0.0, 0.0, 0.0], t_camera_world: [0.0, 0.0, 2.0],
    ///     camera_id: 1, name: "a.png".into(),
    /// };
    /// // x_cam = x_world + (0, 0, 2): the camera sits at world (0, 0, -2).
    /// assert_eq!(img.t_world_camera()?.translation().z, -2.0);
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn t_world_camera(&self) -> Result<Se3, SceneError> {
        let [w, x, y, z] = self.q_camera_world;
        let at = format!("image {} ({})", self.image_id, self.name);
        if !self
            .q_camera_world
            .iter()
            .chain(&self.t_camera_world)
            .all(|v| v.is_finite())
        {
            return Err(field(at, "pose is not finite"));
        }
        let r = So3::try_from_quaternion_within(
            &Quaternion::new(w, x, y, z),
            QUATERNION_NORM_TOLERANCE,
        )
        .map_err(|e| field(&at, e.to_string()))?;
        let t = Vector3::from(self.t_camera_world);
        Ok(Se3::from_parts(r, t).inverse())
    }
}

impl Model {
    /// Reads `cameras.bin` and `images.bin` from `dir`, or the `.txt` pair when
    /// the binary pair is absent (COLMAP's own preference).
    ///
    /// ```
    /// let err = nbv_scene::formats::colmap::Model::read_dir("no/such/model".as_ref()).unwrap_err();
    /// assert!(err.to_string().contains("neither cameras.bin nor cameras.txt"), "{err}");
    /// ```
    pub fn read_dir(dir: &Path) -> Result<Self, SceneError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path)
                .map_err(|e| field(path.display().to_string(), format!("cannot read: {e}")))
        };
        let display = |name: &str| dir.join(name).display().to_string();
        if dir.join("cameras.bin").is_file() {
            Ok(Self {
                cameras: parse_cameras_bin(&read("cameras.bin")?, &display("cameras.bin"))?,
                images: parse_images_bin(&read("images.bin")?, &display("images.bin"))?,
            })
        } else if dir.join("cameras.txt").is_file() {
            let text = |name: &str| -> Result<String, SceneError> {
                String::from_utf8(read(name)?).map_err(|_| field(display(name), "not UTF-8 text"))
            };
            Ok(Self {
                cameras: parse_cameras_txt(&text("cameras.txt")?, &display("cameras.txt"))?,
                images: parse_images_txt(&text("images.txt")?, &display("images.txt"))?,
            })
        } else {
            Err(field(
                dir.display().to_string(),
                "neither cameras.bin nor cameras.txt is there (is this a COLMAP sparse model folder?)",
            ))
        }
    }

    /// The model's images as a viewpoint set (ids: image names, in image-id
    /// order), with `pixel_sigma_px` as the pixel noise. All images must share
    /// one camera model.
    ///
    /// ```
    /// # let model = nbv_scene::formats::colmap::Model {
    /// #     cameras: nbv_scene::formats::colmap::parse_cameras_txt("1 PINHOLE 640 480 500 500 320.5 240.5\n2 PINHOLE 640 480 400 400 320.5 240.5\n", "c")?,
    /// #     images: nbv_scene::formats::colmap::parse_images_txt("1 1 0 0 0 0 0 0 1 a.png\n\n2 1 0 0 0 0 0 1 2 b.png\n\n", "i")?,
    /// # };
    /// let err = model.to_viewpoint_set(1.0).unwrap_err();
    /// assert!(err.to_string().contains("cameras 1 and 2 differ"), "{err}");
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn to_viewpoint_set(&self, pixel_sigma_px: f64) -> Result<ViewpointSet, SceneError> {
        let mut images: Vec<&Image> = self.images.iter().collect();
        if images.is_empty() {
            return Err(field("images", "no registered images"));
        }
        images.sort_by_key(|i| i.image_id);
        let mut camera: Option<(u32, SceneCamera)> = None;
        let mut candidates = Vec::with_capacity(images.len());
        let mut seen = std::collections::HashSet::new();
        for image in images {
            let at = format!("image {} ({})", image.image_id, image.name);
            let cam = self.cameras.get(&image.camera_id).ok_or_else(|| {
                field(&at, format!("camera {} is not in cameras", image.camera_id))
            })?;
            let json =
                cam.to_camera_json(pixel_sigma_px, &format!("camera {}", image.camera_id))?;
            let (model, noise) = json.to_camera().map_err(camera_error)?;
            let this = SceneCamera { model, noise };
            match &camera {
                None => camera = Some((image.camera_id, this)),
                Some((id, first)) if *first != this => {
                    return Err(field(
                        at,
                        format!(
                            "cameras {id} and {} differ; a viewpoint set has one camera \
                             (per-view cameras are planned for scene format version 2)",
                            image.camera_id
                        ),
                    ));
                }
                Some(_) => {}
            }
            if !seen.insert(image.name.as_str()) {
                return Err(field(
                    at,
                    format!("image name {:?} is used twice", image.name),
                ));
            }
            candidates.push(SceneCandidate {
                id: image.name.clone(),
                t_world_camera: image.t_world_camera()?,
            });
        }
        let (_, camera) = camera.ok_or_else(|| field("images", "no registered images"))?;
        Ok(ViewpointSet { camera, candidates })
    }
}

/// COLMAP's parameters for a camera of this project (`PINHOLE` without
/// distortion, `OPENCV` with Brown–Conrady; `k3` needs `FULL_OPENCV`), with the
/// principal point in COLMAP's pixel convention.
fn colmap_camera(camera: &camera::Camera) -> Camera {
    let k = camera.intrinsics();
    let (cx, cy) = (
        k.cx() + COLMAP_PIXEL_CENTRE_OFFSET_PX,
        k.cy() + COLMAP_PIXEL_CENTRE_OFFSET_PX,
    );
    let (model, params) = match camera.distortion() {
        Distortion::BrownConrady(b) if b.k3() != 0.0 => (
            "FULL_OPENCV",
            vec![
                k.fx(),
                k.fy(),
                cx,
                cy,
                b.k1(),
                b.k2(),
                b.p1(),
                b.p2(),
                b.k3(),
                0.0,
                0.0,
                0.0,
            ],
        ),
        Distortion::BrownConrady(b) => (
            "OPENCV",
            vec![k.fx(), k.fy(), cx, cy, b.k1(), b.k2(), b.p1(), b.p2()],
        ),
        // `Distortion` may grow; a model COLMAP cannot name is written undistorted.
        _ => ("PINHOLE", vec![k.fx(), k.fy(), cx, cy]),
    };
    Camera {
        model: model.to_owned(),
        width: u64::from(k.width()),
        height: u64::from(k.height()),
        params,
    }
}

/// Writes a viewpoint set as COLMAP `cameras.txt` and `images.txt` (camera 1,
/// images 1, 2, … in the set's order, no 2D points). Numbers are written with
/// Rust's shortest round-trip form, so reading them back is exact. An id that
/// COLMAP's line format cannot hold (a line break, or space at either end) is
/// an error naming it.
///
/// ```
/// # let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../../examples/scenes/demo.json"))?;
/// let set = nbv_scene::viewpoint_set::ViewpointSet { camera: scene.camera, candidates: scene.candidates.clone() };
/// let (cameras, images) = nbv_scene::formats::colmap::to_text(&set)?;
/// let back = nbv_scene::formats::colmap::Model {
///     cameras: nbv_scene::formats::colmap::parse_cameras_txt(&cameras, "cameras.txt")?,
///     images: nbv_scene::formats::colmap::parse_images_txt(&images, "images.txt")?,
/// }.to_viewpoint_set(scene.camera.noise.sigma_px())?;
/// assert_eq!(back.candidates.len(), set.candidates.len());
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn to_text(set: &ViewpointSet) -> Result<(String, String), SceneError> {
    for (i, c) in set.candidates.iter().enumerate() {
        if c.id.contains(['\n', '\r']) || c.id.trim() != c.id {
            return Err(field(
                format!("candidates[{i}].id"),
                format!(
                    "{:?} cannot be a COLMAP image name (line break, or space at an end)",
                    c.id
                ),
            ));
        }
    }
    let cam = colmap_camera(&set.camera.model);
    let params: Vec<String> = cam.params.iter().map(|p| format!("{p:?}")).collect();
    let cameras = format!(
        "# Camera list with one line of data per camera:\n\
         #   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n\
         # Number of cameras: 1\n\
         1 {} {} {} {}\n",
        cam.model,
        cam.width,
        cam.height,
        params.join(" ")
    );
    let mut images = format!(
        "# Image list with two lines of data per image:\n\
         #   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n\
         #   POINTS2D[] as (X, Y, POINT3D_ID)\n\
         # Number of images: {}, written by nbv\n",
        set.candidates.len()
    );
    for (i, c) in set.candidates.iter().enumerate() {
        let t_camera_world = c.t_world_camera.inverse();
        let [w, x, y, z] = t_camera_world.rotation().quaternion_wxyz();
        let t = t_camera_world.translation();
        images.push_str(&format!(
            "{} {w:?} {x:?} {y:?} {z:?} {:?} {:?} {:?} 1 {}\n\n",
            i + 1,
            t.x,
            t.y,
            t.z,
            c.id
        ));
    }
    Ok((cameras, images))
}
