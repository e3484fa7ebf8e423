//! The table a sweep prints on stdout: one line per latency × loss, over the seeds and
//! jitters of each, what the heat maps show; then the shares of all the runs
//! collision-free, crash-free, converged and ok; and where the outputs are.

use std::io::{self, Write};

use super::SweepOutcome;
use super::aggregate::{self, Share, Totals};
use super::grid::{Axis, milliseconds};

/// Most lines of the table; a larger grid's are in `sweep.json`.
const MAX_LINES: usize = 40;

/// Writes the table of `outcome` to `out`.
pub fn write(out: &mut impl Write, outcome: &SweepOutcome) -> io::Result<()> {
    let record = &outcome.record;
    let plan = &record.plan;
    let grid = &plan.grid;
    let part = if record.shard.is_all() {
        String::new()
    } else {
        format!(", shard {}", record.shard)
    };
    let runner = match plan.runner {
        super::record::Runner::InProcess => "in-process",
        super::record::Runner::Processes => "multi-process lockstep",
    };
    let resumed = match outcome.resumed {
        0 => String::new(),
        n => format!(", {n} of them from the journal of the stopped sweep"),
    };
    writeln!(
        out,
        "{}: {} of {} runs{part} ({runner}, {} s simulated each{resumed}) in {:.1} s",
        plan.scenario,
        outcome.runs.len(),
        plan.points,
        plan.duration_s,
        outcome.wall_time_s
    )?;
    writeln!(
        out,
        "ok: no collision, no vehicle crashed, final position error <= {} m",
        plan.final_position_error_limit_m
    )?;
    writeln!(
        out,
        "per latency × loss over {}; * closer than the safety radius {} m",
        aggregate::over(grid),
        plan.safety_radius_m
    )?;
    writeln!(out)?;
    writeln!(
        out,
        "{:>12} {:>8} {:>8} {:>18} {:>26}",
        "latency", "loss", "ok", "closest, worst", "worst final error, mean"
    )?;
    let label = |axis: &Axis, i: usize, format: fn(f64) -> String| {
        axis.value(i).map_or("scenario's".to_owned(), format)
    };
    let stats =
        aggregate::by_latency_and_loss(grid, &outcome.runs, plan.final_position_error_limit_m);
    let lines: Vec<String> = stats
        .iter()
        .enumerate()
        .flat_map(|(y, row)| {
            row.iter().enumerate().filter_map(move |(x, s)| {
                let s = s.as_ref()?;
                let distance = s.worst_min_distance_m.map_or("-".to_owned(), |d| {
                    let mark = if d < plan.safety_radius_m { "*" } else { " " };
                    format!("{d:.3} m{mark}")
                });
                Some(format!(
                    "{:>12} {:>8} {:>8} {:>18} {:>24.4} m",
                    label(&grid.latency_s, y, milliseconds),
                    label(&grid.loss, x, |v| v.to_string()),
                    format!("{}/{}", s.ok, s.runs),
                    distance,
                    s.mean_final_error_max_m
                ))
            })
        })
        .collect();
    for line in lines.iter().take(MAX_LINES) {
        writeln!(out, "{line}")?;
    }
    if lines.len() > MAX_LINES {
        writeln!(
            out,
            "{:>12} ({} more lines; every cell is in sweep.json)",
            "…",
            lines.len() - MAX_LINES
        )?;
    }
    writeln!(out)?;
    if let Some(t) = &record.totals {
        write_totals(out, t, plan.safety_radius_m)?;
        writeln!(out)?;
    }
    let names: Vec<String> = outcome
        .files
        .iter()
        .filter_map(|f| Some(f.file_name()?.to_string_lossy().into_owned()))
        .collect();
    writeln!(
        out,
        "outputs in {}: {}",
        outcome.dir.display(),
        names.join(", ")
    )
}

/// The shares of all the runs, each with its count and 95 % interval, and the worst
/// closest approach.
fn write_totals(out: &mut impl Write, t: &Totals, safety_radius_m: f64) -> io::Result<()> {
    writeln!(out, "all {} runs (share, 95 % Wilson interval):", t.runs)?;
    let percent = |v: f64| format!("{:.1} %", 100.0 * v);
    for (what, share) in [
        ("collision-free", &t.collision_free),
        ("crash-free", &t.crash_free),
        ("converged", &t.converged),
        ("ok", &t.ok),
    ] {
        let Share {
            count,
            runs,
            share,
            lower_95,
            upper_95,
        } = *share;
        writeln!(
            out,
            "{what:>16} {:>11} {:>8} ({}–{})",
            format!("{count}/{runs}"),
            percent(share),
            percent(lower_95),
            percent(upper_95)
        )?;
    }
    if let Some(d) = t.worst_min_distance_m {
        let mark = if d < safety_radius_m {
            " (inside the safety radius)"
        } else {
            ""
        };
        writeln!(out, "{:>16} {d:.3} m{mark}", "closest, worst")?;
    }
    if t.cells_of_one_outcome > 0 {
        writeln!(
            out,
            "in {} of {} cells every seed gave the same run: there the seeds are one sample, \
             which the intervals above count once per seed (nothing the seed draws changes \
             the scenario: give it random starts, a random formation or lossy links)",
            t.cells_of_one_outcome, t.cells_with_seeds
        )?;
    }
    Ok(())
}
