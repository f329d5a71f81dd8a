//! The eleven sections of the report, each a function from the [`Results`] to HTML.

use super::compute::{
    CONVERGENCE_COUNTS, DETACHMENT_COEFFICIENT, QUICK_DURATION, RecontactStudy, Results, Run,
    SCAN_DURATION, SCAN_MODELS, SCAN_SPEEDS, initial_state_name,
};
use super::html::{esc, figure, section, table, text_table};
use crate::format::num;
use crate::plot::{Chart, Scale, Series, Style};
use anyhow::Result;
use flexarm::dynamics::recontact::gap as recontact_gap;
use flexarm::dynamics::stops::{Impact, ImpactRegime};
use flexarm::dynamics::walls::{MIN_IMPACT_INTERVAL, Tip};
use flexarm::dynamics::{InitialState, Integrator, Model, ObjectContact, Sample, Summary};
use flexarm::impulse::Outcome;
use flexarm::impulse::convergence::order_from_three;
use flexarm::reference::{CONTINUOUS_TIP_RATE, ROUND_OFF_ROWS, agrees_in_printed_digits};
use std::fmt::Write as _;

/// Section ids and headings, in order (the contents list and the tests use them).
pub const SECTIONS: [(&str, &str); 11] = [
    ("about", "1. What this is"),
    ("parameters", "2. Parameters"),
    ("table-1", "3. Table 1: the impulsive motion"),
    ("convergence", "4. Convergence to the analytical solution"),
    ("modes", "5. Natural frequencies after the capture"),
    ("finite-motion", "6. Finite motion: Figs. 2 and 3"),
    (
        "mesh-convergence",
        "7. Convergence of the finite motion in N",
    ),
    ("diagnostics", "8. Diagnostics: energy and momentum"),
    ("model-choice", "9. Model choice: the kinetic energy"),
    ("sub-impacts", "10. Sub-impacts: the tip strikes a wall"),
    ("recontact", "11. Re-contact: the object struck again"),
];

/// The number of the section with id `id` (for cross-references in the text).
fn number(id: &str) -> usize {
    SECTIONS
        .iter()
        .position(|(i, _)| *i == id)
        .map_or(0, |k| k + 1)
}

/// Bottom of the convergence figure's error axis.
const CONVERGENCE_FLOOR: f64 = 1e-16;

/// A number with `digits` significant digits, trailing zeros dropped.
fn short(x: f64, digits: usize) -> String {
    let s = num(x, digits);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A number for prose: `digits` significant digits (trailing zeros dropped), a true
/// minus sign and a superscript exponent. Table cells use [`num`]'s plain form.
fn sci(x: f64, digits: usize) -> String {
    let s = num(x, digits);
    let s = match s.split_once('e') {
        Some((m, e)) => {
            let m = if m.contains('.') {
                m.trim_end_matches('0').trim_end_matches('.')
            } else {
                m
            };
            format!("{m}×10<sup>{e}</sup>")
        }
        None => short(x, digits),
    };
    s.replace('-', "−")
}

/// A number for prose: the true minus sign.
fn minus(text: String) -> String {
    text.replace('-', "−")
}

/// Relative difference |a − b| / |b|.
fn relative(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        (a - b).abs()
    } else {
        ((a - b) / b).abs()
    }
}

fn heading(i: usize) -> String {
    esc(SECTIONS[i].1)
}

/// 1. Title, citation, what flexarm computes, version and date.
pub fn header(r: &Results, version: &str, date: &str) -> String {
    let mut out = String::from("<header>\n");
    out.push_str("<h1>Impulsive dynamics of a flexible arm: a reproduction with flexarm</h1>\n");
    out.push_str(
        "<p class=\"citation\">Reproduces J. Kövecses, W. L. Cleghorn, “Impulsive dynamics of a \
         flexible arm: analytical and numerical solutions”, <i>Journal of Sound and Vibration</i> \
         269 (2004) 183–195.</p>\n",
    );
    let _ = writeln!(
        out,
        "<p class=\"meta\">flexarm {} · generated {} (UTC) · computed in {} s on {} threads{}</p>",
        esc(version),
        esc(date),
        short(r.compute_wall, 3),
        r.threads,
        if r.quick { " · quick mode" } else { "" }
    );
    out.push_str("</header>\n");
    out.push_str("<nav><ol>");
    for (id, title) in SECTIONS {
        let title = title.split_once(". ").map_or(title, |(_, t)| t);
        let _ = write!(out, "<li><a href=\"#{id}\">{}</a></li>", esc(title));
    }
    out.push_str("</ol></nav>\n");
    let mut body = format!(
        "<p>flexarm models the paper's system — a rigid hub on a revolute joint moving in a \
         horizontal plane, a uniform Euler–Bernoulli link clamped to it, and an end-effector \
         point mass — when the tip captures or collides with an object. It computes the jumps \
         of the velocities in the impulsive event in two independent ways: in closed form for \
         the continuous beam (the paper's Eqs. 20–25, rederived from Jourdain's principle; the \
         printed Eq. 24 has three sign errors) and with a finite-element model of cubic \
         Hermite elements with consistent mass, solved in O(N) with a banded factorization. It \
         then integrates the finite motion after the event — the FE equations of motion with \
         Karnopp stick–slip joint friction and Rayleigh damping of the link — with \
         Dormand–Prince Runge–Kutta methods and event location or, for the linear model with \
         a free hub, with flexarm's exact propagator: the closed-form solution of the then \
         piecewise linear time-invariant equations between located joint-mode switches, \
         without time steps or tolerances. On this page: {}. Every number and figure on \
         this page was computed by <code>flexarm report</code> from the built-in paper \
         scenario (<code>scenarios/paper-capture.toml</code>; Section {} also from \
         <code>scenarios/kane-spin-up.toml</code>, Section {} from \
         <code>scenarios/wall-strike.toml</code>, Section {} from \
         <code>scenarios/recontact.toml</code>) when the page was generated.</p>\n",
        integrator_use_text(r),
        number("model-choice"),
        number("sub-impacts"),
        number("recontact")
    );
    if r.quick {
        let _ = writeln!(
            body,
            "<p class=\"warning\">Quick mode (<code>--quick</code>): the finite-motion runs of \
             the paper scenario stop at {} s instead of {} s, so Fig. 3 and the settle times \
             do not cover the paper's 10 s (the mesh study of Section {} runs the whole {} s, \
             on N ≤ {} elements only; the wall strike of Section {} on N ≤ {}, the re-contact \
             of Section {} on N ≤ {}). Run \
             <code>flexarm report</code> without <code>--quick</code> for the full \
             figures.</p>",
            short(QUICK_DURATION, 3),
            short(r.scenario.motion.settings.duration, 3),
            number("mesh-convergence"),
            short(r.mesh.duration, 3),
            r.mesh.counts.last().copied().unwrap_or(0),
            number("sub-impacts"),
            r.walls.counts.last().copied().unwrap_or(0),
            number("recontact"),
            r.recontact.counts.last().copied().unwrap_or(0)
        );
    }
    out.push_str(&section(SECTIONS[0].0, &heading(0), &body));
    out
}

