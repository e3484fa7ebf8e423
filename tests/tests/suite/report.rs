//! `swarm report` on real recordings: every figure the run has data for is a PNG of the
//! size the page states, holds a drawing (not a blank or an empty frame of axes), and
//! `index.html` shows each one with the summary's numbers.

use std::path::Path;
use std::process::Output;

use swarm_tests::{read_summary, scenario_path, swarm, temp_dir};

/// The figures of every run with two or more vehicles.
const ALWAYS: [&str; 6] = [
    "trajectories_top.png",
    "trajectories_3d.png",
    "position_error.png",
    "heading_error.png",
    "min_distance.png",
    "swarm_metrics.png",
];

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Runs `scenario` for 1 s of simulated time with `extra` options into `out`.
fn record(scenario: &str, extra: &[&str], out: &Path) {
    let output = swarm()
        .args(["run", "--duration", "1", "--out"])
        .arg(out)
        .args(extra)
        .arg(scenario_path(scenario))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
}

fn report(args: &[&std::ffi::OsStr]) -> Output {
    swarm().arg("report").args(args).output().unwrap()
}

/// A decoded figure: its size and RGB pixels.
struct Image {
    width: u32,
    height: u32,
    rgb: Vec<[u8; 3]>,
}

fn decode(path: &Path) -> Image {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut reader = png::Decoder::new(file)
        .read_info()
        .unwrap_or_else(|e| panic!("{} is not a PNG: {e}", path.display()));
    let mut buffer = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buffer).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    let rgb = buffer[..info.buffer_size()]
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    Image {
        width: info.width,
        height: info.height,
        rgb,
    }
}

/// Width of the legend strip at the right of every figure, px.
const LEGEND_WIDTH: u32 = 190;
/// The red of the safety radius and of collisions, drawn even where no data is.
const ALARM: [u8; 3] = [220, 0, 0];
/// Coloured pixels a figure's plots hold at least: the shortest drawing, the top view
/// of a 1 s run, has about 1 900; axes, grid and text are grey or black, and the start
/// and goal marks of three vehicles alone make about 400.
const MIN_COLOURED: usize = 1000;

/// Whether `image` holds a drawing: more than a few colours, and lines in colour in its
/// plots (left of the legend, the safety radius's red not counted). A pixel is in colour
/// when its channels differ by more than 60.
fn drawn(image: &Image) -> Result<(), String> {
    let colours: std::collections::HashSet<[u8; 3]> = image.rgb.iter().copied().collect();
    let plots = image.width.saturating_sub(LEGEND_WIDTH) as usize;
    let coloured = image
        .rgb
        .chunks(image.width as usize)
        .flat_map(|row| &row[..plots])
        .filter(|p| **p != ALARM && p.iter().max().unwrap() - p.iter().min().unwrap() > 60)
        .count();
    if colours.len() < 8 || coloured < MIN_COLOURED {
        return Err(format!(
            "{} distinct colours, {coloured} pixels in colour in the plots",
            colours.len()
        ));
    }
    Ok(())
}

/// The `width` and `height` the page states for `file`'s `<img>`.
fn stated_size(html: &str, file: &str) -> (u32, u32) {
    let tag = format!("<img src=\"{file}\"");
    let start = html
        .find(&tag)
        .unwrap_or_else(|| panic!("index.html does not show {file}"));
    let rest = &html[start..html[start..].find('>').unwrap() + start];
    let attribute = |name: &str| -> u32 {
        let key = format!("{name}=\"");
        let from = rest.find(&key).unwrap() + key.len();
        rest[from..from + rest[from..].find('"').unwrap()]
            .parse()
            .unwrap()
    };
    (attribute("width"), attribute("height"))
}

/// Checks that `report_dir` holds exactly the figures `expected` (and the page), each
/// drawn at its stated size, and that the page has the summary of `run_dir`.
fn check_report(report_dir: &Path, run_dir: &Path, expected: &[&str]) {
    let html = std::fs::read_to_string(report_dir.join("index.html")).unwrap();
    let mut pngs: Vec<String> = std::fs::read_dir(report_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".png"))
        .collect();
    pngs.sort();
    let mut wanted: Vec<String> = expected.iter().map(|s| (*s).to_owned()).collect();
    wanted.sort();
    assert_eq!(pngs, wanted);
    for file in expected {
        let image = decode(&report_dir.join(file));
        assert_eq!(
            (image.width, image.height),
            stated_size(&html, file),
            "{file}"
        );
        if let Err(why) = drawn(&image) {
            panic!("{file} looks blank: {why}");
        }
    }
    let summary = read_summary(run_dir);
    let min = summary.min_inter_agent_distance_m.unwrap();
    assert!(html.contains(&format!("{min:.3} m")), "min distance {min}");
    let [i, j] = summary.min_distance_pair.unwrap();
    assert!(html.contains(&format!("vehicles {i} and {j}")));
    assert!(html.contains(&summary.scenario));
    assert!(
        !html.contains("<script") && !html.contains("http"),
        "static and self-contained"
    );
}

