//! Where a problem of a case file is: key paths (`wall[1].radius`), their lines in the text,
//! and the errors that list them with their fixes. Every section's reader reports through
//! these; they read nothing else of the configuration.

use std::fmt;
use std::path::{Path, PathBuf};

/// One problem in a case file.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseProblem {
    /// The key, as a TOML path (`wall[1].radius`).
    pub key: String,
    /// 1-based line of the key in the file, when it could be located.
    pub line: Option<usize>,
    pub message: String,
    /// How to fix it.
    pub fix: Option<String>,
}

/// Everything wrong with a case file.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseError {
    /// The case file (or `<string>` for text without a file).
    pub file: PathBuf,
    pub problems: Vec<CaseProblem>,
}

impl CaseError {
    /// A single problem not tied to a key.
    pub fn single(file: &Path, message: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            problems: vec![CaseProblem {
                key: String::new(),
                line: None,
                message: message.into(),
                fix: None,
            }],
        }
    }

    /// Whether any problem's message contains `text` (for tests and tools).
    pub fn mentions(&self, text: &str) -> bool {
        self.problems
            .iter()
            .any(|p| p.message.contains(text) || p.key.contains(text))
    }
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.problems.len();
        writeln!(
            f,
            "{}: {} problem{} in the case file",
            self.file.display(),
            n,
            if n == 1 { "" } else { "s" }
        )?;
        for p in &self.problems {
            let at = match p.line {
                Some(l) => format!("{}:{}", self.file.display(), l),
                None => self.file.display().to_string(),
            };
            if p.key.is_empty() {
                writeln!(f, "  {at}: {}", p.message)?;
            } else {
                writeln!(f, "  {at}: `{}`: {}", p.key, p.message)?;
            }
            if let Some(fix) = &p.fix {
                writeln!(f, "      fix: {fix}")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for CaseError {}

/// One step of a key path.
#[derive(Clone, Debug, PartialEq)]
pub enum KeySeg {
    Key(String),
    Index(usize),
}

impl From<&str> for KeySeg {
    fn from(s: &str) -> Self {
        KeySeg::Key(s.to_string())
    }
}

impl From<usize> for KeySeg {
    fn from(i: usize) -> Self {
        KeySeg::Index(i)
    }
}

/// Renders a key path as `wall[1].radius`.
pub fn key_string(path: &[KeySeg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            KeySeg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            KeySeg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// 1-based line of the deepest part of `path` present in the TOML `text`.
pub fn locate(text: &str, path: &[KeySeg]) -> Option<usize> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let mut span = None;
    let mut value: Option<&toml::Spanned<DeValue<'_>>> = None;
    let mut table: Option<&DeTable<'_>> = Some(doc.get_ref());
    for seg in path {
        let next = match (seg, table, value) {
            (KeySeg::Key(k), Some(t), _) => {
                let found = t.iter().find(|(key, _)| key.get_ref() == k);
                match found {
                    Some((key, v)) => {
                        span = Some(key.span());
                        Some(v)
                    }
                    None => None,
                }
            }
            (KeySeg::Index(i), _, Some(v)) => match v.get_ref() {
                DeValue::Array(a) => a.get(*i),
                _ => None,
            },
            _ => None,
        };
        let Some(v) = next else { break };
        if !matches!(v.get_ref(), DeValue::Table(_)) || matches!(seg, KeySeg::Index(_)) {
            span = Some(v.span());
        }
        value = Some(v);
        table = match v.get_ref() {
            DeValue::Table(t) => Some(t),
            _ => None,
        };
    }
    let offset = span?.start;
    Some(text[..offset.min(text.len())].matches('\n').count() + 1)
}

/// The key path of the innermost value whose span holds byte `offset` of the TOML `text`.
pub fn path_at(text: &str, offset: usize) -> Vec<KeySeg> {
    use toml::de::{DeTable, DeValue};
    fn descend(v: &toml::Spanned<DeValue<'_>>, offset: usize, path: &mut Vec<KeySeg>) {
        match v.get_ref() {
            DeValue::Table(t) => table(t, offset, path),
            DeValue::Array(a) => {
                // An item holding the offset, else (an array of tables, whose items' spans
                // are their headers) the last item starting before it.
                let hit = a
                    .iter()
                    .enumerate()
                    .find(|(_, x)| x.span().contains(&offset))
                    .or_else(|| {
                        a.iter()
                            .enumerate()
                            .rev()
                            .find(|(_, x)| x.span().start <= offset)
                    });
                if let Some((i, item)) = hit {
                    path.push(KeySeg::Index(i));
                    descend(item, offset, path);
                }
            }
            _ => {}
        }
    }
    fn table(t: &DeTable<'_>, offset: usize, path: &mut Vec<KeySeg>) {
        let inside = t
            .iter()
            .find(|(k, v)| v.span().contains(&offset) || k.span().contains(&offset));
        // A `[table]` or `[[array]]` header's span is the header alone: its body is the text
        // after the last header before the offset.
        let after_header = || {
            t.iter()
                .filter(|(_, v)| matches!(v.get_ref(), DeValue::Table(_) | DeValue::Array(_)))
                .filter(|(k, _)| k.span().start <= offset)
                .max_by_key(|(k, _)| k.span().start)
        };
        let hit = inside.or_else(after_header);
        if let Some((k, v)) = hit {
            path.push(KeySeg::Key(k.get_ref().to_string()));
            descend(v, offset, path);
        }
    }
    let mut path = Vec::new();
    if let Ok(doc) = DeTable::parse(text) {
        table(doc.get_ref(), offset, &mut path);
    }
    path
}

/// serde's wording of a type mismatch in TOML's terms: `invalid type: string "forty",
/// expected usize` becomes `expected a whole number >= 0, found a string ("forty")`.
pub fn toml_type_message(message: &str) -> String {
    let Some(rest) = message.strip_prefix("invalid type: ") else {
        return message.to_string();
    };
    let Some((found, expected)) = rest.rsplit_once(", expected ") else {
        return message.to_string();
    };
    let expected = match expected {
        "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number >= 0 (an integer)",
        "i64" | "i32" | "isize" => "an integer",
        "f64" | "f32" => "a number",
        "a boolean" | "bool" => "a boolean (true or false)",
        "a string" | "a borrowed string" => "a string",
        "a sequence" => "an array",
        e if e.starts_with("struct ") || e == "a map" => "a table",
        e => e,
    };
    let (kind, value) = found.split_once(' ').unwrap_or((found, ""));
    let value = value.trim_matches('`');
    let found = match kind {
        "string" => format!("a string ({value})"),
        "floating" => format!(
            "a float ({})",
            value.trim_start_matches("point ").trim_matches('`')
        ),
        "integer" => format!("an integer ({value})"),
        "boolean" => format!("a boolean ({value})"),
        "sequence" => "an array".to_string(),
        "map" => "a table".to_string(),
        _ => found.to_string(),
    };
    format!("expected {expected}, found {found}")
}

/// The fix for a file named in the case that cannot be read: a path to check when nothing is
/// there, else permissions.
pub fn read_fix(e: &std::io::Error) -> &'static str {
    if e.kind() == std::io::ErrorKind::NotFound {
        "no file there: the path is relative to the case file's folder; check the name or give \
         an absolute path"
    } else {
        "check that the file can be read (permissions)"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_finds_keys_in_arrays_of_tables() {
        let text =
            "[simulation]\ndt = 1\n\n[[wall]]\nname = 'a'\n\n[[wall]]\nname = 'b'\nradius = -1\n";
        let path = [
            KeySeg::Key("wall".into()),
            KeySeg::Index(1),
            KeySeg::Key("radius".into()),
        ];
        assert_eq!(locate(text, &path), Some(9));
        assert_eq!(key_string(&path), "wall[1].radius");
        assert_eq!(
            locate(
                text,
                &[KeySeg::Key("simulation".into()), KeySeg::Key("dt".into())]
            ),
            Some(2)
        );
    }
}
