//! An independent high-precision reference for the finite motion of the `linear` model,
//! and the acceptance test of the exact (closed-form) propagator against it.
//!
//! Frictionless, undamped and uncontrolled, the `linear` FE equations are the constant-
//! coefficient system M q̈ + K q = 0 in the paper's coordinates q = (q1, d):
//! M = Tᵀ M₀ T with M₀ = [`ArmEquations::base_mass`] (absolute coordinates) and T the
//! relative→absolute map (column j of T is `mesh.relative_to_absolute(e_j)`), and K the
//! stiffness [`ArmEquations::stiffness`] with its row and column 0 zeroed (the strain
//! energy is ½ dᵀK d with d = q, entry 0 zeroed). Those f64 matrices are taken as exact:
//! they *are* the FE model. Here x = (q, v) is propagated by x(t) = exp(A t) x₀,
//! A = [[0, I], [−M⁻¹K, 0]], entirely in double-double arithmetic (≈ 106-bit
//! significands, error-free TwoSum/TwoProd): M = TᵀM₀T and M⁻¹K (Gaussian elimination
//! with partial pivoting) are formed in double-double, A is balanced by an exact
//! power-of-two diagonal similarity, and the exponential is a scaling-and-squaring
//! Taylor series summed to 1e-35. The trajectory at every sample t_k = k/500 s is
//! x_{k+1} = exp(A/500) x_k, cross-checked against exp(A t) x₀ computed directly (its own
//! scaling) at a few times.
//!
//! Why it is independent of the library's exact propagator: that one diagonalizes the
//! equations (a modal decomposition, a closed form per mode, the rigid joint mode
//! separately) in f64; this one never computes a mode, an eigenvalue or a trigonometric
//! function — only matrix products in twice the precision — and shares nothing with it
//! but the assembled f64 matrices and the initial state (`initial_state`). Its own
//! correctness is established first: (a) a harmonic oscillator against cos/sin (and one
//! period of ω = 2π returning the identity to double-double round-off), (b) the energy
//! ½vᵀMv + ½qᵀKq, the angular momentum H = (M v)₀ and the uniform turning of
//! (M q)₀ − H t conserved along the whole trajectory to ~1e-25 relative, and direct
//! exponentials agreeing with the stepped trajectory to ~1e-25, (c) agreement with
//! `simulate` under DOP853 at rtol = atol = 1e-12 over 1 s (≈ 1e-13 m and rad). The
//! reference's own error is then ≲ 1e-20, so the acceptance bounds (tip deflection
//! within 1e-12 m, joint angle within 1e-11 rad, at every one of the 5001 samples over
//! 10 s, for N = 10 and N = 20) measure the propagator alone.

use flexarm::dynamics::{ArmEquations, Integrator, Model, SimulationRun, initial_state, simulate};
use flexarm::impulse::Contact;
use flexarm::model::ObjectInertia;
use flexarm::scenario::Scenario;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};
use std::sync::OnceLock;
use std::time::Instant;

// ---------------------------------------------------------------------------------------
// Double-double arithmetic.

/// An unevaluated sum hi + lo with |lo| ≤ ½ ulp(hi).
#[derive(Debug, Clone, Copy, Default)]
struct Dd {
    hi: f64,
    lo: f64,
}

/// s + e = a + b exactly (Knuth's TwoSum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// s + e = a + b exactly, for |a| ≥ |b|.
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// p + e = a b exactly (the fused multiply-add gives the rounding error).
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    const ONE: Dd = Dd { hi: 1.0, lo: 0.0 };

    fn from_f64(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// Multiplication by 2^e (exact).
    fn scale2(self, e: i32) -> Dd {
        let f = 2f64.powi(e);
        Dd {
            hi: self.hi * f,
            lo: self.lo * f,
        }
    }

    fn abs(self) -> Dd {
        if self.hi < 0.0 { -self } else { self }
    }
}

impl From<f64> for Dd {
    fn from(x: f64) -> Dd {
        Dd::from_f64(x)
    }
}