/// The finite-motion runs each section shows, by section id.
fn runs_by_section(r: &Results) -> [(&'static str, Vec<&Run>); 6] {
    let mesh = r.mesh.all_runs().collect();
    let models = std::iter::once(r.default_run())
        .chain(&r.models)
        .chain(&r.kane_runs)
        .collect();
    [
        ("finite-motion", r.variants.iter().collect()),
        ("mesh-convergence", mesh),
        ("diagnostics", r.variants.iter().collect()),
        ("model-choice", models),
        ("sub-impacts", r.walls.runs.iter().collect()),
        (
            "recontact",
            r.recontact
                .runs
                .iter()
                .chain(&r.recontact.variant)
                .collect(),
        ),
    ]
}

/// "Section 7", "Sections 6 and 8", "Sections 6, 8 and 9".
fn section_list(numbers: &[usize]) -> String {
    let n: Vec<String> = numbers.iter().map(usize::to_string).collect();
    match n.as_slice() {
        [] => String::new(),
        [one] => format!("Section {one}"),
        [init @ .., last] => format!("Sections {} and {last}", init.join(", ")),
    }
}

/// Which method computed the runs of which sections, from the runs' summaries: "RADAU5
/// in Sections 6, 8 and 9, the exact propagator in Section 7".
fn integrator_use_text(r: &Results) -> String {
    let mut used: Vec<(&'static str, Vec<usize>)> = Vec::new();
    for (id, runs) in runs_by_section(r) {
        let n = number(id);
        for run in runs {
            let name = run.run.summary.integrator;
            match used.iter_mut().find(|(m, _)| *m == name) {
                Some((_, numbers)) if numbers.contains(&n) => {}
                Some((_, numbers)) => numbers.push(n),
                None => used.push((name, vec![n])),
            }
        }
    }
    used.iter_mut()
        .for_each(|(_, numbers)| numbers.sort_unstable());
    used.iter()
        .map(|(name, numbers)| {
            let method = match *name {
                "exact" => "the exact propagator",
                "dopri5" => "DOPRI5",
                "radau5" => "RADAU5",
                _ => "DOP853",
            };
            format!("{method} in {}", section_list(numbers))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// One parameter row: quantity, symbol, value, unit, note.
fn param(q: &str, sym: &str, value: String, unit: &str, note: &str) -> Vec<String> {
    vec![esc(q), sym.to_string(), value, esc(unit), note.to_string()]
}

/// 2. Parameters given in the paper, derived, and assumed.
pub fn parameters(r: &Results) -> String {
    let s = &r.scenario;
    let arm = &s.problem.arm;
    let object_mass = s.problem.object.mass().unwrap_or(f64::NAN);
    let v = s.problem.object.velocity;
    let settings = &s.motion.settings;
    let mut body = String::from(
        "<p>The experiment of the paper's Section 5 (after Rhody, Heppler and Golnaraghi, \
         1993): a 0.5 kg object delivered by a rail car is captured by the end effector of the \
         arm. SI units.</p>\n<h3>Given in the paper</h3>\n",
    );
    let given = vec![
        param("beam length", "l", short(arm.length, 6), "m", ""),
        param(
            "cross-sectional area",
            "A",
            sci(arm.area.unwrap_or(f64::NAN), 4),
            "m²",
            "informational: only ρA and EI enter",
        ),
        param(
            "second moment of area",
            "I",
            sci(arm.area_moment, 3),
            "m⁴",
            "",
        ),
        param("Young's modulus", "E", sci(arm.youngs_modulus, 2), "Pa", ""),
        param(
            "linear mass density",
            "ρA",
            short(arm.linear_density, 6),
            "kg/m",
            "",
        ),
        param(
            "hub inertia",
            "J<sub>r</sub>",
            sci(arm.hub_inertia, 5),
            "kg m²",
            "",
        ),
        param(
            "end-effector mass",
            "m<sub>e</sub>",
            short(arm.tip_mass, 6),
            "kg",
            "",
        ),
        param(
            "object mass",
            "m<sub>ob</sub>",
            short(object_mass, 6),
            "kg",
            "",
        ),
        param(
            "velocity difference before capture",
            "q̇<sub>3</sub><sup>−</sup>",
            short(v[1], 6).replace('-', "−"),
            "m/s",
            "object minus end effector, perpendicular to the arm",
        ),
        param(
            "elements in the finite motion",
            "N",
            s.elements.to_string(),
            "",
            "“Ten finite elements were used”",
        ),
        param(
            "integrators",
            "",
            "Dormand–Prince 5(4) and 8(5,3)".into(),
            "",
            &format!(
                "which for which run is not stated. On this page: {}{}",
                integrator_use_text(r),
                if integrator_use_text(r).contains("exact") {
                    " (the exact propagator is flexarm's, not the paper's)"
                } else {
                    ""
                }
            ),
        ),
        param(
            "detachment friction coefficient",
            "μ",
            "0.05".into(),
            "",
            "itself assumed by the paper (“a relatively small static friction coefficient”)",
        ),
        param(
            "output sampling",
            "",
            "500 (Fig. 2), 50 (Fig. 3)".into(),
            "samples/s",
            "",
        ),
    ];
    body.push_str(&text_table(
        &["quantity", "symbol", "value", "unit", "note"],
        &given,
    ));
    body.push_str("<h3>Derived</h3>\n");
    let carried = arm.tip_mass + object_mass;
    let l = arm.length;
    let derived = vec![
        param(
            "flexural rigidity",
            "EI",
            short(arm.flexural_rigidity(), 6),
            "N m²",
            "",
        ),
        param(
            "link mass",
            "m<sub>l</sub> = ρA l",
            short(arm.link_mass(), 6),
            "kg",
            "",
        ),
        param(
            "link inertia about the joint",
            "J<sub>l</sub> = ρA l³/3",
            short(arm.link_inertia(), 6),
            "kg m²",
            "",
        ),
        param(
            "rigid inertia after the capture",
            "J<sub>r</sub> + J<sub>l</sub> + (m<sub>e</sub> + m<sub>ob</sub>) l²",
            short(arm.rigid_inertia() + object_mass * l * l, 6),
            "kg m²",
            "",
        ),
        param(
            "tip mass after the capture",
            "m<sub>e</sub> + m<sub>ob</sub>",
            short(carried, 6),
            "kg",
            "",
        ),
        param(
            "angular momentum brought by the object",
            "m<sub>ob</sub> l |q̇<sub>3</sub><sup>−</sup>|",
            short(object_mass * l * v[1].abs(), 6),
            "kg m²/s",
            "about the joint",
        ),
    ];
    body.push_str(&text_table(
        &["quantity", "symbol", "value", "unit", "note"],
        &derived,
    ));

    let _ = writeln!(
        body,
        "<h3>Assumed, not given in the paper <span class=\"badge\">assumed</span></h3>\n\
         <p>The paper refers to its Refs. [3, 13] for the parameters of the finite motion \
         (“estimated joint friction coefficients, etc.”) and does not print them. The values \
         below are flexarm's choices; the finite-motion results of Sections {}–{} depend on \
         them.</p>",
        number("finite-motion"),
        number("model-choice")
    );
    let badge = "<span class=\"badge\">assumed</span>";
    let mut assumed: Vec<Vec<String>> = Vec::new();
    let mut row = |q: &str, value: String, note: String| {
        assumed.push(vec![format!("{q} {badge}"), value, note]);
    };
    match &s.motion.friction {
        Some(f) => {
            let model = "the paper used Karnopp's “equivalent force method” with friction \
                         values estimated in its Refs. [3, 13]";
            row(
                "joint friction model",
                "Karnopp stick–slip: Coulomb plus viscous torque while slipping, the holding \
                 torque while stuck"
                    .into(),
                esc(model),
            );
            row(
                "Coulomb (kinetic) friction torque τ<sub>c</sub>",
                format!("{} N m", short(f.coulomb_torque, 6)),
                "plausible for a small geared DC-motor hub".into(),
            );
            row(
                "static (breakaway) torque τ<sub>s</sub>",
                format!("{} N m", short(f.static_torque, 6)),
                String::new(),
            );
            row(
                "viscous coefficient b",
                format!("{} N m s/rad", short(f.viscous, 6)),
                String::new(),
            );
            row(
                "stick band Δ",
                format!("{} rad/s", short(f.stick_band, 3)),
                "Karnopp's velocity band (numerical)".into(),
            );
        }
        None => row("joint friction", "none".into(), String::new()),
    }
    match &s.motion.damping {
        Some(d) => {
            let omega = std::f64::consts::TAU * r.modal.locked.exact[0];
            let zeta = d.mass_coefficient / (2.0 * omega) + d.stiffness_coefficient * omega / 2.0;
            row(
                "Rayleigh damping C = α M + β K",
                format!(
                    "α = {} 1/s, β = {} s",
                    short(d.mass_coefficient, 6),
                    sci(d.stiffness_coefficient, 3)
                ),
                format!(
                    "light structural damping: ζ₁ = α/(2ω₁) + βω₁/2 = {} % in the first \
                     joint-locked mode after the capture",
                    short(100.0 * zeta, 3)
                ),
            );
        }
        None => row("Rayleigh damping", "none".into(), String::new()),
    }
    // The method the runs used (`integrator = "auto"` resolved), from the default run.
    let used = r.default_run().run.summary.integrator;
    let auto = if settings.integrator == Integrator::Auto {
        " (<code>integrator = \"auto\"</code>)"
    } else {
        ""
    };
    let sampling = format!("{} samples/s", short(settings.sample_rate, 6));
    let (value, note) = match used {
        "exact" => (
            format!(
                "exact propagation{auto}: closed form between the located joint-mode \
                 switches; rtol and atol are not used"
            ),
            format!("output at {sampling}"),
        ),
        explicit => (
            format!(
                "{}{auto}, rtol = {}, atol = {}",
                match explicit {
                    "dopri5" => "DOPRI5, Dormand–Prince 5(4)",
                    "radau5" => "RADAU5, Radau IIA of order 5 (implicit)",
                    _ => "DOP853, Dormand–Prince 8(5,3)",
                },
                sci(settings.rtol, 2),
                sci(settings.atol, 2)
            ),
            format!(
                "largest step: {}; dense output at {sampling}",
                settings
                    .max_step
                    .map_or("unlimited".to_string(), |h| format!("{} s", short(h, 4))),
            ),
        ),
    };
    row("integrator and tolerances", value, note);
    let model = match settings.model {
        Model::Linear => "linear: the constant mass matrix of the undeformed arm",
        Model::Paper => "paper: Eq. (15) as printed",
        Model::Stiffened => "stiffened: Eq. (15) plus geometric stiffening",
        Model::GeometricallyExact => {
            "geometrically_exact: an ANCF cable, no small-deflection truncation"
        }
    };
    row(
        "kinetic-energy model",
        esc(model),
        format!(
            "the three models are compared in Section {}",
            number("model-choice")
        ),
    );
    let initial = match settings.initial_state {
        InitialState::Continuous => {
            "the analytical post-event velocities (the paper's choice), interpolated onto the \
             mesh by flexarm: q̇<sub>1</sub><sup>+</sup>, ẇ<sup>+</sup>(x<sub>j</sub>) and \
             ẇ<sup>+</sup>′(x<sub>j</sub>) at interior nodes, q̇<sub>6</sub><sup>+</sup> at the \
             tip node"
        }
        InitialState::FiniteElement => "the FE impulsive solution on the same mesh",
        InitialState::Projected => {
            "the analytical post-event velocities projected onto the mesh in the \
             kinetic-energy norm (the event's angular momentum carries over exactly)"
        }
    };
    row(
        "initial state of the finite motion",
        initial.into(),
        format!(
            "Section {} compares the three initial states",
            number("mesh-convergence")
        ),
    );
    let st = &s.problem.state;
    row(
        "pre-impact state",
        format!(
            "at rest, undeformed, q<sub>1</sub> = {} rad; object velocity ({}, {}) m/s",
            short(st.joint_angle, 6),
            short(v[0], 6),
            short(v[1], 6)
        )
        .replace('-', "−"),
        "the paper gives the velocity difference and its direction only".into(),
    );
    let mu = DETACHMENT_COEFFICIENT;
    let lambda = r.events.continuous_detached.contact_impulse;
    let i_det = mu * lambda[0].hypot(lambda[1]);
    row(
        "detachment model (variant d)",
        format!(
            "impulsive Coulomb friction, |I<sub>det</sub>| = μ<sub>s</sub>|Λ|, μ<sub>s</sub> = {}",
            short(mu, 3)
        ),
        format!(
            "the paper's μ = 0.05, with flexarm's contact law (the paper says only that a \
             Dirac-delta force was used): the rail car's support reacts the capture impulse Λ \
             while the object slides off it, so the car can pass at most μ<sub>s</sub>|Λ| \
             along the object's approach. Here |I<sub>det</sub>| = {} N s",
            short(i_det, 4)
        ),
    );
    row(
        "output sampling",
        format!("{} samples/s", short(settings.sample_rate, 6)),
        "one record for both figures; Fig. 3 shows every 10th sample (50 samples/s)".into(),
    );
    let assumed_table = text_table(&["quantity", "value", "note"], &assumed);
    body.push_str(&assumed_table.replace("<tr><td>", "<tr class=\"assumed\"><td>"));
    section(SECTIONS[1].0, &heading(1), &body)
}

/// A printed value with its mark: ✓ all printed digits agree, ✗ not, † round-off.
fn marked(printed: &str, ours: f64, roundoff: bool) -> String {
    let mark = if roundoff {
        "<span class=\"roundoff\" title=\"at the paper's round-off\">†</span>"
    } else if agrees_in_printed_digits(ours, printed) {
        "<span class=\"ok\" title=\"agrees in every printed digit\">✓</span>"
    } else {
        "<span class=\"off\" title=\"differs\">✗</span>"
    };
    format!("{printed} {mark}")
}

/// 3. Table 1 with our and the exact FE values.
pub fn table1(r: &Results) -> String {
    let mut body = String::from(
        "<p>FE solutions of the impulsive motion (capture) for 5–20 elements: the paper's \
         printed values, flexarm's production solver (<code>impulse::solve_fe</code>, absolute \
         coordinates, banded O(N) solve) and the exact FE solution, computed independently in \
         rational arithmetic in the paper's own relative coordinates \
         (<code>reference::exact</code>) and rounded to double precision at the end.</p>\n",
    );
    let mut agree = 0;
    let mut checked = 0;
    let rows: Vec<Vec<String>> = r
        .table1
        .iter()
        .map(|e| {
            let roundoff = ROUND_OFF_ROWS.contains(&e.elements);
            for (ours, printed, skip) in [
                (e.ours.joint_rate, e.printed.0, roundoff),
                (e.ours.tip_rate, e.printed.1, false),
            ] {
                if !skip {
                    checked += 1;
                    agree += usize::from(agrees_in_printed_digits(ours, printed));
                }
            }
            let diff =
                relative(e.ours.joint_rate, e.exact.0).max(relative(e.ours.tip_rate, e.exact.1));
            vec![
                e.elements.to_string(),
                marked(e.printed.0, e.ours.joint_rate, roundoff),
                num(e.ours.joint_rate, 10),
                num(e.exact.0, 10),
                marked(e.printed.1, e.ours.tip_rate, false),
                num(e.ours.tip_rate, 10),
                num(e.exact.1, 10),
                num(diff, 2),
            ]
        })
        .collect();
    let mut rows = rows;
    let c = &r.events.continuous;
    rows.push(vec![
        "continuous (Eq. 26)".into(),
        "0".into(),
        num(c.joint_rate, 10),
        "–".into(),
        marked(CONTINUOUS_TIP_RATE, c.tip_rate, false),
        num(c.tip_rate, 10),
        "–".into(),
        "–".into(),
    ]);
    body.push_str(&table(
        &[
            "elements N",
            "q̇<sub>1</sub><sup>+</sup> paper (rad/s)",
            "q̇<sub>1</sub><sup>+</sup> flexarm",
            "q̇<sub>1</sub><sup>+</sup> exact FE",
            "q̇<sub>6</sub><sup>+</sup> paper (m/s)",
            "q̇<sub>6</sub><sup>+</sup> flexarm",
            "q̇<sub>6</sub><sup>+</sup> exact FE",
            "flexarm vs exact (rel.)",
        ],
        &rows,
    ));
    let roundoff: Vec<String> = r
        .table1
        .iter()
        .filter(|e| ROUND_OFF_ROWS.contains(&e.elements))
        .filter_map(|e| {
            let printed: f64 = e.printed.0.parse().ok()?;
            Some(format!(
                "{} elements by {} %",
                e.elements,
                short(100.0 * relative(printed, e.exact.0), 2)
            ))
        })
        .collect();
    let _ = writeln!(
        body,
        "<p><span class=\"ok\">✓</span> flexarm's value, rounded or truncated to the printed \
         digits, gives the printed value: {agree} of the {checked} printed entries that can be \
         checked. <span class=\"roundoff\">†</span> The paper's smallest joint rates are at \
         the round-off of its solver — the exact joint rate falls by about three orders of \
         magnitude per five elements, towards the q̇<sub>1</sub><sup>+</sup> = 0 of Eq. (26) — \
         and differ from the exact FE values for {}: compare flexarm with the exact FE column \
         there. The last column is the larger of the two relative differences between flexarm \
         and the exact FE solution.</p>",
        roundoff.join(" and for ")
    );
    let _ = writeln!(
        body,
        "<p>The continuous solution, Eq. (26): q̇<sub>1</sub><sup>+</sup> = 0, \
         q̇<sub>6</sub><sup>+</sup> = m<sub>ob</sub> q̇<sub>3</sub><sup>−</sup>/(m<sub>e</sub> + \
         m<sub>ob</sub>) = {} m/s; the paper prints {}.</p>",
        minus(num(c.tip_rate, 10)),
        minus(CONTINUOUS_TIP_RATE.to_string())
    );
    section(SECTIONS[2].0, &heading(2), &body)
}

/// 4. The convergence figure and table.
pub fn convergence(r: &Results) -> Result<String> {
    let study = &r.convergence;
    let exact = study.continuous.tip_rate;
    let rows = &study.finite_element;
    let tip: Vec<(f64, f64)> = rows
        .iter()
        .map(|row| (row.elements as f64, (row.outcome.tip_rate - exact).abs()))
        .collect();
    let joint: Vec<(f64, f64)> = rows
        .iter()
        .map(|row| (row.elements as f64, row.outcome.joint_rate.abs()))
        .collect();
    let paper: Vec<(f64, f64)> = r
        .table1
        .iter()
        .filter_map(|e| {
            let printed: f64 = e.printed.1.parse().ok()?;
            Some((e.elements as f64, (printed - exact).abs()))
        })
        .collect();
    let (n_last, e_last) = *tip.last().unwrap_or(&(1.0, 1.0));
    let slope: Vec<(f64, f64)> = [CONVERGENCE_COUNTS[0] as f64, n_last]
        .iter()
        // A guide a third below the data, so that both lines show.
        .map(|&n| (n, e_last * n_last / n / 3.0))
        .collect();
    let chart = Chart::new(
        "Convergence of the FE impulsive solution to Eq. (26)",
        "number of elements N (−)",
        "|error| (m/s; rad/s)",
    )
    .log_log()
    .with_y_range(CONVERGENCE_FLOOR, 1.0)
    .with_series(Series::line_markers("|q̇₆⁺ − q̇₆⁺(Eq. 26)| (m/s)", tip))
    .with_series(Series::line_markers("|q̇₁⁺| (rad/s; Eq. 26: 0)", joint))
    .with_series(Series::markers("paper's Table 1, q̇₆⁺ error", paper))
    .with_series(Series::dashed("slope −1", slope));
    let counts: Vec<String> = CONVERGENCE_COUNTS.iter().map(|n| n.to_string()).collect();
    let mut body = figure(
        "fig-convergence",
        &chart,
        &format!(
            "Error of the FE tip rate q̇<sub>6</sub><sup>+</sup> and the FE joint rate \
             q̇<sub>1</sub><sup>+</sup> (exactly 0 in the continuous solution) for N = {} \
             elements, with the paper's printed tip rates. The joint rate falls below {} \
             rad/s beyond 20 elements and leaves the chart (values in the table).",
            counts.join(", "),
            sci(CONVERGENCE_FLOOR, 1)
        ),
    )?;
    let table_rows: Vec<Vec<String>> = rows
        .iter()
        .map(|row| {
            let rich = row.richardson.tip_rate;
            vec![
                row.elements.to_string(),
                num(row.outcome.tip_rate, 10),
                num(row.error.tip_rate.unwrap_or(f64::NAN), 3),
                row.order.tip_rate.map_or("–".into(), |p| num(p, 3)),
                rich.map_or("–".into(), |x| num(x, 10)),
                rich.map_or("–".into(), |x| num(x - exact, 2)),
                num(row.outcome.joint_rate, 3),
            ]
        })
        .collect();
    body.push_str(&table(
        &[
            "elements N",
            "q̇<sub>6</sub><sup>+</sup> (m/s)",
            "error vs Eq. 26",
            "observed order",
            "Richardson estimate",
            "estimate − Eq. 26",
            "q̇<sub>1</sub><sup>+</sup> (rad/s)",
        ],
        &table_rows,
    ));
    if let Some(last) = rows.last() {
        let _ = writeln!(
            body,
            "<p>The tip rate converges at first order in h = l/N (observed order {} between \
             the last two counts): the continuous solution's velocity field jumps at the tip \
             (q̇<sub>6</sub><sup>+</sup> ≠ 0 while ẇ<sup>+</sup> = 0 along the link), which C¹ \
             Hermite elements can only spread over the last element, whose mass is O(h). The \
             Richardson estimate from the last three FE values alone is {} m/s, {} from Eq. \
             (26) — an independent check of the closed form. The joint rate decays much \
             faster: the hub sees the tip through the band of the mass matrix, exponentially \
             weakly.</p>",
            last.order.tip_rate.map_or("–".into(), |p| num(p, 3)),
            last.richardson
                .tip_rate
                .map_or("–".into(), |x| minus(num(x, 10))),
            last.richardson
                .tip_rate
                .map_or("–".into(), |x| sci(x - exact, 2)),
        );
    }
    Ok(section(SECTIONS[3].0, &heading(3), &body))
}

/// 5. Exact and FE natural frequencies after the capture.
pub fn modes(r: &Results) -> String {
    let m = &r.modal;
    let damping = r.scenario.motion.damping;
    let mut body = format!(
        "<p>The arm after the capture carries m<sub>e</sub> + m<sub>ob</sub> = {} kg at its \
         tip. Exact frequencies from the closed-form frequency equations of the continuous \
         beam (<code>modes::natural_frequencies</code>); FE frequencies from the \
         {}-element mesh of the finite motion (<code>modes::fe_modes</code>). Joint locked: \
         the link clamped to the hub. Joint free: the hub inertia J<sub>r</sub> acts on the \
         root slope, EI W″(0) = −J<sub>r</sub>ω² W′(0); the rigid mode (0 Hz) is left \
         out.</p>\n",
        short(m.beam.tip_mass, 6),
        m.elements
    );
    let rows = |t: &super::compute::ModeTable, zeta: bool| -> Vec<Vec<String>> {
        (0..t.exact.len().min(t.fe.len()))
            .map(|i| {
                let mut row = vec![
                    (i + 1).to_string(),
                    num(t.exact[i], 8),
                    num(t.fe[i], 8),
                    num((t.fe[i] - t.exact[i]) / t.exact[i], 3),
                ];
                if zeta {
                    let w = std::f64::consts::TAU * t.exact[i];
                    row.push(damping.map_or("–".into(), |d| {
                        short(
                            100.0
                                * (d.mass_coefficient / (2.0 * w)
                                    + d.stiffness_coefficient * w / 2.0),
                            3,
                        )
                    }));
                }
                row
            })
            .collect()
    };
    body.push_str("<h3>Joint locked</h3>\n");
    body.push_str(&table(
        &[
            "mode",
            "exact (Hz)",
            "FE (Hz)",
            "relative error",
            "Rayleigh ζ (%) <span class=\"badge\">assumed</span>",
        ],
        &rows(&m.locked, true),
    ));
    body.push_str("<h3>Joint free</h3>\n");
    body.push_str(&table(
        &["mode", "exact (Hz)", "FE (Hz)", "relative error"],
        &rows(&m.free, false),
    ));
    let above = [&m.locked, &m.free]
        .iter()
        .all(|t| t.fe.iter().zip(&t.exact).all(|(f, e)| f >= e));
    let _ = writeln!(
        body,
        "<p>The FE model is a conforming Rayleigh–Ritz approximation (consistent mass): its \
         frequencies {} the exact ones and converge as h⁴. While the joint slips, the hub \
         turns almost freely (J<sub>r</sub> is small) and the tip vibrates near the first \
         joint-free frequency, {} Hz — the oscillation of Fig. 2; once the joint sticks, near \
         the first joint-locked one, {} Hz.</p>",
        if above {
            "lie above"
        } else {
            "should lie above (here not all do)"
        },
        num(m.free.exact[0], 4),
        num(m.locked.exact[0], 4)
    );
    section(SECTIONS[4].0, &heading(4), &body)
}

/// Samples up to time `end` (with a little slack for the sampling clock).
fn until(samples: &[Sample], end: f64) -> impl Iterator<Item = &Sample> {
    let slack = 1e-9 * end.max(1.0);
    samples.iter().take_while(move |s| s.t <= end + slack)
}

/// Every k-th sample for a target rate (and the last one).
fn thinned(samples: &[Sample], sample_rate: f64, target: f64) -> Vec<&Sample> {
    let k = ((sample_rate / target).round() as usize).max(1);
    let mut out: Vec<&Sample> = samples.iter().step_by(k).collect();
    if let Some(last) = samples.last() {
        if samples.len() % k != 1 && k > 1 {
            out.push(last);
        }
    }
    out
}

/// The "steps accepted (rejected)" cell: the explicit integrators' steps, or the phases
/// of the exact propagator (which takes no steps).
fn steps_cell(s: &Summary) -> String {
    if s.integrator == "exact" {
        format!("– (exact: {} phases)", s.phases)
    } else {
        format!("{} ({})", s.accepted_steps, s.rejected_steps)
    }
}

fn settle(run: &Run) -> String {
    run.run
        .summary
        .settle_time
        .map_or("–".into(), |t| num(t, 4))
}

fn failure_note(runs: &[&Run]) -> String {
    let mut out = String::new();
    for run in runs {
        if let Some(f) = &run.run.summary.failure {
            let _ = writeln!(
                out,
                "<p class=\"warning\">{}: the integration stopped at t = {} s: {}.</p>",
                esc(&run.label),
                short(f.time, 6),
                esc(&f.reason)
            );
        }
    }
    out
}

/// 6. Figs. 2 and 3 for the four variants, and their table.
pub fn finite_motion(r: &Results) -> Result<String> {
    let rate = r.scenario.motion.settings.sample_rate;
    let tip_end = r.duration.min(1.0);
    let mut body = format!(
        "<p>The finite motion after the capture: {} elements, the post-event velocities of \
         Eq. (26) as initial values (Eq. (27) for variant d), {} s simulated. Four variants of \
         the default scenario: (a) as shipped, with joint friction and Rayleigh damping; (b) a \
         frictionless joint; (c) an undamped link; (d) with the detachment impulse of the rail \
         car (Eq. 27, μ = 0.05, Section 2). The paper's Figs. 2 and 3 print no numbers and the \
         experimental records are not available, so these figures are a reproduction of the \
         method, not of the curves.</p>\n",
        r.scenario.elements,
        short(r.duration, 4)
    );
    let mut tip = Chart::new(
        format!(
            "Tip deflection, first {} s after the capture (paper's Fig. 2)",
            short(tip_end, 3)
        ),
        "time t (s)",
        "tip deflection q₆ (mm)",
    )
    .with_x_range(0.0, tip_end);
    let mut joint = Chart::new(
        format!(
            "Joint angle, {} s after the capture (paper's Fig. 3)",
            short(r.duration, 3)
        ),
        "time t (s)",
        "joint angle q₁ (deg)",
    )
    .with_x_range(0.0, r.duration);
    for (i, run) in r.variants.iter().enumerate() {
        // (d) nearly covers (a): dashed, so that both show.
        let style = if i == 3 { Style::Dashed } else { Style::Line };
        tip = tip.with_series(Series::new(
            run.label.clone(),
            until(&run.run.samples, tip_end).map(|s| (s.t, 1e3 * s.tip_deflection)),
            style,
        ));
        joint = joint.with_series(Series::new(
            run.label.clone(),
            thinned(&run.run.samples, rate, 50.0)
                .into_iter()
                .map(|s| (s.t, s.joint_angle.to_degrees())),
            style,
        ));
    }
    body.push_str(&figure(
        "fig-2",
        &tip,
        &format!(
            "Fig. 2: flexural deflection of the tip q<sub>6</sub> (rotating frame) at {} \
             samples/s.",
            short(rate, 4)
        ),
    )?);
    body.push_str(&figure(
        "fig-3",
        &joint,
        &format!(
            "Fig. 3: joint angle q<sub>1</sub> at 50 samples/s. {}",
            match r.default_run().run.summary.settle_time {
                Some(t) => format!(
                    "With friction the joint comes to rest and sticks (from {} s on in the \
                     default run); without it the captured angular momentum keeps the arm \
                     turning.",
                    num(t, 3)
                ),
                None => "In this shortened run the joint has not come to rest yet; without \
                         friction the captured angular momentum keeps the arm turning."
                    .to_string(),
            }
        ),
    )?);
    let rows: Vec<Vec<String>> = r
        .variants
        .iter()
        .map(|run| {
            let s = &run.run.summary;
            vec![
                esc(&run.label),
                num(1e3 * s.peak_tip_deflection, 5),
                settle(run),
                format!(
                    "{} ({} rad)",
                    num(s.final_joint_angle.to_degrees(), 5),
                    num(s.final_joint_angle, 5)
                ),
                steps_cell(s),
                if s.integrator == "exact" {
                    "–".to_string()
                } else {
                    s.rhs_evaluations.to_string()
                },
                num(run.wall, 3),
            ]
        })
        .collect();
    body.push_str(&table(
        &[
            "variant",
            "peak tip deflection (mm)",
            "settle time (s)",
            "final joint angle (deg)",
            "steps accepted (rejected)",
            "RHS evaluations",
            "wall time (s)",
        ],
        &rows,
    ));
    let _ = writeln!(
        body,
        "<p class=\"note\">Settle time: when the joint sticks for the rest of the run (– if it \
         is moving at the end). Wall time of each run while the {} runs of this report share \
         {} threads.</p>",
        r.variants.len()
            + r.models.len()
            + r.kane_runs.len()
            + r.scan.iter().map(Vec::len).sum::<usize>()
            + r.mesh.all_runs().count()
            + r.walls.runs.len(),
        r.threads
    );
    body.push_str(&failure_note(&r.variants.iter().collect::<Vec<_>>()));
    body.push_str(&comparison(r));
    Ok(section(SECTIONS[5].0, &heading(5), &body))
}

/// A quantity followed by the mesh study: name, value of a run, digits in the table.
type MeshQuantity = (&'static str, fn(&Summary) -> Option<f64>, usize);

/// The quantities of the mesh study: final joint angle (rad), settle time (s), peak tip
/// deflection (mm).
const MESH_QUANTITIES: [MeshQuantity; 3] = [
    ("final joint angle", |s| Some(s.final_joint_angle), 10),
    ("settle time", |s| s.settle_time, 8),
    (
        "peak tip deflection",
        |s| Some(1e3 * s.peak_tip_deflection),
        8,
    ),
];

/// Successive differences smaller than this, relative to the value, are at the
/// propagator's round-off and event-location resolution: no order is computed from them.
const ORDER_FLOOR: f64 = 1e-11;

/// Initial states whose every entry agrees to this (relative) are reported as one.
const IDENTICAL: f64 = 1e-9;

/// A relative difference from the finest mesh that counts as converged for the verdict
/// on the paper's "5–10 elements" (1 %).
const SUFFICIENT: f64 = 0.01;

/// Values of one initial state: per quantity of [`MESH_QUANTITIES`], per element count.
type MeshValues = Vec<Vec<Option<f64>>>;

/// Whether a column converges monotonically: all successive differences of one sign,
/// above round-off and decreasing in magnitude.
fn monotone(x: &[Option<f64>]) -> bool {
    let Some(x) = x.iter().copied().collect::<Option<Vec<f64>>>() else {
        return false;
    };
    let d: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let scale = x.last().map_or(0.0, |v| v.abs());
    !d.is_empty()
        && d.iter()
            .all(|v| v.abs() > ORDER_FLOOR * scale && v.signum() == d[0].signum())
        && d.windows(2).all(|w| w[1].abs() < w[0].abs())
}

/// The observed orders of a column, from the third count on: p of x_N − x_∞ ∝ N^(−p) from
/// the last three values, when the whole column converges monotonically.
fn mesh_orders(n: &[usize], x: &[Option<f64>]) -> Vec<Option<f64>> {
    let converging = monotone(x);
    (0..n.len())
        .map(|i| {
            if !converging || i < 2 {
                return None;
            }
            order_from_three([n[i - 2], n[i - 1], n[i]], [x[i - 2]?, x[i - 1]?, x[i]?])
        })
        .collect()
}

/// One model's mesh study in numbers, per initial state.
fn mesh_values(series: &[(InitialState, Vec<Run>)]) -> Vec<(InitialState, MeshValues)> {
    series
        .iter()
        .map(|(state, runs)| {
            let values = MESH_QUANTITIES
                .iter()
                .map(|(_, get, _)| runs.iter().map(|run| get(&run.run.summary)).collect())
                .collect();
            (*state, values)
        })
        .collect()
}

/// |x_N − x_finest| / |x_finest| of one quantity (None if a value is missing).
fn mesh_relative(counts: &[usize], x: &[Option<f64>], elements: usize) -> Option<f64> {
    let i = counts.iter().position(|&n| n == elements)?;
    Some(relative(x[i]?, (*x.last()?)?))
}

/// The largest relative difference between two initial states' entries (None if one
/// has a value where the other has none).
fn mesh_distance(a: &MeshValues, b: &MeshValues) -> Option<f64> {
    let mut worst: f64 = 0.0;
    for (qa, qb) in a.iter().zip(b) {
        for (x, y) in qa.iter().zip(qb) {
            match (x, y) {
                (Some(x), Some(y)) => worst = worst.max(relative(*x, *y)),
                (None, None) => {}
                _ => return None,
            }
        }
    }
    Some(worst)
}

/// 7. The finite motion on successively finer meshes, for each initial state.
pub fn mesh_convergence(r: &Results) -> String {
    let study = &r.mesh;
    let counts = &study.counts;
    let finest = counts.last().copied().unwrap_or(0);
    let counts_text: Vec<String> = counts.iter().map(usize::to_string).collect();
    let used_by_default = |state: InitialState| {
        if r.scenario.motion.settings.initial_state == state {
            format!(
                ", and that of the runs of Section {}",
                number("finite-motion")
            )
        } else {
            String::new()
        }
    };
    let mut body = format!(
        "<p>The paper used ten elements and states that “5–10 elements is sufficient” for the \
         finite motion. Here the paper scenario (friction and damping as in Section {}, {} s) \
         runs on N = {} elements with each of the three initial states of the finite motion: \
         <b>continuous</b>, the analytical post-event velocities interpolated onto the mesh \
         (the paper's choice{}); <b>finite_element</b>, the FE impulsive solution on the same \
         mesh{}; <b>projected</b>, the analytical velocities projected onto the mesh in the \
         kinetic-energy norm{}. All runs use the exact \
         propagator (<code>integrator = \"exact\"</code>), so the differences are those of \
         the discretization in space alone, free of time-stepping error{}. Δ is the difference \
         to the finest mesh, N = {finest}, with the same initial state; the order is the \
         observed p of x<sub>N</sub> − x<sub>∞</sub> ∝ N<sup>−p</sup> from the row and the \
         two coarser meshes, given where the column converges monotonically.</p>\n",
        number("parameters"),
        short(study.duration, 4),
        counts_text.join(", "),
        used_by_default(InitialState::Continuous),
        used_by_default(InitialState::FiniteElement),
        used_by_default(InitialState::Projected),
        {
            let truncated: Vec<(usize, usize)> = study
                .runs
                .first()
                .map(|(_, runs)| {
                    runs.iter()
                        .filter_map(|run| {
                            let s = &run.run.summary;
                            s.modes.map(|m| (s.elements, m))
                        })
                        .collect()
                })
                .unwrap_or_default();
            if truncated.is_empty() {
                String::new()
            } else {
                let meshes: Vec<String> = truncated.iter().map(|(n, _)| n.to_string()).collect();
                let kept = if truncated.iter().all(|(_, m)| *m == truncated[0].1) {
                    truncated[0].1.to_string()
                } else {
                    let m: Vec<String> = truncated.iter().map(|(_, m)| m.to_string()).collect();
                    m.join(", ")
                };
                format!(
                    " (for N = {} the propagator keeps only the lowest {kept} flexible modes of \
                     each joint mode, <code>[simulation] modes</code>; the truncation moves the \
                     joint angle by less than 1e-9 rad, <code>tests/modal_truncation.rs</code>)",
                    meshes.join(", ")
                )
            }
        },
    );
    let values = mesh_values(&study.runs);
    body.push_str(&mesh_table(
        "initial state",
        &|state| initial_state_name(state).to_string(),
        counts,
        &study.runs,
        &values,
    ));
    let _ = writeln!(
        body,
        "<p class=\"note\">Settle time: when the joint sticks for the rest of the run (– if it \
         is moving at the end). Peak tip deflection: the largest |q<sub>6</sub>| of the \
         samples at {} samples/s. Longest wall time of one run at each N, sharing {} threads \
         with the rest of the report: {}.</p>",
        short(r.scenario.motion.settings.sample_rate, 6),
        r.threads,
        mesh_walls(counts, &study.runs)
    );
    body.push_str(&failure_note(
        &study
            .runs
            .iter()
            .flat_map(|(_, runs)| runs)
            .collect::<Vec<_>>(),
    ));
    body.push_str(&mesh_interpretation(r, &values));
    body.push_str(&stiffened_mesh(r, &values));
    section(SECTIONS[6].0, &heading(6), &body)
}

/// The table of a mesh study: per series (labelled by `label` in the first column,
/// headed `first`) and element count, the value, Δ to the finest mesh and observed order
/// of each of [`MESH_QUANTITIES`].
fn mesh_table(
    first: &str,
    label: &dyn Fn(InitialState) -> String,
    counts: &[usize],
    series: &[(InitialState, Vec<Run>)],
    values: &[(InitialState, MeshValues)],
) -> String {
    let finest = counts.last().copied().unwrap_or(0);
    let mut rows: Vec<Vec<String>> = Vec::new();
    for ((state, runs), (_, per_quantity)) in series.iter().zip(values) {
        let orders: Vec<Vec<Option<f64>>> = per_quantity
            .iter()
            .map(|x| mesh_orders(counts, x))
            .collect();
        for (i, run) in runs.iter().enumerate() {
            let mut row = vec![label(*state), run.run.summary.elements.to_string()];
            for (((_, _, digits), x), p) in MESH_QUANTITIES.iter().zip(per_quantity).zip(&orders) {
                let last = x.last().copied().flatten();
                row.push(x[i].map_or("–".into(), |v| num(v, *digits)));
                row.push(match (x[i], last) {
                    (Some(v), Some(f)) if i + 1 < x.len() => num(v - f, 3),
                    _ => "–".into(),
                });
                row.push(p[i].map_or("–".into(), |p| num(p, 3)));
            }
            rows.push(row);
        }
    }
    let delta = format!("Δ vs N = {finest}");
    table(
        &[
            first,
            "N",
            "final joint angle q<sub>1</sub> (rad)",
            &delta,
            "order",
            "settle time (s)",
            &delta,
            "order",
            "peak tip deflection (mm)",
            &delta,
            "order",
        ],
        &rows,
    )
}

/// "N = 5: 0.01 s, N = 10: …": the longest wall time of one run of `series` at each count.
fn mesh_walls(counts: &[usize], series: &[(InitialState, Vec<Run>)]) -> String {
    let walls: Vec<String> = counts
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let wall = series
                .iter()
                .filter_map(|(_, runs)| runs.get(i))
                .map(|run| run.wall)
                .fold(0.0, f64::max);
            format!("N = {n}: {} s", num(wall, 2))
        })
        .collect();
    walls.join(", ")
}

/// The mesh study of the stiffened model (RADAU5), its table and how it converges
/// against the linear model's (`linear`: the values of [`mesh_values`] for the linear
/// runs) from the same initial state.
fn stiffened_mesh(r: &Results, linear: &[(InitialState, MeshValues)]) -> String {
    let study = &r.mesh;
    let counts = &study.counts;
    if study.stiffened.iter().all(|(_, runs)| runs.is_empty()) {
        return String::new();
    }
    let settings = &r.scenario.motion.settings;
    let states: Vec<String> = study
        .stiffened
        .iter()
        .map(|(state, _)| format!("<b>{}</b>", initial_state_name(*state)))
        .collect();
    let default_state = InitialState::default();
    let is_default = study
        .stiffened
        .iter()
        .any(|(state, _)| *state == default_state);
    let mut body = String::from("<h3 id=\"mesh-stiffened\">The stiffened model</h3>\n");
    let _ = writeln!(
        body,
        "<p>The same study for the stiffened model (Eq. 15 with geometric stiffening, Section \
         {}), which the exact propagator cannot integrate: RADAU5 (<code>integrator = \
         \"radau5\"</code>, the scenario's rtol = {}, atol = {}) on the same N = {} over {} s, \
         from the {} initial state{}. Its Δ therefore also holds RADAU5's error, at the level \
         of its tolerances; the linear model's rows with the same initial state are the ones \
         to compare with.</p>",
        number("model-choice"),
        sci(settings.rtol, 2),
        sci(settings.atol, 2),
        counts
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        short(study.duration, 4),
        and_list(&states),
        if is_default {
            format!(
                " — the default of user scenarios (<code>initial_state</code> not given; the \
                 paper scenario sets <code>\"{}\"</code>)",
                initial_state_name(r.scenario.motion.settings.initial_state)
            )
        } else {
            String::new()
        }
    );
    let values = mesh_values(&study.stiffened);
    body.push_str(&mesh_table(
        "model, initial state",
        &|state| format!("stiffened, {}", initial_state_name(state)),
        counts,
        &study.stiffened,
        &values,
    ));
    let _ = writeln!(
        body,
        "<p class=\"note\">Longest wall time of one stiffened run at each N, sharing {} threads \
         with the rest of the report: {}.</p>",
        r.threads,
        mesh_walls(counts, &study.stiffened)
    );
    body.push_str(&failure_note(
        &study
            .stiffened
            .iter()
            .flat_map(|(_, runs)| runs)
            .collect::<Vec<_>>(),
    ));
    for (state, x) in &values {
        let Some((_, lin)) = linear.iter().find(|(s, _)| s == state) else {
            continue;
        };
        body.push_str(&stiffened_interpretation(r, *state, x, lin));
    }
    body
}

/// How the stiffened model's mesh study (`stiff`) converges against the linear model's
/// (`lin`) from the same initial state, in words from the numbers.
fn stiffened_interpretation(
    r: &Results,
    state: InitialState,
    stiff: &MeshValues,
    lin: &MeshValues,
) -> String {
    let counts = &r.mesh.counts;
    let paper_n = r.scenario.elements;
    let (Some(&coarsest), Some(&finest)) = (counts.first(), counts.last()) else {
        return String::new();
    };
    let Some(paper_i) = counts.iter().position(|&n| n == paper_n) else {
        return String::new();
    };
    if paper_n == finest {
        return String::new();
    }
    let last = counts.len() - 1;
    let angle_error = |x: &MeshValues| match (x[0][paper_i], x[0][last]) {
        (Some(v), Some(f)) => (v - f).abs(),
        _ => f64::NAN,
    };
    let order = |x: &MeshValues| {
        mesh_orders(counts, &x[0]).last().copied().flatten().map_or(
            " (no order: the column is not monotone in N)".to_string(),
            |p| format!(" (order {})", num(p, 2)),
        )
    };
    let worst = |x: &MeshValues, n: usize| {
        x.iter()
            .filter_map(|q| mesh_relative(counts, q, n))
            .fold(0.0, f64::max)
    };
    let percent = |e: f64| format!("{} %", sci(100.0 * e, 2));
    let (es, el) = (angle_error(stiff), angle_error(lin));
    let ratio = es / el;
    let pace = if !ratio.is_finite() {
        "no ratio can be formed".to_string()
    } else if ratio > 2.0 {
        format!(
            "the stiffened model converges more slowly, {}× the linear model's difference",
            short(ratio, 2)
        )
    } else if ratio < 0.5 {
        format!(
            "the stiffened model converges faster, {}× the linear model's difference",
            short(ratio, 2)
        )
    } else {
        format!(
            "the stiffened model converges about as fast as the linear one (ratio {})",
            num(ratio, 2)
        )
    };
    let name = format!("<b>{}</b>", initial_state_name(state));
    let mut out = format!(
        "<p>From the {name} initial state, at the paper's N = {paper_n} the stiffened model's \
         final joint angle differs from its N = {finest} value by {} rad{}, against {} rad{} for \
         the linear model: {pace}. ",
        sci(es, 2),
        order(stiff),
        sci(el, 2),
        order(lin),
    );
    let per_n = |x: &MeshValues| -> String {
        counts[..last]
            .iter()
            .map(|&n| format!("N = {n}: {}", percent(worst(x, n))))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = write!(
        out,
        "The largest relative difference to N = {finest} over the three quantities is, for the \
         stiffened model, {}; for the linear model, {}. ",
        per_n(stiff),
        per_n(lin)
    );
    let threshold = format!("{} %", short(100.0 * SUFFICIENT, 2));
    let suffices = |x: &MeshValues| worst(x, paper_n) < SUFFICIENT;
    let _ = write!(
        out,
        "To {threshold} in all three quantities, N = {paper_n} {} for the stiffened model {} \
         the linear one",
        if suffices(stiff) {
            "suffices"
        } else {
            "does not suffice"
        },
        if suffices(stiff) == suffices(lin) {
            "as for"
        } else {
            "unlike for"
        }
    );
    let coarse = |x: &MeshValues| worst(x, coarsest) < SUFFICIENT;
    let _ = write!(
        out,
        "{}.",
        if coarse(stiff) {
            format!(", and so does N = {coarsest}")
        } else if suffices(stiff) {
            format!(", N = {coarsest} does not")
        } else {
            String::new()
        }
    );
    // The model's effect against the mesh's, at the finest mesh.
    if let (Some(s), Some(l)) = (stiff[0][last], lin[0][last]) {
        let d = (s - l).abs();
        let _ = write!(
            out,
            " At N = {finest} the two models' final joint angles differ by {} rad, {} the \
             stiffened model's mesh error at N = {paper_n}: {}.",
            sci(d, 2),
            if d > es { "more than" } else { "less than" },
            if d > es {
                "the choice of model moves the result more than refining the mesh beyond the \
                 paper's N"
            } else {
                "at the paper's N the mesh, not the model, limits the accuracy"
            }
        );
    }
    out.push_str("</p>\n");
    out
}

/// Initial states with the same results, reported together.
struct MeshGroup<'a> {
    /// "finite_element and projected".
    name: String,
    /// Whether the paper's choice is among them.
    paper: bool,
    /// Their values (those of the first).
    x: &'a MeshValues,
    /// The largest relative difference between the members.
    spread: f64,
    /// Members.
    size: usize,
}

/// "a", "a and b", "a, b and c".
fn and_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// What the mesh study shows, in words from the numbers.
fn mesh_interpretation(r: &Results, values: &[(InitialState, MeshValues)]) -> String {
    let counts = &r.mesh.counts;
    let paper_n = r.scenario.elements;
    let (Some(&coarsest), Some(&finest)) = (counts.first(), counts.last()) else {
        return String::new();
    };
    let Some(paper_i) = counts.iter().position(|&n| n == paper_n) else {
        return String::new();
    };
    if paper_n == finest {
        return String::new();
    }
    // Group the initial states whose entries agree.
    let mut groups: Vec<(Vec<InitialState>, &MeshValues, f64)> = Vec::new();
    for (state, x) in values {
        let close = groups.iter_mut().find_map(|g| {
            mesh_distance(g.1, x)
                .filter(|&d| d < IDENTICAL)
                .map(|d| (g, d))
        });
        match close {
            Some((g, d)) => {
                g.0.push(*state);
                g.2 = g.2.max(d);
            }
            None => groups.push((vec![*state], x, 0.0)),
        }
    }
    let groups: Vec<MeshGroup> = groups
        .into_iter()
        .map(|(states, x, spread)| {
            let names: Vec<String> = states
                .iter()
                .map(|s| format!("<b>{}</b>", initial_state_name(*s)))
                .collect();
            MeshGroup {
                name: and_list(&names),
                paper: states.contains(&InitialState::Continuous),
                x,
                spread,
                size: states.len(),
            }
        })
        .collect();
    let angle = |g: &MeshGroup, i: usize| g.x[0][i];
    let angle_error = |g: &MeshGroup, i: usize| -> f64 {
        match (angle(g, i), angle(g, counts.len() - 1)) {
            (Some(x), Some(f)) => (x - f).abs(),
            _ => f64::NAN,
        }
    };
    let order = |g: &MeshGroup| mesh_orders(counts, &g.x[0]).last().copied().flatten();
    let mut ranked: Vec<&MeshGroup> = groups.iter().collect();
    ranked.sort_by(|a, b| angle_error(a, paper_i).total_cmp(&angle_error(b, paper_i)));

    let mut out = String::from("<p>");
    let described: Vec<String> = ranked
        .iter()
        .map(|g| {
            format!(
                "{} rad for {}{}",
                sci(angle_error(g, paper_i), 2),
                g.name,
                order(g).map_or(String::new(), |p| format!(" (order {})", num(p, 2)))
            )
        })
        .collect();
    if let (Some(best), [first, rest @ ..]) = (ranked.first(), described.as_slice()) {
        let _ = write!(
            out,
            "At the paper's N = {paper_n} the final joint angle differs from its N = {finest} \
             value by {first}{}{}: {} {} fastest. ",
            if rest.is_empty() { "" } else { ", against " },
            and_list(rest),
            best.name,
            if best.size > 1 {
                "converge"
            } else {
                "converges"
            }
        );
    }
    for g in groups.iter().filter(|g| g.size > 1) {
        let agreement = if g.spread == 0.0 {
            "agree exactly".to_string()
        } else {
            format!("agree to {} relative", sci(g.spread, 1))
        };
        let _ = write!(
            out,
            "The runs from {} {agreement} in every entry: for a capture, the kinetic-energy \
             projection of the analytical post-event velocities is the FE impulsive solution, \
             since both balance the event's momentum against every FE virtual velocity. ",
            g.name
        );
    }
    // The interpolated initial state's excess angular momentum, when it converges slowest.
    if let (Some(slowest), Some((_, runs))) = (
        ranked.last(),
        r.mesh
            .runs
            .iter()
            .find(|(state, _)| *state == InitialState::Continuous),
    ) {
        let h_plus = r.events.continuous.angular_momentum_after;
        let excess = |run: Option<&Run>| {
            run.map_or(f64::NAN, |run| {
                100.0 * (run.run.summary.initial_angular_momentum / h_plus - 1.0)
            })
        };
        if slowest.paper && ranked.len() > 1 {
            let _ = write!(
                out,
                "The continuous initial state lags because interpolation spreads the tip's \
                 velocity jump over the last element: its H(0) exceeds the event's H<sup>+</sup> \
                 by {} % at N = {coarsest} and {} % at N = {finest}.",
                short(excess(runs.first()), 2),
                short(excess(runs.last()), 2)
            );
        }
    }
    out.push_str("</p>\n<p>");

    // Against the paper's claim: the relative differences from the finest mesh.
    let worst = |g: &MeshGroup, n: usize| {
        g.x.iter()
            .filter_map(|q| mesh_relative(counts, q, n))
            .fold(0.0, f64::max)
    };
    let percent = |e: f64| format!("{} %", sci(100.0 * e, 2));
    let mut parts: Vec<String> = Vec::new();
    for g in &groups {
        if g.paper {
            let at = |n: usize| -> Vec<String> {
                MESH_QUANTITIES
                    .iter()
                    .zip(g.x)
                    .map(|((name, _, _), q)| {
                        format!(
                            "{} in the {name}",
                            mesh_relative(counts, q, n).map_or("–".into(), percent)
                        )
                    })
                    .collect()
            };
            parts.push(format!(
                "for the paper's {} initial state by {} (N = {coarsest}: {})",
                g.name,
                and_list(&at(paper_n)),
                at(coarsest)
                    .iter()
                    .map(|s| s.split(" in the ").next().unwrap_or(s).to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        } else {
            parts.push(format!(
                "for {} by at most {} (N = {coarsest}: {})",
                g.name,
                percent(worst(g, paper_n)),
                percent(worst(g, coarsest))
            ));
        }
    }
    let _ = write!(
        out,
        "Relative to N = {finest}, N = {paper_n} differs {}. ",
        and_list(&parts)
    );
    let threshold = format!("{} %", short(100.0 * SUFFICIENT, 2));
    let names = |pick: &dyn Fn(&MeshGroup) -> bool| -> Vec<String> {
        groups
            .iter()
            .filter(|g| pick(g))
            .map(|g| {
                let tag = if g.paper { " (the paper's choice)" } else { "" };
                format!("{}{tag}", g.name)
            })
            .collect()
    };
    let holds = names(&|g| worst(g, coarsest) < SUFFICIENT && worst(g, paper_n) < SUFFICIENT);
    let at_paper_only =
        names(&|g| worst(g, coarsest) >= SUFFICIENT && worst(g, paper_n) < SUFFICIENT);
    let fails = names(&|g| worst(g, paper_n) >= SUFFICIENT);
    let mut verdict: Vec<String> = Vec::new();
    if !holds.is_empty() {
        verdict.push(format!("holds for {}", and_list(&holds)));
    }
    if !at_paper_only.is_empty() {
        verdict.push(format!(
            "holds at {paper_n} elements but not at {coarsest} for {}",
            and_list(&at_paper_only)
        ));
    }
    if !fails.is_empty() {
        verdict.push(format!(
            "does not hold for {}, which needs more than {paper_n} elements",
            and_list(&fails)
        ));
    }
    let _ = write!(
        out,
        "To {threshold} in all three quantities, the paper's “5–10 elements is sufficient” {}.",
        verdict.join("; it ")
    );
    // One limit for all: the spread of the finest values and of the Richardson estimates.
    let extrapolated: Option<Vec<f64>> = groups
        .iter()
        .map(|g| {
            let k = counts.len();
            if k < 3 || !monotone(&g.x[0]) {
                return None;
            }
            flexarm::impulse::convergence::richardson(
                [counts[k - 3], counts[k - 2], counts[k - 1]],
                [g.x[0][k - 3]?, g.x[0][k - 2]?, g.x[0][k - 1]?],
            )
        })
        .collect();
    let spread = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
        hi - lo
    };
    let finest_angles: Option<Vec<f64>> =
        groups.iter().map(|g| angle(g, counts.len() - 1)).collect();
    let slowest = ranked
        .last()
        .and_then(|g| groups.iter().position(|h| std::ptr::eq(h, *g)));
    if let (Some(e), Some(f), Some(slow)) = (extrapolated, finest_angles, slowest) {
        if groups.len() > 1 {
            let (slowest, slow_est) = (&groups[slow], e[slow]);
            let _ = write!(
                out,
                " At N = {finest} the initial states still differ by {} rad in the final joint \
                 angle; Richardson extrapolation from the last three meshes brings them to \
                 within {} rad of each other, so they approach one limit, and Δ understates the \
                 error of {}: at N = {paper_n} it is {} rad from its extrapolated value.",
                sci(spread(&f), 2),
                sci(spread(&e), 2),
                slowest.name,
                sci(
                    (angle(slowest, paper_i).unwrap_or(f64::NAN) - slow_est).abs(),
                    2
                )
            );
        }
    }
    out.push_str("</p>\n");
    // The continuous run at the paper's N is the default run (a), by another integrator.
    let a = r.default_run();
    // Same duration (not shortened by --quick), same initial state.
    let comparable = !r.quick
        && r.scenario.motion.settings.initial_state == InitialState::Continuous
        && a.run.summary.integrator != "exact";
    let continuous = values
        .iter()
        .find(|(state, _)| *state == InitialState::Continuous)
        .and_then(|(_, x)| x[0][paper_i]);
    if let (true, Some(x)) = (comparable, continuous) {
        let _ = writeln!(
            out,
            "<p class=\"note\">The continuous N = {paper_n} run is the default run (a) of \
             Section {}, computed by the exact propagator instead of {}: their final joint \
             angles differ by {} rad.</p>",
            number("finite-motion"),
            a.run.summary.integrator.to_uppercase(),
            sci((x - a.run.summary.final_joint_angle).abs(), 2)
        );
    }
    out
}

/// Half the peak-to-peak tip deflection over the last fifth of `[0, end]`, m.
fn late_amplitude(samples: &[Sample], end: f64) -> f64 {
    let (lo, hi) = until(samples, end)
        .filter(|s| s.t >= 0.8 * end)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.tip_deflection), hi.max(s.tip_deflection))
        });
    0.5 * (hi - lo)
}

/// What the variants show, in words from the numbers.
fn comparison(r: &Results) -> String {
    let [a, b, c, d] = [0, 1, 2, 3].map(|i| &r.variants[i].run.summary);
    let change = |x: f64| {
        let p = 100.0 * (x - a.peak_tip_deflection) / a.peak_tip_deflection;
        format!(
            "{}{} %",
            if p >= 0.0 { "+" } else { "−" },
            short(p.abs(), 3)
        )
    };
    let deg = |x: f64| num(x.to_degrees(), 4).replace('-', "−");
    let mut out = String::from("<p>");
    let _ = write!(
        out,
        "The detachment impulse (d) raises the peak tip deflection from {} mm to {} mm ({}), \
         the direction the paper reports: with it, its computed tip deflection came close to \
         the experiment's in magnitude. ",
        num(1e3 * a.peak_tip_deflection, 4),
        num(1e3 * d.peak_tip_deflection, 4),
        change(d.peak_tip_deflection)
    );
    let friction_effect = (b.final_joint_angle - a.final_joint_angle)
        .abs()
        .to_degrees();
    let damping_effect = (c.final_joint_angle - a.final_joint_angle)
        .abs()
        .to_degrees();
    let _ = write!(
        out,
        "On the joint angle, friction decides: without it (b) the arm ends at {}° instead of \
         {}°, while without Rayleigh damping (c) it ends at {}°, {}° away. ",
        deg(b.final_joint_angle),
        deg(a.final_joint_angle),
        deg(c.final_joint_angle),
        short(damping_effect, 3)
    );
    if damping_effect < 0.1 * friction_effect {
        out.push_str(
            "This is the paper's finding that friction is the dominant means of energy loss \
             and that Rayleigh damping influences the behaviour only slightly. ",
        );
    } else {
        out.push_str(
            "Unlike the paper's finding, Rayleigh damping matters here about as much as \
             friction. ",
        );
    }
    let tip_end = r.duration.min(1.0);
    let amplitude = |i: usize| 1e3 * late_amplitude(&r.variants[i].run.samples, tip_end);
    let peak_change = change(c.peak_tip_deflection);
    let _ = write!(
        out,
        "The link's own vibration does feel the damping: its peak is {} {} without it, and \
         over {}–{} s its amplitude is {} mm against {} mm with it (Fig. 2).",
        peak_change.trim_start_matches(['+', '−']),
        if c.peak_tip_deflection >= a.peak_tip_deflection {
            "higher"
        } else {
            "lower"
        },
        short(0.8 * tip_end, 3),
        short(tip_end, 3),
        num(amplitude(2), 3),
        num(amplitude(0), 3)
    );
    out.push_str("</p>\n");
    let (va, vc) = (&r.variants[0], &r.variants[2]);
    let steps =
        |run: &Run| (run.run.summary.accepted_steps + run.run.summary.rejected_steps) as f64;
    if steps(vc) > 2.0 * steps(va) {
        let _ = writeln!(
            out,
            "<p>The undamped run costs {} times the steps of the default one: the link's \
             vibration, no longer damped, keeps bringing the joint rate into the stick band, \
             and the joint switches between stick and slip {} times ({} in the default run), \
             each switch a located event and a restart of the integrator.</p>",
            short(steps(vc) / steps(va), 2),
            c.stick_slip_switches,
            a.stick_slip_switches
        );
    }
    out
}

/// Relative energy and momentum residuals of a run.
fn residual_chart(run: &Run) -> Chart {
    let samples = &run.run.samples;
    let s = &run.run.summary;
    let e_scale = samples
        .iter()
        .map(|x| x.kinetic_energy + x.strain_energy)
        .fold(s.initial_energy.abs(), f64::max)
        .max(f64::MIN_POSITIVE);
    let h_scale = samples
        .iter()
        .map(|x| x.angular_momentum.abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    Chart::new(
        "Energy and momentum balance residuals of the default run",
        "time t (s)",
        "relative residual (−)",
    )
    .with_y_scale(Scale::Log10)
    .with_series(Series::line(
        "|E − W − E(0)| / max E",
        samples
            .iter()
            .map(|x| (x.t, x.energy_balance.abs() / e_scale)),
    ))
    .with_series(Series::line(
        "|H − A − H(0)| / max |H|",
        samples
            .iter()
            .map(|x| (x.t, x.momentum_balance.abs() / h_scale)),
    ))
    .with_x_range(0.0, s.final_time.max(f64::MIN_POSITIVE))
}

/// Formats an inertial pair (x0, y0).
fn pair(v: [f64; 2], digits: usize) -> String {
    format!("({}, {})", num(v[0], digits), num(v[1], digits))
}

/// 8. Energy, balances and the event's before/after.
pub fn diagnostics(r: &Results) -> Result<String> {
    let run = r.default_run();
    let samples = &run.run.samples;
    let mut body = String::from(
        "<p>The finite motion carries two quadratures beside the state: W, the work of the \
         hub torque minus the Rayleigh damping loss, and A, the angular impulse of the hub \
         torque. Then E − W = E(0) and H − A = H(0) hold exactly for every model, with \
         friction and damping on: their residuals measure the integration error alone. The \
         drifts |E − E(0)| and |H − H(0)| are what the joint friction (and, for E, the \
         damping) takes out; they would vanish only for a frictionless, undamped, torque-free \
         arm.</p>\n",
    );
    let energy = Chart::new(
        "Energy of the arm and object, default run",
        "time t (s)",
        "energy (J)",
    )
    .with_series(Series::line(
        "kinetic",
        samples.iter().map(|s| (s.t, s.kinetic_energy)),
    ))
    .with_series(Series::line(
        "strain",
        samples.iter().map(|s| (s.t, s.strain_energy)),
    ))
    .with_series(Series::dashed(
        "total",
        samples
            .iter()
            .map(|s| (s.t, s.kinetic_energy + s.strain_energy)),
    ))
    .with_x_range(0.0, r.duration);
    body.push_str(&figure(
        "fig-energy",
        &energy,
        "Kinetic energy (arm with the captured object), strain energy of the link and their \
         sum for the default run (a).",
    )?);
    body.push_str(&figure(
        "fig-balance",
        &residual_chart(run),
        "Relative residuals of the energy balance E − W = E(0) and of the momentum balance \
         H − A = H(0) (about the joint), default run (a). Exact zeros are not drawn on the \
         log axis.",
    )?);
    let summaries: Vec<_> = r.variants.iter().map(|v| &v.run.summary).collect();
    type Getter = fn(&flexarm::dynamics::Summary) -> String;
    let lines: [(&str, Getter); 9] = [
        ("energy E(0) after the event (J)", |s| {
            num(s.initial_energy, 6)
        }),
        ("energy at the end (J)", |s| num(s.final_energy, 6)),
        ("energy drift max|E − E(0)| / max E", |s| {
            num(s.energy_drift, 3)
        }),
        ("energy-balance error max|E − W − E(0)| / max E", |s| {
            num(s.energy_balance_error, 3)
        }),
        ("angular momentum H(0) (kg m²/s)", |s| {
            num(s.initial_angular_momentum, 6)
        }),
        ("momentum drift max|H − H(0)| / max|H|", |s| {
            num(s.momentum_drift, 3)
        }),
        (
            "momentum-balance error max|H − A − H(0)| / max|H|",
            |s| num(s.momentum_balance_error, 3),
        ),
        ("stick/slip switches", |s| s.stick_slip_switches.to_string()),
        ("stick resets (total impulse, N m s)", |s| {
            format!("{} ({})", s.stick_resets, num(s.reset_impulse_total, 2))
        }),
    ];
    let rows: Vec<Vec<String>> = lines
        .iter()
        .map(|(name, get)| {
            let mut row = vec![esc(name)];
            row.extend(summaries.iter().map(|s| get(s)));
            row
        })
        .collect();
    let header: Vec<String> = std::iter::once("quantity".to_string())
        .chain(r.variants.iter().map(|v| esc(&v.label)))
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    body.push_str(&table(&header, &rows));

    let (e0, h0) = (
        run.run.summary.initial_energy,
        run.run.summary.initial_angular_momentum,
    );
    let (t_plus, h_plus) = (
        r.events.continuous.energy_after,
        r.events.continuous.angular_momentum_after,
    );
    let _ = writeln!(
        body,
        "<p>The finite motion starts from the continuous post-event velocities interpolated \
         onto the {}-element mesh (Section 2). That initial state carries E(0) = {} J, {} % \
         above the event's T<sup>+</sup> = {} J, and H(0) = {} kg m²/s, {} % above its \
         H<sup>+</sup> = {} kg m²/s: the interpolation spreads the tip's velocity jump over the \
         last element (ẇ<sup>+</sup> ramps from 0 to q̇<sub>6</sub><sup>+</sup>), where the \
         continuous solution confines it to the tip. The FE impulsive solution on the same \
         mesh (<code>initial_state = \"finite_element\"</code>) starts from the FE column's \
         T<sup>+</sup> and H<sup>+</sup> instead; Section {} shows what the choice does to \
         the convergence in N.</p>",
        r.scenario.elements,
        num(e0, 6),
        short(100.0 * (e0 / t_plus - 1.0), 3),
        num(t_plus, 6),
        num(h0, 6).replace('-', "−"),
        short(100.0 * (h0 / h_plus - 1.0), 3),
        num(h_plus, 6).replace('-', "−"),
        number("mesh-convergence"),
    );
    body.push_str("<h3>The impulsive event</h3>\n");
    let e = &r.events;
    let outcomes: [&Outcome; 4] = [&e.continuous, &e.fe, &e.continuous_detached, &e.fe_detached];
    type OutcomeGetter = fn(&Outcome) -> String;
    let lines: [(&str, OutcomeGetter); 11] = [
        ("joint rate q̇₁⁺ (rad/s)", |o| num(o.joint_rate, 8)),
        ("tip rate q̇₆⁺ (m/s)", |o| num(o.tip_rate, 8)),
        ("object velocity after, inertial (m/s)", |o| {
            pair(o.object_velocity, 6)
        }),
        ("contact impulse Λ on the object (N s)", |o| {
            pair(o.contact_impulse, 6)
        }),
        ("joint reaction impulse on the arm (N s)", |o| {
            pair(o.joint_reaction_impulse, 6)
        }),
        ("kinetic energy before T⁻ (J)", |o| {
            num(o.energy_before, 8)
        }),
        ("kinetic energy after T⁺ (J)", |o| num(o.energy_after, 8)),
        ("energy lost in the event (%)", |o| {
            num(
                100.0 * (o.energy_before - o.energy_after) / o.energy_before,
                6,
            )
        }),
        ("angular momentum before H⁻ (kg m²/s)", |o| {
            num(o.angular_momentum_before, 8)
        }),
        ("angular momentum after H⁺ (kg m²/s)", |o| {
            num(o.angular_momentum_after, 8)
        }),
        ("H⁺ − H⁻ (kg m²/s)", |o| {
            num(o.angular_momentum_after - o.angular_momentum_before, 3)
        }),
    ];
    let rows: Vec<Vec<String>> = lines
        .iter()
        .map(|(name, get)| {
            let mut row = vec![esc(name)];
            row.extend(outcomes.iter().map(|o| get(o)));
            row
        })
        .collect();
    let fe = format!("FE, {} elements", r.scenario.elements);
    body.push_str(&table(
        &[
            "quantity",
            "continuous (Eq. 26)",
            &fe,
            "continuous + detachment (Eq. 27)",
            &format!("{fe} + detachment"),
        ],
        &rows,
    ));
    let arm = &r.scenario.problem.arm;
    let m_ob = r.scenario.problem.object.mass().unwrap_or(f64::NAN);
    let v3 = r.scenario.problem.object.velocity[1];
    let d = &e.continuous_detached;
    let mu = DETACHMENT_COEFFICIENT;
    // Along the object's approach velocity (here −y0).
    let v = r.scenario.problem.object.velocity;
    let i_q3 = mu * d.contact_impulse[0].hypot(d.contact_impulse[1]) * v3 / v[0].hypot(v[1]);
    let eq27 = m_ob / (arm.tip_mass + m_ob) * (v3 + i_q3 / m_ob);
    let _ = writeln!(
        body,
        "<p>The capture is perfectly inelastic: in the continuous model it dissipates the \
         fraction m<sub>e</sub>/(m<sub>e</sub> + m<sub>ob</sub>) = {} % of the object's \
         energy. Without impressed impulses the angular momentum about the joint is \
         conserved (the bearing's reaction has no moment about it); the detachment impulse \
         I<sub>q3</sub> = {} N s on the object changes it by l·I<sub>q3</sub> = {} kg m²/s. \
         Eq. (27) with that impulse gives q̇<sub>6</sub><sup>+</sup> = m<sub>ob</sub>/(m<sub>e</sub> \
         + m<sub>ob</sub>)·(q̇<sub>3</sub><sup>−</sup> + I<sub>q3</sub>/m<sub>ob</sub>) = {} m/s, \
         against {} m/s from the general solver.</p>",
        short(100.0 * arm.tip_mass / (arm.tip_mass + m_ob), 4),
        minus(num(i_q3, 6)),
        minus(num(arm.length * i_q3, 6)),
        minus(num(eq27, 10)),
        minus(num(d.tip_rate, 10)),
    );
    Ok(section(SECTIONS[7].0, &heading(7), &body))
}

/// 9. The three kinetic-energy models, and the spin-up benchmark.
pub fn model_choice(r: &Results) -> Result<String> {
    let mut body = String::from(
        "<p>The equations of finite motion depend on how much of the kinetic energy's \
         configuration dependence is kept (<code>dynamics::Model</code>): \
         <b>linear</b> — the constant mass matrix of the undeformed arm, the default here; \
         <b>paper</b> — Eq. (15) as printed, whose ρA∫w² dx and m<sub>e</sub>q<sub>6</sub>² \
         terms make the hub inertia grow with the deflection and add the centrifugal load \
         q̇<sub>1</sub>²M d; <b>stiffened</b> — Eq. (15) plus the second-order foreshortening \
         of the inextensible link, −½q̇<sub>1</sub>² dᵀK<sub>G</sub>d, the geometric \
         stiffening of a spinning beam; <b>geometrically_exact</b> — no truncation at all \
         (<code>dynamics::cable</code>: an absolute-nodal-coordinate cable with large \
         rotations, the exact kinetic energy and the real axial stiffness EA, integrated by \
         RADAU5; it takes the stiffness part of the Rayleigh damping only, as strain-rate \
         damping, so it is compared in the speed scan below, where every model runs with \
         the same damping).</p>\n",
    );
    let linear = r.default_run();
    let models: Vec<&Run> = std::iter::once(linear).chain(r.models.iter()).collect();
    let a = &linear.run.summary;
    let rows: Vec<Vec<String>> = models
        .iter()
        .enumerate()
        .map(|(i, run)| {
            let name = if i == 0 {
                "linear (default)"
            } else {
                &run.label
            };
            let s = &run.run.summary;
            vec![
                esc(name),
                num(1e3 * s.peak_tip_deflection, 7),
                num(relative(s.peak_tip_deflection, a.peak_tip_deflection), 2),
                num(s.final_joint_angle.to_degrees(), 7),
                num(relative(s.final_joint_angle, a.final_joint_angle), 2),
                num(run.wall, 3),
            ]
        })
        .collect();
    body.push_str(&table(
        &[
            "model, default scenario",
            "peak tip deflection (mm)",
            "vs linear (rel.)",
            "final joint angle (deg)",
            "vs linear (rel.)",
            "wall time (s)",
        ],
        &rows,
    ));
    let spread = models
        .iter()
        .map(|run| {
            let s = &run.run.summary;
            relative(s.peak_tip_deflection, a.peak_tip_deflection)
                .max(relative(s.final_joint_angle, a.final_joint_angle))
        })
        .fold(0.0, f64::max);
    let _ = writeln!(
        body,
        "<p>{} (largest relative difference from the linear model {} %). The linear model, \
         the default here, leaves out the kinetic-energy terms quadratic in the deflection; \
         they matter when the arm spins fast compared with its first frequency, as \
         below.</p>",
        if spread < 0.02 {
            "On the paper's experiment the arm turns slowly and the models agree closely"
        } else {
            "On the paper's experiment the models differ noticeably"
        },
        short(100.0 * spread, 2)
    );
    body.push_str(&failure_note(&models));
    body.push_str(&speed_scan(r));

    let kane = &r.kane;
    let spin = match kane.motion.hub {
        flexarm::dynamics::HubMotion::SpinUp {
            spin_rate,
            spin_up_time,
        } => format!(
            "driven to {} rad/s over {} s, then held",
            short(spin_rate, 4),
            short(spin_up_time, 4)
        ),
        flexarm::dynamics::HubMotion::Free => "free".into(),
    };
    let arm = &kane.problem.arm;
    let _ = writeln!(
        body,
        "<h3>The spin-up benchmark of Kane, Ryan and Banerjee (1987)</h3>\n<p>A {} m \
         cantilever (ρA = {} kg/m, EI = {} N m², no tip mass) on a hub {} \
         (<code>scenarios/kane-spin-up.toml</code>, {} elements, {} s). Its first cantilever \
         frequency, {} rad/s, is below the final spin rate: without geometric stiffening the \
         centrifugal term q̇<sub>1</sub>²M d acts as a negative stiffness, which overcomes \
         the beam's own once the spin rate passes that frequency.</p>",
        short(arm.length, 4),
        short(arm.linear_density, 4),
        sci(arm.flexural_rigidity(), 3),
        spin,
        kane.elements,
        short(kane.motion.settings.duration, 4),
        num(r.kane_first_frequency, 3)
    );
    let rows: Vec<Vec<String>> = r
        .kane_runs
        .iter()
        .map(|run| {
            let s = &run.run.summary;
            let last = run
                .run
                .samples
                .last()
                .map_or(f64::NAN, |x| x.tip_deflection);
            vec![
                esc(&run.label),
                num(s.peak_tip_deflection, 4),
                num(last, 4),
                steps_cell(s),
                num(run.wall, 3),
            ]
        })
        .collect();
    body.push_str(&table(
        &[
            "model, spin-up",
            "peak tip deflection (m)",
            "tip deflection at the end (m)",
            "steps accepted (rejected)",
            "wall time (s)",
        ],
        &rows,
    ));
    body.push_str(&failure_note(&r.kane_runs.iter().collect::<Vec<_>>()));
    let mut chart = Chart::new(
        "Spin-up benchmark: tip deflection, by model",
        "time t (s)",
        "|tip deflection q₆| (m)",
    )
    .with_y_scale(Scale::Log10);
    let mut peak: f64 = 0.0;
    for run in &r.kane_runs {
        peak = peak.max(run.run.summary.peak_tip_deflection);
        chart = chart.with_series(Series::line(
            run.label.clone(),
            run.run
                .samples
                .iter()
                .map(|s| (s.t, s.tip_deflection.abs())),
        ));
    }
    if peak.is_finite() && peak > 1e-6 {
        chart = chart.with_y_range(1e-6, 10.0 * peak);
    }
    body.push_str(&figure(
        "fig-spin-up",
        &chart,
        "Magnitude of the tip deflection during the spin-up (log scale).",
    )?);
    if let [paper, stiffened, exact] = &r.kane_runs[..] {
        let e = exact.run.summary.peak_tip_deflection;
        let _ = writeln!(
            body,
            "<p>The geometrically exact link's peak, {} m, is {} % from the converged value of \
             an independent geometrically exact peer (Exudyn's ANCF cable, 0.573787 m, \
             <code>tools/reference</code>); the stiffened model's is {} % from it.</p>",
            num(e, 6),
            short(100.0 * (e / KANE_PEER_PEAK - 1.0), 2),
            short(
                100.0 * (stiffened.run.summary.peak_tip_deflection / KANE_PEER_PEAK - 1.0),
                2
            )
        );
        let (p, s) = (
            paper.run.summary.peak_tip_deflection,
            stiffened.run.summary.peak_tip_deflection,
        );
        let verdict = if !(p.is_finite()) || p > 100.0 * s {
            format!(
                "The paper model diverges: its peak tip deflection, {} m, is {} times the \
                 stiffened model's {} m and physically meaningless for a {} m beam. Eq. (15) \
                 is fine for the slow motion of the paper's experiment, but a spinning arm \
                 needs the stiffened model.",
                sci(p, 3),
                sci(p / s, 2),
                num(s, 4),
                short(arm.length, 4)
            )
        } else {
            format!(
                "Here the paper model stays within a factor {} of the stiffened one (peak {} m \
                 against {} m).",
                num(p / s, 3),
                num(p, 4),
                num(s, 4)
            )
        };
        let _ = writeln!(body, "<p>{verdict}</p>");
    }
    Ok(section(SECTIONS[8].0, &heading(8), &body))
}

/// The converged peak tip deflection of the spin-up benchmark by the geometrically exact
/// peer (Exudyn 1.13.6 ANCF `Cable2D`, N = 20, `tools/reference/README.md`), m.
const KANE_PEER_PEAK: f64 = 0.573787;

/// The speed scan of the model-choice section: every model against `geometrically_exact`.
fn speed_scan(r: &Results) -> String {
    let mut body = String::new();
    let length = r.scenario.problem.arm.length;
    let _ = writeln!(
        body,
        "<h3>Which model at which speed</h3>\n<p>The capture at approach speeds from {} to {} \
         m/s ({} s each, no friction, the damping's stiffness part only, {} elements): the \
         largest difference of each model's tip deflection from the geometrically exact \
         link's, in % of the latter's peak. Each truncated model is right in one regime: \
         <code>linear</code> where the deflection stays small (w<sub>max</sub>/l ≲ 0.02), \
         <code>stiffened</code> where the hub spins fast and the deflection stays small (the \
         spin-up below); beyond that only the geometrically exact link holds.</p>",
        short(SCAN_SPEEDS[0], 3),
        short(SCAN_SPEEDS[SCAN_SPEEDS.len() - 1], 3),
        short(SCAN_DURATION.min(r.scenario.motion.settings.duration), 3),
        r.scenario.elements
    );
    let rows: Vec<Vec<String>> = r
        .scan
        .iter()
        .zip(SCAN_SPEEDS)
        .filter_map(|(runs, speed)| {
            let (reference, others) = runs.split_first()?;
            let peak = reference.run.summary.peak_tip_deflection;
            let mut row = vec![
                short(speed, 3),
                num(peak / length, 3),
                format!(
                    "{} s, {}",
                    num(reference.wall, 3),
                    steps_cell(&reference.run.summary)
                ),
            ];
            for run in others {
                row.push(match &run.run.summary.failure {
                    Some(f) => format!("stops at {} ms", short(1e3 * f.time, 3)),
                    None => {
                        let d = run
                            .run
                            .samples
                            .iter()
                            .zip(&reference.run.samples)
                            .map(|(a, b)| (a.tip_deflection - b.tip_deflection).abs())
                            .fold(0.0, f64::max);
                        format!("{} %", short(100.0 * d / peak, 3))
                    }
                });
            }
            Some(row)
        })
        .collect();
    let mut header = vec![
        "speed (m/s)".to_string(),
        "w_max/l".to_string(),
        "geometrically_exact: wall time, steps accepted (rejected)".to_string(),
    ];
    header.extend(
        SCAN_MODELS[1..]
            .iter()
            .map(|m| format!("{} vs exact", m.name())),
    );
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    body.push_str(&table(&header, &rows));
    body
}

/// Wall impacts with a normal impulse below this count as the tiny sub-impacts at the end
/// of a train, N s.
const TINY_IMPULSE: f64 = 1e-5;

/// How many of the first impacts the section compares across the meshes.
const FIRST_IMPACTS: usize = 3;

/// A train of sub-impacts: consecutive wall impacts up to and including a plastic one
/// that holds the tip (or up to the end of the run).
struct Train {
    /// Impacts in the train.
    impacts: usize,
    /// Σ Λ_n over the train, N s.
    impulse: f64,
    /// Whether it ends held (its last impact plastic, regime "held").
    held: bool,
}

/// The wall impacts of a run, in time order.
fn wall_impacts(s: &Summary) -> Vec<&Impact> {
    s.impacts.iter().filter(|i| i.partner == "wall").collect()
}

/// The trains of a run's wall impacts: each ends with a held impact; impacts after the
/// last held one make an open train.
fn trains(impacts: &[&Impact]) -> Vec<Train> {
    let mut out: Vec<Train> = Vec::new();
    let mut open = false;
    for i in impacts {
        if !open {
            out.push(Train {
                impacts: 0,
                impulse: 0.0,
                held: false,
            });
            open = true;
        }
        if let Some(t) = out.last_mut() {
            t.impacts += 1;
            t.impulse += i.normal_impulse;
            if i.regime == ImpactRegime::Held {
                t.held = true;
                open = false;
            }
        }
    }
    out
}

/// "21 + 13 + 14": the impacts of each train, an open one marked.
fn train_cell(trains: &[Train]) -> String {
    if trains.is_empty() {
        return "–".into();
    }
    trains
        .iter()
        .map(|t| {
            if t.held {
                t.impacts.to_string()
            } else {
                format!("{} (not held)", t.impacts)
            }
        })
        .collect::<Vec<_>>()
        .join(" + ")
}

/// The wall impacts of one run of the wall strike, and their trains.
struct WallRun<'a> {
    /// Elements.
    elements: usize,
    /// The wall impacts, in time order.
    impacts: Vec<&'a Impact>,
    /// Their trains.
    trains: Vec<Train>,
    /// Σ Λ_n, N s.
    total: f64,
}

/// The wall impacts of each run of the study.
fn wall_runs(runs: &[Run]) -> Vec<WallRun<'_>> {
    runs.iter()
        .map(|run| {
            let impacts = wall_impacts(&run.run.summary);
            WallRun {
                elements: run.run.summary.elements,
                total: impacts.iter().map(|i| i.normal_impulse).sum(),
                trains: trains(&impacts),
                impacts,
            }
        })
        .collect()
}

/// A signed relative change in % for prose and tables, with a true minus sign.
fn percent_change(new: f64, old: f64) -> String {
    let p = 100.0 * (new - old) / old;
    format!(
        "{}{} %",
        if p >= 0.0 { "+" } else { "−" },
        short(p.abs(), 2)
    )
}

/// "0.63 N s at N = 10 and 0.62 N s at N = 20": one value per count, with its unit.
fn per_count(counts: &[usize], values: &[String], unit: &str) -> String {
    let items: Vec<String> = counts
        .iter()
        .zip(values)
        .map(|(n, v)| format!("{v} {unit} at N = {n}"))
        .collect();
    and_list(&items)
}

/// The methods of `runs`, each once in order of first use, upper case (an exact run with
/// held-contact phases says so).
fn methods_of<'a>(runs: impl IntoIterator<Item = &'a Run>) -> Vec<String> {
    let mut methods: Vec<(String, bool)> = Vec::new();
    for run in runs {
        let s = &run.run.summary;
        let (name, held) = (s.integrator.to_uppercase(), s.radau5_phases > 0);
        match methods.iter_mut().find(|(m, _)| *m == name) {
            Some((_, h)) => *h |= held,
            None => methods.push((name, held)),
        }
    }
    methods
        .into_iter()
        .map(|(m, held)| {
            if held {
                m + " (its held phases on RADAU5)"
            } else {
                m
            }
        })
        .collect()
}

