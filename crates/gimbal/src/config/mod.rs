//! Input files: typed structures read from TOML with serde, unknown keys rejected, validated once
//! at the edge and turned into the library's domain types.
//!
//! Conventions: SI units, except fields whose names end in `_deg` (degrees) or `_deg_s`
//! (degrees per second), which are converted on reading.
//!
//! Every parse failure becomes one line for a person: the file, the line and column, the key's
//! dotted path, what is wrong and, for a mistyped key or value, the closest valid one:
//!
//! ```text
//! run.toml: line 3, column 1: unknown field `durration` in the top-level table; did you mean `duration`? (allowed: `gimbal`, `duration`, `dt`)
//! ```

pub mod closed_loop;
pub mod design;
pub mod gimbal;
pub mod scenario;
pub mod study;
pub mod sweep;

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::io::Read;
use std::ops::Range;
use std::path::Path;

/// The largest input file read, in bytes. Every input of the tool is a few kilobytes; this limit
/// keeps a mistaken path (a log, a disk image, `/dev/zero`) from exhausting memory.
pub(crate) const MAX_INPUT_BYTES: u64 = 16 * 1024 * 1024;

/// Reads a whole input file as UTF-8 text, refusing files over [`MAX_INPUT_BYTES`] and binary
/// content with an error that names the file.
pub(crate) fn read_text(path: &Path) -> Result<String> {
    let io_err = |source| Error::Io { path: path.to_path_buf(), action: "cannot read input file", source };
    let file = std::fs::File::open(path).map_err(io_err)?;
    // A directory, a FIFO or a device (`/dev/stdin`, `/dev/zero`) is not an input file: reading it
    // would fail late, block, or never end.
    let meta = file.metadata().map_err(io_err)?;
    if !meta.is_file() {
        let what = if meta.is_dir() { "it is a directory" } else { "it is not a regular file" };
        return Err(io_err(std::io::Error::other(what)));
    }
    crate::io::note_input(path);
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes).map_err(io_err)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(Error::Parse {
            file: path.to_path_buf(),
            message: format!("the file is larger than {} MiB: not an input file", MAX_INPUT_BYTES >> 20),
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..at]);
        let (line, col) = line_col(&text, at);
        Error::Parse {
            file: path.to_path_buf(),
            message: format!(
                "line {line}, column {col}: not UTF-8 text (byte {at} is invalid): a binary file, or a \
                 text file in another encoding"
            ),
        }
    })
}

/// Reads and parses a TOML file into `T`, mapping every failure to an error that names the file
/// and, where TOML gives them, the line, column and key.
pub fn read_toml<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_text(path)?;
    parse_toml(&text, Some(path))
}

/// Parses TOML text into `T` (see [`read_toml`]); `file` is used in error messages only.
pub fn parse_toml<T: DeserializeOwned>(text: &str, file: Option<&Path>) -> Result<T> {
    toml::from_str(text).map_err(|e| Error::Parse {
        file: file.map(|p| p.to_path_buf()).unwrap_or_else(|| "(text given in memory)".into()),
        message: describe_toml_error(text, &e),
    })
}

/// One line for a person: where (line:column), which key (its dotted path), and what is wrong,
/// with the closest valid key or value for a mistyped one.
pub(crate) fn describe_toml_error(text: &str, e: &toml::de::Error) -> String {
    let msg = one_line(e.message());
    let Some(span) = e.span() else { return msg };
    let (line, col) = line_col(text, span.start);
    let at = format!("line {line}, column {col}");
    // A document that parses as TOML failed in serde: find the key or value the span points at.
    let hit = match toml::de::DeTable::parse(text) {
        Ok(root) => find_in_table(root.get_ref(), &span, &mut Vec::new()),
        Err(_) => None,
    };
    match hit {
        Some(hit) => format!("{at}: {}", explain(&msg, &hit, is_blank_toml(text), false)),
        None => {
            // A syntax error: quote the text it points at, when that is short.
            let quoted = text
                .get(span.clone())
                .map(str::trim)
                .filter(|s| !s.is_empty() && s.len() <= 40 && !s.contains('\n'))
                .map(|s| format!(" (at `{s}`)"))
                .unwrap_or_default();
            format!("{at}: {msg}{quoted}")
        }
    }
}

/// Reads and parses a JSON file into `T`, with the same quality of errors as [`read_toml`]:
/// the file, line, column, the field's path, and suggestions for unknown keys.
pub(crate) fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_text(path)?;
    parse_json(&text, Some(path))
}

/// Parses JSON text into `T` (see `read_json`); `file` is used in error messages only.
pub fn parse_json<T: DeserializeOwned>(text: &str, file: Option<&Path>) -> Result<T> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| describe_json_error(text, e.inner(), json_path(e.path())))
        // Trailing content after the value is an error too.
        .and_then(|v| de.end().map(|()| v).map_err(|e| describe_json_error(text, &e, Vec::new())));
    value.map_err(|message| Error::Parse {
        file: file.map(|p| p.to_path_buf()).unwrap_or_else(|| "(text given in memory)".into()),
        message,
    })
}

