use std::fmt;
use std::str::FromStr;

use crate::MeshError;

/// The length unit a mesh source is written in. Always given by the caller, never guessed:
/// BOP ships models in millimetres, FoundationPose and MegaPose take metres.
///
/// ```
/// use mesh::Unit;
/// assert_eq!("mm".parse::<Unit>()?, Unit::Millimetre);
/// assert_eq!(Unit::Millimetre.metres_per_unit(), 1e-3);
/// assert_eq!(Unit::Metre.to_string(), "m");
/// # Ok::<(), mesh::MeshError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Unit {
    /// Millimetres (`"mm"`).
    #[cfg_attr(feature = "serde", serde(rename = "mm"))]
    Millimetre,
    /// Metres (`"m"`).
    #[cfg_attr(feature = "serde", serde(rename = "m"))]
    Metre,
}

impl Unit {
    /// The factor from this unit to metres.
    ///
    /// ```
    /// assert_eq!(mesh::Unit::Metre.metres_per_unit(), 1.0);
    /// ```
    pub fn metres_per_unit(self) -> f64 {
        match self {
            Unit::Millimetre => 1e-3,
            Unit::Metre => 1.0,
        }
    }

    /// The symbol, `"mm"` or `"m"`, as in files and on the command line.
    ///
    /// ```
    /// assert_eq!(mesh::Unit::Millimetre.symbol(), "mm");
    /// ```
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Millimetre => "mm",
            Unit::Metre => "m",
        }
    }
}

impl fmt::Display for Unit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

impl FromStr for Unit {
    type Err = MeshError;

    fn from_str(text: &str) -> Result<Self, MeshError> {
        match text {
            "mm" => Ok(Unit::Millimetre),
            "m" => Ok(Unit::Metre),
            _ => Err(MeshError::UnknownUnit {
                text: text.to_owned(),
            }),
        }
    }
}
