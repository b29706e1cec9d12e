//! The model's maths functions, from one Rust implementation (the `libm` crate) on every
//! platform. The C library's `sin`, `cos`, `pow`, … round differently on glibc, Windows and
//! macOS, so an FMU calling them gives other bits on each (issue 19). `sqrt` stays the
//! hardware's: IEEE 754 makes it exact. `floor` and `round` are exact too, but come from here
//! as well so that the library imports no C maths symbol at all (`cargo xtask bundle` checks).
#![forbid(unsafe_code)]

/// `(sin x, cos x)`, one argument reduction for both.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `sin x`; bit for bit the first of [`sin_cos`].
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// `cos x`; bit for bit the second of [`sin_cos`].
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `atan x`.
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

/// The natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// `x` to the power `y`.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// `√(x² + y²)` without undue overflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// The largest integer not above `x` (exact).
#[inline]
pub fn floor(x: f64) -> f64 {
    libm::floor(x)
}

/// The nearest integer, ties away from zero (exact).
#[inline]
pub fn round(x: f64) -> f64 {
    libm::round(x)
}

/// The smallest integer not below `x` (exact).
#[inline]
pub fn ceil(x: f64) -> f64 {
    libm::ceil(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_is_sin_and_cos_bit_for_bit() {
        for i in -2000..2000 {
            let x = f64::from(i) * 0.0123;
            let (s, c) = sin_cos(x);
            assert_eq!(s.to_bits(), sin(x).to_bits(), "{x}");
            assert_eq!(c.to_bits(), cos(x).to_bits(), "{x}");
        }
    }

    #[test]
    fn exact_functions_equal_the_hardware_ones() {
        for i in -2000..2000 {
            let x = f64::from(i) * 0.37 + 0.5;
            assert_eq!(floor(x).to_bits(), x.floor().to_bits(), "{x}");
            assert_eq!(ceil(x).to_bits(), x.ceil().to_bits(), "{x}");
            assert_eq!(round(x).to_bits(), x.round().to_bits(), "{x}");
        }
    }

    #[test]
    fn values_are_the_textbook_ones() {
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(powf(2.0, 10.0), 1024.0);
        assert_eq!(hypot(3.0, 4.0), 5.0);
        assert!((atan(1.0) - std::f64::consts::FRAC_PI_4).abs() < 1e-16);
    }
}
