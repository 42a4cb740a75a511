//! Output that never leaves a half-written file or folder: data goes to a
//! temporary beside the target, renamed into place only once complete, and
//! removed on error, on a signal ([`remove_pending`]) or, after a kill that
//! left no chance to clean up, by the next run writing the same target.

mod dir;
mod pending;

pub use dir::{
    AtomicDir, MARKER, check_not_input, check_replaceable, complete_output, mark_output,
};
pub use pending::{interrupted, remove_pending, user_message};

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|e| Error::io(path, e))?;
    f.commit()
}

/// A file being written; it appears under its final name only on
/// [`AtomicFile::commit`]. Dropped without commit, it leaves nothing behind.
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing a file that will be named `path`.
    pub fn create(path: &Path) -> Result<Self> {
        let temp = pending::sibling(path, "tmp")
            .ok_or_else(|| Error::invalid(format!("{}: not a file name", path.display())))?;
        if path.is_dir() {
            return Err(Error::invalid(format!(
                "{}: is a folder; give a file name",
                path.display()
            )));
        }
        pending::remove_stale(path);
        let file = File::create(&temp).map_err(|e| Error::io(path, e))?;
        pending::register(&temp, path, false);
        Ok(AtomicFile {
            target: path.to_path_buf(),
            temp,
            writer: Some(BufWriter::new(file)),
        })
    }

    /// Where the file is being written until it is committed (what was
    /// written so far can be read back there after a flush).
    pub fn path_in_progress(&self) -> &Path {
        &self.temp
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<()> {
        if let Some(w) = self.writer.take() {
            let file = w
                .into_inner()
                .map_err(|e| Error::io(&self.target, e.into_error()))?;
            file.sync_all().map_err(|e| Error::io(&self.target, e))?;
        }
        let renamed = pending::while_locked(|| std::fs::rename(&self.temp, &self.target));
        if let Err(e) = renamed {
            let _ = std::fs::remove_file(&self.temp);
            pending::unregister(&self.temp);
            return Err(Error::io(&self.target, e));
        }
        pending::unregister(&self.temp);
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.writer {
            Some(w) => w.write(buf),
            None => Err(std::io::Error::other("file already committed")),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.writer {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
            pending::unregister(&self.temp);
        }
    }
}

/// A scratch file beside an output (frames spooled before the header that
/// counts them can be written, say): registered like every temporary, and
/// removed when dropped.
pub struct TempFile {
    path: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl TempFile {
    /// A scratch file for the output `target`, `kind` telling it apart
    /// from the output's own temporary.
    pub fn create(target: &Path, kind: &str) -> Result<Self> {
        let path = pending::sibling(target, kind)
            .ok_or_else(|| Error::invalid(format!("{}: not a file name", target.display())))?;
        pending::remove_stale(target);
        let file = File::create(&path).map_err(|e| Error::io(target, e))?;
        pending::register(&path, target, false);
        Ok(TempFile {
            path,
            writer: Some(BufWriter::new(file)),
        })
    }

    /// Where the scratch file is.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes what was written, so that it can be read back at [`TempFile::path`].
    pub fn finish_writing(&mut self) -> std::io::Result<()> {
        match self.writer.take() {
            Some(w) => w.into_inner().map(drop).map_err(|e| e.into_error()),
            None => Ok(()),
        }
    }
}

impl Write for TempFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.writer {
            Some(w) => w.write(buf),
            None => Err(std::io::Error::other("scratch file already finished")),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.writer {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        self.writer.take();
        let _ = std::fs::remove_file(&self.path);
        pending::unregister(&self.path);
    }
}