/// One line for a person about a JSON failure at `path` (see [`parse_json`]).
fn describe_json_error(text: &str, inner: &serde_json::Error, path: Vec<Seg>) -> String {
    use serde_json::error::Category;
    let full = inner.to_string();
    // serde_json appends " at line L column C"; we say it first, our way.
    let suffix = format!(" at line {} column {}", inner.line(), inner.column());
    let msg = one_line(full.strip_suffix(&suffix).unwrap_or(&full));
    let at = if inner.line() == 0 {
        String::new()
    } else {
        format!("line {}, column {}: ", inner.line(), inner.column())
    };
    if text.trim().is_empty() {
        return "the file is empty: expected a JSON object".to_string();
    }
    match inner.classify() {
        Category::Eof => format!("{at}unexpected end of the file (truncated?): {msg}"),
        Category::Syntax => format!("{at}not valid JSON: {msg}"),
        Category::Io => format!("{at}{msg}"),
        Category::Data => {
            // serde_path_to_error's path ends at the key for an unknown key, at the object for a
            // missing one.
            let kind = if msg.starts_with("unknown field") { HitKind::Key } else { HitKind::Value };
            let hit = Hit { path, kind };
            format!("{at}{}", explain(&msg, &hit, false, true))
        }
    }
}

fn json_path(p: &serde_path_to_error::Path) -> Vec<Seg> {
    use serde_path_to_error::Segment;
    p.iter()
        .filter_map(|s| match s {
            Segment::Seq { index } => Some(Seg::Index(*index)),
            Segment::Map { key } => Some(Seg::Key(key.clone())),
            Segment::Enum { variant } => Some(Seg::Key(variant.clone())),
            Segment::Unknown => None,
        })
        .collect()
}

/// Rewrites a serde message about a value that was deserialized without spans (e.g. a
/// `toml::Table` turned into a typed file with `try_into`) the way [`describe_toml_error`] does:
/// `table` is the dotted path of the table the value came from (`""` for the top level), so
/// `unknown field `alpah`, expected one of ...` under `base` becomes
/// `unknown field `alpah` in table `base`; did you mean `alpha`? (allowed: ...)`.
#[cfg_attr(not(feature = "apps"), allow(dead_code))]
pub(crate) fn describe_value_error(table: &str, message: &str) -> String {
    let path = if table.is_empty() {
        Vec::new()
    } else {
        table.split('.').map(|k| Seg::Key(k.to_string())).collect()
    };
    explain(&one_line(message), &Hit { path, kind: HitKind::Value }, false, false)
}

fn one_line(s: &str) -> String {
    s.trim().lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ")
}

fn is_blank_toml(text: &str) -> bool {
    text.lines().map(str::trim).all(|l| l.is_empty() || l.starts_with('#'))
}

/// A step of a path into a document.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum HitKind {
    /// The span is a key (the last segment of the path).
    Key,
    /// The span is a value (a table, for a missing field).
    Value,
}

#[derive(Debug)]
struct Hit {
    path: Vec<Seg>,
    kind: HitKind,
}

fn path_string(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
                    s.push_str(k);
                } else {
                    s.push_str(&format!("{k:?}"));
                }
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

fn find_in_table(t: &toml::de::DeTable<'_>, span: &Range<usize>, path: &mut Vec<Seg>) -> Option<Hit> {
    for (k, v) in t.iter() {
        path.push(Seg::Key(k.get_ref().to_string()));
        if k.span() == *span {
            return Some(Hit { path: path.clone(), kind: HitKind::Key });
        }
        if let Some(hit) = find_in_value(v, span, path) {
            return Some(hit);
        }
        path.pop();
    }
    if path.is_empty() && span.is_empty() && span.start == 0 {
        // The root table (a missing top-level key).
        return Some(Hit { path: Vec::new(), kind: HitKind::Value });
    }
    None
}

fn find_in_value(
    v: &toml::Spanned<toml::de::DeValue<'_>>,
    span: &Range<usize>,
    path: &mut Vec<Seg>,
) -> Option<Hit> {
    if v.span() == *span {
        return Some(Hit { path: path.clone(), kind: HitKind::Value });
    }
    match v.get_ref() {
        toml::de::DeValue::Table(t) => find_in_table(t, span, path),
        toml::de::DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                if let Some(hit) = find_in_value(item, span, path) {
                    return Some(hit);
                }
                path.pop();
            }
            None
        }
        _ => None,
    }
}

/// The backquoted names in serde's "expected ..." list: "`a`", "`a` or `b`", "one of `a`, `b`".
fn expected_names(msg: &str) -> Vec<&str> {
    let Some((_, list)) = msg.split_once(", expected ") else { return Vec::new() };
    list.split('`').skip(1).step_by(2).collect()
}

fn first_quoted(msg: &str) -> Option<&str> {
    msg.split('`').nth(1)
}

fn allowed(names: &[&str]) -> String {
    if names.is_empty() {
        "no keys are allowed here".to_string()
    } else {
        let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
        format!("allowed: {}", list.join(", "))
    }
}

