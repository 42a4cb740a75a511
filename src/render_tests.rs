//! The exact reference renderer (a ray per sample against every capsule) and
//! the tests that compare the fast renderer with it.

use super::*;
use crate::body::{BodyModel, standard_figure};
use crate::bvh::Bvh;
use crate::camera::{CameraSpec, Preset, Subject};
use crate::kinematics::forward_kinematics;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};

/// Shortest distance between the ray `t * d` (t >= 0, d unit) from the
/// origin and the segment `a`-`b`. The squared distance is convex in (t, s),
/// so its minimum is the interior stationary point when that is feasible, or
/// lies on one of the edges s = 0, s = 1, t = 0.
pub(crate) fn ray_segment_distance(d: DVec3, a: DVec3, b: DVec3) -> f64 {
    let e = b - a;
    let point_ray = |p: DVec3| (p - d * p.dot(d).max(0.0)).length();
    let mut best = point_ray(a).min(point_ray(b));
    let c = e.length_squared();
    if c > 0.0 {
        let s = (-a.dot(e) / c).clamp(0.0, 1.0);
        best = best.min((a + e * s).length());
        let bb = d.dot(e);
        let den = c - bb * bb;
        if den > 1e-12 * c {
            let s = (bb * d.dot(a) - e.dot(a)) / den;
            let t = d.dot(a) + s * bb;
            if (0.0..=1.0).contains(&s) && t >= 0.0 {
                best = best.min((d * t - a - e * s).length());
            }
        }
    }
    best
}

/// The reference coverage: for each pixel, how many of its 4x4 sample
/// rays hit a capsule (0..=16).
pub(crate) fn reference_coverage(body: &BodyModel, pose: &Pose, camera: &Camera) -> Vec<u8> {
    let caps: Vec<Capsule> = body
        .capsules(pose)
        .unwrap()
        .into_iter()
        .map(|c| Capsule {
            a: camera.to_camera(c.a),
            b: camera.to_camera(c.b),
            radius: c.radius,
        })
        .collect();
    let (w, h) = (camera.width(), camera.height());
    let mut hits = vec![0u8; w * h];
    let f = camera.focal();
    let pp = camera.principal();
    for j in 0..h {
        for i in 0..w {
            for sy in 0..4 {
                for sx in 0..4 {
                    let px = i as f64 + (sx as f64 + 0.5) / 4.0;
                    let py = j as f64 + (sy as f64 + 0.5) / 4.0;
                    let d = DVec3::new((px - pp.x) / f.x, (py - pp.y) / f.y, 1.0).normalize();
                    if caps
                        .iter()
                        .any(|c| ray_segment_distance(d, c.a, c.b) <= c.radius)
                    {
                        hits[j * w + i] += 1;
                    }
                }
            }
        }
    }
    hits
}

/// The reference silhouette: pixels with at least half their samples covered.
pub(crate) fn reference_render(body: &BodyModel, pose: &Pose, camera: &Camera) -> Mask {
    let hits = reference_coverage(body, pose, camera);
    Mask {
        width: camera.width(),
        height: camera.height(),
        data: hits.iter().map(|&h| (h >= 8) as u8).collect(),
    }
}

/// Pixels where `fast` contradicts the reference coverage: set with fewer
/// than 8 of 16 samples covered, or clear with more than 8. Exactly 8 is a
/// tie (an outline through the pixel centre, common on straight edges) that
/// either answer matches.
pub(crate) fn contradictions(fast: &Mask, hits: &[u8]) -> usize {
    fast.data
        .iter()
        .zip(hits)
        .filter(|&(&f, &h)| (f != 0 && h < 8) || (f == 0 && h > 8))
        .count()
}

