//! Polynomials in the beam coordinate x (m), used for the deflection w(x), the
//! deflection rate ẇ(x) and distributed impulses I_w(x).

use serde::{Deserialize, Serialize};

/// p(x) = Σ c_k x^k with coefficients in SI units (c_k has the unit of p per m^k).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Polynomial {
    /// Coefficients c_0, c_1, ... (c_k multiplies x^k).
    pub coefficients: Vec<f64>,
}

impl Polynomial {
    /// The polynomial with the given coefficients (trailing zeros are kept; they are harmless).
    pub fn new(coefficients: Vec<f64>) -> Self {
        Self { coefficients }
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Self::default()
    }

    /// True when every coefficient is zero.
    pub fn is_zero(&self) -> bool {
        self.coefficients.iter().all(|c| *c == 0.0)
    }

    /// Degree of the highest non-zero coefficient (0 for the zero polynomial).
    pub fn degree(&self) -> usize {
        self.coefficients
            .iter()
            .rposition(|c| *c != 0.0)
            .unwrap_or(0)
    }

    /// Coefficient k (zero beyond the stored ones).
    pub fn coefficient(&self, k: usize) -> f64 {
        self.coefficients.get(k).copied().unwrap_or(0.0)
    }

    /// p(x) by Horner's rule.
    pub fn eval(&self, x: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * x + c)
    }

    /// The derivative dp/dx.
    pub fn derivative(&self) -> Polynomial {
        Polynomial::new(
            self.coefficients
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, c)| k as f64 * c)
                .collect(),
        )
    }

    /// p'(x).
    pub fn eval_derivative(&self, x: f64) -> f64 {
        let n = self.coefficients.len();
        let mut acc = 0.0;
        for k in (1..n).rev() {
            acc = acc * x + k as f64 * self.coefficients[k];
        }
        acc
    }

    /// Sum with another polynomial.
    pub fn add(&self, other: &Polynomial) -> Polynomial {
        let n = self.coefficients.len().max(other.coefficients.len());
        Polynomial::new(
            (0..n)
                .map(|k| self.coefficient(k) + other.coefficient(k))
                .collect(),
        )
    }

    /// Product with a scalar.
    pub fn scale(&self, s: f64) -> Polynomial {
        Polynomial::new(self.coefficients.iter().map(|c| c * s).collect())
    }

    /// Product of two polynomials.
    pub fn mul(&self, other: &Polynomial) -> Polynomial {
        if self.coefficients.is_empty() || other.coefficients.is_empty() {
            return Polynomial::zero();
        }
        let mut c = vec![0.0; self.coefficients.len() + other.coefficients.len() - 1];
        for (i, a) in self.coefficients.iter().enumerate() {
            for (j, b) in other.coefficients.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Polynomial::new(c)
    }

    /// The polynomial x·p(x).
    pub fn times_x(&self) -> Polynomial {
        let mut c = Vec::with_capacity(self.coefficients.len() + 1);
        c.push(0.0);
        c.extend_from_slice(&self.coefficients);
        Polynomial::new(c)
    }

    /// ∫_0^l p(x) dx, exact.
    pub fn integral(&self, l: f64) -> f64 {
        // Horner on Σ c_k l^(k+1)/(k+1).
        let mut acc = 0.0;
        for (k, c) in self.coefficients.iter().enumerate().rev() {
            acc = acc * l + c / (k as f64 + 1.0);
        }
        acc * l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluation_derivative_and_integral_match_hand_values() {
        // p = 1 + 2x + 3x², p(2) = 17, p'(2) = 14, ∫_0^2 p = 2 + 4 + 8 = 14.
        let p = Polynomial::new(vec![1.0, 2.0, 3.0]);
        assert!((p.eval(2.0) - 17.0).abs() < 1e-15);
        assert!((p.eval_derivative(2.0) - 14.0).abs() < 1e-15);
        assert!((p.derivative().eval(2.0) - 14.0).abs() < 1e-15);
        assert!((p.integral(2.0) - 14.0).abs() < 1e-14);
        // (1 + x)(1 - x) = 1 - x²
        let q = Polynomial::new(vec![1.0, 1.0]).mul(&Polynomial::new(vec![1.0, -1.0]));
        assert_eq!(q.coefficients, vec![1.0, 0.0, -1.0]);
        assert_eq!(p.times_x().coefficients, vec![0.0, 1.0, 2.0, 3.0]);
        assert_eq!(p.degree(), 2);
        assert!(Polynomial::zero().is_zero());
        assert!((Polynomial::zero().eval(3.0)).abs() < 1e-300);
    }
}
