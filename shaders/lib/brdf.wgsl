// The reflectance model: the glTF 2.0 metallic-roughness BRDF (the specification's Appendix
// B) with the KHR_materials_specular factor, and its importance sampling. The CPU twin is
// restir_math::brdf, operation for operation (docs/ESTIMATORS.md, "The BRDF").
//
// alpha = roughness^2 (at least MIN_ALPHA), GGX D, the height-correlated Smith visibility,
// Schlick Fresnel (F0 = base colour for metals; 0.04 s and F90 = s for dielectrics, s the
// specularFactor), f = mix(dielectric, metal, metallic) with
// dielectric = (1 - F) base / pi + F D V and metal = F(base) D V. Metallic 0 with
// specularFactor 0 is exactly Lambert, evaluated and sampled as before the BRDF existed (the
// bundled scenes are such, and render bit for bit as they did).
//
// Sampling picks the GGX visible-normal lobe (Heitz 2018) or the cosine lobe, with the
// probability specular_probability, from the first uniform; the pdf is their mixture.
#import types
#import math
#import bindings_frame

const MIN_ALPHA: f32 = 1e-3;
const MIN_COS_VIEW: f32 = 1e-4;

struct MetalRough {
    base_color: vec3<f32>,
    metallic: f32,
    roughness: f32,
    specular: f32,
}

// The material of a G-buffer surface (metallic and specularFactor travel as two unorm16).
fn surface_material(s: Surface) -> MetalRough {
    let ms = unpack2x16unorm(s.metal_spec);
    return MetalRough(s.albedo, ms.x, s.roughness, ms.y);
}

// The direction from a primary surface to the camera (the G-buffer holds primary hits).
fn view_direction(s: Surface) -> vec3<f32> {
    return normalize(frame.camera_position.xyz - s.position);
}

fn is_lambert(m: MetalRough) -> bool {
    return !scene_has_glossy() || (m.metallic == 0.0 && m.specular == 0.0);
}

fn material_alpha(m: MetalRough) -> f32 {
    return max(m.roughness * m.roughness, MIN_ALPHA);
}

fn ggx_d(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

fn smith_visibility(n_dot_l: f32, n_dot_v: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    let gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    return 0.5 / (gv + gl);
}

fn schlick_weight(c: f32) -> f32 {
    let m = clamp(1.0 - c, 0.0, 1.0);
    let m2 = m * m;
    return m2 * m2 * m;
}

// wo bent above the shading normal's horizon when it lies below it.
fn bend_view(n: vec3<f32>, wo: vec3<f32>) -> vec3<f32> {
    let c = dot(n, wo);
    if c >= MIN_COS_VIEW {
        return wo;
    }
    return normalize(wo + n * (2.0 * MIN_COS_VIEW - c));
}

// An orthonormal basis (t, b) about unit n (Duff et al. 2017); columns 0 and 1.
fn basis_about(n: vec3<f32>) -> mat2x3<f32> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bt = vec3<f32>(b, sign + n.y * n.y * a, -n.y);
    return mat2x3<f32>(t, bt);
}

// A unit vector about n with pdf cos(theta) / pi (Malley's method), from two uniforms.
fn sample_cosine(n: vec3<f32>, u1: f32, u2: f32) -> vec3<f32> {
    let r = sqrt(u1);
    let phi = 2.0 * PI * u2;
    let local = vec3<f32>(r * cos(phi), r * sin(phi), sqrt(max(0.0, 1.0 - u1)));
    let tb = basis_about(n);
    return normalize(local.x * tb[0] + local.y * tb[1] + local.z * n);
}

// Solid-angle pdf of sample_cosine about n.
fn cosine_pdf(n: vec3<f32>, wi: vec3<f32>) -> f32 {
    return max(dot(n, wi), 0.0) * INV_PI;
}

// A GGX visible normal for the view wo_local in the frame whose z is the normal.
fn sample_vndf_local(wo_local: vec3<f32>, alpha: f32, u1: f32, u2: f32) -> vec3<f32> {
    let vh = normalize(vec3<f32>(alpha * wo_local.x, alpha * wo_local.y, wo_local.z));
    let lensq = vh.x * vh.x + vh.y * vh.y;
    var t1 = vec3<f32>(1.0, 0.0, 0.0);
    if lensq > 0.0 {
        t1 = vec3<f32>(-vh.y, vh.x, 0.0) / sqrt(lensq);
    }
    let t2 = cross(vh, t1);
    let r = sqrt(u1);
    let phi = 2.0 * PI * u2;
    let p1 = r * cos(phi);
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * sqrt(max(0.0, 1.0 - p1 * p1)) + s * r * sin(phi);
    let nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
    return normalize(vec3<f32>(alpha * nh.x, alpha * nh.y, max(nh.z, 0.0)));
}

