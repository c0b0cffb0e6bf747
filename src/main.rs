use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = restir::cli::Cli::parse();
    match restir::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
