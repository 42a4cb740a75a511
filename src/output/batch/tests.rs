use super::*;

fn write(path: &Path, text: &str) {
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p).unwrap();
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn a_manifest_resolves_paths_from_its_folder_and_keeps_presets() {
    let d = tempfile::tempdir().unwrap();
    let m = d.path().join("m/list.csv");
    write(
        &m,
        "video,background,camera\na.mp4,,\n/abs/b.mp4, bg.png ,side\n\"c, d.mp4\",,cam.json\n",
    );
    let items = read_manifest(&m).unwrap();
    let base = d.path().join("m");
    assert_eq!(
        items,
        vec![
            BatchItem::new(base.join("a.mp4")),
            BatchItem {
                video: PathBuf::from("/abs/b.mp4"),
                background: Some(base.join("bg.png")),
                camera: Some("side".into()),
            },
            BatchItem {
                video: base.join("c, d.mp4"),
                background: None,
                camera: Some(base.join("cam.json").display().to_string()),
            },
        ]
    );
    // Only the video column is required.
    write(&m, "video\nx.avi\n");
    assert_eq!(
        read_manifest(&m).unwrap(),
        vec![BatchItem::new(base.join("x.avi"))]
    );
}

#[test]
fn a_bad_manifest_names_the_file_line_and_column() {
    let d = tempfile::tempdir().unwrap();
    let m = d.path().join("list.csv");
    let err = |text: &str| {
        write(&m, text);
        read_manifest(&m).unwrap_err().to_string()
    };
    let e = err("video,backgound\na.mp4,b.png\n");
    assert!(
        e.contains("list.csv") && e.contains("line 1") && e.contains("backgound"),
        "{e}"
    );
    let e = err("camera\nside\n");
    assert!(e.contains("no column named \"video\""), "{e}");
    let e = err("video,camera\na.mp4,side\n,front\n");
    assert!(e.contains("line 3") && e.contains("no video"), "{e}");
    let e = err("video,camera\na.mp4,side,extra\n");
    assert!(e.contains("list.csv") && e.contains("line 2"), "{e}");
    let e = err("video\n");
    assert!(e.contains("no videos"), "{e}");
    let missing = read_manifest(&d.path().join("none.csv")).unwrap_err();
    assert!(missing.is_not_found(), "{missing}");
}

#[test]
fn videos_that_would_share_a_folder_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let e = plan(
        &out,
        vec![BatchItem::new("a/take.mp4"), BatchItem::new("b/take.avi")],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("a/take.mp4") && e.contains("b/take.avi"), "{e}");
    assert!(!out.exists(), "refused before making anything");
}

#[test]
fn only_an_empty_folder_or_an_earlier_batch_is_written_into() {
    let d = tempfile::tempdir().unwrap();
    let other = d.path().join("other");
    write(&other.join("notes.txt"), "mine");
    let e = plan(&other, vec![BatchItem::new("v.mp4")]).unwrap_err();
    assert!(e.to_string().contains("not an earlier batch"), "{e}");
    let out = d.path().join("out");
    let p = plan(&out, vec![BatchItem::new("v.mp4")]).unwrap();
    assert!(!p.entries[0].done);
    // Resumed: the folder is now a batch's.
    plan(&out, vec![BatchItem::new("v.mp4")]).unwrap();
}

/// A tracker folder as `track` leaves it, committed through the same
/// staging as a real run.
fn fake_track_output(dir: &Path, lines: &[&str], tracking_s: f64) {
    let staged = crate::fsio::AtomicDir::create(dir, "track", true).unwrap();
    write(
        &staged.path().join("frames.jsonl"),
        &(lines.join("\n") + "\n"),
    );
    write(&staged.path().join("motion.bvh"), "HIERARCHY\n");
    write(
        &staged.path().join("run.json"),
        &format!("{{\"tracking_s\": {tracking_s}}}"),
    );
    staged.commit().unwrap();
}

