//! The BVH reader: one pass over the bytes, no recursion, no allocation by claimed sizes.
//!
//! The hierarchy is read token by token with a small byte cursor; the motion section, which is
//! nearly all of a file, has its own tight loop that parses numbers straight into the motion array
//! (see [`fast_number`]). Columns are only counted when an error is built.

use std::collections::HashMap;

use super::error::{snippet, BvhError, BvhErrorKind};
use super::{Bvh, Channel, Joint};

/// Joint positions allowed beyond one per byte of text (see [`parse`]).
const JOINT_FRAMES_SLACK: usize = 1 << 20;

/// Tells whether an ASCII byte is whitespace that does not end a line.
#[inline(always)]
fn is_inline_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | 0x0b | 0x0c)
}

/// A whitespace-separated token: its text, its byte offset, its line and where that line starts.
#[derive(Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    start: usize,
    line: usize,
    line_start: usize,
}

/// A position in the text: byte offset plus the 1-based line it is on.
///
/// Lines end at LF, CRLF or a lone CR. Every other Unicode whitespace separates tokens. `pos` is
/// always on a character boundary: it moves over ASCII bytes one at a time and over other
/// characters whole.
struct Cursor<'a> {
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
    line: usize,
    line_start: usize,
    /// Line of the last token read (where "file ends early" errors point).
    last_token_line: usize,
}

impl<'a> Cursor<'a> {
    fn new(text: &'a str) -> Self {
        Cursor {
            text,
            bytes: text.as_bytes(),
            pos: 0,
            line: 1,
            line_start: 0,
            last_token_line: 1,
        }
    }

    /// Returns the byte length of the non-line-ending whitespace character at `at`, or 0.
    #[inline]
    fn space_len(&self, at: usize) -> usize {
        match self.bytes.get(at) {
            Some(&b) if is_inline_space(b) => 1,
            Some(&b) if b >= 0x80 => unicode_space_len(self.text, at),
            _ => 0,
        }
    }

    fn skip_space(&mut self) {
        loop {
            let n = self.space_len(self.pos);
            if n == 0 {
                return;
            }
            self.pos += n;
        }
    }

    fn at_line_end(&self) -> bool {
        matches!(self.bytes.get(self.pos), None | Some(b'\n' | b'\r'))
    }

    /// Consumes one line break; returns false at the end of the text.
    fn newline(&mut self) -> bool {
        match self.bytes.get(self.pos) {
            Some(b'\n') => self.pos += 1,
            Some(b'\r') => {
                self.pos += 1;
                if self.bytes.get(self.pos) == Some(&b'\n') {
                    self.pos += 1;
                }
            }
            _ => return false,
        }
        self.line += 1;
        self.line_start = self.pos;
        true
    }

    fn token_at(&mut self, start: usize, end: usize) -> Token<'a> {
        self.last_token_line = self.line;
        Token {
            text: &self.text[start..end],
            start,
            line: self.line,
            line_start: self.line_start,
        }
    }

    /// Returns the next token on the current line, if any.
    fn token_in_line(&mut self) -> Option<Token<'a>> {
        self.skip_space();
        if self.at_line_end() {
            return None;
        }
        let start = self.pos;
        self.pos = token_end(self.text, start);
        Some(self.token_at(start, self.pos))
    }

    /// Returns the next token, reading further lines as needed.
    fn next_token(&mut self) -> Option<Token<'a>> {
        loop {
            if let Some(t) = self.token_in_line() {
                return Some(t);
            }
            if !self.newline() {
                return None;
            }
        }
    }

    /// Returns the rest of the current line without surrounding whitespace (None when blank).
    fn rest_of_line(&mut self) -> Option<Token<'a>> {
        self.skip_space();
        let start = self.pos;
        while !self.at_line_end() {
            self.pos += 1;
        }
        let text = self.text[start..self.pos].trim_end();
        (!text.is_empty()).then(|| self.token_at(start, start + text.len()))
    }

    /// Returns an error located at the last token read.
    fn end_error(&self, kind: BvhErrorKind) -> BvhError {
        BvhError::new(self.last_token_line, kind)
    }
}

/// Returns the byte length of the whitespace character starting at byte `at`, or 0.
///
/// Only called on a non-ASCII byte at a character boundary. Line breaks never reach here.
#[cold]
fn unicode_space_len(text: &str, at: usize) -> usize {
    match text.get(at..).and_then(|s| s.chars().next()) {
        Some(c) if c.is_whitespace() => c.len_utf8(),
        _ => 0,
    }
}

