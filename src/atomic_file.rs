//! Writing files so that an interrupted write never leaves a half-written file: the content goes
//! to a temporary file in the same folder, is flushed and synced, then renamed over the target.
//!
//! A target that exists and is not a regular file (`/dev/null`, `/dev/stdout`, a named pipe)
//! is written to directly: renaming over it would replace the device with a file.

use std::io::{BufWriter, Write};
use std::path::Path;

use crate::error::{Error, Result};

/// Whether an existing file may be replaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overwrite {
    /// Replace an existing file.
    Allow,
    /// Refuse with an error if the file exists.
    Refuse,
}

/// Write `path` atomically with the bytes produced by `fill`.
pub fn write_atomically(
    path: &Path,
    overwrite: Overwrite,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    if let Ok(meta) = std::fs::metadata(path)
        && !meta.is_file()
        && !meta.is_dir()
    {
        return write_in_place(path, fill);
    }
    let temp = temp_file_beside(path, overwrite, "")?;
    {
        let mut writer = BufWriter::new(temp.as_file());
        fill(&mut writer).map_err(|e| Error::io(path, e))?;
        writer.flush().map_err(|e| Error::io(path, e))?;
    }
    move_into_place(temp, path)
}

/// Write `path` atomically with a writer that takes a file name rather than a stream (an image
/// encoder): `fill` writes the temporary file it is given, named with `suffix` (its format may
/// be chosen by it), which then replaces `path`.
pub fn write_atomically_to_path(
    path: &Path,
    overwrite: Overwrite,
    suffix: &str,
    fill: impl FnOnce(&Path) -> Result<()>,
) -> Result<()> {
    let temp = temp_file_beside(path, overwrite, suffix)?;
    fill(temp.path())?;
    move_into_place(temp, path)
}

/// The temporary file that will replace `path`: in its folder, with its future mode; an
/// existing `path` is refused unless `overwrite` allows it.
fn temp_file_beside(
    path: &Path,
    overwrite: Overwrite,
    suffix: &str,
) -> Result<tempfile::NamedTempFile> {
    if overwrite == Overwrite::Refuse && path.exists() {
        return Err(Error::file(
            path,
            "already exists; refusing to overwrite it (use --force to replace it)",
        ));
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    temp_file_for(path, dir, suffix).map_err(|e| Error::io(path, e))
}

/// Sync the finished temporary file and rename it over `path`.
fn move_into_place(temp: tempfile::NamedTempFile, path: &Path) -> Result<()> {
    temp.as_file().sync_all().map_err(|e| Error::io(path, e))?;
    temp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// A temporary file in `dir` with the mode `path` should end up with: the existing file's, or
/// for a new file the usual one (0666 less the umask, as `File::create` gives), never the
/// owner-only mode temporary files are made with.
fn temp_file_for(
    path: &Path,
    dir: &Path,
    suffix: &str,
) -> std::io::Result<tempfile::NamedTempFile> {
    let existing = std::fs::metadata(path).ok().map(|m| m.permissions());
    let temp = new_file_builder().suffix(suffix).tempfile_in(dir)?;
    if let Some(permissions) = existing {
        temp.as_file().set_permissions(permissions)?;
    }
    Ok(temp)
}

#[cfg(unix)]
fn new_file_builder<'a, 'b>() -> tempfile::Builder<'a, 'b> {
    use std::os::unix::fs::PermissionsExt;
    let mut builder = tempfile::Builder::new();
    builder.permissions(std::fs::Permissions::from_mode(0o666));
    builder
}

#[cfg(not(unix))]
fn new_file_builder<'a, 'b>() -> tempfile::Builder<'a, 'b> {
    tempfile::Builder::new()
}

/// Write straight into an existing special file (device or pipe).
fn write_in_place(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    let mut writer = BufWriter::new(file);
    fill(&mut writer).map_err(|e| Error::io(path, e))?;
    writer.flush().map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_fill_leaves_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.txt");
        std::fs::write(&path, "old").unwrap();
        let err = write_atomically(&path, Overwrite::Allow, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("interrupted"))
        });
        assert!(err.is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_written_to_not_replaced() {
        let null = Path::new("/dev/null");
        write_atomically(null, Overwrite::Refuse, |w| w.write_all(b"discarded")).unwrap();
        let meta = std::fs::metadata(null).unwrap();
        assert!(!meta.is_file(), "/dev/null must stay a device");
    }

    #[cfg(unix)]
    #[test]
    fn a_new_file_gets_the_usual_mode_and_a_replaced_one_keeps_its_own() {
        use std::os::unix::fs::PermissionsExt;
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let dir = tempfile::tempdir().unwrap();
        let created = dir.path().join("created.txt");
        std::fs::File::create(&created).unwrap();
        let path = dir.path().join("x.txt");
        write_atomically(&path, Overwrite::Refuse, |w| w.write_all(b"new")).unwrap();
        assert_eq!(mode(&path), mode(&created), "as File::create makes it");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_atomically(&path, Overwrite::Allow, |w| w.write_all(b"newer")).unwrap();
        assert_eq!(mode(&path), 0o640);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "newer");
    }

    #[test]
    fn refuses_to_overwrite_when_asked() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.txt");
        write_atomically(&path, Overwrite::Refuse, |w| w.write_all(b"new")).unwrap();
        let err = write_atomically(&path, Overwrite::Refuse, |w| w.write_all(b"newer"));
        assert!(err.unwrap_err().to_string().contains("already exists"));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
    }
}
