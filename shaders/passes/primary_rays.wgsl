// primary_rays: one camera ray per pixel per iteration -> the G-buffer.
//
// Reads: the scene (group 0), frame uniforms. Writes: surfaces[pixel] (position, shading and
// geometric normals turned to the camera's side, base colour, roughness, metallic and
// specularFactor, depth, the emission the camera sees).
// Dispatch: one invocation per pixel (WORKGROUP_X x WORKGROUP_Y).
// The film position is uniform over the pixel's square (box filter), so the image is the plain
// mean of the iterations (FLAG_PIXEL_CENTERS asks for a point-sampled image instead, which
// measures light-transport noise without the box filter's). Emitters are one-sided: only a
// front-face hit sees emission. A one-sided (doubleSided = false) reflector is black on its
// back face but still opaque.
#import types
#import math
#import rng
#import bindings_scene
#import bindings_frame
#import bvh
#import camera
#import texture

const STREAM_PRIMARY: u32 = 0u;

@compute @workgroup_size(WORKGROUP_X, WORKGROUP_Y, WORKGROUP_Z)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let p = gid.xy;
    if !in_image(p) {
        return;
    }
    let index = pixel_index(p);
    var rng = rng_for_pixel(index, frame.iteration, frame.seed, STREAM_PRIMARY);
    var jitter = vec2<f32>(rng_next_f32(&rng), rng_next_f32(&rng));
    if (SPEC_FLAGS & FLAG_PIXEL_CENTERS) != 0u {
        jitter = vec2<f32>(0.5);
    }
    let ray = camera_ray(vec2<f32>(p) + jitter);
    let hit = trace_closest(ray);

    var s: Surface;
    s.hit = 0u;
    s.material = 0u;
    s.depth = F32_MAX;
    if hit.triangle == NO_HIT {
        surfaces[index] = s;
        return;
    }
    let tri = triangles[hit.triangle];
    let attrs = triangle_attributes[hit.triangle];
    let material_index = bitcast<u32>(tri.p0.w);
    let material = materials[material_index];
    let b = vec3<f32>(1.0 - hit.barycentrics.x - hit.barycentrics.y, hit.barycentrics.x, hit.barycentrics.y);

    let ng = normalize(cross(tri.p1.xyz - tri.p0.xyz, tri.p2.xyz - tri.p0.xyz));
    let front = dot(ng, ray.direction) < 0.0;
    let side = select(-1.0, 1.0, front);
    var ns = b.x * attrs.n0.xyz + b.y * attrs.n1.xyz + b.z * attrs.n2.xyz;
    ns = normalize(ns) * side;
    let uv = b.x * attrs.uv01.xy + b.y * attrs.uv01.zw + b.z * attrs.uv2.xy;

    var albedo = material.base_color.rgb;
    if material.base_color_texture != NO_TEXTURE {
        albedo *= sample_texture(material.base_color_texture, uv).rgb;
    }
    var metal_spec = pack2x16unorm(vec2<f32>(material.pbr.x, material.pbr.z));
    if !front && (material.flags & MATERIAL_DOUBLE_SIDED) == 0u {
        albedo = vec3<f32>(0.0);
        metal_spec = 0u;
    }
    var emission = vec3<f32>(0.0);
    if front {
        emission = material.emission.rgb;
        if material.emissive_texture != NO_TEXTURE {
            emission *= sample_texture(material.emissive_texture, uv).rgb;
        }
    }

    s.position = ray.origin + hit.t * ray.direction;
    s.hit = 1u;
    s.normal = ns;
    s.depth = hit.t;
    s.geometric_normal = ng * side;
    s.material = material_index;
    s.albedo = albedo;
    s.roughness = material.pbr.y;
    s.metal_spec = metal_spec;
    s.emission = emission;
    surfaces[index] = s;
}