/// 10. The wall strike: trains of sub-impacts, and their convergence in N.
pub fn sub_impacts(r: &Results) -> Result<String> {
    let i = number("sub-impacts") - 1;
    let s = &r.wall_strike;
    let study = &r.walls;
    let counts = &study.counts;
    let Some(wall) = s.motion.wall else {
        return Ok(section(
            SECTIONS[i].0,
            &heading(i),
            "<p class=\"warning\">The wall-strike scenario has no wall.</p>\n",
        ));
    };
    let arm = &s.problem.arm;
    let l = arm.length;
    let settings = &s.motion.settings;
    // The approach, from the first sample.
    let (gap0, speed0) = study
        .runs
        .first()
        .and_then(|run| run.run.samples.first())
        .map_or((f64::NAN, f64::NAN), |x| {
            let tip = Tip::new(l, x.joint_angle, x.tip_deflection);
            let v = tip.velocity(x.joint_rate, x.tip_rate);
            (
                tip.gap(&wall),
                -(wall.normal[0] * v[0] + wall.normal[1] * v[1]),
            )
        });
    let methods = methods_of(&study.runs);
    let counts_text: Vec<String> = counts.iter().map(usize::to_string).collect();
    let (alpha, beta) = s.motion.damping.map_or(("0".into(), "0".into()), |d| {
        (
            short(d.mass_coefficient, 4),
            sci(d.stiffness_coefficient, 3),
        )
    });
    let mut body = format!(
        "<p>A wall (<code>[[stop]] kind = \"wall\"</code>, <code>dynamics::walls</code>) is a \
         plane the tip must not cross. Here the paper's link (l = {} m) and end effector \
         (m<sub>e</sub> = {} kg) turn on a rotor of J<sub>r</sub> = {} kg m² <span \
         class=\"badge\">assumed</span> (the paper's hub: {} kg m²), no object, no joint \
         friction, Rayleigh damping α = {alpha} 1/s, β = {beta} s, and the tip approaches, \
         at {} m/s, a wall {} mm ahead (<code>scenarios/wall-strike.toml</code>): restitution \
         e = {} (<code>restitution_law = \"{}\"</code>) and Coulomb friction μ = {} in each \
         impact. Each impact is located as the gap g = n·(r − p) falling through 0 and \
         resolved by the impact process in the normal impulse Λ<sub>n</sub>; a rebound slower \
         than {} m/s, or one that would return within {} s, is plastic and holds the tip on \
         the wall until the wall's force would pull. A <i>train</i> of sub-impacts ends with \
         such a held impact. Simulated: the first {} s on N = {} elements, by {} \
         (<code>integrator = \"{}\"</code>, rtol = {}, atol = {}, {} samples/s).</p>\n",
        short(l, 6),
        short(arm.tip_mass, 6),
        short(arm.hub_inertia, 6),
        sci(r.scenario.problem.arm.hub_inertia, 5),
        short(speed0, 3),
        short(1e3 * gap0, 3),
        short(wall.restitution, 3),
        wall.restitution_law.name(),
        short(wall.friction_coefficient, 3),
        sci(wall.rest_speed, 2),
        sci(MIN_IMPACT_INTERVAL, 2),
        short(study.duration, 3),
        counts_text.join(", "),
        and_list(&methods),
        esc(settings.integrator.name()),
        sci(settings.rtol, 2),
        sci(settings.atol, 2),
        short(settings.sample_rate, 6),
    );

    let stats = wall_runs(&study.runs);

    // The table: one row per mesh.
    let rows: Vec<Vec<String>> = study
        .runs
        .iter()
        .zip(&stats)
        .enumerate()
        .map(|(k, (run, st))| {
            let sm = &run.run.summary;
            let first = st.impacts.first();
            let held = st
                .impacts
                .iter()
                .find(|i| i.regime == ImpactRegime::Held)
                .map(|i| i.time);
            vec![
                st.elements.to_string(),
                st.impacts.len().to_string(),
                train_cell(&st.trains),
                num(st.total, 6),
                match k.checked_sub(1).map(|j| stats[j].total) {
                    Some(prev) if prev != 0.0 => percent_change(st.total, prev),
                    _ => "–".into(),
                },
                num(st.impacts.iter().map(|i| i.energy_lost).sum::<f64>(), 5),
                first.map_or("–".into(), |i| num(i.time, 8)),
                first.map_or("–".into(), |i| num(i.normal_impulse, 6)),
                held.map_or("–".into(), |t| num(t, 6)),
                st.impacts.last().map_or("–".into(), |i| num(i.time, 6)),
                num(sm.energy_balance_error, 2),
                num(sm.momentum_balance_error, 2),
            ]
        })
        .collect();
    body.push_str(&table(
        &[
            "N",
            "impacts",
            "trains: impacts each",
            "total Σ Λ<sub>n</sub> (N s)",
            "vs previous N",
            "energy dissipated in impacts (J)",
            "first impact t (s)",
            "first impact Λ<sub>n</sub> (N s)",
            "tip first held (s)",
            "last impact (s)",
            "energy-balance error",
            "momentum-balance error",
        ],
        &rows,
    ));
    let _ = writeln!(
        body,
        "<p class=\"note\">Σ Λ<sub>n</sub> sums the impacts' normal impulses; while the tip is \
         held, the wall acts by a force, not an impulse, and is not in it. Energy- and \
         momentum-balance errors: max|E − W − E(0)| / max E and max|H − A − H(0)| / max|H| \
         over the samples (Section {}), with the impacts' ΔT in W and moments in A. Wall \
         time of each run, sharing {} threads with the rest of the report: {}.</p>",
        number("diagnostics"),
        r.threads,
        study
            .runs
            .iter()
            .map(|run| format!("N = {}: {} s", run.run.summary.elements, num(run.wall, 2)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    body.push_str(&failure_note(&study.runs.iter().collect::<Vec<_>>()));

    // The first impacts, mesh by mesh.
    let k_first = stats
        .iter()
        .map(|st| st.impacts.len())
        .min()
        .unwrap_or(0)
        .min(FIRST_IMPACTS);
    let first_rows: Vec<Vec<String>> = stats
        .iter()
        .map(|st| {
            let mut row = vec![st.elements.to_string()];
            for i in &st.impacts[..k_first] {
                row.push(num(i.time, 8));
                row.push(num(i.normal_impulse, 6));
            }
            row
        })
        .collect();
    let mut header: Vec<String> = vec!["N".into()];
    for k in 1..=k_first {
        header.push(format!("t<sub>{k}</sub> (s)"));
        header.push(format!("Λ<sub>n,{k}</sub> (N s)"));
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    if k_first > 0 {
        let _ = writeln!(
            body,
            "<h3>The first {k_first} impacts</h3>\n<p>Time t<sub>k</sub> and normal impulse \
             Λ<sub>n,k</sub> of impact k on each mesh.</p>"
        );
        body.push_str(&table(&header, &first_rows));
    }

    // The impact train.
    let mut train_chart = Chart::new(
        "Wall strike: normal impulse per impact",
        "time t (s)",
        "normal impulse Λₙ (N s)",
    )
    .with_y_scale(Scale::Log10)
    .with_x_range(0.0, study.duration);
    for st in &stats {
        train_chart = train_chart.with_series(Series::markers(
            format!("N = {}", st.elements),
            st.impacts
                .iter()
                .map(|i| (i.time, i.normal_impulse))
                .filter(|p| p.1 > 0.0),
        ));
    }
    let held: Vec<(f64, f64)> = stats
        .iter()
        .flat_map(|st| &st.impacts)
        .filter(|i| i.regime == ImpactRegime::Held && i.normal_impulse > 0.0)
        .map(|i| (i.time, i.normal_impulse))
        .collect();
    if !held.is_empty() {
        train_chart = train_chart.with_series(Series::markers("held (plastic), every N", held));
    }
    body.push_str(&figure(
        "fig-impact-train",
        &train_chart,
        &format!(
            "The impact train: Λ<sub>n</sub> of every impact on the wall against its time (log \
             scale), for N = {}; the plastic impacts that hold the tip, ending each train, \
             marked for every N. Within a train the impulses fall geometrically (a straight \
             line on this axis) and the impacts crowd towards the held one.",
            counts_text.join(", ")
        ),
    )?);

    // The gap.
    let mut gap_chart = Chart::new(
        format!(
            "Wall strike: gap of the tip to the wall, first {} s",
            short(study.duration, 3)
        ),
        "time t (s)",
        "gap n·(r − p) (mm)",
    )
    .with_x_range(0.0, study.duration);
    for run in &study.runs {
        gap_chart = gap_chart.with_series(Series::line(
            format!("N = {}", run.run.summary.elements),
            until(&run.run.samples, study.duration).map(|x| {
                (
                    x.t,
                    1e3 * Tip::new(l, x.joint_angle, x.tip_deflection).gap(&wall),
                )
            }),
        ));
    }
    body.push_str(&figure(
        "fig-wall-gap",
        &gap_chart,
        &format!(
            "The tip's gap to the wall g = n·(r − p), r = R(q<sub>1</sub>)(l, \
             q<sub>6</sub>), at {} samples/s: zero at each impact and while the tip is held; \
             the sub-impacts of a train are closer together than the samples.",
            short(settings.sample_rate, 6)
        ),
    )?);
    body.push_str(&sub_impact_interpretation(&stats));
    Ok(section(SECTIONS[i].0, &heading(i), &body))
}

/// What the wall strike's mesh study shows, in words from the numbers.
fn sub_impact_interpretation(stats: &[WallRun]) -> String {
    let (Some(coarse), Some(fine)) = (stats.first(), stats.last()) else {
        return String::new();
    };
    if stats.iter().any(|st| st.impacts.is_empty()) {
        return "<p>Not every run has an impact on the wall.</p>\n".into();
    }
    let counts: Vec<usize> = stats.iter().map(|st| st.elements).collect();
    let finest = fine.elements;
    let mut out = String::from("<p>");
    // The first impact.
    let t1: Vec<f64> = stats.iter().map(|st| st.impacts[0].time).collect();
    let spread = t1.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
        - t1.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let _ = write!(
        out,
        "The first impact comes at t = {} s on every mesh (the times differ by at most {} \
         s){}. ",
        num(fine.impacts[0].time, 8),
        sci(spread, 2),
        if spread <= 1e-12 * fine.impacts[0].time.abs().max(1.0) {
            ": the approach does not depend on N"
        } else {
            ""
        }
    );
    let l1: Vec<Option<f64>> = stats
        .iter()
        .map(|st| Some(st.impacts[0].normal_impulse))
        .collect();
    let values: Vec<String> = l1.iter().map(|x| num(x.unwrap_or(f64::NAN), 5)).collect();
    // Convergence needs three meshes to be seen: successive differences of one sign,
    // shrinking.
    let converging = stats.len() > 2 && monotone(&l1);
    let order = mesh_orders(&counts, &l1).last().copied().flatten();
    let _ = write!(
        out,
        "Its normal impulse is {}{}; at N = {} it differs from N = {finest}'s by {}. ",
        per_count(&counts, &values, "N s"),
        if converging {
            format!(
                ": the first impact converges in N, the successive differences keeping one \
                 sign and shrinking{}",
                order.map_or(String::new(), |p| format!(
                    " (observed order {} from the three finest meshes)",
                    num(p, 2)
                ))
            )
        } else if stats.len() > 2 {
            ": not monotone in N, so these meshes do not show it converging".to_string()
        } else {
            String::new()
        },
        coarse.elements,
        percent_change(
            coarse.impacts[0].normal_impulse,
            fine.impacts[0].normal_impulse
        )
        .trim_start_matches(['+', '−'])
    );
    // The next few impacts against the finest mesh.
    let k_first = stats
        .iter()
        .map(|st| st.impacts.len())
        .min()
        .unwrap_or(0)
        .min(FIRST_IMPACTS);
    if k_first > 1 && stats.len() > 1 {
        let worst = |st: &WallRun, time: bool| {
            (1..k_first)
                .map(|k| {
                    let (a, b) = (st.impacts[k], fine.impacts[k]);
                    if time {
                        relative(a.time, b.time)
                    } else {
                        relative(a.normal_impulse, b.normal_impulse)
                    }
                })
                .fold(0.0, f64::max)
        };
        let next: Vec<String> = (2..=k_first).map(|k| k.to_string()).collect();
        let parts: Vec<String> = stats[..stats.len() - 1]
            .iter()
            .map(|st| {
                format!(
                    "{} % in time and {} % in impulse at N = {}",
                    sci(100.0 * worst(st, true), 2),
                    sci(100.0 * worst(st, false), 2),
                    st.elements
                )
            })
            .collect();
        let _ = write!(
            out,
            "Impacts {} differ from N = {finest}'s by at most {}.",
            and_list(&next),
            and_list(&parts)
        );
    }
    out.push_str("</p>\n<p>");
    // The count of sub-impacts.
    let n_impacts: Vec<String> = stats
        .iter()
        .map(|st| st.impacts.len().to_string())
        .collect();
    let n_trains: Vec<String> = stats.iter().map(|st| st.trains.len().to_string()).collect();
    let tiny: Vec<usize> = stats
        .iter()
        .map(|st| {
            st.impacts
                .iter()
                .filter(|i| i.normal_impulse < TINY_IMPULSE)
                .count()
        })
        .collect();
    let same = |v: &[String]| v.windows(2).all(|w| w[0] == w[1]);
    if same(&n_impacts) {
        let _ = write!(
            out,
            "The number of sub-impacts is the same on every mesh, {}. ",
            n_impacts[0]
        );
    } else {
        let _ = write!(
            out,
            "The number of sub-impacts depends on the mesh: {}",
            per_count(&counts, &n_impacts, "impacts")
        );
        if same(&n_trains) {
            let _ = write!(out, ", in {} trains on every mesh. ", n_trains[0]);
        } else {
            let _ = write!(
                out,
                ", in {} trains: the trains themselves change with N. ",
                and_list(&n_trains)
            );
        }
    }
    let tiny_text: Vec<String> = tiny.iter().map(usize::to_string).collect();
    let _ = write!(
        out,
        "The late, tiny sub-impacts at the ends of the trains, Λ<sub>n</sub> below {} N s, \
         number {}{}. ",
        sci(TINY_IMPULSE, 1),
        and_list(&tiny_text),
        if same(&tiny_text) {
            ": the same on every mesh".to_string()
        } else if let [_, _, .., a, b] = tiny_text.as_slice() {
            format!(
                ": their count depends on the mesh{}",
                if a == b {
                    ", though the two finest meshes agree"
                } else {
                    ""
                }
            )
        } else {
            ": their count depends on the mesh".to_string()
        }
    );
    if let [_, .., a, b] = stats {
        let (na, nb) = (a.impacts.len(), b.impacts.len());
        let _ = write!(
            out,
            "Between the two finest meshes, N = {} and {}, the count {}. ",
            a.elements,
            b.elements,
            if na == nb {
                "is the same".to_string()
            } else {
                format!("changes from {na} to {nb}")
            }
        );
    }
    // The total impulse.
    let shares: Vec<f64> = stats
        .iter()
        .filter_map(|st| Some(st.trains.first()?.impulse / st.total))
        .collect();
    let (lo, hi) = shares
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    let has_shares = shares.len() == stats.len();
    if has_shares {
        let _ = write!(
            out,
            "The first train carries {}{} % of Σ Λ<sub>n</sub> on every mesh",
            if hi - lo < 5e-4 {
                String::new()
            } else {
                format!("{}–", short(100.0 * lo, 3))
            },
            short(100.0 * hi, 3)
        );
    }
    let changes: Vec<f64> = stats
        .windows(2)
        .map(|w| (w[1].total - w[0].total) / w[0].total)
        .collect();
    if !changes.is_empty() {
        let text: Vec<String> = stats
            .windows(2)
            .map(|w| {
                format!(
                    "{} from N = {} to {}",
                    percent_change(w[1].total, w[0].total),
                    w[0].elements,
                    w[1].elements
                )
            })
            .collect();
        let shrink = changes.windows(2).all(|w| w[1].abs() < w[0].abs());
        let one_sign = changes.windows(2).all(|w| w[1].signum() == w[0].signum());
        let _ = write!(
            out,
            "{} total changes by {}{}.",
            if has_shares { "; the" } else { "The" },
            and_list(&text),
            match (changes.len() > 1, shrink, one_sign) {
                (false, _, _) => String::new(),
                (true, true, true) => ": the changes shrink and keep one sign".into(),
                (true, true, false) => ": the changes shrink but do not keep one sign".into(),
                (true, false, _) => ": the changes do not shrink steadily".into(),
            }
        );
    }
    out.push_str("</p>\n");
    out
}

/// The object's impacts of a run (partner "object"), in time order.
fn object_impacts(s: &Summary) -> Vec<&Impact> {
    s.impacts.iter().filter(|i| i.partner == "object").collect()
}

/// The re-contacts of one run of the re-contact study.
struct Recontacts<'a> {
    /// The run.
    run: &'a Run,
    /// Elements.
    elements: usize,
    /// The impacts on the object, in time order.
    impacts: Vec<&'a Impact>,
    /// How many of them are plastic and hold the ball (regime "held").
    held: usize,
    /// Σ Λ_n, N s.
    total: f64,
    /// Energy dissipated in them, J.
    dissipated: f64,
    /// The ball's gap to the face at the last sample, m.
    final_gap: Option<f64>,
}

/// The re-contacts of `run`, on a link of length `l` (m) with the object contact
/// `contact`.
fn recontacts<'a>(run: &'a Run, l: f64, contact: &ObjectContact) -> Recontacts<'a> {
    let impacts = object_impacts(&run.run.summary);
    Recontacts {
        run,
        elements: run.run.summary.elements,
        held: impacts
            .iter()
            .filter(|i| i.regime == ImpactRegime::Held)
            .count(),
        total: impacts.iter().map(|i| i.normal_impulse).sum(),
        dissipated: impacts.iter().map(|i| i.energy_lost).sum(),
        final_gap: run.run.samples.last().map(|x| {
            recontact_gap(
                &Tip::new(l, x.joint_angle, x.tip_deflection),
                contact,
                x.object_position,
            )
        }),
        impacts,
    }
}

/// Where the ball is at the end of a run: "free", or "held from t s".
fn ball_at_end(s: &Summary) -> String {
    s.object_held_from
        .map_or("free".into(), |t| format!("held from {} s", num(t, 6)))
}

/// The table cells of one run of the re-contact study after its labels: impacts, held,
/// Σ Λ_n (then `change`, when given), energy dissipated, first re-contact's time and
/// impulse, last impact, the ball at the end, its final gap, the balance errors, the
/// steps.
fn recontact_cells(st: &Recontacts, change: Option<String>) -> Vec<String> {
    let sm = &st.run.run.summary;
    let first = st.impacts.first();
    let mut cells = vec![
        st.impacts.len().to_string(),
        st.held.to_string(),
        num(st.total, 6),
    ];
    cells.extend(change);
    cells.extend([
        num(st.dissipated, 5),
        first.map_or("–".into(), |i| num(i.time, 6)),
        first.map_or("–".into(), |i| num(i.normal_impulse, 6)),
        st.impacts.last().map_or("–".into(), |i| num(i.time, 6)),
        ball_at_end(sm),
        st.final_gap.map_or("–".into(), |g| num(1e3 * g, 4)),
        num(sm.energy_balance_error, 2),
        num(sm.momentum_balance_error, 2),
        sm.accepted_steps.to_string(),
    ]);
    cells
}

/// The headers of [`recontact_cells`] (with the change column when `change`).
fn recontact_headers(change: bool) -> Vec<&'static str> {
    let mut h = vec![
        "impacts on the object",
        "held (plastic)",
        "Σ Λ<sub>n</sub> (N s)",
    ];
    if change {
        h.push("vs previous N");
    }
    h.extend([
        "energy dissipated in impacts (J)",
        "first re-contact t (s)",
        "first re-contact Λ<sub>n</sub> (N s)",
        "last impact (s)",
        "ball at the end",
        "gap at the end (mm)",
        "energy-balance error",
        "momentum-balance error",
        "steps accepted",
    ]);
    h
}

