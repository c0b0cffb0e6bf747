//! Colour arithmetic shared by the light table and the environment map.

use glam::Vec3;

/// Luminance of linear Rec.709 RGB (the estimators' target function is luminance).
pub fn luminance(rgb: Vec3) -> f32 {
    0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z
}
