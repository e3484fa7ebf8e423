use crate::scenario::fixtures::*;

#[test]
fn attitude_loop_problems_are_located_in_its_table() {
    let text = C1_GOAL.replace("k3 = 5.0", "k3 = -5.0");
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "controller.attitude.k3");
    let line = text.lines().position(|l| l == "k3 = -5.0").unwrap() + 1;
    assert_eq!(p[0].location, Some((line, 6)));
    let text = C1_GOAL.replace("max_m_s2 = 19.62", "max_m_s2 = 9.0");
    let p = problems(&text);
    assert_eq!(p[0].key, "controller.attitude.limits.max_m_s2");
    assert!(p[0].message.contains("hover"), "{p:?}");
    let line = text.lines().position(|l| l == "max_m_s2 = 9.0").unwrap() + 1;
    assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
}
