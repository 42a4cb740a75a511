//! `outline_distance` in frames.jsonl is the score to compare across
//! videos: the same motion seen at two image sizes gets about the same one,
//! while the raw `likelihood` changes with the size.

use primtrack::parametric::{Activity, take};
mod common;

use common::{ok, primtrack};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn outline_distance_does_not_depend_on_the_image_size_and_likelihood_does() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    common::learn_parametric(d, &[Activity::RaiseArms], 3, 3.0, 2, "prims");
    primtrack::bvh::write(
        &take(Activity::RaiseArms, 40, 2.0, 2).unwrap(),
        d.join("test.bvh"),
    )
    .unwrap();
    // A thicker body than the tracker's, so that no pose fits exactly.
    std::fs::write(d.join("thick.json"), r#"{"scale": 1.4}"#).unwrap();
    let mut fits = Vec::new();
    let mut likelihoods = Vec::new();
    for size in ["160x120", "320x240"] {
        let seq = format!("seq{size}");
        let out = format!("out{size}");
        ok(&primtrack(
            &[
                "synth",
                "test.bvh",
                "--size",
                size,
                "--body",
                "thick.json",
                "--out",
                &seq,
            ],
            d,
        ));
        ok(&primtrack(
            &[
                "track",
                "--primitives",
                "prims",
                "--silhouettes",
                &format!("{seq}/silhouettes"),
                "--camera",
                &format!("{seq}/camera.json"),
                "--particles",
                "40",
                "--out",
                &out,
            ],
            d,
        ));
        let text = std::fs::read_to_string(d.join(&out).join("frames.jsonl")).unwrap();
        let frames: Vec<serde_json::Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        // The cost of a pose that fits; the first frames find the placement.
        let tail = &frames[10..];
        fits.push(median(
            tail.iter()
                .map(|f| f["outline_distance"].as_f64().unwrap())
                .collect(),
        ));
        likelihoods.push(median(
            tail.iter()
                .map(|f| f["likelihood"].as_f64().unwrap())
                .collect(),
        ));
    }
    eprintln!("outline distance {fits:?}, likelihood {likelihoods:?}");
    // Twice the size: the cost sums over about 4x the pixels, 2x as far.
    let l_ratio = likelihoods[0] / likelihoods[1];
    assert!(l_ratio > 2.5, "likelihood ratio {l_ratio}: {likelihoods:?}");
    assert!(fits[0] > 0.0 && fits[1] > 0.0, "fits {fits:?}");
    let ratio = fits[0] / fits[1];
    assert!((0.8..1.25).contains(&ratio), "outline distances {fits:?}");
}
