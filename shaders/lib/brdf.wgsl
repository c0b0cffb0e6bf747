// The reflectance model. Lambert with the base colour for now; GGX slots in here.
#import math

// f(wi, wo) for a Lambertian surface of the given albedo.
fn brdf_lambert(albedo: vec3<f32>) -> vec3<f32> {
    return albedo * INV_PI;
}
