//! Parsers for numeric options: every number a user gives is checked for
//! its range here, so a bad value fails at once with the option's name,
//! before any work (and never as `inf` in an output file).

/// A finite number.
pub fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{s:?} is not a finite number"));
    }
    Ok(v)
}

/// A finite number for which `ok` holds; `what` says which are allowed.
fn within(s: &str, ok: impl Fn(f64) -> bool, what: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if ok(v) {
        Ok(v)
    } else {
        Err(format!("must be {what}, got {s}"))
    }
}

/// A finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    within(s, |v| v > 0.0, "greater than 0")
}

/// A finite number >= 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    within(s, |v| v >= 0.0, "0 or more")
}

/// Frames per second: in (0, 1000].
pub fn fps(s: &str) -> Result<f64, String> {
    within(
        s,
        |v| v > 0.0 && v <= 1000.0,
        "in (0, 1000] frames per second",
    )
}

/// A share in (0, 1].
pub fn share(s: &str) -> Result<f64, String> {
    within(s, |v| v > 0.0 && v <= 1.0, "in (0, 1]")
}

/// A probability in [0, 1).
pub fn probability(s: &str) -> Result<f64, String> {
    within(s, |v| (0.0..1.0).contains(&v), "in [0, 1)")
}

/// A rate in [0, 1], as f32.
pub fn rate(s: &str) -> Result<f32, String> {
    within(s, |v| (0.0..=1.0).contains(&v), "in [0, 1]").map(|v| v as f32)
}

/// An angle in degrees, [0, 180].
pub fn degrees(s: &str) -> Result<f64, String> {
    within(s, |v| (0.0..=180.0).contains(&v), "in [0, 180] degrees")
}

/// A colour distance in RGB units, [0, 442] (the RGB cube's diagonal).
pub fn colour_distance(s: &str) -> Result<f32, String> {
    within(s, |v| (0.0..=442.0).contains(&v), "in [0, 442] RGB units").map(|v| v as f32)
}

/// A finite factor >= 0, as f32.
pub fn factor(s: &str) -> Result<f32, String> {
    non_negative(s).map(|v| v as f32)
}

/// A whole number in `lo..=hi`.
fn count(s: &str, lo: usize, hi: usize) -> Result<usize, String> {
    let v: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a whole number"))?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be in {lo}..={hi}, got {s}"))
    }
}

/// Particles per primitive.
pub fn particles(s: &str) -> Result<usize, String> {
    count(s, 1, crate::particle::MAX_PARTICLES)
}

/// Particles of a whole bank, or 0 for none.
pub fn particles_or_none(s: &str) -> Result<usize, String> {
    count(s, 0, crate::particle::MAX_PARTICLES)
}

/// Points per trajectory.
pub fn points(s: &str) -> Result<usize, String> {
    count(s, 2, crate::primitives::MAX_POINTS_PER_TRAJECTORY)
}

/// Latent dimensions.
pub fn dims(s: &str) -> Result<usize, String> {
    count(s, 1, crate::primitives::MAX_DIMS)
}

/// Worker threads.
pub fn threads(s: &str) -> Result<usize, String> {
    count(s, 1, 1024)
}

/// A frame step or count of frames, at least 1.
pub fn frames(s: &str) -> Result<usize, String> {
    count(s, 1, 100_000_000)
}

/// Frames, 0 allowed.
pub fn frames_or_none(s: &str) -> Result<usize, String> {
    count(s, 0, 100_000_000)
}

/// Steps of a search, 0..=100 (0: no search).
pub fn passes(s: &str) -> Result<usize, String> {
    count(s, 0, 100)
}

/// A filter or border size in pixels, 0..=999.
pub fn pixels(s: &str) -> Result<usize, String> {
    count(s, 0, 999)
}

/// Rows of an image, 0 for every row.
pub fn rows_or_every(s: &str) -> Result<usize, String> {
    count(s, 0, 100_000)
}

/// An angle from the horizontal: finite degrees, under 90 either way.
pub fn tilt(s: &str) -> Result<f64, String> {
    within(s, |v| v.abs() < 90.0, "under 90 degrees either way")
}
