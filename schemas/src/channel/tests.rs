use super::*;

#[test]
fn names_and_numbers_round_trip_and_serde_spells_the_name() {
    for (i, c) in Channel::ALL.into_iter().enumerate() {
        assert_eq!(c.number(), i as u32);
        assert_eq!(Channel::from_number(c.number()), Some(c));
        assert_eq!(Channel::from_name(c.name()), Some(c));
        let toml = toml::to_string(&std::collections::BTreeMap::from([("c", c)])).unwrap();
        assert_eq!(toml.trim(), format!("c = \"{}\"", c.name()));
    }
    assert_eq!(Channel::from_number(4), None);
    assert_eq!(Channel::from_name("commands"), None);
}