// f(wo, wi), without the cosine, about shading normal n; 0 below its horizon.
fn brdf_eval(m: MetalRough, n: vec3<f32>, wo_in: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    let n_dot_l = dot(n, wi);
    if n_dot_l <= 0.0 {
        return vec3<f32>(0.0);
    }
    let diffuse = m.base_color * INV_PI;
    if is_lambert(m) {
        return diffuse;
    }
    let wo = bend_view(n, wo_in);
    let n_dot_v = dot(n, wo);
    let h = normalize(wo + wi);
    let n_dot_h = max(dot(n, h), 0.0);
    let v_dot_h = max(dot(wo, h), 0.0);
    let alpha = material_alpha(m);
    let spec = ggx_d(n_dot_h, alpha) * smith_visibility(n_dot_l, n_dot_v, alpha);
    let fw = schlick_weight(v_dot_h);
    let f_metal = m.base_color + (vec3<f32>(1.0) - m.base_color) * fw;
    let f0 = 0.04 * m.specular;
    let f_dielectric = f0 + (m.specular - f0) * fw;
    let dielectric = diffuse * (1.0 - f_dielectric) + vec3<f32>(spec * f_dielectric);
    let metal = f_metal * spec;
    return dielectric * (1.0 - m.metallic) + metal * m.metallic;
}

// The probability that bsdf_sample takes the GGX lobe.
fn specular_probability(m: MetalRough, n: vec3<f32>, wo: vec3<f32>) -> f32 {
    if is_lambert(m) {
        return 0.0;
    }
    let fw = schlick_weight(dot(n, bend_view(n, wo)));
    let f_metal = luminance(m.base_color + (vec3<f32>(1.0) - m.base_color) * fw);
    let f0 = 0.04 * m.specular;
    let f_dielectric = f0 + (m.specular - f0) * fw;
    let w_spec = m.metallic * f_metal + (1.0 - m.metallic) * f_dielectric;
    let w_diff = (1.0 - m.metallic) * luminance(m.base_color) * (1.0 - f_dielectric);
    return select(0.0, w_spec / (w_spec + w_diff), w_spec + w_diff > 0.0);
}

// Solid-angle pdf of bsdf_sample returning wi: p_spec D(h) G1(wo) / (4 n.wo)
// + (1 - p_spec) cos / pi; 0 below the horizon.
fn bsdf_pdf(m: MetalRough, n: vec3<f32>, wo_in: vec3<f32>, wi: vec3<f32>) -> f32 {
    let n_dot_l = dot(n, wi);
    if n_dot_l <= 0.0 {
        return 0.0;
    }
    let cosine = n_dot_l * INV_PI;
    let p_spec = specular_probability(m, n, wo_in);
    if p_spec <= 0.0 {
        return cosine;
    }
    let wo = bend_view(n, wo_in);
    let n_dot_v = dot(n, wo);
    let h = normalize(wo + wi);
    let alpha = material_alpha(m);
    let a2 = alpha * alpha;
    let vndf = ggx_d(max(dot(n, h), 0.0), alpha)
        / (2.0 * (n_dot_v + sqrt(a2 + (1.0 - a2) * n_dot_v * n_dot_v)));
    return p_spec * vndf + (1.0 - p_spec) * cosine;
}

// A direction from the mixture (u1 also picks the lobe); may lie below the horizon.
fn bsdf_sample(m: MetalRough, n: vec3<f32>, wo_in: vec3<f32>, u1: f32, u2: f32) -> vec3<f32> {
    let p_spec = specular_probability(m, n, wo_in);
    if u1 >= p_spec {
        return sample_cosine(n, (u1 - p_spec) / (1.0 - p_spec), u2);
    }
    let wo = bend_view(n, wo_in);
    let tb = basis_about(n);
    let local = vec3<f32>(dot(wo, tb[0]), dot(wo, tb[1]), dot(wo, n));
    let mh = sample_vndf_local(local, material_alpha(m), u1 / p_spec, u2);
    let h = normalize(mh.x * tb[0] + mh.y * tb[1] + mh.z * n);
    return 2.0 * dot(wo, h) * h - wo;
}
