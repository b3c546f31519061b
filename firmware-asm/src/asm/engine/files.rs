//! Source files: splitting a text into lines, and `#include`: the search
//! order (the including file's directory, the `-I` directories, the
//! built-in `p16f877a.inc`, gputils' header directory, then a lower-case
//! match), the file cache both passes share, and the nesting checks.

use std::path::{Path, PathBuf};
use std::rc::Rc;

use super::{err, Asm, Flow, Line, Stmt, E};
use crate::asm::Severity;

/// The directory of `file` (empty when it has none).
fn file_dir(file: &str) -> PathBuf {
    Path::new(file)
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// The lines of `text`, from file `file` (a `\r` before each newline dropped).
pub(super) fn text_lines(file: &str, text: &str) -> Vec<Line> {
    let f: Rc<str> = Rc::from(file);
    text.lines()
        .enumerate()
        .map(|(i, l)| Line {
            file: f.clone(),
            lineno: i + 1,
            text: Rc::from(l.trim_end_matches('\r')),
        })
        .collect()
}

impl Asm<'_> {
    /// Find an include file: the including file's directory (first for
    /// `"name"`, after the name as given for `<name>`), the `-I`
    /// directories, the built-in `p16f877a.inc`, gputils' header
    /// directory; then, as gpasm does, the lower-cased name in the `-I` and
    /// header directories (the bool is true then: Warning 231).
    fn load_file(
        &mut self,
        name: &str,
        line: &Line,
        col: usize,
        angle: bool,
    ) -> Result<(String, Rc<Vec<Line>>, bool), E> {
        let dir = file_dir(&line.file);
        let mut candidates: Vec<PathBuf> = Vec::new();
        if !angle {
            candidates.push(dir.join(name));
        }
        candidates.push(PathBuf::from(name));
        if angle {
            candidates.push(dir.join(name));
        }
        for d in &self.opts.include_dirs {
            candidates.push(d.join(name));
        }
        if let Some(found) = self.find_file(&candidates) {
            return Ok((found.0, found.1, false));
        }
        if let Some((part, text)) = crate::header::builtin_inc(name) {
            let file = format!("p{}.inc", part.name()[3..].to_ascii_lowercase());
            let key = format!("<built-in>/{file}");
            let lines = match self.file_cache.get(&key) {
                Some(lines) => lines.clone(),
                None => {
                    let lines = Rc::new(text_lines(&key, &text));
                    self.file_cache.insert(key.clone(), lines.clone());
                    lines
                }
            };
            return Ok((key, lines, name != file));
        }
        let headers = if self.opts.no_system_headers {
            Vec::new()
        } else {
            crate::asm::system_header_dirs()
        };
        let sys: Vec<PathBuf> = headers.iter().map(|d| d.join(name)).collect();
        if let Some(found) = self.find_file(&sys) {
            return Ok((found.0, found.1, false));
        }
        let lower = name.to_ascii_lowercase();
        if lower != name {
            let low: Vec<PathBuf> = self
                .opts
                .include_dirs
                .iter()
                .chain(headers.iter())
                .map(|d| d.join(&lower))
                .collect();
            if let Some(found) = self.find_file(&low) {
                return Ok((found.0, found.1, true));
            }
        }
        err(
            Some(105),
            format!("Cannot open file. Include file \"{name}\" not found."),
            col,
        )
    }

    /// The first candidate that exists: the cache, the virtual files, the disk.
    fn find_file(&mut self, candidates: &[PathBuf]) -> Option<(String, Rc<Vec<Line>>)> {
        for c in candidates {
            let key = c.to_string_lossy().into_owned();
            if let Some(lines) = self.file_cache.get(&key) {
                return Some((key, lines.clone()));
            }
            if let Some(text) = self.opts.files.get(&key) {
                let lines = Rc::new(text_lines(&key, text));
                self.file_cache.insert(key.clone(), lines.clone());
                return Some((key, lines));
            }
        }
        for c in candidates {
            let key = c.to_string_lossy().into_owned();
            if let Ok(bytes) = std::fs::read(c) {
                let lines = Rc::new(text_lines(&key, &String::from_utf8_lossy(&bytes)));
                self.file_cache.insert(key.clone(), lines.clone());
                return Some((key, lines));
            }
        }
        None
    }

    /// `#include name`: run the file's lines.
    pub(super) fn include(
        &mut self,
        name: &str,
        line: &Line,
        col: usize,
        angle: bool,
    ) -> Result<Flow, E> {
        // gpasm reports the include's own diagnostics (105, 231) at the
        // line after it.
        let next = Line {
            file: line.file.clone(),
            lineno: line.lineno + 1,
            text: line.text.clone(),
        };
        let (key, lines, lower) = match self.load_file(name, line, col, angle) {
            Ok(f) => f,
            Err(e) => {
                self.error(&next, e);
                return Ok(Flow::Next);
            }
        };
        if lower {
            self.diag(
                Severity::Warning,
                Some(231),
                &next,
                col,
                "Found lower case match for include filename.",
            );
        }
        // The #include line is listed first, then the file's lines.
        self.end_list();
        if self.include_stack.contains(&key) {
            return err(Some(105), format!("Recursive include of \"{name}\""), col);
        }
        if self.include_stack.len() > 32 {
            return err(Some(105), "Includes nested too deeply", col);
        }
        self.include_stack.push(key);
        let flow = self.run_lines(&lines);
        self.include_stack.pop();
        Ok(if flow == Flow::End {
            Flow::End
        } else {
            Flow::Next
        })
    }

    /// `#include "name"`, `#include <name>`, `include name`.
    pub(super) fn include_directive(&mut self, s: &Stmt) -> Result<Flow, E> {
        let t = s.rest.trim();
        let (name, angle) = if let Some(n) = t.strip_prefix('<').and_then(|s| s.strip_suffix('>')) {
            (n, true)
        } else if let Some(n) = t.strip_prefix('"').and_then(|s| s.strip_suffix('"')) {
            (n, false)
        } else {
            (t, false)
        };
        self.depth += 1;
        let r = self.include(name, s.line, s.rest_col, angle);
        self.depth -= 1;
        r
    }
}
