//! End-to-end checks of `flexarm report`: the page (every section, Table 1's values,
//! inline SVG figures, no network resource), then the page in headless Chromium: it
//! loads without script errors and every figure has a non-zero box (the page's own
//! render check, read from the DOM and the console), and a screenshot at a fixed size
//! shows it.
//!
//! Chromium is Debian's package at /usr/bin/chromium (`scripts/install-chromium.sh`).
//! Without it the browser checks are skipped with a message on stderr, unless
//! `FLEXARM_REQUIRE_CHROMIUM=1` (as in CI), which makes its absence a failure.

use std::fs::{self, File};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const CHROMIUM: &str = "/usr/bin/chromium";

/// Longest time one Chromium run may take before it is killed.
const CHROMIUM_TIMEOUT: Duration = Duration::from_secs(90);

/// The screenshot's window size.
const WINDOW: (u32, u32) = (1280, 2400);

/// The section ids, in order.
const SECTIONS: [&str; 11] = [
    "about",
    "parameters",
    "table-1",
    "convergence",
    "modes",
    "finite-motion",
    "mesh-convergence",
    "diagnostics",
    "model-choice",
    "sub-impacts",
    "recontact",
];

/// A fresh scratch directory for this test process.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flexarm-report-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn flexarm(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("the binary runs")
}

/// The report, generated once (`--quick`) for all the tests of this file.
struct Report {
    dir: PathBuf,
    html: String,
    stdout: String,
}

fn report() -> &'static Report {
    static REPORT: OnceLock<Report> = OnceLock::new();
    REPORT.get_or_init(|| {
        let dir = scratch("page");
        let started = Instant::now();
        let out = flexarm(&["report", "--quick", "--out", "out"], &dir);
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(
            out.status.success(),
            "flexarm report failed: {}\n{stdout}",
            String::from_utf8_lossy(&out.stderr)
        );
        eprintln!(
            "flexarm report --quick: {:.2} s; {}",
            started.elapsed().as_secs_f64(),
            stdout.trim()
        );
        let dir = dir.join("out");
        let html = fs::read_to_string(dir.join("index.html")).expect("index.html written");
        Report { dir, html, stdout }
    })
}

/// The HTML of one `<section>`.
fn section<'a>(html: &'a str, id: &str) -> &'a str {
    let open = format!("<section id=\"{id}\">");
    let start = html
        .find(&open)
        .unwrap_or_else(|| panic!("section {id} missing"));
    let end = html[start..].find("</section>").expect("section closes") + start;
    &html[start..end]
}