/// The standard figure with every rotation channel perturbed by up to
/// `spread` radians and a random heading.
pub(crate) fn random_pose(fig: &Bvh, seed: u64, spread: f64) -> Pose {
    let mut rng = crate::rng::Rng::seed_from_u64(seed);
    let mut frame = fig.motion.frame(0).to_vec();
    for j in &fig.skeleton.joints {
        for (k, c) in j.channels.iter().enumerate() {
            if c.is_rotation() && j.parent.is_some() {
                frame[j.first_channel + k] += rng.random_range(-spread..spread);
            }
        }
    }
    // Heading: the root's Yrotation (channel 5).
    frame[5] = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    forward_kinematics(&fig.skeleton, &frame)
}

/// A camera framing the standard figure from a random preset, at a random
/// distance factor in `0.8..1.25` (the figure fills 55-85% of the image height).
pub(crate) fn random_camera(seed: u64, width: usize, height: usize) -> Camera {
    let mut rng = crate::rng::Rng::seed_from_u64(seed ^ 0xCA11);
    let preset = [Preset::Front, Preset::Side, Preset::Top, Preset::Diag][rng.random_range(0..4)];
    let subject = Subject {
        centre: DVec3::new(0.0, 90.0, 0.0),
        height: 175.0,
        forward: DVec3::Z,
        up: DVec3::Y,
    };
    let c = Camera::preset(preset, &subject, width, height).unwrap();
    let k = rng.random_range(0.8..1.25);
    let pos = subject.centre + (c.position() - subject.centre) * k;
    Camera::new(CameraSpec {
        position: pos.to_array(),
        ..*c.spec()
    })
    .unwrap()
}

/// Prints the fast-vs-reference figures:
/// `cargo test --release --lib print_reference_differences -- --ignored --nocapture`.
#[test]
#[ignore]
fn print_reference_differences() {
    for (w, h) in [(160, 120), (320, 240)] {
        let (mut d, mut a, mut worst) = (0, 0, 0.0f64);
        for seed in 0..20 {
            let (di, ai) = check_against_reference(seed, w, h);
            d += di;
            a += ai;
            worst = worst.max(di as f64 / ai as f64);
        }
        eprintln!(
            "{w}x{h}: {d} of {a} silhouette pixels contradict the reference ({:.3}%), worst frame {:.3}%",
            100.0 * d as f64 / a as f64,
            100.0 * worst
        );
    }
}

fn check_against_reference(seed: u64, w: usize, h: usize) -> (usize, usize) {
    let fig = standard_figure().unwrap();
    let body = BodyModel::new(&fig.skeleton);
    let pose = random_pose(&fig, seed, 0.8);
    let cam = random_camera(seed, w, h);
    let fast = Renderer::new().render(&body, &pose, &cam).unwrap();
    let hits = reference_coverage(&body, &pose, &cam);
    let area = hits.iter().filter(|&&h| h >= 8).count();
    (contradictions(&fast, &hits), area)
}

