use super::*;

#[test]
fn every_wire_type_is_listed_under_its_pinned_name() {
    let pinned = [
        include_str!("../wire.rs"),
        include_str!("../wire/command.rs"),
    ]
    .iter()
    .map(|file| file.matches("\n#[repr(C)]").count())
    .sum::<usize>();
    let layouts = layouts();
    assert_eq!(layouts.len(), pinned);
    for layout in &layouts {
        assert_eq!(layout.type_name, format!("swarm.v2.{}", layout.name));
    }
}

#[test]
fn fields_are_in_order_do_not_overlap_and_fit_the_type() {
    for layout in layouts() {
        let mut end = 0;
        for f in &layout.fields {
            assert!(f.offset >= end, "{}.{} overlaps", layout.name, f.name);
            assert_eq!(f.offset % layout.alignment.min(f.size), 0);
            end = f.offset + f.size;
        }
        assert!(end <= layout.size, "{}", layout.name);
        assert_eq!(layout.size % layout.alignment, 0);
    }
}

#[test]
fn a_frame_entry_is_as_the_wire_module_documents() {
    let layouts = layouts();
    let state = layouts.iter().find(|l| l.name == "VehicleState").unwrap();
    assert_eq!((state.size, state.alignment), (112, 8));
    let attitude = &state.fields[2];
    assert_eq!(
        (
            attitude.name,
            attitude.offset,
            attitude.element,
            attitude.count
        ),
        ("attitude", 48, "f64", 4)
    );
    let delivery = layouts.iter().find(|l| l.name == "StateDelivery").unwrap();
    assert_eq!(delivery.fields[1].element, "swarm.v2.VehicleState");
    let command = layouts.iter().find(|l| l.name == "Command").unwrap();
    assert_eq!(command.fields[6].element, "swarm.v2.CommandKind");
    assert_eq!(command.fields[6].size, 4);
    assert_eq!(
        (command.fields[3].name, command.fields[3].count),
        ("attitude", 4)
    );
    assert_eq!(command.size, 88);
}
