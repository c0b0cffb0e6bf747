//! Prints the founding document's 1-D experiment tables: `experiments [RUNS] [SEED] [--json]`.

use restir_math::experiments::{run_all, DEFAULT_RUNS};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let json = args.iter().any(|a| a == "--json");
    let mut numbers = args.iter().filter(|a| *a != "--json");
    let runs = numbers.next().map_or(DEFAULT_RUNS, |r| {
        r.parse().expect("RUNS must be an integer >= 2")
    });
    let seed = numbers
        .next()
        .map_or(0, |s| s.parse().expect("SEED must be a u32"));
    let report = run_all(runs, seed);
    if json {
        println!("{}", report.to_json().expect("the report serialises"));
    } else {
        print!("{report}");
    }
}
