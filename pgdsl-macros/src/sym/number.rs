//! Exact rational constants.
//!
//! Canonical forms need exact arithmetic: `½ + ½ − 1` must fold to the zero
//! that lets a dead term disappear, which floating point cannot promise.
//! Every user literal is a terminating decimal, hence a rational.

use std::cmp::Ordering;
use std::fmt;

/// A reduced fraction `num / den` with `den > 0`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Rational {
    num: i128,
    den: i128,
}

/// An operation left the range of `i128`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Overflow;

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Rational {
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    pub const ONE: Rational = Rational { num: 1, den: 1 };
    pub const MINUS_ONE: Rational = Rational { num: -1, den: 1 };
    pub const HALF: Rational = Rational { num: 1, den: 2 };

    pub fn int(n: i128) -> Self {
        Rational { num: n, den: 1 }
    }

    /// `num / den`, reduced. `den` must be nonzero.
    pub fn new(num: i128, den: i128) -> Result<Self, Overflow> {
        assert!(den != 0, "rational with zero denominator");
        let g = gcd(num, den);
        let (mut n, mut d) = (num / g, den / g);
        if d < 0 {
            n = n.checked_neg().ok_or(Overflow)?;
            d = d.checked_neg().ok_or(Overflow)?;
        }
        Ok(Rational { num: n, den: d })
    }

    pub fn num(self) -> i128 {
        self.num
    }

    pub fn den(self) -> i128 {
        self.den
    }

    pub fn is_zero(self) -> bool {
        self.num == 0
    }

    pub fn is_one(self) -> bool {
        self.num == 1 && self.den == 1
    }

    pub fn is_integer(self) -> bool {
        self.den == 1
    }

    pub fn is_negative(self) -> bool {
        self.num < 0
    }

    pub fn abs(self) -> Self {
        Rational {
            num: self.num.abs(),
            den: self.den,
        }
    }

    pub fn neg(self) -> Self {
        Rational {
            num: -self.num,
            den: self.den,
        }
    }

    pub fn add(self, o: Self) -> Result<Self, Overflow> {
        let g = gcd(self.den, o.den);
        let l = self.den / g;
        let a = self.num.checked_mul(o.den / g).ok_or(Overflow)?;
        let b = o.num.checked_mul(l).ok_or(Overflow)?;
        let d = l.checked_mul(o.den).ok_or(Overflow)?;
        Rational::new(a.checked_add(b).ok_or(Overflow)?, d)
    }

    pub fn sub(self, o: Self) -> Result<Self, Overflow> {
        self.add(o.neg())
    }

    pub fn mul(self, o: Self) -> Result<Self, Overflow> {
        // Cross-reduce first so that products of reduced fractions stay small.
        let g1 = gcd(self.num, o.den).max(1);
        let g2 = gcd(o.num, self.den).max(1);
        let n = (self.num / g1).checked_mul(o.num / g2).ok_or(Overflow)?;
        let d = (self.den / g2).checked_mul(o.den / g1).ok_or(Overflow)?;
        Rational::new(n, d)
    }

    /// `self / o`; `o` must be nonzero.
    pub fn div(self, o: Self) -> Result<Self, Overflow> {
        assert!(!o.is_zero(), "division of rationals by zero");
        self.mul(
            Rational {
                num: o.den,
                den: o.num,
            }
            .normalized()?,
        )
    }

    fn normalized(self) -> Result<Self, Overflow> {
        Rational::new(self.num, self.den)
    }

    /// `self^e` for an integer exponent (`0^e` with `e < 0` is not defined).
    pub fn powi(self, e: i128) -> Result<Self, Overflow> {
        if e < 0 {
            if self.is_zero() {
                return Err(Overflow);
            }
            return Rational::ONE.div(self)?.powi(-e);
        }
        let mut acc = Rational::ONE;
        let mut base = self;
        let mut k = e;
        while k > 0 {
            if k & 1 == 1 {
                acc = acc.mul(base)?;
            }
            k >>= 1;
            if k > 0 {
                base = base.mul(base)?;
            }
        }
        Ok(acc)
    }

    /// The exact square root when numerator and denominator are perfect squares.
    pub fn sqrt_exact(self) -> Option<Self> {
        if self.num < 0 {
            return None;
        }
        let n = isqrt(self.num)?;
        let d = isqrt(self.den)?;
        Some(Rational { num: n, den: d })
    }

    /// The nearest `f64` (correctly rounded whenever both parts are below 2⁵³,
    /// which covers every literal; larger parts lose at most an ulp or two).
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// Parses a decimal literal such as `12`, `0.25`, `1e-3` or `2.5E+2` exactly.
    pub fn parse_decimal(s: &str) -> Option<Self> {
        let s = s.replace('_', "");
        let (mantissa, exp) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], s[i + 1..].parse::<i32>().ok()?),
            None => (&s[..], 0),
        };
        let (int_part, frac_part) = match mantissa.find('.') {
            Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
            None => (mantissa, ""),
        };
        if int_part.is_empty() && frac_part.is_empty() {
            return None;
        }
        let digits: String = format!("{int_part}{frac_part}");
        if !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let num: i128 = digits.parse().ok()?;
        let scale = exp - frac_part.len() as i32;
        let ten = Rational::int(10);
        let factor = ten.powi(scale.unsigned_abs() as i128).ok()?;
        let r = Rational::int(num);
        if scale >= 0 {
            r.mul(factor).ok()
        } else {
            r.div(factor).ok()
        }
    }
}

