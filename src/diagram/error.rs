//! Diagnostics for diagram files, in the style of rustc: message, location, source line
//! and a caret under the offending text.

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;

/// A problem in a diagram file (or a file it refers to), with its position.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file the problem is in.
    pub path: PathBuf,
    /// 1-based line, 0 when no position is known (e.g. the file cannot be read).
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
    /// What is wrong.
    pub message: String,
    /// The source line and how many characters to underline, when known.
    pub snippet: Option<(String, usize)>,
}

impl Diagnostic {
    /// A diagnostic without a position (I/O errors).
    pub fn whole_file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            line: 0,
            column: 0,
            message: message.into(),
            snippet: None,
        }
    }

    /// A diagnostic at byte range `span` of `source`.
    pub fn at(
        path: impl Into<PathBuf>,
        source: &str,
        span: Range<usize>,
        message: impl Into<String>,
    ) -> Self {
        let start = span.start.min(source.len());
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..]
            .find('\n')
            .map_or(source.len(), |i| start + i);
        let line = source[..start].matches('\n').count() + 1;
        let column = source[line_start..start].chars().count() + 1;
        let text = source[line_start..line_end]
            .trim_end_matches('\r')
            .to_owned();
        let end = span.end.clamp(start, line_end);
        let width = source[start..end].chars().count().max(1);
        Self {
            path: path.into(),
            line,
            column,
            message: message.into(),
            snippet: Some((text, width)),
        }
    }

    /// A diagnostic at a 1-based line and column of `source` (from a nested parser, such
    /// as the OBJ reader), underlining one character.
    pub fn at_line(
        path: impl Into<PathBuf>,
        source: &str,
        line: usize,
        column: usize,
        message: impl Into<String>,
    ) -> Self {
        let text = source
            .lines()
            .nth(line.saturating_sub(1))
            .unwrap_or("")
            .to_owned();
        Self {
            path: path.into(),
            line,
            column,
            message: message.into(),
            snippet: Some((text, 1)),
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "error: {}", self.message)?;
        if self.line == 0 {
            return write!(f, "  --> {}", self.path.display());
        }
        write!(
            f,
            "  --> {}:{}:{}",
            self.path.display(),
            self.line,
            self.column
        )?;
        if let Some((text, width)) = &self.snippet {
            let number = self.line.to_string();
            let pad = " ".repeat(number.len());
            write!(
                f,
                "\n{pad} |\n{number} | {text}\n{pad} | {}{}",
                " ".repeat(self.column - 1),
                "^".repeat(*width)
            )?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}
