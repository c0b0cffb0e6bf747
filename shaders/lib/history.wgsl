// Reuse of the history: the final reservoirs of the previous iteration (iteration_reuse) or of
// the previous frame (temporal_reuse), with the surfaces they were resampled on
// (previous_surfaces). The pixel's fresh canonical reservoir is combined with the history
// reservoirs at `center` (the history pixel that saw the pixel's surface) and at
// frame.neighbors - 1 random pixels in a disk of frame.radius around it. The history's
// confidence is capped at frame.m_cap x candidates in all (each of the k history reservoirs'
// M at 1/k of that), so that old samples cannot dominate: the neighbours' history
// reservoirs share most of their samples through the last spatial reuse, and counting each at
// the full cap would trust the history k times more than the cap says.
#import types
#import rng
#import bindings_frame
#import bindings_reservoirs
#import resampling

struct HistoryResult {
    reuse: ReuseResult,
    // History reservoirs admitted beside the canonical one.
    admitted: u32,
}

// `similar_only`: admit only history surfaces similar to the pixel's (depth and normal, as
// similar_surfaces): across frames a history pixel may have seen another surface, one that
// now hides or has stopped hiding this one. `on_previous_surfaces`: the history's targets in
// the MIS weights are evaluated on the surfaces it was resampled on (always, but in a test
// that plants the error).
fn reuse_history(p: vec2<u32>, center: vec2<i32>, stream: u32, similar_only: bool, on_previous_surfaces: bool) -> HistoryResult {
    let index = pixel_index(p);
    let canonical = reservoirs_canonical[index];
    let params = reuse_params();
    var inputs = reuse_inputs(index, canonical.m, on_previous_surfaces);
    let q = inputs.canonical;
    var rng = rng_for_pixel(pixel_key(p), frame.iteration, frame.seed, stream);
    let k = clamp(frame.neighbors, 1u, MAX_NEIGHBORS);
    let m_cap = frame.m_cap * f32(frame.candidates) / f32(k);
    var admitted = 0u;
    for (var n = 0u; n < k; n++) {
        var np = center;
        if n > 0u {
            // The offset of disk_neighbor around the origin, moved to the centre.
            np = center + disk_neighbor(vec2<u32>(0u), &rng, frame.radius);
        }
        if !inside_image(np) {
            continue;
        }
        let ni = pixel_index(vec2<u32>(np));
        let r = reservoirs_neighbors[ni];
        let s = load_previous_surface(ni);
        if similar_only && !similar_surfaces(q, s) {
            continue;
        }
        if admit_neighbor(params, q, s, r) {
            add_input(&inputs, ni, min(r.m, m_cap));
            admitted += 1u;
        }
    }
    return HistoryResult(resample(&inputs, params, &rng), admitted);
}