#[test]
fn done_means_every_listed_file_is_there_and_the_summary_reads_them() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let items = vec![
        BatchItem::new("x/one.mp4"),
        BatchItem::new("x/two.mp4"),
        BatchItem::new("x/three.mp4"),
    ];
    let p = plan(&out, items.clone()).unwrap();
    assert!(p.entries.iter().all(|e| !e.done));
    fake_track_output(
        &out.join("one"),
        &[
            r#"{"frame": 0, "activity": null, "activity_offline": null}"#,
            r#"{"frame": 1, "activity": "wave", "activity_offline": "raise", "joints": {}}"#,
            r#"{"frame": 2, "activity": "wave", "activity_offline": "wave", "joints": {}}"#,
            r#"{"frame": 3, "activity": "raise", "activity_offline": "wave", "joints": {}}"#,
        ],
        2.0,
    );
    fake_track_output(&out.join("two"), &[r#"{"frame": 0}"#], 1.0);
    // A listed file gone: not done.
    std::fs::remove_file(out.join("two/motion.bvh")).unwrap();
    let p = plan(&out, items).unwrap();
    assert_eq!(
        p.entries.iter().map(|e| e.done).collect::<Vec<_>>(),
        [true, false, false]
    );
    let failures = HashMap::from([("three".to_string(), "bad frame".to_string())]);
    let s = write_summary(&p, &failures).unwrap();
    assert_eq!((s.done, s.failed, s.pending), (1, 1, 1));
    let one = &s.videos[0];
    assert_eq!(one.status, "done");
    assert_eq!(one.frames, Some(4));
    assert_eq!(one.person_frames, Some(3));
    assert_eq!(one.fps, Some(2.0));
    assert_eq!(
        one.activity_counts,
        BTreeMap::from([("raise".into(), 1), ("wave".into(), 2)])
    );
    assert_eq!(
        one.activity_offline_counts,
        BTreeMap::from([("raise".into(), 1), ("wave".into(), 2)])
    );
    assert_eq!(s.videos[1].status, "pending");
    assert_eq!(s.videos[2].status, "failed");
    assert_eq!(s.videos[2].error.as_deref(), Some("bad frame"));
    let text = std::fs::read_to_string(out.join(SUMMARY_FILE)).unwrap();
    let back: BatchSummary = serde_json::from_str(&text).unwrap();
    assert_eq!(back, s);
}

#[test]
fn the_kept_summary_equals_one_read_afresh_after_each_video() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let items: Vec<BatchItem> = ["a", "b", "c"]
        .iter()
        .map(|n| BatchItem::new(format!("x/{n}.mp4")))
        .collect();
    let p = plan(&out, items).unwrap();
    fake_track_output(
        &out.join("a"),
        &[r#"{"frame": 0, "activity": "wave"}"#],
        1.0,
    );
    let mut failures = HashMap::new();
    let mut kept = SummaryWriter::new(&p, &failures).unwrap();
    assert_eq!(kept.write().unwrap(), write_summary(&p, &failures).unwrap());
    // b is tracked, c fails: each update reads that video's folder alone.
    fake_track_output(
        &out.join("b"),
        &[r#"{"frame": 0, "activity": "raise", "joints": {}}"#],
        2.0,
    );
    kept.update(1, &failures).unwrap();
    let s = kept.write().unwrap();
    assert_eq!((s.done, s.failed, s.pending), (2, 0, 1));
    assert_eq!(s, write_summary(&p, &failures).unwrap());
    failures.insert("c".to_string(), "no frames".to_string());
    kept.update(2, &failures).unwrap();
    let s = kept.write().unwrap();
    assert_eq!((s.done, s.failed, s.pending), (2, 1, 0));
    assert_eq!(s, write_summary(&p, &failures).unwrap());
    let text = std::fs::read_to_string(out.join(SUMMARY_FILE)).unwrap();
    assert_eq!(serde_json::from_str::<BatchSummary>(&text).unwrap(), s);
    assert!(kept.update(3, &failures).is_err());
}
