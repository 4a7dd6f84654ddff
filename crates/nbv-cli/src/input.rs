//! Reading scenes from files or stdin, writing to stdout or files.

use std::io::{Read, Write};
use std::path::Path;

use nbv_scene::scene::Scene;

use super::CliError;

/// The name used for stdin in messages.
const STDIN_NAME: &str = "<stdin>";

/// Reads and validates a scene; `-` is stdin. Returns the display name too. The
/// scene's warnings ([`Scene::warnings`]) go to stderr as `nbv: warning: FILE: ...`.
/// File references in the scene (a version-2 `viewpoints` file) resolve against
/// the scene file's folder, or the working directory for stdin.
pub(crate) fn read_scene(path: &Path) -> Result<(String, Scene), CliError> {
    let base_dir = match path.parent() {
        _ if path.as_os_str() == "-" => Path::new("."),
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let (name, text) = if path.as_os_str() == "-" {
        let mut text = String::new();
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| CliError::new(STDIN_NAME, format!("cannot read: {e}")))?;
        (STDIN_NAME.to_owned(), text)
    } else {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::new(name.clone(), format!("cannot read: {e}")))?;
        (name, text)
    };
    let scene =
        Scene::from_json_str_in(&text, base_dir).map_err(|e| CliError::new(name.clone(), e))?;
    // Accepted but suspicious (a mesh size that suggests a mm/m slip): say so, once.
    for warning in scene.warnings() {
        eprintln!("nbv: warning: {name}: {warning}");
    }
    Ok((name, scene))
}

/// Writes `text` to stdout; a closed pipe (e.g. `| head`) is not an error.
pub(crate) fn write_stdout(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::new("<stdout>", format!("cannot write: {e}"))),
    }
}

/// Writes `text` to `path`, or to stdout when `path` is `None` or `-`.
pub(crate) fn write_output(path: Option<&Path>, text: &str) -> Result<(), CliError> {
    match path {
        Some(p) if p.as_os_str() != "-" => std::fs::write(p, text)
            .map_err(|e| CliError::new(p.display().to_string(), format!("cannot write: {e}"))),
        _ => write_stdout(text),
    }
}