/// C3 adapts 1/m and 1/J and estimates both disturbances against a `[truth]`; the link
/// model on puts `/comm` in the recording. It has no velocity observer.
#[test]
fn report_draws_every_figure_of_an_adaptive_run_with_links() {
    let dir = temp_dir();
    record(
        "c3-sine-rand",
        &["--latency", "2ms", "--loss", "0.1"],
        dir.path(),
    );
    let output = report(&[dir.path().as_os_str()]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("index.html"), "{stdout}");
    let mut expected = ALWAYS.to_vec();
    expected.extend([
        "velocity_disturbance.png",
        "angular_disturbance.png",
        "adaptive_parameters.png",
        "comm_ages.png",
    ]);
    check_report(&dir.path().join("report"), dir.path(), &expected);
}

/// C2's observers estimate the velocity and both disturbances; it adapts nothing, and
/// without `[comm]` there is no `/comm`. The recording named as a file, the report
/// written where `--out` says.
#[test]
fn report_of_an_observer_run_shows_its_velocity_estimate() {
    let dir = temp_dir();
    record("c2-sine", &[], dir.path());
    let out = dir.path().join("figures");
    let output = report(&[
        dir.path().join("run.mcap").as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(!dir.path().join("report").exists());
    let mut expected = ALWAYS.to_vec();
    expected.extend([
        "velocity_estimate.png",
        "velocity_disturbance.png",
        "angular_disturbance.png",
    ]);
    check_report(&out, dir.path(), &expected);
}

#[test]
fn report_refuses_missing_and_unfinished_recordings_clearly() {
    let dir = temp_dir();
    let missing = dir.path().join("no-such-run");
    let output = report(&[missing.as_os_str()]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("no-such-run") && stderr(&output).contains("does not exist"),
        "{}",
        stderr(&output)
    );

    let output = report(&[dir.path().as_os_str()]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("has no run.mcap"),
        "{}",
        stderr(&output)
    );

    // A recording whose writer was killed: cut before its summary and footer.
    record("c3-sine", &[], dir.path());
    let file = dir.path().join("run.mcap");
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(&file, &bytes[..bytes.len() / 2]).unwrap();
    let output = report(&[file.as_os_str()]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        stderr(&output).contains("unfinished") && stderr(&output).contains("swarm recover"),
        "{}",
        stderr(&output)
    );
    assert!(!dir.path().join("report").join("index.html").exists());
}

/// The check that a figure holds a drawing can fail: a white image, one of grey axes and
/// text, one with a coloured legend but nothing in its plots, and one whose plots hold
/// only the safety radius are judged blank; lines in colour are not.
#[test]
fn blank_figures_are_judged_blank() {
    let (width, height) = (800, 400);
    let image = |paint: &dyn Fn(u32, u32) -> [u8; 3]| Image {
        width,
        height,
        rgb: (0..width * height)
            .map(|i| paint(i % width, i / width))
            .collect(),
    };
    let grey = |x: u32, y: u32| [((x * 7 + y * 3) % 200) as u8; 3];
    assert!(drawn(&image(&|_, _| [255; 3])).is_err());
    assert!(drawn(&image(&grey)).is_err());
    let legend_only = |x: u32, y: u32| {
        if x >= width - LEGEND_WIDTH && y.is_multiple_of(3) {
            [31, 119, 180]
        } else {
            grey(x, y)
        }
    };
    assert!(drawn(&image(&legend_only)).is_err());
    let safety_line = |x: u32, y: u32| if y / 2 == 100 { ALARM } else { grey(x, y) };
    assert!(drawn(&image(&safety_line)).is_err());
    let lines = |x: u32, y: u32| match (x + 2 * y) % 150 {
        0 | 1 => [31, 119, 180],
        2 => [255, 127, 14],
        _ => grey(x, y),
    };
    assert!(drawn(&image(&lines)).is_ok());
}
