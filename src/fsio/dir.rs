//! Output folders written whole or not at all, under one policy for every
//! command: a new folder is made; an existing one is replaced only when the
//! caller says so (`--force`), and only if it is an earlier output of
//! primtrack holding nothing but what primtrack wrote there.

use super::pending;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file in every output folder that lists what primtrack wrote there.
pub const MARKER: &str = ".primtrack.json";

#[derive(Serialize, Deserialize)]
struct Marker {
    /// The command that wrote the folder.
    command: String,
    /// Every file and folder it wrote, relative, with `/` separators.
    files: Vec<String>,
}

/// A folder being written; it appears under its final name only on
/// [`AtomicDir::commit`]. Dropped without commit (an error, a panic), it
/// leaves nothing behind.
pub struct AtomicDir {
    target: PathBuf,
    temp: PathBuf,
    command: String,
    replace: bool,
    done: bool,
}

impl AtomicDir {
    /// Starts writing folder `target` for `command` (the subcommand's name,
    /// recorded in the folder). With `replace`, an earlier output may be
    /// replaced at commit; see the module's policy.
    pub fn create(target: &Path, command: &str, replace: bool) -> Result<AtomicDir> {
        check_replaceable(target, replace)?;
        pending::remove_stale(target);
        let temp = pending::sibling(target, "tmp")
            .ok_or_else(|| Error::invalid(format!("{}: not a folder name", target.display())))?;
        if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
        std::fs::create_dir(&temp).map_err(|e| Error::io(target, e))?;
        pending::register(&temp, target, true);
        Ok(AtomicDir {
            target: target.to_path_buf(),
            temp,
            command: command.to_string(),
            replace,
            done: false,
        })
    }

    /// The temporary folder to write into.
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// The folder's final name.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Records what was written and renames the folder into place,
    /// replacing an earlier output if that was allowed.
    pub fn commit(mut self) -> Result<()> {
        let marker = Marker {
            command: self.command.clone(),
            files: listing(&self.temp)?,
        };
        let text = serde_json::to_string_pretty(&marker)
            .map_err(|e| Error::invalid(format!("{}: {e}", self.target.display())))?;
        let marker_path = self.temp.join(MARKER);
        std::fs::write(&marker_path, text).map_err(|e| Error::io(self.target.join(MARKER), e))?;
        let (target, temp) = (&self.target, &self.temp);
        pending::while_locked(|| -> Result<()> {
            // Checked again: the folder may have changed during the run.
            check_replaceable(target, self.replace)?;
            if std::fs::symlink_metadata(target).is_ok() {
                let old = pending::sibling(target, "old").ok_or_else(|| {
                    Error::invalid(format!("{}: not a folder name", target.display()))
                })?;
                std::fs::rename(target, &old).map_err(|e| Error::io(target, e))?;
                if let Err(e) = std::fs::rename(temp, target) {
                    let _ = std::fs::rename(&old, target);
                    return Err(Error::io(target, e));
                }
                std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, e))
            } else {
                std::fs::rename(temp, target).map_err(|e| Error::io(target, e))
            }
        })?;
        pending::unregister(&self.temp);
        self.done = true;
        Ok(())
    }
}

impl Drop for AtomicDir {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.temp);
            pending::unregister(&self.temp);
        }
    }
}

/// Whether `target` may be written: absent, an empty folder, or (with
/// `replace`) an earlier output holding only what primtrack wrote.
pub fn check_replaceable(target: &Path, replace: bool) -> Result<()> {
    let Ok(meta) = std::fs::symlink_metadata(target) else {
        return Ok(());
    };
    let t = target.display();
    if meta.file_type().is_symlink() {
        return Err(Error::invalid(format!(
            "{t}: is a link; refusing to replace it (give the folder it points to)"
        )));
    }
    if !meta.is_dir() {
        return Err(Error::invalid(format!(
            "{t}: exists and is not a folder; refusing to replace it"
        )));
    }
    let mut entries = std::fs::read_dir(target).map_err(|e| Error::io(target, e))?;
    if entries.next().is_none() {
        return Ok(());
    }
    if !replace {
        return Err(Error::invalid(format!(
            "{t}: exists and is not empty (--force replaces an earlier output of primtrack)"
        )));
    }
    let text = match std::fs::read_to_string(target.join(MARKER)) {
        Ok(text) => text,
        Err(_) => {
            return Err(Error::invalid(format!(
                "{t}: is not an output of primtrack (it has no {MARKER}); refusing to replace it"
            )));
        }
    };
    let marker: Marker = serde_json::from_str(&text).map_err(|e| {
        Error::format(
            target.join(MARKER),
            format!("{e}; refusing to replace the folder"),
        )
    })?;
    for entry in listing(target)? {
        if entry != MARKER && !marker.files.contains(&entry) {
            return Err(Error::invalid(format!(
                "{t}: holds {entry}, which primtrack did not write; refusing to replace the \
                 folder (move that away, or choose another folder)"
            )));
        }
    }
    Ok(())
}

