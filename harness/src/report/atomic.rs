//! Atomic file replacement: write a sibling temporary file, fsync it, rename it over the
//! target. Readers see either the old content or the complete new content, never a torn file,
//! and a failed write leaves the target as it was.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temporary files of concurrent writers within one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Atomically replaces `path` with `bytes`, creating parent directories as needed.
///
/// See [`write_atomic_with`] for the exact procedure and failure behaviour.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Whether a file can be written at `path` the way [`write_atomic`] writes it: creates the
/// parent directories and a temporary file beside `path`, and removes it again. A run
/// checks its output paths so before its first case, not after its last.
pub fn check_writable(path: &Path) -> io::Result<()> {
    if path.is_dir() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "is a directory (expected a file name)",
        ));
    }
    let probe = path.with_file_name(probe_name(path));
    write_atomic_with(&probe, |_| Ok(()))?;
    fs::remove_file(probe)
}

/// The name of the probe [`check_writable`] writes beside `path`.
fn probe_name(path: &Path) -> std::ffi::OsString {
    let mut name = std::ffi::OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(format!(".probe.{}", std::process::id()));
    name
}

/// Atomically replaces `path` with whatever `f` writes into the buffered writer it is given.
///
/// Creates the parent directories, writes to `.{file_name}.tmp.{pid}.{counter}` in the same
/// directory, flushes and fsyncs it, then renames it over `path`. If any step fails
/// (including `f` itself, by error or panic) the temporary file is removed, `path` is left
/// untouched and the error is returned.
pub fn write_atomic_with(
    path: &Path,
    f: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let file_name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("not a file path: {}", path.display()),
        )
    })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    fs::create_dir_all(dir)?;

    let counter = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut temp_name = std::ffi::OsString::from(".");
    temp_name.push(file_name);
    temp_name.push(format!(".tmp.{}.{}", std::process::id(), counter));
    let temp = dir.join(temp_name);

    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temp)?;
    let mut guard = TempGuard {
        path: &temp,
        armed: true,
    };
    fill_and_sync(file, f)?;
    fs::rename(&temp, path)?;
    guard.armed = false;
    sync_dir(dir);
    Ok(())
}

/// Removes the temporary file on every exit that did not rename it into place: errors and
/// panics in the caller's writer alike.
struct TempGuard<'a> {
    path: &'a Path,
    armed: bool,
}

impl Drop for TempGuard<'_> {
    fn drop(&mut self) {
        if self.armed {
            // Best effort: the original error (or panic) is the one worth reporting.
            let _ = fs::remove_file(self.path);
        }
    }
}

/// Writes `files` (name, contents) into `dir`, creating it, each file atomically; the error
/// names the directory.
pub fn write_files(dir: &Path, files: &[(String, String)]) -> Result<(), String> {
    let write = || -> io::Result<()> {
        std::fs::create_dir_all(dir)?;
        for (name, body) in files {
            write_atomic(&dir.join(name), body.as_bytes())?;
        }
        Ok(())
    };
    write().map_err(|e| format!("cannot write into {}: {e}", dir.display()))
}

/// Runs the caller's writer, flushes the buffer and fsyncs the file.
fn fill_and_sync(
    file: File,
    f: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let mut writer = BufWriter::with_capacity(64 * 1024, file);
    f(&mut writer)?;
    let file = writer
        .into_inner()
        .map_err(io::IntoInnerError::into_error)?;
    file.sync_all()
}

/// Makes the rename durable where the platform allows opening a directory; best effort,
/// since the new content is already complete and visible.
fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::test_support::TestDir;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .expect("read_dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn replaces_content_and_leaves_no_temp_files() {
        let dir = TestDir::new("atomic-replace");
        let target = dir.path().join("out.txt");
        write_atomic(&target, b"first version, longer").expect("first write");
        write_atomic(&target, b"second").expect("second write");
        assert_eq!(fs::read(&target).expect("read"), b"second");
        assert_eq!(entries(dir.path()), vec!["out.txt".to_string()]);
    }

    #[test]
    fn creates_parent_directories() {
        let dir = TestDir::new("atomic-parents");
        let target = dir.path().join("a").join("b").join("out.txt");
        write_atomic(&target, b"x").expect("write");
        assert_eq!(fs::read(&target).expect("read"), b"x");
    }

    #[test]
    fn streaming_writer_error_removes_temp_and_keeps_target() {
        let dir = TestDir::new("atomic-stream-err");
        let target = dir.path().join("out.txt");
        write_atomic(&target, b"original").expect("write");
        let err = write_atomic_with(&target, |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("boom"))
        })
        .expect_err("must fail");
        assert_eq!(err.to_string(), "boom");
        assert_eq!(fs::read(&target).expect("read"), b"original");
        assert_eq!(entries(dir.path()), vec!["out.txt".to_string()]);
    }

    #[test]
    fn panicking_writer_removes_temp_and_keeps_target() {
        let dir = TestDir::new("atomic-panic");
        let target = dir.path().join("out.txt");
        write_atomic(&target, b"original").expect("write");
        let outcome = std::panic::catch_unwind(|| {
            write_atomic_with(&target, |w| {
                w.write_all(b"partial")?;
                panic!("writer panicked");
            })
        });
        assert!(outcome.is_err());
        assert_eq!(fs::read(&target).expect("read"), b"original");
        assert_eq!(entries(dir.path()), vec!["out.txt".to_string()]);
    }

    #[test]
    fn target_is_a_directory_fails_cleanly() {
        let dir = TestDir::new("atomic-isdir");
        let target = dir.path().join("sub");
        fs::create_dir(&target).expect("mkdir");
        fs::write(target.join("keep.txt"), b"keep").expect("write");
        assert!(write_atomic(&target, b"x").is_err());
        assert!(target.is_dir());
        assert_eq!(fs::read(target.join("keep.txt")).expect("read"), b"keep");
        assert_eq!(entries(dir.path()), vec!["sub".to_string()]);
    }

    #[test]
    fn parent_is_a_file_fails_cleanly() {
        let dir = TestDir::new("atomic-parent-file");
        let blocker = dir.path().join("blocker");
        fs::write(&blocker, b"keep").expect("write");
        assert!(write_atomic(&blocker.join("out.txt"), b"x").is_err());
        assert_eq!(fs::read(&blocker).expect("read"), b"keep");
    }

    #[test]
    fn path_without_file_name_is_rejected() {
        let err = write_atomic(Path::new("/"), b"x").expect_err("must fail");
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
    }

    #[cfg(unix)]
    #[test]
    fn read_only_directory_fails_cleanly() {
        use std::os::unix::fs::PermissionsExt;
        let dir = TestDir::new("atomic-readonly");
        let ro = dir.path().join("ro");
        fs::create_dir(&ro).expect("mkdir");
        let target = ro.join("out.txt");
        write_atomic(&target, b"original").expect("write");
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o555)).expect("chmod");
        // Privileged users (root in containers) ignore directory permissions; the
        // parent-is-a-file test covers the failure path for them.
        let enforced = File::create(ro.join("probe")).is_err();
        if enforced {
            assert!(write_atomic(&target, b"new").is_err());
            assert_eq!(fs::read(&target).expect("read"), b"original");
            assert_eq!(entries(&ro), vec!["out.txt".to_string()]);
        }
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o755)).expect("chmod back");
    }
}
