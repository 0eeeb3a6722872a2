//! The BVH reader: a single pass over lines, no recursion, no allocation by claimed sizes.

use super::error::{BvhError, BvhErrorKind};
use super::{Bvh, Channel, Joint};

/// A whitespace-separated token with its 1-based line and column.
#[derive(Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    line: usize,
    column: usize,
}

/// Splits one line into tokens with columns (counted in characters).
fn tokens_of(line_text: &str, line: usize) -> impl Iterator<Item = Token<'_>> {
    let mut column = 0usize;
    let mut start: Option<(usize, usize)> = None;
    let mut out = Vec::new();
    for (byte, ch) in line_text.char_indices() {
        column += 1;
        if ch.is_whitespace() {
            if let Some((b, c)) = start.take() {
                out.push(Token {
                    text: &line_text[b..byte],
                    line,
                    column: c,
                });
            }
        } else if start.is_none() {
            start = Some((byte, column));
        }
    }
    if let Some((b, c)) = start {
        out.push(Token {
            text: &line_text[b..],
            line,
            column: c,
        });
    }
    out.into_iter()
}

/// Hierarchy tokens, each line's tokens kept together so names can take the rest of a line.
struct Lines<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    pending: std::collections::VecDeque<Token<'a>>,
    last_line: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines {
            lines: text.lines().enumerate(),
            pending: Default::default(),
            last_line: 0,
        }
    }

    /// Returns the next token, reading further lines as needed.
    fn next_token(&mut self) -> Option<Token<'a>> {
        loop {
            if let Some(t) = self.pending.pop_front() {
                return Some(t);
            }
            let (i, line) = self.lines.next()?;
            self.last_line = i + 1;
            self.pending.extend(tokens_of(line, i + 1));
        }
    }

    /// Takes the tokens left on the current line.
    fn rest_of_line(&mut self) -> Vec<Token<'a>> {
        self.pending.drain(..).collect()
    }

    fn end_error(&self, expected: &str) -> BvhError {
        BvhError::new(
            self.last_line.max(1),
            BvhErrorKind::UnexpectedEnd {
                expected: expected.to_owned(),
            },
        )
    }
}

fn number(t: Token<'_>) -> Result<f64, BvhError> {
    let v: f64 = t.text.parse().map_err(|_| {
        BvhError::new(
            t.line,
            BvhErrorKind::BadNumber {
                text: t.text.to_owned(),
            },
        )
        .at_column(t.column)
    })?;
    if !v.is_finite() {
        return Err(BvhError::new(
            t.line,
            BvhErrorKind::NonFinite {
                text: t.text.to_owned(),
            },
        )
        .at_column(t.column));
    }
    Ok(v)
}

fn unexpected(t: Token<'_>, expected: &str) -> BvhError {
    BvhError::new(
        t.line,
        BvhErrorKind::Unexpected {
            expected: expected.to_owned(),
            found: t.text.to_owned(),
        },
    )
    .at_column(t.column)
}

