use prost::Message as _;

use super::*;
use crate::{ENU_FRAME, Topic};

/// The fields of `topic`'s message, from the descriptor its channel carries.
fn fields(topic: Topic) -> Vec<String> {
    let set = prost_types::FileDescriptorSet::decode(topic.schema().as_slice()).unwrap();
    let name = topic.schema_name().rsplit('.').next().unwrap();
    let message = set
        .file
        .iter()
        .flat_map(|f| &f.message_type)
        .find(|m| m.name() == name)
        .unwrap_or_else(|| panic!("no {name} in {}'s schema", topic.name()));
    message.field.iter().map(|f| f.name().to_owned()).collect()
}

/// docs/foxglove-layout.json is JSON whose 3D panel follows the root frame and shows
/// `/scene`, and whose plots read fields the recorded messages have.
#[test]
fn the_shipped_layout_reads_recorded_topics_and_fields() {
    let text = include_str!("../../../docs/foxglove-layout.json");
    let layout: serde_json::Value = serde_json::from_str(text).unwrap();
    let panels = layout["configById"].as_object().unwrap();
    let three_d = &panels["3D!swarm"];
    assert_eq!(three_d["followTf"], ENU_FRAME);
    assert_eq!(three_d["topics"][RETAINED_TOPIC]["visible"], true);
    let mut plotted = Vec::new();
    for (id, panel) in panels.iter().filter(|(id, _)| id.starts_with("Plot!")) {
        for path in panel["paths"].as_array().unwrap() {
            let value = path["value"].as_str().unwrap();
            if value.parse::<f64>().is_ok() {
                continue; // a reference line
            }
            // `/topic{filter==n}.field.@modifier` or `/topic.field`.
            let (topic, rest) = value.split_at(value.find(['{', '.']).unwrap());
            let topic = Topic::from_name(topic).unwrap_or_else(|| panic!("{id}: {value}"));
            let known = fields(topic);
            let rest = match rest.strip_prefix('{') {
                Some(filtered) => {
                    let (filter, rest) = filtered.split_once('}').unwrap();
                    let field = filter.split("==").next().unwrap();
                    assert!(known.iter().any(|f| f == field), "{id}: {value}");
                    rest
                }
                None => rest,
            };
            let field = rest[1..].split('.').next().unwrap();
            assert!(known.iter().any(|f| f == field), "{id}: {value}");
            plotted.push(format!("{}.{field}", topic.name()));
        }
    }
    assert!(plotted.contains(&"/telemetry.position_error".to_owned()));
    assert!(plotted.contains(&"/safety.min_distance_m".to_owned()));
}

#[test]
fn addresses_parse_with_the_loopback_as_default_host() {
    let parse = |t| LiveAddr::parse(t).map(|a| a.to_string());
    assert_eq!(parse("127.0.0.1:8765").unwrap(), "127.0.0.1:8765");
    assert_eq!(parse("0.0.0.0:9000").unwrap(), "0.0.0.0:9000");
    assert_eq!(parse("localhost:0").unwrap(), "localhost:0");
    assert_eq!(parse("[::1]:8765").unwrap(), "[::1]:8765");
    assert_eq!(parse(":9001").unwrap(), "127.0.0.1:9001");
    assert_eq!(parse("9002").unwrap(), "127.0.0.1:9002");
    for bad in [
        "scenarios/c1-goal.toml",
        "out/c1-goal",
        "host:99999",
        "::1:80",
        "",
    ] {
        let err = LiveAddr::parse(bad).unwrap_err();
        assert!(err.contains("is not an address HOST:PORT"), "{bad}: {err}");
    }
}
