//! Bad BVH input gives an error naming the line and what was expected, never
//! a panic; arbitrary bytes never panic the parser.

use primtrack::{Error, bvh};
use proptest::prelude::*;

const GOOD: &str = "HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Chest
\t{
\t\tOFFSET 0 10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 5 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.04
0 90 0 10 20 30 1 2 3
0.5 91 0 11 21 31 1e1 -2.5E-1 +3
";

/// Parses `text` and returns (line, message) of the expected error.
fn err(text: &str) -> (usize, String) {
    match bvh::parse(text.as_bytes(), "t.bvh") {
        Ok(_) => panic!("parsed without error:\n{text}"),
        Err(Error::BvhParse {
            source_name,
            line,
            message,
            ..
        }) => {
            assert_eq!(source_name, "t.bvh");
            (line, message)
        }
        Err(e) => panic!("unexpected error kind: {e}"),
    }
}

fn assert_err(text: &str, line: usize, needle: &str) {
    let (l, m) = err(text);
    assert!(
        m.contains(needle),
        "message {m:?} does not mention {needle:?}"
    );
    assert_eq!(l, line, "wrong line for {m:?}");
}

#[test]
fn good_fixture_parses_with_crlf_and_exponents() {
    let b = bvh::parse(GOOD.as_bytes(), "t.bvh").unwrap();
    assert_eq!(b.skeleton.joints.len(), 2);
    assert_eq!(b.motion.num_frames(), 2);
    let f1 = b.motion.frame(1);
    assert_eq!(f1[6], 10.0f64.to_radians());
    assert_eq!(f1[7], (-0.25f64).to_radians());
    assert_eq!(f1[8], 3.0f64.to_radians());
    let crlf = GOOD.replace('\n', "\r\n");
    let c = bvh::parse(crlf.as_bytes(), "t.bvh").unwrap();
    assert_eq!(c, b);
    let spaced = GOOD.replace("0.5 91", "0.5\t\t 91\n\n");
    assert_eq!(bvh::parse(spaced.as_bytes(), "t.bvh").unwrap(), b);
}

#[test]
fn empty_file() {
    assert_err("", 1, "expected 'HIERARCHY'");
    assert_err(" \n\n \n", 4, "unexpected end of file");
}

#[test]
fn binary_file() {
    let mut bytes = vec![0x7f, b'E', b'L', b'F', 0, 0, 1, 2];
    bytes.extend_from_slice(GOOD.as_bytes());
    let e = bvh::parse(&bytes, "t.bvh").unwrap_err().to_string();
    assert!(e.contains("binary"), "{e}");
    let garbage: Vec<u8> = (0..200u8).map(|i| i.wrapping_mul(37) | 0x80).collect();
    assert!(bvh::parse(&garbage, "t.bvh").is_err());
}

#[test]
fn missing_hierarchy_keyword() {
    assert_err(
        &GOOD.replacen("HIERARCHY\n", "", 1),
        1,
        "expected 'HIERARCHY'",
    );
}

#[test]
fn truncated_in_hierarchy() {
    let cut = &GOOD[..GOOD.find("\tJOINT").unwrap()];
    let lines = cut.lines().count();
    assert_err(cut, lines + 1, "unexpected end of file");
}

#[test]
fn missing_closing_brace() {
    let t = GOOD.replacen("\t}\n}\nMOTION", "\t}\nMOTION", 1);
    assert_err(&t, 15, "found 'MOTION'");
}

#[test]
fn extra_closing_brace() {
    let t = GOOD.replacen("}\nMOTION", "}\n}\nMOTION", 1);
    assert_err(&t, 16, "one '}' too many");
}

#[test]
fn wrong_channel_count() {
    // Declares 6 channels but lists 3: the next keyword is not a channel.
    let t = GOOD.replacen("CHANNELS 3 Zrotation", "CHANNELS 6 Zrotation", 1);
    assert_err(&t, 10, "expected channel name 4 of 6");
    let t = GOOD.replacen("CHANNELS 3", "CHANNELS 7", 1);
    assert_err(&t, 9, "more than 6");
    let t = GOOD.replacen("CHANNELS 3", "CHANNELS three", 1);
    assert_err(&t, 9, "expected a channel count");
}

#[test]
fn unknown_or_repeated_channel() {
    let t = GOOD.replacen(
        "Zrotation Xrotation Yrotation\n\t\tEnd",
        "Zrotation Wrotation Yrotation\n\t\tEnd",
        1,
    );
    assert_err(&t, 9, "found 'Wrotation'");
    let t = GOOD.replacen(
        "Zrotation Xrotation Yrotation\n\t\tEnd",
        "Zrotation Zrotation Yrotation\n\t\tEnd",
        1,
    );
    assert_err(&t, 9, "listed twice");
}

#[test]
fn non_number_in_offset() {
    let t = GOOD.replacen("OFFSET 0 10 0", "OFFSET 0 ten 0", 1);
    assert_err(&t, 8, "expected an OFFSET y value, found 'ten'");
}

#[test]
fn fewer_values_than_frames_times_channels() {
    let t = GOOD.replacen(" 1e1 -2.5E-1 +3", "", 1);
    assert_err(&t, 21, "needs 18 values, found 15");
    let t = GOOD.replacen("Frames: 2", "Frames: 3", 1);
    assert_err(&t, 21, "needs 27 values, found 18");
}

#[test]
fn more_values_than_frames_times_channels() {
    let t = GOOD.replacen("Frames: 2", "Frames: 1", 1);
    assert_err(&t, 20, "after the last of 1 frames");
}

#[test]
fn non_number_in_motion() {
    let t = GOOD.replacen("0.5 91", "0.5 9x1", 1);
    assert_err(
        &t,
        20,
        "expected a number (frame 1, channel 1), found '9x1'",
    );
    let t = GOOD.replacen("0.5 91", "0.5 nan", 1);
    assert_err(&t, 20, "found 'nan'");
    let t = GOOD.replacen("0.5 91", "0.5 1e999", 1);
    assert_err(&t, 20, "found '1e999'");
}

#[test]
fn negative_or_bad_frame_count() {
    assert_err(
        &GOOD.replacen("Frames: 2", "Frames: -2", 1),
        17,
        "must not be negative",
    );
    assert_err(
        &GOOD.replacen("Frames: 2", "Frames: two", 1),
        17,
        "expected a frame count",
    );
    assert_err(
        &GOOD.replacen("Frames: 2", "Frame: 2", 1),
        17,
        "expected 'Frames:'",
    );
}

#[test]
fn huge_frame_count_does_not_exhaust_memory() {
    let t = GOOD.replacen("Frames: 2", "Frames: 99999999999999", 1);
    let (_, m) = err(&t);
    assert!(m.contains("unexpected end of file"), "{m}");
    let t = GOOD.replacen("Frames: 2", "Frames: 999999999999999999999999", 1);
    assert_err(&t, 17, "expected a frame count");
}

#[test]
fn missing_frame_time() {
    let t = GOOD.replacen("Frame Time: 0.04\n", "", 1);
    assert_err(&t, 18, "expected 'Frame'");
    let t = GOOD.replacen("Frame Time: 0.04", "Frame Time: -1", 1);
    assert_err(&t, 18, "frame time '-1' s is outside");
    let t = GOOD.replacen("Frame Time: 0.04", "Frame Time: fast", 1);
    assert_err(&t, 18, "expected a frame time");
}

/// Issue 16: a `Frame Time` of 1e-20 later made `learn` index out of
/// bounds; zero, negative and absurd frame times are refused where they are.
#[test]
fn frame_time_out_of_range_issue_16() {
    for bad in ["1e-20", "0", "0.0", "-0.04", "1e-7", "1e9"] {
        let t = GOOD.replacen("Frame Time: 0.04", &format!("Frame Time: {bad}"), 1);
        assert_err(&t, 18, "frame time");
    }
    for good in ["1e-6", "0.0333333", "86400"] {
        let t = GOOD.replacen("Frame Time: 0.04", &format!("Frame Time: {good}"), 1);
        let b = bvh::parse(t.as_bytes(), "t.bvh").unwrap();
        assert_eq!(b.motion.frame_time, good.parse::<f64>().unwrap());
    }
}

/// Issue 16: finite but absurd values (1e200 positions) used to fail much
/// later as "camera look_at equals its position"; they are refused with the
/// line and column of the value.
#[test]
fn absurd_values_are_refused_where_they_are_issue_16() {
    let t = GOOD.replacen("0.5 91 0", "0.5 1e200 0", 1);
    let e = bvh::parse(t.as_bytes(), "t.bvh").unwrap_err();
    let Error::BvhParse {
        line,
        column,
        message,
        ..
    } = e
    else {
        panic!("unexpected error kind: {e}");
    };
    assert_eq!((line, column), (20, 5));
    assert!(
        message.contains("1e200") && message.contains("frame 1, channel 1"),
        "{message}"
    );
    let t = GOOD.replacen("OFFSET 0 10 0", "OFFSET 0 -2e7 0", 1);
    assert_err(&t, 8, "OFFSET y value '-2e7'");
    // At the bound: accepted, and written back within it (the degrees ->
    // radians -> degrees round trip of 1e7 gives 10000000.000000002).
    let t = GOOD.replacen(
        "0.5 91 0 11",
        &format!("{} 91 0 {}", -bvh::MAX_ABS_VALUE, bvh::MAX_ABS_VALUE),
        1,
    );
    let b = bvh::parse(t.as_bytes(), "t.bvh").unwrap();
    let back = bvh::parse(bvh::to_string(&b).as_bytes(), "w").unwrap();
    assert_eq!(back.motion.frame(1)[0], -bvh::MAX_ABS_VALUE);
    assert!((back.motion.frame(1)[3].to_degrees() - bvh::MAX_ABS_VALUE).abs() < 1e-6);
}

/// A chain of `depth` joints, one rotation channel each, one frame.
fn chain(depth: usize) -> String {
    let mut t = String::from("HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n");
    for i in 1..depth {
        t.push_str(&format!(
            "JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n"
        ));
    }
    t.push_str("End Site\n{\nOFFSET 0 1 0\n}\n");
    t.push_str(&"}\n".repeat(depth));
    t.push_str(&format!(
        "MOTION\nFrames: 1\nFrame Time: 0.04\n{}\n",
        vec!["1"; depth].join(" ")
    ));
    t
}

/// Runs `f` on a thread with a 2 MB stack, as a program's worker threads
/// have: a recursion that fits only the 8 MB main thread fails here.
fn on_small_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap();
}