/// Parses BVH text.
///
/// Accepts any whitespace (tabs, CRLF, trailing spaces), keywords in any case, names with spaces or
/// colons, several ROOTs, any count and order of channels on any joint. `Frames:` must match the
/// number of frame rows, every row must hold one value per channel, and every value must be finite.
pub fn parse(text: &str) -> Result<Bvh, BvhError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = Lines::new(text);
    match lines.next_token() {
        Some(t) if t.text.eq_ignore_ascii_case("HIERARCHY") => {}
        Some(t) => {
            return Err(BvhError::new(t.line, BvhErrorKind::MissingHierarchy).at_column(t.column))
        }
        None => return Err(BvhError::new(1, BvhErrorKind::MissingHierarchy)),
    }

    let mut joints: Vec<Joint> = Vec::new();
    let mut channel_count = 0usize;
    // Open blocks: Some(joint index) for a joint, None for an End Site.
    let mut stack: Vec<Option<usize>> = Vec::new();
    // A declared joint or End Site waiting for its `{`.
    let mut awaiting_brace: Option<Option<usize>> = None;
    let current = |stack: &[Option<usize>], joints: &[Joint]| -> Option<String> {
        stack
            .iter()
            .rev()
            .find_map(|s| s.map(|j| joints[j].name.clone()))
    };

    let motion_token = loop {
        let Some(t) = lines.next_token() else {
            return Err(lines.end_error(if stack.is_empty() {
                "ROOT or MOTION"
            } else {
                "}"
            }));
        };
        let joint_name = || current(&stack, &joints);
        if let Some(block) = awaiting_brace.take() {
            if t.text != "{" {
                return Err(unexpected(t, "{").in_joint(joint_name().as_deref()));
            }
            stack.push(block);
            continue;
        }
        let word = t.text;
        if word.eq_ignore_ascii_case("ROOT") || word.eq_ignore_ascii_case("JOINT") {
            let is_root = word.eq_ignore_ascii_case("ROOT");
            let parent = stack.last().copied();
            if is_root && !stack.is_empty() {
                return Err(unexpected(t, "JOINT, End Site, OFFSET, CHANNELS or }")
                    .in_joint(joint_name().as_deref()));
            }
            if !is_root && stack.is_empty() {
                return Err(unexpected(t, "ROOT"));
            }
            if let Some(None) = parent {
                return Err(
                    unexpected(t, "OFFSET or } inside End Site").in_joint(joint_name().as_deref())
                );
            }
            let mut rest = lines.rest_of_line();
            let brace = rest.last().is_some_and(|r| r.text == "{");
            if brace {
                rest.pop();
            }
            if rest.is_empty() {
                return Err(BvhError::new(t.line, BvhErrorKind::MissingName).at_column(t.column));
            }
            let name = rest.iter().map(|r| r.text).collect::<Vec<_>>().join(" ");
            joints.push(Joint {
                name,
                parent: parent.flatten(),
                offset: [0.0; 3],
                channels: Vec::new(),
                first_channel: channel_count,
                end_site: None,
                line: t.line,
            });
            let block = Some(joints.len() - 1);
            if brace {
                stack.push(block);
            } else {
                awaiting_brace = Some(block);
            }
        } else if word.eq_ignore_ascii_case("End") {
            let mut rest = lines.rest_of_line();
            let brace = rest.last().is_some_and(|r| r.text == "{");
            if brace {
                rest.pop();
            }
            if rest.len() != 1 || !rest[0].text.eq_ignore_ascii_case("Site") {
                return Err(unexpected(t, "End Site").in_joint(joint_name().as_deref()));
            }
            match stack.last() {
                Some(Some(_)) => {}
                _ => return Err(unexpected(t, "JOINT, OFFSET, CHANNELS or }")),
            }
            if brace {
                stack.push(None);
            } else {
                awaiting_brace = Some(None);
            }
        } else if word.eq_ignore_ascii_case("OFFSET") {
            let mut v = [0.0; 3];
            for slot in &mut v {
                let n = lines
                    .pending
                    .pop_front()
                    .ok_or_else(|| {
                        BvhError::new(
                            t.line,
                            BvhErrorKind::UnexpectedEnd {
                                expected: "three numbers after OFFSET".into(),
                            },
                        )
                    })
                    .map_err(|e| e.in_joint(joint_name().as_deref()))?;
                *slot = number(n).map_err(|e| e.in_joint(joint_name().as_deref()))?;
            }
            match stack.last() {
                Some(Some(j)) => joints[*j].offset = v,
                Some(None) => {
                    let owner = stack.iter().rev().find_map(|s| *s);
                    if let Some(j) = owner {
                        joints[j].end_site = Some(v);
                    }
                }
                None => return Err(unexpected(t, "ROOT or MOTION")),
            }
        } else if word.eq_ignore_ascii_case("CHANNELS") {
            let Some(Some(j)) = stack.last().copied() else {
                return Err(unexpected(t, "OFFSET or }").in_joint(joint_name().as_deref()));
            };
            let rest = lines.rest_of_line();
            let Some((count, names)) = rest.split_first() else {
                return Err(BvhError::new(
                    t.line,
                    BvhErrorKind::UnexpectedEnd {
                        expected: "a channel count after CHANNELS".into(),
                    },
                )
                .in_joint(joint_name().as_deref()));
            };
            if count.text.parse::<usize>().ok() != Some(names.len()) {
                return Err(BvhError::new(
                    count.line,
                    BvhErrorKind::ChannelCount {
                        declared: count.text.to_owned(),
                        listed: names.len(),
                    },
                )
                .at_column(count.column)
                .in_joint(joint_name().as_deref()));
            }
            let mut channels = Vec::with_capacity(names.len());
            for n in names {
                let c = Channel::from_name(n.text).ok_or_else(|| {
                    BvhError::new(
                        n.line,
                        BvhErrorKind::BadChannel {
                            name: n.text.to_owned(),
                        },
                    )
                    .at_column(n.column)
                    .in_joint(joint_name().as_deref())
                })?;
                channels.push(c);
            }
            // A second CHANNELS line on one joint would break the frame-row layout.
            if !joints[j].channels.is_empty() {
                return Err(
                    unexpected(t, "one CHANNELS line per joint").in_joint(joint_name().as_deref())
                );
            }
            let joint = &mut joints[j];
            joint.first_channel = channel_count;
            channel_count += channels.len();
            joint.channels = channels;
        } else if word == "}" {
            if stack.pop().is_none() {
                return Err(unexpected(t, "ROOT or MOTION"));
            }
        } else if word.eq_ignore_ascii_case("MOTION") && stack.is_empty() {
            break t;
        } else {
            let expected = if stack.is_empty() {
                "ROOT or MOTION"
            } else {
                "JOINT, End Site, OFFSET, CHANNELS or }"
            };
            return Err(unexpected(t, expected).in_joint(joint_name().as_deref()));
        }
    };
    if joints.is_empty() {
        return Err(unexpected(motion_token, "ROOT"));
    }
    // Channels are laid out in joint declaration order, whatever order CHANNELS lines came in.
    let mut next = 0;
    for j in &mut joints {
        j.first_channel = next;
        next += j.channels.len();
    }
    if channel_count == 0 {
        return Err(BvhError::new(motion_token.line, BvhErrorKind::NoChannels));
    }

    let frames_declared = read_header_value(&mut lines, "Frames")?;
    let declared = frames_declared.1;
    let declared_frames = declared.text.parse::<usize>().map_err(|_| {
        BvhError::new(
            declared.line,
            BvhErrorKind::BadNumber {
                text: declared.text.to_owned(),
            },
        )
        .at_column(declared.column)
    })?;
    let (_, ft) = read_header_value(&mut lines, "Frame Time")?;
    let frame_time = number(ft)?;
    if frame_time <= 0.0 {
        return Err(
            BvhError::new(ft.line, BvhErrorKind::BadFrameTime { value: frame_time })
                .at_column(ft.column),
        );
    }
    if let Some(extra) = lines.pending.pop_front() {
        return Err(unexpected(extra, "end of line after Frame Time"));
    }

    // Reserve by what the text can hold, never by the header's claim.
    // Every value needs at least two bytes (a digit and a separator).
    let mut motion: Vec<f64> = Vec::with_capacity(
        declared_frames
            .saturating_mul(channel_count)
            .min(text.len() / 2),
    );
    let mut rows = 0usize;
    let mut last_line = ft.line;
    for (i, line) in lines.lines.by_ref() {
        last_line = i + 1;
        let mut count = 0usize;
        let start = motion.len();
        for t in tokens_of(line, i + 1) {
            count += 1;
            if count <= channel_count {
                motion.push(number(t)?);
            }
        }
        if count == 0 {
            continue;
        }
        if count != channel_count {
            motion.truncate(start);
            return Err(BvhError::new(
                i + 1,
                BvhErrorKind::RowLength {
                    frame: rows,
                    found: count,
                    expected: channel_count,
                },
            ));
        }
        rows += 1;
    }
    if rows != declared_frames {
        return Err(BvhError::new(
            if rows < declared_frames {
                last_line
            } else {
                declared.line
            },
            BvhErrorKind::FrameCount {
                declared: declared_frames,
                found: rows,
            },
        ));
    }
    Ok(Bvh {
        joints,
        frame_time,
        channel_count,
        motion,
    })
}

