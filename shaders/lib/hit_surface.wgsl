// The surface a ray hit, as the passes shade it: the shading and geometric normals turned to
// the side the ray comes from, the base colour (black on the back of a one-sided surface),
// roughness, metallic and specularFactor (textures filtered at the level of detail of the
// ray's cone), and the emission it sends back along the ray (front faces only: emitters are
// one-sided). primary_rays stores it in the G-buffer; the path tracer shades its vertices
// with it.
#import types
#import math
#import bindings_scene
#import ray
#import texture
#import material

struct HitSurface {
    s: Surface,
    emission: vec3<f32>,
}

// `spread`: the ray cone's spread angle (2 tan(fov/2) / H for a camera ray), for the
// texture level of detail: width t x spread at the hit, widened by 1 / |cos| on the surface.
fn hit_surface(ray: Ray, hit: Hit, spread: f32) -> HitSurface {
    var s: Surface;
    let tri = triangles[hit.triangle];
    let attrs = triangle_attributes[hit.triangle];
    let mi = bitcast<u32>(tri.p0.w);
    // The material's fields one by one: a whole Material is 48 words, and on a CPU
    // rasteriser every word a lane loads costs a scalar load.
    let pbr = materials[mi].pbr;
    let flags = materials[mi].flags;
    let b = vec3<f32>(1.0 - hit.barycentrics.x - hit.barycentrics.y, hit.barycentrics.x, hit.barycentrics.y);

    let e = cross(tri.p1.xyz - tri.p0.xyz, tri.p2.xyz - tri.p0.xyz);
    let ng = normalize(e);
    let front = dot(ng, ray.direction) < 0.0;
    let side = select(-1.0, 1.0, front);
    var ns = normalize(b.x * attrs.n0.xyz + b.y * attrs.n1.xyz + b.z * attrs.n2.xyz);

    let world_area2 = length(e);
    let cos_view = max(abs(dot(ng, ray.direction)), 1e-4);
    let cone_lod = log2(max(hit.t * spread / cos_view, 1e-30));

    var albedo = materials[mi].base_color.rgb;
    if scene_has_textures() && slot_texture(materials[mi].base_color_texture) != NO_TEXTURE {
        let slot = materials[mi].base_color_texture;
        albedo *= sample_slot(slot, hit.triangle, b, world_area2, cone_lod, true).rgb;
    }
    var metallic = pbr.x;
    var roughness = pbr.y;
    if scene_has_textures() && slot_texture(materials[mi].metallic_roughness_texture) != NO_TEXTURE {
        let slot = materials[mi].metallic_roughness_texture;
        let mr = sample_slot(slot, hit.triangle, b, world_area2, cone_lod, false);
        roughness *= mr.g;
        metallic *= mr.b;
    }
    // The normal texture perturbs the interpolated normal in the frame of the interpolated
    // tangent (re-orthogonalised) and the bitangent sign of the first vertex.
    if scene_has_textures() && slot_texture(materials[mi].normal_texture) != NO_TEXTURE {
        let slot = materials[mi].normal_texture;
        let k = 3u * hit.triangle;
        let t4 = triangle_tangents[k];
        let t = b.x * t4.xyz + b.y * triangle_tangents[k + 1u].xyz + b.z * triangle_tangents[k + 2u].xyz;
        let tt = t - ns * dot(ns, t);
        if dot(tt, tt) > 1e-12 {
            let tangent = normalize(tt);
            let bitangent = select(1.0, -1.0, t4.w < 0.0) * cross(ns, tangent);
            let raw = sample_slot(slot, hit.triangle, b, world_area2, cone_lod, false).xyz;
            var local = raw * 2.0 - 1.0;
            local = vec3<f32>(local.xy * materials[mi].emission.w, local.z);
            let mapped = local.x * tangent + local.y * bitangent + local.z * ns;
            if dot(mapped, mapped) > 1e-12 {
                ns = normalize(mapped);
            }
        }
    }
    ns = ns * side;
    var metal_spec = pack2x16unorm(vec2<f32>(metallic, pbr.z));
    if !front && (flags & MATERIAL_DOUBLE_SIDED) == 0u {
        albedo = vec3<f32>(0.0);
        metal_spec = 0u;
    }
    var emission = vec3<f32>(0.0);
    if front {
        emission = materials[mi].emission.rgb;
        if scene_has_textures() && slot_texture(materials[mi].emissive_texture) != NO_TEXTURE {
            let slot = materials[mi].emissive_texture;
            emission *= sample_slot(slot, hit.triangle, b, world_area2, cone_lod, true).rgb;
        }
    }

    s.position = ray.origin + hit.t * ray.direction;
    s.hit = 1u;
    s.normal = ns;
    s.depth = hit.t;
    s.geometric_normal = ng * side;
    s.material = mi;
    s.albedo = albedo;
    s.roughness = roughness;
    s.metal_spec = metal_spec;
    return HitSurface(s, emission);
}
