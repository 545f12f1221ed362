//! Input quoted in messages: a token or a line of a file, or a program's
//! output, cut to a few hundred bytes and with its control characters
//! escaped, so that no input can make a message huge or drive the terminal
//! that shows it.

/// The most bytes of input a message quotes.
pub const EXCERPT_BYTES: usize = 200;

/// `text` as a message quotes it: control characters escaped (`\u{1b}`,
/// `\r`), and past [`EXCERPT_BYTES`] cut at a character boundary with the
/// whole length stated (`abc... (1073741824 bytes)`).
pub fn excerpt(text: &str) -> String {
    bounded(text, EXCERPT_BYTES)
}

/// `text` with its control characters escaped, cut to about `max` bytes
/// (the length stated when cut): [`excerpt`] with another bound, for a
/// whole message.
pub fn bounded(text: &str, max: usize) -> String {
    let mut out = String::with_capacity(text.len().min(max) + 32);
    let mut cut = false;
    for c in text.chars() {
        if out.len() >= max {
            cut = true;
            break;
        }
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    if cut {
        out.push_str(&format!("... ({} bytes)", text.len()));
    }
    out
}

/// A message built elsewhere (a method's error, a program's output), kept
/// whole up to [`MESSAGE_BYTES`] and cut past it, control characters
/// escaped but line breaks kept.
pub fn message(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(MESSAGE_BYTES) + 32);
    for c in text.chars() {
        if out.len() >= MESSAGE_BYTES {
            out.push_str(&format!("... ({} bytes)", text.len()));
            return out;
        }
        if c.is_control() && c != '\n' && c != '\t' {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out
}

/// The most bytes of a message a record keeps.
pub const MESSAGE_BYTES: usize = 4096;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_text_is_kept_and_control_characters_are_escaped() {
        assert_eq!(excerpt("abc"), "abc");
        assert_eq!(excerpt("a\u{1b}[31mb"), "a\\u{1b}[31mb");
        assert_eq!(excerpt("a\rb"), "a\\rb");
        assert_eq!(excerpt("é"), "é");
    }

    #[test]
    fn long_text_is_cut_with_its_length() {
        let long = "x".repeat(1_000_000);
        let e = excerpt(&long);
        assert!(e.len() < EXCERPT_BYTES + 40, "{}", e.len());
        assert!(e.ends_with("... (1000000 bytes)"), "{e}");
        // A cut never splits a character.
        let wide = "é".repeat(1000);
        assert!(excerpt(&wide).starts_with("éé"));
    }

    #[test]
    fn messages_keep_their_lines_and_are_bounded() {
        assert_eq!(message("a\nb\tc\u{7}"), "a\nb\tc\\u{7}");
        let m = message(&"y\n".repeat(1_000_000));
        assert!(m.len() < MESSAGE_BYTES + 40);
        assert!(m.ends_with("(2000000 bytes)"));
    }
}
