//! BVH text to [`Bvh`]: a hand-written lexer over bytes, so errors can name the
//! line and column and the MOTION block parses at memory speed.
//!
//! Besides the grammar, the parser refuses input that would parse but break
//! what comes after it, each with the line and column at fault:
//! - joints nested deeper than [`MAX_JOINT_DEPTH`] (the hierarchy is parsed,
//!   and written back, by recursion: a crafted file nesting thousands of
//!   joints would overflow the stack);
//! - a `Frame Time` outside [`MIN_FRAME_TIME_S`]..=[`MAX_FRAME_TIME_S`]
//!   (zero, negative, or absurd rates that later code divides by);
//! - an `OFFSET` or MOTION value whose magnitude exceeds [`MAX_ABS_VALUE`]
//!   (finite but absurd numbers lose all precision in the camera and
//!   renderer, and then fail far from their cause).

use super::{Bvh, Channel, Joint, Motion, Skeleton};
use crate::error::{Error, Result};
use glam::DVec3;
use std::collections::HashSet;
use std::path::Path;

/// Largest channel count a joint may declare (3 positions + 3 rotations).
const MAX_CHANNELS_PER_JOINT: usize = 6;

/// Deepest joint nesting accepted (the root is depth 1). Real rigs nest about
/// 10 deep (CMU's deepest chain, root to finger tip, has 9 joints); 256 leaves
/// room for any hand or tail rig while each level costs the parser and the
/// writer well under a kilobyte of stack, so the limit fits a 2 MB thread.
pub const MAX_JOINT_DEPTH: usize = 256;

/// Shortest accepted `Frame Time` (seconds): a million frames a second.
pub const MIN_FRAME_TIME_S: f64 = 1e-6;

/// Longest accepted `Frame Time` (seconds): one frame a day.
pub const MAX_FRAME_TIME_S: f64 = 86_400.0;

/// Largest magnitude accepted for an `OFFSET` or MOTION value, in file units
/// (cm or inches for positions, degrees for rotations): 100 km in cm, or
/// about 28 000 turns. Beyond it positions lose the precision the camera
/// and renderer need.
pub const MAX_ABS_VALUE: f64 = 1e7;

/// Reads and parses a BVH file.
pub fn read(path: impl AsRef<Path>) -> Result<Bvh> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse(&bytes, &path.display().to_string())
}

/// Parses BVH text. `source_name` (a path or `<input>`) appears in errors.
///
/// Besides syntax errors, refuses (naming line and column) joints nested
/// deeper than [`MAX_JOINT_DEPTH`], a `Frame Time` outside
/// [`MIN_FRAME_TIME_S`]..=[`MAX_FRAME_TIME_S`], and `OFFSET` or MOTION
/// values beyond +-[`MAX_ABS_VALUE`].
pub fn parse(bytes: &[u8], source_name: &str) -> Result<Bvh> {
    let mut p = Parser {
        lex: Lexer::new(bytes),
        source_name,
        names: HashSet::new(),
    };
    p.bvh()
}

struct Lexer<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
    line_start: usize,
}

#[derive(Clone, Copy)]
struct Token<'a> {
    text: &'a [u8],
    line: usize,
    column: usize,
}

impl<'a> Lexer<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        // A UTF-8 byte-order mark is harmless; skip it.
        let pos = if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
            3
        } else {
            0
        };
        Lexer {
            bytes,
            pos,
            line: 1,
            line_start: pos,
        }
    }

    fn skip_whitespace(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            match b {
                b'\n' => {
                    self.pos += 1;
                    self.line += 1;
                    self.line_start = self.pos;
                }
                b' ' | b'\t' | b'\r' | 0x0b | 0x0c => self.pos += 1,
                _ => break,
            }
        }
    }

    fn next(&mut self) -> Option<Token<'a>> {
        self.skip_whitespace();
        let start = self.pos;
        if start >= self.bytes.len() {
            return None;
        }
        while let Some(&b) = self.bytes.get(self.pos) {
            if b.is_ascii_whitespace() || b == 0x0b {
                break;
            }
            self.pos += 1;
        }
        Some(Token {
            text: &self.bytes[start..self.pos],
            line: self.line,
            column: start - self.line_start + 1,
        })
    }

    /// The rest of the current line, trimmed (joint names may hold spaces).
    fn rest_of_line(&mut self) -> Token<'a> {
        while matches!(self.bytes.get(self.pos), Some(b' ' | b'\t')) {
            self.pos += 1;
        }
        let start = self.pos;
        while let Some(&b) = self.bytes.get(self.pos) {
            if b == b'\n' || b == b'\r' {
                break;
            }
            self.pos += 1;
        }
        let mut end = self.pos;
        while end > start && self.bytes[end - 1].is_ascii_whitespace() {
            end -= 1;
        }
        Token {
            text: &self.bytes[start..end],
            line: self.line,
            column: start - self.line_start + 1,
        }
    }

    /// Position for errors at the end of the input.
    fn end_position(&self) -> (usize, usize) {
        (self.line, self.pos - self.line_start + 1)
    }
}

