//! Laterality in the tracker: the image's halves mapped onto the person's
//! sides through the tracked placement, and the balance each take of each
//! primitive shows through the tracker's camera.

use super::decode_turned;
use super::placement::{self, Placement, RootChannels};
use crate::activity::laterality::{self, Laterality};
use crate::activity::phase::Sides;
use crate::activity::reach;
use crate::body::{BodyModel, JointRole, Side, joint_role};
use crate::bvh::Skeleton;
use crate::camera::Camera;
use crate::error::Result;
use crate::imgproc::Mask;
use crate::kinematics::{Pose, forward_kinematics_into};
use crate::primitives::Primitive;
use crate::render::Renderer;
use glam::DVec3;

/// Cosine between the person's side-to-side axis and the image's rows
/// below which the image's halves do not tell the person's sides (seen from
/// more than 60 degrees off the front or back).
const MIN_SIDE_COSINE: f64 = 0.5;

/// The silhouette's change `change` on the person's sides (side `a` of
/// `sides` first), with `pose` the placed pose seen through `camera`;
/// `None` when the camera sees the person too nearly from the side.
fn person_sides(
    camera: &Camera,
    pose: &Pose,
    sides: &Sides,
    change: laterality::SideChange,
) -> Option<(f64, f64)> {
    let centre = |joints: &[usize]| {
        let n = joints.len().max(1) as f64;
        joints
            .iter()
            .filter_map(|&j| pose.positions.get(j))
            .fold(DVec3::ZERO, |s, p| s + *p)
            / n
    };
    if sides.a.is_empty() || sides.b.is_empty() {
        return None;
    }
    let across = camera.to_camera(centre(&sides.a)) - camera.to_camera(centre(&sides.b));
    let length = across.length();
    if length.is_nan() || length <= 0.0 {
        return None;
    }
    let cosine = across.x / length;
    if cosine >= MIN_SIDE_COSINE {
        Some((change.right, change.left))
    } else if cosine <= -MIN_SIDE_COSINE {
        Some((change.left, change.right))
    } else {
        None
    }
}

/// The balance of the silhouette's change `change` between the person's
/// sides (side `a` of `sides` positive), with `pose` the placed pose seen
/// through `camera`; NaN when the camera sees the person too nearly from
/// the side, or too little changed.
pub(super) fn person_balance(
    camera: &Camera,
    pose: &Pose,
    sides: &Sides,
    change: laterality::SideChange,
    min_change: f64,
) -> f64 {
    match person_sides(camera, pose, sides, change) {
        Some((a, b)) => laterality::balance(a, b, min_change),
        None => f64::NAN,
    }
}

/// 1 when side `a` of `sides` is the person's right by the joints' names
/// ([`crate::body::joint_role`]), -1 when it is their left, NaN when the
/// names do not tell: turns a balance with side `a` positive into one with
/// the person's right positive.
pub(super) fn right_sign(skeleton: &Skeleton, sides: &Sides) -> f64 {
    let count = |joints: &[usize], want: Side| {
        joints
            .iter()
            .filter(|&&j| {
                skeleton.joints.get(j).is_some_and(
                    |joint| matches!(joint_role(&joint.name), JointRole::Part(_, s) if s == want),
                )
            })
            .count()
    };
    let right = count(&sides.a, Side::Right) + count(&sides.b, Side::Left);
    let left = count(&sides.a, Side::Left) + count(&sides.b, Side::Right);
    match right.cmp(&left) {
        std::cmp::Ordering::Greater => 1.0,
        std::cmp::Ordering::Less => -1.0,
        std::cmp::Ordering::Equal => f64::NAN,
    }
}

/// Points of each take a primitive was learned from rendered to find the
/// laterality it shows.
const BALANCE_SAMPLES: usize = 16;

/// What a tracker sees its primitives through.
pub(super) struct SeenBy<'a> {
    pub(super) skeleton: &'a Skeleton,
    pub(super) root: &'a RootChannels,
    pub(super) body: &'a BodyModel,
    pub(super) camera: &'a Camera,
}

/// What a tracker's camera shows of its primitives' takes.
#[derive(Debug, Clone, Default)]
pub(super) struct TakesSeen {
    /// Per primitive, the laterality balance of each take facing the camera.
    pub(super) balances: Vec<Vec<f64>>,
    /// Per primitive, the cells each of its takes reaches from each view
    /// ([`reach::reach`]), the same reach kept once; empty when not asked
    /// for.
    pub(super) reaches: Vec<Vec<Vec<bool>>>,
}

