//! The files of a swimming run: its trajectory (trajectory.csv) and the body over time (body.pvd,
//! a ParaView series of .vtp surfaces with their cell data).
use crate::io::atomic::OutputDir;
use crate::io::vtk::pvd_collection;
use crate::sim::SimOutcome;
use anyhow::Result;

/// CSV of the trajectory: time [s], centroid [mm], orientation quaternion.
pub fn trajectory_csv(out: &SimOutcome) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["t_s", "x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz"])?;
    for s in &out.trajectory {
        let c = s.centroid.map(|v| v * 1e3);
        let o = s.orientation;
        w.serialize((s.t, c[0], c[1], c[2], o[0], o[1], o[2], o[3]))?;
    }
    Ok(w.into_inner()?)
}

/// Stages trajectory.csv, body_NNNNN.vtp for every recorded frame and body.pvd into `od`.
pub fn write_run(od: &OutputDir, out: &SimOutcome) -> Result<()> {
    od.write("trajectory.csv", &trajectory_csv(out)?)?;
    let mut entries = Vec::new();
    for (k, (t, surface)) in out.frames.iter().enumerate() {
        let name = format!("body_{k:05}.vtp");
        od.write(&name, surface.to_vtp()?.as_bytes())?;
        entries.push((*t, name));
    }
    od.write("body.pvd", pvd_collection(&entries)?.as_bytes())?;
    Ok(())
}
