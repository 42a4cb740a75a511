//! Frame sources: video files decoded by the `ffmpeg` program, and image
//! sequences (a folder, or a glob such as `frames/*.png`).
//!
//! Both stream one frame at a time into a caller's [`RgbFrame`], so memory
//! does not grow with the clip. Video is decoded by `ffmpeg` (it must be on
//! the `PATH`; Debian/Ubuntu package `ffmpeg`) and piped as raw RGB, after
//! `ffprobe` has reported the size; a video whose frame size changes midway is
//! scaled by ffmpeg to its first size, so every frame has one size. Image
//! sequences are read in file-name order, and a file of a different size is
//! an error naming it.

use crate::error::{Error, Result};
use crate::imgproc::{RgbFrame, check_size};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, Stdio};

/// Which frames to read: indices `start`, `start + step`, ... below `end`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange {
    /// First frame (0-based). Default 0.
    pub start: usize,
    /// One past the last frame, or None for the whole clip. Default None.
    pub end: Option<usize>,
    /// Keep every `step`-th frame (at least 1). Default 1.
    pub step: usize,
}

impl Default for FrameRange {
    fn default() -> Self {
        FrameRange {
            start: 0,
            end: None,
            step: 1,
        }
    }
}

impl FrameRange {
    /// Checks the range: step >= 1 and start < end.
    pub fn validate(&self) -> Result<()> {
        if self.step == 0 {
            return Err(Error::invalid("frame step must be at least 1"));
        }
        if let Some(e) = self.end
            && e <= self.start
        {
            return Err(Error::invalid(format!(
                "frame range is empty: start {} >= end {e}",
                self.start
            )));
        }
        Ok(())
    }

    fn keeps(&self, i: usize) -> bool {
        i >= self.start && (i - self.start).is_multiple_of(self.step)
    }

    fn past_end(&self, i: usize) -> bool {
        self.end.is_some_and(|e| i >= e)
    }

    /// How many frames the range keeps out of `total`.
    pub fn count_of(&self, total: usize) -> usize {
        let end = self.end.map_or(total, |e| e.min(total));
        if end <= self.start {
            0
        } else {
            (end - self.start).div_ceil(self.step)
        }
    }
}

/// A stream of frames.
pub trait FrameSource {
    /// Frame size (width, height) in pixels.
    fn size(&self) -> (usize, usize);
    /// Number of frames the source will yield, when known in advance.
    fn len_hint(&self) -> Option<usize>;
    /// Frames per second of the source (before any step), when it records
    /// one: a video does, an image sequence does not.
    fn fps(&self) -> Option<f64> {
        None
    }
    /// Reads the next kept frame into `frame`; returns its index in the clip,
    /// or None at the end.
    fn next_frame(&mut self, frame: &mut RgbFrame) -> Result<Option<usize>>;
}

/// What `ffprobe` says about a video's first video stream.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoInfo {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Codec name as ffmpeg calls it.
    pub codec: String,
    /// Frame count from the container, when it records one.
    pub frames: Option<usize>,
    /// Frames per second (the stream's average rate, else its base rate),
    /// when the container records one.
    pub fps: Option<f64>,
}

/// A rate as ffprobe writes it (`30000/1001`, `25/1`, `0/0` when unknown).
fn parse_rate(text: &str) -> Option<f64> {
    let (n, d) = text.trim().split_once('/').unwrap_or((text.trim(), "1"));
    let (n, d): (f64, f64) = (n.parse().ok()?, d.parse().ok()?);
    let r = n / d;
    (r.is_finite() && r > 0.0 && r <= 1000.0).then_some(r)
}

fn run_tool(cmd: &mut Command, path: &Path, what: &str) -> Result<std::process::Output> {
    cmd.output().map_err(|e| {
        let hint = if e.kind() == std::io::ErrorKind::NotFound {
            " (is ffmpeg installed? Debian/Ubuntu: apt-get install ffmpeg)"
        } else {
            ""
        };
        Error::invalid(format!("{}: cannot run {what}: {e}{hint}", path.display()))
    })
}

