//! The partial file a run writes, and how it gets its place: checked before anything is touched,
//! locked while a run writes it, renamed over the target only when allowed.

use std::fs::File;
use std::os::unix::fs::MetadataExt;
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};

/// The suffix of the file a run writes before it renames it into place.
pub const PARTIAL_SUFFIX: &str = ".partial";

/// Why a recording file cannot be written, finished or recovered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FileError {
    /// The place cannot take a file (no folder, a folder, no permission).
    #[error("cannot write {path}: {reason}")]
    Unwritable {
        /// The target.
        path: String,
        /// Why.
        reason: String,
    },
    /// The target exists and may not be replaced.
    #[error("{path} already exists; pass --force to replace it, or choose another file")]
    Exists {
        /// The target.
        path: String,
    },
    /// Another run holds the partial file.
    #[error("another run is writing {path} right now (it holds {partial}); wait for it to end, or choose another file")]
    Busy {
        /// The target.
        path: String,
        /// Its partial file.
        partial: String,
    },
    /// The partial file of an earlier run is still there.
    #[error("{partial} holds what an earlier run wrote before it stopped unfinished (it was killed, or its disk filled up); make it complete with `confine recover {partial}`, or delete it, then run again")]
    Leftover {
        /// The partial file.
        partial: String,
    },
    /// The target was created by someone else during the run.
    #[error("{target} appeared while this run was recording, and --save and --table never replace a file unless --force is given; this run's complete file is kept in {partial}")]
    AppearedMeanwhile {
        /// The target.
        target: String,
        /// Where this run's recording is.
        partial: String,
    },
    /// Writing failed.
    #[error("writing {path} failed: {reason}")]
    Write {
        /// The file.
        path: String,
        /// The cause.
        reason: String,
    },
    /// A partial file cannot be recovered.
    #[error("cannot recover {path}: {reason}")]
    Recover {
        /// The partial file.
        path: String,
        /// Why.
        reason: String,
    },
}

/// `out.rrd` → `out.rrd.partial`.
pub fn partial_path(target: &Path) -> PathBuf {
    let mut name = target.as_os_str().to_owned();
    name.push(PARTIAL_SUFFIX);
    PathBuf::from(name)
}

pub(super) fn shown(path: &Path) -> String {
    path.display().to_string()
}

pub(super) fn lock(file: &File, exclusive: bool) -> std::io::Result<bool> {
    let operation = if exclusive {
        libc::LOCK_EX
    } else {
        libc::LOCK_SH
    } | libc::LOCK_NB;
    // SAFETY: flock on a file descriptor this function borrows; no memory is involved.
    if unsafe { libc::flock(file.as_raw_fd(), operation) } == 0 {
        return Ok(true);
    }
    let error = std::io::Error::last_os_error();
    if error.kind() == std::io::ErrorKind::WouldBlock {
        Ok(false)
    } else {
        Err(error)
    }
}

/// Checks, without touching anything, that a recording can be written to `target`: its folder
/// exists, it is not a folder, it does not exist unless `replace`, and no other run is writing it
/// or left it unfinished.
pub fn check(target: &Path, replace: bool) -> Result<(), FileError> {
    check_target(target, replace)?;
    check_partial(target, &partial_path(target))
}

/// `target` can be written: its folder exists, it is not a folder, and it does not exist unless
/// `replace`.
pub(super) fn check_target(target: &Path, replace: bool) -> Result<(), FileError> {
    let unwritable = |reason: String| FileError::Unwritable {
        path: shown(target),
        reason,
    };
    if target.is_dir() {
        return Err(unwritable("it is a folder; name a file in it".to_string()));
    }
    if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty()) {
        if parent.exists() && !parent.is_dir() {
            return Err(unwritable(format!("{} is not a folder", parent.display())));
        }
        if !parent.exists() {
            return Err(unwritable(format!(
                "the folder {} does not exist",
                parent.display()
            )));
        }
    }
    if !replace && target.symlink_metadata().is_ok() {
        return Err(FileError::Exists {
            path: shown(target),
        });
    }
    Ok(())
}

/// The partial file of `target` is free: not a folder, not locked by a run writing it, and not
/// the unfinished recording of an earlier run.
pub(super) fn check_partial(target: &Path, partial: &Path) -> Result<(), FileError> {
    let unwritable = |reason: String| FileError::Unwritable {
        path: shown(target),
        reason,
    };
    if partial.is_dir() {
        return Err(unwritable(format!(
            "{} is a folder, and a run writes its recording there first",
            partial.display()
        )));
    }
    if let Ok(file) = File::open(partial) {
        match lock(&file, false) {
            Ok(false) => {
                return Err(FileError::Busy {
                    path: shown(target),
                    partial: shown(partial),
                })
            }
            Ok(true) if file.metadata().is_ok_and(|m| m.len() > 0) => {
                return Err(FileError::Leftover {
                    partial: shown(partial),
                })
            }
            _ => {}
        }
    }
    Ok(())
}

