//! Published reference values: the paper's Table 1 and Eq. (26), stored as the
//! printed strings so that "agrees in every printed digit" can be checked exactly;
//! and ([`exact`]) the exact FE solution of the capture in rational arithmetic.

pub mod exact;

/// One printed row of the paper's Table 1 (FE solutions for the impulsive motion).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Table1Row {
    /// Number of elements.
    pub elements: usize,
    /// Printed q̇1⁺, rad/s.
    pub joint_rate: &'static str,
    /// Printed q̇6⁺, m/s.
    pub tip_rate: &'static str,
}

/// Table 1 of the paper, as printed.
pub const TABLE_1: [Table1Row; 4] = [
    Table1Row {
        elements: 5,
        joint_rate: "-0.002694259",
        tip_rate: "-0.356824511",
    },
    Table1Row {
        elements: 10,
        joint_rate: "-1.34875e-6",
        tip_rate: "-0.360333552",
    },
    Table1Row {
        elements: 15,
        joint_rate: "-1.10525e-9",
        tip_rate: "-0.360856424",
    },
    Table1Row {
        elements: 20,
        joint_rate: "-1.73e-12",
        tip_rate: "-0.361117939",
    },
];

/// The printed analytical tip rate of Eq. (26) for the experiment, m/s (q̇1⁺ = 0).
pub const CONTINUOUS_TIP_RATE: &str = "-0.361904762";

/// Rows of Table 1 whose joint rate the paper printed at the level of its own
/// round-off (15 and 20 elements): compare with the exact FE solution instead.
pub const ROUND_OFF_ROWS: [usize; 2] = [15, 20];

/// Number of significant digits and decimal exponent of a printed number.
fn printed_precision(printed: &str) -> Option<(f64, i32)> {
    let value: f64 = printed.parse().ok()?;
    let lower = printed.to_ascii_lowercase();
    let (mantissa, exp) = match lower.split_once('e') {
        Some((m, e)) => (m.to_string(), e.parse::<i32>().ok()?),
        None => (lower.clone(), 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, f)| f.len()) as i32;
    // unit in the last printed place
    Some((value, exp - decimals))
}

/// True when `ours`, rounded or truncated to the printed number of digits, gives the
/// printed value (the paper rounds most entries and truncates at least one).
pub fn agrees_in_printed_digits(ours: f64, printed: &str) -> bool {
    let Some((value, last_place)) = printed_precision(printed) else {
        return false;
    };
    let unit = 10f64.powi(last_place);
    let scaled_ours = ours / unit;
    let scaled_printed = (value / unit).round();
    let tol = 1e-6; // scaled_printed is an integer up to representation error
    ((scaled_ours.round() - scaled_printed).abs() < tol)
        || ((scaled_ours.trunc() - scaled_printed).abs() < tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_digit_comparison_accepts_rounding_and_truncation_only() {
        assert!(agrees_in_printed_digits(-0.0026942586164, "-0.002694259"));
        assert!(agrees_in_printed_digits(-1.348756303e-6, "-1.34875e-6")); // truncated
        assert!(!agrees_in_printed_digits(-1.348766e-6, "-1.34875e-6"));
        assert!(!agrees_in_printed_digits(-0.3568255, "-0.356824511"));
        assert!(agrees_in_printed_digits(
            -0.5 * 0.76 / 1.05,
            CONTINUOUS_TIP_RATE
        ));
    }
}
