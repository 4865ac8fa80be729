//! Diagnostics for diagram files, in the style of rustc: message, location, source line
//! and a caret under the offending text, then help and notes.

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;

/// Whether a diagnostic stops the figure from being drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Severity {
    /// The figure cannot be drawn.
    #[default]
    Error,
    /// The figure is drawn, but probably not as meant (`--deny-warnings` makes it fail).
    Warning,
}

/// A problem in a diagram file (or a file it refers to), with its position.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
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
    /// The key at fault, how to fix it and further places (boxed: errors stay small).
    pub context: Box<Context>,
}

/// What a [`Diagnostic`] says besides its message.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Context {
    /// The dotted key path of the value at fault (`objects.0.material.shininess`), when
    /// the problem belongs to one key.
    pub field: Option<String>,
    /// How to fix it, when the message alone does not say (`did you mean …?`).
    pub help: Option<String>,
    /// Further places that matter: the other key of a conflict, the diagram line that
    /// loads an OBJ file.
    pub notes: Vec<Note>,
}

/// A secondary message, optionally at a place in a file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Note {
    /// What the place is (`loaded by`, `set here`).
    pub message: String,
    /// The place, with its file; `None` for a note without a position.
    pub at: Option<Location>,
}

/// A position in a file, with the source line for a snippet.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Location {
    /// The file.
    pub path: PathBuf,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    /// The source line and how many characters to underline.
    pub snippet: Option<(String, usize)>,
}

impl Location {
    /// The position of byte range `span` of `source`.
    pub fn at(path: impl Into<PathBuf>, source: &str, span: Range<usize>) -> Self {
        let start = floor_char_boundary(source, span.start.min(source.len()));
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..]
            .find('\n')
            .map_or(source.len(), |i| start + i);
        let line = source[..start].matches('\n').count() + 1;
        let column = source[line_start..start].chars().count() + 1;
        let text = source[line_start..line_end]
            .trim_end_matches('\r')
            .to_owned();
        let end = floor_char_boundary(source, span.end.clamp(start, line_end));
        let width = source[start..end].chars().count().max(1);
        Self {
            path: path.into(),
            line,
            column,
            snippet: Some((text, width)),
        }
    }

    /// A 1-based line and column of `source` (from a nested parser, such as the OBJ
    /// reader), underlining one character.
    pub fn at_line(path: impl Into<PathBuf>, source: &str, line: usize, column: usize) -> Self {
        let text = source
            .lines()
            .nth(line.saturating_sub(1))
            .unwrap_or("")
            .to_owned();
        Self {
            path: path.into(),
            line,
            column,
            snippet: Some((text, 1)),
        }
    }
}

/// The largest char boundary at or below `index`.
fn floor_char_boundary(text: &str, mut index: usize) -> usize {
    while !text.is_char_boundary(index) {
        index -= 1;
    }
    index
}

impl Diagnostic {
    /// A diagnostic without a position (I/O errors).
    pub fn whole_file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            message: message.into(),
            ..Self::default()
        }
    }

    /// A diagnostic at byte range `span` of `source`.
    pub fn at(
        path: impl Into<PathBuf>,
        source: &str,
        span: Range<usize>,
        message: impl Into<String>,
    ) -> Self {
        Self::located(Location::at(path, source, span), message)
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
        Self::located(Location::at_line(path, source, line, column), message)
    }

    /// A diagnostic at `location`.
    pub fn located(location: Location, message: impl Into<String>) -> Self {
        Self {
            path: location.path,
            line: location.line,
            column: location.column,
            snippet: location.snippet,
            message: message.into(),
            ..Self::default()
        }
    }

    /// The same diagnostic as a warning.
    pub fn warning(self) -> Self {
        Self {
            severity: Severity::Warning,
            ..self
        }
    }

    /// Names the key at fault.
    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        let field = field.into();
        self.context.field = (!field.is_empty()).then_some(field);
        self
    }

    /// Adds how to fix it.
    pub fn with_help(mut self, help: Option<String>) -> Self {
        self.context.help = help;
        self
    }

    /// Adds a note at a place.
    pub fn with_note(mut self, message: impl Into<String>, at: Option<Location>) -> Self {
        self.context.notes.push(Note {
            message: message.into(),
            at,
        });
        self
    }
}

/// Writes the source line and a caret under the span, indented for `gutter` digits.
fn write_snippet(
    f: &mut fmt::Formatter<'_>,
    line: usize,
    column: usize,
    snippet: Option<&(String, usize)>,
    gutter: usize,
) -> fmt::Result {
    let Some((text, width)) = snippet else {
        return Ok(());
    };
    let pad = " ".repeat(gutter);
    write!(
        f,
        "\n{pad} |\n{line:>gutter$} | {text}\n{pad} | {}{}",
        " ".repeat(column.saturating_sub(1)),
        "^".repeat(*width)
    )
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        let context = &self.context;
        match &context.field {
            Some(field) => write!(f, "{kind}: {field}: {}", self.message)?,
            None => write!(f, "{kind}: {}", self.message)?,
        }
        let gutter = std::iter::once(self.line)
            .chain(
                context
                    .notes
                    .iter()
                    .filter_map(|n| n.at.as_ref().map(|l| l.line)),
            )
            .map(|l| l.to_string().len())
            .max()
            .unwrap_or(1);
        let pad = " ".repeat(gutter);
        if self.line == 0 {
            write!(f, "\n{pad}--> {}", self.path.display())?;
        } else {
            write!(
                f,
                "\n{pad}--> {}:{}:{}",
                self.path.display(),
                self.line,
                self.column
            )?;
            write_snippet(f, self.line, self.column, self.snippet.as_ref(), gutter)?;
        }
        if let Some(help) = &context.help {
            write!(f, "\n{pad} = help: {help}")?;
        }
        for note in &context.notes {
            match &note.at {
                Some(at) => {
                    write!(
                        f,
                        "\nnote: {} {}:{}:{}",
                        note.message,
                        at.path.display(),
                        at.line,
                        at.column
                    )?;
                    write_snippet(f, at.line, at.column, at.snippet.as_ref(), gutter)?;
                }
                None => write!(f, "\n{pad} = note: {}", note.message)?,
            }
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}
