fn main() -> std::process::ExitCode {
    // Before anything creates a thread or a wgpu instance.
    let runtime_dir = restir::cli::ensure_xdg_runtime_dir();
    let cli = restir::cli::Cli::parse_given();
    let code = match restir::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    };
    if let Some(dir) = runtime_dir {
        let _ = std::fs::remove_dir_all(dir);
    }
    code
}
