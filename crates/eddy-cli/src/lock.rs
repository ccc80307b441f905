//! One run per output folder: `eddy run` holds `DIR/.eddy.lock` (its
//! process id) while it writes there, so a second run into the same
//! folder stops at once with a message instead of mixing or replacing the
//! first one's frames. A lock left by a run that was killed is taken over
//! where the system shows that process is gone (Linux's `/proc`);
//! elsewhere the message says to delete it.

use std::fs::OpenOptions;
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

/// The lock file's name in the output folder.
pub const LOCK: &str = ".eddy.lock";

/// A held lock; dropping it removes the file.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
}

impl OutputLock {
    /// Takes the lock on `dir` (which exists). This is also the first
    /// write into the folder, so an unwritable folder is found before any
    /// step is computed.
    ///
    /// # Errors
    /// A message naming the folder: another live run holds it, or the
    /// folder cannot be written.
    pub fn take(dir: &Path) -> Result<Self, String> {
        let path = dir.join(LOCK);
        for _ in 0..2 {
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut file) => {
                    let _ = writeln!(file, "{}", std::process::id());
                    return Ok(OutputLock { path });
                }
                Err(e) if e.kind() == ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path)
                        .ok()
                        .and_then(|s| s.trim().parse::<u32>().ok());
                    match holder {
                        Some(pid) if gone(pid) => {
                            // A killed run's lock: take it over.
                            let _ = std::fs::remove_file(&path);
                        }
                        Some(pid) => {
                            return Err(format!(
                                "another eddy run (process {pid}) is writing to {}; wait for it, or choose another --out{}",
                                dir.display(),
                                stale_hint(&path)
                            ));
                        }
                        None => {
                            return Err(format!(
                                "{} holds an unreadable lock{}",
                                dir.display(),
                                stale_hint(&path)
                            ));
                        }
                    }
                }
                Err(e) => {
                    return Err(format!(
                        "cannot write to the output folder {}: {e}",
                        dir.display()
                    ));
                }
            }
        }
        Err(format!(
            "cannot take the lock {} (another run keeps taking it)",
            path.display()
        ))
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether process `pid` has certainly ended: only where `/proc` shows
/// processes (Linux); elsewhere a lock is never presumed stale.
fn gone(pid: u32) -> bool {
    let proc = Path::new("/proc");
    proc.join("self").exists() && !proc.join(pid.to_string()).exists()
}

fn stale_hint(path: &Path) -> String {
    format!(
        " (if no run is using it, delete {} and try again)",
        path.display()
    )
}
