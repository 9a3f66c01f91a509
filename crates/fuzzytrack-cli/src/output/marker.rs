//! The marker that says "fuzzytrack wrote this folder", and what an existing destination is.

use std::fs;
use std::path::{Path, PathBuf};

/// Name of the marker file at the top of every folder fuzzytrack writes.
pub const MARKER: &str = ".fuzzytrack";

/// Name of the file that names the process writing (or removing) a temporary folder.
pub const WRITER: &str = ".fuzzytrack-writer";

/// First line of the marker; a file that starts otherwise is not our marker.
const MARKER_HEAD: &str = "# fuzzytrack output folder";

/// The marker's text: the same for every folder of one version, so that two runs of the same
/// study compare byte for byte.
#[must_use]
pub fn marker_text() -> String {
    format!(
        "{MARKER_HEAD}\n\
         # This folder was written by fuzzytrack. `--force` replaces only folders that carry\n\
         # this file; delete it to protect the folder from being replaced.\n\
         program = \"fuzzytrack\"\n\
         version = \"{}\"\n",
        env!("CARGO_PKG_VERSION")
    )
}

/// Whether `dir` (a real folder, not a link) carries the marker: a regular file whose first
/// line is the marker's.
#[must_use]
pub fn is_marked(dir: &Path) -> bool {
    let p = dir.join(MARKER);
    match fs::symlink_metadata(&p) {
        Ok(m) if m.is_file() => fs::read_to_string(&p)
            .map(|t| t.lines().next() == Some(MARKER_HEAD))
            .unwrap_or(false),
        _ => false,
    }
}

/// What the writing process wrote into a temporary folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Writer {
    /// Process id.
    pub pid: u32,
    /// Host name.
    pub host: String,
}

impl Writer {
    /// This process.
    #[must_use]
    pub fn me() -> Self {
        Self {
            pid: std::process::id(),
            host: host_name(),
        }
    }

    /// The file's text.
    #[must_use]
    pub fn text(&self) -> String {
        format!("pid = {}\nhost = {:?}\n", self.pid, self.host)
    }

    /// Reads `dir/.fuzzytrack-writer`.
    #[must_use]
    pub fn read(dir: &Path) -> Option<Self> {
        let text = fs::read_to_string(dir.join(WRITER)).ok()?;
        let mut pid = None;
        let mut host = None;
        for line in text.lines() {
            if let Some(v) = line.strip_prefix("pid = ") {
                pid = v.trim().parse().ok();
            } else if let Some(v) = line.strip_prefix("host = ") {
                host = Some(v.trim().trim_matches('"').to_owned());
            }
        }
        Some(Self {
            pid: pid?,
            host: host?,
        })
    }
}

/// The machine's host name (empty if it cannot be read).
#[must_use]
pub fn host_name() -> String {
    #[cfg(unix)]
    {
        let mut buf = [0u8; 256];
        // SAFETY: the buffer is valid for its length; gethostname writes at most that.
        let r = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
        if r == 0 {
            let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
            return String::from_utf8_lossy(&buf[..end]).into_owned();
        }
    }
    String::new()
}

/// Whether process `pid` of this machine is running (or cannot be told apart from running).
#[must_use]
pub fn process_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(pid) = libc::pid_t::try_from(pid) else {
            return true;
        };
        if pid <= 0 {
            return true;
        }
        // SAFETY: signal 0 checks for existence and permission only; nothing is sent.
        let r = unsafe { libc::kill(pid, 0) };
        r == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// What is at a destination path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Existing {
    /// Nothing.
    Nothing,
    /// A folder fuzzytrack wrote, at `real` (the path itself, or the target of a link to it).
    Ours {
        /// The folder itself.
        real: PathBuf,
    },
    /// An empty folder (nothing to lose).
    Empty {
        /// The folder itself.
        real: PathBuf,
    },
    /// Anything else, described for a person.
    Foreign(String),
}

/// Looks at `dest` without following more than its own link.
#[must_use]
pub fn inspect(dest: &Path) -> Existing {
    let Ok(meta) = fs::symlink_metadata(dest) else {
        return Existing::Nothing;
    };
    let ft = meta.file_type();
    if ft.is_symlink() {
        let target = fs::read_link(dest).map_or_else(|_| "?".into(), |t| t.display().to_string());
        return match fs::canonicalize(dest) {
            Ok(real) if real.is_dir() && is_marked(&real) => Existing::Ours { real },
            Ok(real) if real.is_dir() => Existing::Foreign(format!(
                "a symbolic link to {target}, a folder that fuzzytrack did not write (it has no {MARKER} file)"
            )),
            Ok(_) => Existing::Foreign(format!(
                "a symbolic link to {target}, which is not a folder"
            )),
            Err(_) => {
                Existing::Foreign(format!("a symbolic link to {target}, which does not exist"))
            }
        };
    }
    if ft.is_file() {
        return Existing::Foreign("a file, not a folder".into());
    }
    if !ft.is_dir() {
        return Existing::Foreign("not a folder (a device, pipe or socket)".into());
    }
    let real = fs::canonicalize(dest).unwrap_or_else(|_| dest.to_path_buf());
    if is_marked(&real) {
        return Existing::Ours { real };
    }
    match fs::read_dir(&real).map(|mut d| d.next().is_none()) {
        Ok(true) => Existing::Empty { real },
        Ok(false) => Existing::Foreign(format!(
            "a folder that fuzzytrack did not write (it has no {MARKER} file)"
        )),
        Err(e) => Existing::Foreign(format!("a folder that cannot be read ({e})")),
    }
}
