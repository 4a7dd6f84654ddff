//! Flags that several commands share.

use super::CliError;

/// `--lambda`: validated as the scene's `lambda` is ([`nbv::cost::validate_lambda`]).
pub(crate) fn lambda_override(lambda: Option<f64>) -> Result<Option<f64>, CliError> {
    if let Some(value) = lambda {
        nbv::cost::validate_lambda(value).map_err(|e| CliError::flag("--lambda", e))?;
    }
    Ok(lambda)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambda_is_checked_like_the_scene_s() {
        assert_eq!(lambda_override(None).unwrap(), None);
        assert_eq!(lambda_override(Some(0.5)).unwrap(), Some(0.5));
        assert!(lambda_override(Some(-1.0)).is_err());
        assert!(lambda_override(Some(f64::NAN)).is_err());
    }
}
