//! Pins RADAU5's statistics and results to Hairer's own Fortran code.
//!
//! Reference: `radau5.f` (version of 9 July 1996, latest correction 18 January 2002) with
//! the IJOB = 1 routines of `dc_decsol.f` (DECOMR, DECOMC, SLVRAD, ESTRAD) and of `decsol.f`
//! (DEC, SOL, DECC, SOLC), compiled with GNU Fortran 12.2.0 (Debian 12.2.0-14), `-O2`,
//! x86-64, and driven as Hairer's `dr1_radau5.f`: analytic Jacobian (IJAC = 1, MLJAC = N),
//! IMAS = 0, IOUT = 0, ITOL = 0, WORK/IWORK(1..20) = 0 (all defaults), first step
//! H = 1e-6, x0 = 0. The right-hand sides and Jacobians are Hairer's `FVPOL`/`JVPOL` and the
//! Robertson functions of his test set (`flexarm::integrate::samples::{VanDerPol, Robertson}`
//! are written with the same operations).
//!
//! | problem | rtol | atol | NFCN | NJAC | NSTEP | NACCPT | NREJCT | NDEC | NSOL |
//! |---|---|---|---|---|---|---|---|---|---|
//! | Van der Pol ε = 1e-6, [0, 2] | 1e-4 | 1e-4 | 2218 | 161 | 275 | 238 | 8 | 248 | 660 |
//! | Van der Pol ε = 1e-6, [0, 2] | 1e-7 | 1e-7 | 5647 | 431 | 702 | 693 | 8 | 582 | 1651 |
//! | Van der Pol ε = 1e-6, [0, 2] | 1e-10 | 1e-10 | 17084 | 615 | 2215 | 2211 | 2 | 1705 | 4957 |
//! | Robertson, [0, 1e11] | 1e-4 | 1e-10 | 994 | 128 | 138 | 136 | 2 | 138 | 286 |
//! | Robertson, [0, 1e11] | 1e-8 | 1e-14 | 4033 | 395 | 537 | 535 | 2 | 415 | 1166 |
//!
//! With Hairer's finite-difference Jacobian instead (IJAC = 0; ours:
//! [`DenseJacobian::finite_differences`], the same formula), radau5.f gives for Van der Pol
//! the same counts as above (other digits of y), and for Robertson 1e-4/1e-10
//! [2921, 189, 309, 197, 2, 309, 908]: pinned in `finite_differences_match_radau5_f`.
//!
//! Our counters equal these exactly (no counting convention differs for IOUT = 0 and an
//! analytic Jacobian). The final values agree in all 17 printed digits (bit for bit, though
//! our small systems are factored by nalgebra's LU in [`DenseJacobian`], not by Moler's
//! DEC/DECC: for n ≤ 3 the operations coincide); the tests allow 1e-14 relative, room for a
//! last-bit difference of libm's `pow`, not for a changed step.
//!
//! The Van der Pol case with y0 = (2, −0.6) reproduces russell_ode's pinned radau5.f result
//! y(2) = (1.706163410178079, −0.8927971289301175) (a check of the Fortran transcription).

// The reference values keep the 18 digits the Fortran driver printed.
#![allow(clippy::excessive_precision)]

use flexarm::integrate::samples::{Robertson, VanDerPol};
use flexarm::integrate::{DenseJacobian, OdeSystem, Radau5Options, Stats, solve_radau5};
use nalgebra::DMatrix;

/// One Fortran reference run.
struct Reference {
    name: &'static str,
    rtol: f64,
    atol: f64,
    /// NFCN, NJAC, NSTEP, NACCPT, NREJCT, NDEC, NSOL (IWORK(14..20)).
    counts: [u64; 7],
    /// y(x_end) as printed by the driver (ES26.17).
    y: &'static [f64],
    /// H on return (HOPT).
    h: f64,
}

