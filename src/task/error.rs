use std::ops::Range;
use std::path::{Path, PathBuf};

/// A task file that cannot be used, with where and why: `file:line:column: key: message`.
#[derive(Debug, thiserror::Error)]
#[error("{}: {}{message}", location(file, *line, *column), key_prefix(key))]
pub struct TaskError {
    /// The task file at fault; `base_dir/<task text>` for text that came from no file.
    pub file: PathBuf,
    /// 1-based; 0 when the problem is the file as a whole (it cannot be read, or a problem found
    /// after validation has no known place).
    pub line: usize,
    /// 1-based byte column within the line; not shown when `line` is 0.
    pub column: usize,
    /// Dotted key path, e.g. `uncertainty.position` (empty when unknown).
    pub key: String,
    /// What is wrong, as a clause after the key (e.g. "must be positive").
    pub message: String,
}

fn location(file: &Path, line: usize, column: usize) -> String {
    if line == 0 {
        file.display().to_string()
    } else {
        format!("{}:{line}:{column}", file.display())
    }
}

fn key_prefix(key: &str) -> String {
    if key.is_empty() {
        return String::new();
    }
    // A key nested thousands of tables deep must not make a 200 KB error line.
    const SHOWN: usize = 80;
    match key.char_indices().nth(SHOWN) {
        Some((cut, _)) => format!("`{}…`: ", &key[..cut]),
        None => format!("`{key}`: "),
    }
}

/// A number as an error message shows it: plain when short (`0.0005`, `-1`, `20`), in
/// scientific notation when it would run to many digits (`1e308`, `1e-300`), so that no
/// message prints a 309-digit decimal.
pub fn show_number(x: f64) -> String {
    let plain = format!("{x}");
    if plain.len() <= 12 {
        plain
    } else {
        format!("{x:e}")
    }
}

impl TaskError {
    /// An error at byte range `span` of `source`.
    pub fn at(
        file: &Path,
        source: &str,
        span: Option<Range<usize>>,
        key: &str,
        message: String,
    ) -> Self {
        let (line, column) = span.map_or((1, 1), |s| line_column(source, s.start));
        TaskError {
            file: file.to_path_buf(),
            line,
            column,
            key: key.to_string(),
            message,
        }
    }
}

/// 1-based line and column of byte `offset`.
pub fn line_column(source: &str, offset: usize) -> (usize, usize) {
    let before = &source[..offset.min(source.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

/// The name of the table (`[motion]`, `[[fixed]]`) whose header or body holds byte `offset`.
pub fn enclosing_table(source: &str, offset: usize) -> Option<String> {
    let offset = offset.min(source.len());
    let line_end = source[offset..]
        .find('\n')
        .map_or(source.len(), |i| offset + i);
    source[..line_end]
        .lines()
        .rev()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string())
}
