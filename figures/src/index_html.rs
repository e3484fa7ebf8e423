//! `index.html`: the run's summary as a newcomer reads it (outcome, closest approach,
//! collisions, crashes, final errors, each agent's outcome) above every figure. Static,
//! self-contained HTML: no script, no external resource, the figures beside it.

use std::fmt::Write;

use swarm_schemas::summary::Summary;

use super::Figure;
use swarm_recorder::RecordedRun;

pub const FILE: &str = "index.html";

const STYLE: &str = "
body { font-family: 'DejaVu Sans', Verdana, sans-serif; margin: 2em auto; max-width: 1200px;
       padding: 0 1em; color: #222; }
h1 { margin-bottom: 0.2em; }
.meta { color: #555; margin-top: 0; }
.outcome { padding: 0.6em 1em; border-radius: 4px; font-size: 1.15em; }
.ok { background: #e3f4e1; border-left: 6px solid #2ca02c; }
.bad { background: #fbe3e3; border-left: 6px solid #d62728; }
.unknown { background: #eee; border-left: 6px solid #888; }
table { border-collapse: collapse; margin: 0.8em 0; }
th, td { text-align: left; padding: 0.25em 0.8em; border-bottom: 1px solid #ddd;
         vertical-align: top; }
th { white-space: nowrap; }
td.number { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 2em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #444; margin-top: 0.4em; }
nav a { margin-right: 1em; }
";

/// The page for the run `run`, with its `summary` if one was found beside the recording,
/// else why not (`unused`, e.g. that it does not parse); `recording` and `summary_file`
/// name the files as the user gave them.
pub fn page(
    run: &RecordedRun,
    summary: Option<&Summary>,
    unused: Option<&str>,
    recording: &str,
    summary_file: &str,
    figures: &[Figure],
) -> String {
    let s = &run.scenario;
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>swarm report: {name}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <h1>{name}</h1>\n<p class=\"meta\">controller {controller}, {vehicles} vehicles, \
         {clock} clock, seed {seed}, {duration} s scenario; recorded by swarm {version} \
         (run {id}) in <code>{recording}</code>{sampled}</p>\n",
        sampled = match run.sample_every {
            1 => String::new(),
            n => format!(
                ", its telemetry and commands at {} Hz (the ticks that are multiples of {n})",
                1.0 / (n as f64 * s.timing.control_period_s)
            ),
        },
        name = escape(&s.name),
        controller = escape(s.controller.name()),
        vehicles = s.fleet.count,
        clock = escape(&run.clock),
        seed = run.seed,
        duration = s.timing.duration_s,
        version = escape(&run.swarm_version),
        id = escape(&run.run_id),
        recording = escape(recording),
    );
    match summary {
        Some(summary) => summary_section(&mut html, run, summary, summary_file),
        None => {
            let why = match unused {
                Some(why) => escape(why),
                None => format!(
                    "No <code>{}</code> beside the recording",
                    escape(summary_file)
                ),
            };
            let _ = writeln!(
                html,
                "<p class=\"outcome unknown\">{why}: the outcome is not known. The figures \
                 below are drawn from the recording alone.</p>"
            );
        }
    }
    html.push_str("<h2>Figures</h2>\n<nav>");
    for f in figures {
        let _ = write!(
            html,
            "<a href=\"#{}\">{}</a>",
            anchor(&f.file),
            escape(&f.title)
        );
    }
    html.push_str("</nav>\n");
    for f in figures {
        let _ = write!(
            html,
            "<figure id=\"{anchor}\">\n<img src=\"{file}\" width=\"{w}\" height=\"{h}\" \
             alt=\"{title}\">\n<figcaption><b>{title}.</b> {caption}</figcaption>\n</figure>\n",
            anchor = anchor(&f.file),
            file = escape(&f.file),
            w = f.size.0,
            h = f.size.1,
            title = escape(&f.title),
            caption = escape(&f.caption),
        );
    }
    html.push_str("</body>\n</html>\n");
    html
}

/// The outcome in one line, as the exit code of `swarm run` judges it, and whether it is
/// good.
fn outcome(summary: &Summary) -> (String, bool) {
    let incomplete = summary
        .agents
        .iter()
        .filter(|a| !a.outcome.is_completed())
        .count();
    if let Some(why) = &summary.failure {
        return (format!("The run failed: {why}"), false);
    }
    let mut problems = Vec::new();
    if summary.collisions > 0 {
        problems.push(format!("{} collision(s)", summary.collisions));
    }
    if !summary.crashes.is_empty() {
        problems.push(format!("{} vehicle(s) crashed", summary.crashes.len()));
    }
    if incomplete > 0 {
        problems.push(format!("{incomplete} agent(s) did not complete"));
    }
    if problems.is_empty() {
        (
            "Completed: no collision, no crash, every agent completed.".to_owned(),
            true,
        )
    } else {
        (format!("Not ok: {}.", problems.join(", ")), false)
    }
}

fn summary_section(html: &mut String, run: &RecordedRun, s: &Summary, file: &str) {
    let (text, ok) = outcome(s);
    let _ = write!(
        html,
        "<p class=\"outcome {}\">{}</p>\n<table>\n",
        if ok { "ok" } else { "bad" },
        escape(&text)
    );
    let mut row = |name: &str, value: String| {
        let _ = writeln!(
            html,
            "<tr><th>{}</th><td>{}</td></tr>",
            escape(name),
            escape(&value)
        );
    };
    row(
        "simulated",
        format!(
            "{:.2} s, {} ticks, in {:.2} s of wall time",
            s.sim_time_s, s.ticks, s.wall_time_s
        ),
    );
    row(
        "closest approach",
        match (
            s.min_inter_agent_distance_m,
            s.min_distance_pair,
            s.min_distance_time_s,
        ) {
            (Some(d), Some([i, j]), Some(t)) => format!(
                "{d:.3} m, vehicles {i} and {j} at t = {t:.2} s (safety radius {} m)",
                s.safety_radius_m
            ),
            _ => "a single vehicle: no inter-agent distance".to_owned(),
        },
    );
    row("collisions", s.collisions.to_string());
    row(
        "crashes",
        if s.crashes.is_empty() {
            "none".to_owned()
        } else {
            s.crashes
                .iter()
                .map(|c| {
                    format!(
                        "vehicle {} {} at t = {:.3} s ({:.2} m/s)",
                        c.vehicle,
                        c.cause.replace('_', " "),
                        c.time_s,
                        c.speed_m_s
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        },
    );
    if let Some(d) = s.min_obstacle_distance_m {
        row("closest approach to an obstacle", format!("{d:.3} m"));
    }
    if let Some(r) = &s.leader_range {
        let away = match r.out_of_range_follower {
            None => "none ever out of its leader's sensing range".to_owned(),
            Some(f) => format!(
                "vehicle {f} out of range for {:.2} s in all",
                r.out_of_range_s
            ),
        };
        row(
            "followers",
            format!(
                "widest {:.2} m from their leader (vehicle {}); {away}",
                r.widest_m, r.widest_follower
            ),
        );
    }
    let expect = &run.scenario.expect;
    row(
        "final position error",
        format!(
            "max {:.4} m, mean {:.4} m (the scenario expects at most {} m)",
            s.final_position_error_m.max,
            s.final_position_error_m.mean,
            expect.final_position_error_m
        ),
    );
    row(
        "final heading error",
        format!(
            "max {} rad (the scenario expects at most {} rad)",
            small(s.final_heading_error_rad.max),
            expect.final_heading_error_rad
        ),
    );
    row(
        "frames",
        format!("{} recorded, {} lost", s.frames_recorded, s.frames_lost),
    );
    if s.commands_rejected > 0 {
        row(
            "commands rejected",
            format!("{} (not finite)", s.commands_rejected),
        );
    }
    if s.comm.as_ref().is_some_and(|c| c.lockstep_broken) {
        row(
            "lockstep",
            "broken: agents missed the deadline, so this run depends on the machine's timing"
                .to_owned(),
        );
    }
    html.push_str(
        "</table>\n<h2>Agents</h2>\n<table>\n<tr><th>vehicle</th><th>outcome</th>\
                   <th>final position error (m)</th><th>final heading error (rad)</th></tr>\n",
    );
    for a in &s.agents {
        let _ = writeln!(
            html,
            "<tr><td class=\"number\">{}</td><td>{}</td><td class=\"number\">{}</td>\
             <td class=\"number\">{}</td></tr>",
            a.id,
            escape(a.outcome.as_str()),
            small(a.final_position_error_m),
            small(a.final_heading_error_rad)
        );
    }
    let _ = writeln!(
        html,
        "</table>\n<p class=\"meta\">From <code>{}</code>.</p>",
        escape(file)
    );
}

/// An error with four decimals, or in scientific notation when that would show it as
/// 0.0000 (c1-goal settles to 1e-12 m).
fn small(value: f64) -> String {
    if value != 0.0 && value.abs() < 5e-5 {
        format!("{value:.1e}")
    } else {
        format!("{value:.4}")
    }
}

/// A figure's anchor: its file name without `.png`.
fn anchor(file: &str) -> String {
    escape(file.trim_end_matches(".png"))
}

/// `text` with HTML's special characters escaped.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests;
