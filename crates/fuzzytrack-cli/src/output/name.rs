//! Names taken from data (a scenario's `name`, a rule base's variables, a study parameter)
//! made safe as one component of a path.

/// `raw` as a file or folder name: letters, digits and `-`, `_`, `+`, `.` are kept, anything
/// else (separators, spaces, `:`, control characters, non-ASCII) becomes `_`; leading dots
/// are dropped (no hidden names, no `.` or `..`); at most 100 characters. Empty or nothing
/// left: `fallback`.
#[must_use]
pub fn safe_name(raw: &str, fallback: &str) -> String {
    let mapped: String = raw
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '+' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let trimmed: String = mapped.trim_start_matches('.').chars().take(100).collect();
    if trimmed.is_empty() {
        fallback.to_owned()
    } else {
        trimmed
    }
}

#[cfg(test)]
mod tests {
    use super::safe_name;

    #[test]
    fn one_plain_component_or_the_fallback() {
        for (raw, want) in [
            ("paper", "paper"),
            ("PD+G", "PD+G"),
            ("", "x"),
            (".", "x"),
            ("..", "x"),
            ("../x", "_x"),
            ("/etc/passwd", "_etc_passwd"),
            ("a/b\\c", "a_b_c"),
            (".hidden", "hidden"),
            ("robot.payload", "robot.payload"),
            ("rig.joint[0].gear", "rig.joint_0_.gear"),
            ("é t", "__t"),
        ] {
            let got = safe_name(raw, "x");
            assert_eq!(got, want, "{raw:?}");
            assert!(!got.contains('/') && !got.contains('\\') && !got.starts_with('.'));
        }
        assert_eq!(safe_name(&"a".repeat(300), "x").len(), 100);
    }
}