/// 11. Re-contact: the ball's returns onto the end effector after a plastic strike.
pub fn recontact(r: &Results) -> Result<String> {
    let i = number("recontact") - 1;
    let s = &r.recontact_scenario;
    let study = &r.recontact;
    let Some(contact) = s.motion.object_contact.filter(|c| c.active()) else {
        return Ok(section(
            SECTIONS[i].0,
            &heading(i),
            "<p class=\"warning\">The re-contact scenario has no end-effector face.</p>\n",
        ));
    };
    let arm = &s.problem.arm;
    let l = arm.length;
    let settings = &s.motion.settings;
    let counts_text: Vec<String> = study.counts.iter().map(usize::to_string).collect();
    let methods = methods_of(study.runs.iter().chain(&study.variant));
    let ball = &s.problem.object;
    let mut body = format!(
        "<p>After a collision the object flies on. With a flat end effector — a face of \
         half-width b along the link at the tip (<code>arm.face_half_width</code>, \
         <code>dynamics::recontact</code>) — the object's later returns onto the face are \
         impacts. Here the paper's link (l = {} m) and end effector (m<sub>e</sub> = {} kg) \
         on a rotor of J<sub>r</sub> = {} kg m² <span class=\"badge\">assumed</span> (the \
         paper's hub: {} kg m²), {}, strike a ball of m = {} kg \
         and radius R = {} mm ({}) at rest, the tip moving at l q̇<sub>1</sub><sup>−</sup> = \
         {} m/s, with restitution e = {} and {} tangential law, the same law in every \
         re-contact; the face is {} mm wide (b = {} mm) \
         (<code>scenarios/recontact.toml</code>). Each return is located as the ball's gap to \
         the face g = e<sub>⊥</sub>·(c − r) − R falling through 0 and resolved by the impact \
         process in the normal impulse Λ<sub>n</sub>; a rebound slower than {} m/s, or one \
         that would return within {} s, is plastic and holds the ball on the face until the \
         face's force would pull. Simulated: the first {} s on N = {} elements, every mode \
         kept, by {} (<code>integrator = \"{}\"</code>, rtol = {}, atol = {}, {} \
         samples/s); the \
         variant with e = {} (at the strike and in the re-contacts) on N = {}.</p>\n",
        short(l, 6),
        short(arm.tip_mass, 6),
        short(arm.hub_inertia, 6),
        sci(r.scenario.problem.arm.hub_inertia, 5),
        match (s.motion.friction.is_some(), s.motion.damping) {
            (false, None) => "no joint friction, no damping".to_string(),
            (true, None) => "joint friction, no damping".to_string(),
            (f, Some(d)) => format!(
                "{}, Rayleigh damping α = {} 1/s, β = {} s",
                if f {
                    "joint friction"
                } else {
                    "no joint friction"
                },
                short(d.mass_coefficient, 4),
                sci(d.stiffness_coefficient, 3)
            ),
        },
        ball.mass().map_or("–".into(), |m| short(m, 4)),
        short(1e3 * contact.radius, 4),
        if contact.radius > 0.0 {
            "a sphere"
        } else {
            "a point"
        },
        short(l * s.problem.state.joint_rate, 3),
        short(contact.restitution, 3),
        if contact.friction_coefficient == 0.0 {
            "the frictionless".to_string()
        } else {
            format!("μ = {}", short(contact.friction_coefficient, 3))
        },
        short(2e3 * contact.face_half_width, 4),
        short(1e3 * contact.face_half_width, 4),
        sci(contact.rest_speed, 2),
        sci(MIN_IMPACT_INTERVAL, 2),
        short(study.duration, 3),
        counts_text.join(", "),
        and_list(&methods),
        esc(settings.integrator.name()),
        sci(settings.rtol, 2),
        sci(settings.atol, 2),
        short(settings.sample_rate, 6),
        short(study.restitution, 3),
        study.counts.first().copied().unwrap_or(0),
    );

    let stats: Vec<Recontacts> = study
        .runs
        .iter()
        .map(|run| recontacts(run, l, &contact))
        .collect();
    let rows: Vec<Vec<String>> = stats
        .iter()
        .enumerate()
        .map(|(k, st)| {
            let change = match k.checked_sub(1).map(|j| stats[j].total) {
                Some(prev) if prev != 0.0 => percent_change(st.total, prev),
                _ => "–".into(),
            };
            let mut row = vec![st.elements.to_string()];
            row.extend(recontact_cells(st, Some(change)));
            row
        })
        .collect();
    let mut header = vec!["N"];
    header.extend(recontact_headers(true));
    body.push_str(&table(&header, &rows));
    let all_runs: Vec<&Run> = study.runs.iter().chain(&study.variant).collect();
    let _ = writeln!(
        body,
        "<p class=\"note\">Σ Λ<sub>n</sub> sums the normal impulses of the ball's returns \
         (the strike at t = 0 is not among them); while the ball is held, the face acts by a \
         force, not an impulse, and is not in it. Gap at the end: g at t = {} s. Energy- and \
         momentum-balance errors: max|E − W − E(0)| / max E and max|H − A − H(0)| / max|H| \
         over the samples (Section {}), E and H of arm and ball together. Wall time of each \
         run, sharing {} threads with the rest of the report: {}.</p>",
        short(study.duration, 3),
        number("diagnostics"),
        r.threads,
        all_runs
            .iter()
            .map(|run| format!("{}: {} s", esc(&run.label), num(run.wall, 2)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if let [first, .., last] = stats.as_slice() {
        // The exact propagation steps only in its held phases (on RADAU5); an integrator's
        // work is what bounds the study's meshes.
        let exact = stats
            .iter()
            .all(|s| s.run.run.summary.integrator == "exact");
        let _ = writeln!(
            body,
            "<p class=\"note\">{} grow ×{} from N = {} to {} (column “steps \
             accepted”){}.</p>",
            if exact {
                "The accepted steps of the exact propagation's held phases on RADAU5".to_string()
            } else {
                format!("{}'s accepted steps", and_list(&methods))
            },
            short(
                last.run.run.summary.accepted_steps as f64
                    / first.run.run.summary.accepted_steps.max(1) as f64,
                3
            ),
            first.elements,
            last.elements,
            if exact {
                String::new()
            } else {
                format!(
                    ", its work faster still; the study stops at N = {} to keep the report's cost",
                    last.elements
                )
            }
        );
    }
    body.push_str(&failure_note(&all_runs));
    for run in &all_runs {
        for w in &run.run.summary.warnings {
            let _ = writeln!(
                body,
                "<p class=\"warning\">{}: {}</p>",
                esc(&run.label),
                esc(w)
            );
        }
    }

    // The variant.
    let variant = study
        .variant
        .as_ref()
        .map(|run| recontacts(run, l, &contact));
    if let Some(v) = &variant {
        let _ = writeln!(
            body,
            "<h3>With restitution e = {}</h3>\n<p>The same strike and re-contacts with e = {} \
             instead of {}.</p>",
            short(study.restitution, 3),
            short(study.restitution, 3),
            short(contact.restitution, 3)
        );
        let mut row = vec![short(study.restitution, 3), v.elements.to_string()];
        row.extend(recontact_cells(v, None));
        let mut header = vec!["e", "N"];
        header.extend(recontact_headers(false));
        body.push_str(&table(&header, &[row]));
    }

    // The impact train of the finest mesh, and the variant's impacts.
    let mut chart = Chart::new(
        "Re-contact: normal impulse per impact on the ball",
        "time t (s)",
        "normal impulse Λₙ (N s)",
    )
    .with_y_scale(Scale::Log10)
    .with_x_range(0.0, study.duration);
    let mut plotted = false;
    let mut add = |chart: Chart, label: String, points: Vec<(f64, f64)>| {
        if points.is_empty() {
            chart
        } else {
            plotted = true;
            chart.with_series(Series::markers(label, points))
        }
    };
    if let Some(fine) = stats.last() {
        let points = |held: bool| -> Vec<(f64, f64)> {
            fine.impacts
                .iter()
                .filter(|i| (i.regime == ImpactRegime::Held) == held && i.normal_impulse > 0.0)
                .map(|i| (i.time, i.normal_impulse))
                .collect()
        };
        let e = short(contact.restitution, 3);
        chart = add(
            chart,
            format!("N = {}, e = {e}: not held", fine.elements),
            points(false),
        );
        chart = add(
            chart,
            format!("N = {}, e = {e}: held (plastic)", fine.elements),
            points(true),
        );
    }
    if let Some(v) = &variant {
        chart = add(
            chart,
            format!("N = {}, e = {}", v.elements, short(study.restitution, 3)),
            v.impacts
                .iter()
                .filter(|i| i.normal_impulse > 0.0)
                .map(|i| (i.time, i.normal_impulse))
                .collect(),
        );
    }
    if plotted {
        body.push_str(&figure(
            "fig-recontact-train",
            &chart,
            &format!(
                "The impact train: Λ<sub>n</sub> of every return of the ball onto the face \
                 against its time (log scale), on the finest mesh, N = {}, the plastic \
                 impacts that hold the ball marked apart{}.",
                stats.last().map_or(0, |st| st.elements),
                variant.as_ref().map_or(String::new(), |v| format!(
                    ", and the returns of the variant with e = {} (N = {})",
                    short(study.restitution, 3),
                    v.elements
                ))
            ),
        )?);
    }
    body.push_str(&recontact_interpretation(
        &stats,
        variant.as_ref(),
        study,
        contact.restitution,
    ));
    Ok(section(SECTIONS[i].0, &heading(i), &body))
}

/// What the re-contact study shows, in words from the numbers.
fn recontact_interpretation(
    stats: &[Recontacts],
    variant: Option<&Recontacts>,
    study: &RecontactStudy,
    restitution: f64,
) -> String {
    let (Some(coarse), Some(fine)) = (stats.first(), stats.last()) else {
        return String::new();
    };
    let mut out = String::from("<p>");
    if stats.iter().any(|st| st.impacts.is_empty()) {
        out.push_str("The ball does not return onto the face on every mesh. ");
    } else {
        let counts: Vec<usize> = stats.iter().map(|st| st.elements).collect();
        let n: Vec<String> = stats
            .iter()
            .map(|st| st.impacts.len().to_string())
            .collect();
        let h: Vec<String> = stats.iter().map(|st| st.held.to_string()).collect();
        let _ = write!(
            out,
            "The ball returns onto the face {} times ({} plastic impacts that hold it)",
            and_list(&n),
            and_list(&h)
        );
        if stats.len() > 1 {
            let ratio = fine.impacts.len() as f64 / coarse.impacts.len() as f64;
            let same = n.windows(2).all(|w| w[0] == w[1]);
            let _ = write!(
                out,
                " on N = {}: {}. ",
                and_list(&counts.iter().map(usize::to_string).collect::<Vec<_>>()),
                if same {
                    "the count is the same on every mesh".to_string()
                } else {
                    format!(
                        "the count depends on the mesh, ×{} from N = {} to {}, and is not \
                         converged on these meshes",
                        short(ratio, 3),
                        coarse.elements,
                        fine.elements
                    )
                }
            );
        } else {
            let _ = write!(out, " on N = {}. ", coarse.elements);
        }
        // The first re-contact.
        let t1: Vec<String> = stats.iter().map(|st| sci(st.impacts[0].time, 3)).collect();
        let l1: Vec<String> = stats
            .iter()
            .map(|st| sci(st.impacts[0].normal_impulse, 3))
            .collect();
        let _ = write!(
            out,
            "The first re-contact comes {}at t = {} s, with Λ<sub>n</sub> = {} N s",
            if stats
                .iter()
                .all(|st| st.impacts[0].time < 1e-3 * study.duration)
            {
                "right after the strike, "
            } else {
                ""
            },
            and_list(&t1),
            and_list(&l1)
        );
        if stats.len() > 1 {
            let tr = coarse.impacts[0].time / fine.impacts[0].time;
            let nr = fine.elements as f64 / coarse.elements as f64;
            let _ = write!(
                out,
                " (on N = {} and {}): its time shrinks by ×{} as N grows ×{}{}",
                coarse.elements,
                fine.elements,
                short(tr, 3),
                short(nr, 3),
                if (tr / nr - 1.0).abs() < 0.05 {
                    ", in proportion to the element length l/N: a return on the mesh's scale \
                     that tends to the strike itself as N grows, not a time that converges"
                } else {
                    ""
                }
            );
        }
        out.push_str(". ");
        // The totals.
        if stats.len() > 1 {
            let change = |f: &dyn Fn(&Recontacts) -> f64| -> Vec<String> {
                stats
                    .windows(2)
                    .map(|w| {
                        let (a, b) = (f(&w[0]), f(&w[1]));
                        format!(
                            "{} from N = {} to {}",
                            if a == 0.0 {
                                "–".to_string()
                            } else {
                                percent_change(b, a)
                            },
                            w[0].elements,
                            w[1].elements
                        )
                    })
                    .collect()
            };
            // Whether the sums move less than the count (relative change, coarsest to
            // finest).
            let rel = |a: f64, b: f64| {
                if a == 0.0 {
                    f64::INFINITY
                } else {
                    ((b - a) / a).abs()
                }
            };
            let count_change = rel(coarse.impacts.len() as f64, fine.impacts.len() as f64);
            let steadier = rel(coarse.total, fine.total) < count_change
                && rel(coarse.dissipated, fine.dissipated) < count_change;
            let _ = write!(
                out,
                "Σ Λ<sub>n</sub> changes by {} (to {} N s) and the energy dissipated in the \
                 impacts by {} (to {} J){}. ",
                and_list(&change(&|st| st.total)),
                short(fine.total, 4),
                and_list(&change(&|st| st.dissipated)),
                short(fine.dissipated, 4),
                if steadier {
                    ": the sums over the train move far less than the count of impacts"
                } else {
                    ""
                }
            );
        } else {
            let _ = write!(
                out,
                "Σ Λ<sub>n</sub> = {} N s; the impacts dissipate {} J. ",
                short(fine.total, 4),
                short(fine.dissipated, 4)
            );
        }
        // The end.
        let last: Vec<f64> = stats
            .iter()
            .filter_map(|st| st.impacts.last().map(|i| i.time))
            .collect();
        let (lo, hi) = last
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
        let free = stats
            .iter()
            .all(|st| st.run.run.summary.object_held_from.is_none());
        let _ = write!(
            out,
            "The last impact comes at t = {} s{}; {}",
            and_list(&last.iter().map(|t| short(*t, 4)).collect::<Vec<_>>()),
            if stats.len() > 1 {
                format!(
                    " (within {} % of each other)",
                    short(100.0 * (hi - lo) / hi, 2)
                )
            } else {
                String::new()
            },
            if free {
                let gaps: Vec<String> = stats
                    .iter()
                    .map(|st| st.final_gap.map_or("–".into(), |g| short(1e3 * g, 3)))
                    .collect();
                format!(
                    "after it the ball leaves the face and is free at the end of the run (t = \
                     {} s), {} mm ahead of it",
                    short(study.duration, 3),
                    and_list(&gaps)
                )
            } else {
                let held: Vec<String> = stats
                    .iter()
                    .map(|st| ball_at_end(&st.run.run.summary))
                    .collect();
                format!("the ball ends the run {}", and_list(&held))
            }
        );
        out.push('.');
    }
    out.push_str("</p>\n");
    if let Some(v) = variant {
        let same_n = stats.iter().find(|st| st.elements == v.elements);
        let e = short(restitution, 3);
        let against = same_n.map_or(String::new(), |st| {
            format!(
                " (against {} with e = {e} on the same mesh)",
                st.impacts.len()
            )
        });
        let _ = write!(
            out,
            "<p>With e = {} the ball leaves the strike faster than the tip and returns {} \
             time{} on N = {}{against}{}{}",
            short(study.restitution, 3),
            v.impacts.len(),
            if v.impacts.len() == 1 { "" } else { "s" },
            v.elements,
            match v.impacts.first() {
                Some(i) => format!(", first at t = {} s", short(i.time, 4)),
                None => String::new(),
            },
            if v.held > 0 {
                format!(", {} of them held", v.held)
            } else {
                ", none of them held".into()
            },
        );
        let _ = write!(
            out,
            "; Σ Λ<sub>n</sub> = {} N s and the impacts dissipate {} J",
            short(v.total, 4),
            short(v.dissipated, 4)
        );
        if let Some(st) = same_n {
            let _ = write!(
                out,
                " (e = {e}: {} N s, {} J)",
                short(st.total, 4),
                short(st.dissipated, 4)
            );
        }
        let _ = writeln!(
            out,
            "; the ball ends the run {}.</p>",
            ball_at_end(&v.run.run.summary)
        );
    }
    out
}

/// The footer: how the page was made.
pub fn footer(r: &Results, version: &str) -> String {
    format!(
        "<footer class=\"meta\">Generated by <code>flexarm report{}</code> (flexarm {}). \
         Self-contained: inline CSS and SVG, no network resources.</footer>\n",
        if r.quick { " --quick" } else { "" },
        esc(version)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_only_for_monotone_columns() {
        let n = [5, 10, 20, 40];
        // x_N = 1 + N^-2: order 2 from every three successive values.
        let x: Vec<Option<f64>> = n.iter().map(|&n| Some(1.0 + (n as f64).powi(-2))).collect();
        let p = mesh_orders(&n, &x);
        assert!(p[0].is_none() && p[1].is_none());
        for q in &p[2..] {
            assert!((q.unwrap() - 2.0).abs() < 1e-9, "{q:?}");
        }
        // A sign change anywhere in the column: no order at all.
        let mut y = x.clone();
        y[3] = Some(1.0 + 1.2 * 20f64.powi(-2));
        assert!(mesh_orders(&n, &y).iter().all(Option::is_none));
        // A missing value (no settle time) or differences at round-off: none either.
        let mut z = x.clone();
        z[0] = None;
        assert!(mesh_orders(&n, &z).iter().all(Option::is_none));
        let flat = vec![Some(1.0); 4];
        assert!(mesh_orders(&n, &flat).iter().all(Option::is_none));
    }

    #[test]
    fn trains_end_at_each_held_impact() {
        let impact = |time: f64, regime: ImpactRegime| Impact {
            time,
            partner: "wall",
            normal_impulse: 1.0 / (1.0 + time),
            tangential_impulse: 0.0,
            energy_lost: 0.0,
            regime,
        };
        let all = [
            impact(0.0, ImpactRegime::Slip),
            impact(1.0, ImpactRegime::Held),
            impact(2.0, ImpactRegime::Stick),
            impact(3.0, ImpactRegime::Reversal),
            impact(4.0, ImpactRegime::Held),
            impact(5.0, ImpactRegime::Slip),
        ];
        let refs: Vec<&Impact> = all.iter().collect();
        let t = trains(&refs);
        assert_eq!(t.len(), 3);
        assert_eq!(
            t.iter().map(|t| (t.impacts, t.held)).collect::<Vec<_>>(),
            [(2, true), (3, true), (1, false)]
        );
        assert!((t[0].impulse - 1.5).abs() < 1e-15);
        assert_eq!(train_cell(&t), "2 + 3 + 1 (not held)");
        assert_eq!(train_cell(&trains(&refs[..2])), "2");
        assert_eq!(train_cell(&[]), "–");
        assert_eq!(percent_change(0.95, 1.0), "−5 %");
    }

    #[test]
    fn lists_read_as_prose() {
        assert_eq!(section_list(&[7]), "Section 7");
        assert_eq!(section_list(&[6, 8, 9]), "Sections 6, 8 and 9");
        assert_eq!(and_list(&["a".into(), "b".into()]), "a and b");
        assert_eq!(number("mesh-convergence"), 7);
        assert_eq!(number("sub-impacts"), 10);
        assert_eq!(number("recontact"), 11);
    }
}
