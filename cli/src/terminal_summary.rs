//! What `swarm run` prints when a run ends: the summary of `summary.json` for a person.

use std::io::Write;
use std::path::Path;

use swarm_schemas::summary::{Summary, SwarmMetrics, VehicleChannel};

/// The swarm metrics in one line of the terminal summary.
pub(crate) fn metrics_line(m: &SwarmMetrics) -> String {
    let order = match m.order.mean {
        Some(o) => format!(
            "order {o:.2} while moving ({:.0} % of the run)",
            100.0 * m.order.moving_fraction
        ),
        None => "never moving".to_owned(),
    };
    let g = &m.sensing_graph;
    let lambda = g
        .algebraic_connectivity_min
        .map(|l| format!(" (λ₂ ≥ {l:.2})"))
        .unwrap_or_default();
    let margin = m
        .safety_margin_m
        .map(|s| {
            format!(
                ", closest pair beyond the safety radius by {:.2} m (p5 {:.2} m)",
                s.min, s.p5
            )
        })
        .unwrap_or_default();
    let nearest = m
        .nearest_neighbour_mean_m
        .map(|d| format!(", nearest neighbour {d:.2} m on average"))
        .unwrap_or_default();
    let parts = if g.components_max > 1 {
        format!(", in up to {} parts", g.components_max)
    } else {
        String::new()
    };
    format!(
        "swarm: {order}; sensing graph connected {:.0} % of the run{lambda}{parts}{nearest}{margin}",
        100.0 * g.connected_fraction,
    )
}

/// Simulated seconds per wall-clock second, with the digits that matter: `240×` for a
/// fast run, `1.5×`, `0.18×` for a run slower than real time.
pub(crate) fn speed_factor(x: f64) -> String {
    if x >= 10.0 {
        format!("{x:.0}×")
    } else if x >= 1.0 {
        format!("{x:.1}×")
    } else if x >= 0.1 {
        format!("{x:.2}×")
    } else {
        format!("{x:.3}×")
    }
}

