use crate::CameraError;
use crate::intrinsics::check_positive;

/// Isotropic pixel noise of the measurement model $z = \pi(x) + v$,
/// $v \sim \mathcal{N}(0, \sigma^2 I_2)$, with $\sigma$ in pixels.
///
/// Files write it as `pixel_sigma` of [`json::CameraJson`](crate::json::CameraJson).
///
/// ```
/// use approx::assert_relative_eq;
/// let noise = camera::PixelNoise::try_new(0.5)?;
/// assert_relative_eq!(noise.sigma_px(), 0.5);
/// assert_relative_eq!(noise.inverse_variance(), 4.0);
/// assert!(camera::PixelNoise::try_new(0.0).is_err());
/// # Ok::<(), camera::CameraError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelNoise {
    sigma_px: f64,
}

impl PixelNoise {
    /// Validates $\sigma$ (pixels): positive and finite.
    ///
    /// ```
    /// let noise = camera::PixelNoise::try_new(2.0)?;
    /// approx::assert_relative_eq!(noise.inverse_variance(), 0.25);
    /// assert!(camera::PixelNoise::try_new(f64::NAN).is_err());
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn try_new(sigma_px: f64) -> Result<Self, CameraError> {
        check_positive("sigma_px", sigma_px)?;
        Ok(Self { sigma_px })
    }

    /// The standard deviation, pixels.
    ///
    /// ```
    /// approx::assert_relative_eq!(camera::PixelNoise::try_new(1.5)?.sigma_px(), 1.5);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn sigma_px(&self) -> f64 {
        self.sigma_px
    }

    /// $1 / \sigma^2$, per square pixel.
    ///
    /// ```
    /// approx::assert_relative_eq!(camera::PixelNoise::try_new(0.5)?.inverse_variance(), 4.0);
    /// # Ok::<(), camera::CameraError>(())
    /// ```
    pub fn inverse_variance(&self) -> f64 {
        1.0 / (self.sigma_px * self.sigma_px)
    }
}