#[test]
fn standing_figure_matches_reference_at_320x240() {
    let (diff, area) = check_against_reference(7, 320, 240);
    assert!(area > 1000, "figure too small: {area}");
    assert!(
        (diff as f64) < 0.01 * area as f64,
        "{diff} of {area} pixels differ"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    #[test]
    fn fast_renderer_matches_reference(seed in any::<u64>()) {
        let (diff, area) = check_against_reference(seed, 160, 120);
        prop_assert!(area > 250, "figure too small: {}", area);
        prop_assert!((diff as f64) < 0.01 * area as f64, "{} of {} pixels differ", diff, area);
    }

    #[test]
    fn signed_distance_matches_union_of_parts(
        x0 in 0.0..100.0f64, y0 in 0.0..100.0f64, r0 in 0.5..20.0f64,
        x1 in 0.0..100.0f64, y1 in 0.0..100.0f64, r1 in 0.5..20.0f64,
        px in -20.0..120.0f64, py in -20.0..120.0f64,
    ) {
        let c = Capsule2 { c0: DVec2::new(x0, y0), r0, c1: DVec2::new(x1, y1), r1 };
        let p = DVec2::new(px, py);
        let shape = RowShape::new(&c);
        let inside = shape.interval(py).is_some_and(|(lo, hi)| px >= lo && px <= hi);
        let sd = c.signed_distance(p);
        if (sd).abs() > 1e-6 {
            prop_assert_eq!(sd < 0.0, inside);
        }
        if sd > 1e-9 {
            // Outside: distance to the union of the two discs and the tangent quadrilateral.
            let disc = |c: DVec2, r: f64| ((p - c).length() - r).max(0.0);
            let mut d = disc(c.c0, r0).min(disc(c.c1, r1));
            if shape.has_quad {
                let seg = |a: DVec2, b: DVec2| {
                    let e = b - a;
                    let t = ((p - a).dot(e) / e.length_squared().max(1e-300)).clamp(0.0, 1.0);
                    (a + e * t - p).length()
                };
                let u = (c.c1 - c.c0).normalize();
                let n = DVec2::new(-u.y, u.x);
                let sa = (r0 - r1) / (c.c1 - c.c0).length();
                let ca = (1.0 - sa * sa).sqrt();
                let (tp, tm) = (n * ca + u * sa, -n * ca + u * sa);
                let q = [c.c0 + tp * r0, c.c1 + tp * r1, c.c1 + tm * r1, c.c0 + tm * r0];
                for i in 0..4 {
                    d = d.min(seg(q[i], q[(i + 1) % 4]));
                }
            }
            prop_assert!((sd - d).abs() < 1e-6 * (1.0 + d), "sd {} vs {}", sd, d);
        }
    }
}

#[test]
fn camera_inside_the_body_sees_a_full_mask() {
    let fig = standard_figure().unwrap();
    let body = BodyModel::new(&fig.skeleton);
    let pose = forward_kinematics(&fig.skeleton, fig.motion.frame(0));
    let cam = Camera::new(CameraSpec {
        width: 40,
        height: 30,
        fx: 50.0,
        fy: 50.0,
        cx: 20.0,
        cy: 15.0,
        position: [0.0, 110.0, 0.0],
        look_at: [0.0, 110.0, 100.0],
        up: [0.0, 1.0, 0.0],
    })
    .unwrap();
    let mut r = Renderer::new();
    let m = r.render(&body, &pose, &cam).unwrap();
    assert!(r.is_full());
    assert_eq!(m.count(), 40 * 30);
    assert_eq!(reference_render(&body, &pose, &cam).count(), 40 * 30);
    // Scanning every 4th row fills those rows only.
    r.rasterize_rows(&body, &pose, &cam, 4).unwrap();
    assert!(r.is_full());
    for y in 0..30 {
        assert_eq!(r.row_spans(y).len(), (y % 4 == 0) as usize, "row {y}");
    }
}

#[test]
fn figure_behind_the_camera_is_empty_and_nan_is_an_error() {
    let fig = standard_figure().unwrap();
    let body = BodyModel::new(&fig.skeleton);
    let mut pose = forward_kinematics(&fig.skeleton, fig.motion.frame(0));
    let cam = Camera::new(CameraSpec {
        width: 64,
        height: 48,
        fx: 80.0,
        fy: 80.0,
        cx: 32.0,
        cy: 24.0,
        position: [0.0, 90.0, 500.0],
        look_at: [0.0, 90.0, 1000.0],
        up: [0.0, 1.0, 0.0],
    })
    .unwrap();
    let mut r = Renderer::new();
    assert_eq!(r.render(&body, &pose, &cam).unwrap().count(), 0);
    // Partly behind: the camera stands just in front of the chest, looking at it.
    let near = Camera::new(CameraSpec {
        position: [0.0, 130.0, 14.0],
        look_at: [0.0, 130.0, 0.0],
        ..*cam.spec()
    })
    .unwrap();
    let m = r.render(&body, &pose, &near).unwrap();
    assert!(m.count() > 0);
    // Finite coordinates whose sum overflows are not an error (the quick
    // probe for non-finite ones overflows with them).
    let mut far = pose.clone();
    for p in &mut far.positions {
        *p += glam::DVec3::splat(1e308);
    }
    assert!(r.render(&body, &far, &cam).is_ok());
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        pose.positions[7].x = bad;
        let err = r.render(&body, &pose, &cam).unwrap_err().to_string();
        assert!(err.contains("non-finite"), "{err}");
    }
    let mut wrong = Mask::new(10, 10);
    assert!(
        r.render_into(
            &body,
            &forward_kinematics(&fig.skeleton, fig.motion.frame(0)),
            &cam,
            &mut wrong
        )
        .is_err()
    );
}

