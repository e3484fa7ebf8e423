use super::*;

/// A run stopped before its first frame still accounts for every vehicle, at its
/// start, and does not pass for a completed one.
#[test]
fn a_run_without_a_frame_lists_every_vehicle_where_it_started() {
    let text = include_str!("../../../scenarios/c1-goal.toml");
    let scenario = Scenario::parse(text, "c1-goal.toml").unwrap();
    let summary = summarise(RunRecord {
        scenario: &scenario,
        clock: "lockstep",
        last_header: FrameHeader::default(),
        last_frame: &[],
        safety: &SafetyMonitor::for_scenario(&scenario),
        metrics: None,
        frames_recorded: 0,
        frames_lost: 0,
        commands_rejected: 0,
        comm: None,
        world_stats: None,
        links: &[],
        crashes: &[],
        non_finite: &[],
        outcomes: vec![Outcome::Failed("interrupted".to_owned()); scenario.fleet.count],
        wall_time_s: 0.1,
    });
    assert_eq!(summary.agents.len(), scenario.fleet.count);
    for (agent, start) in summary.agents.iter().zip(scenario.start_positions()) {
        assert_eq!(agent.outcome.as_str(), "interrupted");
        assert_eq!(agent.final_state.position, start);
    }
    assert_eq!(
        crate::exit_codes::for_summary(&summary),
        crate::exit_codes::ERROR
    );
}
