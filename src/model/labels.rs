//! Labels from file names: a small pattern language with named fields.
//!
//! A pattern is literal text with fields in braces: `{action}_{person}_{take}`. Field names are
//! ASCII letters, digits and `_`; `{*}` matches text that is not kept as a label; `{{` and `}}` are a
//! literal brace. Two fields must be separated by literal text (otherwise the split is ambiguous).
//! A width, `{person:2}`, makes a field span exactly that many parts of the name, parts being
//! separated by `_` or `-` (files named `ACTOR_GAIT_STYLE` give `person = ACTOR_GAIT` with
//! `{person:2}_{style}`).
//! A file name is matched after its directories are dropped and, unless the pattern itself ends in
//! an extension, after its extension (`.bvh`) is dropped. Fields match non-empty text; when several
//! splits fit, earlier fields take the shortest text.

use std::collections::BTreeMap;

use super::ModelError;

/// The default pattern: Bandai Namco `dataset-1_<action>_<person>_<take>.bvh` (and `dataset-2_...`).
pub const DEFAULT_PATTERN: &str = "{*}_{action}_{person}_{take}";

/// One piece of a parsed pattern.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Piece {
    Literal(String),
    /// A named field (`None` for the anonymous `{*}`) and its width in parts, if given.
    Field(Option<String>, Option<usize>),
}

/// A parsed label pattern.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabelPattern {
    /// The pattern text as given.
    pub source: String,
    pieces: Vec<Piece>,
}

impl Default for LabelPattern {
    fn default() -> Self {
        LabelPattern::parse(DEFAULT_PATTERN).unwrap_or(LabelPattern {
            source: String::new(),
            pieces: Vec::new(),
        })
    }
}

fn pattern_error(pattern: &str, at: usize, reason: impl Into<String>) -> ModelError {
    ModelError::Pattern {
        pattern: pattern.to_string(),
        at,
        reason: reason.into(),
    }
}