#[test]
fn spans_are_sorted_disjoint_and_match_the_mask() {
    let fig = standard_figure().unwrap();
    let body = BodyModel::new(&fig.skeleton);
    let mut r = Renderer::new();
    for seed in 0..20 {
        let pose = random_pose(&fig, seed, 1.0);
        let cam = random_camera(seed, 96, 72);
        let m = r.render(&body, &pose, &cam).unwrap();
        assert_eq!(r.area(), m.count());
        for y in 0..72 {
            let spans = r.row_spans(y);
            for w in spans.windows(2) {
                assert!(w[0].x1 < w[1].x0);
            }
        }
    }
}

#[test]
fn ray_segment_distance_matches_dense_sampling() {
    let mut rng = crate::rng::Rng::seed_from_u64(3);
    for _ in 0..200 {
        let mut v = || {
            DVec3::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
            )
        };
        let (d, a, b) = (v().normalize(), v(), v());
        let mut best = f64::INFINITY;
        for i in 0..=400 {
            let p = a + (b - a) * (i as f64 / 400.0);
            best = best.min((p - d * p.dot(d).max(0.0)).length());
        }
        let exact = ray_segment_distance(d, a, b);
        assert!(
            exact <= best + 1e-9 && best - exact < 0.05,
            "{exact} vs {best}"
        );
    }
}

#[test]
fn rounding_through_the_mantissa_is_round_half_even_clamped() {
    let w = 320.0;
    let reference = |v: f64| -> u32 {
        if v.is_nan() {
            return 0;
        }
        let v = v.clamp(0.0, w);
        // Round half to even, as the FPU's default mode does.
        let f = v.floor();
        let r = if v - f > 0.5 || (v - f == 0.5 && f % 2.0 != 0.0) {
            f + 1.0
        } else {
            f
        };
        r as u32
    };
    let mut rng = crate::rng::stream(9, &[2]);
    let mut values = vec![
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -0.0,
        0.5,
        1.5,
        2.5,
        319.5,
        320.0,
        1e300,
        -1e300,
    ];
    values.extend((0..2000).map(|_| rng.random_range(-50.0..400.0)));
    values.extend((0..700).map(|i| i as f64 * 0.5 - 10.0));
    for v in values {
        assert_eq!(round_clamped(v, w), reference(v), "{v}");
        if (0.0..=w).contains(&v) {
            assert_eq!(round_inside(v), reference(v), "{v}");
        }
    }
}

/// The runs of each row's pixels covered by some shape's interval, pixel by
/// pixel: the reference for the renderer's spans.
fn reference_spans(r: &Renderer, height: usize, width: usize) -> Vec<Vec<Span>> {
    let wf = width as f64;
    (0..height)
        .map(|j| {
            let mut covered = vec![false; width];
            for shape in &r.shapes {
                if let Some((lo, hi)) = shape.interval(j as f64 + 0.5) {
                    let (x0, x1) = (round_clamped(lo, wf), round_clamped(hi, wf));
                    for c in &mut covered[x0 as usize..x1.max(x0) as usize] {
                        *c = true;
                    }
                }
            }
            let mut runs = Vec::new();
            let mut x = 0;
            while x < width {
                if covered[x] {
                    let x0 = x;
                    while x < width && covered[x] {
                        x += 1;
                    }
                    runs.push(Span {
                        x0: x0 as u32,
                        x1: x as u32,
                    });
                } else {
                    x += 1;
                }
            }
            runs
        })
        .collect()
}

