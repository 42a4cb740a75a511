//! The instruction set the hot loops run on, chosen at run time.
//!
//! The renderer's rasterizer and the fast likelihood are compiled twice on
//! x86-64: for the baseline every x86-64 CPU has (SSE2), and for AVX2, whose
//! three-operand instructions drop most register copies and whose vectors
//! are wider. Both copies come from the same source, so they perform the
//! same IEEE operations in the same order (Rust never fuses a multiply and
//! an add unasked) and give bit-identical results; the tests compare them.
//! Other targets run the portable copy.
//!
//! `PRIMTRACK_ISA=baseline` in the environment keeps a CPU with AVX2 on the
//! baseline copy, to compare the two.

/// The environment variable that can keep a CPU on the baseline copy.
pub const ENV: &str = "PRIMTRACK_ISA";

/// Whether the AVX2 copies run here: the CPU has AVX2 (the standard
/// library detects it once) and [`ENV`] does not say `baseline`.
#[inline]
pub fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static BASELINE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        std::arch::is_x86_feature_detected!("avx2")
            && !*BASELINE.get_or_init(|| std::env::var_os(ENV).is_some_and(|v| v == "baseline"))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The name of the copy that runs here: `"avx2"` or `"baseline"`.
pub fn name() -> &'static str {
    if avx2() { "avx2" } else { "baseline" }
}
