use nalgebra::Vector2;

use crate::CameraError;

/// Pinhole intrinsics of an OpenCV-optical camera (x right, y down, z forward).
///
/// A normalized image point $(x_n, y_n)$ maps to the pixel
/// $u = f_x x_n + c_x$, $v = f_y y_n + c_y$.
///
/// **Pixel convention** (OpenCV's; the one place the project states it, issue #12):
/// integer pixel coordinates are pixel *centres*. The top-left pixel's centre is
/// $(0, 0)$ and its top-left corner $(-\tfrac12, -\tfrac12)$, so the image of width $w$
/// and height $h$ covers $-\tfrac12 \le u < w - \tfrac12$ and
/// $-\tfrac12 \le v < h - \tfrac12$, and a pixel is in the image exactly then
/// ([`contains`](Self::contains), [`kernel::in_image`](crate::kernel::in_image)). Its
/// centre is $((w - 1) / 2, (h - 1) / 2)$. Formats whose top-left pixel centre is
/// $(\tfrac12, \tfrac12)$ (COLMAP, nerfstudio) shift the principal point by
/// $-\tfrac12$ px on reading.
///
/// Files write intrinsics as [`json::IntrinsicsJson`](crate::json::IntrinsicsJson).
///
/// ```
/// use approx::assert_relative_eq;
/// use camera::PinholeIntrinsics;
/// let k = PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?;
/// assert_relative_eq!(k.fy(), 510.0);
/// assert_eq!(k.width(), 640);
/// # Ok::<(), camera::CameraError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeIntrinsics {
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    width: u32,
    height: u32,
}

pub(crate) fn check_finite(field: &'static str, value: f64) -> Result<f64, CameraError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CameraError::NonFinite { field, value })
    }
}

pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<f64, CameraError> {
    check_finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(CameraError::NotPositive { field, value })
    }
}

impl PinholeIntrinsics {
    /// Validates and builds intrinsics: focal lengths (pixels) positive and
    /// finite, principal point (pixels) finite, image size at least 1x1.
    ///
    /// ```
    /// use camera::{CameraError, PinholeIntrinsics};
    /// assert!(matches!(
    ///     PinholeIntrinsics::try_new(-1.0, 500.0, 320.0, 240.0, 640, 480),
    ///     Err(CameraError::NotPositive { field: "fx", .. })
    /// ));
    /// let k = PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?;
    /// approx::assert_relative_eq!(k.cx(), 320.0);
    /// # Ok::<(), CameraError>(())
    /// ```
    pub fn try_new(
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        width: u32,
        height: u32,
    ) -> Result<Self, CameraError> {
        check_positive("fx", fx)?;
        check_positive("fy", fy)?;
        check_finite("cx", cx)?;
        check_finite("cy", cy)?;
        if width == 0 {
            return Err(CameraError::EmptyImage { field: "width" });
        }
        if height == 0 {
            return Err(CameraError::EmptyImage { field: "height" });
        }
        Ok(Self {
            fx,
            fy,
            cx,
            cy,
            width,
            height,
        })
    }

    /// Horizontal focal length, pixels.
    ///
    /// ```
    /// let k = camera::PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?;
    /// approx::assert_relative_eq!(k.fx(), 500.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn fx(&self) -> f64 {
        self.fx
    }

    /// Vertical focal length, pixels.
    ///
    /// ```
    /// let k = camera::PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?;
    /// approx::assert_relative_eq!(k.fy(), 510.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn fy(&self) -> f64 {
        self.fy
    }

    /// Principal point column, pixels.
    ///
    /// ```
    /// let k = camera::PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?;
    /// approx::assert_relative_eq!(k.cx(), 320.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn cx(&self) -> f64 {
        self.cx
    }

    /// Principal point row, pixels.
    ///
    /// ```
    /// let k = camera::PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?;
    /// approx::assert_relative_eq!(k.cy(), 240.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn cy(&self) -> f64 {
        self.cy
    }

    /// Image width, pixels.
    ///
    /// ```
    /// let k = camera::PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?;
    /// assert_eq!(k.width(), 640);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height, pixels.
    ///
    /// ```
    /// let k = camera::PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?;
    /// assert_eq!(k.height(), 480);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixel of a (distorted) normalized image point: $(f_x x + c_x, f_y y + c_y)$.
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// let k = camera::PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?;
    /// let uv = k.pixel_from_normalized(&Vector2::new(0.1, -0.2));
    /// approx::assert_relative_eq!(uv.as_slice(), Vector2::new(370.0, 138.0).as_slice());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline]
    pub fn pixel_from_normalized(&self, xy: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(
            crate::kernel::pixel(self.fx, self.cx, xy.x),
            crate::kernel::pixel(self.fy, self.cy, xy.y),
        )
    }

    /// The (distorted) normalized image point of a pixel, the inverse of
    /// [`pixel_from_normalized`](Self::pixel_from_normalized):
    /// $((u - c_x) / f_x, (v - c_y) / f_y)$. Drawing a camera's field of view uses it on
    /// the image's outer corners, $(-\tfrac12, -\tfrac12)$ to $(w - \tfrac12, h - \tfrac12)$
    /// (the [pixel convention](Self)).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// let k = camera::PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?;
    /// let xy = k.normalized_from_pixel(&Vector2::new(370.0, 138.0));
    /// approx::assert_relative_eq!(xy.as_slice(), Vector2::new(0.1, -0.2).as_slice(), epsilon = 1e-15);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline]
    pub fn normalized_from_pixel(&self, uv: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new((uv.x - self.cx) / self.fx, (uv.y - self.cy) / self.fy)
    }

    /// Whether a pixel lies in the image,
    /// $[-\tfrac12, w - \tfrac12) \times [-\tfrac12, h - \tfrac12)$ (the
    /// [pixel convention](Self)).
    ///
    /// ```
    /// use nalgebra::Vector2;
    /// let k = camera::PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?;
    /// assert!(k.contains(&Vector2::new(-0.5, 479.4)));
    /// assert!(!k.contains(&Vector2::new(639.5, 10.0)));
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    #[inline]
    pub fn contains(&self, uv: &Vector2<f64>) -> bool {
        crate::kernel::in_image(uv.x, uv.y, f64::from(self.width), f64::from(self.height))
    }
}
