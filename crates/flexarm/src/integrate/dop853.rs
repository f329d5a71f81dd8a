//! DOP853: the Dormand–Prince 8(5,3) pair with a dense output of order 7.
//!
//! Coefficients: Hairer's `dop853.f` (version of 25 April 1996, small corrections 4 March
//! 2002), subroutine `DP86CO`, PARAMETER statements, copied digit for digit (30 significant
//! digits, rounded to the nearest f64 by the compiler as by gfortran). The method is
//! described in Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd
//! ed. 1993, Sect. II.5 ("An 8th order embedded method", Dormand & Prince 1980 / Prince &
//! Dormand 1981), with the error estimator and the dense output of Sect. II.10 (Eq. (10.x),
//! "DOP853"). The unit tests check these decimals as exact rationals against the order
//! conditions (200 rooted trees up to order 8, residuals ≈ 1e-28), the embedded 5th-order
//! estimator, and the dense output's conditions up to order 7.
//!
//! Stages (stage s stored in `k[s-1]`): k1 = f(t, y) (FSAL), k_s = f(t + c_s h,
//! y + h Σ_j a_sj k_j) for s = 2..12 with c12 = 1; y_new = y + h Σ_j b_j k_j (b uses stages
//! 1, 6..12); k13 = f(t + h, y_new) is the next k1. The dense output needs three more
//! stages 14..16 (rows a14, a15, a16, which also use k13).

// The 30 digits of the Fortran PARAMETER statements are kept on purpose: the unit tests
// read them as exact rationals.
#![allow(clippy::excessive_precision)]
// The kernels index several arrays with one i, as the Fortran loops do.
#![allow(clippy::needless_range_loop)]

use super::OdeSystem;
use super::stepper::Work;

