//! Root location of event functions on the dense output: Brent's method.

/// Whether a sign change from `ga` (≠ 0) to `gb` means a root in (ta, tb]: `gb` is zero or
/// has the opposite sign.
pub(crate) fn crosses(ga: f64, gb: f64) -> bool {
    (ga < 0.0 && gb >= 0.0) || (ga > 0.0 && gb <= 0.0)
}

/// Brent's root finder (R. P. Brent, *Algorithms for Minimization without Derivatives*,
/// 1973, ch. 4, procedure `zero`; the netlib `zeroin.f`), on a bracket [a, b] with
/// g(a) = `ga` ≠ 0 and g(b) = `gb` of the opposite sign or zero.
///
/// Stops when the bracket is at most 2·tol1 = 4·eps·max(|t|, 1) + `abs_tol` wide (Brent's
/// tol1 = 2·eps·|b| + tol/2, with |b| floored at 1) and returns its end on the far side of
/// the root: the point whose g has the sign of `gb` (or is zero). Starting again from that
/// point therefore sees the new sign and does not find the root again.
///
/// `g` is called at interior points only; at most 200 evaluations (bisection guarantees
/// convergence long before for any f64 bracket).
#[allow(clippy::float_cmp)] // `a == c` tests identity of copies, as in Brent's algorithm.
pub(crate) fn brent(
    mut g: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    ga: f64,
    gb: f64,
    abs_tol: f64,
) -> f64 {
    debug_assert!(ga != 0.0 && crosses(ga, gb));
    if gb == 0.0 {
        return b;
    }
    let eps = f64::EPSILON;
    let (mut a, mut b, mut fa, mut fb) = (a, b, ga, gb);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * eps * b.abs().max(1.0) + 0.5 * abs_tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            break;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation, or the secant step if only two points.
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < 3.0 * xm * q - (tol1 * q).abs() && p < (0.5 * e * q).abs() {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = g(b);
    }
    // The bracket is {b, c}: return the end with the sign of gb (the far side).
    if fb == 0.0 || (fb > 0.0) == (gb > 0.0) {
        b
    } else {
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_pi_on_the_far_side() {
        let t = brent(f64::sin, 3.0, 4.0, 3f64.sin(), 4f64.sin(), 0.0);
        assert!((t - std::f64::consts::PI).abs() <= 4.0 * f64::EPSILON * 4.0);
        assert!(
            t.sin() <= 0.0,
            "far side: sin(t) must have the sign of sin(4)"
        );
        // Reversed orientation (decreasing bracket) and a rising function.
        let f = |t: f64| t * t * t - 2.0;
        let t = brent(f, 2.0, 0.0, f(2.0), f(0.0), 1e-14);
        assert!((t - 2f64.cbrt()).abs() <= 1e-14 + 8.0 * f64::EPSILON);
        assert!(f(t) <= 0.0);
    }

    #[test]
    fn brent_handles_flat_and_discontinuous_functions() {
        // A step function: bisection fallback still brackets the jump.
        let f = |t: f64| if t < 0.3 { -1.0 } else { 1.0 };
        let t = brent(f, 0.0, 1.0, -1.0, 1.0, 1e-12);
        assert!((t - 0.3).abs() <= 1e-12 + 8.0 * f64::EPSILON);
        assert!(t >= 0.3);
        // Root at the far end exactly.
        assert!((brent(|t| t - 1.0, 0.0, 1.0, -1.0, 0.0, 0.0) - 1.0).abs() <= f64::EPSILON);
    }

    #[test]
    fn crossing_rules() {
        assert!(crosses(-1.0, 0.0));
        assert!(crosses(-1.0, 2.0));
        assert!(crosses(1.0, 0.0));
        assert!(crosses(1.0, -2.0));
        assert!(!crosses(1.0, 2.0));
        assert!(!crosses(-1.0, -2.0));
    }
}
