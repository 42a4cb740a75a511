//! The BVH parser on arbitrary bytes: it returns a `Bvh` or an error, never
//! panics, overflows its stack or allocates beyond the input. What parses is
//! also written back and parsed again, since `track` writes what `learn` read.
//!
//! `cargo +nightly fuzz run bvh_parse fuzz/corpus/bvh_parse`

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(b) = primtrack::bvh::parse(data, "fuzz.bvh") {
        let text = primtrack::bvh::to_string(&b);
        let back = primtrack::bvh::parse(text.as_bytes(), "written.bvh")
            .unwrap_or_else(|e| panic!("a parsed file written back does not parse: {e}"));
        assert_eq!(back.skeleton, b.skeleton);
        assert_eq!(back.motion.num_frames(), b.motion.num_frames());
    }
});
