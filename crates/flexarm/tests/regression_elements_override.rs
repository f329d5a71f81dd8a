//! Bug (issue 11): `flexarm simulate --elements N` (and `impulse`, `modes`, `convergence`,
//! `sweep --elements`) replaced the scenario's element count after the scenario's
//! magnitude checks had run on the file's value, so a count the file could not hold —
//! one whose element inertia ρA h³ or frequency scale EI/(ρA h⁴) leaves double
//! precision — reached the solvers. The override now goes through
//! [`Scenario::set_elements`], the same checks as the file's value.

use flexarm::scenario::Scenario;

/// A tiny arm (ρA l³ = 1e-138 kg m²) that is valid on 10 elements; on 10⁵ its element
/// inertia ρA h³ is 1e-153 kg m², below the 1e-150 whose square is a normal double.
fn tiny(elements: u64) -> String {
    format!(
        "[arm]\nlength = 1e-36\nlinear_density = 1e-30\nyoungs_modulus = 1e-10\narea_moment = 1e-25\n\
         hub_inertia = 1.3233e-4\ntip_mass = 0.55\n[object]\nmass = 0.5\nvelocity = [0.0, -0.76]\n\
         [event]\ntype = \"capture\"\n[discretization]\nelements = {elements}\n"
    )
}

#[test]
fn an_element_override_is_checked_like_the_files_value() {
    let in_file = Scenario::from_toml_str(&tiny(100_000), "tiny").unwrap_err();
    // The error names the keys involved (the most extreme first: arm.length).
    assert!(
        in_file
            .to_string()
            .contains("discretization.elements = 1e5"),
        "{in_file}"
    );

    let mut s = Scenario::from_toml_str(&tiny(10), "tiny").expect("valid on 10 elements");
    let e = s.set_elements(100_000).unwrap_err();
    assert_eq!(e, in_file, "the override is refused as the file's value is");
    assert_eq!(
        s.elements, 10,
        "a refused override leaves the scenario unchanged"
    );
    s.set_elements(20).unwrap();
    assert_eq!(s.elements, 20);
    let zero = s.set_elements(0).unwrap_err();
    assert_eq!(zero.key, "discretization.elements");
}