/// Reads `Frames: N` or `Frame Time: T` (colon attached or not, any case) and returns the value token.
fn read_header_value<'a>(
    lines: &mut Lines<'a>,
    key: &str,
) -> Result<(Token<'a>, Token<'a>), BvhError> {
    let expected = format!("{key}:");
    let first = lines
        .next_token()
        .ok_or_else(|| lines.end_error(&expected))?;
    let mut words: Vec<Token<'a>> = vec![first];
    words.extend(lines.rest_of_line());
    let line_text = words.iter().map(|t| t.text).collect::<Vec<_>>().join(" ");
    let Some((head, tail)) = line_text.split_once(':') else {
        return Err(unexpected(first, &expected));
    };
    if !head.trim().eq_ignore_ascii_case(key) {
        return Err(unexpected(first, &expected));
    }
    let value_text = tail.trim();
    if value_text.is_empty() {
        return Err(BvhError::new(
            first.line,
            BvhErrorKind::UnexpectedEnd {
                expected: format!("a value after {expected}"),
            },
        ));
    }
    // The value is the last token; its column is where it starts on the line.
    let value = *words.last().unwrap_or(&first);
    let value = if value.text.contains(':') {
        let (_, v) = value.text.split_once(':').unwrap_or(("", value.text));
        Token {
            text: v,
            line: value.line,
            column: value.column + value.text.len() - v.len(),
        }
    } else {
        value
    };
    if value.text != value_text {
        return Err(unexpected(value, &format!("one value after {expected}")));
    }
    Ok((first, value))
}
