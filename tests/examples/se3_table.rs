//! The comparison of Controller 1 with the SE(3) geometric controller in docs/scenarios.md: c1-goal,
//! c1-helix, c1-crossing, c1-crossing-16 and c1-crossing-16 from random starts (seeds
//! 1–4, the worst of the four), each law with and without `[safety_filter]`
//! (c1-crossing-safe's, added to the files that lack one), flown in-process. Prints a
//! Markdown table: the closest approach of any pair, the worst final position error, the
//! settling time (from when every vehicle's true position error stays below 5 cm to the
//! end), the peak commanded thrust (what the world applies: these files have no rotor
//! model) and the mean time per vehicle spent commanding the thrust bound m f_max.
//!
//!   cargo run --release -p swarm-tests --example se3_table

use std::thread;

use swarm_agent::Agent;
use swarm_agent::sensing::Perception;
use swarm_measure::tracking::tracking_error;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::{ControllerSpec, Se3Gains, StartLayout};
use swarm_schemas::wire::{FrameHeader, VehicleState};
use swarm_supervisor::in_process;
use swarm_supervisor::progress::Progress;
use swarm_tests::scenario;

/// The name the random-start rows go under.
const RANDOM: &str = "c1-crossing-16, random starts";

/// The band the settling time is measured against, m.
const SETTLED_M: f64 = 0.05;

/// Watches a run: the last time any vehicle was outside the band, and the largest thrust
/// the agents command (recomputed by a second set of agents on the same frames: the
/// controllers are deterministic and these files perceive the frame itself).
struct Meter<'a> {
    scenario: &'a Scenario,
    shadow: Vec<Agent>,
    perception: Perception,
    last_unsettled_s: Option<f64>,
    end_s: f64,
    peak_thrust_n: f64,
    /// The thrust bound m f_max, N, and the vehicle-ticks that commanded it (to 0.1 %).
    cap_n: f64,
    capped: u64,
}

impl Progress for Meter<'_> {
    fn advance(&mut self, _: u64, _: u64) {}

    fn frame(&mut self, header: &FrameHeader, frame: &[VehicleState]) {
        let t = header.sim_time_ns as f64 * 1e-9;
        self.end_s = t;
        let worst = frame
            .iter()
            .map(|state| tracking_error(self.scenario, t, frame, state).0)
            .fold(0.0, f64::max);
        if worst >= SETTLED_M {
            self.last_unsettled_s = Some(t);
        }
        if header.is_final() {
            return;
        }
        for agent in &mut self.shadow {
            let step = agent
                .step(header, frame, &mut self.perception)
                .expect("the frame holds every vehicle");
            self.peak_thrust_n = self.peak_thrust_n.max(step.command.thrust);
            if step.command.thrust >= 0.999 * self.cap_n {
                self.capped += 1;
            }
        }
    }
}

/// The figures of one law on one case, over one run or the worst over several seeds.
struct Row {
    case: &'static str,
    law: &'static str,
    filtered: bool,
    min_distance_m: f64,
    collisions: u64,
    crashes: usize,
    final_error_m: f64,
    /// `None`: some run had not settled by its end.
    settling_s: Option<f64>,
    peak_thrust_n: f64,
    weight_n: f64,
    /// Mean time per vehicle at the thrust bound, s (mean over the runs).
    capped_s: f64,
    runs: usize,
}

impl Row {
    /// The worst of `self` and `other` (same case, law and filter), the time at the
    /// bound averaged.
    fn merge(self, other: Row) -> Row {
        let runs = self.runs + other.runs;
        Row {
            min_distance_m: self.min_distance_m.min(other.min_distance_m),
            collisions: self.collisions + other.collisions,
            crashes: self.crashes + other.crashes,
            final_error_m: self.final_error_m.max(other.final_error_m),
            settling_s: self.settling_s.zip(other.settling_s).map(|(a, b)| a.max(b)),
            peak_thrust_n: self.peak_thrust_n.max(other.peak_thrust_n),
            capped_s: (self.capped_s * self.runs as f64 + other.capped_s * other.runs as f64)
                / runs as f64,
            runs,
            ..self
        }
    }
}

fn fly(case: &'static str, law: &'static str, filtered: bool, s: Scenario) -> Row {
    // Through the text and back: the variant is validated as a file would be.
    let text = toml::to_string(&s).expect("a scenario serialises");
    let s = Scenario::parse(&text, &format!("{}.toml", s.name)).unwrap_or_else(|e| panic!("{e}"));
    let swarm_schemas::scenario::VehicleModel::Quadrotor(params) = s.fleet.model else {
        unreachable!("quadrotor files")
    };
    let (limits, _) = s.controller.thrust_limits().expect("quadrotor laws");
    let mut meter = Meter {
        scenario: &s,
        shadow: (0..s.fleet.count as u32)
            .map(|id| Agent::new(&s, id))
            .collect(),
        perception: Perception::with_capacity(s.fleet.count),
        last_unsettled_s: Some(0.0),
        end_s: 0.0,
        peak_thrust_n: 0.0,
        cap_n: params.mass_kg * limits.max_m_s2,
        capped: 0,
    };
    let summary = in_process::run(&s, &mut meter);
    let settling_s = match meter.last_unsettled_s {
        Some(t) if t >= meter.end_s => None,
        Some(t) => Some(t),
        None => Some(0.0),
    };
    Row {
        case,
        law,
        filtered,
        min_distance_m: summary.min_inter_agent_distance_m.unwrap_or(f64::NAN),
        collisions: summary.collisions,
        crashes: summary.crashes.len(),
        final_error_m: summary
            .agents
            .iter()
            .map(|a| a.final_position_error_m)
            .fold(0.0, f64::max),
        settling_s,
        peak_thrust_n: meter.peak_thrust_n,
        weight_n: params.mass_kg * swarm_schemas::GRAVITY_M_S2,
        capped_s: meter.capped as f64 * s.timing.control_period_s / s.fleet.count as f64,
        runs: 1,
    }
}