const VDP: [Reference; 3] = [
    Reference {
        name: "vdp 1e-4",
        rtol: 1e-4,
        atol: 1e-4,
        counts: [2218, 161, 275, 238, 8, 248, 660],
        y: &[1.70616110055875470E+00, -8.92807477681565320E-01],
        h: 2.21642297672046906E-01,
    },
    Reference {
        name: "vdp 1e-7",
        rtol: 1e-7,
        atol: 1e-7,
        counts: [5647, 431, 702, 693, 8, 582, 1651],
        y: &[1.70616742146845524E+00, -8.92810031799688097E-01],
        h: 7.27484284081909016E-02,
    },
    Reference {
        name: "vdp 1e-10",
        rtol: 1e-10,
        atol: 1e-10,
        counts: [17084, 615, 2215, 2211, 2, 1705, 4957],
        y: &[1.70616743748913002E+00, -8.92810016595566358E-01],
        h: 2.08076142101313241E-02,
    },
];

const ROBERTSON: [Reference; 2] = [
    Reference {
        name: "rober 1e-4/1e-10",
        rtol: 1e-4,
        atol: 1e-10,
        counts: [994, 128, 138, 136, 2, 138, 286],
        y: &[
            2.08254499873919021E-08,
            8.33018016647951539E-14,
            9.99999979174466702E-01,
        ],
        h: 2.67871344279620972E+10,
    },
    Reference {
        name: "rober 1e-8/1e-14",
        rtol: 1e-8,
        atol: 1e-14,
        counts: [4033, 395, 537, 535, 2, 415, 1166],
        y: &[
            2.08334010353527009E-08,
            8.33336058567075478E-14,
            9.99999979166514286E-01,
        ],
        h: 8.63621126818893242E+09,
    },
];

fn counts(s: &Stats) -> [u64; 7] {
    [
        s.evaluations,
        s.jacobians,
        s.steps,
        s.accepted,
        s.rejected,
        s.factorizations,
        s.linear_solves,
    ]
}

fn options(r: &Reference) -> Radau5Options {
    Radau5Options {
        initial_step: Some(1e-6),
        ..Radau5Options::new(r.rtol, r.atol)
    }
}

fn check(r: &Reference, y: &[f64], stats: &Stats) {
    assert_eq!(
        counts(stats),
        r.counts,
        "{}: [NFCN, NJAC, NSTEP, NACCPT, NREJCT, NDEC, NSOL] differ from radau5.f",
        r.name
    );
    for (i, (ours, fortran)) in y.iter().zip(r.y).enumerate() {
        let rel = (ours - fortran).abs() / fortran.abs();
        assert!(
            rel <= 1e-14,
            "{}: y[{i}] = {ours:e}, radau5.f {fortran:e} (relative {rel:e})",
            r.name
        );
    }
}

/// Hairer's `JVPOL`, as a function pointer.
type Jacobian<S> = fn(&mut S, f64, &[f64], &mut DMatrix<f64>);

fn vdp_system() -> DenseJacobian<VanDerPol, Jacobian<VanDerPol>> {
    DenseJacobian::analytic(VanDerPol { epsilon: 1e-6 }, |s, _t, y, jac| {
        s.jacobian(y, jac)
    })
}

#[test]
fn van_der_pol_matches_radau5_f() {
    for r in &VDP {
        let mut sys = vdp_system();
        let (y, stats) = solve_radau5(options(r), &mut sys, 0.0, &VanDerPol::Y0, 2.0)
            .expect("Van der Pol integrates");
        check(r, &y, &stats);
    }
}

#[test]
fn robertson_matches_radau5_f() {
    for r in &ROBERTSON {
        let mut sys = DenseJacobian::analytic(Robertson, |_: &mut Robertson, _t, y, jac| {
            Robertson::jacobian(y, jac)
        });
        let (y, stats) = solve_radau5(options(r), &mut sys, 0.0, &Robertson::Y0, 1e11)
            .expect("Robertson integrates");
        check(r, &y, &stats);
        let mass: f64 = y.iter().sum();
        assert!(
            (mass - 1.0).abs() <= 1e-12,
            "{}: y1 + y2 + y3 = {mass}",
            r.name
        );
    }
}