/// The command that wrote output folder `dir`, with every file it lists
/// still there; `None` for anything else (absent, not primtrack's, or
/// missing a file it lists).
pub fn complete_output(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join(MARKER)).ok()?;
    let marker: Marker = serde_json::from_str(&text).ok()?;
    let all = marker
        .files
        .iter()
        .all(|f| std::fs::symlink_metadata(dir.join(f)).is_ok());
    all.then_some(marker.command)
}

/// Records, in folder `dir` that primtrack fills over time (a batch's
/// output), that `command` wrote what it now holds; written atomically.
pub fn mark_output(dir: &Path, command: &str) -> Result<()> {
    let marker = Marker {
        command: command.to_string(),
        files: listing(dir)?
            .into_iter()
            .filter(|f| f != MARKER && !f.starts_with('.'))
            .collect(),
    };
    let text = serde_json::to_string_pretty(&marker)
        .map_err(|e| Error::invalid(format!("{}: {e}", dir.display())))?;
    super::write_atomic(&dir.join(MARKER), text.as_bytes())
}

/// Every file and folder under `dir`, relative, sorted; links are listed,
/// not followed.
fn listing(dir: &Path) -> Result<Vec<String>> {
    let mut out = Vec::new();
    let mut stack = vec![PathBuf::new()];
    while let Some(rel) = stack.pop() {
        let here = dir.join(&rel);
        for entry in std::fs::read_dir(&here).map_err(|e| Error::io(&here, e))? {
            let entry = entry.map_err(|e| Error::io(&here, e))?;
            let rel_entry = rel.join(entry.file_name());
            let name = rel_entry
                .components()
                .map(|c| c.as_os_str().to_string_lossy())
                .collect::<Vec<_>>()
                .join("/");
            let ft = entry.file_type().map_err(|e| Error::io(entry.path(), e))?;
            if ft.is_dir() {
                stack.push(rel_entry);
            }
            out.push(name);
        }
    }
    out.sort();
    Ok(out)
}

/// Refuses an output path that is one of the inputs, a folder holding one,
/// or a path inside an input folder: writing it could destroy what is being
/// read.
pub fn check_not_input(output: &Path, inputs: &[&Path]) -> Result<()> {
    let out = absolute(output);
    for input in inputs {
        let inp = absolute(input);
        if inp.starts_with(&out) || (out.starts_with(&inp) && inp.is_dir()) {
            return Err(Error::invalid(format!(
                "{}: is also an input ({}); choose another output",
                output.display(),
                input.display()
            )));
        }
    }
    Ok(())
}

