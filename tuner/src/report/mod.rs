//! The `reproduce` outputs: tables, plots and the report pages.
