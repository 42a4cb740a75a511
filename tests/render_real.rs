//! The body, camera presets, renderer and fast likelihood on real takes.

mod common;

use primtrack::body::BodyModel;
use primtrack::camera::subject_of;
use primtrack::camera::{Camera, Preset};
use primtrack::imgproc::Mask;
use primtrack::imgproc::distance::Metric;
use primtrack::kinematics::forward_kinematics;
use primtrack::likelihood::exact::{Observation, Workspace};
use primtrack::likelihood::fast::{FastObservation, FastScorer};
use primtrack::render::Renderer;
use primtrack::scene::Scene;

/// Rows `(first, last)` holding foreground.
fn row_extent(m: &Mask) -> Option<(usize, usize)> {
    let rows: Vec<usize> = (0..m.height)
        .filter(|&y| (0..m.width).any(|x| m.get(x, y) != 0))
        .collect();
    Some((*rows.first()?, *rows.last()?))
}

#[test]
fn presets_frame_real_figures() {
    let Some(d) = common::data_dir() else { return };
    for (file, capsules) in [
        ("bandai/bvh/walk_normal_001.bvh", 25),
        ("bandai/bvh/raise-up-both-hands_normal_001.bvh", 25),
        ("cmu/002_01.bvh", 0),
        ("cmu/007_01.bvh", 0),
    ] {
        let b = primtrack::bvh::read(d.join(file)).unwrap();
        let body = BodyModel::new(&b.skeleton);
        if capsules > 0 {
            assert_eq!(body.len(), capsules, "{file}");
        } else {
            // The iClone rig without its fingers, face and twist bones.
            assert!(
                (18..=30).contains(&body.len()),
                "{file}: {} capsules",
                body.len()
            );
        }
        let pose = forward_kinematics(&b.skeleton, b.motion.frame(0));
        let subject = subject_of(&b.skeleton, &body, &pose).unwrap();
        assert!(
            (150.0..200.0).contains(&subject.height),
            "{file}: {}",
            subject.height
        );
        for preset in [Preset::Front, Preset::Side, Preset::Diag] {
            let cam = Camera::preset(preset, &subject, 320, 240).unwrap();
            let m = Renderer::new().render(&body, &pose, &cam).unwrap();
            let (top, bottom) = row_extent(&m).unwrap();
            let span = (bottom - top + 1) as f64 / 240.0;
            assert!((0.6..0.8).contains(&span), "{file} {preset:?}: {span}");
        }
    }
}

#[test]
fn fast_likelihood_ranks_real_pose_hypotheses_like_the_exact_one() {
    if common::data_dir().is_none() {
        return;
    }
    let scene = Scene::bandai(320, 240, 1000, 3).unwrap();
    assert!(scene.source.contains("walk_normal_001"));
    let fast_obs = FastObservation::new(&scene.observed).unwrap();
    let exact_obs = Observation::new(&scene.observed, Metric::Euclidean).unwrap();
    let (mut scorer, mut ws, mut r) = (FastScorer::new(), Workspace::new(), Renderer::new());
    let mut fast = Vec::new();
    let mut exact = Vec::new();
    for p in &scene.hypotheses {
        fast.push(
            scorer
                .score(&fast_obs, &scene.body, p, &scene.camera)
                .unwrap()
                .likelihood,
        );
        let m = r.render(&scene.body, p, &scene.camera).unwrap();
        exact.push(exact_obs.likelihood(&m, &mut ws).unwrap());
    }
    let rho = spearman(&fast, &exact);
    eprintln!("Spearman rho, fast vs exact, 1000 hypotheses near a real pose: {rho:.4}");
    assert!(rho > 0.95, "rho {rho}");
}

fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let rank = |v: &[f64]| {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
        let mut r = vec![0.0; v.len()];
        for (k, &i) in idx.iter().enumerate() {
            r[i] = k as f64;
        }
        r
    };
    let (ra, rb) = (rank(a), rank(b));
    let n = a.len() as f64;
    let m = (n - 1.0) / 2.0;
    let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - m) * (y - m)).sum();
    let var: f64 = ra.iter().map(|x| (x - m).powi(2)).sum();
    cov / var
}

/// Whether the mask has foreground on its outermost rows or columns.
fn touches_border(m: &Mask) -> bool {
    let (w, h) = (m.width, m.height);
    (0..w).any(|x| m.get(x, 0) != 0 || m.get(x, h - 1) != 0)
        || (0..h).any(|y| m.get(0, y) != 0 || m.get(w - 1, y) != 0)
}

#[test]
fn whole_take_framing_keeps_travelling_figures_in_the_image() {
    let Some(d) = common::data_dir() else { return };
    for file in [
        "bandai/bvh/walk_normal_008.bvh",
        "bandai/bvh/run_normal_008.bvh",
        "bandai/bvh/walk-turn-left_normal_009.bvh",
    ] {
        let b = primtrack::bvh::read(d.join(file)).unwrap();
        let body = BodyModel::new(&b.skeleton);
        let frames: Vec<Vec<f64>> = b.motion.frames().map(|f| f.to_vec()).collect();
        let mut lost = [0usize; 2];
        for (k, framing) in [
            primtrack::camera::Framing::FirstFrame,
            primtrack::camera::Framing::WholeTake,
        ]
        .into_iter()
        .enumerate()
        {
            let camera = primtrack::camera::place(
                Preset::Front,
                primtrack::camera::View::default(),
                framing,
                &b.skeleton,
                &body,
                &frames,
                (160, 120),
            )
            .unwrap();
            let mut r = Renderer::new();
            for f in frames.iter().step_by(5) {
                let pose = forward_kinematics(&b.skeleton, f);
                let m = r.render(&body, &pose, &camera).unwrap();
                if m.count() < 40 || touches_border(&m) {
                    lost[k] += 1;
                }
            }
        }
        assert!(
            lost[0] > 0,
            "{file}: the first frame's camera keeps the figure"
        );
        assert_eq!(
            lost[1], 0,
            "{file}: the whole take's camera loses the figure"
        );
    }
}