/// The path made absolute, with links resolved where it exists (its parent
/// where it does not yet).
fn absolute(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    match (p.parent(), p.file_name()) {
        (Some(parent), Some(name)) => {
            let parent = if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            };
            absolute(parent).join(name)
        }
        _ => std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn appears_only_on_commit_and_replaces_only_when_allowed() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("out");
        {
            let s = AtomicDir::create(&target, "test", false).unwrap();
            std::fs::create_dir(s.path().join("sub")).unwrap();
            std::fs::write(s.path().join("sub/x"), b"1").unwrap();
        }
        assert!(names(d.path()).is_empty(), "{:?}", names(d.path()));
        let s = AtomicDir::create(&target, "test", false).unwrap();
        std::fs::write(s.path().join("x"), b"1").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&target), [MARKER, "x"]);
        let err = AtomicDir::create(&target, "test", false).err().unwrap();
        assert!(err.to_string().contains("--force"), "{err}");

        // Replacing leaves only the new output: nothing stale of the old.
        let s = AtomicDir::create(&target, "test", true).unwrap();
        std::fs::write(s.path().join("y"), b"2").unwrap();
        s.commit().unwrap();
        assert_eq!(names(&target), [MARKER, "y"]);
        assert_eq!(names(d.path()), ["out"]);
    }

    #[test]
    fn never_replaces_what_primtrack_did_not_write() {
        let d = tempfile::tempdir().unwrap();
        let file = d.path().join("file");
        std::fs::write(&file, b"mine").unwrap();
        let err = AtomicDir::create(&file, "test", true).err().unwrap();
        assert!(err.to_string().contains("not a folder"), "{err}");
        assert_eq!(std::fs::read(&file).unwrap(), b"mine");

        let theirs = d.path().join("theirs");
        std::fs::create_dir(&theirs).unwrap();
        std::fs::write(theirs.join("a"), b"a").unwrap();
        let err = AtomicDir::create(&theirs, "test", true).err().unwrap();
        assert!(err.to_string().contains("not an output"), "{err}");

        // An earlier output with a user's file added, found at creation...
        let out = d.path().join("out");
        AtomicDir::create(&out, "test", false)
            .unwrap()
            .commit()
            .unwrap();
        std::fs::create_dir(out.join("notes")).unwrap();
        std::fs::write(out.join("notes/n.txt"), b"n").unwrap();
        let err = AtomicDir::create(&out, "test", true).err().unwrap();
        assert!(err.to_string().contains("notes"), "{err}");

        // ...or added while the run goes on, found at commit.
        std::fs::remove_dir_all(out.join("notes")).unwrap();
        let s = AtomicDir::create(&out, "test", true).unwrap();
        std::fs::write(out.join("late.txt"), b"l").unwrap();
        assert!(s.commit().is_err());
        assert_eq!(std::fs::read(out.join("late.txt")).unwrap(), b"l");
        assert_eq!(names(d.path()), ["file", "out", "theirs"]);
    }

    #[test]
    fn a_dead_process_leftovers_are_removed_by_the_next_run() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("out");
        // A process id that is not running: above the kernel's limit.
        let stale = d.path().join(".out.primtrack-tmp-4294967295");
        std::fs::create_dir(&stale).unwrap();
        std::fs::write(stale.join("frames.jsonl"), b"half").unwrap();
        let stale_file = d.path().join(".out.primtrack-old-4294967294");
        std::fs::write(&stale_file, b"old").unwrap();
        let other = d.path().join(".other.primtrack-tmp-4294967295");
        std::fs::write(&other, b"not ours to judge").unwrap();
        AtomicDir::create(&target, "test", false)
            .unwrap()
            .commit()
            .unwrap();
        assert_eq!(names(d.path()), [".other.primtrack-tmp-4294967295", "out"]);
    }

    #[test]
    fn pending_temporaries_are_named_as_the_target_in_messages() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("named");
        let s = AtomicDir::create(&target, "test", false).unwrap();
        let err = Error::io(
            s.path().join("frames.jsonl"),
            std::io::Error::other("disk full"),
        );
        let message = pending::user_message(&err.to_string());
        assert_eq!(
            message,
            format!("{}: disk full", target.join("frames.jsonl").display())
        );
    }

    #[test]
    fn outputs_that_are_inputs_are_refused() {
        let d = tempfile::tempdir().unwrap();
        let input = d.path().join("take.bvh");
        std::fs::write(&input, b"x").unwrap();
        let folder = d.path().join("set");
        std::fs::create_dir(&folder).unwrap();
        assert!(check_not_input(&input, &[&input]).is_err());
        // The same file by another spelling.
        let other = d.path().join("set/../take.bvh");
        assert!(check_not_input(&other, &[&input]).is_err());
        // A folder holding an input, a file inside an input folder.
        assert!(check_not_input(d.path(), &[&input]).is_err());
        assert!(check_not_input(&folder.join("plot.png"), &[&folder]).is_err());
        // Beside the inputs is fine.
        assert!(check_not_input(&d.path().join("out"), &[&input, &folder]).is_ok());
    }
}
