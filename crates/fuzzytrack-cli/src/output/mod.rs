//! Writing results: atomically, never over anything fuzzytrack did not write.
//!
//! A command writes its whole output folder under a temporary name beside the destination,
//! `.NAME.tmp-PID`, and renames it into place at the end, so that a reader never sees half a
//! result and a crash leaves the previous result untouched.
//!
//! **The marker.** Every folder fuzzytrack writes (by `compare`, `run`, `fis plot`, `merge`,
//! `sweep`, and any command that uses [`OutputDir`]) carries a small text file `.fuzzytrack`
//! at its top (see [`marker::marker_text`]: its first line is `# fuzzytrack output folder`,
//! then the program and its version). It is the only thing that lets `--force` replace an
//! existing destination:
//!
//! - a folder with the marker, or an empty folder, is replaced with `--force`;
//! - a symbolic link to a folder with the marker is kept: the folder it points to is
//!   replaced, in its own parent folder;
//! - anything else (a folder without the marker, a file, a link to anything else, a dangling
//!   link, a device) is never deleted: it is refused, with or without `--force`, as bad input
//!   (exit code 2). Deleting `.fuzzytrack` protects a folder from `--force`.
//!
//! **Temporary folders.** A temporary folder also holds `.fuzzytrack-writer` (process id and
//! host) until it is renamed into place. On Ctrl-C, SIGTERM or SIGHUP the temporary folders
//! being written are removed and the process then dies of the signal ([`interrupt`]). The
//! folders of processes that died without cleaning up (SIGKILL, a power cut) are removed the
//! next time fuzzytrack writes beside them, if they carry the marker, were written on this
//! host and their process is gone; anything else is reported and left alone ([`stale`]).
//!
//! **Flushing.** Every file is flushed to disk before the rename, all at once: one `fsync`
//! per file, issued from several threads so that the file system commits them together (one by
//! one, the dozen files of a comparison took 150 ms of journal commits).
//!
//! Names derived from data (a scenario's `name`, a rule base's variable names, a study
//! parameter) go through [`safe_name`]: one path component, never empty, hidden, `.` or `..`.

pub mod interrupt;
pub mod marker;
mod name;
pub mod stale;

pub use name::safe_name;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result, anyhow, bail};

use crate::{CliError, term};
use marker::{Existing, MARKER, WRITER, Writer};

/// An output folder being written.
pub struct OutputDir {
    dest: PathBuf,
    real: PathBuf,
    tmp: PathBuf,
    force: bool,
    committed: bool,
    /// Files written and not yet flushed to disk.
    unsynced: Mutex<Vec<PathBuf>>,
}

fn bad(message: String) -> CliError {
    CliError::BadInput(anyhow!(message))
}

/// Why an existing destination is refused; `None` when it may be replaced.
fn refusal(dest: &Path, existing: &Existing, force: bool) -> Option<String> {
    let shown = dest.display();
    match (existing, force) {
        (Existing::Nothing, _) | (Existing::Ours { .. } | Existing::Empty { .. }, true) => None,
        (Existing::Ours { .. } | Existing::Empty { .. }, false) => Some(format!(
            "output folder {shown} already exists; choose another with --out or replace it with --force"
        )),
        (Existing::Foreign(what), false) => Some(format!(
            "{shown} already exists and is {what}; choose another --out"
        )),
        (Existing::Foreign(what), true) => Some(format!(
            "{shown} is {what}: not replaced, even with --force (fuzzytrack replaces only the \
             folders it wrote, which carry a {MARKER} file); choose another --out, or move it \
             away yourself"
        )),
    }
}

