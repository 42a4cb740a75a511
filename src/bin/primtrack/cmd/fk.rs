//! `primtrack fk FILE.bvh --out joints.jsonl`.

use crate::args::FkArgs;
use primtrack::{bvh, fsio::AtomicFile, kinematics, output::jsonl};
use std::io::Write;

pub fn run(a: FkArgs) -> anyhow::Result<()> {
    primtrack::fsio::check_not_input(&a.out, &[&a.file])?;
    let b = bvh::read(&a.file)?;
    let sk = &b.skeleton;
    let names: Vec<String> = sk.joints.iter().map(|j| j.name.clone()).collect();
    let mut out = AtomicFile::create(&a.out)?;
    let mut pose = kinematics::Pose::default();
    for (f, frame) in b.motion.frames().enumerate() {
        kinematics::forward_kinematics_into(sk, frame, &mut pose);
        writeln!(out, "{}", jsonl::fk_line(f, &names, &pose.positions))
            .map_err(|e| primtrack::Error::io(&a.out, e))?;
    }
    out.commit()?;
    eprintln!(
        "wrote {} frames of {} joints to {}",
        b.motion.num_frames(),
        names.len(),
        a.out.display()
    );
    Ok(())
}