pub(crate) fn print_summary(s: &Summary, dir: &Path) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{}: {} vehicles with controller {}, {:.1} s simulated in {:.2} s ({} clock, {} real time)",
        s.scenario,
        s.vehicles,
        s.controller,
        s.sim_time_s,
        s.wall_time_s,
        s.clock,
        speed_factor(s.sim_time_s / s.wall_time_s.max(1e-9))
    )?;
    let verdict = if s.collisions == 0 {
        "no collision".to_owned()
    } else {
        format!("{} COLLISIONS", s.collisions)
    };
    match (
        s.min_inter_agent_distance_m,
        s.min_distance_pair,
        s.min_distance_time_s,
    ) {
        (Some(d), Some([i, j]), Some(t)) => writeln!(
            out,
            "  min distance {d:.3} m (vehicles {i} and {j} at t = {t:.2} s), safety radius {} m: {verdict}",
            s.safety_radius_m
        )?,
        _ if s.vehicles > 1 => writeln!(out, "  no frame observed: no inter-agent distance")?,
        _ => writeln!(out, "  a single vehicle: no inter-agent distance")?,
    }
    if !s.crashes.is_empty() {
        let ids: Vec<String> = s.crashes.iter().map(|c| c.vehicle.to_string()).collect();
        let vehicles = if ids.len() == 1 {
            "vehicle"
        } else {
            "vehicles"
        };
        writeln!(
            out,
            "  {} {vehicles} CRASHED: {} (see the agents below)",
            ids.len(),
            ids.join(", ")
        )?;
    }
    if let Some(d) = s.min_obstacle_distance_m {
        writeln!(out, "  closest approach to an obstacle's surface {d:.3} m")?;
    }
    if let Some(m) = &s.metrics
        && s.vehicles > 1
    {
        writeln!(out, "  {}", metrics_line(m))?;
    }
    if let Some(r) = &s.leader_range {
        let away = match r.out_of_range_follower {
            None => "none ever out of its leader's sensing range".to_owned(),
            Some(f) => format!(
                "vehicle {f} out of its leader's sensing range for {:.2} s in all",
                r.out_of_range_s
            ),
        };
        writeln!(
            out,
            "  followers: widest {:.2} m from their leader (vehicle {}); {away}",
            r.widest_m, r.widest_follower
        )?;
    }
    writeln!(
        out,
        "  final position error max {:.4} m, mean {:.4} m; heading error max {:.4} rad",
        s.final_position_error_m.max, s.final_position_error_m.mean, s.final_heading_error_rad.max
    )?;
    if s.commands_rejected > 0 {
        writeln!(
            out,
            "  {} commands rejected (not finite)",
            s.commands_rejected
        )?;
    }
    if s.uplinks_refused > 0 {
        writeln!(
            out,
            "  REFUSED {} messages claiming a vehicle without its key (a stranger, or another \
             vehicle's agent; the events say which vehicle)",
            s.uplinks_refused
        )?;
    }
    if let Some(comm) = &s.comm {
        let l = &comm.latency_ns;
        writeln!(
            out,
            "  {} ({} samples): p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs; {} late, {} missing, {} deadline misses",
            comm.latency_kind,
            l.count,
            l.p50 as f64 * 1e-3,
            l.p99 as f64 * 1e-3,
            l.max as f64 * 1e-3,
            comm.commands_late,
            comm.commands_missing,
            comm.deadline_misses
        )?;
        if let Some(r) = &comm.realtime {
            let f = &r.frame_lateness_ns;
            writeln!(
                out,
                "  world's clock: frames out p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs after \
                 their due time; {} overruns; {} of the missing after a frame more than \
                 half a period late",
                f.p50 as f64 * 1e-3,
                f.p99 as f64 * 1e-3,
                f.max as f64 * 1e-3,
                r.overruns,
                r.commands_missing_late_frame
            )?;
        }
        if comm.lockstep_broken {
            writeln!(
                out,
                "  NOT LOCKSTEP: the world went on without agents that missed the deadline \
                 (their motors cut), so this run depends on the machine's timing and does \
                 not repeat bit for bit"
            )?;
        }
    }
    if let Some(n) = &s.network {
        let channels = [
            ("commands", "command", Some(&n.command)),
            ("beacons", "beacon", Some(&n.beacon)),
            ("own states", "own_state", n.own_state.as_ref()),
            (
                "neighbour states",
                "neighbour_state",
                n.neighbour_state.as_ref(),
            ),
        ];
        for (name, key, c) in channels {
            let Some(c) = c.filter(|c| c.counts.sent > 0) else {
                continue;
            };
            writeln!(
                out,
                "  links, {name}: {} sent, {} delivered, {} lost, {} above the rate, {} in blackouts; age p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
                c.counts.sent,
                c.counts.delivered,
                c.counts.lost,
                c.counts.rate_limited,
                c.counts.blackout,
                c.age_ns.p50 as f64 * 1e-6,
                c.age_ns.p99 as f64 * 1e-6,
                c.age_ns.max as f64 * 1e-6
            )?;
            // Messages still in flight at the end are not a loss: judge what was dropped.
            let dropped = |v: &VehicleChannel| v.counts.dropped();
            let dropped_share = |v: &&VehicleChannel| dropped(v) as f64 / v.counts.sent as f64;
            let worst = n
                .vehicles
                .iter()
                .filter(|v| v.channel == key && v.counts.sent > 0)
                .max_by(|a, b| dropped_share(a).total_cmp(&dropped_share(b)));
            if let Some(w) = worst.filter(|w| dropped(w) > 0) {
                writeln!(
                    out,
                    "    worst vehicle {}: {} of {} dropped, age mean {:.2} ms, max {:.2} ms",
                    w.vehicle,
                    dropped(w),
                    w.counts.sent,
                    w.age_mean_ns as f64 * 1e-6,
                    w.age_max_ns as f64 * 1e-6
                )?;
            }
        }
        if n.failsafes > 0 {
            writeln!(out, "  the command failsafe acted {} times", n.failsafes)?;
        }
    }
    if let Some(why) = &s.failure {
        writeln!(out, "  the run failed: {why}")?;
    }
    // One line per outcome, with the vehicles that had it (a thousand interrupted agents
    // are one line).
    let mut failed: Vec<(&str, Vec<u32>)> = Vec::new();
    for a in s.agents.iter().filter(|a| !a.outcome.is_completed()) {
        match failed
            .iter_mut()
            .find(|(why, _)| *why == a.outcome.as_str())
        {
            Some((_, ids)) => ids.push(a.id),
            None => failed.push((a.outcome.as_str(), vec![a.id])),
        }
    }
    for (why, ids) in &failed {
        let noun = if ids.len() == 1 { "agent" } else { "agents" };
        writeln!(out, "  {noun} {}: {why}", id_ranges(ids))?;
    }
    for a in &s.agents {
        for r in &a.restarts {
            let down = match r.downtime_s {
                Some(d) => format!("its vehicle went {d:.3} s without a command"),
                None => "it never commanded its vehicle again".to_owned(),
            };
            writeln!(
                out,
                "  agent {}: {} at t = {:.3} s and was restarted; {down}",
                a.id, r.exit, r.at_s
            )?;
        }
    }
    writeln!(out, "  outputs: {}", dir.display())
}

/// `ids` (ascending) as ranges: `0–3, 7, 9–10`.
pub(crate) fn id_ranges(ids: &[u32]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < ids.len() {
        let mut j = i;
        while j + 1 < ids.len() && ids[j + 1] == ids[j] + 1 {
            j += 1;
        }
        parts.push(if j == i {
            ids[i].to_string()
        } else {
            format!("{}–{}", ids[i], ids[j])
        });
        i = j + 1;
    }
    parts.join(", ")
}
