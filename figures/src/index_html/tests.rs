use super::{escape, small};

#[test]
fn tiny_errors_are_not_shown_as_zero() {
    assert_eq!(small(1.0517e-12), "1.1e-12");
    assert_eq!(small(0.0), "0.0000");
    assert_eq!(small(0.04651), "0.0465");
}

#[test]
fn markup_in_names_is_escaped() {
    assert_eq!(
        escape("<b>\"a\" & 'b'</b>"),
        "&lt;b&gt;&quot;a&quot; &amp; &#39;b&#39;&lt;/b&gt;"
    );
}
