//! Placeholder: the tds loader is being written.

use crate::{Built, Context, Location};

pub(crate) fn parse(_bytes: &[u8], context: &mut Context) -> Built {
    Err(context.error(Location::File, "this format is not supported yet"))
}
