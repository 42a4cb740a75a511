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
//! - [`output`] holds the shared JSON-lines format for joint positions.
//! - [`rng`] derives reproducible random streams from one user seed.
//! - [`imgproc`] holds the image types: RGB frames and binary masks.
//! - [`fsio`] writes files atomically, so failures never leave half a file.
//! - [`particle`] runs a bank of particle filters, one per motion primitive,
//!   in each primitive's latent space (bending-cone motion, resampling).
//! - [`activity`] turns the filters' likelihoods and progress into a
//!   recognized activity per frame, by two methods.
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod activity;
pub mod angles;
pub mod bvh;
pub mod datasets;
pub mod error;
pub mod fsio;
pub mod imgproc;
pub mod kinematics;
pub mod output;
pub mod particle;
pub mod rng;

pub use error::{Error, Result};
