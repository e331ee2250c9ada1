//! How a message echoes what the user wrote: whole where it is short, cut where a
//! line is so long (a 50 MB value, a million-part spec) that the echo would bury the
//! reason.

/// `message` with every line longer than `keep` characters cut there, saying how long
/// the line was.
pub fn cut_lines(message: &str, keep: usize) -> String {
    message
        .lines()
        .map(|line| cut(line, keep))
        .collect::<Vec<_>>()
        .join("\n")
}

/// `line` whole, or its first `keep` characters and how long it was.
pub fn cut(line: &str, keep: usize) -> String {
    match line.char_indices().nth(keep) {
        Some((end, _)) => format!("{}… ({} characters)", &line[..end], line.chars().count()),
        None => line.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::cut_lines;

    #[test]
    fn only_long_lines_are_cut_and_say_how_long_they_were() {
        assert_eq!(cut_lines("short\nlines", 5), "short\nlines");
        assert_eq!(cut_lines("ünïcödé", 3), "ünï… (7 characters)");
        let long = "x".repeat(1_000_000);
        assert_eq!(
            cut_lines(&format!("a\n{long}"), 4),
            "a\nxxxx… (1000000 characters)"
        );
    }
}
