use super::*;

#[test]
fn rows_read_back_as_written() {
    let rows = vec![
        Row {
            latency_s: Some(0.005),
            jitter_s: None,
            loss: Some(0.1),
            seed: 3,
            min_distance_m: Some(0.412_345_678_912_345_6),
            collisions: 0,
            crashed: 1,
            final_error_max_m: f64::NAN,
            final_error_mean_m: 1e-17,
            ok: false,
        },
        Row {
            latency_s: Some(0.0),
            jitter_s: Some(0.0),
            loss: Some(0.0),
            seed: 1,
            min_distance_m: None,
            collisions: 2,
            crashed: 0,
            final_error_max_m: 0.01,
            final_error_mean_m: 0.005,
            ok: true,
        },
    ];
    let text = to_csv(&rows);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("results.csv");
    std::fs::write(&path, &text).unwrap();
    let back = read_csv(&path).unwrap();
    assert_eq!(to_csv(&back), text);
    assert!(text.contains("\n0.005,,0.1,3,0.4123456789123456,0,1,NaN,0.00000000000000001,false\n"));
    std::fs::write(&path, text.replace(",false", ",maybe")).unwrap();
    let message = read_csv(&path).unwrap_err();
    assert!(message.starts_with("line 2: ok `maybe`"), "{message}");
}