/// Returns where the token starting at `start` ends (at whitespace, a line break or the end).
#[inline]
fn token_end(text: &str, start: usize) -> usize {
    let bytes = text.as_bytes();
    let mut i = start;
    while let Some(&b) = bytes.get(i) {
        if b < 0x80 {
            if is_inline_space(b) || b == b'\n' || b == b'\r' {
                break;
            }
            i += 1;
        } else {
            if unicode_space_len(text, i) > 0 {
                break;
            }
            // Step over the whole character.
            i += text
                .get(i..)
                .and_then(|s| s.chars().next())
                .map_or(1, char::len_utf8);
        }
    }
    i
}

/// Returns the 1-based column (in characters) of byte `at` on the line starting at `line_start`.
fn column_of(text: &str, line_start: usize, at: usize) -> usize {
    1 + text
        .as_bytes()
        .get(line_start..at)
        .map_or(0, |s| s.iter().filter(|&&b| b & 0xC0 != 0x80).count())
}

impl Token<'_> {
    fn column(&self, text: &str) -> usize {
        column_of(text, self.line_start, self.start)
    }

    fn error(&self, text: &str, kind: BvhErrorKind) -> BvhError {
        BvhError::new(self.line, kind).at_column(self.column(text))
    }

    fn unexpected(&self, text: &str, expected: &str) -> BvhError {
        self.error(
            text,
            BvhErrorKind::Unexpected {
                expected: expected.to_owned(),
                found: snippet(self.text),
            },
        )
    }
}

/// Exact powers of ten (every one up to 10^22 is a double).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a plain decimal number starting at byte `i` (`[+-]digits[.digits][(e|E)[+-]digits]`)
/// when it can be rounded exactly in one step, returning its value and where it ends.
///
/// This is Clinger's fast path: a mantissa of at most 19 digits whose value is ≤ 2^53 is an exact
/// double, and so is 10^k for k ≤ 22, so one IEEE multiplication or division rounds the exact
/// decimal correctly. `None` (more digits, larger exponents, anything unusual, or a token that
/// does not end at whitespace) sends the caller to `str::parse`, which decides and rounds every
/// other case; the results are bit-identical either way.
#[inline(always)]
fn fast_number(b: &[u8], mut i: usize) -> Option<(f64, usize)> {
    // Signs are as random as the data: no branch on them.
    let first = b.get(i).copied().unwrap_or(0);
    let negative = first == b'-';
    i += usize::from(negative | (first == b'+'));
    let mut mantissa = 0u64;
    let mut digits = eat_digits(b, &mut i, &mut mantissa);
    let mut exponent = 0i32;
    if b.get(i) == Some(&b'.') {
        i += 1;
        let frac = eat_digits(b, &mut i, &mut mantissa);
        digits += frac;
        exponent = -(frac as i32);
    }
    if digits == 0 || digits > 19 {
        return None;
    }
    if let Some(b'e' | b'E') = b.get(i) {
        i += 1;
        let exp_negative = match b.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let exp_start = i;
        let mut e = 0i32;
        while let Some(&c) = b.get(i) {
            let d = c.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            e = e * 10 + i32::from(d);
            i += 1;
            if i - exp_start > 4 {
                return None;
            }
        }
        if i == exp_start {
            return None;
        }
        exponent += if exp_negative { -e } else { e };
    }
    match b.get(i) {
        None => {}
        Some(&c) if is_inline_space(c) || c == b'\n' || c == b'\r' => {}
        Some(_) => return None,
    }
    if mantissa > 1 << 53 {
        return None;
    }
    let m = mantissa as f64;
    let value = match exponent {
        0..=22 => m * POW10[exponent as usize],
        -22..=-1 => m / POW10[(-exponent) as usize],
        _ => return None,
    };
    // `value` is not negative, so setting the sign bit negates it (and gives −0 for "-0").
    Some((
        f64::from_bits(value.to_bits() | (u64::from(negative) << 63)),
        i,
    ))
}

/// Multiplier shifting a mantissa left by `n` decimal digits.
const POW10_U64: [u64; 9] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
];

/// Appends the run of ASCII digits at `*i` to `mantissa` and moves `*i` past them; returns how
/// many digits there were. Stops early once more than 19 digits are read (the caller then takes
/// the slow path, so a wrapped mantissa never matters).
///
/// Eight bytes at a time where the text has them: the bytes become digit values by XOR with
/// `'0'`; a byte is a digit exactly when its value is below 10, which adding 0x76 shows in its
/// top bit (a carry out of a non-digit byte can only spoil bytes after it, which are not used).
/// The leading digits are shifted to the top of the word, so the bytes below read as leading
/// zeros, and folded pairwise into one number (Lemire's eight-digit trick). This avoids a
/// mispredicted branch per digit-run length.
#[inline(always)]
fn eat_digits(b: &[u8], i: &mut usize, mantissa: &mut u64) -> usize {
    let start = *i;
    while let Some(chunk) = b.get(*i..*i + 8) {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let x = u64::from_le_bytes(word) ^ 0x3030_3030_3030_3030;
        let non_digit = (x.wrapping_add(0x7676_7676_7676_7676) | x) & 0x8080_8080_8080_8080;
        if non_digit != 0 {
            let n = (non_digit.trailing_zeros() / 8) as usize;
            if n > 0 {
                let v = eight_digits(x << (8 * (8 - n)));
                *mantissa = mantissa.wrapping_mul(POW10_U64[n]).wrapping_add(v);
                *i += n;
            }
            return *i - start;
        }
        *mantissa = mantissa
            .wrapping_mul(POW10_U64[8])
            .wrapping_add(eight_digits(x));
        *i += 8;
        if *i - start > 19 {
            return *i - start;
        }
    }
    while let Some(&c) = b.get(*i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 || *i - start > 19 {
            break;
        }
        *mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        *i += 1;
    }
    *i - start
}

