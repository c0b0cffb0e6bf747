mod common;
use common::randomized::*;
#[test]
fn explore() {
    for g in scenes() {
        let s = &g.scene;
        let floor = precision_floor(s);
        let bad = gaps_below_floor(s);
        let minbad = bad.iter().map(|b| b.0).fold(f64::INFINITY, f64::min);
        let maxbad = bad.iter().map(|b| b.0).fold(0.0, f64::max);
        // smallest parallel non-touching gaps
        let mut best_ratio = f64::INFINITY; // max vertex dist / max(1.02% size, floor)
        let mut min_d_over_floor = f64::INFINITY;
        let mut touch_max = 0.0f64;
        near_pairs(
            s,
            |sz| (0.05 * sz).max(3.0 * floor),
            |p| {
                let min = p
                    .vertex_distances
                    .iter()
                    .cloned()
                    .fold(f64::INFINITY, f64::min);
                let max = p.vertex_distances.iter().cloned().fold(0.0, f64::max);
                let parallel = p.emitter_normal.dot(p.receiver_normal).abs() > 0.999;
                if min <= touch_tolerance(p.size, floor) {
                    touch_max = touch_max.max(min);
                    return;
                }
                if parallel {
                    best_ratio = best_ratio.min(max / (0.0102 * p.size).max(floor));
                    min_d_over_floor = min_d_over_floor.min(min / floor);
                }
            },
        );
        let b = s.bounds();
        println!("{:>14}: floor {floor:.3e} centre {:8.1} size {:9.1} bad {} [{minbad:.3}..{maxbad:.3}] best {best_ratio:.3} mind/floor {min_d_over_floor:.3} touchmax/floor {:.2e}",
            g.label(), b.center().length(), (b.max-b.min).length(), bad.len(), touch_max/floor);
        for x in bad.iter().take(2) {
            println!("    {}", x.1);
        }
    }
}