/// The same runs with Hairer's finite-difference Jacobian (IJAC = 0).
const FINITE_DIFFERENCES: [Reference; 3] = [
    Reference {
        name: "vdp 1e-4 fd",
        rtol: 1e-4,
        atol: 1e-4,
        counts: [2218, 161, 275, 238, 8, 248, 660],
        y: &[1.70616109983274211E+00, -8.92807439700534555E-01],
        h: 2.21591892465739487E-01,
    },
    Reference {
        name: "vdp 1e-7 fd",
        rtol: 1e-7,
        atol: 1e-7,
        counts: [5647, 431, 702, 693, 8, 582, 1651],
        y: &[1.70616742146834555E+00, -8.92810031800388315E-01],
        h: 7.27481071089086523E-02,
    },
    Reference {
        name: "rober 1e-4/1e-10 fd",
        rtol: 1e-4,
        atol: 1e-10,
        counts: [2921, 189, 309, 197, 2, 309, 908],
        y: &[
            2.06112143554205672E-08,
            8.24448590995200816E-14,
            9.99999979388703553E-01,
        ],
        h: 1.37564410385101628E+09,
    },
];

#[test]
fn finite_differences_match_radau5_f() {
    for r in &FINITE_DIFFERENCES[..2] {
        let mut sys = DenseJacobian::finite_differences(VanDerPol { epsilon: 1e-6 });
        let (y, stats) = solve_radau5(options(r), &mut sys, 0.0, &VanDerPol::Y0, 2.0).unwrap();
        check(r, &y, &stats);
        // radau5.f does not count the n evaluations per finite-difference Jacobian.
        assert_eq!(sys.fd_evaluations(), 2 * stats.jacobians);
    }
    let r = &FINITE_DIFFERENCES[2];
    let mut sys = DenseJacobian::finite_differences(Robertson);
    let (y, stats) = solve_radau5(options(r), &mut sys, 0.0, &Robertson::Y0, 1e11).unwrap();
    check(r, &y, &stats);
}

#[test]
fn returned_step_is_hairers_hopt() {
    // radau5.f returns H = HOPT = min(h, h_new) of the last but one step.
    for r in &VDP {
        let mut sys = vdp_system();
        let mut s =
            flexarm::integrate::Radau5Stepper::new(options(r), &mut sys, 0.0, &VanDerPol::Y0, 2.0)
                .unwrap();
        while !s.is_finished() {
            s.step(&mut sys).unwrap();
        }
        assert_eq!(s.time().to_bits(), 2f64.to_bits());
        let rel = (s.step_size() - r.h).abs() / r.h;
        assert!(
            rel <= 1e-10,
            "{}: h = {:e} vs {:e}",
            r.name,
            s.step_size(),
            r.h
        );
    }
}

#[test]
fn the_fortran_transcription_reproduces_russell() {
    // y0 = (2, -0.6), the variant of russell_ode's sample: radau5.f (as above) gives
    // [2247, 162, 280, 242, 8, 252, 668] and y(2) = (1.70616341017805095,
    // -8.92797128932203199e-1); russell_ode pins y1(2) = 1.706163410178079 (their own result, 3e-14 off).
    let r = Reference {
        name: "vdp (2, -0.6) 1e-4",
        rtol: 1e-4,
        atol: 1e-4,
        counts: [2247, 162, 280, 242, 8, 252, 668],
        y: &[1.70616341017805095E+00, -8.92797128932203199E-01],
        h: 0.0,
    };
    let mut sys = vdp_system();
    let (y, stats) = solve_radau5(options(&r), &mut sys, 0.0, &[2.0, -0.6], 2.0).unwrap();
    check(&r, &y, &stats);
    assert!((y[0] - 1.706163410178079).abs() <= 1e-13);
    assert_eq!(sys.dim(), 2);
}