impl Add for Dd {
    type Output = Dd;
    /// The accurate ("IEEE") double-double sum.
    fn add(self, y: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, y.hi);
        let (t, f) = two_sum(self.lo, y.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }
}

impl AddAssign for Dd {
    fn add_assign(&mut self, y: Dd) {
        *self = *self + y;
    }
}

impl Neg for Dd {
    type Output = Dd;
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Dd {
    type Output = Dd;
    fn sub(self, y: Dd) -> Dd {
        self + (-y)
    }
}

impl Mul for Dd {
    type Output = Dd;
    fn mul(self, y: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, y.hi);
        let e = e + (self.hi * y.lo + self.lo * y.hi);
        let (hi, lo) = quick_two_sum(p, e);
        Dd { hi, lo }
    }
}

impl Mul<f64> for Dd {
    type Output = Dd;
    fn mul(self, y: f64) -> Dd {
        let (p, e) = two_prod(self.hi, y);
        let (hi, lo) = quick_two_sum(p, e + self.lo * y);
        Dd { hi, lo }
    }
}

impl Div for Dd {
    type Output = Dd;
    /// Long division: three f64 quotient digits.
    fn div(self, y: Dd) -> Dd {
        let q1 = self.hi / y.hi;
        let r = self - y * q1;
        let q2 = r.hi / y.hi;
        let r = r - y * q2;
        let q3 = r.hi / y.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo } + Dd::from_f64(q3)
    }
}

/// π in double-double.
const PI: Dd = Dd {
    hi: std::f64::consts::PI,
    lo: 1.224_646_799_147_353_2e-16,
};

// ---------------------------------------------------------------------------------------
// Dense double-double matrices.

#[derive(Debug, Clone)]
struct Mat {
    n: usize,
    a: Vec<Dd>,
}

impl Mat {
    fn zeros(n: usize) -> Mat {
        Mat {
            n,
            a: vec![Dd::ZERO; n * n],
        }
    }

    fn identity(n: usize) -> Mat {
        let mut m = Mat::zeros(n);
        for i in 0..n {
            m.a[i * n + i] = Dd::ONE;
        }
        m
    }

    fn get(&self, i: usize, j: usize) -> Dd {
        self.a[i * self.n + j]
    }

    fn set(&mut self, i: usize, j: usize, x: Dd) {
        self.a[i * self.n + j] = x;
    }

    fn mul(&self, b: &Mat) -> Mat {
        let n = self.n;
        let mut c = Mat::zeros(n);
        for i in 0..n {
            let row = &mut c.a[i * n..(i + 1) * n];
            for k in 0..n {
                let aik = self.a[i * n + k];
                if aik.hi == 0.0 {
                    continue;
                }
                for (cij, bkj) in row.iter_mut().zip(&b.a[k * n..(k + 1) * n]) {
                    *cij += aik * *bkj;
                }
            }
        }
        c
    }

    fn mul_vec(&self, x: &[Dd]) -> Vec<Dd> {
        let n = self.n;
        (0..n)
            .map(|i| {
                self.a[i * n..(i + 1) * n]
                    .iter()
                    .zip(x)
                    .fold(Dd::ZERO, |s, (a, b)| s + *a * *b)
            })
            .collect()
    }

    /// ‖·‖₁ (largest column sum), in f64.
    fn norm1(&self) -> f64 {
        let n = self.n;
        (0..n)
            .map(|j| (0..n).map(|i| self.a[i * n + j].hi.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }
}

/// X = M⁻¹B by Gaussian elimination with partial pivoting (n×n each).
fn solve(m: &Mat, b: &Mat) -> Mat {
    let n = m.n;
    let mut a = m.clone();
    let mut x = b.clone();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a.get(i, k).hi.abs().total_cmp(&a.get(j, k).hi.abs()))
            .unwrap();
        if p != k {
            for j in 0..n {
                a.a.swap(k * n + j, p * n + j);
                x.a.swap(k * n + j, p * n + j);
            }
        }
        let pivot = a.get(k, k);
        assert!(pivot.hi.abs() > 0.0, "singular matrix");
        for i in k + 1..n {
            let f = a.get(i, k) / pivot;
            if f.hi == 0.0 {
                continue;
            }
            for j in k..n {
                let v = a.get(i, j) - f * a.get(k, j);
                a.set(i, j, v);
            }
            for j in 0..n {
                let v = x.get(i, j) - f * x.get(k, j);
                x.set(i, j, v);
            }
        }
    }
    for i in (0..n).rev() {
        for j in 0..n {
            let mut s = x.get(i, j);
            for k in i + 1..n {
                s = s - a.get(i, k) * x.get(k, j);
            }
            x.set(i, j, s / a.get(i, i));
        }
    }
    x
}

