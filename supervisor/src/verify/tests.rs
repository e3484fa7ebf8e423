use super::*;

#[test]
fn counts_and_differences_read_as_words() {
    assert_eq!(count(1, "frame"), "1 frame");
    assert_eq!(count(0, "frame"), "0 frames");
    assert_eq!(count(2, "deadline miss"), "2 deadline misses");
    assert_eq!(difference(0.0), "0");
    assert_eq!(difference(-2.3853), "-2.385e0");
}
