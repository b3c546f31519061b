//! TOML files with line numbers: the one reader of board and scenario
//! files. Parses with `toml` (spans kept), converts to an owned tree whose
//! every value knows its line, and offers typed getters on tables that
//! remember which keys were read, so a file with a key nobody reads is an
//! error naming that key's line.
//!
//! Errors are [`BoardError::Syntax`]: `file:line: key: message`.

use crate::board::BoardError;
use crate::duration::Duration;
use picsim_emulator::pins::Pin;
use std::sync::Mutex;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// A value and the line it starts on.
#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    /// 1-based line.
    pub line: usize,
    /// The value.
    pub value: Value,
}

/// A TOML value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A string.
    Str(String),
    /// An integer.
    Int(i64),
    /// A float.
    Float(f64),
    /// A boolean.
    Bool(bool),
    /// An array.
    Array(Vec<Item>),
    /// A table (inline or not).
    Table(Table),
    /// A date or time (never valid in our files).
    Datetime,
}

impl Value {
    fn type_name(&self) -> &'static str {
        match self {
            Value::Str(_) => "a string",
            Value::Int(_) => "an integer",
            Value::Float(_) => "a float",
            Value::Bool(_) => "a boolean",
            Value::Array(_) => "an array",
            Value::Table(_) => "a table",
            Value::Datetime => "a date",
        }
    }
}

/// A table: its entries in file order, and the keys read so far (behind
/// a mutex, so a parsed board can be shared between threads).
#[derive(Debug)]
pub struct Table {
    /// The file name, for errors.
    pub file: String,
    /// Line of the table's header (or first key).
    pub line: usize,
    /// Dotted path of the table (`device[2]`), for errors; empty at top.
    pub path: String,
    entries: Vec<(String, Item)>,
    used: Mutex<Vec<String>>,
}

impl Clone for Table {
    fn clone(&self) -> Table {
        Table {
            file: self.file.clone(),
            line: self.line,
            path: self.path.clone(),
            entries: self.entries.clone(),
            used: Mutex::new(self.used_keys()),
        }
    }
}

/// Tables are equal when their contents are (which keys were read does
/// not matter).
impl PartialEq for Table {
    fn eq(&self, other: &Table) -> bool {
        (&self.file, self.line, &self.path, &self.entries)
            == (&other.file, other.line, &other.path, &other.entries)
    }
}

/// 1-based line of byte `offset`.
fn line_of(starts: &[usize], offset: usize) -> usize {
    starts.partition_point(|&s| s <= offset)
}

fn convert(
    file: &str,
    starts: &[usize],
    path: &str,
    v: &Spanned<DeValue<'_>>,
) -> Result<Item, BoardError> {
    let line = line_of(starts, v.span().start);
    let bad = |m: String| BoardError::Syntax {
        file: file.to_string(),
        line,
        field: path.to_string(),
        message: m,
    };
    let value = match v.get_ref() {
        DeValue::String(s) => Value::Str(s.to_string()),
        DeValue::Integer(i) => Value::Int(
            i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
                .map_err(|_| bad(format!("integer {i} is out of range")))?,
        ),
        DeValue::Float(f) => Value::Float(
            f.as_str()
                .replace('_', "")
                .parse()
                .map_err(|_| bad(format!("`{}` is not a number", f.as_str())))?,
        ),
        DeValue::Boolean(b) => Value::Bool(*b),
        DeValue::Datetime(_) => Value::Datetime,
        DeValue::Array(a) => Value::Array(
            a.iter()
                .enumerate()
                .map(|(k, x)| convert(file, starts, &format!("{path}[{k}]"), x))
                .collect::<Result<_, _>>()?,
        ),
        DeValue::Table(t) => Value::Table(table(file, starts, path, line, t)?),
    };
    Ok(Item { line, value })
}

fn table(
    file: &str,
    starts: &[usize],
    path: &str,
    line: usize,
    t: &DeTable<'_>,
) -> Result<Table, BoardError> {
    let mut entries = Vec::new();
    for (k, v) in t.iter() {
        let key = k.get_ref().to_string();
        let sub = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        let mut item = convert(file, starts, &sub, v)?;
        item.line = line_of(starts, k.span().start);
        entries.push((key, item));
    }
    entries.sort_by_key(|(_, i)| i.line);
    Ok(Table {
        file: file.to_string(),
        line,
        path: path.to_string(),
        entries,
        used: Mutex::new(Vec::new()),
    })
}