coefficients! {
    // Nodes c_i (dop853.f, DP86CO).
    C2 = 0.526001519587677318785587544488e-01;
    C3 = 0.789002279381515978178381316732e-01;
    C4 = 0.118350341907227396726757197510e+00;
    C5 = 0.281649658092772603273242802490e+00;
    C6 = 0.333333333333333333333333333333e+00;
    C7 = 0.25e+00;
    C8 = 0.307692307692307692307692307692e+00;
    C9 = 0.651282051282051282051282051282e+00;
    C10 = 0.6e+00;
    C11 = 0.857142857142857142857142857142e+00;
    C14 = 0.1e+00;
    C15 = 0.2e+00;
    C16 = 0.777777777777777777777777777778e+00;
    // Weights b_i of the 8th-order solution (dop853.f; b2..b5 = 0).
    B1 = 5.42937341165687622380535766363e-2;
    B6 = 4.45031289275240888144113950566e0;
    B7 = 1.89151789931450038304281599044e0;
    B8 = -5.8012039600105847814672114227e0;
    B9 = 3.1116436695781989440891606237e-1;
    B10 = -1.52160949662516078556178806805e-1;
    B11 = 2.01365400804030348374776537501e-1;
    B12 = 4.47106157277725905176885569043e-2;
    // 3rd-order weights on stages 1, 9, 12 (dop853.f, BHH1..BHH3): err2 = Σb k − Σbhh k.
    BHH1 = 0.244094488188976377952755905512e+00;
    BHH2 = 0.733846688281611857341361741547e+00;
    BHH3 = 0.220588235294117647058823529412e-01;
    // 5th-order error coefficients er_i = b_i − b̂_i (dop853.f, ER1..ER12).
    ER1 = 0.1312004499419488073250102996e-01;
    ER6 = -0.1225156446376204440720569753e+01;
    ER7 = -0.4957589496572501915214079952e+00;
    ER8 = 0.1664377182454986536961530415e+01;
    ER9 = -0.3503288487499736816886487290e+00;
    ER10 = 0.3341791187130174790297318841e+00;
    ER11 = 0.8192320648511571246570742613e-01;
    ER12 = -0.2235530786388629525884427845e-01;
    // Runge–Kutta matrix a_ij (dop853.f, DP86CO).
    A21 = 5.26001519587677318785587544488e-2;
    A31 = 1.97250569845378994544595329183e-2;
    A32 = 5.91751709536136983633785987549e-2;
    A41 = 2.95875854768068491816892993775e-2;
    A43 = 8.87627564304205475450678981324e-2;
    A51 = 2.41365134159266685502369798665e-1;
    A53 = -8.84549479328286085344864962717e-1;
    A54 = 9.24834003261792003115737966543e-1;
    A61 = 3.7037037037037037037037037037e-2;
    A64 = 1.70828608729473871279604482173e-1;
    A65 = 1.25467687566822425016691814123e-1;
    A71 = 3.7109375e-2;
    A74 = 1.70252211019544039314978060272e-1;
    A75 = 6.02165389804559606850219397283e-2;
    A76 = -1.7578125e-2;
    A81 = 3.70920001185047927108779319836e-2;
    A84 = 1.70383925712239993810214054705e-1;
    A85 = 1.07262030446373284651809199168e-1;
    A86 = -1.53194377486244017527936158236e-2;
    A87 = 8.27378916381402288758473766002e-3;
    A91 = 6.24110958716075717114429577812e-1;
    A94 = -3.36089262944694129406857109825e0;
    A95 = -8.68219346841726006818189891453e-1;
    A96 = 2.75920996994467083049415600797e1;
    A97 = 2.01540675504778934086186788979e1;
    A98 = -4.34898841810699588477366255144e1;
    A101 = 4.77662536438264365890433908527e-1;
    A104 = -2.48811461997166764192642586468e0;
    A105 = -5.90290826836842996371446475743e-1;
    A106 = 2.12300514481811942347288949897e1;
    A107 = 1.52792336328824235832596922938e1;
    A108 = -3.32882109689848629194453265587e1;
    A109 = -2.03312017085086261358222928593e-2;
    A111 = -9.3714243008598732571704021658e-1;
    A114 = 5.18637242884406370830023853209e0;
    A115 = 1.09143734899672957818500254654e0;
    A116 = -8.14978701074692612513997267357e0;
    A117 = -1.85200656599969598641566180701e1;
    A118 = 2.27394870993505042818970056734e1;
    A119 = 2.49360555267965238987089396762e0;
    A1110 = -3.0467644718982195003823669022e0;
    A121 = 2.27331014751653820792359768449e0;
    A124 = -1.05344954667372501984066689879e1;
    A125 = -2.00087205822486249909675718444e0;
    A126 = -1.79589318631187989172765950534e1;
    A127 = 2.79488845294199600508499808837e1;
    A128 = -2.85899827713502369474065508674e0;
    A129 = -8.87285693353062954433549289258e0;
    A1210 = 1.23605671757943030647266201528e1;
    A1211 = 6.43392746015763530355970484046e-1;
    // Extra stages 14..16 of the dense output (dop853.f, A141..A1615; stage 13 = FSAL).
    A141 = 5.61675022830479523392909219681e-2;
    A147 = 2.53500210216624811088794765333e-1;
    A148 = -2.46239037470802489917441475441e-1;
    A149 = -1.24191423263816360469010140626e-1;
    A1410 = 1.5329179827876569731206322685e-1;
    A1411 = 8.20105229563468988491666602057e-3;
    A1412 = 7.56789766054569976138603589584e-3;
    A1413 = -8.298e-3;
    A151 = 3.18346481635021405060768473261e-2;
    A156 = 2.83009096723667755288322961402e-2;
    A157 = 5.35419883074385676223797384372e-2;
    A158 = -5.49237485713909884646569340306e-2;
    A1511 = -1.08347328697249322858509316994e-4;
    A1512 = 3.82571090835658412954920192323e-4;
    A1513 = -3.40465008687404560802977114492e-4;
    A1514 = 1.41312443674632500278074618366e-1;
    A161 = -4.28896301583791923408573538692e-1;
    A166 = -4.69762141536116384314449447206e0;
    A167 = 7.68342119606259904184240953878e0;
    A168 = 4.06898981839711007970213554331e0;
    A169 = 3.56727187455281109270669543021e-1;
    A1613 = -1.39902416515901462129418009734e-3;
    A1614 = 2.9475147891527723389556272149e0;
    A1615 = -9.15095847217987001081870187138e0;
    // Dense output coefficients d_ij, i = 4..7 (dop853.f, D41..D716).
    D41 = -0.84289382761090128651353491142e+01;
    D46 = 0.56671495351937776962531783590e+00;
    D47 = -0.30689499459498916912797304727e+01;
    D48 = 0.23846676565120698287728149680e+01;
    D49 = 0.21170345824450282767155149946e+01;
    D410 = -0.87139158377797299206789907490e+00;
    D411 = 0.22404374302607882758541771650e+01;
    D412 = 0.63157877876946881815570249290e+00;
    D413 = -0.88990336451333310820698117400e-01;
    D414 = 0.18148505520854727256656404962e+02;
    D415 = -0.91946323924783554000451984436e+01;
    D416 = -0.44360363875948939664310572000e+01;
    D51 = 0.10427508642579134603413151009e+02;
    D56 = 0.24228349177525818288430175319e+03;
    D57 = 0.16520045171727028198505394887e+03;
    D58 = -0.37454675472269020279518312152e+03;
    D59 = -0.22113666853125306036270938578e+02;
    D510 = 0.77334326684722638389603898808e+01;
    D511 = -0.30674084731089398182061213626e+02;
    D512 = -0.93321305264302278729567221706e+01;
    D513 = 0.15697238121770843886131091075e+02;
    D514 = -0.31139403219565177677282850411e+02;
    D515 = -0.93529243588444783865713862664e+01;
    D516 = 0.35816841486394083752465898540e+02;
    D61 = 0.19985053242002433820987653617e+02;
    D66 = -0.38703730874935176555105901742e+03;
    D67 = -0.18917813819516756882830838328e+03;
    D68 = 0.52780815920542364900561016686e+03;
    D69 = -0.11573902539959630126141871134e+02;
    D610 = 0.68812326946963000169666922661e+01;
    D611 = -0.10006050966910838403183860980e+01;
    D612 = 0.77771377980534432092869265740e+00;
    D613 = -0.27782057523535084065932004339e+01;
    D614 = -0.60196695231264120758267380846e+02;
    D615 = 0.84320405506677161018159903784e+02;
    D616 = 0.11992291136182789328035130030e+02;
    D71 = -0.25693933462703749003312586129e+02;
    D76 = -0.15418974869023643374053993627e+03;
    D77 = -0.23152937917604549567536039109e+03;
    D78 = 0.35763911791061412378285349910e+03;
    D79 = 0.93405324183624310003907691704e+02;
    D710 = -0.37458323136451633156875139351e+02;
    D711 = 0.10409964950896230045147246184e+03;
    D712 = 0.29840293426660503123344363579e+02;
    D713 = -0.43533456590011143754432175058e+02;
    D714 = 0.96324553959188282948394950600e+02;
    D715 = -0.39177261675615439165231486172e+02;
    D716 = -0.14972683625798562581422125276e+03;
}

