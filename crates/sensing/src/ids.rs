//! Safe identifiers for names that come from perception or configuration.
