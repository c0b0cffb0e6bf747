//! Reuse across frames (docs/ESTIMATORS.md, "Reuse across frames"): what a renderer keeps of
//! its previous render for the next one's temporal_reuse (shaders/passes/temporal_reuse.wgsl),
//! the per-frame seeds, and the camera as the frame uniforms hold it.

use restir_scene::Camera;

use crate::ping_pong::Parity;

/// The previous render's history, as temporal reuse needs it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct History {
    /// The previous render's camera, where that render kept its history (`temporal`): None
    /// when there is no history to reuse.
    pub camera: Option<Camera>,
    /// The G-buffer parity of the next render's first iteration: its `previous_surfaces`
    /// is then the buffer the previous render's last iteration wrote.
    pub parity: Parity,
}

impl History {
    /// The history after a render of `iterations` iterations that began at `parity`, with
    /// `camera`; none unless that render kept one.
    pub fn after(keep: bool, camera: Camera, parity: Parity, iterations: u32) -> History {
        if !keep {
            return History::default();
        }
        History {
            camera: Some(camera),
            parity: parity.after(iterations),
        }
    }

    /// The G-buffer parity of the first iteration of a render that does (`reuses`) or does
    /// not reuse this history: where it does, the one after the previous render's last
    /// iteration, so that its previous surfaces are that iteration's; else even.
    pub fn first_parity(&self, reuses: bool) -> Parity {
        if reuses {
            self.parity
        } else {
            Parity::EVEN
        }
    }
}

/// The seed of the random sequences of frame `frame` of a render with `seed`: `seed` itself
/// for frame 0 (a still image renders as it always has), else a hash of both (the frames of
/// one sequence and of sequences with other seeds draw unrelated numbers).
pub fn frame_seed(seed: u32, frame: u32) -> u32 {
    if frame == 0 {
        return seed;
    }
    // The 64-bit finaliser of MurmurHash3 over (seed, frame).
    let mut h = ((seed as u64) << 32 | frame as u64) ^ 0x9e37_79b9_7f4a_7c15;
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^= h >> 33;
    h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    h ^= h >> 33;
    h as u32
}

/// A camera as the frame uniforms hold it: position (w = tan(yfov / 2)), right (w = the
/// aspect ratio), up and forward.
pub(crate) fn camera_vectors(c: &Camera, aspect: f32) -> [[f32; 4]; 4] {
    let v4 = |v: glam::Vec3, w: f32| [v.x, v.y, v.z, w];
    [
        v4(c.position(), (0.5 * c.yfov).tan()),
        v4(c.right(), aspect),
        v4(c.up(), 0.0),
        v4(c.forward(), 0.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_next_render_goes_on_from_the_last_iterations_parity() {
        let camera = Camera {
            world_from_camera: glam::Mat4::IDENTITY,
            yfov: 1.0,
        };
        let h = History::after(true, camera, Parity::ODD, 3);
        assert_eq!(h.camera, Some(camera));
        assert_eq!(h.parity, Parity::EVEN);
        assert_eq!(h.first_parity(true), Parity::EVEN);
        let h = History::after(true, camera, Parity::EVEN, 5);
        assert_eq!(h.first_parity(true), Parity::ODD);
        assert_eq!(h.first_parity(false), Parity::EVEN);
        assert_eq!(
            History::after(false, camera, Parity::ODD, 4),
            History::default()
        );
    }

    #[test]
    fn frame_seeds_keep_stills_and_separate_frames() {
        assert_eq!(frame_seed(7, 0), 7);
        let seeds: std::collections::HashSet<u32> = (0..64)
            .flat_map(|s| (1..64).map(move |f| frame_seed(s, f)))
            .collect();
        assert_eq!(seeds.len(), 64 * 63, "frame seeds collide");
    }
}