/// Returns the value of eight digit values packed in a word, the first (most significant) in the
/// lowest byte.
#[inline(always)]
fn eight_digits(x: u64) -> u64 {
    let x = x.wrapping_mul(10).wrapping_add(x >> 8);
    let lo = (x & 0x0000_00FF_0000_00FF).wrapping_mul(100 + (1_000_000 << 32));
    let hi = ((x >> 16) & 0x0000_00FF_0000_00FF).wrapping_mul(1 + (10_000 << 32));
    lo.wrapping_add(hi) >> 32
}

/// Parses one number token, rejecting text that is not a number and NaN/infinite values.
#[cold]
fn slow_number(text: &str) -> Result<f64, BvhErrorKind> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(BvhErrorKind::NonFinite {
            text: snippet(text),
        }),
        Err(_) => Err(BvhErrorKind::BadNumber {
            text: snippet(text),
        }),
    }
}

fn number(t: &Token<'_>, text: &str) -> Result<f64, BvhError> {
    if let Some((v, end)) = fast_number(t.text.as_bytes(), 0) {
        if end == t.text.len() {
            return Ok(v);
        }
    }
    slow_number(t.text).map_err(|kind| t.error(text, kind))
}

/// An open block of the hierarchy.
#[derive(Clone, Copy)]
enum Block {
    /// A ROOT or JOINT, by index into the joints.
    Joint(usize),
    /// An End Site of the joint with this index.
    EndSite(usize),
}

impl Block {
    fn joint(self) -> usize {
        match self {
            Block::Joint(j) | Block::EndSite(j) => j,
        }
    }
}

impl Bvh {
    /// Returns what in the parsed document is legal but likely wrong, one sentence each: joint
    /// names used by more than one joint (whoever looks joints up by name sees only the first).
    pub fn warnings(&self) -> Vec<String> {
        // By name, in the order names first appear: linear in the joints, however many share one.
        let mut by_name: HashMap<&str, Vec<usize>> = HashMap::new();
        let mut order = Vec::new();
        for (i, j) in self.joints.iter().enumerate() {
            let same = by_name.entry(j.name.as_str()).or_default();
            if same.is_empty() {
                order.push(j.name.as_str());
            }
            same.push(i);
        }
        order
            .into_iter()
            .filter_map(|name| {
                let same = &by_name[name];
                (same.len() > 1).then(|| {
                    let mut listed: Vec<String> =
                        same.iter().take(WARNED_INDICES).map(usize::to_string).collect();
                    if same.len() > WARNED_INDICES {
                        listed.push("…".into());
                    }
                    format!(
                        "joint name '{}' is used by {} joints (indices {}): a lookup by name finds only the first",
                        name,
                        same.len(),
                        listed.join(", ")
                    )
                })
            })
            .collect()
    }
}

/// Joint indices a warning about a shared name lists at most.
const WARNED_INDICES: usize = 8;

/// The shortest `Frame Time` accepted, in seconds (100 000 frames per second).
pub const MIN_FRAME_TIME: f64 = 1e-5;

/// The longest `Frame Time` accepted, in seconds (one frame every 10 s).
pub const MAX_FRAME_TIME: f64 = 10.0;

/// Returns the text of a file's bytes: UTF-8 (a byte-order mark allowed). UTF-16 (by its
/// byte-order mark, or by NUL bytes in every other place of its start) is named as such, other
/// bytes that are not UTF-8 with the line of the first bad byte.
pub fn text_of(bytes: &[u8]) -> Result<&str, BvhError> {
    let head = &bytes[..bytes.len().min(64)];
    let nul_at = |parity: usize| {
        head.len() >= 8
            && head
                .iter()
                .enumerate()
                .filter(|(i, _)| i % 2 == parity)
                .all(|(_, b)| *b == 0)
    };
    let utf16 = match bytes {
        [0xFF, 0xFE, ..] => Some("UTF-16LE"),
        [0xFE, 0xFF, ..] => Some("UTF-16BE"),
        _ if nul_at(1) => Some("UTF-16LE"),
        _ if nul_at(0) => Some("UTF-16BE"),
        _ => None,
    };
    if let Some(found) = utf16 {
        return Err(BvhError::new(
            1,
            BvhErrorKind::Encoding {
                found: format!("{found} text"),
            },
        ));
    }
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
        BvhError::new(
            line,
            BvhErrorKind::Encoding {
                found: format!("not valid UTF-8 (byte {at})"),
            },
        )
    })
}