/// Exponents e of a power-of-two diagonal D = diag(2^e) such that D⁻¹AD has comparable
/// row and column norms (Parlett–Reinsch balancing, no permutations). The similarity is
/// exact in any binary arithmetic.
fn balance(a: &Mat) -> Vec<i32> {
    let n = a.n;
    let mut b: Vec<f64> = a.a.iter().map(|x| x.hi.abs()).collect();
    let mut e = vec![0i32; n];
    for _ in 0..200 {
        let mut changed = false;
        for i in 0..n {
            let mut c: f64 = (0..n).filter(|&k| k != i).map(|k| b[k * n + i]).sum();
            let mut r: f64 = (0..n).filter(|&k| k != i).map(|k| b[i * n + k]).sum();
            if c <= 0.0 || r <= 0.0 {
                continue;
            }
            let mut s = 0i32;
            while c < r / 4.0 {
                c *= 2.0;
                r /= 2.0;
                s += 1;
            }
            while c > 4.0 * r {
                c /= 2.0;
                r *= 2.0;
                s -= 1;
            }
            if s != 0 {
                changed = true;
                e[i] += s;
                let f = 2f64.powi(s);
                for k in 0..n {
                    if k != i {
                        b[k * n + i] *= f;
                        b[i * n + k] /= f;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    e
}

/// D⁻¹AD for D = diag(2^e).
fn similarity(a: &Mat, e: &[i32]) -> Mat {
    let n = a.n;
    let mut b = a.clone();
    for i in 0..n {
        for j in 0..n {
            b.a[i * n + j] = a.get(i, j).scale2(e[j] - e[i]);
        }
    }
    b
}

/// exp(B t) by scaling and squaring: ‖B t‖₁/2^s ≤ ½, Taylor series to 1e-35 relative.
fn expm(b: &Mat, t: Dd) -> Mat {
    let n = b.n;
    let mut x = b.clone();
    for v in &mut x.a {
        *v = *v * t;
    }
    let norm = x.norm1();
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    for v in &mut x.a {
        *v = v.scale2(-s);
    }
    let mut sum = Mat::identity(n);
    let mut term = Mat::identity(n);
    let mut converged = false;
    for k in 1..=40 {
        term = term.mul(&x);
        let inv_k = Dd::ONE / Dd::from_f64(k as f64);
        for v in &mut term.a {
            *v = *v * inv_k;
        }
        for (acc, v) in sum.a.iter_mut().zip(&term.a) {
            *acc += *v;
        }
        if term.norm1() < 1e-35 * sum.norm1() {
            converged = true;
            break;
        }
    }
    assert!(converged, "Taylor series did not converge");
    for _ in 0..s {
        sum = sum.mul(&sum);
    }
    sum
}

// ---------------------------------------------------------------------------------------
// The scenario and the reference trajectory.

/// Samples per second of the output clock.
const RATE: usize = 500;
/// Duration, s.
const DURATION: usize = 10;
/// Samples over the run (including t = 0).
const SAMPLES: usize = RATE * DURATION + 1;

/// The paper's capture with friction, damping and control removed: a free hub, an
/// undamped link, the `linear` model, 500 samples/s over 10 s.
fn conservative_scenario(elements: usize, integrator: Integrator) -> Scenario {
    let mut s = Scenario::paper();
    s.elements = elements;
    s.motion.friction = None;
    s.motion.damping = None;
    s.motion.control = None;
    s.motion.settings.model = Model::Linear;
    s.motion.settings.duration = DURATION as f64;
    s.motion.settings.sample_rate = RATE as f64;
    s.motion.settings.integrator = integrator;
    s
}

struct Reference {
    /// Number of coordinates n = 2N + 1.
    n: usize,
    /// Index of the tip deflection q6 in q.
    tip: usize,
    /// M in the paper's coordinates.
    mass: Mat,
    /// K in the paper's coordinates (row and column 0 zero).
    stiffness: Mat,
    /// Exponents of the balancing D = diag(2^e) of A (length 2n).
    exps: Vec<i32>,
    /// The balanced system matrix B = D⁻¹AD.
    balanced: Mat,
    /// x(k/500 s) = (q, v), k = 0..=5000.
    states: Vec<Vec<Dd>>,
    /// Wall time to build, s.
    build_time: f64,
}

impl Reference {
    fn build(elements: usize) -> Reference {
        let clock = Instant::now();
        let s = conservative_scenario(elements, Integrator::Dop853);
        let tip_mass = match (s.problem.event.contact, s.problem.object.inertia) {
            (Contact::Capture, ObjectInertia::Mass(m)) => s.problem.arm.tip_mass + m,
            other => panic!("the paper's scenario is a capture of a free object: {other:?}"),
        };
        let eq = ArmEquations::new(&s.problem.arm, tip_mass, elements, Model::Linear, None)
            .expect("mass matrix");
        let mesh = *eq.mesh();
        let n = eq.dofs();
        let tip = mesh.tip();
        // T: columns relative_to_absolute(e_j) (f64 values, exact).
        let t: Vec<Vec<f64>> = (0..n)
            .map(|j| {
                let mut e = vec![0.0; n];
                e[j] = 1.0;
                mesh.relative_to_absolute(&e)
            })
            .collect();
        let m0 = eq.base_mass();
        // M = TᵀM₀T in double-double (every product of f64 entries is exact in dd).
        let mut mass = Mat::zeros(n);
        for i in 0..n {
            for j in 0..n {
                let mut acc = Dd::ZERO;
                for a in 0..n {
                    if t[i][a] == 0.0 {
                        continue;
                    }
                    for b in 0..n {
                        let mab = m0.get(a, b);
                        if t[j][b] == 0.0 || mab == 0.0 {
                            continue;
                        }
                        acc += Dd::from_f64(t[i][a]) * Dd::from_f64(mab) * Dd::from_f64(t[j][b]);
                    }
                }
                mass.set(i, j, acc);
            }
        }
        let mut stiffness = Mat::zeros(n);
        for i in 1..n {
            for j in 1..n {
                stiffness.set(i, j, Dd::from_f64(eq.stiffness().get(i, j)));
            }
        }
        // A = [[0, I], [−M⁻¹K, 0]].
        let mk = solve(&mass, &stiffness);
        let mut a = Mat::zeros(2 * n);
        for i in 0..n {
            a.set(i, n + i, Dd::ONE);
            for j in 0..n {
                a.set(n + i, j, -mk.get(i, j));
            }
        }
        let exps = balance(&a);
        let balanced = similarity(&a, &exps);

        let (q0, v0) = initial_state(&s.problem, elements, &s.motion).expect("initial state");
        let x0: Vec<Dd> = q0.iter().chain(&v0).map(|&x| Dd::from_f64(x)).collect();
        // y = D⁻¹x, stepped with exp(B/500); x_k = D y_k.
        let step = expm(&balanced, Dd::ONE / Dd::from_f64(RATE as f64));
        let mut y: Vec<Dd> = x0.iter().zip(&exps).map(|(x, &e)| x.scale2(-e)).collect();
        let mut states = Vec::with_capacity(SAMPLES);
        for k in 0..SAMPLES {
            if k > 0 {
                y = step.mul_vec(&y);
            }
            states.push(y.iter().zip(&exps).map(|(v, &e)| v.scale2(e)).collect());
        }
        Reference {
            n,
            tip,
            mass,
            stiffness,
            exps,
            balanced,
            states,
            build_time: clock.elapsed().as_secs_f64(),
        }
    }

    /// x(t) = exp(A t) x₀ computed directly (its own scaling and squaring).
    fn direct(&self, t: Dd) -> Vec<Dd> {
        let e = expm(&self.balanced, t);
        let y0: Vec<Dd> = self.states[0]
            .iter()
            .zip(&self.exps)
            .map(|(x, &e)| x.scale2(-e))
            .collect();
        e.mul_vec(&y0)
            .iter()
            .zip(&self.exps)
            .map(|(v, &e)| v.scale2(e))
            .collect()
    }

    /// Energy ½vᵀMv + ½qᵀKq, J.
    fn energy(&self, x: &[Dd]) -> Dd {
        let (q, v) = x.split_at(self.n);
        let mv = self.mass.mul_vec(v);
        let kq = self.stiffness.mul_vec(q);
        let dot = |a: &[Dd], b: &[Dd]| a.iter().zip(b).fold(Dd::ZERO, |s, (x, y)| s + *x * *y);
        (dot(v, &mv) + dot(q, &kq)) * 0.5
    }

    /// Angular momentum about the joint p1 = (M v)₀, kg m²/s.
    fn angular_momentum(&self, x: &[Dd]) -> Dd {
        let v = &x[self.n..];
        (0..self.n).fold(Dd::ZERO, |s, j| s + self.mass.get(0, j) * v[j])
    }

    /// (M q)₀, kg m² rad: its rate is the angular momentum.
    fn angle_moment(&self, x: &[Dd]) -> Dd {
        (0..self.n).fold(Dd::ZERO, |s, j| s + self.mass.get(0, j) * x[j])
    }

    fn joint_angle(&self, k: usize) -> f64 {
        self.states[k][0].to_f64()
    }

    fn tip_deflection(&self, k: usize) -> f64 {
        self.states[k][self.tip].to_f64()
    }
}

fn reference(elements: usize) -> &'static Reference {
    static N10: OnceLock<Reference> = OnceLock::new();
    static N20: OnceLock<Reference> = OnceLock::new();
    let cell = match elements {
        10 => &N10,
        20 => &N20,
        _ => unreachable!("references are built for 10 and 20 elements"),
    };
    cell.get_or_init(|| {
        let r = Reference::build(elements);
        eprintln!("reference, N = {elements}: built in {:.3} s", r.build_time);
        r
    })
}

/// Largest |sample − reference| of the joint angle and the tip deflection over a run.
fn deviations(run: &SimulationRun, r: &Reference) -> (f64, f64) {
    let (mut angle, mut tip) = (0.0f64, 0.0f64);
    for (k, s) in run.samples.iter().enumerate() {
        assert!(
            (s.t - k as f64 / RATE as f64).abs() < 1e-12,
            "sample {k} at t = {}",
            s.t
        );
        angle = angle.max((s.joint_angle - r.joint_angle(k)).abs());
        tip = tip.max((s.tip_deflection - r.tip_deflection(k)).abs());
    }
    (angle, tip)
}

// ---------------------------------------------------------------------------------------
// (a) The machinery on problems with known answers.

#[test]
fn double_double_arithmetic_carries_106_bits() {
    let third = Dd::ONE / Dd::from_f64(3.0);
    let back = third * Dd::from_f64(3.0) - Dd::ONE;
    assert!(back.to_f64().abs() < 1e-31, "{back:?}");
    // (2²⁷ + 1)² = 2⁵⁴ + 2²⁸ + 1 needs 55 bits: rounded in f64, exact in double-double.
    let a = Dd::from_f64(134_217_729.0);
    let r = a * a - Dd::from_f64(2f64.powi(54)) - Dd::from_f64(2f64.powi(28));
    assert!((r - Dd::ONE).abs().hi < 1e-300, "{r:?}");
    // 1 + 2⁻⁶⁰ keeps its 2⁻⁶⁰.
    let u = Dd::ONE + Dd::from_f64(2f64.powi(-60)) - Dd::ONE;
    assert!(
        (u - Dd::from_f64(2f64.powi(-60))).abs().hi < 1e-300,
        "{u:?}"
    );
    let x = Dd::from_f64(0.1) / Dd::from_f64(7.0);
    assert!(
        ((x * Dd::from_f64(7.0) - Dd::from_f64(0.1)) / Dd::from_f64(0.1))
            .abs()
            .hi
            < 1e-31
    );
}

#[test]
fn exponential_of_a_harmonic_oscillator_is_its_rotation() {
    // ẍ + ω²x = 0: exp(At) = [[cos ωt, sin ωt/ω], [−ω sin ωt, cos ωt]].
    let omega = 7.3;
    let mut a = Mat::zeros(2);
    a.set(0, 1, Dd::ONE);
    a.set(1, 0, Dd::from_f64(-omega * omega));
    for t in [0.002, 0.5, 1.0, 2.5, 10.0, 100.0] {
        let e = expm(&a, Dd::from_f64(t));
        let (c, s) = ((omega * t).cos(), (omega * t).sin());
        let want = [c, s / omega, -omega * s, c];
        for (k, w) in want.iter().enumerate() {
            let got = e.a[k].to_f64();
            // f64 cos/sin of ωt (an argument rounded to 1 ulp) are the limit here.
            let tol = 4.0 * f64::EPSILON * (omega * t).max(1.0) * w.abs().max(1.0);
            assert!((got - w).abs() < tol, "t = {t}, entry {k}: {got} vs {w}");
        }
    }
    // One period of ω = 2π (π in double-double) is the identity to double-double round-off,
    // also after 64 squarings of exp(A/64) and for 1000 periods.
    let two_pi = PI * 2.0;
    let mut a = Mat::zeros(2);
    a.set(0, 1, Dd::ONE);
    a.set(1, 0, -(two_pi * two_pi));
    for periods in [1.0, 1000.0] {
        let e = expm(&a, Dd::from_f64(periods));
        let err = [e.a[0] - Dd::ONE, e.a[1], e.a[2], e.a[3] - Dd::ONE]
            .iter()
            .map(|x| x.abs().hi)
            .fold(0.0, f64::max);
        assert!(err < 1e-26 * periods, "{periods} periods: {err:e}");
        eprintln!("oscillator: exp(A·{periods} period) − I = {err:.1e}");
    }
    // A Jordan block (the rigid mode): exp([[0, 1], [0, 0]] t) = [[1, t], [0, 1]].
    let mut j = Mat::zeros(2);
    j.set(0, 1, Dd::ONE);
    let e = expm(&j, Dd::from_f64(10.0));
    assert!((e.a[1] - Dd::from_f64(10.0)).abs().hi < 1e-29 && e.a[2].abs().hi < 1e-300);
}

#[test]
fn balancing_and_the_dense_solve_are_exact_enough() {
    let r = reference(10);
    let n = r.n;
    // M (M⁻¹K) = K to double-double round-off.
    let mk = solve(&r.mass, &r.stiffness);
    let back = r.mass.mul(&mk);
    let scale = r.stiffness.norm1();
    let err = back
        .a
        .iter()
        .zip(&r.stiffness.a)
        .map(|(x, y)| (*x - *y).abs().hi)
        .fold(0.0, f64::max);
    assert!(
        err < 1e-27 * scale,
        "‖M M⁻¹K − K‖ = {err:e}, ‖K‖ = {scale:e}"
    );
    // M is symmetric and equals the library's kinetic energy: ½ vᵀMv = T(v).
    for i in 0..n {
        for j in 0..n {
            assert!((r.mass.get(i, j) - r.mass.get(j, i)).abs().hi <= 1e-30 * r.mass.norm1());
        }
    }
    let s = conservative_scenario(10, Integrator::Dop853);
    let mut eq = ArmEquations::new(&s.problem.arm, 1.05, 10, Model::Linear, None).unwrap();
    let (q, v) = initial_state(&s.problem, 10, &s.motion).unwrap();
    let x: Vec<Dd> = q.iter().chain(&v).map(|&x| Dd::from_f64(x)).collect();
    let e_lib = eq.kinetic_energy(&q, &v) + eq.strain_energy(&q);
    let e_ref = r.energy(&x).to_f64();
    assert!((e_lib - e_ref).abs() < 1e-14 * e_ref, "{e_lib} vs {e_ref}");
    let h_lib = eq.angular_momentum(&q, &v);
    let h_ref = r.angular_momentum(&x).to_f64();
    assert!(
        (h_lib - h_ref).abs() < 1e-14 * h_ref.abs(),
        "{h_lib} vs {h_ref}"
    );
    // The balancing made the system matrix's norm comparable to its spectral scale.
    eprintln!(
        "N = 10: ‖A‖₁ = {:.3e} balanced to {:.3e}",
        similarity(&r.balanced, &r.exps.iter().map(|e| -e).collect::<Vec<_>>()).norm1(),
        r.balanced.norm1()
    );
}

// ---------------------------------------------------------------------------------------
// (b) Invariants and self-consistency of the reference trajectory.

fn check_invariants(elements: usize) {
    let r = reference(elements);
    let e0 = r.energy(&r.states[0]);
    let h0 = r.angular_momentum(&r.states[0]);
    // With M constant and no hub torque, (M q)₀ − H t is invariant too: the "angular
    // centre of mass" turns uniformly. It checks the rigid mode's linear growth.
    let c0 = r.angle_moment(&r.states[0]);
    let c_scale = r
        .states
        .iter()
        .map(|x| r.angle_moment(x).abs().hi)
        .fold(0.0, f64::max);
    let (mut de, mut dh, mut dc) = (0.0f64, 0.0f64, 0.0f64);
    for (k, x) in r.states.iter().enumerate() {
        let t = Dd::from_f64(k as f64) / Dd::from_f64(RATE as f64);
        de = de.max(((r.energy(x) - e0) / e0).abs().hi);
        dh = dh.max(((r.angular_momentum(x) - h0) / h0).abs().hi);
        dc = dc.max((r.angle_moment(x) - h0 * t - c0).abs().hi / c_scale);
    }
    eprintln!(
        "N = {elements}: E0 = {:.12} J, H0 = {:.12} kg m²/s; over 5001 samples max relative drift: energy {de:.1e}, angular momentum {dh:.1e}, (Mq)0 - H t {dc:.1e}",
        e0.to_f64(),
        h0.to_f64()
    );
    assert!(de < 1e-25, "energy drift {de:e}");
    assert!(dh < 1e-25, "angular momentum drift {dh:e}");
    assert!(dc < 1e-25, "(M q)0 - H t drift {dc:e}");
    // exp(A t) x₀ directly, with its own scaling, against the 500 Hz recurrence.
    let times: &[usize] = if elements == 10 {
        &[1, 250, 500, 1250, 2500, 3750, 5000]
    } else {
        &[1250, 5000]
    };
    let scale: f64 = r
        .states
        .iter()
        .flatten()
        .map(|x| x.hi.abs())
        .fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for &k in times {
        let direct = r.direct(Dd::from_f64(k as f64) / Dd::from_f64(RATE as f64));
        for (i, (a, b)) in direct.iter().zip(&r.states[k]).enumerate() {
            let d = (*a - *b).abs().hi;
            worst = worst.max(d / scale);
            assert!(
                d < 1e-22 * scale,
                "t = {} s, entry {i}: {d:e}",
                k as f64 / 500.0
            );
        }
    }
    eprintln!("N = {elements}: direct exp(At)x0 vs stepped, max relative difference {worst:.1e}");
}

#[test]
fn reference_conserves_energy_and_momentum_n10() {
    check_invariants(10);
}

#[test]
fn reference_conserves_energy_and_momentum_n20() {
    check_invariants(20);
}

// ---------------------------------------------------------------------------------------
// (c) The reference against an independent integration.

#[test]
fn reference_agrees_with_dop853_at_tight_tolerances() {
    let r = reference(10);
    let mut s = conservative_scenario(10, Integrator::Dop853);
    s.motion.settings.duration = 1.0;
    s.motion.settings.rtol = 1e-12;
    s.motion.settings.atol = 1e-12;
    let run = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
    assert!(run.summary.failure.is_none(), "{:?}", run.summary.failure);
    assert_eq!(run.samples.len(), RATE + 1);
    // The same model: the library's energy and momentum at t = 0 are the reference's.
    let e0 = r.energy(&r.states[0]).to_f64();
    let s0 = run.samples[0];
    assert!((s0.kinetic_energy + s0.strain_energy - e0).abs() < 1e-14 * e0);
    let (angle, tip) = deviations(&run, r);
    let rate = run
        .samples
        .iter()
        .enumerate()
        .map(|(k, s)| (s.tip_rate - r.states[k][r.n + r.tip].to_f64()).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "DOP853 (rtol = atol = 1e-12, {} steps) vs reference over 1 s: joint angle {angle:.2e} rad, tip deflection {tip:.2e} m, tip rate {rate:.2e} m/s",
        run.summary.accepted_steps
    );
    // Observed: ~1e-13 for both (the brief's expectation was ~1e-9).
    assert!(tip < 1e-11, "tip deflection {tip:e} m");
    assert!(angle < 1e-11, "joint angle {angle:e} rad");
}

// ---------------------------------------------------------------------------------------
// The acceptance test of the exact propagator.

fn exact_matches_reference(elements: usize) {
    let r = reference(elements);
    let s = conservative_scenario(elements, Integrator::Exact);
    let clock = Instant::now();
    let run = simulate(&s.problem, s.elements, &s.motion, &mut |_| {})
        .expect("integrator = \"exact\" runs the frictionless, undamped linear model");
    let wall = clock.elapsed().as_secs_f64();
    assert!(run.summary.failure.is_none(), "{:?}", run.summary.failure);
    assert_eq!(run.summary.integrator, "exact");
    assert_eq!(
        run.samples.len(),
        SAMPLES,
        "one sample every 2 ms over 10 s"
    );
    let (angle, tip) = deviations(&run, r);
    eprintln!(
        "exact propagator, N = {elements} ({wall:.3} s) vs reference over 10 s, all {SAMPLES} samples: joint angle {angle:.2e} rad, tip deflection {tip:.2e} m"
    );
    let (n, tip_index) = (r.n, r.tip);
    let rates = run
        .samples
        .iter()
        .enumerate()
        .fold((0.0f64, 0.0f64), |(a, b), (k, s)| {
            (
                a.max((s.joint_rate - r.states[k][n].to_f64()).abs()),
                b.max((s.tip_rate - r.states[k][n + tip_index].to_f64()).abs()),
            )
        });
    eprintln!(
        "  (not asserted) joint rate {:.2e} rad/s, tip rate {:.2e} m/s",
        rates.0, rates.1
    );
    for k in [0, 1, 250, 500, 1250, 2500, 3750, 5000] {
        let s = run.samples[k];
        eprintln!(
            "  t = {:>4} s: joint angle {:+.2e} rad, tip deflection {:+.2e} m",
            s.t,
            s.joint_angle - r.joint_angle(k),
            s.tip_deflection - r.tip_deflection(k)
        );
    }
    // Every sample, and so in particular at t = 0.5, 1, 2.5, 5, 7.5 and 10 s.
    assert!(tip <= 1e-12, "tip deflection off by {tip:e} m");
    assert!(angle <= 1e-11, "joint angle off by {angle:e} rad");
}

#[test]
fn exact_propagator_matches_the_reference_n10() {
    exact_matches_reference(10);
}

#[test]
fn exact_propagator_matches_the_reference_n20() {
    exact_matches_reference(20);
}
