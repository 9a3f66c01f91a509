//! Temporary folders left by processes that died without cleaning up (killed with SIGKILL, a
//! power cut): `.NAME.tmp-PID` (a result being written) and `.NAME.old-PID` (the previous
//! result being replaced). Each is removed only if it carries the marker, was written on
//! this host and its process is gone; an `.old` folder whose destination is missing is put
//! back in its place instead (it is the last complete result). Anything else is reported
//! and left alone.

use std::fs;
use std::path::Path;

use super::marker::{self, Writer};

/// A temporary folder's name split into (destination name, `tmp` or `old`, pid).
fn parse(name: &str) -> Option<(&str, &str, u32)> {
    let rest = name.strip_prefix('.')?;
    let (dest, last) = rest.rsplit_once('.')?;
    let (kind, pid) = last.split_once('-')?;
    if dest.is_empty() || !matches!(kind, "tmp" | "old") || !pid.bytes().all(|b| b.is_ascii_digit())
    {
        return None;
    }
    Some((dest, kind, pid.parse().ok()?))
}

/// Cleans the stale temporary folders in `parent`; returns one line per folder removed,
/// restored or left alone.
pub fn clean(parent: &Path) -> Vec<String> {
    let Ok(entries) = fs::read_dir(parent) else {
        return Vec::new();
    };
    let me = Writer::me();
    let mut notes = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some((dest, kind, pid)) = parse(&name) else {
            continue;
        };
        let path = entry.path();
        let Ok(meta) = fs::symlink_metadata(&path) else {
            continue;
        };
        if !meta.is_dir() || pid == me.pid {
            continue;
        }
        let shown = path.display();
        if !marker::is_marked(&path) {
            notes.push(format!(
                "{shown}: looks like a temporary folder but has no {} file; left alone",
                marker::MARKER
            ));
            continue;
        }
        let writer = Writer::read(&path);
        match writer {
            Some(w) if w.host != me.host => {
                notes.push(format!(
                    "{shown}: temporary folder of process {} on host {}; left alone (delete it if that process is gone)",
                    w.pid, w.host
                ));
                continue;
            }
            Some(w) if w.pid != pid => {
                notes.push(format!(
                    "{shown}: its name and its {} disagree on the process; left alone",
                    marker::WRITER
                ));
                continue;
            }
            None => {
                notes.push(format!(
                    "{shown}: temporary folder without a readable {}; left alone",
                    marker::WRITER
                ));
                continue;
            }
            Some(_) => {}
        }
        if marker::process_alive(pid) {
            continue;
        }
        let dest_path = parent.join(dest);
        if kind == "old" && fs::symlink_metadata(&dest_path).is_err() {
            let _ = fs::remove_file(path.join(marker::WRITER));
            match fs::rename(&path, &dest_path) {
                Ok(()) => notes.push(format!(
                    "{}: restored from {shown}, left by process {pid} which ended while replacing it",
                    dest_path.display()
                )),
                Err(e) => notes.push(format!("{shown}: cannot restore it: {e}")),
            }
            continue;
        }
        match fs::remove_dir_all(&path) {
            Ok(()) => notes.push(format!(
                "removed {shown}, a temporary folder left by process {pid}, which is gone"
            )),
            Err(e) => notes.push(format!("{shown}: cannot remove it: {e}")),
        }
    }
    notes.sort();
    notes
}

#[cfg(test)]
mod tests {
    use super::parse;

    #[test]
    fn names_of_temporary_folders() {
        assert_eq!(parse(".paper.tmp-123"), Some(("paper", "tmp", 123)));
        assert_eq!(parse(".a.tmp-1.old-77"), Some(("a.tmp-1", "old", 77)));
        assert_eq!(parse(".x.old-9"), Some(("x", "old", 9)));
        assert_eq!(parse("paper.tmp-123"), None);
        assert_eq!(parse(".paper.tmp-"), None);
        assert_eq!(parse(".paper.tmp-12a"), None);
        assert_eq!(parse("..tmp-12"), None);
    }
}
