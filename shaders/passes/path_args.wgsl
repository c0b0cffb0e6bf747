// path_args: the indirect dispatch arguments of bounce b (bounce_uniforms.pass_index), once
// the passes before it have filled its queues: as many workgroups as the paths queued for
// bounce b, and as the shadow rays bounce b - 1 queued. The path passes are dispatched from
// them, so an emptying queue costs no idle workgroups.
//
// Reads: path_counts[2b], path_counts[2b - 1]. Writes: path_dispatch[6b .. 6b + 3),
// path_dispatch[6(b - 1) + 3 .. 6b). Dispatch: one invocation.
#import types
#import bindings_path

fn workgroups(count: u32) -> u32 {
    let size = WORKGROUP_X * WORKGROUP_Y * WORKGROUP_Z;
    return (count + size - 1u) / size;
}

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(local_invocation_index) local: u32, @builtin(workgroup_id) wg: vec3<u32>) {
    if local != 0u || wg.x != 0u {
        return;
    }
    let b = bounce_uniforms.pass_index;
    path_dispatch[6u * b] = workgroups(atomicLoad(&path_counts[2u * b]));
    path_dispatch[6u * b + 1u] = 1u;
    path_dispatch[6u * b + 2u] = 1u;
    if b > 0u {
        path_dispatch[6u * b - 3u] = workgroups(atomicLoad(&path_counts[2u * b - 1u]));
        path_dispatch[6u * b - 2u] = 1u;
        path_dispatch[6u * b - 1u] = 1u;
    }
}