/// Parse `text` (named `file` in errors) as a TOML document.
pub fn parse(file: &str, text: &str) -> Result<Table, BoardError> {
    let mut starts = vec![0];
    starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
    let doc = DeTable::parse(text).map_err(|e| {
        let line = e.span().map_or(1, |s| line_of(&starts, s.start));
        let msg = e
            .message()
            .lines()
            .next()
            .unwrap_or("invalid TOML")
            .to_string();
        BoardError::Syntax {
            file: file.to_string(),
            line,
            field: "toml".into(),
            message: msg,
        }
    })?;
    table(file, &starts, "", 1, doc.get_ref())
}

impl Table {
    /// An error about `key` of this table, on `line`.
    pub fn error_at(&self, line: usize, key: &str, message: impl Into<String>) -> BoardError {
        BoardError::Syntax {
            file: self.file.clone(),
            line,
            field: self.field(key),
            message: message.into(),
        }
    }

    /// An error about `key` (on its line, or the table's when absent).
    pub fn error(&self, key: &str, message: impl Into<String>) -> BoardError {
        let line = self.item_line(key).unwrap_or(self.line);
        self.error_at(line, key, message)
    }

    fn field(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    fn item_line(&self, key: &str) -> Option<usize> {
        self.entries
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, i)| i.line)
    }

    /// The entries in file order.
    pub fn entries(&self) -> &[(String, Item)] {
        &self.entries
    }

    /// Whether `key` is present (does not mark it read).
    pub fn has(&self, key: &str) -> bool {
        self.item_line(key).is_some()
    }

    fn used_keys(&self) -> Vec<String> {
        self.used.lock().map(|u| u.clone()).unwrap_or_default()
    }

    /// The raw item of `key`, marking it read.
    pub fn get(&self, key: &str) -> Option<&Item> {
        let item = self
            .entries
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, i)| i)?;
        if let Ok(mut u) = self.used.lock() {
            u.push(key.to_string());
        }
        Some(item)
    }

    /// Fail on the first key (in file order) that no getter read.
    pub fn finish(&self, known: &str) -> Result<(), BoardError> {
        let used = self.used_keys();
        match self.entries.iter().find(|(k, _)| !used.contains(k)) {
            Some((k, i)) => Err(self.error_at(i.line, k, format!("unknown key ({known})"))),
            None => Ok(()),
        }
    }

    fn wrong(&self, key: &str, item: &Item, want: &str) -> BoardError {
        self.error_at(
            item.line,
            key,
            format!("expected {want}, found {}", item.value.type_name()),
        )
    }

    /// A string value.
    pub fn str_opt(&self, key: &str) -> Result<Option<&str>, BoardError> {
        match self.get(key) {
            None => Ok(None),
            Some(Item {
                value: Value::Str(s),
                ..
            }) => Ok(Some(s)),
            Some(i) => Err(self.wrong(key, i, "a string")),
        }
    }

    /// A required string value.
    pub fn str(&self, key: &str) -> Result<&str, BoardError> {
        self.str_opt(key)?
            .ok_or_else(|| self.error(key, "missing (required)"))
    }

    /// A number (integer or float) in `lo..=hi`.
    pub fn num_opt(&self, key: &str, lo: f64, hi: f64) -> Result<Option<f64>, BoardError> {
        let Some(i) = self.get(key) else {
            return Ok(None);
        };
        let v = match i.value {
            Value::Int(n) => n as f64,
            Value::Float(f) => f,
            _ => return Err(self.wrong(key, i, "a number")),
        };
        if !(lo..=hi).contains(&v) {
            return Err(self.error_at(i.line, key, format!("{v} is outside {lo}..={hi}")));
        }
        Ok(Some(v))
    }

    /// A number with a default.
    pub fn num(&self, key: &str, default: f64, lo: f64, hi: f64) -> Result<f64, BoardError> {
        Ok(self.num_opt(key, lo, hi)?.unwrap_or(default))
    }

    /// A boolean.
    pub fn bool_opt(&self, key: &str) -> Result<Option<bool>, BoardError> {
        match self.get(key) {
            None => Ok(None),
            Some(Item {
                value: Value::Bool(b),
                ..
            }) => Ok(Some(*b)),
            Some(i) => Err(self.wrong(key, i, "true or false")),
        }
    }

    /// One of `choices` (the first is the default when absent).
    pub fn choice(&self, key: &str, choices: &[&'static str]) -> Result<&'static str, BoardError> {
        match self.str_opt(key)? {
            None => Ok(choices[0]),
            Some(s) => choices.iter().find(|c| **c == s).copied().ok_or_else(|| {
                self.error(key, format!("`{s}` is not one of {}", choices.join(", ")))
            }),
        }
    }

    /// A pin name (`"RB0"`).
    pub fn pin_opt(&self, key: &str) -> Result<Option<Pin>, BoardError> {
        match self.str_opt(key)? {
            None => Ok(None),
            Some(s) => Pin::parse(s).map(Some).ok_or_else(|| {
                self.error(
                    key,
                    format!(
                        "`{s}` is not a pin (RA0..RA5, RB0..RB7, RC0..RC7, RD0..RD7, RE0..RE2)"
                    ),
                )
            }),
        }
    }

    /// A required pin.
    pub fn pin(&self, key: &str) -> Result<Pin, BoardError> {
        self.pin_opt(key)?
            .ok_or_else(|| self.error(key, "missing (required)"))
    }

    /// A duration with a unit (`"10ms"`).
    pub fn duration_opt(&self, key: &str) -> Result<Option<Duration>, BoardError> {
        match self.str_opt(key)? {
            None => Ok(None),
            Some(s) => Duration::parse(s).map(Some).map_err(|m| self.error(key, m)),
        }
    }

    /// An array of items.
    pub fn array_opt(&self, key: &str) -> Result<Option<&[Item]>, BoardError> {
        match self.get(key) {
            None => Ok(None),
            Some(Item {
                value: Value::Array(a),
                ..
            }) => Ok(Some(a)),
            Some(i) => Err(self.wrong(key, i, "an array")),
        }
    }

    /// A sub-table.
    pub fn table_opt(&self, key: &str) -> Result<Option<&Table>, BoardError> {
        match self.get(key) {
            None => Ok(None),
            Some(Item {
                value: Value::Table(t),
                ..
            }) => Ok(Some(t)),
            Some(i) => Err(self.wrong(key, i, "a table")),
        }
    }

    /// An array of tables (`[[device]]`, or `steps = [{...}, ...]`).
    pub fn tables(&self, key: &str) -> Result<Vec<&Table>, BoardError> {
        let Some(items) = self.array_opt(key)? else {
            return Ok(Vec::new());
        };
        items
            .iter()
            .map(|i| match &i.value {
                Value::Table(t) => Ok(t),
                _ => Err(self.wrong(key, i, "a table")),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_unknown_keys() {
        let t = parse(
            "b.toml",
            "clock_hz = 4000000\n\n[[device]]\ntype = \"led\"\npin = \"RB0\"\ncolour = 3\n",
        )
        .unwrap();
        assert_eq!(t.num_opt("clock_hz", 1.0, 2e7).unwrap(), Some(4e6));
        let devs = t.tables("device").unwrap();
        assert_eq!(devs.len(), 1);
        assert_eq!(devs[0].str("type").unwrap(), "led");
        assert_eq!(devs[0].pin("pin").unwrap().to_string(), "RB0");
        assert_eq!(
            devs[0].finish("see docs").unwrap_err().to_string(),
            "b.toml:6: device[0].colour: unknown key (see docs)"
        );
    }

    #[test]
    fn type_and_range_errors_name_the_line() {
        let t = parse("s.toml", "a = 1\nb = \"x\"\nc = 0x20\n").unwrap();
        assert_eq!(
            t.num_opt("b", 0.0, 1.0).unwrap_err().to_string(),
            "s.toml:2: b: expected a number, found a string"
        );
        assert_eq!(t.num_opt("c", 0.0, 100.0).unwrap(), Some(32.0));
        assert!(t
            .num_opt("a", 2.0, 3.0)
            .unwrap_err()
            .to_string()
            .contains("outside"));
        let e = parse("s.toml", "a = 1\nb = = 2\n").unwrap_err();
        assert!(e.to_string().starts_with("s.toml:2: toml: "), "{e}");
    }
}
