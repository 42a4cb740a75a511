//! Rotation helpers shared by the primitives and the tracker: Euler angles in
//! any of the six BVH channel orders to and from rotation matrices, and the
//! heading (rotation about the vertical world axis) of a joint's rotation.
//!
//! Conventions match [`crate::kinematics::local_transform`]: for rotation
//! channels listed `A B C` the rotation is `R = R_A(a) * R_B(b) * R_C(c)`.
//! Angles are radians.

use crate::bvh::Channel;
use glam::{DMat3, DQuat, DVec3};
use std::f64::consts::{PI, TAU};

/// A world axis; used for the vertical ("up") direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis (vertical in most BVH files, Bandai's included).
    #[default]
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// Index of the axis (0 = x, 1 = y, 2 = z).
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// Unit vector along the axis.
    pub fn unit(self) -> DVec3 {
        match self {
            Axis::X => DVec3::X,
            Axis::Y => DVec3::Y,
            Axis::Z => DVec3::Z,
        }
    }

    /// Rotation by `angle` about the axis.
    pub fn rotation(self, angle: f64) -> DMat3 {
        match self {
            Axis::X => DMat3::from_rotation_x(angle),
            Axis::Y => DMat3::from_rotation_y(angle),
            Axis::Z => DMat3::from_rotation_z(angle),
        }
    }

    /// The axis's lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }

    /// Parses `x`, `y` or `z` (any case).
    pub fn from_name(name: &str) -> Option<Axis> {
        match name.to_ascii_lowercase().as_str() {
            "x" => Some(Axis::X),
            "y" => Some(Axis::Y),
            "z" => Some(Axis::Z),
            _ => None,
        }
    }
}

/// An Euler order: three distinct rotation axes, applied as
/// `R = R_{order[0]} * R_{order[1]} * R_{order[2]}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EulerOrder(pub [Axis; 3]);

impl EulerOrder {
    /// The order of a joint's rotation channels; `None` unless there are
    /// exactly three rotation channels about three different axes.
    pub fn from_channels(channels: &[Channel]) -> Option<EulerOrder> {
        let mut axes = channels
            .iter()
            .filter(|c| c.is_rotation())
            .map(|c| match c.axis() {
                0 => Axis::X,
                1 => Axis::Y,
                _ => Axis::Z,
            });
        let order = [axes.next()?, axes.next()?, axes.next()?];
        if axes.next().is_some()
            || order[0] == order[1]
            || order[1] == order[2]
            || order[0] == order[2]
        {
            return None;
        }
        Some(EulerOrder(order))
    }

    /// +1 when the axes are a cyclic (even) permutation of x y z, else -1.
    fn parity(self) -> f64 {
        let [i, j, _] = self.0.map(Axis::index);
        if (i + 1) % 3 == j { 1.0 } else { -1.0 }
    }
}

/// The rotation matrix of Euler angles `angles` (radians) in `order`.
pub fn euler_to_matrix(order: EulerOrder, angles: [f64; 3]) -> DMat3 {
    order.0[0].rotation(angles[0]) * order.0[1].rotation(angles[1]) * order.0[2].rotation(angles[2])
}

/// Euler angles in `order` of the rotation `m`: the first and last in
/// (-pi, pi], the middle one in [-pi/2, pi/2].
///
/// At gimbal lock (middle angle +-pi/2) only the sum or difference of the
/// outer angles is defined; the split returned still reproduces `m`. The
/// last angle is computed from the first, so the result reproduces `m` to
/// rounding error even next to gimbal lock.
pub fn matrix_to_euler(order: EulerOrder, m: DMat3) -> [f64; 3] {
    let [i, j, k] = order.0.map(Axis::index);
    let s = order.parity();
    // glam is column-major: element (row r, column c) is m.col(c)[r].
    let e = |r: usize, c: usize| m.col(c)[r];
    let a = f64::atan2(-s * e(j, k), e(k, k));
    // Undo the first rotation: what is left is R_j(b) * R_k(c).
    let rest = order.0[0].rotation(-a) * m;
    let f = |r: usize, c: usize| rest.col(c)[r];
    let c = f64::atan2(s * f(j, i), f(j, j));
    let b = f64::atan2(s * f(i, k), f(k, k));
    [a, b, c]
}

/// The Euler angles of `m` in `order` closest to `previous`: of the two
/// solutions, `(a, b, c)` and `(a + pi, pi - b, c + pi)`, each angle moved by
/// a multiple of 2*pi to within pi of `previous`, the one nearer `previous`.
///
/// Following a rotation over time this way gives continuous angles where the
/// principal solution of [`matrix_to_euler`] would jump (a middle angle
/// passing +-pi/2).
pub fn matrix_to_euler_near(order: EulerOrder, m: DMat3, previous: [f64; 3]) -> [f64; 3] {
    let [a, b, c] = matrix_to_euler(order, m);
    let candidates = [[a, b, c], [a + PI, PI - b, c + PI]];
    let mut best = candidates[0];
    let mut best_d = f64::INFINITY;
    for cand in candidates {
        let u = [0, 1, 2].map(|i| crate::angles::unwrap_angle(previous[i], cand[i]));
        let d: f64 = (0..3).map(|i| (u[i] - previous[i]).powi(2)).sum();
        if d < best_d {
            best_d = d;
            best = u;
        }
    }
    best
}

