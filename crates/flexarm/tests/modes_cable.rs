//! The geometrically exact link's modes about its spinning, stretched state
//! (`flexarm::modes::cable`) against independent references: a time-domain run of the full
//! nonlinear cable in the rotating frame (small amplitude), and the exact rotating beam.

use flexarm::dynamics::cable::{CableEquations, CableOptions, default_axial_rigidity};
use flexarm::dynamics::equations::Hub;
use flexarm::integrate::{Method, OdeSystem, Options, Stepper};
use flexarm::model::Arm;
use flexarm::modes::cable::{CableHub, ModeKind, cable_modes};
use flexarm::modes::{ModalBeam, rotating_frequencies};
use std::f64::consts::TAU;

/// The cable in the frame turning at Ω: ζ̈ = p̈(ζ, ζ̇ + ΩĴζ + Ωe_q1) − 2ΩĴζ̇ − Ω²Ĵ²ζ, the
/// nonlinear equations of motion (no linearization), hub free or driven (then ζ_q1 ≡ 0).
struct Corotating {
    eq: CableEquations,
    spin: f64,
    hub: CableHub,
}

impl OdeSystem for Corotating {
    fn dim(&self) -> usize {
        2 * self.eq.dofs()
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        let n = self.eq.dofs();
        let (z, zd) = y.split_at(n);
        let w = self.spin;
        let mut v = zd.to_vec();
        v[1] += w;
        for i in (2..n).step_by(2) {
            v[i] -= w * z[i + 1];
            v[i + 1] += w * z[i];
        }
        let hub = match self.hub {
            CableHub::Free => Hub::Torque(0.0),
            CableHub::Driven => Hub::Acceleration(0.0),
        };
        let (dz, dzd) = dydt.split_at_mut(n);
        dz.copy_from_slice(zd);
        self.eq.accelerations(z, &v, hub, dzd);
        for i in (2..n).step_by(2) {
            dzd[i] += 2.0 * w * zd[i + 1] + w * w * z[i];
            dzd[i + 1] += -2.0 * w * zd[i] + w * w * z[i + 1];
        }
    }
}