#[test]
fn spans_are_the_runs_of_the_shapes_intervals() {
    let fig = standard_figure().unwrap();
    let body = BodyModel::new(&fig.skeleton);
    let mut r = Renderer::new();
    // Several image sizes, so figures meet the image's edges in several ways.
    for (seed, (w, h)) in (0..60).zip(
        [(96, 72), (128, 96), (200, 150), (320, 240)]
            .into_iter()
            .cycle(),
    ) {
        let pose = random_pose(&fig, seed, 1.0);
        let cam = random_camera(seed, w, h);
        // The copy this CPU runs, then the baseline copy (the same on a CPU
        // without AVX2).
        for copy in ["dispatched", "baseline"] {
            if copy == "baseline" {
                r.rasterize_rows_portable(&body, &pose, &cam, 1).unwrap();
            } else {
                r.rasterize(&body, &pose, &cam).unwrap();
            }
            if r.is_full() {
                continue;
            }
            let expected = reference_spans(&r, h, w);
            for (y, e) in expected.iter().enumerate() {
                assert_eq!(
                    r.row_spans(y),
                    e.as_slice(),
                    "{copy} copy, seed {seed}, {w}x{h}, row {y}"
                );
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[test]
fn the_avx2_copy_rasterizes_as_the_baseline_copy_bit_for_bit() {
    if !crate::isa::avx2() {
        eprintln!("skipped: this CPU runs the baseline copy only");
        return;
    }
    let fig = standard_figure().unwrap();
    let body = BodyModel::new(&fig.skeleton);
    let (mut a, mut b) = (Renderer::new(), Renderer::new());
    for (seed, ((w, h), step)) in (0..80).zip(
        [(96, 72), (160, 120), (320, 240), (640, 480)]
            .into_iter()
            .cycle()
            .zip([1, 2, 3].into_iter().cycle()),
    ) {
        let pose = random_pose(&fig, seed, 1.0);
        let cam = random_camera(seed, w, h);
        a.rasterize_rows_portable(&body, &pose, &cam, step).unwrap();
        // SAFETY: this CPU runs AVX2, as checked above.
        unsafe { b.rasterize_rows_avx2(&body, &pose, &cam, step) }.unwrap();
        let what = format!("seed {seed}, {w}x{h}, step {step}");
        assert_eq!(a.projected(), b.projected(), "{what}");
        assert_eq!(a.is_full(), b.is_full(), "{what}");
        assert_eq!(a.row_range(), b.row_range(), "{what}");
        for y in 0..h {
            assert_eq!(a.row_spans(y), b.row_spans(y), "{what}, row {y}");
        }
    }
}

#[test]
fn every_kth_row_holds_the_full_rasterization_of_that_row_and_no_other_row_does() {
    let fig = standard_figure().unwrap();
    let body = BodyModel::new(&fig.skeleton);
    let mut stepped = Renderer::new();
    for seed in 0..12 {
        let pose = random_pose(&fig, seed, 0.6);
        let cam = random_camera(seed, 320, 240);
        let mut full = Renderer::new();
        full.rasterize(&body, &pose, &cam).unwrap();
        // The same renderer goes from one step to the next, so rows drawn
        // at one step must not linger at the next.
        for step in [3, 1, 2, 5] {
            stepped.rasterize_rows(&body, &pose, &cam, step).unwrap();
            for y in 0..240 {
                let want: &[Span] = if y % step == 0 {
                    full.row_spans(y)
                } else {
                    &[]
                };
                assert_eq!(
                    stepped.row_spans(y),
                    want,
                    "seed {seed}, step {step}, row {y}"
                );
            }
        }
    }
    let pose = random_pose(&fig, 0, 0.6);
    let cam = random_camera(0, 320, 240);
    assert!(stepped.rasterize_rows(&body, &pose, &cam, 0).is_err());
}