fn isqrt(n: i128) -> Option<i128> {
    if n < 0 {
        return None;
    }
    let mut r = (n as f64).sqrt() as i128;
    while r > 0 && r.checked_mul(r).is_none_or(|sq| sq > n) {
        r -= 1;
    }
    while (r + 1).checked_mul(r + 1).is_some_and(|sq| sq <= n) {
        r += 1;
    }
    (r * r == n).then_some(r)
}

impl PartialOrd for Rational {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Rational {
    fn cmp(&self, other: &Self) -> Ordering {
        // Denominators are positive, so cross-multiplication preserves order;
        // fall back to floating point only if the products overflow.
        match (self.num.checked_mul(other.den), other.num.checked_mul(self.den)) {
            (Some(a), Some(b)) => a.cmp(&b),
            _ => self.to_f64().total_cmp(&other.to_f64()),
        }
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(n: i128, d: i128) -> Rational {
        Rational::new(n, d).unwrap()
    }

    #[test]
    fn arithmetic_is_exact_and_reduced() {
        assert_eq!(r(1, 2).add(r(1, 3)).unwrap(), r(5, 6));
        assert_eq!(r(1, 2).add(r(-1, 2)).unwrap(), Rational::ZERO);
        assert_eq!(r(2, -4), r(-1, 2));
        assert_eq!(r(3, 4).mul(r(8, 9)).unwrap(), r(2, 3));
        assert_eq!(r(3, 4).div(r(3, 8)).unwrap(), Rational::int(2));
        assert_eq!(r(2, 3).powi(3).unwrap(), r(8, 27));
        assert_eq!(r(2, 3).powi(-2).unwrap(), r(9, 4));
        assert_eq!(r(9, 4).sqrt_exact(), Some(r(3, 2)));
        assert_eq!(r(2, 1).sqrt_exact(), None);
    }

    #[test]
    fn overflow_is_reported_not_wrapped() {
        let big = Rational::int(i128::MAX / 2);
        assert_eq!(big.mul(Rational::int(4)), Err(Overflow));
        assert_eq!(Rational::int(10).powi(40), Err(Overflow));
    }

    #[test]
    fn decimal_literals_parse_exactly() {
        assert_eq!(Rational::parse_decimal("0.25"), Some(r(1, 4)));
        assert_eq!(Rational::parse_decimal("12"), Some(Rational::int(12)));
        assert_eq!(Rational::parse_decimal("1e-3"), Some(r(1, 1000)));
        assert_eq!(Rational::parse_decimal("2.5E+2"), Some(Rational::int(250)));
        assert_eq!(Rational::parse_decimal("314.159"), Some(r(314159, 1000)));
        assert_eq!(Rational::parse_decimal("1_000.5"), Some(r(2001, 2)));
        assert_eq!(Rational::parse_decimal("abc"), None);
    }

    #[test]
    fn ordering_follows_value() {
        assert!(r(1, 3) < r(1, 2));
        assert!(r(-1, 2) < r(-1, 3));
        assert_eq!(r(2, 4).cmp(&r(1, 2)), Ordering::Equal);
    }
}