/// Issue 16: 12 000 nested JOINTs overflowed the stack (SIGABRT). Nesting
/// past the documented maximum is an error naming the line; at the maximum,
/// parsing, writing, forward kinematics and the body model all fit a 2 MB
/// stack.
#[test]
fn deep_nesting_is_refused_past_the_maximum_issue_16() {
    on_small_stack(|| {
        let deepest = chain(bvh::MAX_JOINT_DEPTH);
        let b = bvh::parse(deepest.as_bytes(), "deep.bvh").unwrap();
        assert_eq!(b.skeleton.joints.len(), bvh::MAX_JOINT_DEPTH);
        let back = bvh::parse(bvh::to_string(&b).as_bytes(), "w").unwrap();
        assert_eq!(back, b);
        let pose = primtrack::kinematics::forward_kinematics(&b.skeleton, b.motion.frame(0));
        assert_eq!(pose.positions.len(), bvh::MAX_JOINT_DEPTH);
        assert!(pose.positions.iter().all(|p| p.is_finite()));
        let body = primtrack::body::BodyModel::new(&b.skeleton);
        assert!(!body.bones.is_empty());
        // One level more: refused at the JOINT that goes too deep (joint i
        // opens on line 2 + 4 i).
        let past = chain(bvh::MAX_JOINT_DEPTH + 1);
        assert_err(
            &past,
            2 + 4 * bvh::MAX_JOINT_DEPTH,
            "nested deeper than 256",
        );
        let (line, m) = err(&chain(13_000));
        assert!(m.contains("nested deeper"), "{m}");
        assert_eq!(line, 2 + 4 * bvh::MAX_JOINT_DEPTH);
    });
}

