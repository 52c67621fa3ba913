//! Placeholder: the WebAssembly surface is being written.
