//! How the loader's messages name what they are about: a mesh, a URI, a validation failure.
//! Apart from the container and the usage scan, which both word their errors with these,
//! so that neither imports the other.

use crate::error::SceneError;

/// A glTF validation failure as one error: its first few messages, each with the JSON path
/// it is at, and how many more there are.
pub(super) fn validation_message(error: gltf::Error) -> SceneError {
    match error {
        gltf::Error::Validation(errors) => {
            const SHOWN: usize = 8;
            let mut text: Vec<String> = errors
                .iter()
                .take(SHOWN)
                .map(|(path, error)| format!("{path}: {error}"))
                .collect();
            if errors.len() > SHOWN {
                text.push(format!("and {} more", errors.len() - SHOWN));
            }
            SceneError::Invalid(text.join("; "))
        }
        other => SceneError::Invalid(other.to_string()),
    }
}

/// How an error names mesh `index`: by its name too where it has one.
pub(super) fn mesh_label(index: usize, name: Option<&str>) -> String {
    match name {
        Some(name) => format!("mesh {index} \"{name}\""),
        None => format!("mesh {index}"),
    }
}

/// A data: URI is shown by its first characters only.
pub(super) fn display_uri(uri: &str) -> String {
    const SHOWN: usize = 48;
    if uri.len() > SHOWN && uri.starts_with("data:") {
        let cut = (0..=SHOWN)
            .rev()
            .find(|&i| uri.is_char_boundary(i))
            .unwrap_or(0);
        format!("{}...", &uri[..cut])
    } else {
        uri.to_string()
    }
}