/// Parses BVH text.
///
/// Accepts a byte-order mark, any whitespace (tabs, CRLF, lone CR, trailing spaces), keywords in
/// any case, names with spaces or colons (the rest of the ROOT/JOINT line, each run of whitespace
/// inside it read as one space), `{` on the line of its
/// ROOT/JOINT/End Site, several ROOTs, any count and order of channels on any joint, and numbers
/// as Rust's `f64` parser reads them (`-1.5`, `.5`, `5.`, `1e-3`, `+2E+2`). `Frames` and
/// `Frame Time` take an optional colon.
///
/// Rejects, with the line (and column, joint) where it is found: a missing HIERARCHY, misplaced
/// or unbalanced braces, unknown channels, CHANNELS counts that disagree with the names, text that
/// is not a number, NaN and infinite values, a `Frame Time` outside [`MIN_FRAME_TIME`] to
/// [`MAX_FRAME_TIME`] seconds, a `Frames` value that is not a count or other than the
/// number of frame rows, rows with the wrong number of values, and a hierarchy with no channels.
///
/// Memory stays proportional to the text, whatever a header claims: rows are counted as they are
/// read and the motion array is only reserved up front when the text can hold the claimed rows.
/// Because forward kinematics produces one position per joint per frame, a file whose joints ×
/// frames exceeds its byte length plus 2^20 (possible only with many channel-less joints) is
/// rejected as [`BvhErrorKind::TooLarge`].
pub fn parse(text: &str) -> Result<Bvh, BvhError> {
    parse_with_progress(text, &mut |_| {})
}

/// Bytes of frame rows read between two calls of [`parse_with_progress`]'s `progress`.
const PROGRESS_STEP: usize = 4 << 20;

