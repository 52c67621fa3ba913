use std::borrow::Cow;
use std::fmt;
use std::path::{Path, PathBuf};

/// Where in a file a problem is: what a user needs to find it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Location {
    /// The file as a whole.
    File,
    /// A line of a text file, counting from 1.
    Line(usize),
    /// A byte offset into a binary file.
    Byte(u64),
    /// A 3DS chunk: its id and the byte offset of its header.
    Chunk {
        /// Chunk id, e.g. 0x4110 for vertices.
        id: u16,
        /// Byte offset of the chunk header.
        offset: u64,
    },
    /// A named part of a structured file: `accessor 3`, `buffer 0`, `image 2`, `node 7`.
    Item(String),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::File => Ok(()),
            Location::Line(line) => write!(f, ":{line}"),
            Location::Byte(offset) => write!(f, ": byte {offset}"),
            Location::Chunk { id, offset } => write!(f, ": chunk 0x{id:04X} at byte {offset}"),
            Location::Item(item) => write!(f, ": {item}"),
        }
    }
}

/// A load error or warning: one line naming the file, the place and the problem,
/// e.g. `house.obj:120: face index 0 is not valid (OBJ indices start at 1)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file the problem is in.
    pub path: PathBuf,
    /// Where in it.
    pub location: Location,
    /// What is wrong, without the file or place.
    pub message: String,
}

impl Diagnostic {
    /// A diagnostic for `path` at `location`.
    pub fn new(path: &Path, location: Location, message: impl Into<String>) -> Self {
        Diagnostic {
            path: path.to_path_buf(),
            location,
            message: message.into(),
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}{}: {}",
            self.path.display(),
            self.location,
            one_terminal_line(&self.message)
        )
    }
}

/// `text` (a name or a path out of a file) as it may go to a terminal: line breaks as
/// spaces, other control characters as their escapes, so that a name cannot move the
/// cursor, clear the screen or set the window's title.
#[must_use]
pub fn printable(text: &str) -> Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return Cow::Borrowed(text);
    }
    let mut line = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '\n' | '\r' => line.push(' '),
            c if c.is_control() => line.extend(c.escape_default()),
            c => line.push(c),
        }
    }
    Cow::Owned(line)
}

/// Longest message a diagnostic prints whole; a longer one keeps its start and end (see
/// [`one_terminal_line`]).
const MAX_MESSAGE_CHARS: usize = 400;

/// `message` as one line that is safe on a terminal: line breaks become spaces, other
/// control characters their escapes (a file's `ESC [2J` in a quoted token cleared the
/// screen), and past [`MAX_MESSAGE_CHARS`] the middle gives way to "…", keeping what
/// is wrong at the end (a quoted 100,000-digit number made a 100 KB line).
fn one_terminal_line(message: &str) -> String {
    let line = printable(message).into_owned();
    let count = line.chars().count();
    if count <= MAX_MESSAGE_CHARS {
        return line;
    }
    let (head, tail) = (MAX_MESSAGE_CHARS / 2, MAX_MESSAGE_CHARS / 4);
    let start: String = line.chars().take(head).collect();
    let end: String = line.chars().skip(count - tail).collect();
    format!("{start} … {end}")
}

impl std::error::Error for Diagnostic {}

/// A problem found by a parser that works without a [`crate::Context`] at hand: located,
/// but not yet tied to the file's name (which `Context::fail` adds).
#[derive(Debug)]
pub(crate) struct Fault {
    pub location: Location,
    pub message: String,
}

impl Fault {
    pub fn new(location: Location, message: impl Into<String>) -> Self {
        Fault {
            location,
            message: message.into(),
        }
    }

    /// Names the item a fault happened in; item-level messages are predicates, so this
    /// reads `face 3 uses vertex 77 but there are 40 vertices`.
    pub fn in_item(self, element: &str, item: u64) -> Fault {
        Fault {
            location: self.location,
            message: format!("{element} {item} {}", self.message),
        }
    }
}

/// Why a model failed to load.
pub type LoadError = Diagnostic;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_prints_as_one_safe_line_of_bounded_length() {
        let at = |message: &str| {
            Diagnostic::new(Path::new("a.obj"), Location::Line(3), message).to_string()
        };
        assert_eq!(
            at("`0 \x1b[2Jx` is not a\nnumber"),
            "a.obj:3: `0 \\u{1b}[2Jx` is not a number"
        );
        let long = at(&format!("`{}` is not a number", "9".repeat(100_000)));
        assert!(
            long.chars().count() < MAX_MESSAGE_CHARS + 20,
            "{}",
            long.len()
        );
        assert!(long.starts_with("a.obj:3: `999"), "{long}");
        assert!(long.ends_with("999` is not a number"), "{long}");
        assert!(long.contains(" … "), "{long}");
    }
}