impl LabelPattern {
    /// Parses a pattern such as `{action}_{person}_{take}`; errors name the character position.
    pub fn parse(pattern: &str) -> Result<LabelPattern, ModelError> {
        let chars: Vec<char> = pattern.chars().collect();
        let mut pieces: Vec<Piece> = Vec::new();
        let mut literal = String::new();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            match c {
                '{' if chars.get(i + 1) == Some(&'{') => {
                    literal.push('{');
                    i += 2;
                }
                '}' if chars.get(i + 1) == Some(&'}') => {
                    literal.push('}');
                    i += 2;
                }
                '}' => {
                    return Err(pattern_error(
                        pattern,
                        i,
                        "'}' without an opening '{' (write '}}' for a literal brace)",
                    ))
                }
                '{' => {
                    let start = i;
                    let close = chars[i + 1..].iter().position(|&ch| ch == '}');
                    let Some(len) = close else {
                        return Err(pattern_error(pattern, start, "'{' is never closed"));
                    };
                    let inside: String = chars[i + 1..i + 1 + len].iter().collect();
                    let (name, width) = match inside.split_once(':') {
                        Some((name, w)) => match w.parse::<usize>() {
                            Ok(w) if w >= 1 => (name.to_string(), Some(w)),
                            _ => {
                                return Err(pattern_error(
                                    pattern,
                                    start,
                                    format!("field width '{w}' is not a whole number of parts ≥ 1 (e.g. '{{person:2}}')"),
                                ))
                            }
                        },
                        None => (inside, None),
                    };
                    if name.is_empty() {
                        return Err(pattern_error(
                            pattern,
                            start,
                            "empty field '{}' (name it, e.g. '{person}', or use '{*}' to skip text)",
                        ));
                    }
                    let field = if name == "*" {
                        None
                    } else {
                        if let Some(bad) = name
                            .chars()
                            .find(|ch| !(ch.is_ascii_alphanumeric() || *ch == '_'))
                        {
                            return Err(pattern_error(
                                pattern,
                                start,
                                format!("field name '{name}' contains '{bad}' (use letters, digits and '_')"),
                            ));
                        }
                        if pieces
                            .iter()
                            .any(|p| matches!(p, Piece::Field(Some(n), _) if *n == name))
                        {
                            return Err(pattern_error(
                                pattern,
                                start,
                                format!("field '{name}' appears twice"),
                            ));
                        }
                        Some(name)
                    };
                    if !literal.is_empty() {
                        pieces.push(Piece::Literal(std::mem::take(&mut literal)));
                    }
                    if matches!(pieces.last(), Some(Piece::Field(..))) {
                        return Err(pattern_error(
                            pattern,
                            start,
                            "two fields with no text between them cannot be told apart",
                        ));
                    }
                    pieces.push(Piece::Field(field, width));
                    i += len + 2;
                }
                _ => {
                    literal.push(c);
                    i += 1;
                }
            }
        }
        if !literal.is_empty() {
            pieces.push(Piece::Literal(literal));
        }
        if !pieces.iter().any(|p| matches!(p, Piece::Field(Some(_), _))) {
            return Err(pattern_error(
                pattern,
                0,
                "no named field (write e.g. '{person}_{action}_{take}')",
            ));
        }
        Ok(LabelPattern {
            source: pattern.to_string(),
            pieces,
        })
    }

    /// Returns the named fields in pattern order.
    pub fn fields(&self) -> Vec<&str> {
        self.pieces
            .iter()
            .filter_map(|p| match p {
                Piece::Field(Some(n), _) => Some(n.as_str()),
                _ => None,
            })
            .collect()
    }

    /// Matches a file name (directories and, unless the pattern ends in one, the extension are
    /// dropped) and returns field name → value.
    pub fn apply(&self, file_name: &str) -> Result<BTreeMap<String, String>, ModelError> {
        let base = file_name
            .rsplit(['/', '\\'])
            .next()
            .unwrap_or(file_name)
            .to_string();
        let pattern_has_ext =
            matches!(self.pieces.last(), Some(Piece::Literal(l)) if l.contains('.'));
        let stem = match base.rfind('.') {
            Some(dot) if !pattern_has_ext && dot > 0 => &base[..dot],
            _ => base.as_str(),
        };
        let mut values = Vec::new();
        if !match_from(&self.pieces, stem, &mut values) {
            return Err(ModelError::Label {
                file: base.clone(),
                pattern: self.source.clone(),
                reason: self.explain(stem),
            });
        }
        let mut out = BTreeMap::new();
        for (piece, value) in self
            .pieces
            .iter()
            .filter(|p| matches!(p, Piece::Field(..)))
            .zip(values)
        {
            if let Piece::Field(Some(name), _) = piece {
                out.insert(name.clone(), value);
            }
        }
        Ok(out)
    }

    /// Says which literal of the pattern could not be found in `stem` (for error messages).
    fn explain(&self, stem: &str) -> String {
        let mut rest = stem;
        let mut after_field = false;
        for piece in &self.pieces {
            match piece {
                Piece::Literal(l) => {
                    let found = if after_field {
                        rest.get(1..)
                            .and_then(|r| r.find(l.as_str()))
                            .map(|k| k + 1)
                    } else if rest.starts_with(l.as_str()) {
                        Some(0)
                    } else {
                        None
                    };
                    match found {
                        Some(k) => rest = &rest[k + l.len()..],
                        None if after_field => {
                            return format!("expected '{l}' after a non-empty field in '{rest}'")
                        }
                        None => return format!("expected '{l}' at the start of '{rest}'"),
                    }
                    after_field = false;
                }
                Piece::Field(..) => after_field = true,
            }
        }
        if after_field && rest.is_empty() {
            "the last field is empty".to_string()
        } else {
            format!("'{rest}' is left over at the end")
        }
    }
}

/// Returns whether `value` is exactly `width` non-empty parts separated by `_` or `-`.
fn spans_parts(value: &str, width: usize) -> bool {
    let parts: Vec<&str> = value.split(['_', '-']).collect();
    parts.len() == width && parts.iter().all(|p| !p.is_empty())
}

/// Matches `pieces` against all of `text`, pushing one value per field; backtracks over splits.
fn match_from(pieces: &[Piece], text: &str, values: &mut Vec<String>) -> bool {
    let Some((first, rest)) = pieces.split_first() else {
        return text.is_empty();
    };
    match first {
        Piece::Literal(l) => text
            .strip_prefix(l.as_str())
            .is_some_and(|t| match_from(rest, t, values)),
        Piece::Field(_, width) => {
            let fits = |value: &str| width.map_or(true, |w| spans_parts(value, w));
            if rest.is_empty() {
                if text.is_empty() || !fits(text) {
                    return false;
                }
                values.push(text.to_string());
                return true;
            }
            let ends: Vec<usize> = text
                .char_indices()
                .map(|(k, _)| k)
                .skip(1)
                .chain(std::iter::once(text.len()))
                .collect();
            for end in ends.into_iter().filter(|&end| fits(&text[..end])) {
                values.push(text[..end].to_string());
                if match_from(rest, &text[end..], values) {
                    return true;
                }
                values.pop();
            }
            false
        }
    }
}

