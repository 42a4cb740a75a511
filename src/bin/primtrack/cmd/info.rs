//! `primtrack info FILE.bvh [--json]`.

use crate::args::InfoArgs;
use primtrack::{bvh, kinematics};
use serde_json::json;

pub fn run(a: InfoArgs) -> anyhow::Result<()> {
    let b = bvh::read(&a.file)?;
    let sk = &b.skeleton;
    let m = &b.motion;
    let frames = m.num_frames();
    let duration = frames as f64 * m.frame_time;
    let up = primtrack::math::Axis::from_name(&a.up)
        .ok_or_else(|| anyhow::anyhow!("--up {:?}: expected x, y or z", a.up))?;
    let height = if frames > 0 {
        kinematics::figure_height(sk, m.frame(0), up)
    } else {
        kinematics::figure_height(sk, &primtrack::angles::AngleLayout::rest_frame(sk), up)
    };
    let end_sites = sk.joints.iter().filter(|j| j.end_site.is_some()).count();
    if a.json {
        let joints: Vec<_> = sk
            .joints
            .iter()
            .map(|j| {
                json!({
                    "name": j.name,
                    "parent": j.parent.map(|p| sk.joints[p].name.clone()),
                    "offset": [j.offset.x, j.offset.y, j.offset.z],
                    "channels": j.channels.iter().map(|c| c.name()).collect::<Vec<_>>(),
                    "end_site": j.end_site.map(|e| [e.x, e.y, e.z]),
                })
            })
            .collect();
        let v = json!({
            "file": a.file.display().to_string(),
            "joints": sk.joints.len(),
            "end_sites": end_sites,
            "channels": sk.num_channels(),
            "frames": frames,
            "frame_time": m.frame_time,
            "frame_rate": m.frame_rate(),
            "duration_s": duration,
            "height": height,
            "skeleton": joints,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("file:       {}", a.file.display());
        println!("joints:     {} (+ {end_sites} end sites)", sk.joints.len());
        println!("channels:   {}", sk.num_channels());
        println!("frames:     {frames}");
        println!("frame rate: {:.3} fps", m.frame_rate());
        println!("duration:   {duration:.3} s");
        println!("height:     {height:.2} (file units, first frame, along --up)");
        println!();
        for j in &sk.joints {
            let depth = std::iter::successors(j.parent, |&p| sk.joints[p].parent).count();
            let names: Vec<&str> = j.channels.iter().map(|c| c.name()).collect();
            println!("{}{} [{}]", "  ".repeat(depth), j.name, names.join(" "));
        }
    }
    Ok(())
}
