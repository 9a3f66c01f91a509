//! Terminal conventions: messages go to stderr, results to stdout; colour only on a terminal
//! and never when `NO_COLOR` is set; a closed stdout (`| head`) ends the program quietly.

use std::io::{IsTerminal, Write};

/// Whether stderr may be coloured.
pub fn color_stderr() -> bool {
    std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()) && std::io::stderr().is_terminal()
}

/// `text` in bold red on a colour terminal.
pub fn red(text: &str) -> String {
    if color_stderr() {
        format!("\x1b[1;31m{text}\x1b[0m")
    } else {
        text.to_owned()
    }
}

/// `text` in bold yellow on a colour terminal.
pub fn yellow(text: &str) -> String {
    if color_stderr() {
        format!("\x1b[1;33m{text}\x1b[0m")
    } else {
        text.to_owned()
    }
}

/// Writes `text` to stdout. A closed pipe is not an error: the reader has what it wanted.
pub fn print_stdout(text: &str) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r,
    }
}

/// A progress or status line on stderr (ignored if stderr is closed).
pub fn note(text: &str) {
    let _ = writeln!(std::io::stderr(), "{text}");
}
