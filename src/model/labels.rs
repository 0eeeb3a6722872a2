//! Labels from file names: a small pattern language with named fields.
//!
//! A pattern is literal text with fields in braces: `{action}_{person}_{take}`. Field names are
//! ASCII letters, digits and `_`; `{*}` matches text that is not kept as a label; `{{` and `}}` are a
//! literal brace. Two fields must be separated by literal text (otherwise the split is ambiguous).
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
    /// A named field (`None` for the anonymous `{*}`).
    Field(Option<String>),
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
                    let name: String = chars[i + 1..i + 1 + len].iter().collect();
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
                            .any(|p| matches!(p, Piece::Field(Some(n)) if *n == name))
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
                    if matches!(pieces.last(), Some(Piece::Field(_))) {
                        return Err(pattern_error(
                            pattern,
                            start,
                            "two fields with no text between them cannot be told apart",
                        ));
                    }
                    pieces.push(Piece::Field(field));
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
        if !pieces.iter().any(|p| matches!(p, Piece::Field(Some(_)))) {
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
                Piece::Field(Some(n)) => Some(n.as_str()),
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
            .filter(|p| matches!(p, Piece::Field(_)))
            .zip(values)
        {
            if let Piece::Field(Some(name)) = piece {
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
                Piece::Field(_) => after_field = true,
            }
        }
        if after_field && rest.is_empty() {
            "the last field is empty".to_string()
        } else {
            format!("'{rest}' is left over at the end")
        }
    }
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
        Piece::Field(_) => {
            if rest.is_empty() {
                if text.is_empty() {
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
            for end in ends {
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
