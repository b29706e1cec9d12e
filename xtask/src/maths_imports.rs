//! Checks that the library takes no maths function from the platform's C library: each
//! platform's `sin`, `pow`, … rounds its own way, so an import would give other bits on
//! Windows or macOS than on Linux (issue 19). The model's come from `libm` (src/model/maths.rs).

use anyhow::{bail, Result};
use object::Object;

/// The functions of C99's `<math.h>` (and glibc's `sincos`, `exp10`), each also with its
/// `f` and `l` suffix.
const C_MATHS: &[&str] = &[
    "acos",
    "asin",
    "atan",
    "atan2",
    "cos",
    "sin",
    "tan",
    "sincos",
    "acosh",
    "asinh",
    "atanh",
    "cosh",
    "sinh",
    "tanh",
    "exp",
    "exp2",
    "exp10",
    "expm1",
    "frexp",
    "ilogb",
    "ldexp",
    "log",
    "log10",
    "log1p",
    "log2",
    "logb",
    "modf",
    "scalbn",
    "scalbln",
    "cbrt",
    "fabs",
    "hypot",
    "pow",
    "sqrt",
    "erf",
    "erfc",
    "lgamma",
    "tgamma",
    "ceil",
    "floor",
    "nearbyint",
    "rint",
    "lrint",
    "llrint",
    "round",
    "lround",
    "llround",
    "trunc",
    "fmod",
    "remainder",
    "remquo",
    "copysign",
    "nextafter",
    "fdim",
    "fmax",
    "fmin",
    "fma",
    "j0",
    "j1",
    "jn",
    "y0",
    "y1",
    "yn",
];

/// `sin`, `sinf`, `sinl`, and the same behind a Mach-O `_` or glibc's `__…_finite`.
fn is_c_maths(symbol: &str) -> bool {
    let name = symbol.trim_start_matches('_');
    let name = name.strip_suffix("_finite").unwrap_or(name);
    C_MATHS.iter().any(|f| {
        name.strip_prefix(f)
            .is_some_and(|suffix| matches!(suffix, "" | "f" | "l"))
    })
}

/// Fails, naming them and their library, if `binary` imports any C maths function.
pub fn check_no_c_maths(binary: &[u8]) -> Result<()> {
    let file = object::File::parse(binary)?;
    let found: Vec<String> = file
        .imports()?
        .iter()
        .filter_map(|import| {
            let name = std::str::from_utf8(import.name()).ok()?;
            is_c_maths(name).then(|| {
                let library = String::from_utf8_lossy(import.library());
                if library.is_empty() {
                    name.to_owned()
                } else {
                    format!("{name} ({library})")
                }
            })
        })
        .collect();
    if !found.is_empty() {
        bail!(
            "the library imports C maths functions, which round differently on each platform: \
             {} (take them from src/model/maths.rs)",
            found.join(", ")
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_every_spelling_of_a_maths_function_and_nothing_else() {
        for name in [
            "sin",
            "sincos",
            "powf",
            "_hypot",
            "__exp_finite",
            "logl",
            "floor",
        ] {
            assert!(is_c_maths(name), "{name}");
        }
        for name in [
            "memcpy",
            "sinh_",
            "__cxa_finalize",
            "signal",
            "exposure",
            "login",
        ] {
            assert!(!is_c_maths(name), "{name}");
        }
    }
}
