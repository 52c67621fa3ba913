//! The server over real HTTP on loopback: each test serves a temp site on
//! 127.0.0.1 with a system-picked port and talks to it with a raw HTTP/1.1 client.

mod content;
mod load;
mod startup;
mod support;
mod traversal;
