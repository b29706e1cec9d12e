//! Why an FMU's shared library could not be loaded, in words a user can act on: the symbol or
//! library the loader missed, and for libpython's symbols (FMUs exported by PythonFMU expect
//! the host process to provide libpython, as fmpy's Python process does) how to preload it.
//!
//! One place for every importer of the tuner (the controller and plant loaders, FMI 2.0 and 3.0).

use std::fmt;

use fmi::traits::FmiImport;

/// The command that preloads the host's libpython, for the hint.
pub const PRELOAD_LIBPYTHON: &str = "LD_PRELOAD=$(python3 -c 'import sysconfig as s; \
     print(s.get_config_var(\"LIBDIR\") + \"/\" + s.get_config_var(\"LDLIBRARY\"))')";

/// What the dynamic loader reported.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LoadFailure {
    /// The library needs a symbol no loaded library provides (`undefined symbol: NAME`).
    UndefinedSymbol { symbol: String, detail: String },
    /// The library lacks a function FMI requires it to export.
    MissingExport { detail: String },
    /// Anything else: a missing dependency, a wrong architecture, an unreadable file.
    Other { detail: String },
}

impl LoadFailure {
    /// Classifies the loader's message; `at_open` says whether `dlopen` (not `dlsym`) failed.
    pub fn from_message(detail: &str, at_open: bool) -> Self {
        let detail = detail.to_owned();
        if !at_open {
            return LoadFailure::MissingExport { detail };
        }
        match undefined_symbol(&detail) {
            Some(symbol) => LoadFailure::UndefinedSymbol {
                symbol: symbol.to_owned(),
                detail,
            },
            None => LoadFailure::Other { detail },
        }
    }

    /// Whether the missing symbol is one of libpython's C API.
    pub fn needs_libpython(&self) -> bool {
        matches!(self, LoadFailure::UndefinedSymbol { symbol, .. } if is_python_symbol(symbol))
    }
}

impl fmt::Display for LoadFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadFailure::UndefinedSymbol { symbol, detail } if is_python_symbol(symbol) => write!(
                f,
                "its library needs libpython's symbol `{symbol}` ({detail}): the FMU embeds \
                 Python (PythonFMU exports such FMUs) and expects the host to provide \
                 libpython; rerun with it preloaded, e.g. {PRELOAD_LIBPYTHON} wmr-tuner …, and \
                 with the FMU's Python dependencies installed"
            ),
            LoadFailure::UndefinedSymbol { symbol, detail } => write!(
                f,
                "its library needs the symbol `{symbol}`, which no loaded library provides \
                 ({detail}); `ldd -r` on the library lists what it needs"
            ),
            LoadFailure::MissingExport { detail } => write!(
                f,
                "its library does not export a function FMI requires ({detail})"
            ),
            LoadFailure::Other { detail } => write!(f, "its library cannot be loaded: {detail}"),
        }
    }
}

/// Loads the FMU's shared library (either FMI version), explaining a failure; other import
/// errors pass through.
pub fn load<I: FmiImport>(import: &I, identifier: &str) -> Result<I::Binding, LoadError> {
    import.binding(identifier).map_err(LoadError::from)
}

/// Loading the library failed.
#[derive(Debug)]
pub enum LoadError {
    /// The loader refused the library.
    Library(LoadFailure),
    /// The import failed before the loader ran (e.g. no binary for this platform).
    Import(fmi::Error),
}

impl From<fmi::Error> for LoadError {
    fn from(error: fmi::Error) -> Self {
        match &error {
            fmi::Error::LibLoading { source } => {
                let at_open = matches!(
                    source,
                    libloading::Error::DlOpen { .. } | libloading::Error::DlOpenUnknown
                );
                LoadError::Library(LoadFailure::from_message(&source.to_string(), at_open))
            }
            _ => LoadError::Import(error),
        }
    }
}

/// `NAME` of the loader's `…: undefined symbol: NAME` (glibc's wording).
fn undefined_symbol(message: &str) -> Option<&str> {
    let (_, rest) = message.split_once("undefined symbol: ")?;
    let symbol = rest
        .split(|c: char| c.is_whitespace() || c == ',' || c == ')')
        .next()?;
    (!symbol.is_empty()).then_some(symbol)
}

/// The Python C API's names: `Py*` and `_Py*`.
fn is_python_symbol(symbol: &str) -> bool {
    symbol.starts_with("Py") || symbol.starts_with("_Py")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_python_symbol_gets_the_preload_hint() {
        let failure = LoadFailure::from_message(
            "/tmp/x/binaries/linux64/plant.so: undefined symbol: _Py_NoneStruct",
            true,
        );
        assert!(failure.needs_libpython());
        let text = failure.to_string();
        assert!(text.contains("`_Py_NoneStruct`"), "{text}");
        assert!(text.contains("LD_PRELOAD="), "{text}");
        assert!(text.contains("libpython"), "{text}");
    }

    #[test]
    fn another_symbol_is_named_without_the_python_hint() {
        let failure =
            LoadFailure::from_message("/tmp/p.so: undefined symbol: dgesv_, version X", true);
        assert_eq!(
            failure,
            LoadFailure::UndefinedSymbol {
                symbol: "dgesv_".to_owned(),
                detail: "/tmp/p.so: undefined symbol: dgesv_, version X".to_owned()
            }
        );
        assert!(!failure.needs_libpython());
        assert!(!failure.to_string().contains("LD_PRELOAD"));
        for (symbol, python) in [("PyFloat_AsDouble", true), ("py_x", false), ("dPy", false)] {
            assert_eq!(is_python_symbol(symbol), python, "{symbol}");
        }
    }

    #[test]
    fn a_missing_dependency_and_a_missing_export_are_told_apart() {
        let dependency = LoadFailure::from_message(
            "libgfortran.so.5: cannot open shared object file: No such file or directory",
            true,
        );
        assert!(matches!(dependency, LoadFailure::Other { .. }));
        assert!(dependency.to_string().contains("libgfortran.so.5"));
        let export = LoadFailure::from_message("/tmp/p.so: undefined symbol: fmi2DoStep", false);
        assert!(matches!(export, LoadFailure::MissingExport { .. }));
        assert!(export.to_string().contains("fmi2DoStep"));
    }
}
