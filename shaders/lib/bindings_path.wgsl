// Group 3: the path tracer's queues (passes path_*). Bounce b reads the paths queued for it
// from `paths_in`, queues the paths of bounce b + 1 in `paths_out` and its shadow rays in
// `shadow_rays`; `path_counts[2b]` counts the paths queued for bounce b and
// `path_counts[2b + 1]` the shadow rays of bounce b (cleared at the start of each iteration).
#import types

@group(3) @binding(0) var<storage, read_write> paths_in: array<PathState>;
@group(3) @binding(1) var<storage, read_write> paths_out: array<PathState>;
@group(3) @binding(2) var<storage, read_write> shadow_rays: array<ShadowRay>;
@group(3) @binding(3) var<storage, read_write> path_counts: array<atomic<u32>>;
@group(3) @binding(4) var<uniform> bounce_uniforms: PassUniforms;
// Per bounce b: [6b .. 6b + 3) the workgroup counts (x, 1, 1) of its paths' passes, [6b + 3 ..
// 6b + 6) those of its shadow rays' (path_args writes them; the passes are dispatched
// indirectly from them).
@group(3) @binding(5) var<storage, read_write> path_dispatch: array<u32>;