/// Where file labels come from: a [`LabelPattern`] on the file name, or a [`LabelTable`] read
/// from a labels file.
pub trait Labeller {
    /// Returns the labels of a file (directories in `file_name` are ignored).
    fn labels(&self, file_name: &str) -> Result<BTreeMap<String, String>, ModelError>;
    /// Returns the label names this source gives.
    fn label_names(&self) -> Vec<&str>;
    /// Returns how the source is named in messages (the pattern, or the labels file).
    fn describe(&self) -> String;
}

impl Labeller for LabelPattern {
    fn labels(&self, file_name: &str) -> Result<BTreeMap<String, String>, ModelError> {
        self.apply(file_name)
    }

    fn label_names(&self) -> Vec<&str> {
        self.fields()
    }

    fn describe(&self) -> String {
        self.source.clone()
    }
}

/// A problem in a labels file, with its line (from 1).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabelsFileError {
    /// The line of the problem (from 1).
    pub line: usize,
    /// What is wrong.
    pub reason: String,
}

impl std::fmt::Display for LabelsFileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "labels file, line {}: {}", self.line, self.reason)
    }
}

impl std::error::Error for LabelsFileError {}

/// Labels given per file in a table (CSV or TSV with a header line naming the columns: `file`,
/// then labels such as `person`, `action`, `take`), for names no pattern fits.
///
/// The separator is a tab when the header holds one, else a comma; a CSV value may be quoted
/// (`"a, b"`, `""` for a quote). Empty lines and lines starting with `#` are skipped; an empty
/// value leaves that label out. Files are matched by name without directories, with or without
/// their extension.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LabelTable {
    /// Label names in column order (the `file` column excluded).
    pub columns: Vec<String>,
    /// Per file name, its labels.
    pub rows: Vec<(String, BTreeMap<String, String>)>,
}

/// Returns a file name without directories.
fn base_name(file: &str) -> &str {
    file.rsplit(['/', '\\']).next().unwrap_or(file)
}

/// Returns a file name without directories and extension.
fn stem_of(file: &str) -> &str {
    let base = base_name(file);
    match base.rfind('.') {
        Some(dot) if dot > 0 => &base[..dot],
        _ => base,
    }
}

/// Splits one CSV line (quotes allowed) or TSV line (no quoting) into values.
fn split_line(line: &str, tab: bool) -> Result<Vec<String>, String> {
    if tab {
        return Ok(line.split('\t').map(|v| v.trim().to_string()).collect());
    }
    let mut out = Vec::new();
    let mut value = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    let mut was_quoted = false;
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                value.push('"');
                chars.next();
            }
            '"' if quoted => quoted = false,
            '"' if value.trim().is_empty() => {
                value.clear();
                quoted = true;
                was_quoted = true;
            }
            ',' if !quoted => {
                out.push(if was_quoted {
                    std::mem::take(&mut value)
                } else {
                    std::mem::take(&mut value).trim().to_string()
                });
                was_quoted = false;
            }
            _ => value.push(c),
        }
    }
    if quoted {
        return Err("a quoted value is never closed".into());
    }
    out.push(if was_quoted {
        value
    } else {
        value.trim().to_string()
    });
    Ok(out)
}