struct Parser<'a, 'n> {
    lex: Lexer<'a>,
    source_name: &'n str,
    /// Joint names seen so far: a scan of the joint list per joint would make
    /// a file of many joints quadratic.
    names: HashSet<String>,
}

fn show(text: &[u8]) -> String {
    let s = String::from_utf8_lossy(text);
    if s.chars().count() > 40 {
        let cut: String = s.chars().take(40).collect();
        format!("'{cut}...'")
    } else {
        format!("'{s}'")
    }
}

impl<'a> Parser<'a, '_> {
    fn error_at(&self, line: usize, column: usize, message: impl Into<String>) -> Error {
        Error::BvhParse {
            source_name: self.source_name.to_string(),
            line,
            column,
            message: message.into(),
        }
    }

    fn error_token(&self, t: Token<'_>, message: impl Into<String>) -> Error {
        self.error_at(t.line, t.column, message)
    }

    fn next_or_eof(&mut self, expected: &str) -> Result<Token<'a>> {
        match self.lex.next() {
            Some(t) => Ok(t),
            None => {
                let (line, column) = self.lex.end_position();
                Err(self.error_at(
                    line,
                    column,
                    format!("unexpected end of file, expected {expected}"),
                ))
            }
        }
    }

    fn expect_word(&mut self, word: &str) -> Result<Token<'a>> {
        let t = self.next_or_eof(&format!("'{word}'"))?;
        if t.text.eq_ignore_ascii_case(word.as_bytes()) {
            Ok(t)
        } else {
            Err(self.error_token(t, format!("expected '{word}', found {}", show(t.text))))
        }
    }

    fn number(&mut self, what: &str) -> Result<f64> {
        let t = self.next_or_eof(what)?;
        let v = parse_f64(t.text).ok_or_else(|| {
            self.error_token(t, format!("expected {what}, found {}", show(t.text)))
        })?;
        if v.abs() > MAX_ABS_VALUE {
            return Err(self.error_token(
                t,
                format!("{what} {} is beyond +-{MAX_ABS_VALUE:e}", show(t.text)),
            ));
        }
        Ok(v)
    }

    fn vec3(&mut self) -> Result<DVec3> {
        Ok(DVec3::new(
            self.number("an OFFSET x value")?,
            self.number("an OFFSET y value")?,
            self.number("an OFFSET z value")?,
        ))
    }

    fn bvh(&mut self) -> Result<Bvh> {
        if self.lex.bytes.iter().take(4096).any(|&b| b == 0) {
            return Err(self.error_at(1, 1, "binary data, not BVH text"));
        }
        self.expect_word("HIERARCHY")?;
        let t = self.next_or_eof("'ROOT'")?;
        if !t.text.eq_ignore_ascii_case(b"ROOT") {
            return Err(self.error_token(t, format!("expected 'ROOT', found {}", show(t.text))));
        }
        let mut joints = Vec::new();
        let mut channel_count = 0;
        self.joint(None, 1, &mut joints, &mut channel_count)?;
        let t = self.next_or_eof("'MOTION'")?;
        if !t.text.eq_ignore_ascii_case(b"MOTION") {
            let hint = if t.text.eq_ignore_ascii_case(b"ROOT") {
                " (files with several ROOTs are not supported)"
            } else if t.text == b"}" {
                " (one '}' too many)"
            } else {
                ""
            };
            return Err(self.error_token(
                t,
                format!("expected 'MOTION', found {}{hint}", show(t.text)),
            ));
        }
        let skeleton = Skeleton { joints };
        let motion = self.motion(&skeleton, channel_count)?;
        Ok(Bvh { skeleton, motion })
    }

    fn joint(
        &mut self,
        parent: Option<usize>,
        depth: usize,
        joints: &mut Vec<Joint>,
        channel_count: &mut usize,
    ) -> Result<()> {
        let name_token = self.lex.rest_of_line();
        let mut name = name_token.text;
        let mut brace_on_name_line = false;
        if let Some(stripped) = name.strip_suffix(b"{") {
            name = stripped.trim_ascii_end();
            brace_on_name_line = true;
        }
        if name.is_empty() {
            return Err(self.error_token(name_token, "expected a joint name"));
        }
        if let Some(fault) = super::joint_name_fault(name) {
            return Err(self.error_token(name_token, format!("joint name {}: {fault}", show(name))));
        }
        let name = std::str::from_utf8(name)
            .map_err(|_| self.error_token(name_token, "joint name is not valid UTF-8"))?
            .to_string();
        if !self.names.insert(name.clone()) {
            return Err(self.error_token(name_token, format!("duplicate joint name '{name}'")));
        }
        if !brace_on_name_line {
            self.expect_word("{")?;
        }
        self.expect_word("OFFSET")?;
        let offset = self.vec3()?;
        let index = joints.len();
        joints.push(Joint {
            name,
            parent,
            offset,
            channels: Vec::new(),
            first_channel: *channel_count,
            end_site: None,
        });
        let mut seen_channels = false;
        loop {
            let t = self.next_or_eof("'CHANNELS', 'JOINT', 'End Site' or '}'")?;
            if t.text.eq_ignore_ascii_case(b"CHANNELS") {
                if seen_channels {
                    return Err(self.error_token(t, "a second CHANNELS line for this joint"));
                }
                seen_channels = true;
                let channels = self.channels()?;
                *channel_count += channels.len();
                joints[index].channels = channels;
            } else if t.text.eq_ignore_ascii_case(b"JOINT") {
                if depth >= MAX_JOINT_DEPTH {
                    return Err(
                        self.error_token(t, format!("joints nested deeper than {MAX_JOINT_DEPTH}"))
                    );
                }
                self.joint(Some(index), depth + 1, joints, channel_count)?;
            } else if t.text.eq_ignore_ascii_case(b"End") {
                self.expect_word("Site")?;
                if joints[index].end_site.is_some() {
                    return Err(self.error_token(t, "a second End Site for this joint"));
                }
                self.expect_word("{")?;
                self.expect_word("OFFSET")?;
                let end = self.vec3()?;
                self.expect_word("}")?;
                joints[index].end_site = Some(end);
            } else if t.text == b"}" {
                return Ok(());
            } else {
                return Err(self.error_token(
                    t,
                    format!(
                        "expected 'CHANNELS', 'JOINT', 'End Site' or '}}', found {}",
                        show(t.text)
                    ),
                ));
            }
        }
    }

    fn channels(&mut self) -> Result<Vec<Channel>> {
        let t = self.next_or_eof("a channel count")?;
        let count = parse_count(t.text).ok_or_else(|| {
            self.error_token(
                t,
                format!("expected a channel count, found {}", show(t.text)),
            )
        })?;
        if count > MAX_CHANNELS_PER_JOINT {
            return Err(self.error_token(
                t,
                format!("channel count {count} is more than {MAX_CHANNELS_PER_JOINT}"),
            ));
        }
        let mut channels = Vec::with_capacity(count);
        for i in 0..count {
            let c = self.next_or_eof("a channel name")?;
            let ch = std::str::from_utf8(c.text)
                .ok()
                .and_then(Channel::from_name)
                .ok_or_else(|| {
                    self.error_token(
                        c,
                        format!(
                            "expected channel name {} of {count} (Xposition ... Zrotation), found {}",
                            i + 1,
                            show(c.text)
                        ),
                    )
                })?;
            if channels.contains(&ch) {
                return Err(self.error_token(c, format!("channel {} listed twice", ch.name())));
            }
            channels.push(ch);
        }
        Ok(channels)
    }

    fn motion(&mut self, skeleton: &Skeleton, num_channels: usize) -> Result<Motion> {
        let t = self.next_or_eof("'Frames:'")?;
        let count_token = if t.text.eq_ignore_ascii_case(b"Frames:") {
            self.next_or_eof("a frame count")?
        } else if t.text.eq_ignore_ascii_case(b"Frames") {
            self.expect_word(":")?;
            self.next_or_eof("a frame count")?
        } else {
            return Err(self.error_token(t, format!("expected 'Frames:', found {}", show(t.text))));
        };
        if count_token.text.first() == Some(&b'-') {
            return Err(self.error_token(
                count_token,
                format!(
                    "frame count must not be negative, found {}",
                    show(count_token.text)
                ),
            ));
        }
        let frames = parse_count(count_token.text).ok_or_else(|| {
            self.error_token(
                count_token,
                format!("expected a frame count, found {}", show(count_token.text)),
            )
        })?;
        self.expect_word("Frame")?;
        let t = self.next_or_eof("'Time:'")?;
        if !t.text.eq_ignore_ascii_case(b"Time:") {
            if t.text.eq_ignore_ascii_case(b"Time") {
                self.expect_word(":")?;
            } else {
                return Err(
                    self.error_token(t, format!("expected 'Time:', found {}", show(t.text)))
                );
            }
        }
        let ft = self.next_or_eof("a frame time")?;
        let frame_time = parse_f64(ft.text).ok_or_else(|| {
            self.error_token(
                ft,
                format!("expected a frame time in seconds, found {}", show(ft.text)),
            )
        })?;
        if !(MIN_FRAME_TIME_S..=MAX_FRAME_TIME_S).contains(&frame_time) {
            return Err(self.error_token(
                ft,
                format!(
                    "frame time {} s is outside {MIN_FRAME_TIME_S:e}..={MAX_FRAME_TIME_S} s",
                    show(ft.text)
                ),
            ));
        }

        let total = frames.checked_mul(num_channels).ok_or_else(|| {
            self.error_token(count_token, format!("frame count {frames} is too large"))
        })?;
        // Each value needs at least two bytes ("0 "): never reserve more than
        // the input could hold, so a bogus count cannot exhaust memory.
        let remaining = self.lex.bytes.len() - self.lex.pos;
        let mut values = Vec::with_capacity(total.min(remaining / 2 + 1));
        let scale: Vec<f64> = skeleton
            .joints
            .iter()
            .flat_map(|j| j.channels.iter())
            .map(|c| {
                if c.is_rotation() {
                    std::f64::consts::PI / 180.0
                } else {
                    1.0
                }
            })
            .collect();
        for f in 0..frames {
            for (c, s) in scale.iter().enumerate() {
                let Some(t) = self.lex.next() else {
                    let (line, column) = self.lex.end_position();
                    return Err(self.error_at(
                        line,
                        column,
                        format!(
                            "unexpected end of file in frame {f} (0-based) at channel {c}: \
                             Frames: {frames} x {num_channels} channels needs {total} values, found {}",
                            f * num_channels + c
                        ),
                    ));
                };
                let v = parse_f64(t.text).ok_or_else(|| {
                    self.error_token(
                        t,
                        format!(
                            "expected a number (frame {f}, channel {c}), found {}",
                            show(t.text)
                        ),
                    )
                })?;
                if v.abs() > MAX_ABS_VALUE {
                    return Err(self.error_token(
                        t,
                        format!(
                            "value {} (frame {f}, channel {c}) is beyond +-{MAX_ABS_VALUE:e}",
                            show(t.text)
                        ),
                    ));
                }
                values.push(v * s);
            }
        }
        if let Some(t) = self.lex.next() {
            return Err(self.error_token(
                t,
                format!(
                    "found {} after the last of {frames} frames x {num_channels} channels \
                     (wrong Frames count or CHANNELS count?)",
                    show(t.text)
                ),
            ));
        }
        Ok(Motion {
            frame_time,
            num_channels,
            values,
        })
    }
}

/// Parses a finite decimal number (sign, digits, point, exponent).
fn parse_f64(text: &[u8]) -> Option<f64> {
    // Reject words like "inf" and "nan" that Rust's parser accepts.
    let first = *text.first()?;
    if !(first.is_ascii_digit() || first == b'-' || first == b'+' || first == b'.') {
        return None;
    }
    let s = std::str::from_utf8(text).ok()?;
    let v: f64 = s.parse().ok()?;
    v.is_finite().then_some(v)
}

fn parse_count(text: &[u8]) -> Option<usize> {
    if text.is_empty() || !text.iter().all(u8::is_ascii_digit) {
        return None;
    }
    std::str::from_utf8(text).ok()?.parse().ok()
}
