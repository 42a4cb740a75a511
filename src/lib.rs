//! # primtrack
//!
//! Tracks a person's 3-D pose from a single camera and recognizes their
//! activity, with motion primitives learned from motion capture.
//!
//! ## How data flows
//!
//! - [`bvh`] reads and writes motion capture; [`kinematics`] turns a frame of
//!   channel values into joint positions; [`angles`] turns frames into the
//!   joint-angle vectors that primitives are learned from.
//! - [`primitives`] learns, stores and queries motion primitives (SVD latent
//!   spaces of joint-angle trajectories); [`math`] holds the rotation helpers.
//! - [`output`] holds the shared JSON-lines format for joint positions.
//! - [`parametric`] makes motion capture of its own (built-in skeleton and
//!   activities), so everything runs without a data set.
//! - [`rng`] derives reproducible random streams from one user seed.
//! - [`imgproc`] holds the image types: RGB frames and binary masks.
//! - [`video`] streams frames from video files (via `ffmpeg`) and image
//!   sequences; [`imgproc::foreground::Extractor`] turns them into
//!   silhouettes against an [`imgproc::background`] model; [`extract`]
//!   sets the two up for a clip and yields its masks.
//! - [`fsio`] writes files and folders atomically, so failures and signals
//!   never leave half a result;
//!   [`parallel`] spreads work over threads without changing its outcome.
//! - [`body`] covers a skeleton with capsules, [`camera`] projects them and
//!   [`render`] draws the silhouette a pose would cast; [`likelihood::fast`]
//!   scores it in the tracker's inner loop; [`scene`] sets up benchmarks;
//!   [`synth`] builds synthetic sequences with ground truth.
//! - [`likelihood`] scores a rendered silhouette against the observed one
//!   (chamfer distance-transform likelihood and xor overlap).
//! - [`particle`] runs a bank of particle filters, one per motion primitive,
//!   in each primitive's latent space (bending-cone motion, resampling).
//! - [`activity`] turns the filters' likelihoods and progress into a
//!   recognized activity per frame, by two methods.
//! - [`tracker`] puts them together: silhouettes in, pose and activity out.
//! - [`demo`] runs the whole job on generated motion and scores it.
//! - [`eval`] measures it: held-out takes under several conditions, the
//!   oracle (exhaustive search), particles against accuracy, real clips.
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod activity;
pub mod angles;
pub mod body;
pub mod bvh;
pub mod camera;
pub mod datasets;
pub mod demo;
pub mod error;
pub mod eval;
pub mod extract;
pub mod fsio;
pub mod imgproc;
pub mod kinematics;
pub mod likelihood;
pub mod math;
pub mod output;
pub mod parallel;
pub mod parametric;
pub mod particle;
pub mod primitives;
pub mod render;
pub mod rng;
pub mod scene;
pub mod synth;
pub mod tracker;
pub mod video;

pub use error::{Error, Result};