/// Opens `partial` for writing with an exclusive lock, insisting that the locked file is still the
/// one at that path (a run that just finished renames its own partial file away).
pub(super) fn open_locked(target: &Path, partial: &Path) -> Result<File, FileError> {
    let unwritable = |reason: String| FileError::Unwritable {
        path: shown(target),
        reason,
    };
    for _ in 0..16 {
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(partial)
            .map_err(|e| unwritable(format!("{}: {e}", partial.display())))?;
        if !lock(&file, true).map_err(|e| unwritable(e.to_string()))? {
            return Err(FileError::Busy {
                path: shown(target),
                partial: shown(partial),
            });
        }
        let opened = file.metadata().map_err(|e| unwritable(e.to_string()))?;
        let same = std::fs::symlink_metadata(partial)
            .is_ok_and(|now| now.ino() == opened.ino() && now.dev() == opened.dev());
        if !same {
            continue;
        }
        if opened.len() > 0 {
            return Err(FileError::Leftover {
                partial: shown(partial),
            });
        }
        return Ok(file);
    }
    Err(unwritable(format!(
        "{} keeps being replaced by other runs",
        partial.display()
    )))
}

/// Removes the temporary file of a `recover` that was killed (nothing else writes `path`, and
/// the partial file it read is intact); one that a running `recover` holds stays.
pub(super) fn clear_stale_recovery(path: &Path) {
    let Ok(file) = std::fs::OpenOptions::new().write(true).open(path) else {
        return;
    };
    if lock(&file, true).unwrap_or(false) {
        let _ = std::fs::remove_file(path);
    }
}

/// The cause of a failed write in a user's words: a full disk, a used-up quota, `ulimit -f`.
pub(super) fn describe_io(io: &std::io::Error) -> String {
    match io.raw_os_error() {
        Some(libc::ENOSPC) => format!("the disk is full ({io})"),
        Some(libc::EDQUOT) => format!("the disk quota is used up ({io})"),
        Some(libc::EFBIG) => {
            format!("the file reached the size limit of this process, `ulimit -f` ({io})")
        }
        _ => io.to_string(),
    }
}

/// Where `recover` writes the complete file beside `target` until it is in place: never the
/// partial file it reads.
pub(super) fn recovering_path(target: &Path) -> PathBuf {
    let mut name = target.as_os_str().to_owned();
    name.push(".recovering");
    PathBuf::from(name)
}

/// Renames a complete `partial` file to `target` (never over an existing file unless
/// `replace`), durably.
pub(super) fn place(partial: &Path, target: &Path, replace: bool) -> Result<(), FileError> {
    let result = if replace {
        std::fs::rename(partial, target)
    } else {
        rename_no_replace(partial, target)
    };
    result.map_err(|e| {
        if !replace && e.kind() == std::io::ErrorKind::AlreadyExists {
            FileError::AppearedMeanwhile {
                target: shown(target),
                partial: shown(partial),
            }
        } else {
            FileError::Write {
                path: shown(target),
                reason: format!("renaming {} into place: {e}", shown(partial)),
            }
        }
    })?;
    // The rename is durable only once the folder is written.
    let folder = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if let Ok(dir) = File::open(folder) {
        let _ = dir.sync_all();
    }
    Ok(())
}

/// `rename` that fails with `AlreadyExists` instead of replacing `to`.
pub(super) fn rename_no_replace(from: &Path, to: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::ffi::CString;
        use std::os::unix::ffi::OsStrExt;
        let c = |p: &Path| {
            CString::new(p.as_os_str().as_bytes())
                .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))
        };
        let (from_c, to_c) = (c(from)?, c(to)?);
        // SAFETY: both arguments are valid NUL-terminated paths that outlive the call.
        let result = unsafe {
            libc::renameat2(
                libc::AT_FDCWD,
                from_c.as_ptr(),
                libc::AT_FDCWD,
                to_c.as_ptr(),
                libc::RENAME_NOREPLACE,
            )
        };
        if result == 0 {
            return Ok(());
        }
        let error = std::io::Error::last_os_error();
        // Filesystems without RENAME_NOREPLACE: a hard link refuses an existing name too.
        if !matches!(
            error.raw_os_error(),
            Some(libc::EINVAL) | Some(libc::ENOSYS)
        ) {
            return Err(error);
        }
    }
    std::fs::hard_link(from, to)?;
    std::fs::remove_file(from)
}

/// Space left for an unprivileged writer on the filesystem that holds `path`'s folder.
pub fn free_bytes(path: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let c_path = std::ffi::CString::new(folder.as_os_str().as_bytes()).ok()?;
    let mut stats = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: a valid NUL-terminated path and a pointer to space for one statvfs.
    if unsafe { libc::statvfs(c_path.as_ptr(), stats.as_mut_ptr()) } != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it filled the struct.
    let stats = unsafe { stats.assume_init() };
    // Pseudo filesystems (/proc, /sys) have no size at all: their free space means nothing.
    if stats.f_blocks == 0 {
        return None;
    }
    Some(stats.f_bavail.saturating_mul(stats.f_frsize))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_existing_file_is_kept_unless_replacing_is_asked_for_and_a_leftover_is_named() {
        let dir = std::env::temp_dir().join(format!("confine-partial-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("kept.rrd");
        std::fs::write(&path, b"earlier run").unwrap();
        assert!(matches!(check(&path, false), Err(FileError::Exists { .. })));
        assert!(check(&path, true).is_ok());
        assert_eq!(std::fs::read(&path).unwrap(), b"earlier run");
        let err = check(&dir, true).unwrap_err();
        assert!(err.to_string().contains("is a folder"), "{err}");
        std::fs::write(partial_path(&path), b"a killed run").unwrap();
        assert!(matches!(
            check(&path, true),
            Err(FileError::Leftover { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
