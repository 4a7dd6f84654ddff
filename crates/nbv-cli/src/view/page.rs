//! The HTML page: the template (`assets/view/page.html`) with its stylesheet, script, the
//! vendored three.js (`assets/three/`, see `scripts/build-threejs.sh`) and the page data
//! pasted in, so that the page is one file that opens offline.

use super::data::PageData;
use crate::CliError;

/// The page's skeleton, with `{{NAME}}` slots.
const TEMPLATE: &str = include_str!("../../assets/view/page.html");
/// The page's stylesheet.
const STYLE: &str = include_str!("../../assets/view/view.css");
/// The page's script: draws [`PageData`] with three.js.
const SCRIPT: &str = include_str!("../../assets/view/view.js");
/// three.js's core (vendored, unchanged).
const THREE_CORE: &str = include_str!("../../assets/three/three.core.min.js");
/// three.js's WebGL renderer module (vendored, unchanged).
const THREE_MODULE: &str = include_str!("../../assets/three/three.module.min.js");
/// three.js's OrbitControls addon (vendored, unchanged).
const THREE_ORBIT: &str = include_str!("../../assets/three/OrbitControls.js");

/// The vendored three.js version (`scripts/build-threejs.sh` pins it).
pub(crate) const THREE_VERSION: &str = "0.185.1";

/// Serialises `data` for a `<script type="application/json">` block: `<`, `>` and `&`
/// become `\u003c`, `\u003e` and `\u0026` (they can only occur inside JSON strings, where
/// the escapes mean the same), so no id can end the block or open a comment.
pub(crate) fn data_json(data: &PageData) -> Result<String, CliError> {
    let text = serde_json::to_string(data)
        .map_err(|e| CliError::bare(format!("cannot serialise the page data: {e}")))?;
    Ok(text
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026"))
}

/// The page: the template with each slot filled, in one pass (filled text is not
/// scanned for slots again).
pub(crate) fn render(data: &PageData) -> Result<String, CliError> {
    let json = data_json(data)?;
    let slot = |name: &str| -> Option<&str> {
        Some(match name {
            "STYLE" => STYLE,
            "SCRIPT" => SCRIPT,
            "THREE_CORE" => THREE_CORE,
            "THREE_MODULE" => THREE_MODULE,
            "THREE_ORBIT" => THREE_ORBIT,
            "THREE_VERSION" => THREE_VERSION,
            "DATA" => json.as_str(),
            _ => return None,
        })
    };
    let mut out = String::with_capacity(
        TEMPLATE.len()
            + STYLE.len()
            + SCRIPT.len()
            + THREE_CORE.len()
            + THREE_MODULE.len()
            + THREE_ORBIT.len()
            + json.len(),
    );
    let mut rest = TEMPLATE;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let after = &rest[start + 2..];
        match after
            .find("}}")
            .and_then(|end| slot(&after[..end]).map(|text| (end, text)))
        {
            Some((end, text)) => {
                out.push_str(text);
                rest = &after[end + 2..];
            }
            None => {
                out.push_str("{{");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_vendored_script_can_end_its_block() {
        for (name, text) in [
            ("core", THREE_CORE),
            ("module", THREE_MODULE),
            ("orbit", THREE_ORBIT),
            ("view.js", SCRIPT),
        ] {
            assert!(!text.to_ascii_lowercase().contains("</script"), "{name}");
        }
        // The loader in view.js rewrites these specifiers.
        assert!(THREE_MODULE.contains("from\"./three.core.min.js\""));
        assert_eq!(THREE_ORBIT.matches("from 'three'").count(), 1);
        assert!(THREE_CORE.contains(&format!(
            "\"{}\"",
            THREE_VERSION.split('.').nth(1).unwrap_or("")
        )));
    }

    #[test]
    fn every_slot_of_the_template_is_known() {
        let mut rest = TEMPLATE;
        let mut names = Vec::new();
        while let Some(start) = rest.find("{{") {
            let after = &rest[start + 2..];
            let end = after.find("}}").unwrap();
            names.push(&after[..end]);
            rest = &after[end + 2..];
        }
        names.sort_unstable();
        assert_eq!(
            names,
            [
                "DATA",
                "SCRIPT",
                "STYLE",
                "THREE_CORE",
                "THREE_MODULE",
                "THREE_ORBIT",
                "THREE_VERSION"
            ]
        );
    }
}
