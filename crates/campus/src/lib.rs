//! Placeholder: the demo campus generator is being written.