/// A name the writer would put back as `JOINT Chest {` reads back as
/// another joint: refused (found by `fuzz/fuzz_targets/bvh_parse.rs`).
#[test]
fn joint_name_ending_in_a_brace() {
    let t = GOOD.replacen("JOINT Chest\n\t{", "JOINT Chest {{", 1);
    assert_err(&t, 6, "ends with '{'");
}

#[test]
fn missing_motion_block() {
    let t = &GOOD[..GOOD.find("MOTION").unwrap()];
    assert_err(t, 16, "expected 'MOTION'");
}

#[test]
fn duplicate_joint_name_and_missing_name() {
    let t = GOOD.replacen("JOINT Chest", "JOINT Hips", 1);
    assert_err(&t, 6, "duplicate joint name 'Hips'");
    let t = GOOD.replacen("JOINT Chest", "JOINT", 1);
    assert_err(&t, 6, "expected a joint name");
}

#[test]
fn two_roots_are_reported() {
    let root2 = "ROOT B\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xrotation Yrotation Zrotation\n}\n";
    let t = GOOD.replacen("MOTION", &format!("{root2}MOTION"), 1);
    assert_err(&t, 16, "several ROOTs");
}

#[test]
fn second_channels_line() {
    let t = GOOD.replacen(
        "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n",
        "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tCHANNELS 1 Xrotation\n",
        1,
    );
    assert_err(&t, 10, "second CHANNELS");
}