/// Parses BVH text as [`parse`] does, calling `progress` with the fraction of the text read so
/// far (0 to 1) every 4 MiB of frame rows.
pub fn parse_with_progress(text: &str, progress: &mut dyn FnMut(f64)) -> Result<Bvh, BvhError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut cur = Cursor::new(text);
    match cur.next_token() {
        Some(t) if t.text.eq_ignore_ascii_case("HIERARCHY") => {}
        Some(t) => {
            return Err(t.error(
                text,
                BvhErrorKind::MissingHierarchy {
                    found: snippet(t.text),
                },
            ))
        }
        None => return Err(BvhError::new(1, BvhErrorKind::Empty)),
    }
    let (joints, motion_token) = hierarchy(&mut cur)?;
    let channel_count: usize = joints.iter().map(|j| j.channels.len()).sum();
    if channel_count == 0 {
        return Err(BvhError::new(motion_token.line, BvhErrorKind::NoChannels));
    }

    let frames_token = header_value(&mut cur, &["Frames"], "Frames:")?;
    let declared_frames = frames_token.text.parse::<usize>().map_err(|_| {
        let t = frames_token.text;
        // A number of another kind (-1, 2.5, 1e3) is a bad count, anything else not a number.
        let kind = if t.parse::<f64>().is_ok() {
            BvhErrorKind::BadFrameCount { text: snippet(t) }
        } else {
            BvhErrorKind::BadNumber { text: snippet(t) }
        };
        frames_token.error(text, kind)
    })?;
    let time_token = header_value(&mut cur, &["Frame", "Time"], "Frame Time:")?;
    let frame_time = number(&time_token, text)?;
    if !(MIN_FRAME_TIME..=MAX_FRAME_TIME).contains(&frame_time) {
        return Err(time_token.error(text, BvhErrorKind::BadFrameTime { value: frame_time }));
    }

    let (motion, rows) = motion_rows(&mut cur, &joints, channel_count, declared_frames, progress)?;
    if rows != declared_frames {
        return Err(frames_token.error(
            text,
            BvhErrorKind::FrameCount {
                declared: declared_frames,
                found: rows,
            },
        ));
    }
    let limit = text.len().saturating_add(JOINT_FRAMES_SLACK);
    if rows.saturating_mul(joints.len()) > limit {
        return Err(frames_token.error(
            text,
            BvhErrorKind::TooLarge {
                joints: joints.len(),
                frames: rows,
                limit,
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

/// Reads the hierarchy up to and including `MOTION`; returns the joints and the MOTION token.
fn hierarchy<'a>(cur: &mut Cursor<'a>) -> Result<(Vec<Joint>, Token<'a>), BvhError> {
    let text = cur.text;
    let mut joints: Vec<Joint> = Vec::new();
    let mut has_channels: Vec<bool> = Vec::new();
    let mut stack: Vec<Block> = Vec::new();
    // A declared joint or End Site still waiting for its `{`.
    let mut awaiting_brace: Option<Block> = None;
    const IN_JOINT: &str = "JOINT, End Site, OFFSET, CHANNELS or '}'";

    loop {
        let innermost = stack.last().copied();
        let joint_name = move |joints: &[Joint]| -> Option<String> {
            awaiting_brace
                .or(innermost)
                .and_then(|b| joints.get(b.joint()))
                .map(|j| j.name.clone())
        };
        let Some(t) = cur.next_token() else {
            let kind = if awaiting_brace.is_some() {
                BvhErrorKind::UnexpectedEnd {
                    expected: "'{'".into(),
                }
            } else if !stack.is_empty() {
                BvhErrorKind::Unclosed {
                    open: stack.len(),
                    found: "end of file".into(),
                }
            } else {
                BvhErrorKind::UnexpectedEnd {
                    expected: if joints.is_empty() {
                        "ROOT".into()
                    } else {
                        "MOTION".into()
                    },
                }
            };
            return Err(cur.end_error(kind).in_joint(joint_name(&joints).as_deref()));
        };
        if let Some(block) = awaiting_brace {
            if t.text != "{" {
                return Err(t
                    .unexpected(text, "'{'")
                    .in_joint(joint_name(&joints).as_deref()));
            }
            awaiting_brace = None;
            stack.push(block);
            continue;
        }
        let word = t.text;
        if word.eq_ignore_ascii_case("ROOT") || word.eq_ignore_ascii_case("JOINT") {
            let is_root = word.eq_ignore_ascii_case("ROOT");
            let parent = match (is_root, innermost) {
                (true, None) => None,
                (false, Some(Block::Joint(p))) => Some(p),
                (true, Some(_)) => {
                    return Err(t
                        .unexpected(text, IN_JOINT)
                        .in_joint(joint_name(&joints).as_deref()))
                }
                (false, None) => return Err(t.unexpected(text, "ROOT or MOTION")),
                (false, Some(Block::EndSite(_))) => {
                    return Err(t
                        .unexpected(text, "OFFSET or '}' inside End Site")
                        .in_joint(joint_name(&joints).as_deref()))
                }
            };
            let (name, brace) = name_and_brace(cur.rest_of_line());
            if name.is_empty() {
                return Err(t.error(text, BvhErrorKind::MissingName));
            }
            joints.push(Joint {
                name: normalize_name(name),
                parent,
                offset: [0.0; 3],
                channels: Vec::new(),
                first_channel: 0,
                end_site: None,
                line: t.line,
            });
            has_channels.push(false);
            let block = Block::Joint(joints.len() - 1);
            if brace {
                stack.push(block);
            } else {
                awaiting_brace = Some(block);
            }
        } else if word.eq_ignore_ascii_case("End") {
            let (site, brace) = name_and_brace(cur.rest_of_line());
            if !site.eq_ignore_ascii_case("Site") {
                return Err(t
                    .unexpected(text, "End Site")
                    .in_joint(joint_name(&joints).as_deref()));
            }
            let block = match innermost {
                Some(Block::Joint(j)) => Block::EndSite(j),
                Some(Block::EndSite(_)) => {
                    return Err(t
                        .unexpected(text, "OFFSET or '}' inside End Site")
                        .in_joint(joint_name(&joints).as_deref()))
                }
                None => return Err(t.unexpected(text, "ROOT or MOTION")),
            };
            if brace {
                stack.push(block);
            } else {
                awaiting_brace = Some(block);
            }
        } else if word.eq_ignore_ascii_case("OFFSET") {
            let Some(block) = innermost else {
                return Err(t.unexpected(text, "ROOT or MOTION"));
            };
            let mut v = [0.0; 3];
            for slot in &mut v {
                let Some(n) = cur.token_in_line() else {
                    return Err(BvhError::new(
                        t.line,
                        BvhErrorKind::LineEnds {
                            expected: "three numbers after OFFSET".into(),
                        },
                    )
                    .at_column(column_of(text, cur.line_start, cur.pos))
                    .in_joint(joint_name(&joints).as_deref()));
                };
                *slot = number(&n, text).map_err(|e| e.in_joint(joint_name(&joints).as_deref()))?;
            }
            match block {
                Block::Joint(j) => joints[j].offset = v,
                Block::EndSite(j) => joints[j].end_site = Some(v),
            }
        } else if word.eq_ignore_ascii_case("CHANNELS") {
            let Some(Block::Joint(j)) = innermost else {
                let expected = if innermost.is_some() {
                    "OFFSET or '}' inside End Site"
                } else {
                    "ROOT or MOTION"
                };
                return Err(t
                    .unexpected(text, expected)
                    .in_joint(joint_name(&joints).as_deref()));
            };
            if has_channels[j] {
                return Err(t
                    .unexpected(text, "one CHANNELS line per joint")
                    .in_joint(joint_name(&joints).as_deref()));
            }
            let channels =
                channels(cur, t).map_err(|e| e.in_joint(joint_name(&joints).as_deref()))?;
            has_channels[j] = true;
            joints[j].channels = channels;
        } else if word == "}" {
            if stack.pop().is_none() {
                return Err(t.error(text, BvhErrorKind::UnbalancedBrace));
            }
        } else if word.eq_ignore_ascii_case("MOTION") {
            if !stack.is_empty() {
                return Err(t
                    .error(
                        text,
                        BvhErrorKind::Unclosed {
                            open: stack.len(),
                            found: "MOTION".into(),
                        },
                    )
                    .in_joint(joint_name(&joints).as_deref()));
            }
            if joints.is_empty() {
                return Err(t.unexpected(text, "ROOT"));
            }
            break Ok((lay_out_channels(joints), t));
        } else {
            let expected = if stack.is_empty() {
                "ROOT or MOTION"
            } else if let Some(Block::EndSite(_)) = innermost {
                "OFFSET or '}' inside End Site"
            } else {
                IN_JOINT
            };
            return Err(t
                .unexpected(text, expected)
                .in_joint(joint_name(&joints).as_deref()));
        }
    }
}

/// Lays channels out in joint declaration order (the order of values in a frame row).
fn lay_out_channels(mut joints: Vec<Joint>) -> Vec<Joint> {
    let mut next = 0;
    for j in &mut joints {
        j.first_channel = next;
        next += j.channels.len();
    }
    joints
}

/// Splits a ROOT/JOINT/End line's rest into the name and whether it ends with the block's `{`.
fn name_and_brace(rest: Option<Token<'_>>) -> (&str, bool) {
    let rest = rest.map_or("", |t| t.text);
    match rest.strip_suffix('{') {
        Some(name) => (name.trim_end(), true),
        None => (rest, false),
    }
}

/// Returns a joint name with each run of whitespace inside it made one space.
fn normalize_name(name: &str) -> String {
    if name.contains(|c: char| c.is_whitespace() && c != ' ') || name.contains("  ") {
        name.split_whitespace().collect::<Vec<_>>().join(" ")
    } else {
        name.to_owned()
    }
}

/// Reads `count name...` after CHANNELS. The names must be on the CHANNELS line; what follows
/// them on that line (e.g. a `}`) is left for the hierarchy reader.
fn channels(cur: &mut Cursor<'_>, keyword: Token<'_>) -> Result<Vec<Channel>, BvhError> {
    let text = cur.text;
    let Some(count_token) = cur.token_in_line() else {
        return Err(BvhError::new(
            keyword.line,
            BvhErrorKind::LineEnds {
                expected: "a channel count after CHANNELS".into(),
            },
        ));
    };
    let declared: usize = count_token.text.parse().map_err(|_| {
        count_token.error(
            text,
            BvhErrorKind::BadNumber {
                text: snippet(count_token.text),
            },
        )
    })?;
    let mut channels = Vec::with_capacity(declared.min(6));
    let count_error =
        |listed| count_token.error(text, BvhErrorKind::ChannelCount { declared, listed });
    while channels.len() < declared {
        let Some(n) = cur.token_in_line() else {
            return Err(count_error(channels.len()));
        };
        let c = Channel::from_name(n.text).ok_or_else(|| {
            n.error(
                text,
                BvhErrorKind::BadChannel {
                    name: snippet(n.text),
                },
            )
        })?;
        channels.push(c);
    }
    // Further channel names on the line mean the count is too small.
    let after = (cur.pos, cur.line_start, cur.last_token_line);
    let mut listed = channels.len();
    while let Some(n) = cur.token_in_line() {
        if Channel::from_name(n.text).is_none() {
            break;
        }
        listed += 1;
    }
    if listed != channels.len() {
        return Err(count_error(listed));
    }
    (cur.pos, cur.line_start, cur.last_token_line) = after;
    Ok(channels)
}

/// Reads a header line `Frames: N` / `Frame Time: T` (colon optional, any case, any spacing)
/// and returns the value token.
fn header_value<'a>(
    cur: &mut Cursor<'a>,
    key: &[&str],
    label: &str,
) -> Result<Token<'a>, BvhError> {
    let text = cur.text;
    let Some(first) = cur.next_token() else {
        return Err(cur.end_error(BvhErrorKind::UnexpectedEnd {
            expected: label.to_owned(),
        }));
    };
    cur.pos = first.start;
    let line = cur.rest_of_line().unwrap_or(first);
    let s = line.text;
    let mismatch = || first.unexpected(text, label);
    let skip_space = |mut i: usize| {
        while let Some(c) = s.get(i..).and_then(|r| r.chars().next()) {
            if !c.is_whitespace() {
                break;
            }
            i += c.len_utf8();
        }
        i
    };
    let mut i = 0;
    for (k, word) in key.iter().enumerate() {
        if k > 0 {
            let j = skip_space(i);
            if j == i {
                return Err(mismatch());
            }
            i = j;
        }
        match s.as_bytes().get(i..i + word.len()) {
            Some(w) if w.eq_ignore_ascii_case(word.as_bytes()) => i += word.len(),
            _ => return Err(mismatch()),
        }
    }
    let j = skip_space(i);
    let spaced = j > i;
    i = j;
    if s.as_bytes().get(i) == Some(&b':') {
        i = skip_space(i + 1);
    } else if !spaced && i < s.len() {
        return Err(mismatch());
    }
    let value = &s[i..];
    let at = line.start + i;
    if value.is_empty() {
        return Err(BvhError::new(
            line.line,
            BvhErrorKind::LineEnds {
                expected: format!("a value after {label}"),
            },
        )
        .at_column(column_of(text, line.line_start, at)));
    }
    let end = token_end(text, at);
    let token = Token {
        text: &text[at..end],
        start: at,
        line: line.line,
        line_start: line.line_start,
    };
    if end < line.start + s.len() {
        let extra_start = line.start + skip_space(end - line.start);
        let extra = Token {
            text: &text[extra_start..token_end(text, extra_start)],
            start: extra_start,
            ..token
        };
        return Err(extra.unexpected(text, &format!("one value after {label}")));
    }
    Ok(token)
}

/// Reads the frame rows after the `Frame Time` line into one frame-major array; returns it and
/// the number of rows. Blank lines are skipped. Hot loop: no per-row allocation, numbers parsed
/// in place, columns and joints only worked out for an error; `progress` hears the fraction of
/// the text read every [`PROGRESS_STEP`] bytes (one comparison a row otherwise).
fn motion_rows(
    cur: &mut Cursor<'_>,
    joints: &[Joint],
    channel_count: usize,
    declared_frames: usize,
    progress: &mut dyn FnMut(f64),
) -> Result<(Vec<f64>, usize), BvhError> {
    let text = cur.text;
    let bytes = cur.bytes;
    let mut pos = cur.pos;
    let mut line = cur.line;
    // Each value takes at least two bytes (a digit and a separator): trust the header only when
    // the rest of the text could hold what it claims.
    let room = (bytes.len() - pos.min(bytes.len())) / 2 + 1;
    let claimed = declared_frames.saturating_mul(channel_count);
    let mut motion: Vec<f64> = Vec::with_capacity(if claimed <= room { claimed } else { 0 });
    let mut rows = 0usize;
    let mut report_at = pos.saturating_add(PROGRESS_STEP);
    loop {
        // `pos` is at the end of the previous line.
        match bytes.get(pos) {
            None => break,
            Some(b'\r') => {
                pos += 1;
                if bytes.get(pos) == Some(&b'\n') {
                    pos += 1;
                }
            }
            Some(_) => pos += 1,
        }
        line += 1;
        let line_start = pos;
        let mut count = 0usize;
        loop {
            while let Some(&b) = bytes.get(pos) {
                if is_inline_space(b) {
                    pos += 1;
                } else if b >= 0x80 {
                    match unicode_space_len(text, pos) {
                        0 => break,
                        n => pos += n,
                    }
                } else {
                    break;
                }
            }
            match bytes.get(pos) {
                None | Some(b'\n' | b'\r') => break,
                _ => {}
            }
            if count < channel_count {
                if let Some((v, end)) = fast_number(bytes, pos) {
                    motion.push(v);
                    pos = end;
                } else {
                    let end = token_end(text, pos);
                    let v = slow_number(&text[pos..end]).map_err(|kind| {
                        BvhError::new(line, kind)
                            .at_column(column_of(text, line_start, pos))
                            .in_joint(channel_owner(joints, count))
                    })?;
                    motion.push(v);
                    pos = end;
                }
            } else {
                pos = token_end(text, pos);
            }
            count += 1;
        }
        if count == 0 {
            continue;
        }
        if count != channel_count {
            return Err(BvhError::new(
                line,
                BvhErrorKind::RowLength {
                    frame: rows,
                    found: count,
                    expected: channel_count,
                },
            ));
        }
        rows += 1;
        if pos >= report_at {
            progress(pos as f64 / bytes.len() as f64);
            report_at = pos.saturating_add(PROGRESS_STEP);
        }
    }
    cur.pos = pos;
    Ok((motion, rows))
}

/// Returns the name of the joint whose channels hold value `c` of a frame row.
fn channel_owner(joints: &[Joint], c: usize) -> Option<&str> {
    joints
        .iter()
        .find(|j| c >= j.first_channel && c < j.first_channel + j.channels.len())
        .map(|j| j.name.as_str())
}

#[cfg(test)]
mod tests {
    use super::fast_number;

    /// A tiny deterministic generator (SplitMix64).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn below(&mut self, n: usize) -> usize {
            (self.next() % n as u64) as usize
        }
    }

    /// Checks the fast path against `str::parse` on random number-like strings: whenever the
    /// fast path answers, std must accept the same text and give the very same bits.
    #[test]
    fn fast_path_agrees_bitwise_with_std() {
        let mut rng = Rng(7);
        let alphabet = b"0123456789012345678901234567890123456789.eE+-";
        let mut answered = 0;
        for _ in 0..200_000 {
            let len = 1 + rng.below(24);
            let s: String = (0..len)
                .map(|_| alphabet[rng.below(alphabet.len())] as char)
                .collect();
            // Alone (digits read byte by byte near the end) and followed by more text (eight
            // bytes at a time).
            let padded = format!("{s} 12345678\n");
            let alone = fast_number(s.as_bytes(), 0);
            let inside = fast_number(padded.as_bytes(), 0);
            assert_eq!(alone, inside, "{s}");
            if let Some((v, end)) = alone {
                assert_eq!(end, s.len(), "{s}");
                let std: f64 = s.parse().unwrap_or_else(|_| panic!("std rejects {s}"));
                assert_eq!(v.to_bits(), std.to_bits(), "{s}");
                answered += 1;
            }
        }
        assert!(
            answered > 10_000,
            "fast path answered only {answered} times"
        );
    }

    /// Checks that typical motion values (up to 15 digits, plain or with an exponent) all take
    /// the fast path, with std's bits.
    #[test]
    fn fast_path_takes_typical_values() {
        let mut rng = Rng(11);
        for _ in 0..100_000 {
            let int = rng.next() % 100_000;
            let frac_digits = rng.below(10);
            let frac = rng.next() % 10u64.pow(frac_digits as u32);
            let sign = ["", "-", "+"][rng.below(3)];
            let exp = ["", "e-06", "E+2", "e7", "e-12"][rng.below(5)];
            let s = if frac_digits == 0 {
                format!("{sign}{int}{exp}")
            } else {
                format!("{sign}{int}.{frac:0w$}{exp}", w = frac_digits)
            };
            let (v, end) = fast_number(s.as_bytes(), 0).unwrap_or_else(|| panic!("slow: {s}"));
            assert_eq!(end, s.len());
            assert_eq!(
                v.to_bits(),
                s.parse::<f64>().map(f64::to_bits).unwrap_or(0),
                "{s}"
            );
        }
    }

    #[test]
    fn fast_path_declines_what_it_cannot_round_in_one_step() {
        for s in [
            "12345678901234567890",
            "9007199254740993",
            "1e23",
            "1e-23",
            "inf",
            "nan",
            ".",
            "-",
            "1e",
            "1e+",
            "1.5x",
            "0x10",
        ] {
            assert!(fast_number(s.as_bytes(), 0).is_none(), "{s}");
        }
    }
}

