//! Elementary functions with the same bits on every target.
//!
//! The platform `sin`, `cos` and `exp` may differ in the last bit between the native C
//! library and WebAssembly. The core uses the pure-Rust `libm` everywhere, so that a run
//! gives the same bits natively and in the browser.

/// Sine of an angle in radians, bit-identical on every target.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// Cosine of an angle in radians, bit-identical on every target.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// Sine and cosine of an angle in radians together (one argument reduction), bit-identical
/// on every target.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// Natural exponential, bit-identical on every target.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// `√(x² + y²)` without undue overflow, bit-identical on every target.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// Natural logarithm, bit-identical on every target.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// `x` to the power `y`, bit-identical on every target.
#[inline]
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// Sign with `sgn(0) = 0`, as the report's `sgn` (a friction or spring torque at exactly
/// zero velocity or deflection is zero).
#[inline]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// `x` clamped to `[lo, hi]`, the same bits as `f64::clamp` where that is defined; unlike
/// it, never panics: a NaN `x` stays NaN (so the run's checks stop it with the reason), a
/// NaN bound is ignored, and with `lo > hi` the result is `lo` below `lo`, `hi` above `hi`.
#[inline]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// `x` clamped to `[-limit, limit]` ([`clamp`]: no panic on NaN).
#[inline]
pub fn sat(x: f64, limit: f64) -> f64 {
    clamp(x, -limit, limit)
}

/// Magnitude under which a decaying filter state is set to zero (far below any physical
/// meaning: rates and voltages of 1e-200).
pub const NEGLIGIBLE: f64 = 1e-200;

/// `x`, or zero where `|x| <` [`NEGLIGIBLE`]. Filter states decay exponentially while the
/// arm rests and would otherwise reach subnormal numbers, on which arithmetic is many
/// times slower (x86 and WebAssembly alike); flushing them explicitly keeps the speed and
/// gives the same bits on every target.
#[inline]
pub fn flush_negligible(x: f64) -> f64 {
    if x.abs() < NEGLIGIBLE { 0.0 } else { x }
}
