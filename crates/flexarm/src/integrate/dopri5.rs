//! DOPRI5: the Dormand–Prince 5(4) pair with Shampine's dense output of order 4.
//!
//! Coefficients: Hairer's `dopri5.f` (version of 11 December 2002), subroutine `CDOPRI`
//! ("RUNGE-KUTTA COEFFICIENTS OF DORMAND AND PRINCE (1980)", "DENSE OUTPUT OF SHAMPINE
//! (1986)"); printed in Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations
//! I*, 2nd ed. 1993, Sect. II.5, Table 5.2, and dense output Sect. II.6, Eq. (6.12).
//! They are exact rationals; as in the Fortran each is the correctly rounded quotient
//! (the unit tests check the rationals exactly against the order conditions up to order 5
//! and the dense output's up to order 4).
//!
//! Stages (stage s stored in `k[s-1]`): k1 = f(t, y) (from the previous step, FSAL),
//! k_s = f(t + c_s h, y + h Σ_j a_sj k_j), s = 2..7, with row 7 = b, c7 = 1, so
//! y_new = y + h Σ b_j k_j is the stage-7 input and k7 = f(t + h, y_new) is the next k1.

// The kernels index several arrays with one i, as the Fortran loops do.
#![allow(clippy::needless_range_loop)]

use super::OdeSystem;
use super::stepper::Work;

coefficients! {
    // Nodes c_i (dopri5.f, CDOPRI).
    C2 = 0.2;
    C3 = 0.3;
    C4 = 0.8;
    C5 = 8.0 / 9.0;
    // Runge–Kutta matrix a_ij (dopri5.f, CDOPRI; HNW 1993 Table II.5.2).
    A21 = 0.2;
    A31 = 3.0 / 40.0;
    A32 = 9.0 / 40.0;
    A41 = 44.0 / 45.0;
    A42 = -56.0 / 15.0;
    A43 = 32.0 / 9.0;
    A51 = 19372.0 / 6561.0;
    A52 = -25360.0 / 2187.0;
    A53 = 64448.0 / 6561.0;
    A54 = -212.0 / 729.0;
    A61 = 9017.0 / 3168.0;
    A62 = -355.0 / 33.0;
    A63 = 46732.0 / 5247.0;
    A64 = 49.0 / 176.0;
    A65 = -5103.0 / 18656.0;
    // Row 7 = weights b_i of the 5th-order solution (b2 = b7 = 0).
    A71 = 35.0 / 384.0;
    A73 = 500.0 / 1113.0;
    A74 = 125.0 / 192.0;
    A75 = -2187.0 / 6784.0;
    A76 = 11.0 / 84.0;
    // Error coefficients e_i = b_i − b̂_i (b̂: the embedded 4th-order weights).
    E1 = 71.0 / 57600.0;
    E3 = -71.0 / 16695.0;
    E4 = 71.0 / 1920.0;
    E5 = -17253.0 / 339200.0;
    E6 = 22.0 / 525.0;
    E7 = -1.0 / 40.0;
    // Dense output of Shampine (1986) (dopri5.f, CDOPRI, D1..D7).
    D1 = -12715105075.0 / 11282082432.0;
    D3 = 87487479700.0 / 32700410799.0;
    D4 = -10690763975.0 / 1880347072.0;
    D5 = 701980252875.0 / 199316789632.0;
    D6 = -1453857185.0 / 822651844.0;
    D7 = 69997945.0 / 29380423.0;
}

/// f evaluations of one step attempt (stages 2..7; k1 comes from the previous step).
pub(crate) const EVALS_PER_STEP: u64 = 6;
/// Slot of the last stage (FSAL); after acceptance it is swapped with slot 0.
pub(crate) const FSAL: usize = 6;
/// Stage vectors kept.
pub(crate) const STAGES: usize = 7;
/// Dense-output coefficient vectors.
pub(crate) const DENSE: usize = 5;

