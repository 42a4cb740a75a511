//! What this process is writing under a temporary name: registered so that
//! a signal handler can remove it, so that messages can name the path the
//! user asked for, and named so that a later run can tell a dead process's
//! leftovers from a live one's.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// Temporaries in progress, with the final path each stands for.
static PENDING: Mutex<Vec<(PathBuf, PathBuf)>> = Mutex::new(Vec::new());

/// Every temporary folder this process has made, with its final path, for
/// [`user_message`] (errors are often printed after the temporary is gone).
static ALIASES: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

/// The part of a temporary's name that marks it as ours.
const TAG: &str = ".primtrack-";

/// `.{name}.primtrack-{kind}-{pid}` beside `target`.
pub(crate) fn sibling(target: &Path, kind: &str) -> Option<PathBuf> {
    let name = target.file_name()?;
    let mut s = std::ffi::OsString::from(".");
    s.push(name);
    s.push(format!("{TAG}{kind}-{}", std::process::id()));
    Some(target.with_file_name(s))
}

/// Registers a temporary standing for `target`; with `alias`, messages
/// that name it will name `target` instead (folders, whose files' errors
/// name paths inside the temporary; a file's errors name its target).
pub(crate) fn register(temp: &Path, target: &Path, alias: bool) {
    lock(&PENDING).push((temp.to_path_buf(), target.to_path_buf()));
    if alias {
        lock(&ALIASES).push((temp.display().to_string(), target.display().to_string()));
    }
}

/// Whether `path` lies inside a temporary folder this process is writing
/// (which is new, so holds no leftovers to look for).
pub(crate) fn inside_pending(path: &Path) -> bool {
    lock(&PENDING)
        .iter()
        .any(|(temp, _)| path.starts_with(temp) && path != temp)
}

/// Forgets a temporary (committed or removed).
pub(crate) fn unregister(temp: &Path) {
    lock(&PENDING).retain(|(t, _)| t != temp);
}

/// Runs `f` with the registry locked, so that a signal handler cannot
/// remove a temporary half-way through a commit's renames.
pub(crate) fn while_locked<R>(f: impl FnOnce() -> R) -> R {
    let _guard = lock(&PENDING);
    f()
}

/// Set once [`remove_pending`] has begun.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Whether [`remove_pending`] has begun: the process is being stopped, and
/// should leave exiting to whoever called it.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Removes every temporary still in progress (files and folders). For a
/// signal handler: after it, the process should exit without writing more.
pub fn remove_pending() {
    INTERRUPTED.store(true, Ordering::SeqCst);
    let pending = lock(&PENDING);
    for (temp, target) in pending.iter() {
        // Moved aside first, so that files the run is still creating under
        // the old name fail instead of landing in a folder being removed.
        match sibling(target, "del") {
            Some(doomed) if std::fs::rename(temp, &doomed).is_ok() => remove_any(&doomed),
            _ => remove_any(temp),
        }
    }
    // Keep the lock: a commit must not start renaming after the cleanup.
    std::mem::forget(pending);
}

/// `message` with every temporary path replaced by the path it stands for.
pub fn user_message(message: &str) -> String {
    let aliases = lock(&ALIASES);
    let mut out = message.to_string();
    for (temp, target) in aliases.iter().rev() {
        out = out.replace(temp.as_str(), target.as_str());
    }
    out
}

/// Removes leftovers of earlier runs for `target`: temporaries of our naming
/// whose process has ended (killed, say, with no chance to clean up).
pub(crate) fn remove_stale(target: &Path) {
    let (Some(parent), Some(name)) = (target.parent(), target.file_name()) else {
        return;
    };
    // Thousands of files go into a new folder: looking there each time
    // would cost a listing per file, and find nothing.
    if inside_pending(target) {
        return;
    }
    let parent = if parent.as_os_str().is_empty() {
        Path::new(".")
    } else {
        parent
    };
    let prefix = format!(".{}{TAG}", name.to_string_lossy());
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let file_name = file_name.to_string_lossy();
        let Some(rest) = file_name.strip_prefix(&prefix) else {
            continue;
        };
        let Some(pid) = rest.rsplit('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !process_alive(pid) {
            remove_any(&entry.path());
        }
    }
}

/// Whether a process with this id runs. Where that cannot be told (no
/// `/proc`), every other process's leftovers count as stale.
fn process_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    proc.join("self").exists() && proc.join(pid.to_string()).exists()
}

fn remove_any(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
