//! What a panic (a bench bug) prints: one message that asks for a report and says where,
//! with a dependency's build path cut to its crate and file (a user's terminal should not
//! show this machine's Cargo directory). `RUST_BACKTRACE` set keeps Rust's own report.

/// Installs the report as the process's panic hook.
pub fn install() {
    if std::env::var_os("RUST_BACKTRACE").is_some() {
        return;
    }
    std::panic::set_hook(Box::new(|info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        let at = info
            .location()
            .map(|l| format!(" (at {}:{})", short_path(l.file()), l.line()))
            .unwrap_or_default();
        eprintln!(
            "shiftbench: internal error (bench bug, please report it with its input): {what}{at}"
        );
    }));
}

/// `file` without the directory a dependency or the standard library was built in: a crate
/// from a registry as `crate-version/src/...`, the standard library as `std:library/...`,
/// the project's own files as they are (relative to the workspace).
fn short_path(file: &str) -> String {
    if let Some(i) = file.find("/registry/src/") {
        let rest = &file[i + "/registry/src/".len()..];
        // Skip the registry's index directory (index.crates.io-<hash>).
        return rest.split_once('/').map_or(rest, |(_, r)| r).to_string();
    }
    if let Some(rest) = file.strip_prefix("/rustc/") {
        return format!("std:{}", rest.split_once('/').map_or(rest, |(_, r)| r));
    }
    if let Some(i) = file.find("/git/checkouts/") {
        let rest = &file[i + "/git/checkouts/".len()..];
        return rest.to_string();
    }
    file.to_string()
}

#[cfg(test)]
mod tests {
    use super::short_path;

    #[test]
    fn a_dependencys_build_path_is_cut_to_its_crate() {
        assert_eq!(
            short_path("/root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f/mdf4-rs-0.3.1/src/blocks/dg.rs"),
            "mdf4-rs-0.3.1/src/blocks/dg.rs"
        );
        assert_eq!(
            short_path(
                "/rustc/59807616e1fa2540724bfbac14d7976d7e4a3860/library/core/src/option.rs"
            ),
            "std:library/core/src/option.rs"
        );
        assert_eq!(
            short_path("harness/src/run/suite.rs"),
            "harness/src/run/suite.rs"
        );
    }
}