/// Heading of a rotation: the angle of its twist about the `up` axis
/// (swing-twist decomposition), in (-pi, pi].
///
/// It is equivariant: `heading(R_up(t) * m) = heading(m) + t` (mod 2*pi), so
/// removing it makes rotations that differ only by a turn about the vertical
/// equal. Undefined (returns 0) for a half turn about a horizontal axis.
pub fn heading(m: DMat3, up: Axis) -> f64 {
    let q = DQuat::from_mat3(&m);
    let v = DVec3::new(q.x, q.y, q.z).dot(up.unit());
    if v == 0.0 && q.w == 0.0 {
        return 0.0;
    }
    wrap_angle(2.0 * f64::atan2(v, q.w))
}

/// The horizontal part of `d`, turned about `up` by `-heading`: a
/// displacement in the frame of a figure of that heading, as its two
/// components along the horizontal axes (z and x for y up, x and y for z
/// up, y and z for x up).
pub fn in_heading_frame(d: DVec3, heading: f64, up: Axis) -> [f64; 2] {
    let v = up.rotation(-heading) * d;
    let [a, b] = match up {
        Axis::X => [1, 2],
        Axis::Y => [2, 0],
        Axis::Z => [0, 1],
    };
    [v[a], v[b]]
}

/// `m` turned about the `up` axis so that its heading is zero.
pub fn remove_heading(m: DMat3, up: Axis) -> DMat3 {
    up.rotation(-heading(m, up)) * m
}

/// The circular mean of the finite `angles` (radians, in (-pi, pi]):
/// the direction of their unit vectors' sum. NaN for none.
pub fn circular_mean(angles: impl IntoIterator<Item = f64>) -> f64 {
    let (s, c, n) = angles
        .into_iter()
        .filter(|a| a.is_finite())
        .fold((0.0, 0.0, 0usize), |(s, c, n), a| {
            (s + a.sin(), c + a.cos(), n + 1)
        });
    if n == 0 { f64::NAN } else { s.atan2(c) }
}

/// `angle` moved by a multiple of 2*pi into (-pi, pi].
pub fn wrap_angle(angle: f64) -> f64 {
    let w = angle - TAU * (angle / TAU).round();
    if w <= -PI { w + TAU } else { w }
}

/// `ln(sum(exp(x)))`, computed without overflow.
///
/// Returns `-inf` for an empty slice or when every entry is `-inf`, and
/// `+inf` when any entry is `+inf`. NaN entries propagate.
pub fn log_sum_exp(xs: &[f64]) -> f64 {
    let m = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if m.is_infinite() {
        // f64::max skips NaN, so look for one explicitly.
        return if xs.iter().any(|x| x.is_nan()) {
            f64::NAN
        } else {
            m
        };
    }
    m + xs.iter().map(|&x| (x - m).exp()).sum::<f64>().ln()
}

