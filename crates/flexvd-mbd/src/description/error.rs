//! Model-description errors with their location: the file, the line and column (from the
//! TOML parser's span, or found by walking the document to the offending field), the field
//! path, and a message that states the bad value and the expectation.

use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    pub file: String,
    /// 1-based; 0 when unknown.
    pub line: usize,
    pub column: usize,
    /// Field path, e.g. `bodies[1].mass`.
    pub path: String,
    pub message: String,
}

impl std::error::Error for ModelError {}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column)?;
        }
        if !self.path.is_empty() && self.path != "." {
            write!(f, ": {}", self.path)?;
        }
        write!(f, ": {}", self.message)
    }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| offset - i).unwrap_or(offset + 1);
    (line, col)
}

/// Byte span of the value at `path` (`a.b[2].c`), or of the deepest part that exists.
fn locate(text: &str, path: &str) -> Option<std::ops::Range<usize>> {
    let table = toml::de::DeTable::parse(text).ok()?;
    let span0 = table.span();
    let root = toml::Spanned::new(span0, toml::de::DeValue::Table(table.into_inner()));
    let mut cur = &root;
    let mut span = None;
    for seg in path.split('.').filter(|s| !s.is_empty()) {
        let (key, idx) = match seg.find('[') {
            Some(i) => (&seg[..i], seg[i + 1..seg.len() - 1].parse::<usize>().ok()),
            None => (seg, None),
        };
        let Some(next) = cur.get_ref().get(key) else {
            break;
        };
        cur = next;
        span = Some(cur.span());
        if let Some(i) = idx {
            let Some(next) = cur.get_ref().get(i) else {
                break;
            };
            cur = next;
            span = Some(cur.span());
        }
    }
    span
}

impl ModelError {
    pub fn io(path: &std::path::Path, e: std::io::Error) -> Self {
        Self {
            file: path.display().to_string(),
            line: 0,
            column: 0,
            path: String::new(),
            message: format!("cannot read the model file: {e}"),
        }
    }

    pub fn from_toml(file: &str, text: &str, path: &str, e: toml::de::Error) -> Self {
        let (line, column) = e
            .span()
            .map(|s| line_col(text, s.start))
            .or_else(|| locate(text, path).map(|s| line_col(text, s.start)))
            .unwrap_or((0, 0));
        Self {
            file: file.into(),
            line,
            column,
            path: path.into(),
            message: e.message().trim().to_string(),
        }
    }

    pub fn at_path(file: &str, text: &str, path: &str, message: String) -> Self {
        let (line, column) = locate(text, path)
            .map(|s| line_col(text, s.start))
            .unwrap_or((0, 0));
        Self {
            file: file.into(),
            line,
            column,
            path: path.into(),
            message,
        }
    }
}
