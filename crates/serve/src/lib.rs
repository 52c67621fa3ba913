//! Placeholder: the site server is being written.
