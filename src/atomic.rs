//! Writing files so that a reader finds the old content or the new, never a
//! part: the data goes to a temporary file in the target's folder, which is
//! then renamed over the target. A failed or interrupted write leaves the
//! target as it was, and no temporary file: one that an error or a drop
//! abandons is removed at once, and one in progress when a signal ends the
//! program is removed by [`remove_pending`], which the signal handler calls.
//!
//! A symlink is written through: the file it points to is replaced and the
//! link stays. An existing file keeps its permission bits. Renaming makes a
//! new file, so other hard links to the old one keep the old content.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use tempfile::NamedTempFile;

/// The temporary files being written now, for [`remove_pending`], and
/// whether the program is ending (no new one may be made then).
static PENDING: Mutex<Pending> = Mutex::new(Pending {
    paths: Vec::new(),
    closed: false,
});

struct Pending {
    paths: Vec<PathBuf>,
    closed: bool,
}

/// The list, even if a thread panicked while holding it.
fn pending() -> std::sync::MutexGuard<'static, Pending> {
    PENDING
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Keeps a temporary file's path in [`PENDING`] while it lives.
struct Registered(PathBuf);

impl Registered {
    /// Makes the temporary file and lists it in one step under the lock, so
    /// that a handler removing the pending files sees it or stops it from
    /// being made: a file made between the two would outlive the program.
    fn create(builder: &tempfile::Builder, dir: &Path) -> std::io::Result<(NamedTempFile, Self)> {
        let mut pending = pending();
        if pending.closed {
            return Err(std::io::Error::other("the program is ending"));
        }
        let temp = builder.tempfile_in(dir)?;
        pending.paths.push(temp.path().to_path_buf());
        let path = temp.path().to_path_buf();
        Ok((temp, Registered(path)))
    }
}

impl Drop for Registered {
    fn drop(&mut self) {
        let mut pending = pending();
        if let Some(i) = pending.paths.iter().position(|p| *p == self.0) {
            pending.paths.swap_remove(i);
        }
    }
}

/// Removes every temporary file a write in progress has made, and lets no
/// write make another, for a program about to exit without unwinding (a
/// second Ctrl-C, a signal). A write that goes on afterwards fails instead of
/// renaming a file that is gone.
pub fn remove_pending() {
    remove_pending_where(|_| true, true);
}

fn remove_pending_where(select: impl Fn(&Path) -> bool, close: bool) {
    // A writer holds the lock only to make and list a file, or to take it
    // off the list: waited for, a little, never for ever.
    let mut pending = None;
    for _ in 0..100_000 {
        match PENDING.try_lock() {
            Ok(p) => pending = Some(p),
            Err(std::sync::TryLockError::Poisoned(p)) => pending = Some(p.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => std::thread::yield_now(),
        }
        if pending.is_some() {
            break;
        }
    }
    let Some(mut pending) = pending else { return };
    pending.closed |= close;
    for path in pending.paths.iter().filter(|p| select(p)) {
        let _ = std::fs::remove_file(path);
    }
}

/// Writes `path` atomically with the bytes `write` produces, through a
/// symlink to the file it names. An existing file keeps its permissions; a
/// new one gets those an ordinary new file would (the temporary file is
/// private until then).
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<&std::fs::File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let target = crate::input::write_target(path);
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let kept = std::fs::metadata(&target)
        .ok()
        .filter(std::fs::Metadata::is_file)
        .map(|m| m.permissions());
    let mut builder = tempfile::Builder::new();
    builder.prefix(".strahl-").suffix(".partial");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let (temp, registered) = Registered::create(&builder, dir)?;
    {
        let mut out = BufWriter::new(temp.as_file());
        write(&mut out)?;
        out.flush()?;
    }
    if let Some(permissions) = kept {
        temp.as_file().set_permissions(permissions)?;
    }
    temp.as_file().sync_all()?;
    temp.persist(&target).map_err(|e| e.error)?;
    drop(registered);
    Ok(())
}

/// Whether a file could be written at `path` (through a symlink, as
/// [`write_atomically`] writes): its folder exists and takes a new file, and
/// the path is no folder. Checked by making a temporary file there and
/// removing it, so that a render finds out before it starts, not after.
pub fn check_writable(path: &Path) -> std::io::Result<()> {
    let target = crate::input::write_target(path);
    if target.is_dir() {
        return Err(std::io::Error::other("this is a folder, not a file"));
    }
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".strahl-").suffix(".partial");
    let (temp, registered) = Registered::create(&builder, dir)?;
    drop(temp);
    drop(registered);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(path: &Path, text: &str) -> std::io::Result<()> {
        write_atomically(path, |out| out.write_all(text.as_bytes()))
    }

    #[test]
    fn a_failed_write_leaves_the_target_and_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.png");
        write(&path, "old").unwrap();
        let failed = write_atomically(&path, |_| Err(std::io::Error::other("disk full")));
        assert!(failed.is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        assert!(!pending().paths.iter().any(|p| p.starts_with(dir.path())));
    }

    #[cfg(unix)]
    #[test]
    fn symlinks_are_written_through_and_modes_kept() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.png");
        write(&real, "old").unwrap();
        std::fs::set_permissions(&real, std::fs::Permissions::from_mode(0o600)).unwrap();
        let link = dir.path().join("link.png");
        std::os::unix::fs::symlink("real.png", &link).unwrap();
        write(&link, "new").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        let mode = std::fs::metadata(&real).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o600);
        // A dangling link makes its target.
        let dangling = dir.path().join("dangling.png");
        std::os::unix::fs::symlink("made.png", &dangling).unwrap();
        write(&dangling, "made").unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.path().join("made.png")).unwrap(),
            "made"
        );
    }

    #[test]
    fn pending_files_are_removed_on_request() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.png");
        let result = write_atomically(&path, |out| {
            out.write_all(b"part")?;
            out.flush()?;
            remove_pending_where(|p| p.starts_with(dir.path()), false);
            Ok(())
        });
        // The temporary file was taken away under the write, as a signal
        // handler does before exiting: nothing is left, not even the target.
        assert!(result.is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