impl LabelTable {
    /// Reads a labels file; errors name the line.
    pub fn parse(text: &str) -> Result<LabelTable, LabelsFileError> {
        let err = |line: usize, reason: String| LabelsFileError { line, reason };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let Some((at, header)) = lines.next() else {
            return Err(err(
                1,
                "no header line (e.g. 'file,person,action,take')".into(),
            ));
        };
        let tab = header.contains('\t');
        let names = split_line(header, tab).map_err(|e| err(at, e))?;
        let Some(file_col) = names.iter().position(|n| n.eq_ignore_ascii_case("file")) else {
            return Err(err(
                at,
                format!(
                    "the header names no 'file' column (found: {}); expected e.g. 'file,person,action,take'",
                    names.join(", ")
                ),
            ));
        };
        for (k, n) in names.iter().enumerate() {
            if n.is_empty() || !n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(err(
                    at,
                    format!(
                        "column {} is named '{n}' (use letters, digits and '_')",
                        k + 1
                    ),
                ));
            }
            if names[..k].contains(n) {
                return Err(err(at, format!("column '{n}' appears twice")));
            }
        }
        let mut table = LabelTable {
            columns: names
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != file_col)
                .map(|(_, n)| n.clone())
                .collect(),
            rows: Vec::new(),
        };
        for (at, line) in lines {
            let values = split_line(line, tab).map_err(|e| err(at, e))?;
            if values.len() != names.len() {
                return Err(err(
                    at,
                    format!(
                        "{} values for {} columns ({})",
                        values.len(),
                        names.len(),
                        names.join(", ")
                    ),
                ));
            }
            let file = base_name(&values[file_col]).to_string();
            if file.is_empty() {
                return Err(err(at, "an empty file name".into()));
            }
            if table.rows.iter().any(|(f, _)| *f == file) {
                return Err(err(at, format!("file '{file}' is listed twice")));
            }
            let labels = names
                .iter()
                .zip(values)
                .enumerate()
                .filter(|(k, (_, v))| *k != file_col && !v.is_empty())
                .map(|(_, (n, v))| (n.clone(), v))
                .collect();
            table.rows.push((file, labels));
        }
        Ok(table)
    }

    /// Returns the labels of a file, matched by name with or without its extension.
    pub fn get(&self, file_name: &str) -> Option<&BTreeMap<String, String>> {
        let base = base_name(file_name);
        let stem = stem_of(file_name);
        let found = self.rows.iter().find(|(f, _)| f == base);
        found
            .or_else(|| self.rows.iter().find(|(f, _)| stem_of(f) == stem))
            .map(|(_, l)| l)
    }

    /// Returns the table as TSV that [`LabelTable::parse`] reads back: a header `file` and the
    /// columns, one line per file (tabs and line breaks inside values become spaces).
    pub fn to_tsv(&self) -> String {
        let clean = |v: &str| v.replace(['\t', '\n', '\r'], " ");
        let mut out = String::from("file");
        for c in &self.columns {
            out.push('\t');
            out.push_str(&clean(c));
        }
        out.push('\n');
        for (file, labels) in &self.rows {
            out.push_str(&clean(file));
            for c in &self.columns {
                out.push('\t');
                out.push_str(&clean(labels.get(c).map_or("", String::as_str)));
            }
            out.push('\n');
        }
        out
    }
}

impl Labeller for LabelTable {
    fn labels(&self, file_name: &str) -> Result<BTreeMap<String, String>, ModelError> {
        self.get(file_name)
            .cloned()
            .ok_or_else(|| ModelError::Label {
                file: base_name(file_name).to_string(),
                pattern: self.describe(),
                reason: format!(
                    "no line of the labels file names it ({} files listed)",
                    self.rows.len()
                ),
            })
    }

    fn label_names(&self) -> Vec<&str> {
        self.columns.iter().map(String::as_str).collect()
    }

    fn describe(&self) -> String {
        format!("labels file ({})", self.columns.join(", "))
    }
}

#[cfg(test)]
mod table_tests {
    use super::*;

    #[test]
    fn a_width_makes_a_field_span_several_parts() {
        let p = LabelPattern::parse("{person:2}_{action}").unwrap();
        let l = p.apply("ann_slow_walk.bvh").unwrap();
        assert_eq!(
            (l["person"].as_str(), l["action"].as_str()),
            ("ann_slow", "walk")
        );
        let p = LabelPattern::parse("{action}_{person:2}").unwrap();
        let l = p.apply("walk_ann-slow.bvh").unwrap();
        assert_eq!(l["person"], "ann-slow");
        assert!(p.apply("walk_ann.bvh").is_err());
        assert!(LabelPattern::parse("{person:0}_{action}").is_err());
        assert!(LabelPattern::parse("{person:x}_{action}").is_err());
    }

    #[test]
    fn a_labels_file_reads_csv_and_tsv_and_names_bad_lines() {
        let csv =
            "# labels\nfile,person,action,take\nA1.bvh,ann,walk,1\n\"x, y.bvh\",bo,\"run\",\n";
        let t = LabelTable::parse(csv).unwrap();
        assert_eq!(t.columns, ["person", "action", "take"]);
        assert_eq!(t.labels("dir/A1.bvh").unwrap()["person"], "ann");
        assert_eq!(t.labels("x, y").unwrap()["action"], "run");
        assert!(!t.labels("x, y.bvh").unwrap().contains_key("take"));
        assert!(t.labels("B.bvh").is_err());
        let back = LabelTable::parse(&t.to_tsv()).unwrap();
        assert_eq!(back, t);
        let e = LabelTable::parse("file,person\na.bvh,ann,extra\n").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(LabelTable::parse("person,action\n").is_err());
        assert!(LabelTable::parse("file,person\na,x\na,y\n").is_err());
        assert!(LabelTable::parse("").is_err());
    }
}