/// The rotation `r` minimising the sum of `|r from[i] - to[i]|^2` (Kabsch);
/// the identity when the vectors do not determine one.
pub fn best_rotation(from: &[DVec3], to: &[DVec3]) -> DMat3 {
    let mut h = [[0.0f64; 3]; 3];
    for (f, t) in from.iter().zip(to) {
        let (a, b) = (f.to_array(), t.to_array());
        for (r, row) in h.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v += a[r] * b[c];
            }
        }
    }
    let Ok(svd) = faer::Mat::<f64>::from_fn(3, 3, |r, c| h[r][c]).svd() else {
        return DMat3::IDENTITY;
    };
    let m = |a: faer::MatRef<'_, f64>| {
        DMat3::from_cols_array_2d(&[
            [a[(0, 0)], a[(1, 0)], a[(2, 0)]],
            [a[(0, 1)], a[(1, 1)], a[(2, 1)]],
            [a[(0, 2)], a[(1, 2)], a[(2, 2)]],
        ])
    };
    let (u, v) = (m(svd.U()), m(svd.V()));
    // A reflection is not a rotation: flip the weakest axis instead.
    let d = (v * u.transpose()).determinant().signum();
    v * DMat3::from_diagonal(DVec3::new(1.0, 1.0, d)) * u.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::local_transform;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    const ORDERS: [[Axis; 3]; 6] = [
        [Axis::X, Axis::Y, Axis::Z],
        [Axis::X, Axis::Z, Axis::Y],
        [Axis::Y, Axis::X, Axis::Z],
        [Axis::Y, Axis::Z, Axis::X],
        [Axis::Z, Axis::X, Axis::Y],
        [Axis::Z, Axis::Y, Axis::X],
    ];

    fn channel(a: Axis) -> Channel {
        match a {
            Axis::X => Channel::Xrotation,
            Axis::Y => Channel::Yrotation,
            Axis::Z => Channel::Zrotation,
        }
    }

    fn max_diff(a: DMat3, b: DMat3) -> f64 {
        (a - b)
            .to_cols_array()
            .iter()
            .fold(0.0, |m, x| m.max(x.abs()))
    }

    #[test]
    fn matches_kinematics_for_every_order() {
        for o in ORDERS {
            let chans = o.map(channel);
            let angles = [0.3, -1.1, 2.4];
            let (r, _) = local_transform(&chans, &angles, DVec3::ZERO);
            let order = EulerOrder::from_channels(&chans).unwrap();
            assert!(max_diff(r, euler_to_matrix(order, angles)) < 1e-15);
        }
    }

    #[test]
    fn from_channels_rejects_repeated_axes() {
        let c = [Channel::Xrotation, Channel::Yrotation, Channel::Xrotation];
        assert_eq!(EulerOrder::from_channels(&c), None);
        assert_eq!(EulerOrder::from_channels(&c[..2]), None);
    }

    #[test]
    fn exact_gimbal_lock_round_trips() {
        for o in ORDERS {
            let order = EulerOrder(o);
            for b in [FRAC_PI_2, -FRAC_PI_2] {
                let m = euler_to_matrix(order, [0.7, b, -0.4]);
                let e = matrix_to_euler(order, m);
                assert!(
                    max_diff(m, euler_to_matrix(order, e)) < 1e-12,
                    "{o:?} {e:?}"
                );
            }
        }
    }

    proptest! {
        #[test]
        fn matrix_euler_matrix(o in 0usize..6, a in -PI..PI, b in -PI..PI, c in -PI..PI) {
            let order = EulerOrder(ORDERS[o]);
            let m = euler_to_matrix(order, [a, b, c]);
            let e = matrix_to_euler(order, m);
            prop_assert!(max_diff(m, euler_to_matrix(order, e)) < 1e-12);
            prop_assert!(e[1].abs() <= FRAC_PI_2 + 1e-12);
        }

        #[test]
        fn euler_in_range_round_trips(o in 0usize..6, a in -3.1..3.1f64, b in -1.5..1.5f64, c in -3.1..3.1f64) {
            let order = EulerOrder(ORDERS[o]);
            let e = matrix_to_euler(order, euler_to_matrix(order, [a, b, c]));
            prop_assert!((e[0] - a).abs() < 1e-9 && (e[1] - b).abs() < 1e-9 && (e[2] - c).abs() < 1e-9);
        }

        #[test]
        fn near_gimbal_lock(o in 0usize..6, a in -PI..PI, c in -PI..PI, eps in -1e-6..1e-6f64, sign in prop::bool::ANY) {
            let order = EulerOrder(ORDERS[o]);
            let b = if sign { FRAC_PI_2 } else { -FRAC_PI_2 } + eps;
            let m = euler_to_matrix(order, [a, b, c]);
            let e = matrix_to_euler(order, m);
            prop_assert!(max_diff(m, euler_to_matrix(order, e)) < 1e-12);
        }

        #[test]
        fn heading_is_equivariant(up in 0usize..3, a in -PI..PI, b in -1.5..1.5f64, c in -PI..PI, t in -PI..PI) {
            let up = [Axis::X, Axis::Y, Axis::Z][up];
            let m = euler_to_matrix(EulerOrder(ORDERS[4]), [a, b, c]);
            let h = heading(m, up);
            let h2 = heading(up.rotation(t) * m, up);
            prop_assert!(wrap_angle(h2 - h - t).abs() < 1e-9);
            prop_assert!(heading(remove_heading(m, up), up).abs() < 1e-9);
        }
    }

    #[test]
    fn near_solution_is_continuous_through_the_middle_limit() {
        // The middle angle sweeps across pi/2, where the principal solution jumps.
        let order = EulerOrder(ORDERS[4]);
        let mut prev = matrix_to_euler(order, euler_to_matrix(order, [0.4, 1.3, -0.2]));
        for i in 1..=60 {
            let b = 1.3 + 0.01 * i as f64;
            let truth = [0.4 + 0.005 * i as f64, b, -0.2 - 0.003 * i as f64];
            let m = euler_to_matrix(order, truth);
            let e = matrix_to_euler_near(order, m, prev);
            assert!(max_diff(m, euler_to_matrix(order, e)) < 1e-12);
            for k in 0..3 {
                assert!(
                    (e[k] - truth[k]).abs() < 1e-9,
                    "step {i}: {e:?} vs {truth:?}"
                );
            }
            prev = e;
        }
    }

    #[test]
    fn heading_of_pure_turn() {
        for t in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            assert!((heading(DMat3::from_rotation_y(t), Axis::Y) - t).abs() < 1e-12);
            assert!((heading(DMat3::from_rotation_z(t), Axis::Z) - t).abs() < 1e-12);
        }
    }

    #[test]
    fn wrap_angle_range() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(7.0) - (7.0 - TAU)).abs() < 1e-15);
    }
}