#[test]
fn brace_on_the_name_line_and_zero_frames_are_fine() {
    let t = GOOD.replacen("JOINT Chest\n\t{", "JOINT Chest {", 1);
    let b = bvh::parse(t.as_bytes(), "t.bvh").unwrap();
    assert_eq!(b.skeleton.joints[1].name, "Chest");
    let cut = &GOOD[..GOOD.find("Frames: 2").unwrap()];
    let t = format!("{cut}Frames: 0\nFrame Time: 0.04\n");
    let b = bvh::parse(t.as_bytes(), "t.bvh").unwrap();
    assert_eq!(b.motion.num_frames(), 0);
}

#[test]
fn missing_file_names_the_path() {
    let e = bvh::read("/nonexistent/dir/x.bvh").unwrap_err().to_string();
    assert!(e.contains("/nonexistent/dir/x.bvh"), "{e}");
}

#[test]
fn every_prefix_of_a_good_file_is_an_error_or_parses() {
    // Truncation anywhere: an error, never a panic.
    for cut in 0..GOOD.len() {
        let _ = bvh::parse(&GOOD.as_bytes()[..cut], "t.bvh");
    }
}

proptest! {
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let _ = bvh::parse(&bytes, "fuzz");
    }

    #[test]
    fn mutated_good_files_never_panic(
        edits in proptest::collection::vec((0usize..GOOD.len(), any::<u8>()), 1..8)
    ) {
        let mut bytes = GOOD.as_bytes().to_vec();
        for (pos, b) in edits {
            bytes[pos] = b;
        }
        let _ = bvh::parse(&bytes, "fuzz");
    }

    #[test]
    // Within the parser's bound: 1e5 radians is 5.7e6 degrees.
    fn written_files_read_back(values in proptest::collection::vec(-1e5f64..1e5, 18)) {
        let mut b = bvh::parse(GOOD.as_bytes(), "t.bvh").unwrap();
        b.motion.values.copy_from_slice(&values);
        let back = bvh::parse(bvh::to_string(&b).as_bytes(), "w").unwrap();
        prop_assert_eq!(&back.skeleton, &b.skeleton);
        for (x, y) in b.motion.values.iter().zip(&back.motion.values) {
            prop_assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0));
        }
    }
}
