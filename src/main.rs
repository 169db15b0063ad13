//! The `comply` command line (docs/design.md §12).

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    quiet_vulkan_loader();
    match cli::run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", cli::error_line(&e));
            ExitCode::from(cli::exit_code(&e))
        }
    }
}

/// Mesa's Vulkan drivers print `error: XDG_RUNTIME_DIR is invalid or not set` on every adapter
/// probe when the variable is missing (headless machines, CI). It is cosmetic, but an `error:`
/// line on a successful run misleads, so point the variable at a private folder when it is unset.
fn quiet_vulkan_loader() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    #[cfg(unix)]
    let (dir, made) = {
        use std::os::unix::fs::{DirBuilderExt, MetadataExt};
        let uid = std::fs::metadata("/proc/self").map_or(0, |m| m.uid());
        let dir = std::env::temp_dir().join(format!("comply-runtime-{uid}"));
        let made = match std::fs::DirBuilder::new().mode(0o700).create(&dir) {
            Ok(()) => true,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                std::fs::metadata(&dir).is_ok_and(|m| m.is_dir() && m.uid() == uid)
            }
            Err(_) => false,
        };
        (dir, made)
    };
    #[cfg(not(unix))]
    let (dir, made) = (std::path::PathBuf::new(), false);
    if made {
        // SAFETY: called first thing in `main`, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
}
