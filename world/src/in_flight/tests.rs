use super::*;

#[test]
fn messages_come_out_by_due_time_then_by_sending_order() {
    let mut q = InFlight::with_capacity(4);
    q.push(30, 0, 'c');
    q.push(10, 1, 'a');
    q.push(30, 2, 'd');
    q.push(10, 3, 'b');
    q.push(50, 4, 'e');
    let mut out = Vec::new();
    q.take_due::<()>(30, |sent, m| {
        out.push((sent, m));
        Ok(())
    })
    .unwrap();
    assert_eq!(out, [(1, 'a'), (3, 'b'), (0, 'c'), (2, 'd')]);
    assert_eq!(q.next_due_ns(), Some(50));
}
