//! `restir experiments`: the founding document's 1-D RIS experiments.

use anyhow::{Context, Result};

use crate::args::ExperimentsArgs;

/// The `experiments` subcommand: the tables (or JSON) on stdout, histograms on request.
pub fn run(args: ExperimentsArgs) -> Result<()> {
    let max = restir_math::experiments::MAX_RUNS;
    anyhow::ensure!(
        (2..=max).contains(&args.runs),
        "--runs must be between 2 and {max} (got {})",
        args.runs
    );
    let report = restir_math::experiments::run_all(args.runs, args.seed);
    if args.json {
        println!("{}", report.to_json()?);
    } else {
        print!("{report}");
    }
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for p in crate::plots::write_histograms(&report, dir)? {
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(())
}