/// The angular frequency (rad/s) of the oscillation of coordinate `k` about `centre` in a
/// run of `periods` periods of `omega` from the state `y0`: from its zero crossings, located
/// by bisection on the DOP853 dense output.
fn measured_frequency(
    sys: &mut Corotating,
    y0: &[f64],
    k: usize,
    centre: f64,
    omega: f64,
    periods: f64,
) -> f64 {
    let options = Options {
        method: Method::Dop853,
        rtol: 1e-11,
        atol: 1e-14,
        max_steps: 10_000_000,
        ..Options::default()
    };
    let t_end = periods * TAU / omega;
    let mut s = Stepper::new(options, sys, 0.0, y0, t_end).unwrap();
    let mut out = vec![0.0; y0.len()];
    let mut crossings = Vec::new();
    while !s.is_finished() {
        s.step(sys).unwrap();
        let (a, b) = s.dense_interval().unwrap();
        let mut g = |t: f64| {
            s.dense(t, &mut out);
            // in the hub's frame (the free hub turns by ζ_q1 relative to the spin)
            let (sn, cs) = out[1].sin_cos();
            let (x, y) = if k % 2 == 0 {
                (out[k], out[k + 1])
            } else {
                (out[k - 1], out[k])
            };
            let local = if k % 2 == 0 {
                cs * x + sn * y
            } else {
                -sn * x + cs * y
            };
            local - centre
        };
        let (mut lo, mut hi) = (a, b);
        let (glo, ghi) = (g(lo), g(hi));
        if glo == 0.0 || glo.signum() == ghi.signum() {
            continue;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if g(mid).signum() == glo.signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        crossings.push(0.5 * (lo + hi));
    }
    assert!(crossings.len() >= 10, "{} crossings", crossings.len());
    let (first, last) = (crossings[0], crossings[crossings.len() - 1]);
    std::f64::consts::PI * (crossings.len() - 1) as f64 / (last - first)
}

/// A soft link (EA = 1e4 N, so the axial modes are slow and Coriolis couples them to the
/// bending ones by a few per cent) spinning at 20 rad/s: the frequencies of the modal
/// analysis, hub driven and hub free, are those of the full nonlinear cable started on the
/// mode shape at 1e-6 of its amplitude — the free hub's Routh reduction included.
#[test]
fn frequencies_match_a_time_domain_run_of_the_nonlinear_cable() {
    let arm = Arm::paper();
    let spin = 20.0;
    for hub in [CableHub::Driven, CableHub::Free] {
        let options = CableOptions {
            axial_rigidity: Some(1e4),
            damping: None,
        };
        let mut eq = CableEquations::new(&arm, 1.05, 3, options).unwrap();
        let modes = cable_modes(&mut eq, spin, hub, 1).unwrap();
        let p = modes.equilibrium.state.clone();
        let n = p.len();
        for mode in &modes.modes {
            let omega = TAU * mode.frequency_hz;
            let eps = 1e-6;
            let mut y0 = p.clone();
            y0.extend(vec![0.0; n]);
            for j in 0..n {
                y0[j] += eps * mode.shape[j].re;
                y0[n + j] -= eps * omega * mode.shape[j].im;
            }
            // the tip's transverse (y) coordinate for bending, its x coordinate for axial
            let k = match mode.kind {
                ModeKind::Bending => n - 3,
                ModeKind::Axial => n - 4,
            };
            let mut sys = Corotating {
                eq: eq.clone(),
                spin,
                hub,
            };
            let got = measured_frequency(&mut sys, &y0, k, p[k], omega, 10.0);
            let rel = (got - omega).abs() / omega;
            eprintln!(
                "{hub:?} {:?}: modal {omega} rad/s, run {got}, rel {rel:e}, transverse {}",
                mode.kind, mode.transverse_fraction
            );
            assert!(
                rel < 1e-7,
                "{hub:?} {:?}: modal {omega}, run {got} ({rel:e})",
                mode.kind
            );
        }
    }
}

/// With EA ×1000 the spinning cable converges to the exact inextensible rotating beam
/// (Taylor-series shooting, `modes::rotating`) like the `stiffened` FE model, whose errors
/// are 4.7e-6, 2.8e-6, 2.0e-5 at N = 16 and 3.0e-7, 1.8e-7, 1.3e-6 at N = 32 (h⁴); the
/// axial compliance left at EA ×1000 is ~1e-7 (at EA ×100 it is 1e-6: ∝ 1/EA, as the unit
/// test `stiff_spinning_cable_tends_to_the_inextensible_model` shows).
#[test]
fn stiff_spinning_cable_gives_the_exact_rotating_beam() {
    let arm = Arm::paper();
    let tip = 1.05;
    let spin = 30.0;
    let beam = ModalBeam::of_arm(&arm, tip);
    let exact = rotating_frequencies(&beam, spin, 3).unwrap();
    let errors = |n: usize| -> Vec<f64> {
        let options = CableOptions {
            axial_rigidity: Some(1e3 * default_axial_rigidity(&arm)),
            damping: None,
        };
        let mut eq = CableEquations::new(&arm, tip, n, options).unwrap();
        let c = cable_modes(&mut eq, spin, CableHub::Driven, 3).unwrap();
        let got = c.frequencies_hz(ModeKind::Bending);
        got.iter().zip(&exact).map(|(a, b)| (a - b) / b).collect()
    };
    let (e16, e32) = (errors(16), errors(32));
    eprintln!("{e16:?} {e32:?}");
    for i in 0..3 {
        assert!(
            e32[i].abs() < 1.5e-6 && e32[i].abs() < e16[i].abs() / 10.0,
            "{e16:?} {e32:?}"
        );
    }
}
