use std::fs::{File, OpenOptions};
use std::io::{BufWriter, ErrorKind, Write};
use std::path::{Path, PathBuf};

use crate::IoError;

/// Temporary names tried before giving up (each taken name is skipped).
const TEMP_TRIES: u32 = 64;

/// Creates a new temporary file beside `path`, `.<name>.<pid>.<k>.tmp`,
/// exclusively: a name that exists already (a file, or a link planted
/// there) is never opened, let alone followed, but skipped for the next.
fn create_temp(path: &Path) -> std::io::Result<(File, PathBuf)> {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let pid = std::process::id();
    for k in 0..TEMP_TRIES {
        let tmp = path.with_file_name(format!(".{name}.{pid}.{k}.tmp"));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(file) => return Ok((file, tmp)),
            Err(e) if e.kind() == ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::new(
        ErrorKind::AlreadyExists,
        format!("{TEMP_TRIES} temporary names beside it are all taken"),
    ))
}

/// Writes `path` atomically: `write` fills a new temporary file beside it
/// (created exclusively, never through an existing file or link), which is
/// flushed, synced and renamed over `path`. If anything fails the
/// temporary file is removed and `path` is untouched.
///
/// # Errors
/// The first I/O error, naming the file.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), IoError> {
    let (file, tmp) = create_temp(path).map_err(|e| IoError::new(path, e))?;
    let result = (|| {
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        let file = out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        IoError::new(path, e)
    })
}