impl OutputDir {
    /// Prepares to write `dest`. Fails (bad input) if something exists there and `force` is
    /// false, or if it exists and is not a folder fuzzytrack wrote (see the module doc).
    /// Cleans or reports stale temporary folders beside it.
    pub fn create(dest: &Path, force: bool) -> Result<Self, CliError> {
        let existing = marker::inspect(dest);
        if let Some(why) = refusal(dest, &existing, force) {
            return Err(bad(why));
        }
        let real = match &existing {
            Existing::Ours { real } | Existing::Empty { real } => real.clone(),
            _ => dest.to_path_buf(),
        };
        let Some(name) = real.file_name().map(|n| n.to_string_lossy().into_owned()) else {
            return Err(bad(format!(
                "--out {}: names no folder (give a folder's name)",
                dest.display()
            )));
        };
        let parent = match real.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent)
            .with_context(|| format!("cannot create {}", parent.display()))
            .map_err(CliError::Failed)?;
        for note in stale::clean(&parent) {
            term::note(&format!("fuzzytrack: {note}"));
        }
        let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        if fs::symlink_metadata(&tmp).is_ok() {
            // Only this process writes that name; a leftover of an earlier folder of ours.
            if !marker::is_marked(&tmp) {
                return Err(bad(format!(
                    "{} exists and fuzzytrack did not write it; move it away",
                    tmp.display()
                )));
            }
            fs::remove_dir_all(&tmp)
                .with_context(|| format!("cannot remove {}", tmp.display()))
                .map_err(CliError::Failed)?;
        }
        fs::create_dir(&tmp)
            .with_context(|| format!("cannot create {}", tmp.display()))
            .map_err(CliError::Failed)?;
        interrupt::register(&tmp);
        let out = Self {
            dest: dest.to_path_buf(),
            real,
            tmp,
            force,
            committed: false,
            unsynced: Mutex::new(Vec::new()),
        };
        out.write(WRITER, Writer::me().text().as_bytes())?;
        out.write(MARKER, marker::marker_text().as_bytes())?;
        Ok(out)
    }

    /// Path of `rel` inside the folder being written.
    pub fn path(&self, rel: &str) -> PathBuf {
        self.tmp.join(rel)
    }

    /// Writes a file inside the folder (flushed to disk by [`OutputDir::commit`]).
    pub fn write(&self, rel: &str, bytes: &[u8]) -> Result<()> {
        self.write_with(rel, |w| w.write_all(bytes))
    }

    /// Opens a file inside the folder to be written as the caller goes (a run's time series,
    /// while the run goes): unbuffered, for writes of large chunks; flushed to disk by
    /// [`OutputDir::commit`].
    pub fn stream(&self, rel: &str) -> Result<StreamFile> {
        let p = self.path(rel);
        let file = {
            let _g = interrupt::guard().ok_or_else(|| anyhow!("interrupted"))?;
            if !self.tmp.is_dir() {
                bail!("{} was removed while being written", self.tmp.display());
            }
            if let Some(dir) = p.parent() {
                fs::create_dir_all(dir)?;
            }
            fs::File::create(&p).with_context(|| format!("cannot write {}", p.display()))?
        };
        self.unsynced.lock().expect("not poisoned").push(p);
        Ok(StreamFile::new(file))
    }

    /// Writes a file inside the folder through a buffered writer, without holding the whole
    /// file in memory (flushed to disk by [`OutputDir::commit`]).
    pub fn write_with(
        &self,
        rel: &str,
        fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> Result<()> {
        let mut w = std::io::BufWriter::with_capacity(1 << 16, self.stream(rel)?);
        fill(&mut w)
            .and_then(|()| w.flush())
            .with_context(|| format!("cannot write {}", self.path(rel).display()))?;
        w.into_inner().map_err(|e| anyhow!("{}", e.error()))?;
        Ok(())
    }

    /// Flushes every file written so far to disk, several at a time.
    fn sync_all(&self) -> Result<()> {
        let files = std::mem::take(&mut *self.unsynced.lock().expect("not poisoned"));
        let sync = |p: &PathBuf| {
            fs::File::open(p)
                .and_then(|f| f.sync_all())
                .with_context(|| format!("cannot write {}", p.display()))
        };
        std::thread::scope(|s| {
            let threads: Vec<_> = files
                .chunks(files.len().div_ceil(16).max(1))
                .map(|chunk| s.spawn(move || chunk.iter().try_for_each(sync)))
                .collect();
            threads
                .into_iter()
                .try_for_each(|t| t.join().expect("an fsync thread panicked"))
        })
    }

    /// Flushes the files to disk and moves the folder into place (replacing the old one when
    /// forced, if fuzzytrack wrote it). Returns the destination as given.
    pub fn commit(mut self) -> Result<PathBuf> {
        self.sync_all()?;
        let mut g = interrupt::guard().ok_or_else(|| anyhow!("interrupted"))?;
        fs::remove_file(self.tmp.join(WRITER)).ok();
        let shown = self.dest.display().to_string();
        match marker::inspect(&self.real) {
            Existing::Nothing => {
                fs::rename(&self.tmp, &self.real)
                    .with_context(|| format!("cannot move the result into {shown}"))?;
            }
            Existing::Ours { .. } | Existing::Empty { .. } if self.force => self.swap()?,
            Existing::Ours { .. } | Existing::Empty { .. } => {
                bail!("{shown} appeared while writing; not replaced")
            }
            Existing::Foreign(what) => {
                bail!("{shown} appeared while writing and is {what}; not replaced")
            }
        }
        interrupt::forget_in(&mut g, &self.tmp);
        self.committed = true;
        Ok(self.dest.clone())
    }

    /// Replaces the folder at `real` (ours, checked again once it is moved aside).
    fn swap(&self) -> Result<()> {
        let shown = self.dest.display();
        let name = self
            .real
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let old = self
            .tmp
            .with_file_name(format!(".{name}.old-{}", std::process::id()));
        fs::rename(&self.real, &old)
            .with_context(|| format!("cannot move the old {shown} aside"))?;
        fs::write(old.join(WRITER), Writer::me().text()).ok();
        let still_ours = marker::is_marked(&old)
            || fs::read_dir(&old).is_ok_and(|d| {
                d.flatten()
                    .all(|e| e.file_name().to_string_lossy() == WRITER)
            });
        if !still_ours {
            fs::remove_file(old.join(WRITER)).ok();
            fs::rename(&old, &self.real).ok();
            bail!(
                "{shown} changed while writing and is no longer a folder fuzzytrack wrote; not replaced"
            );
        }
        if let Err(e) = fs::rename(&self.tmp, &self.real) {
            fs::remove_file(old.join(WRITER)).ok();
            fs::rename(&old, &self.real).ok();
            return Err(e).with_context(|| format!("cannot move the new {shown} into place"));
        }
        fs::remove_dir_all(&old)
            .with_context(|| format!("cannot remove the old result, now in {}", old.display()))
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            fs::remove_dir_all(&self.tmp).ok();
            interrupt::forget(&self.tmp);
        }
    }
}