/// Serde's type names, for a person.
fn plain_type(expected: &str) -> String {
    let e = expected.trim();
    match e {
        "f64" | "f32" => "a number".into(),
        "u8" | "u16" | "u32" | "u64" | "u128" | "usize" => "a whole number >= 0".into(),
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" => "a whole number".into(),
        "a sequence" => "an array".into(),
        "a map" => "a table".into(),
        "a boolean" | "bool" => "a boolean (true or false)".into(),
        "wanted string or table" => "a string".into(),
        _ if e.starts_with("struct ") || e.starts_with("a map") => "a table".into(),
        _ if e.starts_with("an array of length") || e.starts_with("a tuple of size") => {
            format!("an array of {}", e.rsplit(' ').next().unwrap_or("?"))
        }
        _ => e.into(),
    }
}

/// What the untagged enums of the input files accept, for messages (serde only names the type).
const UNTAGGED_FORMS: &[(&str, &str)] = &[
    ("NumAxis", "a number, a list of numbers, or a range { start, stop, count, scale = \"lin\" | \"log\" }"),
    ("StrAxis", "a string or a list of strings"),
    ("PairAxis", "a [min, max] pair or a list of such pairs"),
];

fn explain(msg: &str, hit: &Hit, blank_file: bool, json: bool) -> String {
    let path = path_string(&hit.path);
    let field = if path.is_empty() { String::new() } else { format!("field `{path}`: ") };
    let noun = if json { "object" } else { "table" };
    let table =
        |p: &str| if p.is_empty() { format!("the top-level {noun}") } else { format!("{noun} `{p}`") };
    if let Some(rest) = msg.strip_prefix("unknown field ") {
        let key = first_quoted(rest).unwrap_or("?");
        let names = expected_names(rest);
        let parent = match hit.kind {
            HitKind::Key => path_string(&hit.path[..hit.path.len().saturating_sub(1)]),
            HitKind::Value => path,
        };
        let hint = closest(key, &names).map(|c| format!("; did you mean `{c}`?")).unwrap_or_default();
        return format!("unknown field `{key}` in {}{hint} ({})", table(&parent), allowed(&names));
    }
    if let Some(rest) = msg.strip_prefix("unknown variant ") {
        let value = first_quoted(rest).unwrap_or("?");
        let names = expected_names(rest);
        let hint = closest(value, &names).map(|c| format!("; did you mean \"{c}\"?")).unwrap_or_default();
        let list: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
        return format!(
            "{field}\"{value}\" is not one of the allowed values{hint} (allowed: {})",
            list.join(", ")
        );
    }
    if let Some(rest) = msg.strip_prefix("missing field ") {
        let key = first_quoted(rest).unwrap_or("?");
        if path.is_empty() {
            let empty = if blank_file { "the file is empty: " } else { "" };
            return format!("{empty}missing field `{key}` (required) in {}", table(""));
        }
        return format!("missing field `{key}` (required) in {} (`{path}.{key}`)", table(&path));
    }
    if let Some(rest) = msg.strip_prefix("invalid type: ") {
        let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, "?"));
        let expected = plain_type(expected);
        let found = match found {
            "sequence" => "an array",
            "map" => "a table",
            other => other,
        };
        let mut s = format!("{field}wrong type: expected {expected}, found {found}");
        if found.starts_with("floating point") && expected.starts_with("a whole number") {
            s.push_str(" (write a whole number, without a decimal point or exponent)");
        }
        return s;
    }
    if let Some(rest) = msg.strip_prefix("invalid value: ") {
        let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, "?"));
        return format!("{field}invalid value {found}: expected {}", plain_type(expected));
    }
    if let Some(rest) = msg.strip_prefix("invalid length ") {
        let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, "?"));
        return format!("{field}wrong length {found}: expected {}", plain_type(expected));
    }
    if msg.starts_with("wanted exactly 1 element") {
        // toml's words for a table given where a name (an enum's value) is wanted
        let found = if msg.contains("found 0") { "an empty table" } else { "a table of several keys" };
        return format!("{field}wrong type: expected one of the allowed names as a string, found {found}");
    }
    if let Some(name) = msg.strip_prefix("data did not match any variant of untagged enum ") {
        let forms = UNTAGGED_FORMS
            .iter()
            .find(|(n, _)| *n == name.trim())
            .map(|(_, f)| format!(": expected {f}"))
            .unwrap_or_default();
        return format!("{field}the value has none of the accepted forms{forms}");
    }
    if msg == "wanted string or table" {
        return format!("{field}wrong type: expected a string");
    }
    format!("{field}{msg}")
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map(|l| l.chars().count()).unwrap_or(0) + 1;
    (line, col)
}

/// Attributes a file-less input error (from a domain constructor) to `file`.
pub(crate) fn in_file(e: Error, file: Option<&Path>) -> Error {
    match e {
        Error::Input { file: None, field, reason } => {
            Error::Input { file: file.map(Path::to_path_buf), field, reason }
        }
        other => other,
    }
}

/// The validation helpers, re-exported for the file readers (they live in the leaf [`crate::check`]).
pub use crate::check;
pub(crate) use crate::check::closest;

#[cfg(test)]
mod tests;
