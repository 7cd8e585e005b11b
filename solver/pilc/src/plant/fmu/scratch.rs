//! Where pilc unpacks FMUs: `<temp dir>/pilc-fmu-<uid>/<pid>-<random>/` (`pilc-fmu` where
//! there are no user ids), one folder per process,
//! holding a `lock` file the process keeps locked (`File::try_lock`, as the run folders'
//! lock) and one folder per open FMU. An FMU's folder goes when its import is dropped and the
//! process folder when its last FMU goes; a process killed or crashed leaves its folder, whose
//! lock the system released with the process, so every new [`process_dir`] call first removes
//! the folders whose lock it can take. A folder is locked before it gets its public name
//! (created as `.<pid>-<random>`, renamed once locked), so a folder with a public name and a
//! free lock is always a dead one.

use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, Weak};

/// The name of the lock file inside a process folder.
const LOCK: &str = "lock";

/// This process's folder, locked while it exists; removed when the last FMU in it goes.
#[derive(Debug)]
pub struct ProcessDir {
    path: PathBuf,
    /// Held for the life of the folder.
    _lock: File,
}

impl ProcessDir {
    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for ProcessDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

static CURRENT: Mutex<Weak<ProcessDir>> = Mutex::new(Weak::new());

/// Where every process of this user puts its folder.
#[cfg(unix)]
pub fn root() -> PathBuf {
    use std::os::unix::fs::MetadataExt;
    // The temp dir's owner stands for this user where `getuid` is not at hand.
    let uid =
        own_uid().unwrap_or_else(|| std::fs::metadata(std::env::temp_dir()).map_or(0, |m| m.uid()));
    std::env::temp_dir().join(format!("pilc-fmu-{uid}"))
}

/// Where every process puts its folder.
#[cfg(not(unix))]
pub fn root() -> PathBuf {
    std::env::temp_dir().join("pilc-fmu")
}

#[cfg(target_os = "linux")]
fn own_uid() -> Option<u32> {
    // SAFETY: getuid has no arguments and cannot fail.
    Some(unsafe { libc::getuid() })
}

#[cfg(all(unix, not(target_os = "linux")))]
fn own_uid() -> Option<u32> {
    None
}

/// Makes `root` and checks that it is a folder of this user, not a link someone else put
/// there (the temp dir is shared).
fn make_root(root: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(root)?;
    let meta = std::fs::symlink_metadata(root)?;
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::MetadataExt;
        if own_uid() != Some(meta.uid()) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::PermissionDenied,
                format!("{} belongs to another user", root.display()),
            ));
        }
    }
    if !meta.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{} is not a folder", root.display()),
        ));
    }
    Ok(())
}

/// This process's folder (made when there is none), after removing the folders of processes
/// that are gone.
pub fn process_dir() -> std::io::Result<Arc<ProcessDir>> {
    let root = root();
    make_root(&root)?;
    let mut current = CURRENT.lock().unwrap_or_else(|e| e.into_inner());
    let own = current.upgrade();
    remove_dead(&root, own.as_deref().map(ProcessDir::path));
    if let Some(dir) = own {
        return Ok(dir);
    }
    let pending = tempfile::Builder::new()
        .prefix(&format!(".{}-", std::process::id()))
        .tempdir_in(&root)?;
    let lock = File::create(pending.path().join(LOCK))?;
    lock.try_lock().map_err(std::io::Error::from)?;
    let name = pending
        .path()
        .file_name()
        .and_then(|n| n.to_str())
        .map(|n| n.trim_start_matches('.').to_string())
        .unwrap_or_default();
    let path = root.join(name);
    std::fs::rename(pending.path(), &path)?;
    // Renamed away: nothing left for the TempDir to remove.
    let _ = pending.keep();
    let dir = Arc::new(ProcessDir { path, _lock: lock });
    *current = Arc::downgrade(&dir);
    Ok(dir)
}

/// Removes every folder in `root` but `own` whose owner is gone. Best effort: a folder that
/// cannot be removed now is tried again at the next call.
fn remove_dead(root: &Path, own: Option<&Path>) {
    let Ok(entries) = std::fs::read_dir(root) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if Some(path.as_path()) == own || !path.is_dir() {
            continue;
        }
        let name = entry.file_name().to_string_lossy().into_owned();
        let dead = match name.strip_prefix('.') {
            // Still being made, or its maker died before it was locked.
            Some(pending) => pending
                .split('-')
                .next()
                .and_then(|pid| pid.parse::<u32>().ok())
                .is_some_and(|pid| !alive(pid)),
            None => unlocked(&path.join(LOCK)),
        };
        if dead {
            let _ = std::fs::remove_dir_all(&path);
        }
    }
}

/// Whether nobody holds the lock file at `path` (or it is gone: a folder half removed).
fn unlocked(path: &Path) -> bool {
    match File::open(path) {
        Ok(f) => match f.try_lock() {
            Ok(()) => true,
            Err(TryLockError::WouldBlock) => false,
            Err(TryLockError::Error(_)) => false,
        },
        Err(e) => e.kind() == std::io::ErrorKind::NotFound,
    }
}

/// Whether process `pid` exists (then its pending folder may still be renamed).
#[cfg(target_os = "linux")]
fn alive(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return true;
    };
    // SAFETY: signal 0 only checks that the process exists; no memory is touched.
    let rc = unsafe { libc::kill(pid, 0) };
    rc == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

/// Elsewhere a pending folder is never taken for dead.
#[cfg(not(target_os = "linux"))]
fn alive(_pid: u32) -> bool {
    true
}