/// Probes a video file with `ffprobe`.
pub fn probe(path: &Path) -> Result<VideoInfo> {
    std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let out = run_tool(
        Command::new("ffprobe")
            .args(["-v", "error", "-select_streams", "v:0"])
            .args([
                "-show_entries",
                "stream=width,height,codec_name,nb_frames,avg_frame_rate,r_frame_rate",
            ])
            .args(["-of", "default=noprint_wrappers=1"])
            .arg(path),
        path,
        "ffprobe",
    )?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        return Err(Error::format(
            path,
            format!("not a readable video: {}", stderr.trim()),
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let field = |k: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(k).and_then(|r| r.strip_prefix('=')))
            .map(str::trim)
    };
    let num = |k: &str| field(k).and_then(|v| v.parse::<usize>().ok());
    let (Some(width), Some(height)) = (num("width"), num("height")) else {
        return Err(Error::format(path, "no video stream found"));
    };
    check_size(width, height).map_err(|e| Error::format(path, e.to_string()))?;
    Ok(VideoInfo {
        width,
        height,
        codec: field("codec_name").unwrap_or("unknown").to_string(),
        frames: num("nb_frames"),
        fps: field("avg_frame_rate")
            .and_then(parse_rate)
            .or_else(|| field("r_frame_rate").and_then(parse_rate)),
    })
}

/// Frames of a video file, decoded by a child `ffmpeg` process.
pub struct VideoReader {
    path: PathBuf,
    info: VideoInfo,
    range: FrameRange,
    child: Option<Child>,
    stdout: Option<ChildStdout>,
    stderr: Option<std::thread::JoinHandle<String>>,
    index: usize,
}

impl VideoReader {
    /// Opens `path` and starts decoding.
    pub fn open(path: &Path, range: FrameRange) -> Result<Self> {
        range.validate()?;
        let info = probe(path)?;
        let mut child = Command::new("ffmpeg")
            .args(["-nostdin", "-v", "error", "-i"])
            .arg(path)
            .args(["-map", "0:v:0", "-vf"])
            .arg(format!("scale={}:{}", info.width, info.height))
            .args(["-f", "rawvideo", "-pix_fmt", "rgb24", "-"])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| Error::invalid(format!("{}: cannot run ffmpeg: {e}", path.display())))?;
        let stdout = child.stdout.take();
        let stderr = child.stderr.take().map(|mut s| {
            std::thread::spawn(move || {
                let mut msg = String::new();
                let _ = s.read_to_string(&mut msg);
                msg
            })
        });
        Ok(VideoReader {
            path: path.to_path_buf(),
            info,
            range,
            child: Some(child),
            stdout,
            stderr,
            index: 0,
        })
    }

    /// What ffprobe reported.
    pub fn info(&self) -> &VideoInfo {
        &self.info
    }

    /// Reads one decoded frame; Ok(false) at a clean end of stream.
    fn read_raw(&mut self, buf: &mut [u8]) -> Result<bool> {
        let Some(out) = self.stdout.as_mut() else {
            return Ok(false);
        };
        let mut filled = 0;
        while filled < buf.len() {
            match out.read(&mut buf[filled..]) {
                Ok(0) => break,
                Ok(n) => filled += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(Error::io(&self.path, e)),
            }
        }
        if filled == buf.len() {
            return Ok(true);
        }
        // End of stream: a decoding error shows as a failed exit.
        self.stdout = None;
        let status = self.child.take().map(|mut c| c.wait());
        let msg = self
            .stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        let failed = !matches!(status, Some(Ok(s)) if s.success());
        if failed || (self.index == 0 && filled == 0) {
            let why = if msg.trim().is_empty() {
                "no frame could be decoded".to_string()
            } else {
                msg.trim().to_string()
            };
            return Err(Error::format(
                &self.path,
                format!(
                    "ffmpeg failed at frame {} (codec {}): {why}",
                    self.index, self.info.codec
                ),
            ));
        }
        if filled != 0 {
            return Err(Error::format(
                &self.path,
                format!("frame {} is truncated", self.index),
            ));
        }
        Ok(false)
    }
}