/// One step attempt from (t, y = `w.y`) with size h; k1 = `w.k[0]`.
///
/// Writes y_new to `w.y_new` and k7 = f(t + h, y_new) to `w.k[6]`; returns Hairer's error
/// norm  err = sqrt( (1/n) Σ_i ( h Σ_j e_j k_ji / sk_i )² ),
/// sk_i = atol_i + rtol_i · max(|y_i|, |y_new,i|). Arithmetic in the order of `dopri5.f`.
pub(crate) fn attempt<S: OdeSystem>(sys: &mut S, w: &mut Work, t: f64, h: f64) -> f64 {
    let Work {
        y,
        y_new,
        y_stage,
        k,
        rtol,
        atol,
        ..
    } = w;
    let n = y.len();
    let (k1, rest) = k.split_at_mut(1);
    let (k2, rest) = rest.split_at_mut(1);
    let (k3, rest) = rest.split_at_mut(1);
    let (k4, rest) = rest.split_at_mut(1);
    let (k5, rest) = rest.split_at_mut(1);
    let (k6, k7) = rest.split_at_mut(1);
    let (k1, k2, k3, k4, k5, k6, k7) = (
        &k1[0][..n],
        &mut k2[0][..n],
        &mut k3[0][..n],
        &mut k4[0][..n],
        &mut k5[0][..n],
        &mut k6[0][..n],
        &mut k7[0][..n],
    );
    let y = &y[..n];
    let ys = &mut y_stage[..n];
    let yn = &mut y_new[..n];

    for i in 0..n {
        ys[i] = y[i] + h * A21 * k1[i];
    }
    sys.rhs(t + C2 * h, ys, k2);
    for i in 0..n {
        ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
    }
    sys.rhs(t + C3 * h, ys, k3);
    for i in 0..n {
        ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
    }
    sys.rhs(t + C4 * h, ys, k4);
    for i in 0..n {
        ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
    }
    sys.rhs(t + C5 * h, ys, k5);
    for i in 0..n {
        ys[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
    }
    let tph = t + h;
    sys.rhs(tph, ys, k6);
    for i in 0..n {
        yn[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
    }
    sys.rhs(tph, yn, k7);

    let mut err = 0.0;
    for i in 0..n {
        let e = (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]) * h;
        let sk = atol[i] + rtol[i] * y[i].abs().max(yn[i].abs());
        let q = e / sk;
        err += q * q;
    }
    (err / n as f64).sqrt()
}

/// Dense-output coefficients of the accepted step [t_old, t_old + h] (dopri5.f, loops 40
/// and 43), after the step was committed: `w.y_old` = y(t_old), `w.y` = y_new,
/// `w.k[FSAL]` = old k1, `w.k[0]` = k7.
///
/// cont0 = y_old, cont1 = y_new − y_old, cont2 = h k1 − cont1,
/// cont3 = cont1 − h k7 − cont2, cont4 = h Σ_j d_j k_j.
pub(crate) fn dense_coefficients(w: &mut Work, h: f64) {
    let Work {
        y, y_old, k, cont, ..
    } = w;
    let n = y.len();
    let (k1, k3, k4, k5, k6, k7) = (&k[FSAL], &k[2], &k[3], &k[4], &k[5], &k[0]);
    let (c0, rest) = cont.split_at_mut(n);
    let (c1, rest) = rest.split_at_mut(n);
    let (c2, rest) = rest.split_at_mut(n);
    let (c3, c4) = rest.split_at_mut(n);
    for i in 0..n {
        let ydiff = y[i] - y_old[i];
        let bspl = h * k1[i] - ydiff;
        c0[i] = y_old[i];
        c1[i] = ydiff;
        c2[i] = bspl;
        c3[i] = -h * k7[i] + ydiff - bspl;
        c4[i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
    }
}

/// Hairer's `CONTD5`: y(t_old + θh) ≈ c0 + θ(c1 + (1−θ)(c2 + θ(c3 + (1−θ)c4))).
pub(crate) fn dense_eval(cont: &[f64], theta: f64, out: &mut [f64]) {
    let n = out.len();
    let theta1 = 1.0 - theta;
    let (c0, c1, c2, c3, c4) = (
        &cont[..n],
        &cont[n..2 * n],
        &cont[2 * n..3 * n],
        &cont[3 * n..4 * n],
        &cont[4 * n..5 * n],
    );
    for i in 0..n {
        out[i] = c0[i] + theta * (c1[i] + theta1 * (c2[i] + theta * (c3[i] + theta1 * c4[i])));
    }
}
