//! Speed of RADAU5 on a stiff problem, against DOP853.
//!
//! Van der Pol, ε = 1e-6, y0 = (2, −0.66), t ∈ [0, 2] (Hairer's `dr1_radau5.f`: two
//! relaxation jumps), rtol = atol = tol, tol = 1e-4 and 1e-7:
//! * `radau5_vdp/tol` — RADAU5 with the analytic Jacobian ([`DenseJacobian`]), first step
//!   1e-6: 238 accepted steps at 1e-4 (Hairer's counts, `tests/hairer_stiff.rs`);
//! * `dop853_vdp/tol` — DOP853 on the same problem and span (`max_steps` raised to 1e7):
//!   its step size is bounded by stability (|∂f2/∂y2| ≈ 3e6 on the slow branches), about
//!   6·10⁵ steps and 7·10⁶ evaluations of f whatever the tolerance.
//!
//! Run: `cargo bench -p flexarm --bench radau5`.

use divan::Bencher;
use flexarm::integrate::samples::VanDerPol;
use flexarm::integrate::{DenseJacobian, Options, Radau5Options, solve, solve_radau5};
use nalgebra::DMatrix;

fn main() {
    divan::main();
}

fn vdp() -> VanDerPol {
    VanDerPol { epsilon: 1e-6 }
}

#[divan::bench(args = [1e-4, 1e-7])]
fn radau5_vdp(b: Bencher, tol: f64) {
    b.bench(|| {
        let mut sys = DenseJacobian::analytic(
            vdp(),
            |s: &mut VanDerPol, _t: f64, y: &[f64], j: &mut DMatrix<f64>| s.jacobian(y, j),
        );
        let opts = Radau5Options {
            initial_step: Some(1e-6),
            ..Radau5Options::new(divan::black_box(tol), tol)
        };
        solve_radau5(opts, &mut sys, 0.0, &VanDerPol::Y0, 2.0)
            .unwrap()
            .0[0]
    });
}

#[divan::bench(args = [1e-4, 1e-7], sample_count = 3, sample_size = 1)]
fn dop853_vdp(b: Bencher, tol: f64) {
    b.bench(|| {
        let opts = Options {
            max_steps: 10_000_000,
            ..Options::dop853(divan::black_box(tol), tol)
        };
        solve(opts, &mut vdp(), 0.0, &VanDerPol::Y0, 2.0).unwrap().0[0]
    });
}
