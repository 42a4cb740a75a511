#![doc = include_str!("../README.md")]
//!
//! # The library
//!
//! Tracks a person's 3-D pose from a single camera and recognizes their
//! activity, with motion primitives learned from motion capture.
//!
//! Learn primitives, render a take the primitives never saw, track it and
//! print the activity:
//!
//! ```
//! use primtrack::fixtures::parametric::{self, Activity};
//! use primtrack::{BodyModel, Mask, PrimitiveSet, Tracker, TrackerConfig};
//!
//! let activities = [Activity::WaveLeftHand, Activity::RaiseArms];
//! let takes = parametric::learning_takes(&activities, 2, 3.0, 7)?;
//! let set: PrimitiveSet = primtrack::primitives::learn_set(&takes, &Default::default())?;
//!
//! let skeleton = set.skeleton().expect("a learned set has a skeleton").clone();
//! let body = BodyModel::new(&skeleton);
//! let camera = primtrack::tracker::preset_camera(
//!     &set,
//!     &body,
//!     primtrack::camera::Preset::Front,
//!     primtrack::camera::View::default(),
//!     (160, 120),
//! )?;
//! let mut config = TrackerConfig::default();
//! config.filter.particles = 30;
//! let mut tracker = Tracker::new(set, body.clone(), camera.clone(), config)?;
//!
//! // A new take of raise-arms, as a camera would see it.
//! let test = parametric::take(Activity::RaiseArms, 99, 1.5, 7)?;
//! let mut renderer = primtrack::render::Renderer::new();
//! let mut mask = Mask::new(160, 120);
//! let mut last = None;
//! for frame in test.motion.frames() {
//!     let pose = primtrack::kinematics::forward_kinematics(&skeleton, frame);
//!     renderer.render_into(&body, &pose, &camera, &mut mask)?;
//!     let t = tracker.process(Some(&mask))?;
//!     last = t.activity.activity.map(|k| tracker.activities()[k].clone());
//! }
//! println!("activity: {last:?}");
//! assert_eq!(last.as_deref(), Some("raise-arms"));
//! # Ok::<(), primtrack::Error>(())
//! ```
//!
//! ## How data flows
//!
//! - [`bvh`] reads and writes motion capture; [`kinematics`] turns a frame of
//!   channel values into joint positions; [`angles`] turns frames into the
//!   joint-angle vectors that primitives are learned from.
//! - [`primitives`] learns, stores and queries motion primitives (SVD latent
//!   spaces of joint-angle trajectories); [`math`] holds the rotation helpers.
//! - [`output`] holds the shared JSON-lines format for joint positions.
//! - [`fixtures`] generates inputs of its own: motion capture
//!   ([`parametric`]: built-in skeleton and activities), frames with known
//!   silhouettes and benchmark scenes, so everything runs without a data
//!   set; the pipeline itself imports nothing from it.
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
//!   scores it in the tracker's inner loop; [`synth`] builds synthetic sequences with ground truth.
//! - [`likelihood`] scores a rendered silhouette against the observed one
//!   (chamfer distance-transform likelihood and xor overlap).
//! - [`particle`] runs a bank of particle filters, one per motion primitive,
//!   in each primitive's latent space (bending-cone motion, resampling).
//! - [`activity`] turns the filters' likelihoods and progress into a
//!   recognized activity per frame, by two methods.
//! - [`tracker`] puts them together: silhouettes in, pose and activity out;
//!   [`smoothing`] gives the offline joints, each frame averaged with its
//!   neighbours once the sequence has ended.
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
pub mod fixtures;
pub mod fsio;
pub mod imgproc;
pub mod isa;
pub mod kinematics;
pub mod likelihood;
pub mod math;
#[cfg(feature = "options")]
pub mod options;
pub mod output;
pub mod parallel;
pub mod particle;
#[cfg(feature = "plot")]
pub mod plot;
pub mod primitives;
pub mod render;
pub mod retarget;
pub mod rng;
pub mod smoothing;
pub mod synth;
pub mod tracker;
pub mod video;

// The fixtures' first homes, which tests and benchmarks name.
pub use fixtures::{parametric, scene};

pub use body::BodyModel;
pub use camera::Camera;
pub use error::{Error, Result};
pub use extract::SilhouetteSource;
pub use imgproc::Mask;
pub use primitives::PrimitiveSet;
pub use tracker::{Tracker, TrackerConfig};
