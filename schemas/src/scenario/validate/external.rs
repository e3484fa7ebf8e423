//! `[external]`: a program to start, and vehicles of the fleet, each once.

use super::Checker;
use crate::scenario::Scenario;
use crate::scenario::external::{External, PLACEHOLDERS};

pub(super) fn check_external(c: &mut Checker, s: &Scenario, e: &External) {
    match e.command.first() {
        None => c.fail("external.command", "must name a program to start"),
        Some(program) if program.trim().is_empty() => {
            c.fail("external.command", "its program (the first word) is empty")
        }
        Some(_) => {}
    }
    for word in &e.command {
        let mut rest = word.as_str();
        while let Some(open) = rest.find('{') {
            let tail = &rest[open..];
            let known = PLACEHOLDERS.iter().find(|p| tail.starts_with(**p));
            match known {
                Some(p) => rest = &tail[p.len()..],
                None => {
                    c.fail(
                        "external.command",
                        format!(
                            "`{word}` holds an unknown placeholder (known: {})",
                            PLACEHOLDERS.join(", ")
                        ),
                    );
                    break;
                }
            }
        }
    }
    let mut seen = vec![false; s.fleet.count];
    for &v in &e.vehicles {
        match seen.get_mut(v) {
            None => c.fail(
                "external.vehicles",
                format!(
                    "names vehicle {v}, but the fleet has {} (0 to {})",
                    s.fleet.count,
                    s.fleet.count.saturating_sub(1)
                ),
            ),
            Some(true) => c.fail("external.vehicles", format!("names vehicle {v} twice")),
            Some(once) => *once = true,
        }
    }
}

#[cfg(test)]
mod tests;