impl SeenBy<'_> {
    /// What each take of each primitive shows through this camera: the
    /// take's points decoded, turned to face the camera at the point it
    /// looks at (and, for the reach, to each of [`reach::VIEWS`] headings
    /// from there), rendered, and their silhouettes' change measured as a
    /// tracked sequence's is ([`laterality::Laterality`], over a window
    /// holding the whole take), over [`BALANCE_SAMPLES`] points spread
    /// over the take's trajectories. The balance is summed per side; the
    /// reach takes every cell any take changed. The same measure on both
    /// sides of the comparison: how much of a raised arm the silhouette
    /// shows, and how much the rest of the body changes with it, depend on
    /// the camera and the body, not only on the joints.
    pub(super) fn takes(
        &self,
        primitives: &[&Primitive],
        offsets: &[f64],
        sides: &Sides,
        with_reach: bool,
    ) -> Result<TakesSeen> {
        let views = if with_reach { reach::VIEWS } else { 1 };
        // One render per (primitive, take, view), shared out over the
        // threads: thousands of renders for a large set. Each is computed
        // alone, so the result does not depend on the threads.
        let mut jobs = Vec::new();
        for (k, p) in primitives.iter().enumerate() {
            let mut starts = Vec::with_capacity(p.num_trajectories() + 1);
            starts.push(0);
            for t in 0..p.num_trajectories() {
                starts.push(starts[t] + p.trajectory_len(t));
            }
            for take in p.takes() {
                for v in 0..views {
                    jobs.push((k, starts[take.start]..starts[take.end], v));
                }
            }
        }
        let (w, h) = (self.camera.width(), self.camera.height());
        let seen_jobs = crate::parallel::par_map(&jobs, |(k, points, v)| {
            let (mut renderer, mut mask) = (Renderer::new(), Mask::new(w, h));
            let mut render = TakeRender {
                p: primitives[*k],
                turn: offsets.get(*k).copied().unwrap_or(0.0),
                view: reach::view_angle(*v),
                renderer: &mut renderer,
                mask: &mut mask,
            };
            self.take_change(&mut render, points.clone(), sides)
        })?;
        let mut seen = TakesSeen::default();
        for k in 0..primitives.len() {
            let mine = jobs.iter().zip(&seen_jobs).filter(|((j, _, _), _)| *j == k);
            let balances = mine.clone().filter(|((_, _, v), _)| *v == 0);
            seen.balances.push(balances.map(|(_, (b, _))| *b).collect());
            if with_reach {
                let mut maps: Vec<Vec<bool>> = Vec::new();
                for m in mine.map(|(_, (_, cells))| reach::reach(cells)) {
                    if !maps.contains(&m) {
                        maps.push(m);
                    }
                }
                seen.reaches.push(maps);
            }
        }
        Ok(seen)
    }

    /// The balance between `sides` and the change per grid cell of the
    /// take's `points` of `render`'s primitive.
    fn take_change(
        &self,
        render: &mut TakeRender<'_, '_>,
        points: std::ops::Range<usize>,
        sides: &Sides,
    ) -> Result<(f64, Vec<f64>)> {
        let p = render.p;
        let up = self.root.up().unit();
        let look = DVec3::from(self.camera.spec().look_at);
        let mut frame = vec![0.0; self.skeleton.num_channels()];
        let mut pose = Pose::default();
        let step = points.len().div_ceil(BALANCE_SAMPLES).max(1);
        let mut lat = Laterality::new(BALANCE_SAMPLES);
        let mut placement: Option<Placement> = None;
        let mut height = f64::NAN;
        let (mut a, mut b) = (0.0, 0.0);
        for i in points.step_by(step) {
            decode_turned(p, self.root, render.turn, p.point(i), &mut frame);
            let place = *placement.get_or_insert_with(|| {
                forward_kinematics_into(self.skeleton, &frame, &mut pose);
                let facing = crate::body::facing(self.skeleton, &pose, up).unwrap_or(DVec3::Z);
                let at = self.root.position(&frame);
                Placement {
                    position: look - up * look.dot(up) + up * at.dot(up),
                    heading: placement::signed_angle(facing, self.camera.position() - look, up)
                        + render.view,
                }
            });
            self.root.apply(&place, &mut frame);
            forward_kinematics_into(self.skeleton, &frame, &mut pose);
            render
                .renderer
                .render_into(self.body, &pose, self.camera, render.mask)?;
            if height.is_nan() {
                height = placement::moments(render.mask)
                    .map_or(f64::NAN, |m| (m.rows.1 - m.rows.0) as f64);
            }
            if let Some((x, y)) = lat
                .push(render.mask, height)
                .and_then(|c| person_sides(self.camera, &pose, sides, c))
            {
                a += x;
                b += y;
            }
        }
        let mut cells = Vec::new();
        lat.pooled_change(reach::POOL, &mut cells);
        Ok((laterality::balance(a, b, 0.0), cells))
    }
}

/// One take's render: its primitive, the turn its decoded poses get, the
/// heading it is seen at (radians from facing the camera), and the buffers.
struct TakeRender<'p, 'b> {
    p: &'p Primitive,
    turn: f64,
    view: f64,
    renderer: &'b mut Renderer,
    mask: &'b mut Mask,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::standard_figure;

    #[test]
    fn the_right_side_is_found_by_the_joints_names() {
        let fig = standard_figure().unwrap();
        let of = |suffix: &str| -> Vec<usize> {
            (0..fig.skeleton.joints.len())
                .filter(|&j| fig.skeleton.joints[j].name.ends_with(suffix))
                .collect()
        };
        let (left, right) = (of("_L"), of("_R"));
        assert!(!left.is_empty() && !right.is_empty());
        let sides = |a: &[usize], b: &[usize]| Sides {
            a: a.to_vec(),
            b: b.to_vec(),
        };
        assert_eq!(right_sign(&fig.skeleton, &sides(&right, &left)), 1.0);
        assert_eq!(right_sign(&fig.skeleton, &sides(&left, &right)), -1.0);
        assert!(right_sign(&fig.skeleton, &sides(&[], &[])).is_nan());
    }
}
