//! Forward kinematics against independent expectations: positions worked out
//! by hand for quarter turns, and a Rodrigues-formula reference for every one
//! of the six rotation orders.

use glam::DVec3;
use primtrack::{bvh, kinematics};

/// A 3-joint chain: root with 6 channels (positions, then rotations in
/// `order`), a child 10 units along x rotating in `order`, and a grandchild
/// 5 units along y with an End Site 2 units along z.
fn chain(order: [&str; 3], root: [f64; 6], child: [f64; 3]) -> bvh::Bvh {
    let o = order.join(" ");
    let text = format!(
        "HIERARCHY\nROOT R\n{{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition {o}\n \
         JOINT A\n {{\n  OFFSET 10 0 0\n  CHANNELS 3 {o}\n  JOINT B\n  {{\n   OFFSET 0 5 0\n   \
         CHANNELS 3 {o}\n   End Site\n   {{\n    OFFSET 0 0 2\n   }}\n  }}\n }}\n}}\nMOTION\n\
         Frames: 1\nFrame Time: 0.1\n{} {} {} {} {} {} {} {} {} 0 0 0\n",
        root[0], root[1], root[2], root[3], root[4], root[5], child[0], child[1], child[2]
    );
    bvh::parse(text.as_bytes(), "chain").unwrap()
}

/// Rotates `v` by `deg` degrees about a unit axis (Rodrigues' formula).
fn rotate(axis: char, deg: f64, v: DVec3) -> DVec3 {
    let k = match axis {
        'X' => DVec3::X,
        'Y' => DVec3::Y,
        _ => DVec3::Z,
    };
    let (s, c) = deg.to_radians().sin_cos();
    v * c + k.cross(v) * s + k * k.dot(v) * (1.0 - c)
}

/// Applies the channels of one joint to `v`: R1*R2*R3*v means R3 first.
fn apply(order: [&str; 3], angles: [f64; 3], v: DVec3) -> DVec3 {
    let mut v = v;
    for i in (0..3).rev() {
        v = rotate(order[i].chars().next().unwrap(), angles[i], v);
    }
    v
}

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-9
}

#[test]
fn quarter_turns_by_hand() {
    // Root: Zrotation 90 then Xrotation 90 (R = Rz * Rx), child unrotated.
    // A = Rz*Rx*(10,0,0): Rx leaves (10,0,0); Rz(90) turns x to y -> (0,10,0).
    // B = A + Rz*Rx*(0,5,0): Rx(90) turns y to z -> (0,0,5); Rz keeps z -> (0,10,5).
    // End Site = B + Rz*Rx*(0,0,2): Rx(90) turns z to -y -> (0,-2,0);
    // Rz(90) turns -y to x -> (2,0,0); so (2,10,5). Root translated by (1,2,3).
    let b = chain(
        ["Zrotation", "Xrotation", "Yrotation"],
        [1.0, 2.0, 3.0, 90.0, 90.0, 0.0],
        [0.0; 3],
    );
    let p = kinematics::forward_kinematics(&b.skeleton, b.motion.frame(0));
    let t = DVec3::new(1.0, 2.0, 3.0);
    assert!(close(p.positions[0], t));
    assert!(close(p.positions[1], t + DVec3::new(0.0, 10.0, 0.0)));
    assert!(close(p.positions[2], t + DVec3::new(0.0, 10.0, 5.0)));
    assert!(close(
        p.end_sites[2].unwrap(),
        t + DVec3::new(2.0, 10.0, 5.0)
    ));
    assert!(p.end_sites[0].is_none());

    // Child A: Yrotation 90 alone (order X Y Z, angles 0 90 0): B offset (0,5,0)
    // is along the y axis and stays; the End Site (0,0,2) turns to (2,0,0).
    let b = chain(
        ["Xrotation", "Yrotation", "Zrotation"],
        [0.0; 6],
        [0.0, 90.0, 0.0],
    );
    let p = kinematics::forward_kinematics(&b.skeleton, b.motion.frame(0));
    assert!(close(p.positions[2], DVec3::new(10.0, 5.0, 0.0)));
    assert!(close(p.end_sites[2].unwrap(), DVec3::new(12.0, 5.0, 0.0)));
}

#[test]
fn all_six_orders_match_a_rodrigues_reference() {
    let orders = [
        ["Xrotation", "Yrotation", "Zrotation"],
        ["Xrotation", "Zrotation", "Yrotation"],
        ["Yrotation", "Xrotation", "Zrotation"],
        ["Yrotation", "Zrotation", "Xrotation"],
        ["Zrotation", "Xrotation", "Yrotation"],
        ["Zrotation", "Yrotation", "Xrotation"],
    ];
    let root = [3.0, -1.0, 2.0, 30.0, -50.0, 75.0];
    let child = [-20.0, 110.0, 45.0];
    for order in orders {
        let b = chain(order, root, child);
        let p = kinematics::forward_kinematics(&b.skeleton, b.motion.frame(0));
        let t = DVec3::new(3.0, -1.0, 2.0);
        let ra = |v| apply(order, [30.0, -50.0, 75.0], v);
        let rb = |v| apply(order, child, v);
        let a = t + ra(DVec3::new(10.0, 0.0, 0.0));
        let bpos = a + ra(rb(DVec3::new(0.0, 5.0, 0.0)));
        let end = bpos + ra(rb(DVec3::new(0.0, 0.0, 2.0)));
        assert!(close(p.positions[1], a), "{order:?}");
        assert!(close(p.positions[2], bpos), "{order:?}");
        assert!(close(p.end_sites[2].unwrap(), end), "{order:?}");
        // The world rotation maps local axes the same way.
        assert!(
            close(p.rotations[2] * DVec3::X, ra(rb(DVec3::X))),
            "{order:?}"
        );
    }
}

#[test]
fn position_channels_replace_the_offset() {
    let text = "HIERARCHY\nROOT R\n{\n OFFSET 100 100 100\n CHANNELS 3 Xposition Yposition Zposition\n \
                JOINT A\n {\n  OFFSET 10 0 0\n  CHANNELS 4 Yposition Zrotation Xrotation Yrotation\n  \
                End Site\n  {\n   OFFSET 1 0 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n\
                1 2 3 7 0 0 0\n";
    let b = bvh::parse(text.as_bytes(), "t").unwrap();
    let p = kinematics::forward_kinematics(&b.skeleton, b.motion.frame(0));
    assert!(close(p.positions[0], DVec3::new(1.0, 2.0, 3.0)));
    // A keeps its x and z offset, y comes from the channel.
    assert!(close(p.positions[1], DVec3::new(11.0, 9.0, 3.0)));
}
