//! An FMU of either version, extracted, described and with its library loaded: the one place
//! that picks FMI 2.0 or FMI 3.0, from the description's `fmiVersion` (not from a flag).
//!
//! FMI 2.0 goes through the `fmi` crate's import as it is. FMI 3.0 goes through the crate's
//! FMI 3.0 import too (extraction, the platform folder, the library, the instances), but its
//! variables are read by `description3`, and the crate's own schema gets only what its
//! instantiation reads (name, token, model identifier), which it can parse.

use std::path::Path;

use fmi::fmi2::{binding::Fmi2Binding, import::Fmi2Import};
use fmi::fmi3::{binding::Fmi3Binding, import::Fmi3Import, schema as fmi3};
use fmi::schema::traits::FmiModelDescription;
use fmi::schema::MajorVersion;
use fmi::traits::FmiImport;
use thiserror::Error;

use super::description::{Description, Version};
use super::instance::Instance;
use super::{description3, library, messages, RunError};

/// Opening an FMU failed.
#[derive(Debug, Error)]
pub enum OpenError {
    /// The file is no sound FMU archive ([`super::archive::problem`]).
    #[error("{0}")]
    Archive(String),
    #[error(transparent)]
    Import(#[from] fmi::Error),
    #[error("it is FMI {0}; the tuner imports FMI 2.0 and FMI 3.0")]
    Version(String),
    #[error("no Co-Simulation interface")]
    NotCoSimulation { model_exchange: bool },
    #[error("{0}")]
    Library(library::LoadFailure),
}

/// The extracted FMU and its loaded library.
pub struct Import {
    description: Description,
    version: Versioned,
}

enum Versioned {
    Fmi2 {
        import: Fmi2Import,
        /// Held so the shared library stays mapped between instances; without it every run
        /// would dlopen and relocate the library afresh once the previous instance had closed it.
        /// Boxed, as FMI 3.0's: each is a whole table of function pointers.
        _library: Box<Fmi2Binding>,
    },
    Fmi3 {
        import: Fmi3Import,
        _library: Box<Fmi3Binding>,
    },
}

impl Import {
    /// Extracts the FMU at `path`, reads its description and loads this machine's binary.
    pub fn open(path: &Path) -> Result<Self, OpenError> {
        messages::install();
        if let Some(why) = super::archive::problem(path) {
            return Err(OpenError::Archive(why));
        }
        let version = fmi::import::peek_descr_path(path)?.fmi_version;
        let version = version.trim();
        if version.starts_with("3.") {
            let lenient: Lenient3 = fmi::import::from_path(path)?;
            let description = lenient.description;
            let identifier = co_simulation_identifier(&description)?;
            let library = library::load(&lenient.import, &identifier).map_err(open_error)?;
            Ok(Self {
                description,
                version: Versioned::Fmi3 {
                    import: lenient.import,
                    _library: Box::new(library),
                },
            })
        } else if version == "2.0" {
            let import: Fmi2Import = fmi::import::from_path(path)?;
            let description = Description::from_fmi2(import.model_description());
            let identifier = co_simulation_identifier(&description)?;
            super::native_binary::prefer_native(import.archive_path(), &identifier)
                .map_err(|e| OpenError::Import(fmi::Error::Io(e)))?;
            let library = library::load(&import, &identifier).map_err(open_error)?;
            Ok(Self {
                description,
                version: Versioned::Fmi2 {
                    import,
                    _library: Box::new(library),
                },
            })
        } else {
            Err(OpenError::Version(version.to_owned()))
        }
    }

    pub fn description(&self) -> &Description {
        &self.description
    }

    /// A fresh Co-Simulation instance named `name`; `role` is appended to the name of every
    /// call in messages (`" (plant)"`).
    pub fn instantiate(&self, name: &str, role: &'static str) -> Result<Instance, RunError> {
        let failed = |e: fmi::Error, version: Version| RunError::Call {
            call: match version {
                Version::Fmi2 => format!("fmi2Instantiate{role}"),
                Version::Fmi3 => format!("fmi3InstantiateCoSimulation{role}"),
            },
            status: e.to_string(),
            messages: messages::take(),
        };
        match &self.version {
            Versioned::Fmi2 { import, .. } => import
                .instantiate_cs(name, false, false)
                .map(|i| Instance::fmi2(i, role))
                .map_err(|e| failed(e, Version::Fmi2)),
            Versioned::Fmi3 { import, .. } => {
                use fmi::fmi3::Fmi3Model;
                import
                    .instantiate_cs(name, false, false, false, false, &[])
                    .map(|i| Instance::fmi3(i, role))
                    .map_err(|e| failed(e, Version::Fmi3))
            }
        }
    }
}

fn co_simulation_identifier(description: &Description) -> Result<String, OpenError> {
    description
        .co_simulation
        .as_ref()
        .map(|cs| cs.model_identifier.clone())
        .ok_or(OpenError::NotCoSimulation {
            model_exchange: description.model_exchange,
        })
}

fn open_error(error: library::LoadError) -> OpenError {
    match error {
        library::LoadError::Library(failure) => OpenError::Library(failure),
        library::LoadError::Import(source) => OpenError::Import(source),
    }
}

/// The crate's FMI 3.0 import over the archive it extracts, with the variables read by
/// `description3`.
struct Lenient3 {
    import: Fmi3Import,
    description: Description,
}

impl FmiImport for Lenient3 {
    const MAJOR_VERSION: MajorVersion = MajorVersion::FMI3;
    type ModelDescription = fmi3::Fmi3ModelDescription;
    type Binding = Fmi3Binding;
    type ValueRef = u32;

    fn new(dir: tempfile::TempDir, schema_xml: &str) -> Result<Self, fmi::Error> {
        let description = description3::parse(schema_xml)
            .map_err(|e| fmi::Error::ArchiveStructure(format!("modelDescription.xml: {e}")))?;
        // What fmi3InstantiateCoSimulation is given: name, token and model identifier.
        let header = fmi3::Fmi3ModelDescription {
            fmi_version: "3.0".to_owned(),
            model_name: description.model_name.clone(),
            instantiation_token: description.token.clone(),
            co_simulation: description
                .co_simulation
                .as_ref()
                .map(|cs| fmi3::Fmi3CoSimulation {
                    model_identifier: cs.model_identifier.clone(),
                    ..Default::default()
                }),
            ..Default::default()
        };
        let import = Fmi3Import::new(dir, &header.serialize()?)?;
        Ok(Self {
            import,
            description,
        })
    }

    fn archive_path(&self) -> &Path {
        self.import.archive_path()
    }

    fn shared_lib_path(&self, model_identifier: &str) -> Result<std::path::PathBuf, fmi::Error> {
        self.import.shared_lib_path(model_identifier)
    }

    fn canonical_resource_path_string(&self) -> String {
        self.import.canonical_resource_path_string()
    }

    fn model_description(&self) -> &Self::ModelDescription {
        self.import.model_description()
    }

    fn binding(&self, model_identifier: &str) -> Result<Self::Binding, fmi::Error> {
        self.import.binding(model_identifier)
    }
}
