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

/// What an I/O error says, in the operating system's words alone: "No such file or
/// directory", not Rust's "No such file or directory (os error 2)", whose number tells
/// a user nothing the words do not.
pub fn io_reason(error: &std::io::Error) -> String {
    let text = error.to_string();
    match (error.raw_os_error(), text.rfind(" (os error ")) {
        (Some(_), Some(at)) if text.ends_with(')') => text[..at].to_owned(),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::{cut_lines, io_reason};

    #[test]
    fn an_io_error_says_the_systems_words_without_its_number() {
        let missing = std::io::Error::from_raw_os_error(2);
        assert_eq!(io_reason(&missing), "No such file or directory");
        let made = std::io::Error::other("the disk (os error 5) said no");
        assert_eq!(io_reason(&made), "the disk (os error 5) said no");
    }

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
