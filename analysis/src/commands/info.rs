//! `cells info FILE [--json]`: the run config, channels with message counts and time range,
//! schema versions, bytes per channel, and any damage the file has.

use anyhow::Context as _;
use quadron::load::{FileInfo, RecordReader};
use serde_json::json;

use crate::cli::InfoArgs;

/// Print the summary of one recording: text on stdout, or JSON with `--json`.
pub fn run(args: &InfoArgs) -> anyhow::Result<()> {
    let reader = RecordReader::open(&args.file).with_context(|| format!("cannot read {}", args.file.display()))?;
    let info = FileInfo::read(&reader);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&to_json(&info))?);
    } else {
        print!("{}", to_text(&info, &args.file.display().to_string()));
    }
    Ok(())
}

/// The JSON document of `cells info --json` (stable keys; SI units noted in key names).
pub fn to_json(info: &FileInfo) -> serde_json::Value {
    let r = &info.run;
    json!({
        "file_size_bytes": info.size,
        "finished": info.finished,
        "chunks": info.chunks,
        "run": {
            "schema_version": r.schema_version,
            "code_version": r.code_version,
            "writer": r.writer,
            "seed": r.seed,
            "sides": r.sides,
            "particle_count": r.particle_count,
            "radius_small_m": r.radius_small,
            "radius_large_m": r.radius_large,
            "fraction_small": r.fraction_small,
            "density_kg_per_m2": r.density,
            "youngs_modulus_n_per_m": r.youngs_modulus,
            "friction": r.friction,
            "pressure_n_per_m": r.pressure,
            "top_velocity_m_per_s": r.top_velocity,
            "dt_s": r.dt,
            "strain_max": r.strain_max,
            "config_toml": r.config_toml,
        },
        "channels": info.channels.iter().map(|c| json!({
            "topic": c.topic,
            "schema": c.schema,
            "schema_version": c.schema_version,
            "messages": c.messages,
            "first_time_s": c.first_time,
            "last_time_s": c.last_time,
            "bytes": c.bytes,
            "compressed_bytes": c.compressed_bytes,
        })).collect::<Vec<_>>(),
        "damage": info.damage.iter().map(|d| d.to_string()).collect::<Vec<_>>(),
    })
}

fn human(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.2} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.2} MB", b / 1e6)
    } else if b >= 1e3 {
        format!("{:.1} kB", b / 1e3)
    } else {
        format!("{bytes} B")
    }
}

/// The text report of `cells info`.
pub fn to_text(info: &FileInfo, name: &str) -> String {
    use std::fmt::Write as _;
    let r = &info.run;
    let mut s = String::new();
    let _ = writeln!(s, "file:          {name} ({}, {} chunks{})", human(info.size), info.chunks,
        if info.finished { "" } else { ", NOT finished" });
    let _ = writeln!(s, "written by:    {} {} (schema version {})", r.writer, r.code_version, r.schema_version);
    let _ = writeln!(s, "run:           N = {}, {} grains, mu = {}, seed = {}", r.sides, r.particle_count, r.friction, r.seed);
    let _ = writeln!(s, "material:      Y = {:e} N/m, rho = {} kg/m^2, r = {} / {} m ({}% small)",
        r.youngs_modulus, r.density, r.radius_small, r.radius_large, 100.0 * r.fraction_small);
    let _ = writeln!(s, "protocol:      P0 = {} N/m, v_y = {} m/s, dt = {:e} s, strain_max = {}",
        r.pressure, r.top_velocity, r.dt, r.strain_max);
    let _ = writeln!(s, "channels:");
    let _ = writeln!(s, "  {:<12} {:<22} {:>3} {:>9} {:>12} {:>12} {:>10} {:>10}",
        "topic", "schema", "ver", "messages", "first [s]", "last [s]", "raw", "stored");
    for c in &info.channels {
        let ver = c.schema_version.map(|v| v.to_string()).unwrap_or_else(|| "-".into());
        let _ = writeln!(s, "  {:<12} {:<22} {:>3} {:>9} {:>12.6} {:>12.6} {:>10} {:>10}",
            c.topic, c.schema, ver, c.messages, c.first_time, c.last_time, human(c.bytes), human(c.compressed_bytes));
    }
    for d in &info.damage {
        let _ = writeln!(s, "damage:        {d}");
    }
    if !r.config_toml.is_empty() {
        let _ = writeln!(s, "config:");
        for line in r.config_toml.lines() {
            let _ = writeln!(s, "  {line}");
        }
    }
    s
}
