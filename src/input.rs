//! Opening the files strahl reads: regular files only (checked on the opened
//! handle, so a FIFO, a device or `/proc` trickery cannot stand in for one),
//! read with a bound on their size, known by their identity (device and inode)
//! rather than their spelling, and, for the files a model names, kept inside
//! the model's own folder tree unless the user allows more.

use std::fs::{File, Metadata};
use std::io::Read;
use std::path::{Path, PathBuf};

/// Why an input file cannot be used. The message never says more about a
/// refused reference than the reference itself.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// What the system said, in the words the loaders use.
#[must_use]
pub fn io_message(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied: the file cannot be read".into(),
        std::io::ErrorKind::OutOfMemory => "not enough memory to read the file".into(),
        _ => format!("cannot read the file: {e}"),
    }
}

/// Opens `path` for reading without waiting on it (a FIFO with no writer would
/// block `open` for ever) and refuses anything but a regular file, judged by
/// the opened handle, not by the name.
pub fn open_regular(path: &Path) -> Result<(File, Metadata), InputError> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| InputError(io_message(&e)))?;
    let meta = file.metadata().map_err(|e| InputError(io_message(&e)))?;
    if !meta.is_file() {
        return Err(InputError(format!(
            "not a regular file ({}); strahl reads only regular files",
            kind_of(&meta)
        )));
    }
    Ok((file, meta))
}

/// What kind of special file `meta` describes, for a message.
fn kind_of(meta: &Metadata) -> &'static str {
    if meta.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a plain file"
}

/// Reads the whole regular file at `path`, refusing one of more than `limit`
/// bytes before reading it, and one that grows past the limit while it is read
/// (files in `/proc` report no size). `flag` names what raises the limit.
pub fn read_bounded(path: &Path, limit: u64, flag: &str) -> Result<Vec<u8>, InputError> {
    let (file, meta) = open_regular(path)?;
    let too_large = |size: String| {
        InputError(format!(
            "the file has {size} bytes, more than the limit of {limit} (raise it with {flag})"
        ))
    };
    if meta.len() > limit {
        return Err(too_large(meta.len().to_string()));
    }
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(usize::try_from(meta.len()).unwrap_or(usize::MAX))
        .map_err(|_| InputError("not enough memory to read the file".into()))?;
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| InputError(io_message(&e)))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(format!("more than {limit}")));
    }
    Ok(bytes)
}

/// A file's identity: the same for every spelling of its path (`sub/../m.stl`,
/// a symlink to it, a hard link), different for different files.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileId(IdRepr);

#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum IdRepr {
    /// Device and inode of a file that exists.
    #[cfg(unix)]
    Inode(u64, u64),
    /// The canonical path: a file that exists on a system without inodes, or
    /// the canonical folder and name of a file that is yet to be written.
    Path(PathBuf),
}

impl FileId {
    /// The identity of the existing file at `path` (following symlinks).
    pub fn of(path: &Path) -> std::io::Result<FileId> {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            let meta = std::fs::metadata(path)?;
            Ok(FileId(IdRepr::Inode(meta.dev(), meta.ino())))
        }
        #[cfg(not(unix))]
        {
            Ok(FileId(IdRepr::Path(std::fs::canonicalize(path)?)))
        }
    }

    /// The identity of the file a write to `path` would replace: the existing
    /// file (through symlinks), or, for a new one, its canonical folder and
    /// name. `None` where neither can be known (the folder is missing).
    #[must_use]
    pub fn of_target(path: &Path) -> Option<FileId> {
        if let Ok(id) = FileId::of(path) {
            return Some(id);
        }
        let target = write_target(path);
        let name = target.file_name()?;
        let folder = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let folder = std::fs::canonicalize(folder).ok()?;
        Some(FileId(IdRepr::Path(folder.join(name))))
    }
}

/// The file a write to `path` lands in: `path` itself, or, where it is a
/// symlink (or a chain of them), the file it points to, so that writing
/// replaces the target and keeps the link. A dangling link's target is
/// returned as well: it is created.
#[must_use]
pub fn write_target(path: &Path) -> PathBuf {
    let mut current = path.to_path_buf();
    // A loop of links ends here; the write then fails with the system's word.
    for _ in 0..40 {
        match std::fs::read_link(&current) {
            Ok(link) => {
                current = match current.parent() {
                    Some(parent) if link.is_relative() => parent.join(link),
                    _ => link,
                };
            }
            Err(_) => break,
        }
    }
    current
}

/// The folders a model file may read from: its own folder tree and the ones
/// the user allows (`--allow-path`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AllowedPaths {
    /// Folders opened beyond a model's own, canonical.
    pub extra: Vec<PathBuf>,
}

