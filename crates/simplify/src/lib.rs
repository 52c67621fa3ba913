//! Placeholder: the simplifier is being written.
