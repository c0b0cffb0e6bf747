// Group 2: reservoir I/O of the ReSTIR passes. The renderer builds every combination it uses
// up front (see ReservoirBuffers in crates/restir-gpu/src/reservoirs.rs): the pass writes
// `reservoirs_out`, reads the pixel's own reservoir from `reservoirs_canonical` and its
// neighbours' from `reservoirs_neighbors`.
#import types

@group(2) @binding(0) var<storage, read_write> reservoirs_out: array<Reservoir>;
@group(2) @binding(1) var<storage, read> reservoirs_canonical: array<Reservoir>;
@group(2) @binding(2) var<storage, read> reservoirs_neighbors: array<Reservoir>;
@group(2) @binding(3) var<uniform> pass_uniforms: PassUniforms;
// This iteration's presampled light tiles (light_tiles writes them, initial_ris reads them).
@group(2) @binding(4) var<storage, read_write> light_tiles: array<LightTileSample>;
