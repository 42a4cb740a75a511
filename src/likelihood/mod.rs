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

pub mod exact;
pub mod fast;

pub use exact::{DEFAULT_EPS, Observation, Workspace};
