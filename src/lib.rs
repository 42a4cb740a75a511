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
//! - [`fsio`] writes files atomically, so failures never leave half a file.
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod angles;
pub mod bvh;
pub mod datasets;
pub mod error;
pub mod fsio;
pub mod imgproc;
pub mod kinematics;
pub mod math;
pub mod output;
pub mod parametric;
pub mod primitives;
pub mod rng;

pub use error::{Error, Result};
