//! `sim campaign --slurm`: a Slurm job-array script whose task K runs grid point K through the
//! same entry point as the local runner (`sim campaign --out DIR --task K`).
//!
//! Cluster use: `sim campaign … --out runs/ --slurm` writes `runs/manifest.json` and
//! `runs/campaign.sbatch`; `sbatch runs/campaign.sbatch` runs the array; rerunning the
//! `sbatch` redoes only what is incomplete (each task skips a finished run); then
//! `cells analyze runs/*.mcap --out analysis/`.

use std::path::Path;

use anyhow::Context;

use super::manifest::Manifest;

/// The job-array script for the campaign in `dir` (absolute paths), `jobs` tasks at a time
/// (0: no throttle).
pub fn script(exe: &Path, dir: &Path, manifest: &Manifest, jobs: usize) -> String {
    let n = manifest.runs.len();
    let throttle = if jobs > 0 { format!("%{jobs}") } else { String::new() };
    format!(
        "#!/bin/bash\n\
         # quadron campaign: {n} runs ({} preset), task K = grid point K of manifest.json.\n\
         #SBATCH --job-name=quadron-campaign\n\
         #SBATCH --array=0-{last}{throttle}\n\
         #SBATCH --cpus-per-task={threads}\n\
         #SBATCH --output={logs}/slurm-%A_%a.out\n\
         set -euo pipefail\n\
         exec {exe} campaign --out {dir} --task \"$SLURM_ARRAY_TASK_ID\"\n",
        manifest.grid.preset,
        last = n.saturating_sub(1),
        threads = manifest.grid.threads,
        logs = dir.join("logs").display(),
        exe = shell_quote(&exe.display().to_string()),
        dir = shell_quote(&dir.display().to_string()),
    )
}

/// Quote for bash when needed.
fn shell_quote(s: &str) -> String {
    if s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+:".contains(c)) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// Write `DIR/campaign.sbatch` and return its path.
pub fn write_script(dir: &Path, manifest: &Manifest, jobs: usize) -> anyhow::Result<std::path::PathBuf> {
    let exe = std::env::current_exe().context("cannot find the sim executable")?;
    let dir = dir.canonicalize().with_context(|| format!("cannot resolve {}", dir.display()))?;
    std::fs::create_dir_all(dir.join("logs"))?;
    let path = dir.join("campaign.sbatch");
    std::fs::write(&path, script(&exe, &dir, manifest, jobs)).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::grid::Grid;

    #[test]
    fn script_arrays_over_every_point_with_the_task_entry_point() {
        let m = Manifest::new(Grid {
            preset: "tiny".into(),
            config: None,
            particles: None,
            sides: vec![5, 64],
            mu: vec![0.1, 1.0, 10.0],
            replicates: 2,
            base_seed: 3,
            threads: 2,
        });
        let s = script(Path::new("/opt/q/sim"), Path::new("/data/my runs"), &m, 4);
        assert!(s.contains("#SBATCH --array=0-11%4\n"), "{s}");
        assert!(s.contains("#SBATCH --cpus-per-task=2\n"));
        assert!(s.contains("exec /opt/q/sim campaign --out '/data/my runs' --task \"$SLURM_ARRAY_TASK_ID\"\n"), "{s}");
    }
}