/// A file of an output folder being written: every write holds the writers' lock, so that none
/// lands in a temporary folder after a signal removed it. Every [`WRITEBACK`] bytes it asks the
/// kernel to start writing them out (Linux's `sync_file_range`, which does not wait), so that
/// the disk works while the program goes on and the `fsync` of [`OutputDir::commit`] waits only
/// for the rest.
pub struct StreamFile {
    file: fs::File,
    written: u64,
    handed: u64,
}

/// Bytes of a file after which their write-out is started.
const WRITEBACK: u64 = 1 << 20;

impl StreamFile {
    fn new(file: fs::File) -> Self {
        Self {
            file,
            written: 0,
            handed: 0,
        }
    }

    /// Starts the write-out of what was written since the last call; does not wait.
    fn start_writeback(&mut self) {
        #[cfg(target_os = "linux")]
        {
            use std::os::fd::AsRawFd;
            let (from, len) = (self.handed, self.written - self.handed);
            if let (Ok(from), Ok(len)) = (i64::try_from(from), i64::try_from(len)) {
                // SAFETY: the descriptor is this open file's; the call only starts the
                // write-out of the given range of its dirty pages (a failure is harmless: the
                // fsync at the commit writes everything anyway).
                unsafe {
                    libc::sync_file_range(
                        self.file.as_raw_fd(),
                        from,
                        len,
                        libc::SYNC_FILE_RANGE_WRITE,
                    );
                }
            }
        }
        self.handed = self.written;
    }
}

impl Write for StreamFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let _g = interrupt::guard().ok_or_else(|| std::io::Error::other("ending on a signal"))?;
        let n = self.file.write(buf)?;
        self.written += n as u64;
        if self.written - self.handed >= WRITEBACK {
            self.start_writeback();
        }
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}