#[cfg(test)]
mod progress_tests {
    use super::{parse, parse_with_progress, PROGRESS_STEP};

    /// A one-joint clip of `rows` frames, `1.5 2.5 3.5` each (12 bytes a row).
    fn clip(rows: usize) -> String {
        let head = format!(
            "HIERARCHY\nROOT Hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n  End Site\n  {{\n    OFFSET 0 1 0\n  }}\n}}\nMOTION\nFrames: {rows}\nFrame Time: 0.01\n"
        );
        head + &"1.5 2.5 3.5\n".repeat(rows)
    }

    #[test]
    fn progress_rises_every_step_and_the_clip_is_the_same() {
        let text = clip(3 * PROGRESS_STEP / 12 + 1000);
        let mut heard = Vec::new();
        let with = parse_with_progress(&text, &mut |f| heard.push(f)).unwrap();
        assert_eq!(with, parse(&text).unwrap());
        assert_eq!(heard.len(), text.len() / PROGRESS_STEP, "{heard:?}");
        assert!(heard.windows(2).all(|w| w[0] < w[1]), "{heard:?}");
        assert!(heard.iter().all(|&f| f > 0.0 && f <= 1.0), "{heard:?}");
    }

    #[test]
    fn a_small_clip_reports_nothing_and_a_broken_one_still_fails() {
        let mut heard = 0;
        assert!(parse_with_progress(&clip(100), &mut |_| heard += 1).is_ok());
        assert_eq!(heard, 0);
        let broken = clip(PROGRESS_STEP / 6).replacen("Frames: ", "Frames: 1", 1);
        assert!(parse_with_progress(&broken, &mut |_| heard += 1).is_err());
        assert!(heard > 0, "reported on while its rows were read");
    }
}
