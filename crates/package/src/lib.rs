//! Placeholder: the scene package format is being written.