impl FrameSource for VideoReader {
    fn size(&self) -> (usize, usize) {
        (self.info.width, self.info.height)
    }

    fn len_hint(&self) -> Option<usize> {
        self.info.frames.map(|n| self.range.count_of(n))
    }

    fn fps(&self) -> Option<f64> {
        self.info.fps
    }

    fn next_frame(&mut self, frame: &mut RgbFrame) -> Result<Option<usize>> {
        let (w, h) = self.size();
        frame.width = w;
        frame.height = h;
        frame.data.resize(w * h * 3, 0);
        loop {
            if self.range.past_end(self.index) {
                self.stop();
                return Ok(None);
            }
            if !self.read_raw(&mut frame.data)? {
                return Ok(None);
            }
            let i = self.index;
            self.index += 1;
            if self.range.keeps(i) {
                return Ok(Some(i));
            }
        }
    }
}

impl VideoReader {
    fn stop(&mut self) {
        self.stdout = None;
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Drop for VideoReader {
    fn drop(&mut self) {
        self.stop();
    }
}

/// Image files read in name order.
#[derive(Debug, Clone)]
pub struct ImageSequence {
    files: Vec<PathBuf>,
    range: FrameRange,
    size: (usize, usize),
    pos: usize,
}

const IMAGE_EXTENSIONS: [&str; 6] = ["png", "jpg", "jpeg", "bmp", "ppm", "pnm"];

fn wildcard_match(pattern: &[u8], name: &[u8]) -> bool {
    match (pattern.first(), name.first()) {
        (None, None) => true,
        (Some(b'*'), _) => {
            wildcard_match(&pattern[1..], name)
                || (!name.is_empty() && wildcard_match(pattern, &name[1..]))
        }
        (Some(b'?'), Some(_)) => wildcard_match(&pattern[1..], &name[1..]),
        (Some(p), Some(n)) if p == n => wildcard_match(&pattern[1..], &name[1..]),
        _ => false,
    }
}

/// The image files named by a folder (every image file in it) or a glob whose
/// last component holds `*` or `?`, sorted by name.
pub fn list_images(spec: &Path) -> Result<Vec<PathBuf>> {
    let (dir, pattern) = if spec.is_dir() {
        (spec.to_path_buf(), None)
    } else {
        let name = spec
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if !name.contains(['*', '?']) {
            return Err(Error::invalid(format!(
                "{}: not a folder or a glob of images",
                spec.display()
            )));
        }
        let dir = match spec.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        (dir, Some(name))
    };
    let entries = std::fs::read_dir(&dir).map_err(|e| Error::io(&dir, e))?;
    let mut files = Vec::new();
    for e in entries {
        let p = e.map_err(|e| Error::io(&dir, e))?.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let is_image = p.extension().is_some_and(|x| {
            IMAGE_EXTENSIONS.contains(&x.to_string_lossy().to_ascii_lowercase().as_str())
        });
        let matches = pattern
            .as_ref()
            .is_none_or(|pat| wildcard_match(pat.as_bytes(), name.as_bytes()));
        if is_image && matches && p.is_file() {
            files.push(p);
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(Error::invalid(format!(
            "{}: no image files (png, jpg, bmp, ppm) found",
            spec.display()
        )));
    }
    Ok(files)
}

impl ImageSequence {
    /// Opens a folder or glob of images; the first kept file sets the size.
    pub fn open(spec: &Path, range: FrameRange) -> Result<Self> {
        range.validate()?;
        let files = list_images(spec)?;
        let first = files.get(range.start).ok_or_else(|| {
            Error::invalid(format!(
                "{}: start frame {} but only {} images",
                spec.display(),
                range.start,
                files.len()
            ))
        })?;
        let f = RgbFrame::read(first)?;
        Ok(ImageSequence {
            size: (f.width, f.height),
            files,
            range,
            pos: range.start,
        })
    }

    /// The files of the sequence (all, before the range is applied).
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }
}

impl FrameSource for ImageSequence {
    fn size(&self) -> (usize, usize) {
        self.size
    }

    fn len_hint(&self) -> Option<usize> {
        Some(self.range.count_of(self.files.len()))
    }

    fn next_frame(&mut self, frame: &mut RgbFrame) -> Result<Option<usize>> {
        let i = self.pos;
        if i >= self.files.len() || self.range.past_end(i) {
            return Ok(None);
        }
        self.pos += self.range.step;
        let path = &self.files[i];
        let f = RgbFrame::read(path)?;
        if (f.width, f.height) != self.size {
            return Err(Error::format(
                path,
                format!(
                    "frame {i} is {}x{}, the sequence started at {}x{}",
                    f.width, f.height, self.size.0, self.size.1
                ),
            ));
        }
        *frame = f;
        Ok(Some(i))
    }
}

/// Keeps at most `cap` items evenly spread over everything pushed: when full,
/// every other item is dropped and the stride doubles. Memory stays bounded on
/// clips of unknown length.
#[derive(Debug, Clone)]
pub struct EvenSampler<T> {
    items: Vec<(usize, T)>,
    cap: usize,
    stride: usize,
    seen: usize,
}

impl<T> EvenSampler<T> {
    /// A sampler keeping at most `cap` (at least 1) items.
    pub fn new(cap: usize) -> Self {
        EvenSampler {
            items: Vec::new(),
            cap: cap.max(1),
            stride: 1,
            seen: 0,
        }
    }

    /// Whether the next push would be kept (so the caller can skip copying).
    pub fn wants_next(&self) -> bool {
        self.seen.is_multiple_of(self.stride)
    }

    /// Offers the next item (built only when kept).
    pub fn push_with(&mut self, make: impl FnOnce() -> T) {
        if self.wants_next() {
            if self.items.len() == self.cap {
                let stride = self.stride * 2;
                self.items.retain(|(i, _)| i.is_multiple_of(stride));
                self.stride = stride;
            }
            if self.wants_next() {
                self.items.push((self.seen, make()));
            }
        }
        self.seen += 1;
    }

    /// Items offered so far.
    pub fn seen(&self) -> usize {
        self.seen
    }

    /// The kept items with their positions among those offered.
    pub fn items(&self) -> &[(usize, T)] {
        &self.items
    }
}

/// Loads a background: an image file, a folder or glob of images, or a
/// background-only video, combined with `stat` (one image is used as is).
pub fn load_background(
    spec: &Path,
    stat: crate::imgproc::background::BackgroundStat,
) -> Result<RgbFrame> {
    let ext = spec
        .extension()
        .map(|x| x.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if spec.is_file() && IMAGE_EXTENSIONS.contains(&ext.as_str()) {
        return RgbFrame::read(spec);
    }
    let mut src = open_source(spec, FrameRange::default())?;
    let mut b = crate::imgproc::background::BackgroundBuilder::new(stat);
    let mut f = RgbFrame::new(1, 1);
    while src.next_frame(&mut f)?.is_some() {
        b.add(&f)?;
    }
    b.finish()
        .map_err(|e| Error::format(spec, format!("background: {e}")))
}

/// Opens a video file (by `ffmpeg`) or, for a folder or glob, an image
/// sequence.
pub fn open_source(spec: &Path, range: FrameRange) -> Result<Box<dyn FrameSource>> {
    let as_images = spec.is_dir()
        || spec
            .file_name()
            .is_some_and(|n| n.to_string_lossy().contains(['*', '?']));
    if as_images {
        Ok(Box::new(ImageSequence::open(spec, range)?))
    } else {
        Ok(Box::new(VideoReader::open(spec, range)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_are_read_as_ffprobe_writes_them() {
        assert_eq!(parse_rate("25/1"), Some(25.0));
        assert!((parse_rate("30000/1001").unwrap() - 29.97003).abs() < 1e-5);
        assert_eq!(parse_rate("10"), Some(10.0));
        assert_eq!(parse_rate("0/0"), None);
        assert_eq!(parse_rate("1/0"), None);
        assert_eq!(parse_rate("N/A"), None);
    }

    #[test]
    fn ranges_keep_the_right_frames() {
        let r = FrameRange {
            start: 2,
            end: Some(9),
            step: 3,
        };
        let kept: Vec<usize> = (0..20).filter(|&i| r.keeps(i) && !r.past_end(i)).collect();
        assert_eq!(kept, vec![2, 5, 8]);
        assert_eq!(r.count_of(20), 3);
        assert_eq!(r.count_of(6), 2);
        assert!(
            FrameRange {
                step: 0,
                ..Default::default()
            }
            .validate()
            .is_err()
        );
        assert!(
            FrameRange {
                start: 5,
                end: Some(5),
                step: 1
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn even_sampler_stays_bounded_and_spread() {
        let mut s = EvenSampler::new(8);
        for i in 0..100 {
            s.push_with(|| i);
        }
        let kept: Vec<usize> = s.items().iter().map(|(_, v)| *v).collect();
        assert!(kept.len() <= 8 && kept.len() >= 4, "{kept:?}");
        assert!(kept.windows(2).all(|w| w[1] - w[0] == kept[1] - kept[0]));
        assert!(*kept.last().unwrap() >= 64);
    }

    #[test]
    fn wildcards() {
        assert!(wildcard_match(b"*.png", b"000.png"));
        assert!(wildcard_match(b"f?_*.png", b"f1_abc.png"));
        assert!(!wildcard_match(b"*.png", b"000.jpg"));
    }

    #[test]
    fn image_sequences_stream_and_check_sizes() {
        let dir = tempfile::tempdir().unwrap();
        for i in 0..5 {
            let mut f = RgbFrame::new(4, 3);
            f.data[0] = i as u8 * 10;
            f.write_png(&dir.path().join(format!("{i:03}.png")))
                .unwrap();
        }
        let range = FrameRange {
            start: 1,
            end: None,
            step: 2,
        };
        let mut s = ImageSequence::open(&dir.path().join("*.png"), range).unwrap();
        assert_eq!(s.len_hint(), Some(2));
        let mut f = RgbFrame::new(1, 1);
        assert_eq!(s.next_frame(&mut f).unwrap(), Some(1));
        assert_eq!(f.data[0], 10);
        assert_eq!(s.next_frame(&mut f).unwrap(), Some(3));
        assert_eq!(s.next_frame(&mut f).unwrap(), None);
        RgbFrame::new(5, 3)
            .write_png(&dir.path().join("002.png"))
            .unwrap();
        let mut s = ImageSequence::open(dir.path(), FrameRange::default()).unwrap();
        s.next_frame(&mut f).unwrap();
        s.next_frame(&mut f).unwrap();
        let e = s.next_frame(&mut f).unwrap_err().to_string();
        assert!(e.contains("002.png") && e.contains("5x3"), "{e}");
        assert!(list_images(&dir.path().join("*.bmp")).is_err());
    }

    #[test]
    fn missing_and_non_video_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("nope.avi");
        assert!(VideoReader::open(&missing, FrameRange::default()).is_err());
        let junk = dir.path().join("junk.mp4");
        std::fs::write(&junk, b"not a video at all").unwrap();
        if std::process::Command::new("ffprobe")
            .arg("-version")
            .output()
            .is_ok()
        {
            let e = VideoReader::open(&junk, FrameRange::default())
                .err()
                .unwrap();
            assert!(e.to_string().contains("junk.mp4"), "{e}");
        }
    }
}