fn main() {
    let se3 = scenario("se3-goal");
    let ControllerSpec::Se3(se3_gains) = se3.controller else {
        unreachable!("se3-goal runs se3")
    };
    let filter = scenario("c1-crossing-safe")
        .safety_filter
        .expect("c1-crossing-safe has a safety filter");
    let mut jobs: Vec<(&'static str, &'static str, bool, Scenario)> = Vec::new();
    let mut push = |case: &'static str, flag: bool, c1: Scenario| {
        let limits = c1.controller.attitude().expect("c1 files").limits;
        let mut s = c1.clone();
        s.controller = ControllerSpec::Se3(Se3Gains {
            limits,
            ..se3_gains
        });
        s.name = format!("{}-se3", c1.name);
        jobs.push((case, "C1", flag, c1));
        jobs.push((case, "SE(3)", flag, s));
    };
    for (case, safe) in [
        ("c1-goal", None),
        ("c1-helix", None),
        ("c1-crossing", Some("c1-crossing-safe")),
        ("c1-crossing-16", Some("c1-crossing-16-safe")),
    ] {
        let plain = scenario(case);
        let mut filtered = match safe {
            Some(name) => scenario(name),
            None => plain.clone(),
        };
        filtered.safety_filter = Some(filtered.safety_filter.unwrap_or(filter));
        // The comparisons expect a violation without the filter; the table only measures.
        push(case, false, plain);
        push(case, true, filtered);
    }
    // The randomised starts of `safety_filter::random_starts_stay_apart_with_the_filter`:
    // c1-crossing-16's vehicles anywhere in a 16 m square at least 2.3 m apart, seeds 1–4.
    for seed in 1..=4 {
        let mut filtered = scenario("c1-crossing-16-safe");
        filtered.fleet.start = StartLayout::Random {
            area_m: [16.0, 16.0],
            origin_m: [-8.0, -8.0, -5.0],
            min_spacing_m: 2.3,
        };
        filtered.seed = seed;
        let mut plain = filtered.clone();
        plain.safety_filter = None;
        push(RANDOM, false, plain);
        push(RANDOM, true, filtered);
    }
    let workers = thread::available_parallelism().map_or(1, |n| n.get());
    let mut rows: Vec<Row> = Vec::new();
    let mut queue = jobs.into_iter();
    loop {
        let batch: Vec<_> = queue.by_ref().take(workers).collect();
        if batch.is_empty() {
            break;
        }
        let handles: Vec<_> = batch
            .into_iter()
            .map(|(case, law, filtered, s)| thread::spawn(move || fly(case, law, filtered, s)))
            .collect();
        for row in handles.into_iter().map(|h| h.join().expect("a run")) {
            match rows
                .iter()
                .position(|r| (r.case, r.law, r.filtered) == (row.case, row.law, row.filtered))
            {
                Some(i) => {
                    let old = rows.remove(i);
                    rows.insert(i, old.merge(row));
                }
                None => rows.push(row),
            }
        }
    }
    println!(
        "| scenario | law | safety filter | min distance (m) | final error max (m) | settling time (s) | peak thrust (N) | at the thrust bound (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let settling = r
            .settling_s
            .map_or("not settled".to_owned(), |t| format!("{t:.2}"));
        let error = if r.final_error_m < 1e-3 {
            format!("{:.1e}", r.final_error_m)
        } else {
            format!("{:.4}", r.final_error_m)
        };
        let mut notes = Vec::new();
        if r.collisions > 0 {
            let plural = if r.collisions == 1 { "" } else { "s" };
            notes.push(format!("{} collision{plural}", r.collisions));
        }
        if r.crashes > 0 {
            notes.push(format!("{} crashed", r.crashes));
        }
        let notes = if notes.is_empty() {
            String::new()
        } else {
            format!(" ({})", notes.join(", "))
        };
        println!(
            "| {}{} | {} | {} | {:.3}{} | {} | {} | {:.2} ({:.2} mg) | {:.2} |",
            r.case,
            if r.runs > 1 {
                format!(", worst of {}", r.runs)
            } else {
                String::new()
            },
            r.law,
            if r.filtered { "yes" } else { "no" },
            r.min_distance_m,
            notes,
            error,
            settling,
            r.peak_thrust_n,
            r.peak_thrust_n / r.weight_n,
            r.capped_s,
        );
    }
}
