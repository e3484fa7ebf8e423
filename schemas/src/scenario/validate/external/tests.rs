use crate::scenario::fixtures::*;

fn with_external(table: &str) -> String {
    format!("{C1_GOAL}\n[external]\n{table}\n")
}

#[test]
fn an_external_table_parses_and_names_its_vehicles() {
    let text =
        with_external("command = [\"my-agent\", \"--vehicle\", \"{id}\"]\nvehicles = [1, 2]");
    let s = crate::scenario::Scenario::parse(&text, "t.toml").unwrap();
    let e = s.external.unwrap();
    assert!(e.flies(1) && e.flies(2) && !e.flies(0));
    assert_eq!(
        e.command_for(2..3, "r1", "s.toml", "out"),
        ["my-agent", "--vehicle", "2"]
    );
    let group = with_external("command = [\"my-agent\", \"--vehicles\", \"{ids}\", \"{id}\"]");
    let e = crate::scenario::Scenario::parse(&group, "t.toml")
        .unwrap()
        .external
        .unwrap();
    assert_eq!(
        e.command_for(4..7, "r1", "s.toml", "out"),
        ["my-agent", "--vehicles", "4,5,6", "4"]
    );
}

#[test]
fn an_empty_command_is_refused() {
    let p = problems(&with_external("command = []"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "external.command");
}

#[test]
fn an_unknown_placeholder_is_refused() {
    let p = problems(&with_external("command = [\"a\", \"{vehicle}\"]"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].message.contains("{vehicle}"), "{p:?}");
}

#[test]
fn vehicles_outside_the_fleet_or_twice_are_refused() {
    let p = problems(&with_external("command = [\"a\"]\nvehicles = [3, 12, 3]"));
    assert_eq!(p.len(), 2, "{p:?}");
    assert!(p[0].message.contains("vehicle 12"), "{p:?}");
    assert!(p[1].message.contains("twice"), "{p:?}");
}