#[test]
fn prints_the_path_and_the_wall_time() {
    let r = report();
    let line = r.stdout.lines().next().unwrap_or("");
    assert!(
        line.starts_with("wrote out/index.html (") && line.contains(" kB) in "),
        "{line}"
    );
    assert!(line.contains(" s (computations "), "{line}");
    let mut leftovers: Vec<_> = fs::read_dir(&r.dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    leftovers.sort();
    assert_eq!(
        leftovers,
        [".flexarm.lock", "index.html"],
        "only the page and the directory's lock, no temporary file"
    );
    // Nor a staging directory beside it.
    let siblings: Vec<_> = fs::read_dir(r.dir.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(siblings.is_empty(), "{siblings:?}");
}

#[test]
fn has_every_section_in_order_with_a_heading() {
    let html = &report().html;
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.trim_end().ends_with("</html>"));
    let mut last = 0;
    for (i, id) in SECTIONS.iter().enumerate() {
        let at = html
            .find(&format!("<section id=\"{id}\">"))
            .unwrap_or_else(|| panic!("section {id} missing"));
        assert!(at > last, "section {id} out of order");
        last = at;
        let s = section(html, id);
        assert!(s.contains(&format!("<h2>{}. ", i + 1)), "heading of {id}");
        assert!(
            html.contains(&format!("<a href=\"#{id}\">")),
            "contents link to {id}"
        );
    }
    // Header: title, citation, version, date.
    assert!(html.contains("<h1>Impulsive dynamics of a flexible arm"));
    assert!(html.contains("Kövecses, W. L. Cleghorn"));
    assert!(html.contains("<i>Journal of Sound and Vibration</i> 269 (2004) 183–195"));
    assert!(html.contains(&format!("flexarm {}", env!("CARGO_PKG_VERSION"))));
    assert!(html.contains(" (UTC)"));
    assert!(html.contains("Quick mode"), "a quick page says so");
}

#[test]
fn table_1_shows_the_paper_ours_and_the_exact_values() {
    let t = section(&report().html, "table-1");
    // The paper's printed values.
    for printed in [
        "-0.002694259",
        "-1.34875e-6",
        "-1.10525e-9",
        "-1.73e-12",
        "-0.356824511",
        "-0.360333552",
        "-0.360856424",
        "-0.361117939",
        "-0.361904762",
    ] {
        assert!(t.contains(printed), "paper's {printed}");
    }
    // Ours (and the exact FE values, which agree to all ten digits).
    for ours in [
        "-0.002694258616",
        "-1.348756303e-6",
        "-1.105910026e-9",
        "-1.138770852e-12",
        "-0.3568245108",
        "-0.3603335523",
        "-0.3608564237",
        "-0.3611179391",
        "-0.3619047619",
    ] {
        assert!(t.matches(ours).count() >= 1, "ours {ours}");
    }
    assert_eq!(t.matches("-1.105910026e-9").count(), 2, "ours and exact");
    // Four tip rates, two joint rates and the continuous tip rate agree; the two
    // round-off joint rates are marked as such; nothing disagrees.
    assert_eq!(
        t.matches("title=\"agrees in every printed digit\"").count(),
        7
    );
    assert_eq!(t.matches("title=\"at the paper's round-off\"").count(), 2);
    assert!(!t.contains("title=\"differs\""));
    assert!(t.contains("6 of the 6 printed entries"));
}

#[test]
fn the_other_sections_carry_their_numbers() {
    let html = &report().html;
    let p = section(html, "parameters");
    for value in ["0.725", "0.874", "1.3233", "0.55", "17.355", "1.05"] {
        assert!(p.contains(value), "parameter {value}");
    }
    // Every value the paper does not give is marked.
    assert!(p.contains("Assumed, not given in the paper"));
    for assumed in [
        "0.08 N m",
        "0.1 N m",
        "0.005 N m s/rad",
        "0.001 rad/s",
        "α = 0.2 1/s",
        "rtol and atol are not used",
        "linear: the constant mass matrix",
        "interpolated onto the",
        "at rest, undeformed",
        "μ<sub>s</sub> = 0.05",
    ] {
        let at = p
            .find(assumed)
            .unwrap_or_else(|| panic!("assumed {assumed}"));
        let row = p[..at].rfind("<tr").unwrap();
        assert!(
            p[row..at].starts_with("<tr class=\"assumed\">"),
            "{assumed} in an assumed row"
        );
    }
    let c = section(html, "convergence");
    assert!(c.contains("<td>10000</td>"));
    assert!(c.contains("1.000"), "first order");
    let m = section(html, "modes");
    assert!(m.contains("Joint locked") && m.contains("Joint free"));
    assert!(m.contains("1.6982963"), "first locked frequency, Hz");
    let f = section(html, "finite-motion");
    for variant in [
        "(a) default",
        "(b) no friction",
        "(c) no damping",
        "(d) detachment",
    ] {
        assert!(f.contains(variant), "variant {variant}");
    }
    let d = section(html, "diagnostics");
    assert!(d.contains("energy-balance error") && d.contains("momentum-balance error"));
    assert!(d.contains("-0.27550000"), "angular momentum of the event");
    let k = section(html, "model-choice");
    assert!(k.contains("stiffened") && k.contains("paper (Eq. 15)"));
    assert!(k.contains("The paper model diverges"));
}

/// The cells of the body rows of the first table in `html`.
fn table_rows(html: &str) -> Vec<Vec<&str>> {
    let start = html.find("<tbody>").expect("a table body");
    let end = html[start..].find("</tbody>").expect("the body closes") + start;
    html[start..end]
        .split("<tr>")
        .skip(1)
        .map(|row| {
            row.split("<td>")
                .skip(1)
                .map(|cell| &cell[..cell.find("</td>").expect("the cell closes")])
                .collect()
        })
        .collect()
}

#[test]
fn the_finite_motion_converges_in_n_for_every_initial_state() {
    let html = &report().html;
    let m = section(html, "mesh-convergence");
    assert!(m.contains("<h2>7. Convergence of the finite motion in N</h2>"));
    assert!(m.contains("“5–10 elements is sufficient”"));
    assert!(m.contains("exact propagator"));
    // --quick: N = 5, 10, 20 for each of the three initial states, in that order.
    let states = ["continuous", "finite_element", "projected"];
    let counts = ["5", "10", "20"];
    let rows = table_rows(m);
    let labels: Vec<(&str, &str)> = rows.iter().map(|r| (r[0], r[1])).collect();
    let expected: Vec<(&str, &str)> = states
        .iter()
        .flat_map(|s| counts.iter().map(move |n| (*s, *n)))
        .collect();
    assert_eq!(labels, expected);
    assert!(m.contains("Δ vs N = 20"), "the finest quick mesh");
    for row in &rows {
        // Initial state, N, then value, Δ and order of three quantities.
        assert_eq!(row.len(), 11, "{row:?}");
        for cell in [row[2], row[5], row[8]] {
            let v: f64 = cell.parse().unwrap_or_else(|_| panic!("{cell} in {row:?}"));
            assert!(v.is_finite());
        }
    }
    for state in states {
        let angle = |n: &str| -> f64 {
            let row = rows.iter().find(|r| r[0] == state && r[1] == n).unwrap();
            row[2].parse().unwrap()
        };
        let (a5, a10, a20) = (angle("5"), angle("10"), angle("20"));
        let finest = a20;
        // The N = 20 final angle is closer to the finest value than N = 5's, and the
        // successive differences shrink.
        assert!(
            (a20 - finest).abs() < (a5 - finest).abs(),
            "{state}: {a5} {a20}"
        );
        assert!(
            (a20 - a10).abs() < (a10 - a5).abs(),
            "{state}: {a5} {a10} {a20}"
        );
        // The joint comes to rest within the 10 s at every N.
        for n in counts {
            let row = rows.iter().find(|r| r[0] == state && r[1] == n).unwrap();
            let settle: f64 = row[5].parse().unwrap();
            assert!(settle > 0.0 && settle < 10.0, "{state} N = {n}: {settle}");
        }
    }
    // The interpretation, from the numbers.
    assert!(
        m.contains("converge"),
        "which initial state converges fastest"
    );
    assert!(m.contains("Relative to N = 20, N = 10 differs"));
    // The integrators: the paper scenario's runs and the linear mesh study by the exact
    // propagator (integrator = "auto"), and the wall strike of Section 10 too (its held
    // phases on RADAU5), the stiffened mesh study and the nonlinear models of Section 9 by
    // RADAU5, the paper model of Section 9 by the DOP853 its scenario names, the re-contact
    // of Section 11 by the exact propagator (its held phases on RADAU5).
    let used = "the exact propagator in Sections 6, 7, 8, 9, 10 and 11, RADAU5 in Sections 7 \
                and 9, DOP853 in Section 9";
    assert!(section(html, "about").contains(used));
    assert!(section(html, "parameters").contains(used));
}

#[test]
fn the_stiffened_model_converges_in_n_beside_the_linear_model() {
    let html = &report().html;
    let m = section(html, "mesh-convergence");
    let start = m
        .find("<h3 id=\"mesh-stiffened\">")
        .expect("the stiffened model's mesh study");
    let s = &m[start..];
    assert!(s.contains("RADAU5") && s.contains("the default of user scenarios"));
    // Its own table, after the linear one: N = 5, 10, 20 from the projected initial state.
    let rows = table_rows(s);
    let labels: Vec<(&str, &str)> = rows.iter().map(|r| (r[0], r[1])).collect();
    assert_eq!(
        labels,
        [
            ("stiffened, projected", "5"),
            ("stiffened, projected", "10"),
            ("stiffened, projected", "20")
        ]
    );
    assert!(s.contains("Δ vs N = 20"), "the finest quick mesh");
    for row in &rows {
        assert_eq!(row.len(), 11, "{row:?}");
        for cell in [row[2], row[5], row[8]] {
            let v: f64 = cell.parse().unwrap_or_else(|_| panic!("{cell} in {row:?}"));
            assert!(v.is_finite(), "{cell} in {row:?}");
        }
        let settle: f64 = row[5].parse().unwrap();
        assert!(settle > 0.0 && settle < 10.0, "{row:?}");
    }
    // The stiffening changes the final angle little: within 1 % of the linear model's.
    let linear = table_rows(m);
    for (stiff, n) in rows.iter().zip(["5", "10", "20"]) {
        let lin = linear
            .iter()
            .find(|r| r[0] == "projected" && r[1] == n)
            .expect("the linear projected row");
        let (a, b): (f64, f64) = (stiff[2].parse().unwrap(), lin[2].parse().unwrap());
        assert!(((a - b) / b).abs() < 0.01, "N = {n}: {a} against {b}");
    }
    // The comparison with the linear model, from the numbers.
    assert!(s.contains("for the linear model"), "the comparison");
    assert!(s.contains("stiffened model converges"));
    assert!(s.contains("N = 10 suffices") || s.contains("N = 10 does not suffice"));
}

#[test]
fn the_wall_strike_rebounds_in_trains_of_sub_impacts_on_every_mesh() {
    let html = &report().html;
    let w = section(html, "sub-impacts");
    assert!(w.contains("<h2>10. Sub-impacts: the tip strikes a wall</h2>"));
    assert!(
        w.contains("scenarios/wall-strike.toml") && w.contains("EXACT (its held phases on RADAU5)")
    );
    assert!(section(html, "about").contains("scenarios/wall-strike.toml"));
    // --quick: N = 10 and 20, one row each: N, impacts, trains, Σ Λn, its change, energy
    // dissipated, first impact's time and impulse, first held, last impact, the two balance
    // errors.
    let rows = table_rows(w);
    let counts: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(counts, ["10", "20"]);
    let value = |cell: &str| -> f64 {
        cell.parse()
            .unwrap_or_else(|_| panic!("{cell} is not a number"))
    };
    let mut first_times = Vec::new();
    for row in &rows {
        assert_eq!(row.len(), 12, "{row:?}");
        let impacts: usize = row[1].parse().unwrap();
        assert!(impacts > 10, "{row:?}");
        // Every train ends with a held impact (none is marked "not held"), and the trains
        // hold every impact.
        let trains: Vec<usize> = row[2]
            .split(" + ")
            .map(|t| t.parse().unwrap_or_else(|_| panic!("train {t} in {row:?}")))
            .collect();
        assert!(
            !trains.is_empty() && trains.iter().all(|&n| n >= 1),
            "{row:?}"
        );
        assert_eq!(trains.iter().sum::<usize>(), impacts, "{row:?}");
        let (total, dissipated) = (value(row[3]), value(row[5]));
        assert!(total > 0.0 && dissipated > 0.0, "{row:?}");
        // The first impact comes first, the tip is held later, the last impact last, all
        // within the 0.3 s simulated.
        let (first, impulse, held, last) =
            (value(row[6]), value(row[7]), value(row[8]), value(row[9]));
        assert!(impulse > 0.0 && impulse <= total, "{row:?}");
        assert!(
            0.0 < first && first < held && held <= last && last < 0.3,
            "{row:?}"
        );
        first_times.push(first);
        // The balances close across the impacts.
        assert!(value(row[10]) < 1e-6 && value(row[11]) < 1e-6, "{row:?}");
    }
    assert_eq!(rows[0][4], "–");
    assert!(rows[1][4].ends_with(" %"), "{:?}", rows[1]);
    // The approach is the same on both meshes.
    assert!(
        (first_times[0] - first_times[1]).abs() < 1e-9,
        "{first_times:?}"
    );
    // The first impacts, mesh by mesh: N, then time and impulse of each, in time order.
    let start = w.find("<h3>The first").expect("the first impacts' table");
    let first = table_rows(&w[start..]);
    assert_eq!(first.len(), 2);
    for row in &first {
        assert!(row.len() >= 5 && row.len() % 2 == 1, "{row:?}");
        let times: Vec<f64> = row[1..].iter().step_by(2).map(|c| value(c)).collect();
        assert!(times.windows(2).all(|t| t[0] < t[1]), "{row:?}");
        assert!(
            row[2..].iter().step_by(2).all(|c| value(c) > 0.0),
            "{row:?}"
        );
    }
    // The impact train and the gap, one series per mesh.
    for id in ["fig-impact-train", "fig-wall-gap"] {
        let at = w
            .find(&format!("<figure id=\"{id}\">"))
            .unwrap_or_else(|| panic!("figure {id}"));
        let fig = &w[at..at + w[at..].find("</figure>").unwrap()];
        assert!(fig.contains("<svg "), "{id}: an inline SVG");
        for label in ["N = 10", "N = 20"] {
            assert!(fig.contains(label), "{id}: series {label}");
        }
    }
    assert!(w.contains("held (plastic), every N"));
    assert!(w.contains("normal impulse Λₙ (N s)") && w.contains("gap n·(r − p) (mm)"));
    // The interpretation, from the numbers.
    assert!(w.contains("The first impact comes at t = "));
    assert!(w.contains("sub-impacts"));
}

#[test]
fn the_struck_ball_returns_onto_the_face_on_every_mesh() {
    let html = &report().html;
    let c = section(html, "recontact");
    assert!(c.contains("<h2>11. Re-contact: the object struck again</h2>"));
    assert!(
        c.contains("scenarios/recontact.toml")
            && c.contains("every mode kept, by EXACT (its held phases on RADAU5)")
    );
    assert!(section(html, "about").contains("scenarios/recontact.toml"));
    let value = |cell: &str| -> f64 {
        cell.parse()
            .unwrap_or_else(|_| panic!("{cell} is not a number"))
    };
    // The cells after the labels: impacts, held, Σ Λn (its change, `at` = 1), energy
    // dissipated, first re-contact's time and impulse, last impact, the ball at the end,
    // its gap, the two balance errors, the steps.
    let check = |row: &[&str], at: usize| {
        let impacts: usize = row[0].parse().unwrap_or_else(|_| panic!("{row:?}"));
        let held: usize = row[1].parse().unwrap_or_else(|_| panic!("{row:?}"));
        assert!(impacts >= 1 && held <= impacts, "{row:?}");
        let total = value(row[2]);
        let row = &row[at..];
        let (dissipated, first, impulse, last) =
            (value(row[3]), value(row[4]), value(row[5]), value(row[6]));
        assert!(total > 0.0 && dissipated > 0.0, "{row:?}");
        assert!(impulse > 0.0 && impulse <= total, "{row:?}");
        if impacts > 1 {
            assert!(total > impulse, "{row:?}");
        }
        assert!(0.0 < first && first <= last && last < 0.3, "{row:?}");
        // Free at the end (ahead of the face), or held from a time after the first impact.
        match row[7].strip_prefix("held from ") {
            Some(t) => {
                let t = value(t.trim_end_matches(" s"));
                assert!(first <= t && t < 0.3, "{row:?}");
            }
            None => {
                assert_eq!(row[7], "free", "{row:?}");
                assert!(value(row[8]) > 0.0, "{row:?}");
            }
        }
        // The balances close across the impacts.
        assert!(value(row[9]) < 1e-6 && value(row[10]) < 1e-6, "{row:?}");
        // (The exact propagation steps only in its held phases, on RADAU5.)
        let steps: u64 = row[11].parse().unwrap_or_else(|_| panic!("{row:?}"));
        assert!(steps > 0 || held == 0, "{row:?}");
    };
    // --quick: N = 10, one row: N, then the cells with the change against the previous N.
    let rows = table_rows(c);
    let counts: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(counts, ["10"]);
    for row in &rows {
        assert_eq!(row.len(), 14, "{row:?}");
        check(&row[1..], 1);
        let impacts: usize = row[1].parse().unwrap();
        assert!(impacts > 10, "a train of re-contacts: {row:?}");
    }
    assert_eq!(rows[0][4], "–");
    // The variant with e = 0.3 on N = 10: e, N, then the cells without the change.
    let start = c
        .find("<h3>With restitution e = 0.3</h3>")
        .expect("the variant's table");
    let variant = table_rows(&c[start..]);
    assert_eq!(variant.len(), 1);
    assert_eq!((variant[0][0], variant[0][1]), ("0.3", "10"));
    assert_eq!(variant[0].len(), 14, "{:?}", variant[0]);
    check(&variant[0][2..], 0);
    // The impact train.
    let at = c
        .find("<figure id=\"fig-recontact-train\">")
        .expect("the impact train");
    let fig = &c[at..at + c[at..].find("</figure>").unwrap()];
    assert!(fig.contains("<svg ") && fig.contains("normal impulse Λₙ (N s)"));
    assert!(fig.contains("N = 10, e = 0: held (plastic)") && fig.contains("N = 10, e = 0.3"));
    // The interpretation, from the numbers.
    assert!(c.contains("The ball returns onto the face "));
    assert!(c.contains("The first re-contact comes "));
    assert!(c.contains("With e = 0.3 the ball"));
}

#[test]
fn is_self_contained_with_inline_svg_figures() {
    let html = &report().html;
    assert!(!html.contains("http://") && !html.contains("https://"));
    for tag in [
        "<img", "<link", "<iframe", "<object", "<embed", " src=", "url(",
    ] {
        assert!(!html.contains(tag), "{tag}");
    }
    assert!(html.contains("Content-Security-Policy\" content=\"default-src 'none'"));
    let figures = html.matches("<figure").count();
    let svgs: Vec<&str> = html.split("<svg ").skip(1).collect();
    assert!(figures >= 6, "{figures} figures");
    assert_eq!(svgs.len(), figures, "one inline SVG per figure");
    for (i, svg) in svgs.iter().enumerate() {
        let body = &svg[..svg.find("</svg>").expect("svg closes")];
        assert!(body.contains("viewBox=\""), "figure {i}: viewBox");
        assert!(body.contains("<title>"), "figure {i}: title");
        assert!(
            body.matches("<polyline").count() > 10,
            "figure {i}: has lines"
        );
        assert!(body.matches("<text").count() > 5, "figure {i}: has labels");
        assert!(body.len() > 5_000, "figure {i}: {} bytes", body.len());
    }
}

#[test]
fn refuses_an_output_path_that_is_a_file() {
    let dir = scratch("refuse");
    fs::write(dir.join("taken"), "x").unwrap();
    let out = flexarm(&["report", "--quick", "--out", "taken"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("error: cannot create output directory taken"),
        "{stderr}"
    );
}

// ---- Headless Chromium -------------------------------------------------------------

/// Whether the browser checks run: Chromium is there, or required (then its absence
/// fails).
fn chromium_available() -> bool {
    if Path::new(CHROMIUM).exists() {
        return true;
    }
    if std::env::var("FLEXARM_REQUIRE_CHROMIUM").is_ok_and(|v| v == "1") {
        panic!(
            "FLEXARM_REQUIRE_CHROMIUM=1 but {CHROMIUM} is missing: run scripts/install-chromium.sh"
        );
    }
    eprintln!("skipped: {CHROMIUM} not found (scripts/install-chromium.sh installs it)");
    false
}

/// What one Chromium run printed.
struct Browser {
    status: ExitStatus,
    stdout: String,
    stderr: String,
}

/// Runs headless Chromium with a fresh profile in `work`, killing its process group
/// after `CHROMIUM_TIMEOUT` (None then).
fn chromium_once(work: &Path, args: &[String]) -> Option<Browser> {
    let profile = work.join("profile");
    let _ = fs::remove_dir_all(&profile);
    fs::create_dir_all(&profile).unwrap();
    let (out_path, err_path) = (work.join("stdout.txt"), work.join("stderr.txt"));
    let mut child = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .stdin(Stdio::null())
        .stdout(File::create(&out_path).unwrap())
        .stderr(File::create(&err_path).unwrap())
        .process_group(0)
        .spawn()
        .expect("chromium starts");
    let deadline = Instant::now() + CHROMIUM_TIMEOUT;
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            // Still running, so its process group (its own id) is ours: end the browser
            // and its helper processes.
            let _ = Command::new("kill")
                .args(["-KILL", &format!("-{}", child.id())])
                .stderr(Stdio::null())
                .status();
            let _ = child.wait();
            eprintln!("chromium timed out after {CHROMIUM_TIMEOUT:?}");
            return None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let _ = fs::remove_dir_all(&profile);
    Some(Browser {
        status,
        stdout: fs::read_to_string(&out_path).unwrap_or_default(),
        stderr: fs::read_to_string(&err_path).unwrap_or_default(),
    })
}

/// Runs Chromium until `done` accepts the result, at most twice (a first start on a
/// busy machine may time out).
fn chromium(work: &Path, args: &[String], done: impl Fn(&Browser) -> bool) -> Browser {
    for attempt in 1..=2 {
        if let Some(b) = chromium_once(work, args) {
            if done(&b) || attempt == 2 {
                return b;
            }
            eprintln!("chromium attempt {attempt} incomplete: {}", b.status);
        }
    }
    panic!("chromium did not finish in two attempts");
}

fn page_url() -> String {
    let path = fs::canonicalize(report().dir.join("index.html")).unwrap();
    format!("file://{}", path.display())
}

#[test]
fn loads_in_headless_chromium_without_errors_and_draws_every_figure() {
    let html = &report().html;
    if !chromium_available() {
        return;
    }
    let work = scratch("dom");
    let args = vec![
        "--virtual-time-budget=5000".to_string(),
        "--dump-dom".to_string(),
        page_url(),
    ];
    let b = chromium(&work, &args, |b| b.stdout.contains("data-render-check="));
    assert!(b.status.success(), "chromium: {}\n{}", b.status, b.stderr);
    let svgs = html.matches("<svg ").count();
    let expected = format!("ok svg={svgs} empty=0 errors=0");
    assert!(
        b.stdout
            .contains(&format!("data-render-check=\"{expected}\"")),
        "render check in the DOM: {}",
        b.stdout
            .split("data-render-check=")
            .nth(1)
            .map_or("(none)", |s| &s[..s.len().min(60)])
    );
    // The page's own console line arrived (so console output is captured), and it is
    // the only console output: no script error, no refused resource.
    let console: Vec<&str> = b
        .stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .collect();
    assert!(
        console
            .iter()
            .any(|l| l.contains(&format!("flexarm-report-check: {expected}"))),
        "console marker missing:\n{}",
        b.stderr
    );
    assert_eq!(
        console.len(),
        1,
        "other console output:\n{}",
        console.join("\n")
    );
    for bad in ["Uncaught", "Refused to", "Content Security Policy"] {
        assert!(!b.stderr.contains(bad), "{bad}:\n{}", b.stderr);
    }
}

#[test]
fn screenshot_in_headless_chromium_has_the_window_size_and_shows_the_page() {
    report();
    if !chromium_available() {
        return;
    }
    let work = scratch("shot");
    let png = work.join("report.png");
    let args = vec![
        format!("--window-size={},{}", WINDOW.0, WINDOW.1),
        format!("--screenshot={}", png.display()),
        page_url(),
    ];
    let b = chromium(&work, &args, |_| png.exists());
    assert!(b.status.success(), "chromium: {}\n{}", b.status, b.stderr);
    let img = image::open(&png)
        .unwrap_or_else(|e| panic!("{}: {e}", png.display()))
        .to_rgb8();
    assert_eq!(img.dimensions(), WINDOW);
    let pixels = u64::from(WINDOW.0) * u64::from(WINDOW.1);
    let colours: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    let ink = img
        .pixels()
        .filter(|p| p.0.iter().any(|&c| c < 200))
        .count() as u64;
    // Saturated pixels: the links, the rule under the title, the assumed badges.
    let coloured = img
        .pixels()
        .filter(|p| {
            let (lo, hi) = (p.0.iter().min().unwrap(), p.0.iter().max().unwrap());
            hi - lo > 80
        })
        .count();
    eprintln!(
        "screenshot {}: {} colours, {:.2} % ink, {coloured} coloured pixels",
        png.display(),
        colours.len(),
        100.0 * ink as f64 / pixels as f64
    );
    assert!(colours.len() > 200, "only {} colours", colours.len());
    assert!(ink * 100 > pixels, "only {ink} dark pixels: blank page?");
    assert!(ink * 4 < pixels, "{ink} dark pixels: not a white page?");
    assert!(coloured > 2_000, "only {coloured} coloured pixels");
    // The page background is white at the margins.
    assert_eq!(img.get_pixel(3, WINDOW.1 / 2).0, [255, 255, 255]);
}