/// f evaluations of one step attempt (stages 2..12); the FSAL stage 13 is evaluated (and
/// counted) only for an accepted step, as in `dop853.f`.
pub(crate) const EVALS_PER_STEP: u64 = 11;
/// Extra f evaluations for the dense output of one step (stages 14..16).
pub(crate) const EVALS_DENSE: u64 = 3;
/// Slot of the FSAL stage 13; after acceptance it is swapped with slot 0.
pub(crate) const FSAL: usize = 12;
/// Stage vectors kept (13 + the 3 dense-output stages).
pub(crate) const STAGES: usize = 16;
/// Dense-output coefficient vectors.
pub(crate) const DENSE: usize = 8;

/// One step attempt from (t, y = `w.y`) with size h; k1 = `w.k[0]`.
///
/// Writes y_new to `w.y_new` and stages 2..12 to `w.k[1..12]`; returns Hairer's combined
/// error norm (dop853.f, loop 41):
/// err5_i = Σ_j er_j k_ji, err3_i = Σ_j b_j k_ji − (bhh1 k1 + bhh2 k9 + bhh3 k12)_i,
/// sk_i = atol_i + rtol_i · max(|y_i|, |y_new,i|), E5 = Σ (err5_i/sk_i)², E3 = Σ (err3_i/sk_i)²,
/// err = |h| · E5 / sqrt(n · (E5 + 0.01 · E3))  (deno = 1 if E5 + 0.01·E3 ≤ 0).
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
    let y = &y[..n];
    let ys = &mut y_stage[..n];
    let yn = &mut y_new[..n];

    // Stage s reads k[0..s-1] and writes k[s-1].
    macro_rules! stage {
        ($s:literal, $c:expr, |$i:ident, $kk:ident| $sum:expr) => {{
            let (done, todo) = k.split_at_mut($s - 1);
            {
                let $kk = &*done;
                for $i in 0..n {
                    ys[$i] = y[$i] + h * ($sum);
                }
            }
            sys.rhs($c, ys, &mut todo[0][..n]);
        }};
    }

    {
        let (k1, todo) = k.split_at_mut(1);
        for i in 0..n {
            ys[i] = y[i] + h * A21 * k1[0][i];
        }
        sys.rhs(t + C2 * h, ys, &mut todo[0][..n]);
    }
    stage!(3, t + C3 * h, |i, k| A31 * k[0][i] + A32 * k[1][i]);
    stage!(4, t + C4 * h, |i, k| A41 * k[0][i] + A43 * k[2][i]);
    stage!(5, t + C5 * h, |i, k| A51 * k[0][i]
        + A53 * k[2][i]
        + A54 * k[3][i]);
    stage!(6, t + C6 * h, |i, k| A61 * k[0][i]
        + A64 * k[3][i]
        + A65 * k[4][i]);
    stage!(7, t + C7 * h, |i, k| A71 * k[0][i]
        + A74 * k[3][i]
        + A75 * k[4][i]
        + A76 * k[5][i]);
    stage!(8, t + C8 * h, |i, k| A81 * k[0][i]
        + A84 * k[3][i]
        + A85 * k[4][i]
        + A86 * k[5][i]
        + A87 * k[6][i]);
    stage!(9, t + C9 * h, |i, k| A91 * k[0][i]
        + A94 * k[3][i]
        + A95 * k[4][i]
        + A96 * k[5][i]
        + A97 * k[6][i]
        + A98 * k[7][i]);
    stage!(10, t + C10 * h, |i, k| A101 * k[0][i]
        + A104 * k[3][i]
        + A105 * k[4][i]
        + A106 * k[5][i]
        + A107 * k[6][i]
        + A108 * k[7][i]
        + A109 * k[8][i]);
    stage!(11, t + C11 * h, |i, k| A111 * k[0][i]
        + A114 * k[3][i]
        + A115 * k[4][i]
        + A116 * k[5][i]
        + A117 * k[6][i]
        + A118 * k[7][i]
        + A119 * k[8][i]
        + A1110 * k[9][i]);
    let tph = t + h;
    stage!(12, tph, |i, k| A121 * k[0][i]
        + A124 * k[3][i]
        + A125 * k[4][i]
        + A126 * k[5][i]
        + A127 * k[6][i]
        + A128 * k[7][i]
        + A129 * k[8][i]
        + A1210 * k[9][i]
        + A1211 * k[10][i]);

    let mut err = 0.0;
    let mut err2 = 0.0;
    for i in 0..n {
        // dop853.f loop 35: K4 = Σ b_j k_j, K5 = y_new.
        let bk = B1 * k[0][i]
            + B6 * k[5][i]
            + B7 * k[6][i]
            + B8 * k[7][i]
            + B9 * k[8][i]
            + B10 * k[9][i]
            + B11 * k[10][i]
            + B12 * k[11][i];
        yn[i] = y[i] + h * bk;
        // Loop 41.
        let sk = atol[i] + rtol[i] * y[i].abs().max(yn[i].abs());
        let e3 = bk - BHH1 * k[0][i] - BHH2 * k[8][i] - BHH3 * k[11][i];
        let q3 = e3 / sk;
        err2 += q3 * q3;
        let e5 = ER1 * k[0][i]
            + ER6 * k[5][i]
            + ER7 * k[6][i]
            + ER8 * k[7][i]
            + ER9 * k[8][i]
            + ER10 * k[9][i]
            + ER11 * k[10][i]
            + ER12 * k[11][i];
        let q5 = e5 / sk;
        err += q5 * q5;
    }
    let mut deno = err + 0.01 * err2;
    if deno <= 0.0 {
        deno = 1.0;
    }
    h.abs() * err * (1.0 / (n as f64 * deno)).sqrt()
}