impl AllowedPaths {
    /// Allows the folders named, which must exist.
    pub fn new(folders: &[PathBuf]) -> Result<AllowedPaths, InputError> {
        let extra = folders
            .iter()
            .map(|f| {
                std::fs::canonicalize(f).map_err(|e| {
                    InputError(format!("--allow-path {}: {}", f.display(), io_message(&e)))
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(AllowedPaths { extra })
    }

    /// Resolves `reference`, a file named inside the model file at `model`,
    /// and refuses it unless it lies inside the model's folder tree or an
    /// allowed folder, symlinks followed. The refusal names the reference
    /// only: not whether the target exists, nor anything of it.
    pub fn resolve(&self, model: &Path, reference: &str) -> Result<PathBuf, InputError> {
        let refused = || {
            InputError(format!(
                "`{}` is outside the model's folder; a model may name only files in its own \
                 folder tree (--allow-path DIR opens another)",
                crate::text::for_terminal(reference, 200)
            ))
        };
        let folder = match model.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let joined = folder.join(reference);
        let canonical_folder = std::fs::canonicalize(folder).ok();
        // Where the reference leads, symlinks followed; for a file that does
        // not exist, where it would be created, so that its missing name can
        // be said only when it lies inside.
        let target = std::fs::canonicalize(&joined)
            .ok()
            .or_else(|| where_missing_would_be(&joined))
            .ok_or_else(refused)?;
        let inside = |root: &Path| target.starts_with(root);
        if canonical_folder.as_deref().is_some_and(inside) || self.extra.iter().any(|r| inside(r)) {
            Ok(target)
        } else {
            Err(refused())
        }
    }
}

/// For a path that does not exist: the canonical path of its deepest existing
/// folder joined with the names below it, or `None` where that cannot be known
/// without following something (a `..` below a missing folder, a dangling
/// symlink, a folder that cannot be read).
fn where_missing_would_be(path: &Path) -> Option<PathBuf> {
    let mut missing = Vec::new();
    let mut head = path;
    loop {
        if let Ok(canonical) = std::fs::canonicalize(head) {
            // The first missing name must not be a link (a dangling one).
            let first = missing.last()?;
            if std::fs::symlink_metadata(canonical.join(first)).is_ok() {
                return None;
            }
            let mut out = canonical;
            out.extend(missing.iter().rev());
            return Some(out);
        }
        match std::fs::symlink_metadata(head) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            // There but not to be resolved: a dangling link, no permission.
            _ => return None,
        }
        missing.push(head.file_name()?.to_os_string());
        head = match head.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a.yaml");
        std::fs::write(&file, b"hello").unwrap();
        assert_eq!(read_bounded(&file, 5, "--x").unwrap(), b"hello");
        let err = read_bounded(&file, 4, "--x").unwrap_err();
        assert!(err.0.contains("limit of 4"), "{err}");
        let err = read_bounded(dir.path(), 100, "--x").unwrap_err();
        assert!(err.0.contains("a directory"), "{err}");
        #[cfg(unix)]
        {
            let err = read_bounded(Path::new("/dev/zero"), 100, "--x").unwrap_err();
            assert!(err.0.contains("a device"), "{err}");
        }
        let err = read_bounded(&dir.path().join("missing"), 100, "--x").unwrap_err();
        assert_eq!(err.0, "no such file");
    }

    #[test]
    fn identities_ignore_spelling() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let file = dir.path().join("m.stl");
        std::fs::write(&file, b"x").unwrap();
        let other = dir.path().join("n.stl");
        std::fs::write(&other, b"x").unwrap();
        let roundabout = dir.path().join("sub/../m.stl");
        assert_eq!(FileId::of(&file).unwrap(), FileId::of(&roundabout).unwrap());
        assert_ne!(FileId::of(&file).unwrap(), FileId::of(&other).unwrap());
        let new = dir.path().join("sub/../new.png");
        assert_eq!(
            FileId::of_target(&new),
            FileId::of_target(&dir.path().join("new.png"))
        );
    }

    #[test]
    fn references_stay_inside_the_models_folder() {
        let dir = tempfile::tempdir().unwrap();
        let models = dir.path().join("models");
        std::fs::create_dir_all(models.join("tex")).unwrap();
        std::fs::write(models.join("tex/a.bin"), b"x").unwrap();
        std::fs::write(dir.path().join("secret"), b"x").unwrap();
        let model = models.join("m.gltf");
        let allowed = AllowedPaths::default();
        assert!(allowed.resolve(&model, "tex/a.bin").is_ok());
        assert!(allowed.resolve(&model, "tex/../tex/a.bin").is_ok());
        assert!(allowed.resolve(&model, "missing.bin").is_ok());
        for outside in [
            "../secret",
            "../missing",
            "/etc/passwd",
            "/proc/self/environ",
        ] {
            let err = allowed.resolve(&model, outside).unwrap_err();
            assert!(err.0.contains("outside the model's folder"), "{err}");
        }
        let opened = AllowedPaths::new(&[dir.path().to_path_buf()]).unwrap();
        assert!(opened.resolve(&model, "../secret").is_ok());
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(dir.path().join("secret"), models.join("link")).unwrap();
            assert!(allowed.resolve(&model, "link").is_err());
            // Through a link to outside, a missing file is refused as an
            // existing one is: nothing tells them apart.
            std::os::unix::fs::symlink(dir.path(), models.join("out")).unwrap();
            let there = allowed.resolve(&model, "out/secret").unwrap_err();
            let missing = allowed.resolve(&model, "out/missing").unwrap_err();
            assert_eq!(there.0.replace("secret", "missing"), missing.0);
            std::os::unix::fs::symlink(dir.path().join("gone"), models.join("dangling")).unwrap();
            assert!(allowed.resolve(&model, "dangling").is_err());
            assert!(allowed.resolve(&model, "dangling/x").is_err());
        }
    }
}
