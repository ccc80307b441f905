use std::fmt;
use std::ops::Range;

/// A mistake in a scene file, with where it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneError {
    /// The file (or built-in scene) name.
    pub file: String,
    /// 1-based line of the mistake.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
    /// What is wrong and what was expected.
    pub message: String,
    /// The source line, for display.
    pub source_line: String,
    /// Length of the offending text on that line, for the caret (at least 1).
    pub width: usize,
}

impl SceneError {
    /// An error at byte range `span` of `source`.
    pub fn at(file: &str, source: &str, span: Range<usize>, message: impl Into<String>) -> Self {
        let start = span.start.min(source.len());
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..]
            .find('\n')
            .map_or(source.len(), |i| start + i);
        let line = source[..start].matches('\n').count() + 1;
        let column = source[line_start..start].chars().count() + 1;
        let end = span.end.clamp(start, line_end);
        SceneError {
            file: file.to_owned(),
            line,
            column,
            message: message.into(),
            source_line: source[line_start..line_end].to_owned(),
            width: source[start..end].chars().count().max(1),
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let number = self.line.to_string();
        let pad = " ".repeat(number.len());
        writeln!(
            f,
            "{}:{}:{}: {}",
            self.file, self.line, self.column, self.message
        )?;
        writeln!(f, "{pad} |")?;
        writeln!(f, "{number} | {}", self.source_line)?;
        write!(
            f,
            "{pad} | {}{}",
            " ".repeat(self.column.saturating_sub(1)),
            "^".repeat(self.width)
        )
    }
}

impl std::error::Error for SceneError {}

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("cannot read scene file {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The name is neither a built-in scene nor a `.toml` file.
    #[error("no built-in scene `{0}` (see `eddy scenes`), and it is not a path to a .toml file")]
    UnknownScene(String),
    /// The scene has a mistake.
    #[error("{0}")]
    Invalid(Box<SceneError>),
}