/// Dense output of the accepted step [t_old, t_old + h] (dop853.f, loops 62, 51–53, 63),
/// after the step was committed: `w.y_old` = y(t_old), `w.y` = y_new, `w.k[FSAL]` = old
/// k1, `w.k[0]` = k13 = f(t_old + h, y_new), `w.k[1..12]` = stages 2..12. Evaluates the
/// stages 14..16 (into `w.k[13..16]`) and returns nothing; the caller counts 3 evaluations.
///
/// cont0 = y_old, cont1 = y_new − y_old, cont2 = h k1 − cont1, cont3 = cont1 − h k13 − cont2,
/// cont_j = h Σ_s d_js k_s (j = 4..7, s = 1, 6..16).
pub(crate) fn dense_coefficients<S: OdeSystem>(sys: &mut S, w: &mut Work, t_old: f64, h: f64) {
    let Work {
        y,
        y_old,
        y_stage,
        k,
        cont,
        ..
    } = w;
    let n = y.len();
    let ys = &mut y_stage[..n];
    // Slot map after the commit: stage 1 (old k1) in slot FSAL, stage 13 in slot 0.
    const S1: usize = FSAL;
    const S13: usize = 0;
    {
        let (c0, rest) = cont.split_at_mut(n);
        let (c1, rest) = rest.split_at_mut(n);
        let (c2, rest) = rest.split_at_mut(n);
        let (c3, rest) = rest.split_at_mut(n);
        let (c4, rest) = rest.split_at_mut(n);
        let (c5, rest) = rest.split_at_mut(n);
        let (c6, c7) = rest.split_at_mut(n);
        for i in 0..n {
            let ydiff = y[i] - y_old[i];
            let bspl = h * k[S1][i] - ydiff;
            c0[i] = y_old[i];
            c1[i] = ydiff;
            c2[i] = bspl;
            c3[i] = ydiff - h * k[S13][i] - bspl;
            c4[i] = D41 * k[S1][i]
                + D46 * k[5][i]
                + D47 * k[6][i]
                + D48 * k[7][i]
                + D49 * k[8][i]
                + D410 * k[9][i]
                + D411 * k[10][i]
                + D412 * k[11][i];
            c5[i] = D51 * k[S1][i]
                + D56 * k[5][i]
                + D57 * k[6][i]
                + D58 * k[7][i]
                + D59 * k[8][i]
                + D510 * k[9][i]
                + D511 * k[10][i]
                + D512 * k[11][i];
            c6[i] = D61 * k[S1][i]
                + D66 * k[5][i]
                + D67 * k[6][i]
                + D68 * k[7][i]
                + D69 * k[8][i]
                + D610 * k[9][i]
                + D611 * k[10][i]
                + D612 * k[11][i];
            c7[i] = D71 * k[S1][i]
                + D76 * k[5][i]
                + D77 * k[6][i]
                + D78 * k[7][i]
                + D79 * k[8][i]
                + D710 * k[9][i]
                + D711 * k[10][i]
                + D712 * k[11][i];
        }
    }
    // The three extra stages (dop853.f loops 51, 52, 53).
    {
        let (done, todo) = k.split_at_mut(13);
        for i in 0..n {
            ys[i] = y_old[i]
                + h * (A141 * done[S1][i]
                    + A147 * done[6][i]
                    + A148 * done[7][i]
                    + A149 * done[8][i]
                    + A1410 * done[9][i]
                    + A1411 * done[10][i]
                    + A1412 * done[11][i]
                    + A1413 * done[S13][i]);
        }
        sys.rhs(t_old + C14 * h, ys, &mut todo[0][..n]);
    }
    {
        let (done, todo) = k.split_at_mut(14);
        for i in 0..n {
            ys[i] = y_old[i]
                + h * (A151 * done[S1][i]
                    + A156 * done[5][i]
                    + A157 * done[6][i]
                    + A158 * done[7][i]
                    + A1511 * done[10][i]
                    + A1512 * done[11][i]
                    + A1513 * done[S13][i]
                    + A1514 * done[13][i]);
        }
        sys.rhs(t_old + C15 * h, ys, &mut todo[0][..n]);
    }
    {
        let (done, todo) = k.split_at_mut(15);
        for i in 0..n {
            ys[i] = y_old[i]
                + h * (A161 * done[S1][i]
                    + A166 * done[5][i]
                    + A167 * done[6][i]
                    + A168 * done[7][i]
                    + A169 * done[8][i]
                    + A1613 * done[S13][i]
                    + A1614 * done[13][i]
                    + A1615 * done[14][i]);
        }
        sys.rhs(t_old + C16 * h, ys, &mut todo[0][..n]);
    }
    // Loop 63.
    let (k13, k14, k15, k16) = (&k[S13], &k[13], &k[14], &k[15]);
    let (_, rest) = cont.split_at_mut(4 * n);
    let (c4, rest) = rest.split_at_mut(n);
    let (c5, rest) = rest.split_at_mut(n);
    let (c6, c7) = rest.split_at_mut(n);
    for i in 0..n {
        c4[i] = h * (c4[i] + D413 * k13[i] + D414 * k14[i] + D415 * k15[i] + D416 * k16[i]);
        c5[i] = h * (c5[i] + D513 * k13[i] + D514 * k14[i] + D515 * k15[i] + D516 * k16[i]);
        c6[i] = h * (c6[i] + D613 * k13[i] + D614 * k14[i] + D615 * k15[i] + D616 * k16[i]);
        c7[i] = h * (c7[i] + D713 * k13[i] + D714 * k14[i] + D715 * k15[i] + D716 * k16[i]);
    }
}

/// Hairer's `CONTD8`: with s = θ, s1 = 1 − θ,
/// y(t_old + θh) ≈ c0 + s(c1 + s1(c2 + s(c3 + s1(c4 + s(c5 + s1(c6 + s c7)))))).
pub(crate) fn dense_eval(cont: &[f64], theta: f64, out: &mut [f64]) {
    let n = out.len();
    let s = theta;
    let s1 = 1.0 - theta;
    let c = |j: usize| &cont[j * n..(j + 1) * n];
    let (c0, c1, c2, c3, c4, c5, c6, c7) = (c(0), c(1), c(2), c(3), c(4), c(5), c(6), c(7));
    for i in 0..n {
        let conpar = c4[i] + s * (c5[i] + s1 * (c6[i] + s * c7[i]));
        out[i] = c0[i] + s * (c1[i] + s1 * (c2[i] + s * (c3[i] + s1 * conpar)));
    }
}
