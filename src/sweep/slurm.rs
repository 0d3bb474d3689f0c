//! A sweep as a Slurm job array: one array task per point, each running
//! `splashdown sweep point DIR/runs/<id>` (the same [`super::run_point`] as a local sweep), so
//! `splashdown sweep collect DIR` builds the same rows from whatever has finished.

use super::{Sweep, SweepError};
use std::path::Path;

/// Writes the points (`DIR/sweep.json`, `DIR/runs/<id>/case.json`) and `DIR/sweep.sbatch`;
/// returns the script's path. `exe` is the splashdown binary the tasks run (an absolute path
/// the compute nodes can reach).
pub fn emit(
    sweep: &Sweep,
    dir: &Path,
    exe: &Path,
    threads: usize,
) -> Result<std::path::PathBuf, SweepError> {
    sweep.write_points(dir)?;
    let dir =
        std::path::absolute(dir).map_err(super::io(format!("resolving {}", dir.display())))?;
    let ids: Vec<&str> = sweep.points.iter().map(|p| p.id.as_str()).collect();
    let q = |p: &Path| shell_quote(&p.display().to_string());
    let name: String = sweep
        .file
        .name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let script = format!(
        "#!/bin/bash\n\
         # Sweep {name}: one array task per point; `sbatch {script}` submits it,\n\
         # `splashdown sweep collect {dirq}` tabulates whatever has finished.\n\
         #SBATCH --job-name={name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task={threads}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --output={out}\n\
         set -euo pipefail\n\
         ids=({ids})\n\
         exec {exe} sweep point {dirq}/runs/\"${{ids[$SLURM_ARRAY_TASK_ID]}}\" --threads {threads}\n",
        script = q(&dir.join("sweep.sbatch")),
        dirq = q(&dir),
        last = ids.len().saturating_sub(1),
        out = dir.join("runs").join("slurm-%A_%a.out").display(),
        ids = ids.join(" "),
        exe = q(exe),
    );
    let path = dir.join("sweep.sbatch");
    std::fs::write(&path, script).map_err(super::io(format!("writing {}", path.display())))?;
    Ok(path)
}

fn shell_quote(s: &str) -> String {
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+=:".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}
