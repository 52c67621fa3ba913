//! Placeholder: the MTL reader is being written.
