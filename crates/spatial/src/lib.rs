//! Placeholder: the spatial core is being written.
