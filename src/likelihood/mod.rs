//! How well a rendered silhouette explains the observed one.
//!
//! The tracker renders a silhouette S for each hypothesis pose and compares it
//! with the silhouette I extracted from the camera frame. [`exact`] holds the
//! reference scores of the original design:
//!
//! - the chamfer likelihood L = 1 / (dot(I, DT(S)) + dot(DT(I), S) + eps),
//!   where DT is a distance transform ([`crate::imgproc::distance`]): every
//!   observed pixel pays its distance to the rendered silhouette and every
//!   rendered pixel its distance to the observed one;
//! - the cheaper overlap comparison sum(I xor S) of the original positioning
//!   system.
//!
//! An [`Observation`] holds I and DT(I), computed once per frame, and scores
//! any number of rendered masks; a [`Workspace`] per thread holds the scratch
//! for DT(S), so scoring allocates nothing after the first call.
//!
//! ```
//! use primtrack::imgproc::Mask;
//! use primtrack::imgproc::distance::Metric;
//! use primtrack::likelihood::{Observation, Workspace};
//!
//! let square = |x0: usize| {
//!     let mut m = Mask::new(32, 16);
//!     for y in 4..12 {
//!         for x in x0..x0 + 8 {
//!             m.set(x, y, 1);
//!         }
//!     }
//!     m
//! };
//! let obs = Observation::new(&square(10), Metric::CityBlock)?;
//! let mut ws = Workspace::new();
//! let near = obs.likelihood(&square(11), &mut ws)?;
//! let far = obs.likelihood(&square(16), &mut ws)?;
//! assert!(near > far);
//! assert_eq!(obs.likelihood(&square(10), &mut ws)?, 1.0); // 1 / eps
//! assert_eq!(obs.xor_count(&square(11))?, 16);
//! # Ok::<(), primtrack::Error>(())
//! ```

pub mod exact;
pub mod fast;

pub use exact::{DEFAULT_EPS, Observation, Workspace};
